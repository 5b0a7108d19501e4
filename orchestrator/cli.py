"""The `orchestrator` command: build, validate, run, export, import, derive, hydro, optimize, sweep, power-matrix, aep,
paper."""

import argparse
import logging
import math
import signal
import sys
from pathlib import Path

from .errors import Interrupted, RunError, UserError, one_line


def _progress(t, t0, t1, wall):
    frac = (t - t0) / (t1 - t0)
    eta = wall * (1 - frac) / frac if frac > 0 else float("nan")
    sys.stderr.write(
        "  t = %.2f / %.2f s (%3.0f%%), %.1f s elapsed, about %.0f s left\n" % (t, t1, 100 * frac, wall, eta)
    )
    sys.stderr.flush()


def _warn(msg):
    sys.stderr.write(msg + "\n")


def _warning(msg):
    _warn("warning: " + msg)


def _shipped(path):
    """Whether a data file is one of the shipped chain, body or device files (a full build holds its FMUs)."""
    from .resources import BODIES, CHAINS, DEVICES

    return Path(path).resolve().parent in {p.resolve() for p in (CHAINS, BODIES, DEVICES)}


def cmd_build(args):
    from .build import build, up_to_date

    out = args.out or ("fmus" if args.fmi == 2 else "fmus/fmi3")
    if args.target == "c" and not args.out:
        out = "fmus/c" if args.fmi == 2 else "fmus/c/fmi3"
    if args.if_changed and up_to_date(out, args.fmi, args.target) and all(map(_shipped, args.files)):
        _warn("%s: built from the current sources already" % out)  # a full build holds every shipped block
        return 0

    def progress(line):  # a line a block, on stdout (stderr keeps the one-line errors)
        print(line, flush=True)

    files = args.files or None
    if args.target == "c":
        from .ctarget.build import build_c

        build_c(files, out, fmi=args.fmi, log=progress, names=args.block)
    else:
        build(files, out, fmi=args.fmi, log=progress, names=args.block)
    return 0


#: the --fmus option of run, validate, export and the studies
FMUS_HELP = (
    "where to look for an FMU that is not where the system file says; or c: the C FMUs (fmus/c) in place of the "
    "Python ones where built; python: the FMUs the file names (default)"
)


def _experiment_options(args):
    """The experiment options given on the command line (None where not given), by load_system's option."""
    from .cosim.system import OPTIONS

    return {key: getattr(args, key) for key in OPTIONS}


def _start_values(args):
    """{'component.variable': text} of the command line's --set options (read by each variable's type)."""
    values = {}
    for text in args.set or ():
        if "=" not in text or "." not in text.split("=", 1)[0]:
            raise UserError("--set", 0, text, "expected component.variable=value")
        name, value = text.split("=", 1)
        values[name.strip()] = value
    return values


def _load(args):
    """The system file with the command line's --set start values and experiment options."""
    from .cosim.system import load_system

    return load_system(args.system, _start_values(args), fmu_dir=args.fmus, origin="--set", **_experiment_options(args))


def cmd_validate(args):
    s = _load(args)
    for warning in s.warnings:
        print("warning: %s" % warning, file=sys.stderr)
    print(
        "%s: OK: %d components, %d connections, %d steps of %g s (%s, %s inputs, %s coupling), %d signals "
        "recorded"
        % (
            args.system,
            len(s.components),
            len(s.connections),
            s.steps,
            s.step_size,
            s.algorithm,
            s.input_approximation,
            s.coupling,
            len(s.record_signals),
        )
    )
    return 0


