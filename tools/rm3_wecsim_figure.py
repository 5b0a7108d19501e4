"""Draw docs/figures/rm3_vs_wecsim.png: RM3 in WEC-Sim's regular-wave regression case, ours (WAMIT data and our
Capytaine solve) against WEC-Sim's own output, and print the validation page's table (run after `make build`).

    .venv/bin/python tools/rm3_wecsim_figure.py

The tutorial docs/tutorials/rm3_wecsim.ipynb runs the same comparison with these functions.
"""
import math
from pathlib import Path

import numpy as np
import scipy.io

REPO = Path(__file__).resolve().parent.parent
W = 2 * math.pi / 8.0   # rad/s: the regression case's wave, T = 8 s
#: the regression case's PTO damping [N.s/m] and the start of the steady state we compare [s]
PTO_DAMPING, STEADY = 1.2e6, 120.0
#: our runs of the case: (system, label, line style)
OURS = (("rm3_wamit_regular", "wec-fmu, WAMIT data", "C0--"), ("rm3_regular", "wec-fmu, our Capytaine solve", "C1:"))


def amplitude(t, x):
    """|X| of x(t) = Re(X e^{i w t}) over the samples, by least squares."""
    c, s = np.linalg.lstsq(np.column_stack([np.cos(W * t), np.sin(W * t)]), x, rcond=None)[0]
    return abs(complex(c, s))


def wecsim():
    """WEC-Sim's regression output: (time [s], {body: heave [m] from its start})."""
    out = scipy.io.loadmat(REPO / "blocks" / "devices" / "wecsim" / "rm3_regular_regression.mat", squeeze_me=True,
                           struct_as_record=False)["output"]
    t = out.bodies[0].time
    return t, {"float": out.bodies[0].position[:, 2] - out.bodies[0].position[0, 2],
               "spar": out.bodies[1].position[:, 2] - out.bodies[1].position[0, 2]}


def rows(runs):
    """The table's rows (label, float, spar and relative heave amplitudes [m], mean PTO power [W]): WEC-Sim's, then
    each of ours; runs: {system name: its orchestrator.Result}."""
    t, heave = wecsim()
    last = t >= STEADY
    rel = heave["float"] - heave["spar"]
    table = [("WEC-Sim (WAMIT data)", amplitude(t[last], heave["float"][last]), amplitude(t[last], heave["spar"][last]),
              amplitude(t[last], rel[last]), PTO_DAMPING * np.mean(np.gradient(rel, t)[last] ** 2))]
    for system, label, _ in OURS:
        r = runs[system]
        sel = r.time >= STEADY
        table.append((label, amplitude(r.time[sel], r["device.float_heave"][sel]),
                      amplitude(r.time[sel], r["device.spar_heave"][sel]),
                      amplitude(r.time[sel], r["device.stroke"][sel]), r.summary["mean_power_W"]))
    return table


def markdown(table):
    """The rows as the validation page's table, each of ours with its difference from WEC-Sim's."""
    ref = table[0]
    lines = ["| run | float heave [m] | spar heave [m] | relative heave [m] | mean PTO power [kW] |",
             "|---|---|---|---|---|"]
    for row in table:
        cells = ["%.4g%s" % (x if i < 3 else x / 1e3, "" if row is ref else " (%+.1f %%)" % (100 * (x / ref[i + 1] - 1)))
                 for i, x in enumerate(row[1:])]
        lines.append("| %s | %s |" % (row[0], " | ".join(cells)))
    return "\n".join(lines)


def figure(runs):
    """The float's and the spar's heave, WEC-Sim's and ours, over the last 60 s."""
    import matplotlib.pyplot as plt

    t, heave = wecsim()
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True, layout="constrained")
    for k, body in enumerate(("float", "spar")):
        axes[k].plot(t, heave[body], "k-", lw=2.5, alpha=0.4, label="WEC-Sim")
        for system, label, style in OURS:
            axes[k].plot(runs[system].time, runs[system]["device.%s_heave" % body], style, label=label)
        axes[k].set_ylabel("%s heave [m]" % body)
        axes[k].set_xlim(140, 200)
        axes[k].grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title("RM3, regular wave H = 2.5 m, T = 8 s, PTO 1.2e6 N.s/m (WEC-Sim's regression case)")
    return fig


def main():
    import matplotlib

    matplotlib.use("Agg")
    from orchestrator import simulate

    runs = {system: simulate(REPO / "systems" / ("%s.yaml" % system), progress=False) for system, _, _ in OURS}
    figure(runs).savefig(REPO / "docs" / "figures" / "rm3_vs_wecsim.png", dpi=100)
    print(markdown(rows(runs)))


if __name__ == "__main__":
    main()
