"""Figures of the studies (matplotlib, Agg): laid out so that no legend or label overlaps another."""

from pathlib import Path

from ..cosim.outdir import clear_link


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_paper_figures(results, out, heights, periods, span, numbers):
    """The counterparts of the paper's Figs 8-10: buoy displacement of 1-DoF and 2-DoF (one-way, phase 0),
    one figure per wave height, one panel per period; returns the file names."""
    from ..cosim.results import column, read_results

    plt = _pyplot()
    names = []
    for H in heights:
        fig, axes = plt.subplots(
            1, len(periods), figsize=(6.2 * len(periods), 5.0), squeeze=False, layout="constrained"
        )
        for ax, T in zip(axes[0], periods):
            z_max = 2.0
            for r in results:
                if r["H"] == H and r["T"] == T and r["coupling"] == "one-way" and r["phase"] == 0.0:
                    _, data = read_results(Path(r["run_dir"]) / "results.csv")
                    t = column(data, "time")
                    n = sum(1 for x in t if x <= span + 1e-9)
                    one = r["model"] == "1-DoF"
                    ax.plot(
                        t[:n],
                        column(data, "buoy.z")[:n],
                        lw=1.0 if one else 1.4,
                        ls="-" if one else "--",
                        label="%s: max |z| %.2f m, %d contacts"
                        % (r["model"], r["max_abs_displacement_m"], r.get("stop_contacts", 0)),
                    )
            ax.axhline(z_max, color="grey", lw=0.7, ls=":", label="travel limit |z| = %g m" % z_max)
            ax.axhline(-z_max, color="grey", lw=0.7, ls=":")
            ax.set_title("H = %g m, T = %g s" % (H, T))
            ax.set_xlabel("time t [s]")
            ax.set_ylabel("buoy displacement z [m]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1, frameon=False)
        number = numbers.get(H)
        fig.suptitle(
            "%sbuoy displacement, 1-DoF and 2-DoF, H = %g m" % ("Fig. %d counterpart: " % number if number else "", H)
        )
        name = "fig%s_displacement_H%gm.png" % (number if number else "", H)
        fig.savefig(clear_link(Path(out) / name), dpi=110)
        plt.close(fig)
        names.append(name)
    return names


def plot_table4(results, out, heights, periods, models):
    """Table 4 as bars (log scale): one-way as the paper defines it, two-way hatched."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8.5, 4.8), layout="constrained")
    series = [(m, T, c) for T in periods for m in models for c in ("one-way", "two-way")]
    width = 0.8 / len(series)
    for k, (m, T, c) in enumerate(series):
        vals = [
            next(
                r["mean_power_W"]
                for r in results
                if r["H"] == H and r["T"] == T and r["model"] == m and r["coupling"] == c and r["phase"] == 0.0
            )
            for H in heights
        ]
        ax.bar(
            [i + k * width for i in range(len(heights))],
            vals,
            width,
            hatch="//" if c == "two-way" else None,
            color="C%d" % (k // 2),
            edgecolor="white" if c == "two-way" else None,
            label="%s, T = %g s, %s" % (m, T, c),
        )
    ax.set_xticks([i + 0.4 - width / 2 for i in range(len(heights))], ["H = %g m" % H for H in heights])
    ax.set_ylabel("mean power [W]")
    ax.set_yscale("log")
    ax.set_title("Table 4 counterpart: mean expected power")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.grid(alpha=0.3, axis="y")
    fig.savefig(clear_link(Path(out) / "table4_mean_power.png"), dpi=110)
    plt.close(fig)
    return "table4_mean_power.png"