def format_summary(result, out_dir):
    state = (
        "INCOMPLETE"
        if not result["complete"]
        else "ended at an FMU's request"
        if result.get("stopped_by")
        else "complete"
    )
    lines = [
        "%s: %s at t = %g s, %d steps in %.2f s wall (%s steps/s)"
        % (
            result["system"],
            state,
            result["stopped_at_s"],
            result["macro_steps"],
            result["wall_time_s"],
            result["steps_per_second"],
        )
    ]
    if result.get("stopped_by"):
        lines.append(
            "  stopped by %s at t = %g s: %s"
            % (result["stopped_by"]["component"], result["stopped_by"]["at_s"], result["stopped_by"]["reason"])
        )
    if "resumed_at_s" in result:
        lines.append("  resumed from the checkpoint at t = %g s" % result["resumed_at_s"])
    if "mean_power_W" in result:
        lines.append("  mean power %.4g W over [%g, %g] s" % (result["mean_power_W"], *result["power_window_s"]))
    if "max_abs_displacement_m" in result:
        lines.append(
            "  max |%s| = %.4g %s"
            % (result["displacement_signal"], result["max_abs_displacement_m"], result.get("displacement_unit", "m"))
        )
    response = (result.get("regular_wave_response") or {}).get("signals", {}).get(result.get("displacement_signal"))
    if response:
        lines.append(
            "  %s in the regular wave: amplitude %.4g %s, phase %.4g deg from %s%s"
            % (
                result["displacement_signal"],
                response["amplitude"],
                response["unit"],
                math.degrees(response["phase_rad"]),
                result["regular_wave_response"]["phase_reference"],
                ", RAO %.4g %s" % (response["rao"], response["rao_unit"]) if "rao" in response else "",
            )
        )
    if "stop_contacts" in result:
        lines.append("  stop contacts: %d" % result["stop_contacts"])
    if result.get("coupling_iterations"):
        it = result["coupling_iterations"]
        lines.append(
            "  coupling iterations per step: mean %s, max %s (tolerance %g)%s"
            % (
                it["mean_per_step"],
                it["max_per_step"],
                it["tolerance"],
                ", %d steps not converged" % it["steps_not_converged"] if it["steps_not_converged"] else "",
            )
        )
    if result.get("events", {}).get("steps_split"):
        lines.append("  steps split at events: %d" % result["events"]["steps_split"])
    lines.append("  results: %s/results.csv, %s/summary.json" % (out_dir, out_dir))
    return "\n".join(lines)


def cmd_run(args):
    from .api import resume, simulate
    from .cosim import checkpoint
    from .cosim.results import WriteFailure

    if args.resume:
        if (
            args.system
            or args.set
            or args.out
            or args.fmus
            or any(v is not None for v in _experiment_options(args).values())
        ):
            raise UserError(
                "--resume",
                0,
                "",
                "give only --resume DIR (and --checkpoint-every, --quiet): the "
                "system, its options and the output folder are those of the checkpoint",
            )
        out = args.resume
        args.system = checkpoint.system_of(checkpoint.read(out)[0]).provenance["system"] or "<dict>"
    elif not args.system:
        raise UserError("orchestrator run", 0, "", "give a system file (or --resume DIR)")
    if args.checkpoint_every is not None and not args.checkpoint_every > 0:
        raise UserError("--checkpoint-every", 0, "", "the interval %g s must be > 0" % args.checkpoint_every)
    options = {"progress": False if args.quiet else _progress, "handle_signals": True, "kernel": args.kernel}
    try:
        if args.resume:
            result = resume(out, checkpoint_every=args.checkpoint_every, **options).summary
        else:
            s = _load(args)
            out = args.out or "results/%s" % s.name
            result = simulate(s, out=out, checkpoint_every=args.checkpoint_every, in_memory=False, **options).summary
    except RunError as exc:  # one line: why it stopped, what is kept, how to go on
        print(
            one_line(
                "%s: run stopped: %s; the rows recorded so far are kept in %s/results.csv%s%s"
                % (
                    args.system,
                    exc,
                    out,
                    "" if isinstance(exc, WriteFailure) or getattr(exc, "complete", False) else " (marked incomplete)",
                    "; continue with --resume %s" % out if (Path(out) / "checkpoint.json").exists() else "",
                )
            ),
            file=sys.stderr,
        )
        return 128 + exc.signum if isinstance(exc, Interrupted) else 1
    print(format_summary(result, out))
    return 0


