"""The paper's cylinder in the paper's model and with BEM hydrodynamics, in the waves of Table 4.

The time-domain runs (the paper's 1-DoF two-way system and `hydro_regular.yaml`, both with the paper's
generator and spring) give the heave amplitude and the mean power; a frequency-domain ladder shows what
makes them differ, by changing one thing at a time from the paper's model to the BEM one (the generator
linearized at z = 0: a force (N B0 l)^2 v / (R + R_load + i omega L))."""

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..cosim.outdir import clear_link
from ..resources import SYSTEMS

HYDRO_SYSTEM = "hydro_regular.yaml"
BODY = "paper_cylinder"


def shipped_fmu(name, fmu_dir=None):
    """A built FMU where the shipped systems find it (fmus/ beside systems/, else fmu_dir), as load_system does."""
    from ..errors import UserError

    for candidate in (SYSTEMS.parent / "fmus" / name, Path(fmu_dir or "fmus") / name):
        if candidate.is_file():
            return candidate
    raise UserError(
        Path(fmu_dir or "fmus") / name,
        0,
        "--fmus",
        "FMU not found (nor in %s); run `orchestrator build` or give --fmus DIR" % (SYSTEMS.parent / "fmus"),
    )


def fmu_start_values(fmu):
    """{parameter: start value as a float} of an FMU's numeric parameters (its defaults: one source of truth)."""
    from ..cosim.introspect import read_fmu_variables

    _, variables = read_fmu_variables(fmu)
    return {
        n: float(v.start)
        for n, v in variables.items()
        if v.causality == "parameter" and v.type in ("Real", "Integer") and v.start is not None
    }


class Ladder:
    """The heave response to a regular wave in the frequency domain, from the paper's model to the BEM model."""

    def __init__(self, fmu_dir, dataset):
        from ..hydro.bem import read_dataset

        self.paper = fmu_start_values(shipped_fmu("Buoy1DoF.fmu", fmu_dir))
        self.sine = fmu_start_values(shipped_fmu("SineWave.fmu", fmu_dir))
        self.gen = fmu_start_values(shipped_fmu("LinearGenerator.fmu", fmu_dir))
        ds = read_dataset(dataset)
        finite = np.isfinite(ds.omega.values)
        sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
        self.w = ds.omega.values[finite]
        self.A = ds.added_mass.sel(**sel).values[finite]
        self.B = ds.radiation_damping.sel(**sel).values[finite]
        X = np.conj(ds.excitation_force.sel(wave_direction=0.0, influenced_dof="Heave").values[finite])
        self.X_re, self.X_im = X.real, X.imag
        self.M = float(ds.inertia_matrix.sel(**sel))
        self.C = float(ds.hydrostatic_stiffness.sel(**sel))

    def generator_impedance(self, omega, R_load):
        """(F_pto / v [N.s/m] complex, i / v [A.s/m] complex) of the generator linearized at z = 0."""
        g = self.gen
        Nbl = g["N"] * g["B0"] * g["l"]
        Z = g["R"] + R_load + 1j * omega * g["L"]
        return Nbl * Nbl / Z, Nbl / Z

    def coefficients(self, H, T, R_load):
        """{name: value} at the wave's frequency: the two wave forces [N], A [kg], B [N.s/m], the generator's
        linearized damping [N.s/m]."""
        w = 2 * math.pi / T
        X = complex(np.interp(w, self.w, self.X_re), np.interp(w, self.w, self.X_im)) * H / 2
        return {
            "F_paper": self.sine["rho"] * self.sine["g"] * H * H / 8 * self.sine["width"],
            "X": X,
            "A": float(np.interp(w, self.w, self.A)),
            "B": float(np.interp(w, self.w, self.B)),
            "Z_pto": self.generator_impedance(w, R_load)[0],
        }

    def steps(self, H, T, R_load):
        """[(what changes, heave amplitude [m], mean load power [W])], one thing changed a row."""
        w = 2 * math.pi / T
        c = self.coefficients(H, T, R_load)
        Z_pto, i_per_v = self.generator_impedance(w, R_load)
        m, k, X = self.paper["m"], self.paper["k"], abs(c["X"])
        rows = []
        for what, force, mass, added, hydrostatic, radiation in (
            ("the paper's model: m = %.0f kg, spring k, force E_w x 1 m" % m, c["F_paper"], m, 0, 0, 0),
            ("the wave force from the BEM, abs(X(omega)) H / 2", X, m, 0, 0, 0),
            ("the mass of the floating body, M = %.0f kg" % self.M, X, self.M, 0, 0, 0),
            ("+ the added mass A(omega)", X, self.M, c["A"], 0, 0),
            ("+ the hydrostatic stiffness C_hs = %.4g N/m" % self.C, X, self.M, c["A"], self.C, 0),
            ("+ the radiation damping B(omega): the BEM model", X, self.M, c["A"], self.C, c["B"]),
        ):
            z = force / (-w * w * (mass + added) + 1j * w * (radiation + Z_pto) + hydrostatic + k)
            current = abs(i_per_v * 1j * w * z)
            rows.append((what, abs(z), 0.5 * R_load * current * current))
        return rows


