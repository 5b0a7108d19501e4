"""Speed and memory figures of the orchestrator and the blocks; prints a report.

    .venv/bin/python benchmarks/run_benchmarks.py [--quick]

(a) macro steps per second of paper_2dof at a 1 ms step;
(b) the master's overhead: its wall time over the time of the same FMU calls made bare;
(c) the sweep engine (Dask): 24 cases serial and on 2 workers, its overhead per case, its throughput;
(d) peak memory of a 1-hour run against a 1-minute run (results streamed to disk);
(e) derivation time per chain, and generated against hand-written D, C, dV/dq (2-DoF);
(f) paper_2dof in the orchestrator, in libcosim and in fmpy's SSP runner (same step, Jacobi, hold);
(g) BEM solve times and hydro_irregular's simulated time over wall time.
(h) RM3 (a device of two BEM bodies on a chain) simulated over wall time.
(i) the C FMUs (orchestrator build --target c) against the Python FMUs: instantiation, steps per second of the
    same systems under the same master, and in libcosim.
(j) the first hour: what `make run` does after the install (the paper's FMUs and the cylinder's BEM solve, then the
    paper's 42 runs) from an empty build folder and BEM cache.
(k) a device's BEM solve of the DOFs its joints move against one of every rigid-body DOF (RM3, OSWEC): times and
    the largest difference in the moved DOFs.
(l) RM3 moored by MoorDyn (rm3_moordyn_regular): steps per second with MoorDyn's sub-steps, and each component's
    part of a step (its doStep's wall time in the bare loop of the same calls).
(m) the compiled loop (issue 27): rm3_regular and hydro_irregular steps per second with the Python FMUs and the
    Python kernel (the loop before it), the C FMUs and the Python kernel, the C FMUs and the compiled loop; the
    compiled loop's C part against a bare C loop over the same FMUs (benchmarks/bare_loop.c); RM3's power matrix
    at PacWave and a power-matrix --optimize of RM3 with the Python loop and FMUs, and with the compiled loop and
    the C FMUs (WEC_FMU_KERNEL sets the workers' loop).
Ratios are measured within one run of this script, since machines are noisy.
"""
import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from orchestrator.cosim.kernel import Kernel  # noqa: E402
from orchestrator.cosim.runner import run_system  # noqa: E402
from orchestrator.cosim.system import load_system  # noqa: E402

SYSTEMS = REPO / "systems"


def steps_per_second(stop_time):
    system = load_system(SYSTEMS / "paper_2dof.yaml", stop_time=stop_time)
    with tempfile.TemporaryDirectory() as out:
        result = run_system(system, out)
    return result["macro_steps"] / result["wall_time_s"], result


def bare_loop_time(system_path, stop_time):
    """The same FMU calls as the master's Gauss-Seidel loop (the same bare ctypes functions, the same
    buffers), with nothing else: no input interpolation, status checks, statistics or recording."""
    system = load_system(system_path, stop_time=stop_time)
    kernel = Kernel(system, warn=lambda m: None)
    kernel.initialize()
    ordered = [kernel.plans[n] for n in kernel.order]
    calls = [(*p.instance.raw_functions(), p.instance.fmu.component, p.in_vrs, p.in_values, p.out_vrs, p.out_values)
             for p in ordered]
    h, t0, n = system.step_size, system.start_time, system.steps
    wall0 = time.perf_counter()
    for step in range(n):
        t = t0 + step * h
        for set_real, do_step, get_real, comp, in_vrs, in_values, out_vrs, out_values in calls:
            if len(in_vrs):
                set_real(comp, in_vrs, len(in_vrs), in_values)
            do_step(comp, t, h, 1)
            if len(out_vrs):
                get_real(comp, out_vrs, len(out_vrs), out_values)
    wall = time.perf_counter() - wall0
    kernel.close()
    return wall


