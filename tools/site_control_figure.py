"""Draw docs/cylinder_pacwave_control.png: the paper's cylinder at PacWave with the shipped generator, the best
passive damper per bin and reactive control per bin: capture-width ratio [%] against the energy period, one
panel per significant wave height; and print the README's table (AEP, mean power, capture-width ratios).

Run after the README's three power matrices and their `aep` (results/pacwave_{generator,passive,reactive} and
results/pacwave_{generator,passive,reactive}_aep):

    .venv/bin/python tools/site_control_figure.py
"""

import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
DIAMETER = 5.0  # m, the paper's cylinder
STUDIES = [("generator", "the shipped generator"), ("passive", "best passive damper per bin"),
           ("reactive", "reactive control per bin (no end-stop contact)")]


def rows(study):
    with open(REPO / "results" / ("pacwave_%s" % study) / "power_matrix.csv") as f:
        return list(csv.DictReader(f))


def main():
    tables = {name: rows(name) for name, _ in STUDIES}
    heights = sorted({float(r["Hm0_m"]) for r in tables["generator"]})
    fig, axes = plt.subplots(1, len(heights), figsize=(4 * len(heights), 3.6), sharey=True)
    for ax, hm0 in zip(axes, heights):
        for name, label in STUDIES:
            pick = sorted((float(r["Te_s"]), 100 * float(r["capture_length_m"]) / DIAMETER)
                          for r in tables[name] if float(r["Hm0_m"]) == hm0)
            ax.plot([te for te, _ in pick], [cwr for _, cwr in pick], "o-", label=label)
        ax.set_title("Hm0 = %g m" % hm0)
        ax.set_xlabel("energy period Te [s]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("capture-width ratio [%] (diameter 5 m)")
    axes[0].legend(fontsize=8)
    fig.suptitle("The paper's cylinder at PacWave (1995, 400 s seas): the PTO tuned per sea state")
    fig.tight_layout()
    out = REPO / "docs" / "cylinder_pacwave_control.png"
    fig.savefig(out, dpi=110)
    print("wrote %s" % out)
    print("| PTO | AEP [MWh/yr] | mean power [W] | capture-width ratio, Hm0 1 m: Te 6 s ... 14 s |")
    for name, label in STUDIES:
        aep = json.loads((REPO / "results" / ("pacwave_%s_aep" % name) / "aep.json").read_text())
        first = sorted((float(r["Te_s"]), 100 * float(r["capture_length_m"]) / DIAMETER)
                       for r in tables[name] if float(r["Hm0_m"]) == heights[0])
        print("| %s | %.1f | %.0f | %.1f %% ... %.1f %% |" % (label, aep["aep_MWh"], aep["mean_power_W"], first[0][1],
                                                            first[-1][1]))


if __name__ == "__main__":
    main()
