"""What a body's FMUs carry: plain-Python data modules generated from its BEM dataset.

`<body>_model.py` is the buoy's dynamics in the form the chain integrator takes (wecphys.chain):
the Cummins equation (M + A_inf) q'' + F_rad + (C_hs + K) q = F_exc - F_pto - c q', with the
radiation state space. `<body>_excitation.py` holds X(omega) per dof for the wave FMUs, in the
e^{+i omega t} convention (the conjugate of Capytaine's). Both are data and `math`, nothing else:
at run time an FMU needs only the standard library.
"""

import logging
import math
import pprint
from dataclasses import dataclass, field

import numpy as np

from .bem import DOF_NAMES, read_dataset
from .radiation import data_warnings, fit_radiation, tolerance_notes

LOG = logging.getLogger(__name__)

#: per dof: (joint, rate, acceleration, start position, start rate, stiffness, damping, units, excitation
#: input, radiation output, description)
JOINTS = {
    "heave": (
        "z",
        "v",
        "a",
        "z0",
        "v0",
        "k",
        "c",
        ("m", "m/s", "m/s2", "N"),
        "F_exc",
        "F_rad",
        "Heave displacement from static equilibrium",
    ),
    "pitch": (
        "theta",
        "omega",
        "alpha",
        "theta0",
        "omega0",
        "k_theta",
        "c_theta",
        ("rad", "rad/s", "rad/s2", "N.m"),
        "M_exc",
        "M_rad",
        "Pitch angle about the centre of mass",
    ),
}
#: a radiation kernel smaller than this fraction of the largest is left out (zero by symmetry)
NEGLIGIBLE = 1e-6
#: the buoy's RK4 sub-step [s]: the body's modes and radiation poles are slow (|lambda h| < 0.1)
MAX_SUBSTEP = 0.01


@dataclass
class BodyData:
    """The numbers a body's FMUs carry, from its BEM dataset."""

    name: str
    dofs: list
    omegas: list  # rad/s, finite: the waves' band (a part of the BEM grid)
    mass_matrix: list  # M + A_inf, dofs x dofs [kg, kg.m2]
    rigid_mass: list  # M
    added_mass_inf: list  # A_inf
    stiffness: list  # C_hs
    radiation: dict  # A, B, C of x' = A x + B q', F_rad = C x
    fits: dict  # '(dof, dof)' -> (order, error of B, error of A - A_inf)
    excitation: dict  # dof -> [(re, im)] on omegas, e^{+i omega t}
    travel: float
    rho: float
    g: float
    water_depth: float  # m (inf: deep water)
    notes: list = field(default_factory=list)  # what the fit said
    warnings: list = field(default_factory=list)  # of that, what every run of its FMUs repeats (data_warnings)


def body_data(spec, dataset_path, log=LOG.warning):
    """BodyData of a BodySpec from its dataset (the radiation fit made here; its notes said through log)."""
    ds = read_dataset(dataset_path)
    names = [DOF_NAMES[d] for d in spec.dofs]
    omegas = ds.omega.values
    finite = np.isfinite(omegas)

    def matrix(var, sel=None):
        da = ds[var] if sel is None else ds[var].sel(**sel)
        return [[float(da.sel(influenced_dof=i, radiating_dof=j)) for j in names] for i in names]

    A_inf = matrix("added_mass", {"omega": math.inf})
    M = matrix("inertia_matrix")
    largest = float(np.max(np.abs(ds.radiation_damping.values[finite])))
    entries = []
    for r, j in enumerate(names):  # radiating (the velocity in)
        for c, i in enumerate(names):  # influenced (the force out)
            A = ds.added_mass.sel(radiating_dof=j, influenced_dof=i).values[finite]
            B = ds.radiation_damping.sel(radiating_dof=j, influenced_dof=i).values[finite]
            if np.max(np.abs(B)) >= NEGLIGIBLE * largest:
                entries.append((r, c, omegas[finite], A, B, A_inf[c][r]))
    radiation = fit_radiation(entries, len(names), float(omegas[finite][-1]))
    fits = {
        "%s <- %s" % (spec.dofs[c], spec.dofs[r]): (ss.order, ss.error_damping, ss.error_added_mass)
        for r, c, ss in radiation["blocks"]
    }
    missed = tolerance_notes(fits)
    notes = list(radiation["notes"]) + missed
    for note in notes:  # every fit note printed by the build (a missed tolerance too)
        log("  %s: %s" % (spec.name, note))
    warnings = data_warnings(missed, radiation.get("lift") or 0.0)
    A_rad, B_rad, C_rad = radiation["A"], radiation["B"], radiation["C"]
    waves = finite & (omegas <= spec.wave_max * (1 + 1e-12))
    X = ds.excitation_force.sel(wave_direction=0.0)
    excitation = {
        d: [(float(np.real(x)), -float(np.imag(x))) for x in X.sel(influenced_dof=DOF_NAMES[d]).values[waves]]
        for d in spec.dofs
    }  # conjugate: Capytaine's e^{-i omega t} to e^{+i omega t}
    total = [[M[a][b] + A_inf[a][b] for b in range(len(names))] for a in range(len(names))]
    return BodyData(
        spec.name,
        list(spec.dofs),
        [float(w) for w in omegas[waves]],
        total,
        M,
        A_inf,
        matrix("hydrostatic_stiffness"),
        {"A": A_rad.tolist(), "B": B_rad.tolist(), "C": C_rad.tolist()},
        fits,
        excitation,
        spec.travel,
        spec.rho,
        spec.g,
        spec.water_depth,
        notes,
        warnings,
    )


