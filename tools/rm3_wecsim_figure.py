"""Draw docs/figures/rm3_vs_wecsim.png: RM3 in WEC-Sim's regular-wave regression case, ours (WAMIT data and our Capytaine
solve) against WEC-Sim's own output, and print the README's table (run after `make build`).

    .venv/bin/python tools/rm3_wecsim_figure.py
"""
import math
from pathlib import Path

import matplotlib
import numpy as np
import scipy.io

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from orchestrator import simulate  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
W = 2 * math.pi / 8.0


def amplitude(t, x):
    """|X| of x(t) = Re(X e^{i w t}) over the samples, by least squares."""
    c, s = np.linalg.lstsq(np.column_stack([np.cos(W * t), np.sin(W * t)]), x, rcond=None)[0]
    return abs(complex(c, s))


def main():
    out = scipy.io.loadmat(REPO / "blocks" / "devices" / "wecsim" / "rm3_regular_regression.mat", squeeze_me=True,
                           struct_as_record=False)["output"]
    t = out.bodies[0].time
    wecsim = {"float": out.bodies[0].position[:, 2] - out.bodies[0].position[0, 2],
              "spar": out.bodies[1].position[:, 2] - out.bodies[1].position[0, 2]}
    last = t >= 120.0
    rel = wecsim["float"] - wecsim["spar"]
    rows = [("WEC-Sim (WAMIT data)", amplitude(t[last], wecsim["float"][last]), amplitude(t[last], wecsim["spar"][last]),
             amplitude(t[last], rel[last]), 1.2e6 * np.mean(np.gradient(rel, t)[last] ** 2))]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True, layout="constrained")
    for k, body in enumerate(("float", "spar")):
        axes[k].plot(t, wecsim[body], "k-", lw=2.5, alpha=0.4, label="WEC-Sim")
    for system, label, style in (("rm3_wamit_regular", "wec-fmu, WAMIT data", "C0--"),
                                 ("rm3_regular", "wec-fmu, our Capytaine solve", "C1:")):
        r = simulate(REPO / "systems" / ("%s.yaml" % system))
        sel = r.time >= 120.0
        rows.append(("wec-fmu, " + label.split(", ")[1], amplitude(r.time[sel], r["device.float_heave"][sel]),
                     amplitude(r.time[sel], r["device.spar_heave"][sel]), amplitude(r.time[sel], r["device.stroke"][sel]),
                     r.summary["mean_power_W"]))
        for k, body in enumerate(("float", "spar")):
            axes[k].plot(r.time, r["device.%s_heave" % body], style, label=label)
    for k, body in enumerate(("float", "spar")):
        axes[k].set_ylabel("%s heave [m]" % body)
        axes[k].set_xlim(140, 200)
        axes[k].grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title("RM3, regular wave H = 2.5 m, T = 8 s, PTO 1.2e6 N.s/m (WEC-Sim's regression case)")
    fig.savefig(REPO / "docs" / "figures" / "rm3_vs_wecsim.png", dpi=100)
    ref = rows[0]
    print("| run | float heave [m] | spar heave [m] | relative heave [m] | mean PTO power [kW] |")
    print("|---|---|---|---|---|")
    for row in rows:
        cells = ["%.4g%s" % (x if i < 3 else x / 1e3, "" if row is ref else " (%+.1f %%)" % (100 * (x / ref[i + 1] - 1)))
                 for i, x in enumerate(row[1:])]
        print("| %s | %s |" % (row[0], " | ".join(cells)))


if __name__ == "__main__":
    main()