def cmd_export(args):
    from .interchange import export_osp, export_ssp

    s = _load(args)
    target = Path(args.out)
    if args.format == "ssp" and target.is_dir():
        raise UserError(target, 0, "--out", "is a folder: an SSP archive is a file (FILE.ssp)")
    if args.format == "osp" and target.exists() and not target.is_dir():
        raise UserError(target, 0, "--out", "is a file: an OSP configuration is a folder")
    out = _written(target, lambda: (export_ssp if args.format == "ssp" else export_osp)(s, target))
    print("wrote %s (%s)" % (out, args.format.upper()))
    return 0


def _written(target, write):
    """write() of an --out file; an OSError (a full disk, no permission) is one line naming it, and a file it had
    begun is removed."""
    target = Path(target)
    existed = target.exists()
    try:
        return write()
    except OSError as exc:
        if not existed and target.is_file():
            target.unlink()
        raise UserError(target, 0, "--out", "cannot write it: %s" % (exc.strerror or exc)) from None


def cmd_import(args):
    from .cosim.system import load_system
    from .interchange import import_system

    if Path(args.out).is_dir():
        raise UserError(args.out, 0, "--out", "is a folder: give the system file's name (FILE.yaml)")
    out = _written(args.out, lambda: import_system(args.source, args.out, warn=_warning))
    load_system(out)  # the imported file checks like any other
    print("wrote %s" % out)
    return 0


def cmd_derive(args):
    from .chains.chain import load_chain
    from .chains.derive import derive
    from .chains.text import derivation_text

    print(derivation_text(derive(load_chain(args.chain)), latex=args.latex))
    return 0


def cmd_hydro(args):
    from .build import _family
    from .hydro.bem import hydro_dataset, read_dataset
    from .hydro.body import load_body
    from .hydro.model import body_data

    if args.out and Path(args.out).is_dir():
        raise UserError(args.out, 0, "--out", "is a folder: give the dataset's file name (FILE.nc)")
    if _family(Path(args.body)) == "device":
        return _hydro_device(args)
    spec = load_body(args.body)
    path, solved = hydro_dataset(spec, out=args.out, cache_dir=args.cache, log=lambda msg: print(msg, file=sys.stderr))
    ds = read_dataset(path)
    data = body_data(spec, path, log=lambda msg: print(msg, file=sys.stderr))
    finite = [w for w in ds.omega.values if w < float("inf")]
    print(
        "%s: %s %s (%d panels, BEM %s s at %d frequencies %.3g to %.3g rad/s and infinity; the wave FMUs take "
        "%.3g to %.3g rad/s)"
        % (
            args.body,
            "solved into" if solved else "unchanged, cached in",
            path,
            ds.attrs["wec_fmu_panels"],
            ds.attrs["wec_fmu_solve_time_s"],
            len(finite),
            finite[0],
            finite[-1],
            data.omegas[0],
            data.omegas[-1],
        )
    )
    print(
        "  mass %.6g kg, hydrostatic stiffness %s, A_inf %s"
        % (
            spec.mass,
            [[round(x, 1) for x in row] for row in data.stiffness],
            [[round(x, 1) for x in row] for row in data.added_mass_inf],
        )
    )
    for pair, (order, e_b, e_a) in data.fits.items():
        print(
            "  radiation %s: state space of order %d, errors %.2f %% (B), %.2f %% (A - A_inf)"
            % (pair, order, 100 * e_b, 100 * e_a)
        )
    if args.report:
        from .hydro.report import write_report

        for png in write_report(spec, path, args.report):
            print("  wrote %s" % png)
    return 0