def hydro_cases(out, heights, periods, stop_time, window, load_of, fmu_dir, first):
    """The BEM runs: hydro_regular.yaml in each wave of the grid, from rest and without ramp as the paper's,
    with the paper's spring k on the buoy."""
    from ..cosim.system import load_system
    from .engine import Case

    paper = load_system(SYSTEMS / "paper_1dof.yaml", fmu_dir=fmu_dir)  # finds the FMUs as every run does
    k = fmu_start_values(paper.components["buoy"].fmu)["k"]
    cases: list[Any] = []
    for H in heights:
        for T in periods:
            R_load = load_of(T)
            label = "bem_twoway_H%g_T%g" % (H, T)
            cases.append(
                Case(
                    str(SYSTEMS / HYDRO_SYSTEM),
                    {
                        "wave.H": H,
                        "wave.T": T,
                        "wave.phase": 0.0,
                        "wave.t_ramp": 0.0,
                        "buoy.k": k,
                        "generator.R_load": R_load,
                    },
                    str(Path(out) / "runs" / ("%03d_%s" % (first + len(cases), label))),
                    stop_time=stop_time,
                    window=window,
                    fmu_dir=fmu_dir,
                    labels={"model": "BEM", "coupling": "two-way", "H": H, "T": T, "phase": 0.0, "R_load": R_load},
                )
            )
    return cases


def heave_amplitude(result):
    """Half the peak-to-peak heave over the averaging window [m], from the run's results.csv."""
    from ..cosim.results import column, read_results

    _, data = read_results(Path(result["run_dir"]) / "results.csv")
    w0, w1 = result["power_window_s"]
    z = [x for t, x in zip(column(data, "time"), column(data, "buoy.z")) if w0 - 1e-9 <= t <= w1 + 1e-9]
    return 0.5 * (max(z) - min(z))