def step_shares(system_path, stop_time):
    """{component: the fraction of the bare loop's wall time its doStep (with its sets and gets) takes}."""
    system = load_system(system_path, stop_time=stop_time)
    kernel = Kernel(system, warn=lambda m: None)
    kernel.initialize()
    names = list(kernel.order)
    calls = [(*kernel.plans[n].instance.raw_functions(), kernel.plans[n].instance.fmu.component, kernel.plans[n].in_vrs,
              kernel.plans[n].in_values, kernel.plans[n].out_vrs, kernel.plans[n].out_values) for n in names]
    spent = [0.0] * len(names)
    h, t0 = system.step_size, system.start_time
    for step in range(system.steps):
        t = t0 + step * h
        for k, (set_real, do_step, get_real, comp, in_vrs, in_values, out_vrs, out_values) in enumerate(calls):
            start = time.perf_counter()
            if len(in_vrs):
                set_real(comp, in_vrs, len(in_vrs), in_values)
            do_step(comp, t, h, 1)
            if len(out_vrs):
                get_real(comp, out_vrs, len(out_vrs), out_values)
            spent[k] += time.perf_counter() - start
    kernel.close()
    total = sum(spent)
    return {name: x / total for name, x in zip(names, spent)}


def master_time(system_path, stop_time, events=None):
    """The master's wall time of the steps (its FMUs' instantiation and initialization left out, as the bare
    loop leaves them out), recording and statistics included."""
    system = load_system(system_path, stop_time=stop_time, events=events)
    with tempfile.TemporaryDirectory() as out:
        summary = run_system(system, out, warn=lambda m: None)
    return summary["wall_time_s"] - summary["initialization_s"]


def _sweep_cases(out, stop_time, n_heights=6, n_periods=4):
    """A 24-case grid of coupled_1dof (wave heights x periods), keyed as a sweep keys them."""
    from orchestrator.studies.engine import Case, assign_keys
    cases = [Case(str(SYSTEMS / "coupled_1dof.yaml"), {"wave.H": 0.25 + 0.35 * i, "wave.T": 1.5 + 0.7 * j}, "",
                  stop_time=stop_time) for i in range(n_heights) for j in range(n_periods)]
    assign_keys(cases)
    for k, case in enumerate(cases):
        case.out = str(Path(out) / ("case%02d" % k))
    return cases


def _local_cluster(workers):
    from orchestrator.studies.engine import local_cluster
    return local_cluster(workers)


def sweep_figures(stop_time):
    """(bare serial wall, engine wall on 1 worker, on 2 workers, cluster start-up, warm-up) of the 24-case sweep
    [s]. Each cluster first runs one case per worker, untimed (a worker's first case imports the orchestrator,
    fmpy and the FMUs' Python: a once-per-worker cost, given apart); the bare loop is warm in the same way."""
    from orchestrator.studies.engine import run_case, run_cases
    with tempfile.TemporaryDirectory() as d:
        cases = _sweep_cases(Path(d) / "bare", stop_time)
        run_case(_sweep_cases(Path(d) / "bare_warm", stop_time)[0])
        t0 = time.perf_counter()
        for case in cases:
            assert run_case(case)["status"] == "ok"
        bare = time.perf_counter() - t0
        walls = {}
        for workers in (1, 2):
            t0 = time.perf_counter()
            cluster = _local_cluster(workers)
            startup = time.perf_counter() - t0
            try:
                t0 = time.perf_counter()
                run_cases(_sweep_cases(Path(d) / ("warm%d" % workers), stop_time)[:workers],
                          scheduler=cluster.scheduler_address, log=lambda m: None)
                warm = time.perf_counter() - t0
                records, facts = run_cases(_sweep_cases(Path(d) / ("w%d" % workers), stop_time),
                                           scheduler=cluster.scheduler_address, log=lambda m: None)
                assert all(r["status"] == "ok" for r in records)
                walls[workers] = facts["wall_time_s"]
            finally:
                cluster.close()
    return bare, walls[1], walls[2], startup, warm


def _trivial(case):
    return {"key": case.key, "status": "ok", "summary": None, "run_dir": case.out}


def scheduler_throughput(n):
    """Trivial cases per second through the engine on a 2-worker local cluster (the ceiling of large sweeps)."""
    from orchestrator.studies.engine import Case, run_cases
    cluster = _local_cluster(2)
    try:
        with tempfile.TemporaryDirectory() as d:
            cases = [Case("", {"k": k}, str(Path(d) / str(k)), key="%016x" % k) for k in range(n)]
            _, facts = run_cases(cases, function=_trivial, scheduler=cluster.scheduler_address, log=lambda m: None)
    finally:
        cluster.close()
    return n / facts["wall_time_s"]