def _hydro_device(args):
    from .devices.bem import device_dataset
    from .devices.model import device_data
    from .devices.report import write_device_report
    from .devices.spec import load_device

    spec = load_device(args.body)

    def log(msg):
        print(msg, file=sys.stderr)

    if args.out:
        device_dataset(spec, out=args.out, cache_dir=args.cache, log=log)
    data, solved = device_data(spec, cache_dir=args.cache, log=log)
    print(
        "%s: %s; moved DOFs %s, %d frequencies %.3g to %.3g rad/s kept (the wave FMUs take up to %.3g rad/s)"
        % (
            args.body,
            data.source + (" (solved now)" if solved else ""),
            ", ".join(data.dofs),
            len(data.omegas),
            data.omegas[0],
            data.omegas[-1],
            data.wave_omegas[-1],
        )
    )
    for b in spec.moving:
        print("  %s: mass %.6g kg" % (b.name, b.mass))
    for b2b in data.radiation:
        for pair, (order, e_b, e_a, top) in data.radiation[b2b]["fits"].items():
            print(
                "  radiation %s%s: order %d up to %.3g rad/s, errors %.2f %% (B), %.2f %% (A - A_inf)"
                % (pair, "" if b2b else " (b2b off)", order, top, 100 * e_b, 100 * e_a)
            )
    if args.report:
        for path in write_device_report(data, args.report):
            print("  wrote %s" % path)
    return 0


def _pair(text, option, names):
    """'2.5,8' -> (2.5, 8.0); UserError otherwise."""
    try:
        a, b = (float(x) for x in text.split(","))
    except ValueError:
        raise UserError(option, 0, text, "expected %s,%s (two numbers)" % names) from None
    return a, b


def cmd_optimize(args):
    from .api import optimize
    from .cosim.system import load_system
    from .studies.optimize import parse_constraint, parse_vary, wave_start_values

    variables = [parse_vary(v) for v in args.vary]
    constraints = [parse_constraint(c) for c in args.constraint or []]
    system = load_system(args.system)
    start = {}
    if args.sea:
        start = wave_start_values(system, "irregular", _pair(args.sea, "--sea", ("Hs", "Tp")))
    elif args.regular:
        start = wave_start_values(system, "regular", _pair(args.regular, "--regular", ("H", "T")))
    out = args.out or str(Path("results") / "optimize" / system.name)
    document = optimize(
        args.system,
        variables,
        objective=args.objective,
        maximize=not args.minimize,
        constraints=constraints,
        start_values=start,
        out=out,
        workers=args.workers,
        scheduler=args.scheduler,
        stop_time=args.stop_time,
        max_evaluations=args.max_evaluations,
        log=print,
    )
    if not document["feasible"]:
        print("optimize: no evaluation met the constraints; see %s/history.csv" % out)
        return 1
    print(
        "optimize: %s = %.6g at %s (%d evaluations, %d reused); written %s/optimum.json, history.csv, optimum.png"
        % (
            args.objective,
            document["objective"]["value"],
            ", ".join("%s = %.6g" % kv for kv in document["parameters"].items()),
            document["evaluations"],
            document["reused"],
            out,
        )
    )
    return 0


def cmd_paper(args):
    from .studies.paper import reproduce

    reproduce(
        args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        stop_time=args.stop_time,
        step_size=args.step_size,
        heights=args.heights,
        periods=args.periods,
        load_rule=args.load_rule,
        fmu_dir=args.fmus,
        log=print,
    )
    return 0


def _executor_options(p):
    """--workers / --scheduler: where the many runs of a study go (Dask)."""
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of a local Dask cluster (default: the number of cores)",
    )
    group.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="an existing Dask cluster's scheduler (its workers need this package installed and the same paths)",
    )


def cmd_sweep(args):
    from .api import sweep

    out = args.out or Path("results") / "sweeps" / Path(args.sweep).stem
    dataset = sweep(args.sweep, out=out, workers=args.workers, scheduler=args.scheduler, fmu_dir=args.fmus, log=_warn)
    return 0 if all(status == "ok" for status in dataset["status"].values.ravel()) else 1


