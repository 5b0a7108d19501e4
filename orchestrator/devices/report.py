"""`orchestrator hydro DEVICE.yaml --report DIR`: what the checks and the radiation fits of a device's BEM data
said (report.md) and its damping and fitted transfer functions drawn (radiation.png)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..hydro.radiation import TOLERANCE
from ..hydro.report import _pyplot
from .model import DeviceData


def _response(r, i, j, omegas):
    """K_ij(i omega) of the fitted MIMO state space (force on DOF i from the velocity of DOF j)."""
    A, B, C = r["A"], r["B"], r["C"]
    eye = np.eye(A.shape[0])
    return np.array([(C[i] @ np.linalg.solve(1j * w * eye - A, B[:, j])) for w in omegas])


def write_device_report(data: DeviceData, out_dir) -> list[Path]:
    """report.md (source, checks, fits with their errors) and radiation.png (B and the fit's Re K); their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        "# BEM data of device %s" % data.spec.name,
        "",
        "Source: %s." % data.source,
        "Moved body DOFs: %s; %d frequencies kept, %.3g to %.3g rad/s."
        % (", ".join(data.dofs), len(data.omegas), data.omegas[0], data.omegas[-1]),
        "",
        "## Checks",
        "",
        *(["- " + note for note in data.notes] or ["- nothing to report"]),
        "",
        "## Radiation fits (tolerance %g %% of B and of A - A_inf over each entry's band)" % (100 * TOLERANCE),
        "",
        "| entry | b2b | order | band end [rad/s] | error B [%] | error A - A_inf [%] |",
        "|---|---|---|---|---|---|",
    ]
    for b2b in data.radiation:
        for pair, (order, e_b, e_a, top) in data.radiation[b2b]["fits"].items():
            lines.append(
                "| %s | %s | %d | %.3g | %.2f | %.2f |"
                % (pair, "on" if b2b else "off", order, top, 100 * e_b, 100 * e_a)
            )
    lines += [
        "",
        "Passivity of the fitted state space (smallest eigenvalue of the Hermitian part of K(i omega) over the "
        "largest, over the band its fits cover; >= 0 is passive), %s."
        % "; ".join(
            "b2b %s: the fit alone %.3g, with the low-pass lift (up to %.2g of a DOF's largest radiation damping at zero "
            "frequency) %.3g"
            % ("on" if b2b else "off", float(r["passivity_of_the_fit"]), float(r["lift"]), float(r["passivity"]))
            for b2b, r in data.radiation.items()
        ),
    ]
    report = out / "report.md"
    report.write_text("\n".join(lines) + "\n")
    plt = _pyplot()
    m = len(data.dofs)
    fig, axes = plt.subplots(m, m, figsize=(5.0 * m, 3.6 * m), squeeze=False, layout="constrained")
    w = data.omegas
    for i in range(m):
        for j in range(m):
            ax = axes[i][j]
            ax.plot(w, data.damping[:, j, i], "k.", label="BEM B")
            b2b = data.spec.b2b
            label = "fit Re K (b2b %s)" % ("on" if b2b else "off")
            ax.plot(w, _response(data.radiation[b2b], i, j, w).real, "C0-", label=label)
            ax.set_title("%s <- %s" % (data.dofs[i], data.dofs[j]))
            ax.set_xlabel("omega [rad/s]")
            ax.set_ylabel("B [N.s/m, N.s, N.m.s/rad]")
            ax.grid(alpha=0.3)
    axes[0][0].legend()
    png = out / "radiation.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return [report, png]