def bem_and_hydro_figures(stop_time):
    """(BEM solve times [s] of the shipped bodies, hydro_irregular simulated / wall time of the steps at its shipped
    step: the FMUs' instantiation left out, as for the devices)."""
    from orchestrator.hydro.bem import solve
    from orchestrator.hydro.body import load_body
    solves = {}
    for name in ("paper_cylinder", "sphere_r5"):
        dataset, wall = solve(load_body(REPO / "blocks" / "bodies" / ("%s.yaml" % name)), log=lambda m: None)
        solves[name] = (wall, dataset.attrs.get("wec_fmu_panels", 0))
    system = load_system(SYSTEMS / "hydro_irregular.yaml", stop_time=stop_time)
    with tempfile.TemporaryDirectory() as out:
        result = run_system(system, out, warn=lambda m: None)
    return solves, stop_time / (result["wall_time_s"] - result["initialization_s"])


def device_figures(stop_time):
    """{(system, step): simulated / wall time of the steps} for RM3 (WEC-Sim's case, WAMIT data) at 0.1 and 0.01 s,
    and for RM3 in an irregular sea (our solve) at 0.1 s; the FMUs' instantiation left out (initialization_s)."""
    figures = {}
    for name, step in (("rm3_wamit_regular", 0.1), ("rm3_wamit_regular", 0.01), ("rm3_irregular", 0.1)):
        system = load_system(SYSTEMS / ("%s.yaml" % name), stop_time=stop_time, step_size=step)
        with tempfile.TemporaryDirectory() as out:
            result = run_system(system, out, warn=lambda m: None)
        figures[(name, step)] = stop_time / (result["wall_time_s"] - result["initialization_s"])
    return figures


PEAK = """
import sys, tempfile
sys.path.insert(0, %r)
from orchestrator.cosim.system import load_system
from orchestrator.cosim.runner import run_system
s = load_system(%r, {"buoy.max_substep": %r}, stop_time=%r, step_size=%r)
with tempfile.TemporaryDirectory() as out:
    r = run_system(s, out, warn=lambda m: None)
    import os
    size = os.path.getsize(out + "/results.csv")
# VmHWM: this process image's peak (ru_maxrss would keep the forking parent's peak across exec)
peak = next(int(l.split()[1]) for l in open("/proc/self/status") if l.startswith("VmHWM:"))
print(peak, size, r["wall_time_s"])
"""


def peak_memory(stop_time, step):
    code = PEAK % (str(REPO), str(SYSTEMS / "paper_1dof.yaml"), step, stop_time, step)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    return int(out[0]) / 1024.0, int(out[1]) / 1e6, float(out[2])


def derivation_figures():
    from orchestrator.chains.chain import load_chain
    from orchestrator.chains.derive import check_regular, derive, generate_module
    rows = []
    for chain in sorted((REPO / "blocks" / "chains").glob("*.yaml")):
        t0 = time.perf_counter()
        der = derive(load_chain(chain))
        check_regular(der)
        generate_module(der)
        rows.append((chain.name, time.perf_counter() - t0))
    return rows


def hand_written_2dof():
    """D, C and dV/dq of the 2-DoF chain as one would type them (MODEL.md)."""
    def mass_matrix(q, p):
        z = q[1]
        m, inertia = p[0], p[2]
        return ((inertia + m * z * z, 0.0), (0.0, m))

    def coriolis_matrix(q, qd, p):
        z = q[1]
        omega, v = qd
        m = p[0]
        return ((m * z * v, m * z * omega), (-m * z * omega, 0.0))

    def potential_gradient(q, p):
        theta, z = q
        return (p[4] * theta, p[1] * z)
    return mass_matrix, coriolis_matrix, potential_gradient


def evaluations_per_second(functions, args_list, repeat=5, number=200000):
    import timeit
    rates = []
    for f, args in zip(functions, args_list):
        best = min(timeit.repeat(lambda f=f, args=args: f(*args), number=number, repeat=repeat))
        rates.append(number / best)
    return rates


