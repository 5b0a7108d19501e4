"""Draw docs/figures/rm3_moordyn.png: RM3 moored by MoorDyn in WEC-Sim's imported wave (systems/rm3_moordyn.yaml, 400 s):
the spar's surge (its drift) and pitch, the fairlead tensions of the three upper lines, the PTO's power; and print
the figures the README quotes (run after `make build`).

    .venv/bin/python tools/rm3_moordyn_figure.py
"""
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from orchestrator import simulate  # noqa: E402

REPO = Path(__file__).resolve().parent.parent


def main():
    result = simulate(REPO / "systems" / "rm3_moordyn.yaml", progress=False)
    t = result.time
    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True, layout="constrained")
    axes[0].plot(t, result["device.spar_surge"], label="spar surge")
    axes[0].set_ylabel("surge [m]")
    axes[1].plot(t, np.degrees(result["device.spar_pitch"]), label="spar pitch")
    axes[1].set_ylabel("pitch [deg]")
    for k in (4, 5, 6):
        axes[2].plot(t, result["mooring.T_B_%d" % k] / 1e3, label="line %d (to the spar)" % k)
    axes[2].set_ylabel("fairlead tension [kN]")
    axes[3].plot(t, result["pto.P"] / 1e3, label="PTO")
    axes[3].set_ylabel("power [kW]")
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right")
    axes[0].set_title("RM3 moored by MoorDyn in WEC-Sim's imported wave (systems/rm3_moordyn.yaml)")
    fig.savefig(REPO / "docs" / "figures" / "rm3_moordyn.png", dpi=90)
    late = t >= 200.0
    print("spar surge mean %.3f m (200-400 s), range %.3f to %.3f m" % (
        np.mean(result["device.spar_surge"][late]), result["device.spar_surge"].min(), result["device.spar_surge"].max()))
    print("spar pitch max |%.3f| deg" % np.degrees(np.abs(result["device.spar_pitch"]).max()))
    print("fairlead tensions %s kN (mean over 200-400 s), max %.1f kN" % (
        ", ".join("%.1f" % (np.mean(result["mooring.T_B_%d" % k][late]) / 1e3) for k in (4, 5, 6)),
        max(result["mooring.T_B_%d" % k].max() for k in (4, 5, 6)) / 1e3))
    print("PTO mean power %.1f kW over 200-400 s" % (np.mean(result["pto.P"][late]) / 1e3))


if __name__ == "__main__":
    main()