def _parameters(data):
    params = []
    for dof in data.dofs:
        joint, rate, _, z0, v0, k, c, units, _, _, what = JOINTS[dof]
        params += [
            {
                "name": c,
                "start": 0.0,
                "unit": "N.s/m" if dof == "heave" else "N.m.s/rad",
                "min": 0.0,
                "max": None,
                "exclusive_min": False,
                "description": "Linear %s damping (a damper, or a PTO of that damping)" % dof,
            },
            {
                "name": k,
                "start": 0.0,
                "unit": "N/m" if dof == "heave" else "N.m/rad",
                "min": 0.0,
                "max": None,
                "exclusive_min": False,
                "description": "%s spring stiffness, added to the hydrostatic one" % dof.title(),
            },
            {
                "name": z0,
                "start": 0.0,
                "unit": units[0],
                "min": None,
                "max": None,
                "exclusive_min": False,
                "description": "Initial value of %s at t = 0: %s" % (joint, what),
            },
            {
                "name": v0,
                "start": 0.0,
                "unit": units[1],
                "min": None,
                "max": None,
                "exclusive_min": False,
                "description": "Initial value of %s = d%s/dt at t = 0" % (rate, joint),
            },
        ]
    params.append(
        {
            "name": "z_max",
            "start": data.travel,
            "unit": "m",
            "min": 0.0,
            "max": None,
            "exclusive_min": True,
            "description": "Heave travel limit, |z| <= z_max (an inelastic hard stop)",
        }
    )
    return params


def chain_metadata(data, description):
    """The buoy's metadata in the form of a chain's (wecphys.chain, blocks/chain_buoy.py)."""
    joints, inputs = [], []
    for index, dof in enumerate(data.dofs):
        joint, rate, acc, z0, v0, k, c, units, exc, rad, what = JOINTS[dof]
        joints.append(
            {
                "name": joint,
                "type": "prismatic" if dof == "heave" else "revolute",
                "description": what,
                "rate": rate,
                "acceleration": acc,
                "units": list(units),
                "start_position": z0,
                "start_rate": v0,
                "stiffness": k,
                "damping": c,
                "limit": "z_max" if dof == "heave" else None,
                "radiation_output": rad,
            }
        )
        inputs.append(
            {
                "name": exc,
                "joint": index,
                "gain": 1.0,
                "unit": units[3],
                "description": "Wave excitation %s on the body" % ("force" if dof == "heave" else "moment"),
            }
        )
    inputs.append(
        {
            "name": "F_pto",
            "joint": 0,
            "gain": -1.0,
            "unit": "N",
            "description": "Generator reaction force (opposes positive heave)",
        }
    )
    return {
        "name": data.name,
        "description": description,
        "parameters": _parameters(data),
        "joints": joints,
        "inputs": inputs,
        "max_substep": MAX_SUBSTEP,
        "hydro": {"body": data.name, "fits": data.fits, "notes": data.notes, "warnings": data.warnings},
    }


