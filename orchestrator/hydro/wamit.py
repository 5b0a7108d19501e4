"""WAMIT output files (`.out`) read into the shape of a Capytaine dataset (xarray), so that BEM data solved
by WAMIT (WEC-Sim's RM3, `blocks/devices/wecsim/rm3.out`) can stand where our own Capytaine solves stand.

No maintained Python reader of WAMIT's `.out` exists (WEC-Sim's BEMIO is MATLAB), so this one follows WAMIT's
documented non-dimensionalisation (user manual, "Output"): with L the length scale, k = 0 for a translational
and 1 for a rotational mode,

    A_ij = Abar_ij rho L^(3 + k_i + k_j),   B_ij = Bbar_ij rho omega L^(3 + k_i + k_j),
    X_i  = Xbar_i rho g L^(2 + k_i) per metre of wave amplitude,   C_ij = Cbar_ij rho g L^(2 + k_i + k_j).

WAMIT's complex amplitudes go with exp(+i omega t), Capytaine's with exp(-i omega t): the excitation is
conjugated. rho is not in the file (the results are non-dimensional): the caller gives it.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from ..errors import UserError

DOF_NAMES = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
_FLOAT = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][-+]?\d+)?"
MAX_BYTES = 256 * 1024 * 1024


def _floats(text):
    return [float(x.replace("D", "E").replace("d", "e")) for x in re.findall(_FLOAT, text)]


def _rotational(i):
    """k of WAMIT's mode i (1-based, six a body): 0 for surge, sway, heave; 1 for roll, pitch, yaw."""
    return 1 if (i - 1) % 6 >= 3 else 0


def read_wamit_out(path, rho, body_names=None):
    """The added mass, radiation damping, hydrostatic stiffness and excitation of a WAMIT `.out` file as an
    xarray Dataset with Capytaine's names and dimensions (omega [rad/s], radiating_dof, influenced_dof, and
    `excitation_force` complex over omega, wave_direction, influenced_dof), dimensional in SI units for water of
    density rho [kg/m3]; dofs named `<body>__<Mode>` as Capytaine names them (body_names: one a body, default
    body1, body2, ...). A file cut short or not WAMIT's is a UserError naming the line."""
    import xarray as xr

    from ..yamlio import check_regular

    path = Path(path)
    check_regular(path, MAX_BYTES, "the WAMIT output")
    lines = path.read_text(errors="replace").splitlines()
    if not any("WAMIT" in line for line in lines[:40]):
        raise UserError(path, 1, "", "not a WAMIT output file (no WAMIT banner in its first lines)")
    g = length = depth = None
    bodies: list[dict] = []
    periods: list[tuple[float, int]] = []  # (omega, line of its block); omega 0 and inf for the limits
    for n, line in enumerate(lines):
        if "Gravity:" in line and "Length scale:" in line:
            g, length = _floats(line)[:2]
        elif line.strip().startswith("Water depth:"):
            depth = math.inf if "infinite" in line else _floats(line)[0]
        elif line.strip().startswith("Body number: N="):
            bodies.append({"C": {}, "volume": None})
        elif line.strip().startswith("Volumes (VOLX,VOLY,VOLZ):") and bodies:
            bodies[-1]["volume"] = _floats(line.partition(":")[2])[2] * length**3
        elif line.strip().startswith(("C(3,3),C(3,4),C(3,5):", "C(4,4),C(4,5),C(4,6):", "C(5,5),C(5,6):")) and bodies:
            head, _, values = line.partition(":")
            pairs = re.findall(r"C\((\d),(\d)\)", head)
            for (i, j), value in zip(pairs, _floats(values)):
                bodies[-1]["C"][(int(i), int(j))] = value
        elif line.strip().startswith("Wave period = infinite"):
            periods.append((0.0, n))
        elif line.strip().startswith("Wave period = zero"):
            periods.append((math.inf, n))
        elif line.strip().startswith("Wave period (sec) ="):
            periods.append((2 * math.pi / _floats(line.split("=")[1])[0], n))
    if g is None or length is None or depth is None or not bodies or not periods:
        raise UserError(
            path,
            len(lines),
            "",
            "cut short or not WAMIT's: no %s"
            % ", ".join(
                what
                for what, missing in (
                    ("gravity and length scale", g is None or length is None),
                    ("water depth", depth is None),
                    ("body", not bodies),
                    ("wave period", not periods),
                )
                if missing
            ),
        )
    n_dof = 6 * len(bodies)
    names = list(body_names or ["body%d" % (k + 1) for k in range(len(bodies))])
    if len(names) != len(bodies):
        raise ValueError("%d body names for the %d bodies of %s" % (len(names), len(bodies), path))
    dofs = ["%s__%s" % (b, mode) for b in names for mode in DOF_NAMES]
    blocks = {}
    ends = [n for _, n in periods[1:]] + [len(lines)]
    for (omega, start), end in zip(periods, ends):
        blocks[omega] = _block(path, lines, start, end, n_dof, omega)
    omegas = sorted(w for w in blocks if 0 < w < math.inf)
    k = np.array([_rotational(i + 1) for i in range(n_dof)])
    power = 3 + k[:, None] + k[None, :]
    scale = rho * length**power
    added = np.array([blocks[w]["A"] for w in omegas]) * scale
    damping = np.array([blocks[w]["B"] * w for w in omegas]) * scale
    force = np.array([blocks[w]["X"] for w in omegas]) * (rho * g * length ** (2 + k))
    stiffness = np.zeros((n_dof, n_dof))
    for b, body in enumerate(bodies):
        for (i, j), value in body["C"].items():
            i0, j0 = 6 * b + i - 1, 6 * b + j - 1
            stiffness[i0, j0] = stiffness[j0, i0] = value * rho * g * length ** (2 + k[i0] + k[j0])
    limits = {
        name: blocks[w]["A"] * scale
        for name, w in (("added_mass_zero", 0.0), ("added_mass_inf", math.inf))
        if w in blocks
    }
    dims = ("omega", "radiating_dof", "influenced_dof")
    data = {
        "added_mass": (dims, added, {"units": "kg, kg.m, kg.m2"}),
        "radiation_damping": (dims, damping, {"units": "N.s/m, N.s, N.m.s/rad"}),
        "hydrostatic_stiffness": (("influenced_dof", "radiating_dof"), stiffness, {"units": "N/m, N, N.m/rad"}),
        "excitation_force": (
            ("omega", "wave_direction", "influenced_dof"),
            np.conj(force)[:, None, :],
            {"units": "N/m, N.m/m (per metre of wave amplitude)"},
        ),
    }
    for name, value in limits.items():
        data[name] = (("radiating_dof", "influenced_dof"), value, {"units": "kg, kg.m, kg.m2"})
    return xr.Dataset(
        data,
        coords={
            "omega": ("omega", np.array(omegas), {"units": "rad/s"}),
            "radiating_dof": dofs,
            "influenced_dof": dofs,
            "wave_direction": [0.0],
            "rho": rho,
            "g": g,
            "water_depth": depth,
        },
        attrs={
            "source": "WAMIT output %s (read by orchestrator.hydro.wamit)" % path.name,
            **{"displaced_volume_m3 %s" % n: b["volume"] for n, b in zip(names, bodies) if b["volume"] is not None},
        },
    )


