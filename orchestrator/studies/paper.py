"""`orchestrator paper`: the paper's grid of runs, Figs 8-10 and Table 4, and a report that tells
what Table 4 depends on (the wave's phase, the one-way coupling)."""

import json
import logging
import math
from pathlib import Path
from typing import Any

from ..cosim.outdir import open_output, write_text
from ..errors import UserError
from ..resources import SYSTEMS

LOG = logging.getLogger(__name__)

#: model -> (one-way system, two-way system)
MODELS = {"1-DoF": ("paper_1dof.yaml", "coupled_1dof.yaml"), "2-DoF": ("paper_2dof.yaml", "coupled_2dof.yaml")}
FIGURES = {0.25: 8, 1.75: 9, 2.5: 10}  # wave height [m] -> figure number in the paper
PLOT_SPAN = 20.0  # s of each run shown in the figures
#: phases of the wave at t = 0 [rad] of the 1-DoF runs that show how Table 4 depends on it
PHASES = (0.0, math.pi / 4, math.pi / 2)

ASSUMPTIONS = [
    "Wave force, eq. (16): F(t) = E_w * width * sin(2 pi t / T + phase), E_w = rho g H^2 / 8, crest width 1 m "
    "(E_w [J/m2 = N/m] times a length is a force; the paper uses E_w itself as the amplitude), phase 0, no "
    "start-up ramp, from rest.",
    "Static buoyancy equals gravity; the dynamic buoyancy is part of the wave force: only the spring k "
    "restores the buoy (no hydrostatic stiffness, no radiation damping).",
    "Nothing damps the buoy, so the free oscillation at the natural period 2 pi sqrt(m/k) = 0.993 s "
    "started at t = 0 never dies out: the motion and the power beat between the wave and natural periods, "
    "and the mean power depends on the wave's phase at t = 0 (table below).",
    "One-way coupling as in the paper: the generator sees the buoy's z and v; its reaction force is not "
    "fed back, so nothing takes the generator's energy out of the buoy (Table 4 two-way feeds it back).",
    "Flux density B(z) = B0 - a z^2 with B0 = 0.75 T and a = B0 / z_max^2 = 0.1875 T/m2 (the paper gives "
    "no curvature): B falls to zero at the end of the travel.",
    "Travel limit |z| <= z_max = 2 m: an inelastic hard stop (rate zeroed at contact, joint held while the "
    "net force pushes outward), located inside the step; contacts are counted, and the master splits its "
    "step at each contact.",
    "2-DoF: pitch inertia I = m (3 r^2 + h^2) / 12 = 395.8 kg m2 (solid cylinder about a diameter); the "
    "external torque is tau = lever * F with lever = 0.5 m (the paper gives no size); no pitch restoring "
    "moment, so the buoy turns and the centrifugal term m z omega^2 softens the spring.",
    "Load resistance: the paper's R_load = 1.317 ohm (T = 3.5 s) and 2.4606 ohm (T = 1.5 s); both fit "
    "R_load = omega L + 10 R (1.3117 and 2.4606), which --load-rule uses instead.",
    "Mean power is the energy delivered to the load over the averaging window divided by its length.",
]


def _unique(values, option, log=LOG.info):
    """The values in order, each once (duplicates merged and said: a grid has one cell per value); two
    values the tables would print alike (%g) are refused."""
    out: list[Any] = []
    shown: dict[str, Any] = {}
    for v in values:
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise UserError(option, 0, "", "%r is not a positive number" % (v,))
        if v in out:
            log("paper: %s %g given twice: run once" % (option, v))
            continue
        if "%g" % v in shown:
            raise UserError(
                option,
                0,
                "",
                "%r and %r both print as %g in the tables and folder names; give "
                "values that differ in their first 6 digits" % (shown["%g" % v], v, v),
            )
        shown["%g" % v] = v
        out.append(v)
    return out