def spring_functions(n, hydrostatics):
    """Source lines of a generated module's linear springs over n joints: _stiffness(p), HYDROSTATIC plus the joints'
    springs p[_SPRINGS]; potential(q, p) and potential_gradient(q, p). `hydrostatics` names HYDROSTATIC in the
    docstrings (a body's C_hs, a device's J^T C_hs J)."""
    return [
        "def _stiffness(p):",
        "    return [[HYDROSTATIC[r][c] + (p[_SPRINGS[r]] if r == c else 0.0) for c in range(%d)] for r in range(%d)]"
        % (n, n),
        "",
        "",
        "def potential(q, p):",
        '    """q^T (%s + K) q / 2 [J]."""' % hydrostatics,
        "    K = _stiffness(p)",
        "    return 0.5 * sum(q[r] * K[r][c] * q[c] for r in range(%d) for c in range(%d))" % (n, n),
        "",
        "",
        "def potential_gradient(q, p):",
        '    """(%s + K) q [N, N.m]."""' % hydrostatics,
        "    K = _stiffness(p)",
        "    return tuple(sum(K[r][c] * q[c] for c in range(%d)) for r in range(%d))" % (n, n),
        "",
        "",
    ]


def generate_buoy_module(data, description):
    """Source of the buoy's dynamics module (constant D = M + A_inf, linear springs, radiation states)."""
    n = len(data.dofs)
    meta = chain_metadata(data, description)
    names = tuple(p["name"] for p in meta["parameters"])
    springs = [names.index(JOINTS[d][5]) for d in data.dofs]
    return "\n".join(
        [
            '"""Dynamics of floating body %s, generated by orchestrator.hydro.model from its BEM data: do not edit."""'
            % data.name,
            "",
            "CHAIN = %s" % pprint.pformat(meta, sort_dicts=False, width=110),
            "PARAMETERS = %r" % (names,),
            "#: M + A_inf [kg, kg.m2]; M; A_inf; hydrostatic stiffness C_hs [N/m, N.m/rad]",
            "MASS = %r" % (tuple(tuple(r) for r in data.mass_matrix),),
            "RIGID_MASS = %r" % (tuple(tuple(r) for r in data.rigid_mass),),
            "ADDED_MASS_INF = %r" % (tuple(tuple(r) for r in data.added_mass_inf),),
            "HYDROSTATIC = %r" % (tuple(tuple(r) for r in data.stiffness),),
            "#: radiation memory: x' = A x + B q', F_rad = C x (vector fitting of B + i w (A - A_inf))",
            "RADIATION = %s" % pprint.pformat(data.radiation, width=110),
            "_SPRINGS = %r" % (tuple(springs),),
            "",
            "",
            "def linear(p):",
            '    """True: the body is linear time-invariant (its integrator may take exact steps)."""',
            "    return True",
            "",
            "",
            "def mass_matrix(q, p):",
            '    """M + A_inf [kg, kg.m2]: constant."""',
            "    return MASS",
            "",
            "",
            "def coriolis_matrix(q, qd, p):",
            '    """Zero: heave and pitch about the centre of mass do not couple through the motion."""',
            "    return %r" % (tuple((0.0,) * n for _ in range(n)),),
            "",
            "",
            *spring_functions(n, "C_hs"),
            "def bias_terms(q, qd, p):",
            "    return potential_gradient(q, p)",
            "",
            "",
            "def dynamics_terms(q, qd, p):",
            '    """(D, h) of D q\'\' = tau - h: D = M + A_inf, h = (C_hs + K) q (the radiation force is the integrator\'s)."""',
            "    return MASS, potential_gradient(q, p)",
            "",
        ]
    )


def generate_excitation_module(data):
    """Source of the body's excitation data module, for its wave FMUs."""
    return "\n".join(
        [
            '"""Excitation of floating body %s per unit wave amplitude, generated by orchestrator.hydro.model from its BEM '
            'data: do not edit. X(omega) in N/m (N.m/m), e^{+i omega t} convention."""' % data.name,
            "",
            "BODY = %r" % data.name,
            "DOFS = %r" % (tuple(data.dofs),),
            "OMEGAS = %r" % (tuple(data.omegas),),
            "X = %s" % pprint.pformat({d: tuple(v) for d, v in data.excitation.items()}, width=110),
            "RHO, G = %r, %r" % (data.rho, data.g),
            "WATER_DEPTH = %s" % ("float('inf')" if math.isinf(data.water_depth) else repr(data.water_depth)),
            "",
        ]
    )