def generated_vs_hand():
    from orchestrator.chains.derive import generated_module, load_generated
    with tempfile.TemporaryDirectory() as cache:
        spec, path, _ = generated_module(REPO / "blocks" / "chains" / "buoy2dof.yaml", cache)
        gen = load_generated(path)
    p = tuple(spec.parameters[n].start for n in gen.PARAMETERS)
    q, qd = (0.3, 1.2), (0.5, -0.7)
    hand = hand_written_2dof()
    args = [(q, p), (q, qd, p), (q, p)]
    for a, b in zip([gen.mass_matrix, gen.coriolis_matrix, gen.potential_gradient], hand):
        assert all(abs(x - y) < 1e-12 for x, y in zip(_flat(a(*args[hand.index(b)])), _flat(b(*args[hand.index(b)]))))
    rates_gen = evaluations_per_second([gen.mass_matrix, gen.coriolis_matrix, gen.potential_gradient], args)
    rates_hand = evaluations_per_second(list(hand), args)
    return rates_gen, rates_hand


def _flat(x):
    return [v for row in x for v in (row if isinstance(row, tuple) else (row,))]


def peers(stop_time):
    """Wall times of paper_2dof, 1 ms step, Jacobi with zero-order hold, in the three masters."""
    from orchestrator.interchange import export_ssp
    from orchestrator.interchange.peers import run_fmpy_ssp, run_libcosim
    system = load_system(SYSTEMS / "paper_2dof.yaml", stop_time=stop_time, algorithm="jacobi",
                         input_approximation="zoh")
    with tempfile.TemporaryDirectory() as d:
        ssp = export_ssp(system, Path(d) / "paper_2dof.ssp")
        ours = run_system(system, Path(d) / "ours", warn=lambda m: None)["wall_time_s"]
        final, cosim = run_libcosim(ssp, stop_time, 1e-3, ["buoy.z"])
        result, fmpy_wall = run_fmpy_ssp(ssp, stop_time, 1e-3)
    return ours, cosim, fmpy_wall