def cmd_power_matrix(args):
    from .api import power_matrix
    from .studies.optimize import parse_constraint, parse_vary
    from .studies.power_matrix import parse_range

    (hm0s, hm0_step), (tes, te_step) = parse_range(args.hm0, "--hm0"), parse_range(args.te, "--te")
    dataset = power_matrix(
        args.system,
        hm0s,
        tes,
        hm0_step=hm0_step,
        te_step=te_step,
        spectrum=args.spectrum,
        duration=args.duration,
        seeds=args.seeds,
        out=args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        fmu_dir=args.fmus,
        log=_warn,
        optimize=[parse_vary(v) for v in args.optimize or []],
        constraints=[parse_constraint(c) for c in args.constraint or []],
        max_evaluations=args.max_evaluations,
    )
    return 0 if bool((dataset["seeds_failed"] == 0).all()) else 1


def cmd_aep(args):
    from .api import annual_energy

    annual_energy(
        args.power_matrix,
        args.sea_states,
        out=args.out or Path(args.power_matrix).parent / "aep",
        hm0_column=args.hm0_column,
        period_column=args.period_column,
        time_column=args.time_column,
        period_kind=args.period_kind,
        log=_warn,
    )
    return 0


def _add_build(sub):
    """`orchestrator build`."""
    b = sub.add_parser(
        "build",
        help="build fmus/*.fmu: the blocks, a buoy FMU per chain file, and a buoy and two wave FMUs per body file",
    )
    b.add_argument(
        "files", nargs="*", help="chain and body files (default: blocks/chains/*.yaml, blocks/bodies/*.yaml)"
    )
    b.add_argument("--out", help="output folder (default fmus, or fmus/fmi3 with --fmi 3)")
    b.add_argument("--fmi", type=int, choices=(2, 3), default=2, help="FMI version (default 2)")
    b.add_argument(
        "--target",
        choices=("python", "c"),
        default="python",
        help="python: pythonfmu FMUs (default); c: compiled C FMUs that any FMI tool loads, with their "
        "sources, into fmus/c (fmus/c/fmi3 with --fmi 3)",
    )
    b.add_argument(
        "--block",
        action="append",
        metavar="NAME",
        help="build only the FMU NAME (e.g. Rm3Device: a shipped one, or one of the files given); repeatable",
    )
    b.add_argument(
        "--if-changed",
        action="store_true",
        help="do nothing when the output folder holds a build of every shipped block from the current sources",
    )
    b.set_defaults(func=cmd_build)


def _experiment_parent():
    """The options a system file's experiment also sets (run, validate, export take them)."""
    experiment = argparse.ArgumentParser(add_help=False)
    group = experiment.add_argument_group("experiment (override the system file's experiment section)")
    group.add_argument("--set", action="append", metavar="COMP.VAR=VALUE", help="override a start value (SI units)")
    group.add_argument(
        "--fmus",
        metavar="DIR",
        help=FMUS_HELP,
    )
    group.add_argument("--start-time", type=float, metavar="S", help="start time [s]")
    group.add_argument("--stop-time", type=float, metavar="S", help="stop time [s]")
    group.add_argument(
        "--record-interval", type=float, metavar="S", help="time between recorded rows [s], over record.interval"
    )
    group.add_argument("--step-size", type=float, metavar="H", help="communication step [s]")
    group.add_argument("--algorithm", choices=("gauss-seidel", "jacobi"), help="master algorithm")
    group.add_argument(
        "--input-approximation", choices=("midpoint", "zoh"), help="midpoint (2nd order, default) or zero-order hold"
    )
    group.add_argument(
        "--coupling",
        choices=("explicit", "iterative"),
        help="iterative: repeat each step from saved FMU states until the coupled values agree",
    )
    group.add_argument(
        "--coupling-tolerance",
        type=float,
        metavar="TOL",
        help="relative agreement of the coupled values that ends the iterations (default 1e-9)",
    )
    group.add_argument("--max-iterations", type=int, metavar="N", help="iterations per step at most (default 30)")
    group.add_argument(
        "--events",
        choices=("split", "ignore"),
        help="split (default): roll a step back and split it where an FMU reports a discontinuity",
    )
    group.add_argument(
        "--feedthrough",
        choices=("correct", "none"),
        help="correct (default): outputs with direct feedthrough are read after the FMU has the "
        "end-of-step inputs; none: read right after doStep, as plain Jacobi/Gauss-Seidel masters do",
    )
    return experiment