def grid(out, heights, periods, stop_time, step_size, load_rule, fmu_dir=None):
    """The runs: every model one-way (Table 4 as the paper defines it) and two-way, the 1-DoF one-way runs again
    at other phases of the wave, and the BEM runs of the same waves. Each run's folder is numbered."""
    from orchestrator.blocks.wecphys.generator import paper_load, paper_load_rule

    from .engine import Case
    from .paper_hydro import hydro_cases

    if not stop_time > 0 or not step_size > 0:
        raise UserError("--stop-time" if not stop_time > 0 else "--step-size", 0, "", "must be > 0")
    window = (min(10.0, 0.5 * stop_time), stop_time)

    def load_of(T):
        return paper_load_rule(T, 0.045, 0.48) if load_rule else paper_load(T)

    cases: list[Any] = []
    for H in heights:
        for T in periods:
            R_load = load_of(T)
            for model, files in MODELS.items():
                for coupling, phases in (
                    ("one-way", PHASES if model == "1-DoF" else PHASES[:1]),
                    ("two-way", PHASES[:1]),
                ):
                    for phase in phases:
                        label = "%s_%s_H%g_T%g%s" % (
                            model.replace("-", "").lower(),
                            coupling.replace("-", ""),
                            H,
                            T,
                            "_phase%.4g" % phase if phase else "",
                        )
                        cases.append(
                            Case(
                                str(SYSTEMS / files[coupling == "two-way"]),
                                {"wave.H": H, "wave.T": T, "wave.phase": phase, "generator.R_load": R_load},
                                str(Path(out) / "runs" / ("%03d_%s" % (len(cases), label))),
                                stop_time=stop_time,
                                step_size=step_size,
                                window=window,
                                fmu_dir=fmu_dir,
                                labels={
                                    "model": model,
                                    "coupling": coupling,
                                    "H": H,
                                    "T": T,
                                    "phase": phase,
                                    "R_load": R_load,
                                },
                            )
                        )
    cases += hydro_cases(out, heights, periods, stop_time, window, load_of, fmu_dir, len(cases))
    return cases


def results_of(cases, records):
    """The runs' summaries with the case's labels and folder; RunError naming the runs that failed."""
    from ..errors import RunError

    failed = [
        "%s (%s): %s" % (Path(c.out).name, c.system, r["error"]) for c, r in zip(cases, records) if r["status"] != "ok"
    ]
    if failed:
        raise RunError("%d of %d runs failed: %s" % (len(failed), len(cases), "; ".join(failed)))
    return [dict(r["summary"], **c.labels, run_dir=c.out) for c, r in zip(cases, records)]


def wave_work(result):
    """The work the wave does on the buoy over the run [J]: its force, and its torque on a pitching buoy."""
    e = result["energy_totals_J"]
    return e.get("buoy.W_F_wave", e.get("buoy.W_F_exc", 0.0)) + e.get("buoy.W_tau_wave", 0.0)


def _pick(results, **match):
    return next(r for r in results if all(r[k] == v for k, v in match.items()))