def instantiation_ms(fmu, repeat=20):
    """Mean wall time [ms] of fmi2Instantiate + setup + initialization + fmi2FreeInstance of an FMU, in fmpy."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu))
    folder = extract(str(fmu))
    walls = []
    for k in range(repeat):
        t0 = time.perf_counter()
        slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName="bench%d" % k)
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.terminate()
        slave.freeInstance()
        walls.append(time.perf_counter() - t0)
    return 1e3 * sorted(walls)[len(walls) // 2]


def c_target_figures(stop_time):
    """(instantiation [ms] of Rm3WamitDevice python/C, {system: (steps/s python, steps/s C)}, libcosim walls
    python/C)."""
    from orchestrator.interchange import export_ssp
    from orchestrator.interchange.peers import run_libcosim

    fmus = REPO / "fmus"
    inst = (instantiation_ms(fmus / "Rm3WamitDevice.fmu"), instantiation_ms(fmus / "c" / "Rm3WamitDevice.fmu"))
    rates = {}
    for name, stop in (("paper_2dof", stop_time), ("coupled_1dof", stop_time), ("buoy3dof", stop_time),
                       ("rm3_regular", 20 * stop_time), ("hydro_irregular", 10 * stop_time)):
        pair = []
        for kind in ("python", "c"):
            system = load_system(SYSTEMS / ("%s.yaml" % name), fmu_dir=kind, stop_time=stop)
            with tempfile.TemporaryDirectory() as out:
                summary = run_system(system, out, warn=lambda m: None)
            pair.append(summary["macro_steps"] / (summary["wall_time_s"] - summary["initialization_s"]))
        rates[name] = tuple(pair)
    cosim = []
    for kind in ("python", "c"):
        system = load_system(SYSTEMS / "paper_2dof.yaml", fmu_dir=kind, stop_time=stop_time, algorithm="jacobi",
                             input_approximation="zoh")
        with tempfile.TemporaryDirectory() as d:
            ssp = export_ssp(system, Path(d) / "paper_2dof.ssp")
            cosim.append(run_libcosim(ssp, stop_time, system.step_size, ["buoy.z"])[1])
    return inst, rates, tuple(cosim)


def first_hour():
    """(seconds of the paper's FMUs with the cylinder's BEM solve, seconds of `orchestrator paper`), each in a process of
    its own from an empty folder (no build/, no BEM cache), as `make run` runs them after the install."""
    import os
    with tempfile.TemporaryDirectory() as work:
        env = dict(os.environ, WEC_FMU_BEM_CACHE=str(Path(work) / "hydro"))
        command = [sys.executable, "-m", "orchestrator.cli"]
        sources = sorted(str(p) for p in (REPO / "blocks" / "chains").glob("*.yaml"))
        sources.append(str(REPO / "blocks" / "bodies" / "paper_cylinder.yaml"))
        t0 = time.perf_counter()
        subprocess.run(command + ["build", "--out", "fmus", *sources], cwd=work, env=env, check=True,
                       capture_output=True)
        t1 = time.perf_counter()
        subprocess.run(command + ["paper", "--out", "paper", "--fmus", "fmus"], cwd=work, env=env, check=True,
                       capture_output=True)
        return t1 - t0, time.perf_counter() - t1


def moved_dof_solves(names=("rm3", "oswec")):
    """{device: (s of every rigid-body DOF's solve, s of the moved DOFs' solve, largest |difference| / largest |value|
    over the moved DOFs' added mass, damping and excitation, and the same between two solves of every DOF: Capytaine's
    own repeatability, measured where the water is finite (its deep-water solves repeat to the last bit))}."""
    import math

    import numpy as np

    from orchestrator.devices import bem
    from orchestrator.devices.spec import load_device
    from orchestrator.hydro import bem as body_bem
    body_bem.PROGRESS_INTERVAL = 1e9  # the same chunks of frequencies in every solve

    def difference(a, b, dofs):
        worst = 0.0
        for var in ("added_mass", "radiation_damping", "excitation_force"):
            sel = {d: dofs for d in ("radiating_dof", "influenced_dof") if d in b[var].dims}
            x, y = a[var].sel(sel).values, b[var].sel(sel).values
            worst = max(worst, float(np.max(np.abs(x - y)) / np.max(np.abs(y))))
        return worst

    figures = {}
    for name in names:
        spec = load_device(REPO / "blocks" / "devices" / ("%s.yaml" % name))
        t0 = time.perf_counter()
        every = bem.solve(spec, log=lambda m: None, dofs=bem.all_dofs(spec))
        t1 = time.perf_counter()
        moved = bem.solve(spec, log=lambda m: None)
        t2 = time.perf_counter()
        dofs = [str(d) for d in moved.radiating_dof.values]
        again = 0.0
        if not math.isinf(spec.water_depth):
            again = difference(bem.solve(spec, log=lambda m: None, dofs=bem.all_dofs(spec)), every, dofs)
        figures[name] = (t1 - t0, t2 - t1, difference(moved, every, dofs), again)
    return figures


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="shorter runs (figures are noisier)")
    args = ap.parse_args()
    quick = args.quick
    report = {}

    print("(a) paper_2dof at a 1 ms step")
    sps, _ = steps_per_second(2.0 if quick else 10.0)
    report["paper_2dof_steps_per_second"] = sps
    print("    %.0f macro steps per second (3 FMUs per step)" % sps)

    print("(b) master overhead against the bare FMU calls (paper_2dof, same process)")
    T = 2.0 if quick else 10.0
    bare = bare_loop_time(SYSTEMS / "paper_2dof.yaml", T)
    full = master_time(SYSTEMS / "paper_2dof.yaml", T)
    plain = master_time(SYSTEMS / "paper_2dof.yaml", T, events="ignore")
    report["master_overhead_ratio"] = plain / bare
    report["master_with_event_rollback_ratio"] = full / bare
    print("    bare calls %.2f s, master %.2f s: ratio %.3f (target <= 1.3); with the buoy's state saved every "
          "step for steps split at impacts (the default, --events split) %.2f s: ratio %.3f"
          % (bare, plain, plain / bare, full, full / bare))

    print("(c) the sweep engine (Dask): 24 cases of coupled_1dof, bare in-process serial and on local clusters")
    T = 3.0 if quick else 10.0
    bare, one, two, startup, warm = sweep_figures(T)
    report["sweep_speedup_2_workers"] = bare / two
    report["sweep_overhead_per_case"] = (one - bare) / bare
    print("    %g s per case: bare serial %.1f s; engine on 1 worker %.1f s (overhead %.1f %% a case, target <= 5 %%); "
          "on 2 workers %.1f s: speed-up %.2f (target >= 1.8); not in these walls: cluster start-up %.1f s, each "
          "worker's first case (imports) %.1f s for 2 workers"
          % (T, bare, one, 100 * (one - bare) / bare, two, bare / two, startup, warm))
    n = 500 if quick else 2000
    rate = scheduler_throughput(n)
    report["scheduler_cases_per_second"] = rate
    print("    throughput of trivial cases: %.0f cases/s (%d cases, 2 workers)" % (rate, n))
    per_case = bare / 24
    print("    on paper, 10 000 cases of %.2f s each: time = 10 000 x %.2f s / workers + 10 000 / %.0f cases/s:"
          % (per_case, per_case, rate))
    for workers in (1, 2, 8, 32, 128, 512):
        print("      %4d workers: %8.0f s" % (workers, 10000 * per_case / workers + 10000 / rate))

    print("(g) hydrodynamics: BEM solves (Capytaine), hydro_irregular at its 10 ms step")
    solves, realtime = bem_and_hydro_figures(120.0 if quick else 600.0)
    for name, (seconds, panels) in solves.items():
        print("    BEM %-15s %5.1f s (%d panels, the body's whole frequency grid)" % (name, seconds, panels))
    report["bem_solve_s"] = {k: v[0] for k, v in solves.items()}
    report["hydro_irregular_realtime_factor"] = realtime
    print("    hydro_irregular: %.0f x real time (target >= 100: an hour of sea in <= 36 s)" % realtime)

    print("(h) devices: RM3 simulated over wall time (the steps; target >= 200 x at 0.1 s: an hour of sea in 18 s)")
    for (name, step), factor in device_figures(200.0 if quick else 1200.0).items():
        print("    %-18s at %5.3f s: %.0f x real time" % (name, step, factor))
        report["device_realtime_factor %s %g" % (name, step)] = factor

    print("(d) peak memory, paper_1dof at a 10 ms step (and RK4 sub-step), results streamed to disk")
    short = peak_memory(60.0, 0.01)
    long = peak_memory(600.0 if quick else 3600.0, 0.01)
    report["peak_memory_ratio"] = long[0] / short[0]
    print("    1 min: %.1f MB peak (CSV %.1f MB);  %s: %.1f MB peak (CSV %.1f MB, %.0f s): ratio %.3f (target <= 1.2)"
          % (short[0], short[1], "10 min" if quick else "1 h", long[0], long[1], long[2], long[0] / short[0]))

    print("(e) derivation, and generated against hand-written code (2-DoF)")
    for name, seconds in derivation_figures():
        print("    derive %-14s %.2f s (cached after the first build)" % (name, seconds))
    gen, hand = generated_vs_hand()
    for label, g, h in zip(("D", "C", "dV/dq"), gen, hand):
        print("    %-6s generated %9.0f /s, hand-written %9.0f /s: ratio %.2f (target >= 0.9)" % (label, g, h, g / h))
    report["generated_over_hand"] = [g / h for g, h in zip(gen, hand)]

    print("(f) paper_2dof, %g s at 1 ms, Jacobi with zero-order hold, in three masters" % (2.0 if quick else 10.0))
    ours, cosim, fmpy_wall = peers(2.0 if quick else 10.0)
    print("    orchestrator %.2f s (records 12 signals every 10 ms), libcosim %.2f s (no recording), "
          "fmpy SSP runner %.2f s (records every connector each step)" % (ours, cosim, fmpy_wall))
    print("    libcosim / orchestrator %.2f, fmpy / orchestrator %.2f (target: both > 1)"
          % (cosim / ours, fmpy_wall / ours))
    report["peers_over_orchestrator"] = {"libcosim": cosim / ours, "fmpy_ssp": fmpy_wall / ours}
    print("(i) C FMUs against Python FMUs (the same blocks; the same master)")
    inst, rates, cosim = c_target_figures(2.0 if quick else 10.0)
    print("    Rm3WamitDevice instantiate + initialize + free: Python %.1f ms, C %.3f ms: ratio %.0f"
          % (inst[0], inst[1], inst[0] / inst[1]))
    for name, (py, c) in rates.items():
        print("    %-15s Python FMUs %7.0f steps/s, C FMUs %7.0f steps/s: %.1f x (target >= 3)" % (name, py, c, c / py))
        report["c_over_python_steps %s" % name] = c / py
    print("    paper_2dof in libcosim (1 ms, Jacobi, hold): Python FMUs %.2f s, C FMUs %.2f s: %.1f x"
          % (cosim[0], cosim[1], cosim[0] / cosim[1]))
    report["c_instantiation_ratio"] = inst[0] / inst[1]
    report["c_over_python_libcosim"] = cosim[0] / cosim[1]

    print("(j) the first hour: make run's build and paper from an empty build folder (target: within 6 min)")
    build_s, paper_s = first_hour()
    print("    paper FMUs with the cylinder's BEM solve %.0f s, the paper's 42 runs %.0f s: %.0f s in all"
          % (build_s, paper_s, build_s + paper_s))
    report["first_hour_s"] = {"build": build_s, "paper": paper_s}

    print("(k) device BEM: the DOFs the joints move against every rigid-body DOF")
    for name, (every, moved, worst, again) in moved_dof_solves().items():
        print("    %-6s every DOF %5.1f s, moved DOFs %5.1f s (%.2f x); largest difference %.1e (two solves of every DOF: "
              "%.1e)" % (name, every, moved, every / moved, worst, again))
        report["moved_dof_solve %s" % name] = {"every_s": every, "moved_s": moved, "difference": worst,
                                               "repeat_difference": again}
    print("(l) RM3 moored by MoorDyn (rm3_moordyn_regular, dt 0.05 s, MoorDyn's dtM 0.5 ms: 100 sub-steps a step)")
    stop = 20.0 if quick else 100.0
    system = load_system(SYSTEMS / "rm3_moordyn_regular.yaml", stop_time=stop)
    wall = master_time(SYSTEMS / "rm3_moordyn_regular.yaml", stop)
    shares = step_shares(SYSTEMS / "rm3_moordyn_regular.yaml", stop)
    print("    %.0f steps/s (%.1f x real time); part of a step: %s" % (
        system.steps / wall, stop / wall, ", ".join("%s %.0f %%" % (n, 100 * x) for n, x in shares.items())))
    report["rm3_moordyn"] = {"steps_per_s": system.steps / wall, "shares": shares}
    compiled_loop_figures(quick, report)
    print(json.dumps(report, indent=1))


def _steps_per_second(name, stop, fmu_dir, kernel):
    system = load_system(SYSTEMS / ("%s.yaml" % name), fmu_dir=fmu_dir, stop_time=stop)
    with tempfile.TemporaryDirectory() as out:
        summary = run_system(system, out, warn=lambda m: None, kernel=kernel)
    assert summary["kernel"] == kernel
    return summary["macro_steps"] / (summary["wall_time_s"] - summary["initialization_s"])


def c_loop_times(name, stop, events=None):
    """(seconds of the compiled loop's C part, of the bare C loop) over the same steps of the same C FMUs, each from a
    freshly initialized kernel, no rows due."""
    import ctypes

    from orchestrator.cosim import compiled
    from orchestrator.ctarget.build import fmi_headers

    with tempfile.TemporaryDirectory() as d:
        bare_so = Path(d) / "bare.so"
        subprocess.run(["cc", "-O2", "-ffp-contract=off", "-fPIC", "-shared", "-I", str(fmi_headers()), "-o",
                        str(bare_so), str(REPO / "benchmarks" / "bare_loop.c"), "-lm"], check=True)
        bare = ctypes.CDLL(str(bare_so))
        bare.wec_bare.argtypes = [ctypes.POINTER(compiled._Loop), ctypes.c_long]
        times = []
        for which in ("compiled", "bare"):
            system = load_system(SYSTEMS / ("%s.yaml" % name), fmu_dir="c", stop_time=stop, events=events)
            kernel = Kernel(system, warn=lambda m: None)
            kernel.initialize()
            loop = compiled.CompiledLoop(kernel, system.steps + 1, system.steps + 1, 0, False, 1e30)
            t0 = time.perf_counter()
            if which == "compiled":
                while loop.step < system.steps:
                    assert loop.run(system.steps) == compiled.DONE
            else:
                assert bare.wec_bare(ctypes.byref(loop.loop), system.steps) == 0
            times.append(time.perf_counter() - t0)
            loop.close()
            kernel.close()
    return tuple(times)


def _matrix_wall(kernel, fmu_dir, out, args):
    import os

    env = dict(os.environ, WEC_FMU_KERNEL=kernel)
    command = [sys.executable, "-m", "orchestrator.cli", "power-matrix", str(SYSTEMS / "rm3_irregular.yaml"), *args,
               "--workers", "2", "--out", str(out)] + (["--fmus", fmu_dir] if fmu_dir else [])
    t0 = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True, env=env, cwd=REPO)
    return time.perf_counter() - t0


def compiled_loop_figures(quick, report):
    print("(m) the compiled loop (issue 27)")
    figures = {}
    for name, stop in (("rm3_regular", 400.0 if quick else 2000.0), ("hydro_irregular", 200.0 if quick else 1200.0)):
        before = _steps_per_second(name, stop, None, "python")
        c_python = _steps_per_second(name, stop, "c", "python")
        c_compiled = _steps_per_second(name, stop, "c", "compiled")
        figures[name] = {"python_fmus_python_loop": before, "c_fmus_python_loop": c_python,
                         "c_fmus_compiled_loop": c_compiled}
        print("    %-15s steps/s: Python FMUs + Python loop %.0f; C FMUs + Python loop %.0f; C FMUs + compiled %.0f "
              "(%.1f x the first, %.1f x the second; target >= 30 x the first)"
              % (name, before, c_python, c_compiled, c_compiled / before, c_compiled / c_python))
    rm3 = SYSTEMS / "rm3_regular.yaml"
    dt = load_system(rm3).step_size
    print("    RM3 real-time factor (C FMUs, compiled loop, dt %g s): %.0f x" % (
        dt, figures["rm3_regular"]["c_fmus_compiled_loop"] * dt))
    # (hydro_irregular's buoy has stops: with --events split the compiled loop saves the FMUs' states every step and
    # hands a step with a contact to Python; its C part alone is timed with the events ignored)
    for name, stop, events in (("rm3_regular", 400.0 if quick else 2000.0, None),
                               ("hydro_irregular", 200.0 if quick else 1200.0, "ignore")):
        loop, bare = c_loop_times(name, stop, events)
        steps = load_system(SYSTEMS / ("%s.yaml" % name), stop_time=stop).steps
        figures["c_loop %s %s" % (name, events or "split")] = {"compiled_us": 1e6 * loop / steps,
                                                             "bare_us": 1e6 * bare / steps}
        print("    %-15s%s the compiled loop's C part %.2f us a step, a bare C loop %.2f us: ratio %.2f (goal <= 2)"
              % (name, " (events ignored)" if events else "", 1e6 * loop / steps, 1e6 * bare / steps, loop / bare))
    bins = ["--hm0", "1:5:2", "--te", "6:14:4", "--duration", "400"] if quick else \
        ["--hm0", "0.5:9.5:1", "--te", "4:20:2", "--duration", "1200"]
    with tempfile.TemporaryDirectory() as d:
        if quick:
            matrix_before = _matrix_wall("python", None, Path(d) / "before", bins)
        after = _matrix_wall("compiled", "c", Path(d) / "after", bins)
        tuned_args = ["--hm0", "2:2:1", "--te", "8:10:2", "--duration", "400", "--optimize", "pto.c:1e5:1e7",
                      "--max-evaluations", "8"]
        tuned_before = _matrix_wall("python", None, Path(d) / "tuned_before", tuned_args)
        tuned_after = _matrix_wall("compiled", "c", Path(d) / "tuned_after", tuned_args)
    evaluations = 2 * 8
    figures["power_matrix_s"] = {"before": matrix_before if quick else 490.0, "after": after}
    figures["power_matrix_optimize_evaluations_per_s"] = {"before": evaluations / tuned_before,
                                                          "after": evaluations / tuned_after}
    print("    RM3's power matrix at PacWave (%s, 2 workers): %.1f s with the C FMUs and the compiled loop, %s"
          % (" ".join(bins), after, "%.1f s with the Python FMUs and loop (%.1f x)" % (matrix_before, matrix_before / after)
             if quick else "against 490 s measured with the Python FMUs and loop (README; %.0f x)" % (490.0 / after)))
    print("    power-matrix --optimize of RM3 (2 bins, 8 evaluations each, 400 s seas): %.2f evaluations/s with the "
          "Python FMUs and loop, %.2f with the C FMUs and the compiled loop (%.1f x)"
          % (evaluations / tuned_before, evaluations / tuned_after, tuned_before / tuned_after))
    report["compiled_loop"] = figures


if __name__ == "__main__":
    main()