def _add_run(sub, experiment):
    """`orchestrator run`."""
    r = sub.add_parser("run", parents=[experiment], help="run a system file")
    r.add_argument("system", nargs="?", help="system YAML file")
    r.add_argument("--out", metavar="DIR", help="output folder (default results/<system name>)")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    r.add_argument(
        "--checkpoint-every",
        type=float,
        metavar="S",
        help="write DIR/checkpoint.json every S seconds of simulated time",
    )
    r.add_argument("--resume", metavar="DIR", help="continue the checkpointed run in DIR")
    r.add_argument(
        "--kernel",
        choices=("auto", "compiled", "python"),
        help="the step loop: auto (the compiled loop where the system allows it), compiled, or python (the loop "
        "in Python, for comparison); default $WEC_FMU_KERNEL, else auto; summary.json says which ran",
    )
    r.set_defaults(func=cmd_run)


def _add_validate(sub, experiment):
    """`orchestrator validate`."""
    v = sub.add_parser("validate", parents=[experiment], help="check a system file and its FMUs without running")
    v.add_argument("system", help="system YAML file")
    v.set_defaults(func=cmd_validate)


def _add_derive(sub):
    """`orchestrator derive`."""
    d = sub.add_parser("derive", help="print a chain's transforms, Jacobians, D, C, V and equations of motion")
    d.add_argument("chain", help="chain YAML file")
    d.add_argument("--latex", action="store_true", help="LaTeX instead of text")
    d.set_defaults(func=cmd_derive)


def _add_export(sub, experiment):
    """`orchestrator export`."""
    e = sub.add_parser(
        "export", parents=[experiment], help="write a system as an SSP 1.0 archive or an OSP configuration"
    )
    e.add_argument("system", help="system YAML file")
    e.add_argument("--format", choices=("ssp", "osp"), required=True)
    e.add_argument("--out", required=True, help="FILE.ssp, or the OSP folder")
    e.set_defaults(func=cmd_export)


def _add_import(sub):
    """`orchestrator import`."""
    i = sub.add_parser("import", help="read an SSP archive (or an OSP configuration) into a system YAML file")
    i.add_argument("source", help="FILE.ssp, or an OSP folder / OspSystemStructure.xml")
    i.add_argument("--out", required=True, help="SYSTEM.yaml to write (its FMUs go to a folder beside it)")
    i.set_defaults(func=cmd_import)


def _add_hydro(sub):
    """`orchestrator hydro`."""
    hy = sub.add_parser(
        "hydro",
        help="solve a body's or a device's BEM problems with Capytaine (cached; a device may import them), check "
        "them and fit the radiation memory",
    )
    hy.add_argument("body", help="body or device YAML file (blocks/bodies/*.yaml, blocks/devices/*.yaml)")
    hy.add_argument("--out", metavar="FILE.nc", help="the dataset (default CACHE/<body>.nc)")
    hy.add_argument(
        "--cache",
        metavar="DIR",
        help="the folder of cached BEM solves (default $WEC_FMU_BEM_CACHE, "
        "else build/hydro; `orchestrator build` uses the same)",
    )
    hy.add_argument("--report", metavar="DIR", help="draw A, B, |X|, the impulse response and the radiation fit")
    hy.set_defaults(func=cmd_hydro)


