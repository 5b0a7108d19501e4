"""`orchestrator paper`: the paper's grid of runs, Figs 8-10 and Table 4, and a report."""
import json
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from ..build import REPO

SYSTEMS = REPO / "systems"
MODELS = {"1-DoF": SYSTEMS / "paper_1dof.yaml", "2-DoF": SYSTEMS / "paper_2dof.yaml"}
FIGURES = {0.25: 8, 1.75: 9, 2.5: 10}   # wave height [m] -> figure number in the paper
PLOT_SPAN = 20.0  # s of each run shown in the figures

ASSUMPTIONS = [
    "Wave force, eq. (16): F(t) = E_w * A_ref * sin(2 pi t / T), E_w = rho g H^2 / 8, A_ref = 1 m2 "
    "(the paper uses E_w itself as the amplitude), no start-up ramp, from rest.",
    "Static buoyancy equals gravity; the dynamic buoyancy is part of the wave force: only the spring k "
    "restores the buoy (no hydrostatic stiffness, no radiation damping).",
    "Nothing damps the buoy, so the free oscillation at the natural period 2 pi sqrt(m/k) = 0.993 s "
    "started at t = 0 never dies out: the motion and the power beat between the wave and natural periods.",
    "One-way coupling as in the paper: the generator sees the buoy's z and v; its reaction force is not "
    "fed back (systems/coupled_1dof.yaml does feed it back).",
    "Flux density B(z) = B0 - a z^2 with B0 = 0.75 T and a = B0 / z_max^2 = 0.1875 T/m2 (the paper gives "
    "no curvature).",
    "Travel limit |z| <= z_max = 2 m: an inelastic hard stop (rate zeroed at contact, joint held while the "
    "net force pushes outward), located inside the step; contacts are counted.",
    "2-DoF: pitch inertia I = m (3 r^2 + h^2) / 12 = 395.8 kg m2 (solid cylinder about a diameter); the "
    "external torque is tau = lever * F with lever = 0.5 m (the paper gives no size); no pitch restoring "
    "moment, so the buoy turns and the centrifugal term m z omega^2 softens the spring.",
    "Load resistance: the paper's R_load = 1.317 ohm (T = 3.5 s) and 2.4606 ohm (T = 1.5 s); both fit "
    "R_load = omega L + 10 R (1.3117 and 2.4606), which --load-rule uses instead.",
    "Mean power is the energy delivered to the load over the averaging window divided by its length.",
]


def _job_name(model, H, T):
    return "%s_H%g_T%g" % (model.replace("-", "").lower(), H, T)


def run_job(job):
    """One run of the grid (in a worker process); returns its summary."""
    from ..cosim.master import run_system
    from ..cosim.system import load_system
    overrides = ["wave.H=%r" % job["H"], "wave.T=%r" % job["T"], "generator.R_load=%r" % job["R_load"]]
    system = load_system(job["system"], overrides, stop_time=job["stop_time"], step_size=job["step_size"])
    if "window" in job:
        system.report["window"] = tuple(job["window"])
    result = run_system(system, job["out"], progress=None, log=lambda msg: None)
    result.update({k: job[k] for k in ("model", "H", "T", "R_load")})
    return result


def grid(out, heights, periods, stop_time, step_size, load_rule):
    from wecphys.generator import paper_load, paper_load_rule
    jobs = []
    window = (min(10.0, 0.5 * stop_time), stop_time)
    for H in heights:
        for T in periods:
            R_load = paper_load_rule(T, 0.045, 0.48) if load_rule else paper_load(T)
            for model, system in MODELS.items():
                jobs.append({"model": model, "H": H, "T": T, "R_load": R_load, "system": str(system),
                             "out": str(Path(out) / "runs" / _job_name(model, H, T)), "stop_time": stop_time,
                             "step_size": step_size, "window": window})
    return jobs


def _worker_context():
    """Workers forked from a clean server process that has loaded no FMU.

    forkserver (POSIX) gives fast starts and workers that leave with os._exit, which spares them
    the interpreter finalization with pythonfmu's libraries loaded (seen to corrupt the heap at
    exit now and then); elsewhere spawn.
    """
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(["orchestrator.cosim.master", "orchestrator.cosim.system"])
        return context
    return multiprocessing.get_context("spawn")