def comparison(results, out, heights, periods, fmu_dir, dataset):
    """(markdown section, figure file name): the table of the time-domain runs, the ladder, the figure."""
    pick = {(r["model"], r["coupling"], r["H"], r["T"]): r for r in results if r["phase"] == 0.0}
    ladder = Ladder(fmu_dir or "fmus", dataset)
    head = (
        "| H [m] | T [s] | paper one-way (Table 4) [W] | paper two-way [W] | BEM two-way [W] | "
        "paper two-way heave amplitude [m] | BEM heave amplitude [m] | BEM stop contacts |"
    )
    lines = [head, "|---|---|---|---|---|---|---|---|"]
    rows = []
    for H in heights:
        for T in periods:
            one, two, bem = (
                pick[(m, c, H, T)] for m, c in (("1-DoF", "one-way"), ("1-DoF", "two-way"), ("BEM", "two-way"))
            )
            a_two, a_bem = heave_amplitude(two), heave_amplitude(bem)
            rows.append((H, T, two["mean_power_W"], bem["mean_power_W"], a_two, a_bem))
            lines.append(
                "| %g | %g | %.4g | %.4g | %.4g | %.3g | %.3g | %d |"
                % (
                    H,
                    T,
                    one["mean_power_W"],
                    two["mean_power_W"],
                    bem["mean_power_W"],
                    a_two,
                    a_bem,
                    bem.get("stop_contacts", 0),
                )
            )
    H_mid = heights[len(heights) // 2]
    R_mid = {T: pick[("BEM", "two-way", H_mid, T)]["R_load"] for T in periods}
    ladder_lines = [
        "| step (H = %g m) | %s |"
        % (H_mid, " | ".join("T = %g s: amplitude [m] | T = %g s: power [W]" % (T, T) for T in periods)),
        "|---|" + "---|---|" * len(periods),
    ]
    columns = [ladder.steps(H_mid, T, R_mid[T]) for T in periods]
    for k in range(len(columns[0])):
        ladder_lines.append(
            "| %s | %s |" % (columns[0][k][0], " | ".join("%.3g | %.4g" % (col[k][1], col[k][2]) for col in columns))
        )
    coefficient_lines = [
        "| T [s] | E_w x 1 m [N] | abs(X) H / 2 [N] | A(omega) [kg] | B(omega) [N.s/m] | "
        "generator, linearized: Re(F_pto / v) [N.s/m] |",
        "|---|---|---|---|---|---|",
    ]
    for T in periods:
        c = ladder.coefficients(H_mid, T, R_mid[T])
        coefficient_lines.append(
            "| %g | %.4g | %.4g | %.4g | %.4g | %.4g |"
            % (T, c["F_paper"], abs(c["X"]), c["A"], c["B"], c["Z_pto"].real)
        )
    figure = _plot(results, pick, rows, out, heights, periods)
    static = ladder.C * H_mid / 2
    text = "\n".join(
        [
            "## The paper's model against BEM hydrodynamics",
            "",
            "The paper's cylinder (r = 2.5 m, h = 0.5 m) in the waves of Table 4, two-way with the same generator and "
            "spring k = %g N/m, from rest and with no ramp: in the paper's model (m = %g kg, the force E_w x 1 m) and "
            "with the BEM hydrodynamics of blocks/bodies/paper_cylinder.yaml (Capytaine: floating at half its height, "
            "M = %.0f kg; added mass, hydrostatic stiffness, radiation memory, the excitation force of the wave). Heave "
            "amplitude: half the peak-to-peak of z over the averaging window."
            % (ladder.paper["k"], ladder.paper["m"], ladder.M),
            "",
            "\n".join(lines),
            "",
            "What makes them differ, in the frequency domain (steady state, the generator linearized at z = 0 as the "
            "force (N B0 l)^2 v / (R + R_load + i omega L)), one change a row from the paper's model to the BEM one. "
            "The time-domain values differ from the last row by the generator's flux B(z) = B0 - a z^2, the travel "
            "limit and, for the paper's undamped buoy, the free oscillation that never dies out:",
            "",
            "\n".join(ladder_lines),
            "",
            "The coefficients at H = %g m:" % H_mid,
            "",
            "\n".join(coefficient_lines),
            "",
            "The wave force differs first: the paper's E_w x 1 m grows as H^2, the BEM excitation as H; for a wave "
            "long against the body it tends to the hydrostatic force C_hs H / 2 = %.4g N (H = %g m), for a short one "
            "it falls as the pressure decays with depth and across the body. The hydrostatic stiffness C_hs = %.4g N/m "
            "dwarfs the paper's spring, and the added mass exceeds the body's mass: the floating body's natural "
            "period is %s s, not the paper's %.3g s. Radiation damping takes energy out of the body at every "
            "frequency, so the motion stays bounded where the paper's undamped buoy beats."
            % (
                static,
                H_mid,
                ladder.C,
                _natural_periods(ladder),
                2 * math.pi * math.sqrt(ladder.paper["m"] / ladder.paper["k"]),
            ),
            "",
            "![paper against BEM](%s)" % figure,
        ]
    )
    return text, figure


def _natural_periods(ladder):
    """The heave natural period of the floating body with the paper's spring [s], where omega^2 (M + A(omega))
    = C_hs + k (the first crossing on the BEM grid, interpolated)."""
    f = ladder.w**2 * (ladder.M + ladder.A) - ladder.C - ladder.paper["k"]
    for i in range(len(f) - 1):
        if f[i] <= 0 < f[i + 1]:
            w = ladder.w[i] - f[i] * (ladder.w[i + 1] - ladder.w[i]) / (f[i + 1] - f[i])
            return "%.3g" % (2 * math.pi / w)
    return "beyond the BEM grid"


def _plot(results, pick, rows, out, heights, periods):
    from ..cosim.results import column, read_results
    from .plots import _pyplot

    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8), layout="constrained")
    H_mid, T_last = heights[len(heights) // 2], periods[-1]
    for model, style in (("1-DoF", "-"), ("BEM", "--")):
        r = pick[(model, "two-way", H_mid, T_last)]
        _, data = read_results(Path(r["run_dir"]) / "results.csv")
        t, z = column(data, "time"), column(data, "buoy.z")
        n = sum(1 for x in t if x <= 30.0 + 1e-9)
        axes[0].plot(t[:n], z[:n], style, lw=1.1, label="paper model" if model == "1-DoF" else "BEM hydrodynamics")
    axes[0].set_title("H = %g m, T = %g s, two-way" % (H_mid, T_last))
    axes[0].set_xlabel("time t [s]")
    axes[0].set_ylabel("heave z [m]")
    for ax, (index, label, unit) in zip(axes[1:], ((4, "heave amplitude", "m"), (2, "mean power", "W"))):
        for j, T in enumerate(periods):
            hs = [r[0] for r in rows if r[1] == T]
            ax.plot(hs, [r[index] for r in rows if r[1] == T], "o-", color="C%d" % j, label="paper, T = %g s" % T)
            ax.plot(hs, [r[index + 1] for r in rows if r[1] == T], "s--", color="C%d" % j, label="BEM, T = %g s" % T)
        ax.set_yscale("log")
        ax.set_xlabel("wave height H [m]")
        ax.set_ylabel("%s [%s]" % (label, unit))
        ax.set_title("%s, two-way" % label)
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("The paper's cylinder: the paper's model against BEM hydrodynamics (Capytaine)")
    name = "paper_vs_bem.png"
    fig.savefig(clear_link(Path(out) / name), dpi=110)
    plt.close(fig)
    return name