def _add_optimize(sub):
    """`orchestrator optimize`."""
    op = sub.add_parser(
        "optimize", help="tune start values (a PTO's c, k) for the best mean power, bounded, on Dask, resumable"
    )
    op.add_argument("system", help="system YAML file (e.g. systems/cylinder_pto_regular.yaml)")
    op.add_argument(
        "--vary", action="append", required=True, metavar="C.V:LOW:HIGH", help="a start value and its bounds (SI)"
    )
    op.add_argument("--objective", default="mean_power_W", help="the summary figure to maximize (default mean_power_W)")
    op.add_argument("--minimize", action="store_true", help="minimize the objective instead")
    op.add_argument("--constraint", action="append", metavar="KEY<=LIMIT", help="e.g. max_abs_z_m<=2 (repeatable)")
    sea = op.add_mutually_exclusive_group()
    sea.add_argument("--sea", metavar="HS,TP", help="the irregular-wave component's Hs [m], Tp [s]")
    sea.add_argument("--regular", metavar="H,T", help="the regular-wave component's H [m], T [s]")
    op.add_argument("--stop-time", type=float, metavar="S", help="simulated time per evaluation [s]")
    op.add_argument(
        "--max-evaluations",
        type=int,
        metavar="N",
        help="stop after N evaluations with the best so far (default: the library's bound, 200)",
    )
    op.add_argument("--out", metavar="DIR", help="output folder (default results/optimize/<system name>)")
    workers = op.add_mutually_exclusive_group()
    workers.add_argument("--workers", type=int, metavar="N", help="local Dask workers (default: the cores)")
    workers.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask cluster's scheduler")
    op.set_defaults(func=cmd_optimize)


def _add_sweep(sub):
    """`orchestrator sweep`."""
    sw = sub.add_parser("sweep", help="run a system over a grid of start values or the rows of a CSV, on Dask")
    sw.add_argument("sweep", help="sweep YAML file (system, parameters or cases, stop_time, step_size, collect)")
    sw.add_argument(
        "--out",
        metavar="DIR",
        help="output folder (default results/sweeps/<sweep name>); a sweep "
        "started again into the same folder reruns only what did not finish",
    )
    sw.add_argument(
        "--fmus",
        metavar="DIR",
        help=FMUS_HELP,
    )
    _executor_options(sw)
    sw.set_defaults(func=cmd_sweep)


def _add_power_matrix(sub):
    """`orchestrator power-matrix`."""
    pm = sub.add_parser("power-matrix", help="mean power per sea state (Hm0, Te bins) in irregular seas, on Dask")
    pm.add_argument(
        "system", help="system YAML file with an irregular-wave component (e.g. systems/hydro_irregular.yaml)"
    )
    pm.add_argument("--hm0", required=True, metavar="START:STOP:STEP", help="significant wave height bin centres [m]")
    pm.add_argument("--te", required=True, metavar="START:STOP:STEP", help="energy period bin centres [s]")
    pm.add_argument(
        "--spectrum",
        default="jonswap",
        choices=("jonswap", "pierson-moskowitz"),
        help="spectrum shape (default jonswap, with the wave component's gamma)",
    )
    pm.add_argument("--duration", type=float, metavar="S", help="simulated time per run [s] (default: the system's)")
    pm.add_argument("--seeds", type=int, default=1, metavar="K", help="random seas per bin, averaged (default 1)")
    pm.add_argument("--out", metavar="DIR", help="output folder (default results/power_matrix/<system name>)")
    pm.add_argument(
        "--fmus",
        metavar="DIR",
        help=FMUS_HELP,
    )
    pm.add_argument(
        "--optimize",
        action="append",
        metavar="C.V:LOW:HIGH",
        help="tune this start value in each bin for the best mean power (repeatable: pto.c:1e3:1e6, pto.k:...)",
    )
    pm.add_argument("--constraint", action="append", metavar="KEY<=LIMIT", help="with --optimize: e.g. max_abs_z_m<=2")
    pm.add_argument(
        "--max-evaluations",
        type=int,
        metavar="N",
        help="with --optimize: at most N evaluations a bin (default: the library's bound, 200)",
    )
    _executor_options(pm)
    pm.set_defaults(func=cmd_power_matrix)