def run_grid(jobs, workers, log=print):
    """Run the jobs, in `workers` processes (1: in this process); results in job order."""
    results = [None] * len(jobs)
    t0 = time.perf_counter()

    def done(i, r):
        log("  [%d/%d] %s H = %g m, T = %g s: mean power %.4g W, max |z| %.3g m, %d stop contacts (%.1f s)"
            % (sum(x is not None for x in results), len(jobs), r["model"], r["H"], r["T"], r["mean_power_W"],
               r["max_abs_displacement_m"], r.get("stop_contacts", 0), r["wall_time_s"]))

    if workers <= 1:
        for i, job in enumerate(jobs):
            results[i] = run_job(job)
            done(i, results[i])
    else:
        # the slower 2-DoF runs first, so that no worker is left with a long run at the end
        by_cost = sorted(range(len(jobs)), key=lambda i: jobs[i]["model"] != "2-DoF")
        with ProcessPoolExecutor(max_workers=workers, mp_context=_worker_context()) as pool:
            futures = {pool.submit(run_job, jobs[i]): i for i in by_cost}
            for future in as_completed(futures):
                i = futures[future]
                results[i] = future.result()
                done(i, results[i])
    return results, time.perf_counter() - t0


def plot_figures(results, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from ..cosim.results import column, read_results

    paths = []
    heights = sorted({r["H"] for r in results})
    periods = sorted({r["T"] for r in results})
    for H in heights:
        fig, axes = plt.subplots(1, len(periods), figsize=(6 * len(periods), 4.6), squeeze=False)
        for ax, T in zip(axes[0], periods):
            for r in results:
                if r["H"] == H and r["T"] == T:
                    _, data = read_results(Path(r["run_dir"]) / "results.csv")
                    t = column(data, "time")
                    n = sum(1 for x in t if x <= PLOT_SPAN + 1e-9)
                    ax.plot(t[:n], column(data, "buoy.z")[:n], label="%s (max |z| %.2f m, %d contacts)"
                            % (r["model"], r["max_abs_displacement_m"], r.get("stop_contacts", 0)),
                            lw=1.0 if r["model"] == "1-DoF" else 1.4, ls="-" if r["model"] == "1-DoF" else "--")
            ax.axhline(2.0, color="grey", lw=0.6, ls=":")
            ax.axhline(-2.0, color="grey", lw=0.6, ls=":", label="travel limit |z| = 2 m")
            ax.set_title("H = %g m, T = %g s" % (H, T))
            ax.set_xlabel("time t [s]")
            ax.set_ylabel("buoy displacement z [m]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=3, frameon=False)
        number = FIGURES.get(H)
        fig.suptitle("%sbuoy displacement, 1-DoF and 2-DoF, H = %g m" % ("Fig. %d counterpart: " % number
                                                                        if number else "", H))
        fig.tight_layout()
        name = "fig%s_displacement_H%gm.png" % (number if number else "", H)
        fig.savefig(Path(out) / name, dpi=110)
        plt.close(fig)
        paths.append(name)

    fig, ax = plt.subplots(figsize=(7, 4))
    width = 0.8 / (len(periods) * 2)
    k = 0
    for T in periods:
        for model in MODELS:
            vals = [next(r["mean_power_W"] for r in results if r["H"] == H and r["T"] == T and r["model"] == model)
                    for H in heights]
            ax.bar([i + k * width for i in range(len(heights))], vals, width, label="%s, T = %g s" % (model, T))
            k += 1
    ax.set_xticks([i + 0.4 - width / 2 for i in range(len(heights))], ["H = %g m" % H for H in heights])
    ax.set_ylabel("mean power [W]")
    ax.set_yscale("log")
    ax.set_title("Table 4 counterpart: mean expected power")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(Path(out) / "table4_mean_power.png", dpi=110)
    plt.close(fig)
    return paths + ["table4_mean_power.png"]


def write_table(results, out):
    rows = sorted(results, key=lambda r: (r["H"], r["T"], r["model"]))
    with open(Path(out) / "table4_mean_power.csv", "w") as f:
        f.write("H [m],T [s],model,R_load [ohm],mean power [W],max |z| [m],stop contacts,"
                "window start [s],window end [s],breaking wave\n")
        for r in rows:
            f.write("%g,%g,%s,%r,%.6g,%.6g,%d,%g,%g,%s\n" % (
                r["H"], r["T"], r["model"], r["R_load"], r["mean_power_W"], r["max_abs_displacement_m"],
                r.get("stop_contacts", 0), r["power_window_s"][0], r["power_window_s"][1],
                "yes" if any("break" in w for w in r["warnings"]) else "no"))
    heights = sorted({r["H"] for r in results})
    periods = sorted({r["T"] for r in results})
    head = ["H [m]"] + ["%s, T = %g s [W]" % (m, T) for T in periods for m in MODELS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for H in heights:
        cells = ["%g" % H]
        for T in periods:
            for m in MODELS:
                r = next(x for x in results if x["H"] == H and x["T"] == T and x["model"] == m)
                cells.append("%.4g%s" % (r["mean_power_W"], " *" if r.get("stop_contacts") else ""))
        lines.append("| " + " | ".join(cells) + " |")
    table = "\n".join(lines)
    (Path(out) / "table4_mean_power.md").write_text(
        "# Table 4 counterpart: mean expected power\n\n" + table +
        "\n\n`*`: the buoy reached its travel limit (stop contacts) in that run.\n")
    return table


def _pitch_figures(result, m=250.0, k=10000.0):
    """(final pitch, max m omega^2 / k) of a 2-DoF run as text, '-' for 1-DoF."""
    from ..cosim.results import column, read_results
    if result["model"] != "2-DoF":
        return "-", "-"
    _, data = read_results(Path(result["run_dir"]) / "results.csv")
    omega = column(data, "buoy.omega")
    return "%.4g" % column(data, "buoy.theta")[-1], "%.3g" % (m * max(w * w for w in omega) / k)


def write_report(results, out, table, figures, wall, workers):
    r0 = results[0]
    lines = ["# Reproduction of the paper's power-buoy results", "",
             "Runs: %d (wave heights %s m x periods %s s x models 1-DoF, 2-DoF), each %g s simulated at a "
             "communication step of %g s (%s, %s inputs); %d worker processes, %.1f s wall in all."
             % (len(results), ", ".join("%g" % h for h in sorted({r["H"] for r in results})),
                ", ".join("%g" % t for t in sorted({r["T"] for r in results})), r0["stop_time_s"],
                r0["step_size_s"], r0["algorithm"], r0["input_approximation"], workers, wall), "",
             "Averaging window of the mean power: [%g, %g] s." % tuple(r0["power_window_s"]), "",
             "## Table 4: mean expected power", "", table, "",
             "`*`: the buoy reached its travel limit in that run.", "",
             "## Figures 8-10: buoy displacement (first %g s)" % PLOT_SPAN, ""]
    lines += ["![%s](%s)" % (f, f) for f in figures]
    lines += ["", "## Assumptions", ""] + ["- " + a for a in ASSUMPTIONS]
    warnings = sorted({w for r in results for w in r["warnings"]})
    if warnings:
        lines += ["", "## Warnings from the FMUs", ""] + ["- " + w for w in warnings]
    lines += ["", "## Runs", "",
              "The 2-DoF buoy turns (no pitch restoring moment): its pitch after the run and the largest "
              "centrifugal softening m omega^2 / k are listed; at 1 the spring no longer holds the buoy and "
              "it runs to its stop.", "",
              "| model | H [m] | T [s] | R_load [ohm] | mean power [W] | max abs z [m] | stop contacts | "
              "final pitch [rad] | max m omega^2 / k | wall [s] |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(results, key=lambda r: (r["H"], r["T"], r["model"])):
        pitch = _pitch_figures(r)
        lines.append("| %s | %g | %g | %.5g | %.5g | %.4g | %d | %s | %s | %.1f |" % (
            r["model"], r["H"], r["T"], r["R_load"], r["mean_power_W"], r["max_abs_displacement_m"],
            r.get("stop_contacts", 0), pitch[0], pitch[1], r["wall_time_s"]))
    lines += ["", "Each run's signals are in runs/<run>/results.csv and its summary in runs/<run>/summary.json."]
    (Path(out) / "report.md").write_text("\n".join(lines) + "\n")


def reproduce(out, workers=2, stop_time=60.0, step_size=1e-3, heights=(0.25, 1.75, 2.5), periods=(1.5, 3.5),
              load_rule=False, log=print):
    """Run the grid and write the figures, the table and the report into out."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = grid(out, heights, periods, stop_time, step_size, load_rule)
    log("paper: %d runs of %g s at a %g s step, %d workers" % (len(jobs), stop_time, step_size, workers))
    results, wall = run_grid(jobs, workers, log)
    for job, r in zip(jobs, results):
        r["run_dir"] = job["out"]
    figures = plot_figures(results, out)
    table = write_table(results, out)
    write_report(results, out, table, figures, wall, workers)
    (out / "summary.json").write_text(json.dumps(results, indent=2) + "\n")
    log("paper: %.1f s; Table 4:\n%s\nwritten: %s/report.md, table4_mean_power.csv/.md, %s"
        % (wall, table, out, ", ".join(figures)))
    return results
