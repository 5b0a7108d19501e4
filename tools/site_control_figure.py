"""Draw docs/figures/cylinder_pacwave_control.png: the paper's cylinder at PacWave with the shipped generator, the best
passive damper per bin and reactive control per bin (kept off the end stops): capture-width ratio [%] against
the energy period, one panel per significant wave height; and print the README's table (AEP, mean power,
capture-width ratios). Where no reactive setting keeps the body off its stops, the bin has no reactive power;
"reactive, else passive" takes the best passive damper there (a controller chosen per sea state).

Run after the README's three power matrices (results/pacwave_{generator,passive,reactive}):

    .venv/bin/python tools/site_control_figure.py
"""

from pathlib import Path

import matplotlib
import numpy as np
import xarray as xr

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from orchestrator import annual_energy  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
SEA_STATES = REPO / "data" / "pacwave_1995_hindcast.csv"
DIAMETER = 5.0  # m, the paper's cylinder
LABELS = {
    "generator": "the shipped generator",
    "passive": "best passive damper per bin",
    "reactive": "reactive control per bin, off the end stops",
    "reactive, else passive": "reactive control per bin, else the best passive damper",
}


def matrices():
    """{strategy: its power matrix (xarray, Hm0 x Te)}: the three studies' and the reactive-else-passive one."""
    out = {name: xr.open_dataset(REPO / "results" / ("pacwave_%s" % name) / "power_matrix.nc").load()
           for name in ("generator", "passive", "reactive")}
    combined = out["passive"].copy()
    for key in ("mean_power_W", "capture_length_m"):
        combined[key] = out["reactive"][key].where(np.isfinite(out["reactive"][key]), out["passive"][key])
    out["reactive, else passive"] = combined
    return out


def main():
    pms = matrices()
    heights = pms["generator"].Hm0.values
    fig, axes = plt.subplots(1, len(heights), figsize=(4.2 * len(heights), 3.8), sharey=True)
    for ax, hm0 in zip(axes, heights):
        for name in ("generator", "passive", "reactive"):
            cwr = 100 * pms[name]["capture_length_m"].sel(Hm0=hm0).values / DIAMETER
            ax.plot(pms[name].Te.values, cwr, "o-", label=LABELS[name])
        ax.set_title("Hm0 = %g m" % hm0)
        ax.set_xlabel("energy period Te [s]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("capture-width ratio [%] (diameter 5 m)")
    axes[0].legend(fontsize=7)
    fig.suptitle("The paper's cylinder at PacWave (1995, 400 s seas): the PTO tuned per sea state")
    fig.tight_layout()
    out = REPO / "docs" / "figures" / "cylinder_pacwave_control.png"
    fig.savefig(out, dpi=110)
    print("wrote %s" % out)
    print("| PTO | AEP [MWh/yr] | mean power [W] | capture-width ratio, Hm0 1 m: Te 6 s ... 14 s |")
    print("|---|---|---|---|")
    for name, pm in pms.items():
        aep = annual_energy(pm, SEA_STATES)
        cwr = 100 * pm["capture_length_m"].sel(Hm0=heights[0]).values / DIAMETER
        print("| %s | %.1f | %.0f | %.1f %% ... %.1f %% |" % (LABELS[name], aep["aep_MWh"], aep["mean_power_W"],
                                                            cwr[0], cwr[-1]))


if __name__ == "__main__":
    main()