def _add_aep(sub):
    """`orchestrator aep`."""
    ae = sub.add_parser("aep", help="annual energy production: a site's sea states over a power matrix")
    ae.add_argument(
        "--power-matrix",
        required=True,
        metavar="FILE",
        help="power_matrix.csv of `orchestrator "
        "power-matrix` (its power_matrix.json beside it gives the bins and the spectrum)",
    )
    ae.add_argument(
        "--sea-states",
        required=True,
        metavar="FILE",
        help="a CSV of sea states (hourly or any interval) or an NDBC standard meteorological file",
    )
    ae.add_argument("--out", metavar="DIR", help="output folder (default: aep/ beside the power matrix)")
    ae.add_argument(
        "--hm0-column", metavar="NAME", help="Hm0 column [m] (default significant_wave_height_0; NDBC: WVHT)"
    )
    ae.add_argument("--period-column", metavar="NAME", help="period column [s] (default peak_period_0; NDBC: DPD)")
    ae.add_argument("--time-column", metavar="NAME", help="time column of a CSV (default time_index)")
    ae.add_argument(
        "--period-kind",
        choices=("tp", "te", "tz"),
        help="what the period column holds: peak (tp, "
        "default), energy (te) or mean zero-crossing period (tz, NDBC's APD); converted to Te by the "
        "matrix's spectrum shape",
    )
    ae.set_defaults(func=cmd_aep)


def _add_paper(sub):
    """`orchestrator paper`."""
    pp = sub.add_parser("paper", help="reproduce the paper: Figs 8-10 and Table 4")
    pp.add_argument("--out", default="results/paper", metavar="DIR")
    _executor_options(pp)
    pp.add_argument("--stop-time", type=float, default=60.0, metavar="S", help="simulated time per run [s]")
    pp.add_argument("--step-size", type=float, default=1e-3, metavar="H", help="communication step [s]")
    pp.add_argument("--heights", type=float, nargs="+", default=[0.25, 1.75, 2.5], metavar="H", help="wave heights [m]")
    pp.add_argument("--periods", type=float, nargs="+", default=[1.5, 3.5], metavar="T", help="wave periods [s]")
    pp.add_argument("--load-rule", action="store_true", help="R_load = omega L + 10 R instead of the paper's values")
    pp.add_argument(
        "--fmus",
        default="fmus",
        metavar="DIR",
        help="the built FMUs, where the shipped systems do not find them beside them (default fmus)",
    )
    pp.set_defaults(func=cmd_paper)


def parser():
    p = argparse.ArgumentParser(
        prog="orchestrator",
        description="Power-buoy co-simulation: build the FMUs, run systems of them, reproduce the paper.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    experiment = _experiment_parent()
    _add_build(sub)
    _add_run(sub, experiment)
    _add_validate(sub, experiment)
    _add_derive(sub)
    _add_export(sub, experiment)
    _add_import(sub)
    _add_hydro(sub)
    _add_optimize(sub)
    _add_sweep(sub)
    _add_power_matrix(sub)
    _add_aep(sub)
    _add_paper(sub)
    return p


def _terminated(signum, frame):
    """SIGTERM outside a run's step loop: unwind (closing Dask clusters and FMU instances), exit 143."""
    raise SystemExit(128 + signum)


class _Lines(logging.Formatter):
    """A log record as the command prints its messages: 'warning: ...', 'error: ...'."""

    def format(self, record: logging.LogRecord) -> str:
        return "%s: %s" % (record.levelname.lower(), record.getMessage())


def _log_to_stderr():
    """The library's warnings as 'warning: ...' lines on stderr, and the lines of a shipped FMU built on first use
    (build.build_on_first_use logs them) as they come."""
    for name, level, formatter in (
        ("orchestrator", logging.WARNING, _Lines()),
        ("orchestrator.build", logging.INFO, logging.Formatter("%(message)s")),
    ):
        logger = logging.getLogger(name)
        if not any(getattr(h, "wec_cli", False) for h in logger.handlers):
            handler = logging.StreamHandler(sys.stderr)
            handler.setFormatter(formatter)
            handler.wec_cli = True  # type: ignore[attr-defined]
            logger.addHandler(handler)
            logger.setLevel(level)
    logging.getLogger("orchestrator.build").propagate = False


def main(argv=None):
    args = parser().parse_args(argv)
    _log_to_stderr()
    try:
        signal.signal(signal.SIGTERM, _terminated)
    except ValueError:  # not the main thread
        pass
    try:
        return args.func(args)
    except UserError as exc:
        print("error: %s" % exc.text(), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