def _block(path, lines, start, end, n_dof, omega):
    """A, B and the complex excitation X (non-dimensional) of the period block lines[start:end]."""
    A, B = np.zeros((n_dof, n_dof)), np.zeros((n_dof, n_dof))
    X = np.zeros(n_dof, dtype=complex)
    section = None
    found_x = False
    for n in range(start, end):
        line = lines[n].strip()
        if line.startswith("ADDED-MASS"):
            section = "AB"
            continue
        if line.startswith("DIFFRACTION EXCITING"):
            section = "X"
            continue
        if line.startswith(("HASKIND", "RESPONSE", "FROUDE", "SCATTERING", "*****", "Wave Heading")) and section:
            if line.startswith(("HASKIND", "RESPONSE", "FROUDE", "SCATTERING")):
                section = None
            continue
        values = _floats(line) if section else []
        if section == "AB" and len(values) >= 3 and values[0].is_integer() and values[1].is_integer():
            i, j = int(values[0]) - 1, int(values[1]) - 1
            if not (0 <= i < n_dof and 0 <= j < n_dof):
                raise UserError(
                    path, n + 1, "", "mode %d, %d outside the %d modes of the bodies" % (i + 1, j + 1, n_dof)
                )
            A[i, j] = values[2]
            if len(values) >= 4:
                B[i, j] = values[3]
        elif section == "X" and len(values) == 3 and values[0].is_integer():
            i = int(values[0]) - 1
            if 0 <= i < n_dof:
                X[i] = values[1] * np.exp(1j * math.radians(values[2]))
                found_x = True
    if 0 < omega < math.inf and not (found_x and A.any()):
        raise UserError(
            path,
            start + 1,
            "",
            "the block of omega = %.6g rad/s is cut short (no %s)"
            % (omega, "added mass" if not A.any() else "excitation"),
        )
    return {"A": A, "B": B, "X": X}