def _table(results, heights, periods, coupling, note):
    head = ["H [m]"] + ["%s, T = %g s [W]" % (m, T) for T in periods for m in MODELS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for H in heights:
        cells = ["%g" % H]
        for T in periods:
            for m in MODELS:
                r = _pick(results, H=H, T=T, model=m, coupling=coupling, phase=0.0)
                cells.append("%.4g%s" % (r["mean_power_W"], " *" if r.get("stop_contacts") else ""))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n\n" + note


def write_tables(results, out, heights, periods):
    """Table 4 (CSV with every run, and markdown one-way and two-way); returns the markdown tables."""
    rows = sorted(results, key=lambda r: (r["H"], r["T"], r["model"], r["coupling"], r["phase"]))
    with open_output(Path(out) / "table4_mean_power.csv") as f:
        f.write(
            "H [m],T [s],model,coupling,phase [rad],R_load [ohm],mean power [W],max |z| [m],stop contacts,"
            "wave work on the buoy [J],load energy [J],window start [s],window end [s],breaking wave\n"
        )
        for r in rows:
            e = r["energy_totals_J"]
            f.write(
                "%g,%g,%s,%s,%.6g,%r,%.6g,%.6g,%d,%.6g,%.6g,%g,%g,%s\n"
                % (
                    r["H"],
                    r["T"],
                    r["model"],
                    r["coupling"],
                    r["phase"],
                    r["R_load"],
                    r["mean_power_W"],
                    r["max_abs_displacement_m"],
                    r.get("stop_contacts", 0),
                    wave_work(r),
                    e["generator.E"],
                    r["power_window_s"][0],
                    r["power_window_s"][1],
                    "yes" if any("break" in w for w in r["warnings"]) else "no",
                )
            )
    star = "`*`: the buoy reached its travel limit (stop contacts) in that run."
    one = _table(results, heights, periods, "one-way", star)
    two = _table(results, heights, periods, "two-way", star)
    write_text(
        Path(out) / "table4_mean_power.md",
        "# Table 4 counterpart: mean expected power\n\nOne-way, as the paper defines it:\n\n%s\n\n"
        "Two-way (the generator's reaction fed back to the buoy):\n\n%s\n" % (one, two),
    )
    return one, two


def _phase_table(results, heights, periods):
    head = ["H [m]", "T [s]"] + ["phase %.4g rad [W]" % p for p in PHASES] + ["max / min"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for H in heights:
        for T in periods:
            powers = [
                _pick(results, H=H, T=T, model="1-DoF", coupling="one-way", phase=p)["mean_power_W"] for p in PHASES
            ]
            lines.append(
                "| %g | %g | %s | %.3g |" % (H, T, " | ".join("%.4g" % w for w in powers), max(powers) / min(powers))
            )
    return "\n".join(lines)


def _energy_table(results):
    lines = [
        "| model | coupling | H [m] | T [s] | wave work on the buoy [J] | load energy [J] | load / work |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in sorted(results, key=lambda r: (r["H"], r["T"], r["model"], r["coupling"])):
        if r["phase"]:
            continue
        work, load = wave_work(r), r["energy_totals_J"]["generator.E"]
        lines.append(
            "| %s | %s | %g | %g | %.4g | %.4g | %s |"
            % (r["model"], r["coupling"], r["H"], r["T"], work, load, "%.3g" % (load / work) if work > 0 else "-")
        )
    return "\n".join(lines)


def _pitch_figures(result, fmu_dir):
    """(final pitch, max m omega^2 / k) of a 2-DoF run as text, '-' for 1-DoF (m, k: the buoy FMU's)."""
    from ..cosim.results import column, read_results
    from .paper_hydro import fmu_start_values, shipped_fmu

    if result["model"] != "2-DoF":
        return "-", "-"
    buoy = fmu_start_values(shipped_fmu("Buoy2DoF.fmu", fmu_dir))
    m, k = buoy["m"], buoy["k"]
    _, data = read_results(Path(result["run_dir"]) / "results.csv")
    omega = column(data, "buoy.omega")
    return "%.4g" % column(data, "buoy.theta")[-1], "%.3g" % (m * max(w * w for w in omega) / k)


def write_report(results, out, tables, figures, facts, heights, periods, bem_section, fmu_dir):
    r0 = results[0]
    one = _pick(results, model="1-DoF", coupling="one-way", phase=0.0, H=heights[len(heights) // 2], T=periods[-1])
    phases = [
        _pick(results, model="1-DoF", coupling="one-way", phase=p, H=one["H"], T=one["T"])["mean_power_W"]
        for p in PHASES
    ]
    e = one["energy_totals_J"]
    lines = [
        "# Reproduction of the paper's power-buoy results",
        "",
        "Runs: %d (wave heights %s m x periods %s s x models 1-DoF, 2-DoF, one-way and two-way, and the 1-DoF "
        "one-way runs at %d phases of the wave), each %g s simulated at a communication step of %g s (%s, %s "
        "inputs), on Dask: %.1f s wall for the %d runs that ran (%d reused from an earlier run into this folder)."
        % (
            len(results),
            ", ".join("%g" % h for h in heights),
            ", ".join("%g" % t for t in periods),
            len(PHASES),
            r0["stop_time_s"],
            r0["step_size_s"],
            r0["algorithm"],
            r0["input_approximation"],
            facts["wall_time_s"],
            facts["cases_run"],
            facts["cases_reused"],
        ),
        "",
        "Averaging window of the mean power: [%g, %g] s." % tuple(r0["power_window_s"]),
        "",
        "## Table 4: mean expected power",
        "",
        "As the paper defines it (one-way: the generator's reaction force is not fed back to the buoy):",
        "",
        tables[0],
        "",
        "## What Table 4 depends on",
        "",
        "**The wave's phase at t = 0.** Nothing damps the paper's buoy, so the free oscillation at its natural "
        "period, started by the wave at t = 0, never dies out, and the mean power depends on how the wave "
        "starts: 1-DoF at H = %g m, T = %g s gives %s W for phases %s rad. Every 1-DoF run:"
        % (one["H"], one["T"], ", ".join("%.4g" % w for w in phases), ", ".join("%.4g" % p for p in PHASES)),
        "",
        _phase_table(results, heights, periods),
        "",
        "**The one-way coupling.** Without the generator's reaction force on the buoy, the load takes energy "
        "that the wave never put into the buoy: at H = %g m, T = %g s (1-DoF) the load receives %.4g J while "
        "the wave does %.4g J of work on the buoy over the %g s. So the paper's Table 4 is an upper "
        "estimate, not a power the device could deliver. Fed back (two-way), the books close: the load "
        "receives less than the wave's work."
        % (one["H"], one["T"], e["generator.E"], wave_work(one), r0["stop_time_s"]),
        "",
        _energy_table(results),
        "",
        "Table 4 two-way (the generator's reaction force fed back to the buoy):",
        "",
        tables[1],
        "",
        "## Figures 8-10: buoy displacement (first %g s, one-way, phase 0)" % PLOT_SPAN,
        "",
    ]
    lines += ["![%s](%s)" % (f, f) for f in figures]
    lines += ["", bem_section]
    lines += ["", "## Assumptions", ""] + ["- " + a for a in ASSUMPTIONS]
    warnings = sorted({w for r in results for w in r["warnings"]})
    if warnings:
        lines += ["", "## Warnings from the FMUs", ""] + ["- " + w for w in warnings]
    lines += [
        "",
        "## Runs",
        "",
        "The 2-DoF buoy turns (no pitch restoring moment): its pitch after the run and the largest "
        "centrifugal softening m omega^2 / k are listed; at 1 the spring no longer holds the buoy and "
        "it runs to its stop.",
        "",
        "| model | coupling | phase [rad] | H [m] | T [s] | R_load [ohm] | mean power [W] | max abs z [m] | "
        "stop contacts | final pitch [rad] | max m omega^2 / k | wall [s] | folder |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sorted(results, key=lambda r: (r["H"], r["T"], r["model"], r["coupling"], r["phase"])):
        pitch = _pitch_figures(r, fmu_dir)
        lines.append(
            "| %s | %s | %.4g | %g | %g | %.5g | %.5g | %.4g | %d | %s | %s | %.1f | %s |"
            % (
                r["model"],
                r["coupling"],
                r["phase"],
                r["H"],
                r["T"],
                r["R_load"],
                r["mean_power_W"],
                r["max_abs_displacement_m"],
                r.get("stop_contacts", 0),
                pitch[0],
                pitch[1],
                r["wall_time_s"],
                Path(r["run_dir"]).name,
            )
        )
    lines += ["", "Each run's signals are in runs/<folder>/results.csv and its summary in runs/<folder>/summary.json."]
    write_text(Path(out) / "report.md", "\n".join(lines) + "\n")


def reproduce(
    out,
    workers=None,
    scheduler=None,
    stop_time=60.0,
    step_size=1e-3,
    heights=(0.25, 1.75, 2.5),
    periods=(1.5, 3.5),
    load_rule=False,
    fmu_dir="fmus",
    log=LOG.info,
):
    """Run the grid on Dask (the sweep engine) and write the figures, the tables and the report into out."""
    from ..hydro.bem import hydro_dataset
    from ..hydro.body import load_body
    from ..resources import BODIES
    from .paper_hydro import BODY, comparison
    from .plots import plot_paper_figures, plot_table4
    from .sweep import run_study_cases

    out = Path(out)
    heights, periods = _unique(heights, "--heights", log), _unique(periods, "--periods", log)
    dataset, _ = hydro_dataset(load_body(BODIES / ("%s.yaml" % BODY)), log=log)
    cases = grid(out, heights, periods, stop_time, step_size, load_rule, fmu_dir)
    out.mkdir(parents=True, exist_ok=True)
    log(
        "paper: %d runs of %g s (the paper's models at a %g s step, the BEM model at its system's)"
        % (len(cases), stop_time, step_size)
    )
    records, facts = run_study_cases(cases, out, workers=workers, scheduler=scheduler, log=log)
    everything = results_of(cases, records)
    results = [r for r in everything if r["model"] in MODELS]
    figures = plot_paper_figures(results, out, heights, periods, PLOT_SPAN, FIGURES)
    figures.append(plot_table4(results, out, heights, periods, list(MODELS)))
    tables = write_tables(everything, out, heights, periods)
    bem_section, bem_figure = comparison(everything, out, heights, periods, fmu_dir, dataset)
    figures.append(bem_figure)
    write_report(results, out, tables, figures[:-1], facts, heights, periods, bem_section, fmu_dir)
    write_text(out / "summary.json", json.dumps(everything, indent=2) + "\n")
    log(
        "paper: %.1f s; Table 4 (one-way):\n%s\nwritten: %s/report.md, cases.csv, table4_mean_power.csv/.md, %s"
        % (facts["wall_time_s"], tables[0], out, ", ".join(figures))
    )
    return everything
