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
_NUMBER = re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][-+]?\d+)?$")
MAX_BYTES = 256 * 1024 * 1024


def _numbers(path, n, text, count=None):
    """The fields of `text` (line n, 0-based) as finite numbers, `count` of them when given; one UserError naming the
    line and the field otherwise (WAMIT writes NaN, Infinity or **** where a value overflowed its format)."""
    fields = text.split()
    values = []
    for field in fields:
        if not _NUMBER.match(field):
            raise UserError(
                path,
                n + 1,
                "",
                "field %r is not a number (a value WAMIT could not write?): the data is not usable" % field,
            )
        values.append(float(field.replace("D", "E").replace("d", "e")))
    if not all(math.isfinite(v) for v in values):
        raise UserError(path, n + 1, "", "a value overflows a double: %s" % text.strip())
    if count is not None and len(values) != count:
        raise UserError(path, n + 1, "", "expected %d numbers, found %d: %s" % (count, len(values), text.strip()))
    return values


def _after(path, n, line, label, count):
    """The `count` numbers after `label` on line n (up to the next label of the same line)."""
    return _numbers(path, n, " ".join(line.partition(label)[2].split()[:count]), count)


def _positive(path, n, value, what):
    if not value > 0:
        raise UserError(path, n + 1, "", "%s = %g: it must be > 0" % (what, value))
    return value


def _rotational(i):
    """k of WAMIT's mode i (1-based, six a body): 0 for surge, sway, heave; 1 for roll, pitch, yaw."""
    return 1 if (i - 1) % 6 >= 3 else 0


