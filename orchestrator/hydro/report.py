"""`orchestrator hydro --report DIR`: the body's BEM coefficients and radiation fit, drawn (PNG)."""

import math
from pathlib import Path

import numpy as np
from scipy.linalg import expm

from .bem import DOF_NAMES, read_dataset
from .radiation import fit_state_space, impulse_response

UNITS = {
    ("heave", "heave"): ("kg", "N.s/m", "N/m"),
    ("pitch", "pitch"): ("kg.m2", "N.m.s/rad", "N.m/m"),
    ("heave", "pitch"): ("kg.m", "N.s", "N/m"),
    ("pitch", "heave"): ("kg.m", "N.s", "N.m/m"),
}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_report(spec, dataset_path, out_dir):
    """PNGs of A(omega), B(omega), |X(omega)|, K(t) and the radiation fit; returns their paths."""
    plt = _pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ds = read_dataset(dataset_path)
    omega = ds.omega.values
    finite = np.isfinite(omega)
    w = omega[finite]
    pairs = [(a, b) for a in spec.dofs for b in spec.dofs if a == b]
    paths = []

    def save(fig, name):
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        paths.append(out / name)

    fig, axes = plt.subplots(2, len(pairs), figsize=(6.0 * len(pairs), 7.5), squeeze=False, layout="constrained")
    for k, (i, j) in enumerate(pairs):
        sel = {"influenced_dof": DOF_NAMES[i], "radiating_dof": DOF_NAMES[j]}
        A, B = ds.added_mass.sel(**sel).values, ds.radiation_damping.sel(**sel).values
        units = UNITS[(i, j)]
        axes[0][k].plot(w, A[finite], "o-", ms=3, label="A(omega)")
        axes[0][k].axhline(A[~finite][0], color="grey", ls="--", label="A_inf = %.4g %s" % (A[~finite][0], units[0]))
        axes[0][k].set_ylabel("added mass [%s]" % units[0])
        axes[1][k].plot(w, B[finite], "o-", ms=3, color="C1")
        axes[1][k].set_ylabel("radiation damping [%s]" % units[1])
        for ax in axes[:, k]:
            ax.set_xlabel("angular frequency omega [rad/s]")
            ax.grid(alpha=0.3)
        axes[0][k].set_title("%s: %s" % (spec.name, i))
        axes[0][k].legend(fontsize=8)
    save(fig, "%s_added_mass_damping.png" % spec.name)

    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    for dof in spec.dofs:
        X = ds.excitation_force.sel(wave_direction=0.0, influenced_dof=DOF_NAMES[dof]).values[finite]
        ax.plot(w, np.abs(X), "o-", ms=3, label="%s [%s]" % (dof, UNITS[(dof, dof)][2]))
    ax.set_xlabel("angular frequency omega [rad/s]")
    ax.set_ylabel("excitation per unit wave amplitude |X|")
    ax.set_title("%s: excitation (Froude-Krylov + diffraction), heading 0" % spec.name)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, "%s_excitation.png" % spec.name)

    fig, axes = plt.subplots(len(pairs), 3, figsize=(16, 4.4 * len(pairs)), squeeze=False, layout="constrained")
    for k, (i, j) in enumerate(pairs):
        sel = {"influenced_dof": DOF_NAMES[i], "radiating_dof": DOF_NAMES[j]}
        A, B = ds.added_mass.sel(**sel).values, ds.radiation_damping.sel(**sel).values
        A_inf = A[~finite][0]
        ss = fit_state_space(w, A[finite], B[finite], A_inf)
        fit = ss.response(w)
        units = UNITS[(i, j)]
        t = np.linspace(0.0, 6 * 2 * math.pi / w[np.argmax(B[finite])], 400)
        K = impulse_response(w, B[finite], t)
        K_ss = np.array([(ss.C @ expm(ss.A * x) @ ss.B).item() for x in t])
        axes[k][0].plot(t, K, label="K(t) from B(omega)")
        axes[k][0].plot(t, K_ss, "--", label="state space, order %d" % ss.order)
        axes[k][0].set_xlabel("time t [s]")
        axes[k][0].set_ylabel("impulse response K [%s/s]" % units[1])
        axes[k][1].plot(w, B[finite], "o", ms=3, label="BEM")
        axes[k][1].plot(w, fit.real, "-", label="fit (L2 error %.2f %%)" % (100 * ss.error_damping))
        axes[k][1].set_ylabel("radiation damping [%s]" % units[1])
        axes[k][2].plot(w, A[finite] - A_inf, "o", ms=3, label="BEM")
        axes[k][2].plot(w, fit.imag / w, "-", label="fit (L2 error %.2f %%)" % (100 * ss.error_added_mass))
        axes[k][2].set_ylabel("A(omega) - A_inf [%s]" % units[0])
        for ax in axes[k][1:]:
            ax.set_xlabel("angular frequency omega [rad/s]")
        for ax in axes[k]:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        axes[k][0].set_title("%s: %s radiation memory" % (spec.name, i))
    save(fig, "%s_radiation_fit.png" % spec.name)
    return paths