def read_wamit_out(path, rho, body_names=None):
    """The added mass, radiation damping, hydrostatic stiffness and excitation of a WAMIT `.out` file as an
    xarray Dataset with Capytaine's names and dimensions (omega [rad/s], radiating_dof, influenced_dof, and
    `excitation_force` complex over omega, wave_direction, influenced_dof), dimensional in SI units for water of
    density rho [kg/m3]; dofs named `<body>__<Mode>` as Capytaine names them (body_names: one a body, default
    body1, body2, ...). Every field is read strictly (a number, or an error naming the line), every frequency must
    have the blocks the first has, and the data must make physical sense (g, the length scale, the volumes and the
    periods positive, the heave stiffness not negative, an infinite-frequency block): a UserError names the line."""
    import xarray as xr

    from ..yamlio import check_regular

    path = Path(path)
    check_regular(path, MAX_BYTES, "the WAMIT output")
    if not (isinstance(rho, (int, float)) and math.isfinite(rho) and rho > 0):
        raise UserError(path, 0, "rho", "the water's density %r must be > 0" % (rho,))
    lines = path.read_text(errors="replace").splitlines()
    if not any("WAMIT" in line for line in lines[:40]):
        raise UserError(path, 1, "", "not a WAMIT output file (no WAMIT banner in its first lines)")
    g = length = depth = None
    bodies: list[dict] = []
    periods: list[tuple[float, int]] = []  # (omega, line of its block); omega 0 and inf for the limits
    for n, line in enumerate(lines):
        stripped = line.strip()
        if "Gravity:" in line and "Length scale:" in line:
            g = _positive(path, n, _after(path, n, line, "Gravity:", 1)[0], "gravity")
            length = _positive(path, n, _after(path, n, line, "Length scale:", 1)[0], "the length scale")
        elif stripped.startswith("Water depth:"):
            text = stripped.partition(":")[2].strip()
            if text.lower().startswith("infinite"):
                depth = math.inf
            else:
                depth = _positive(path, n, _numbers(path, n, text.split()[0] if text else "", 1)[0], "the water depth")
        elif stripped.startswith("Body number: N="):
            bodies.append({"C": {}, "volume": None, "line": n})
        elif stripped.startswith("Volumes (VOLX,VOLY,VOLZ):") and bodies:
            volumes = _numbers(path, n, stripped.partition(":")[2], 3)
            bodies[-1]["volume"] = _positive(path, n, volumes[2], "the displaced volume VOLZ")
        elif stripped.startswith(("C(3,3),C(3,4),C(3,5):", "C(4,4),C(4,5),C(4,6):", "C(5,5),C(5,6):")) and bodies:
            head, _, values = stripped.partition(":")
            pairs = re.findall(r"C\((\d),(\d)\)", head)
            for (i, j), value in zip(pairs, _numbers(path, n, values, len(pairs))):
                bodies[-1]["C"][(int(i), int(j))] = value
            if (3, 3) in bodies[-1]["C"] and bodies[-1]["C"][(3, 3)] < 0:
                raise UserError(
                    path, n + 1, "", "C(3,3) = %g < 0: the body would be unstable in heave" % bodies[-1]["C"][(3, 3)]
                )
        elif stripped.startswith("Wave period = infinite"):
            periods.append((0.0, n))
        elif stripped.startswith("Wave period = zero"):
            periods.append((math.inf, n))
        elif stripped.startswith("Wave period (sec) ="):
            text = stripped.partition("=")[2].split()
            period = _positive(path, n, _numbers(path, n, text[0] if text else "", 1)[0], "the wave period")
            periods.append((2 * math.pi / period, n))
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
        raise UserError(path, 0, "", "%d body names for the %d bodies of the file" % (len(names), len(bodies)))
    for body in bodies:
        if body["volume"] is not None:
            body["volume"] *= length**3
    dofs = ["%s__%s" % (b, mode) for b in names for mode in DOF_NAMES]
    blocks: dict = {}
    ends = [n for _, n in periods[1:]] + [len(lines)]
    for (omega, start), end in zip(periods, ends):
        if omega in blocks:
            raise UserError(
                path,
                start + 1,
                "",
                "a second block of omega = %.6g rad/s (the first at line %d)" % (omega, blocks[omega]["line"] + 1),
            )
        blocks[omega] = _block(path, lines, start, end, n_dof, omega)
    if math.inf not in blocks:
        raise UserError(
            path,
            len(lines),
            "",
            "no infinite-frequency block (Wave period = zero): the radiation memory needs A_inf; "
            "run WAMIT with the period 0 (IPER and PER = 0)",
        )
    omegas = sorted(w for w in blocks if 0 < w < math.inf)
    if not omegas:
        raise UserError(path, len(lines), "", "no block of a finite wave period")
    first = blocks[omegas[0]]
    for w in omegas[1:]:  # every frequency has the entries the first has
        for key in ("pairs", "modes"):
            missing = first[key] - blocks[w][key]
            if missing:
                raise UserError(
                    path,
                    blocks[w]["line"] + 1,
                    "",
                    "the block of omega = %.6g rad/s lacks %s %s (the file cut short "
                    "or edited?)"
                    % (
                        w,
                        "the added mass and damping of modes" if key == "pairs" else "the excitation of modes",
                        sorted(missing)[:4],
                    ),
                )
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
    """A, B and the complex excitation X (non-dimensional) of the period block lines[start:end], and which mode
    pairs and modes it gives. A data row (its first field a number) is read strictly: modes whole numbers within the
    bodies', every value a number."""
    A, B = np.zeros((n_dof, n_dof)), np.zeros((n_dof, n_dof))
    X = np.zeros(n_dof, dtype=complex)
    pairs: set = set()
    modes: set = set()
    section = None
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
        if not section or not line or line.split()[0] == "I":  # outside a table, blank, or the table's header
            continue
        values = _numbers(path, n, line, (4 if 0 < omega < math.inf else 3) if section == "AB" else 3)
        count = 2 if section == "AB" else 1
        if not all(v.is_integer() and 1 <= v <= n_dof for v in values[:count]):
            raise UserError(
                path,
                n + 1,
                "",
                "mode numbers %s are not whole numbers from 1 to %d (the bodies' modes)" % (values[:count], n_dof),
            )
        if section == "AB":
            i, j = int(values[0]) - 1, int(values[1]) - 1
            A[i, j] = values[2]
            if len(values) == 4:
                B[i, j] = values[3]
            pairs.add((i + 1, j + 1))
        else:
            i = int(values[0]) - 1
            if values[1] < 0:
                raise UserError(path, n + 1, "", "the excitation's modulus %g is negative" % values[1])
            X[i] = values[1] * np.exp(1j * math.radians(values[2]))
            modes.add(i + 1)
    if 0 < omega < math.inf and not (modes and pairs):
        raise UserError(
            path,
            start + 1,
            "",
            "the block of omega = %.6g rad/s is cut short (no %s)"
            % (omega, "added mass" if not pairs else "excitation"),
        )
    radiating = {i for i, _ in pairs} | {j for _, j in pairs}
    missing = sorted({(i, j) for i in radiating for j in radiating} - pairs)
    if missing or (0 < omega < math.inf and modes != radiating):
        raise UserError(
            path,
            start + 1,
            "",
            "the block of omega = %.6g rad/s is incomplete (the file cut short or edited?): %s"
            % (
                omega,
                "no added mass and damping of modes %s" % missing[:4]
                if missing
                else "the excitation of modes %s" % sorted(radiating ^ modes)[:6],
            ),
        )
    return {"A": A, "B": B, "X": X, "pairs": pairs, "modes": modes, "line": start}
