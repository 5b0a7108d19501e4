"""C of a floating body's or a device's model, generated from the same data module its Python FMU carries
(orchestrator.hydro.model.generate_buoy_module, orchestrator.devices.model.generate_device_module): the constant
inertia, the hydrostatic and spring stiffness, the radiation state spaces (with and without body-to-body
interaction), the quadratic drag, and the tables of joints, inputs and body outputs that blocks/c/chain_buoy.c
integrates. The C computes what the module's functions compute, in the same order."""

from __future__ import annotations

import importlib.util
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import Any


def load_module(path: Path) -> ModuleType:
    """A generated data module, imported from its file (standard library only)."""
    spec = importlib.util.spec_from_file_location(Path(path).stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _real(name: str | None) -> str:
    return "R_%s" % name if name else "-1"


def _doubles(values: Sequence[float]) -> str:
    return "{%s}" % ", ".join(repr(float(v)) for v in values) if len(values) else "{0.0}"


def _ints(values: Sequence[int]) -> str:
    return "{%s}" % ", ".join(str(int(v)) for v in values) if len(values) else "{0}"


def _gains(entry: dict) -> list[tuple[int, float]]:
    """[(joint, gain)] of a chain input or body output."""
    if "gains" in entry:
        return [(int(j), float(g)) for j, g in entry["gains"]]
    return [(int(entry["joint"]), float(entry["gain"]))]


def _on(entry: dict) -> tuple[list[tuple[int, float]], int]:
    """(gains, body DOF) of a chain input or body output: at q (a `dof` in its entry) no constant gains, its DOF."""
    if "dof" in entry:
        return [], int(entry["dof"])
    return _gains(entry), -1


def _gain_table(name: str, rows: list[tuple[str, str, list[tuple[int, float]], int]]) -> str:
    entries = ", ".join(
        "{%s, %s, %d, %s, %s, %d}" % (var, work, len(g), _ints([j for j, _ in g]), _doubles([x for _, x in g]), dof)
        for var, work, g, dof in rows
    )
    return "const ChainInput %s[] = {%s};" % (name, entries or "{0}")


def chain_tables(chain: dict, parameters: Sequence[str]) -> list[str]:
    """The C tables of a chain's metadata (a CHAIN dict as the generated modules hold it): parameters in the model's
    order, joints, inputs and their works, body outputs."""
    kinds = {p["name"]: "b" if p.get("type") == "Boolean" else "r" for p in chain["parameters"]}
    params = ", ".join("{'%s', %s_%s}" % (kinds[n], "B" if kinds[n] == "b" else "R", n) for n in parameters)
    joints = ", ".join(
        "{%s}"
        % ", ".join(
            _real(j.get(k))
            for k in (
                "name",
                "rate",
                "acceleration",
                "damping",
                "limit",
                "start_position",
                "start_rate",
                "radiation_output",
            )
        )
        for j in chain["joints"]
    )
    inputs = [(_real(i["name"]), _real("W_" + i["name"]), *_on(i)) for i in chain["inputs"]]
    bodies = [(_real(b["name"]), "-1", *_on(b)) for b in chain.get("body_outputs", [])]
    return [
        "const ChainParameter CHAIN_PARAMETER_TABLE[] = {%s};" % params,
        "const ChainJoint CHAIN_JOINT_TABLE[] = {%s};" % joints,
        _gain_table("CHAIN_INPUT_TABLE", inputs),
        _gain_table("CHAIN_BODY_OUTPUT_TABLE", bodies),
    ]


def chain_constants(
    chain: dict,
    parameters: Sequence[str],
    radiation_states: int = 0,
    linear: bool = False,
    drag: bool = False,
    dofs: int = 0,
) -> dict[str, str]:
    """The sizes and switches variables.h gives blocks/c/chain_buoy.h (dofs: a device at q's body DOFs, else 0)."""
    return {
        "CHAIN_AT_Q": str(int(dofs > 0)),
        "CHAIN_DOFS": str(dofs),
        "CHAIN_JOINTS": str(len(chain["joints"])),
        "CHAIN_INPUTS": str(len(chain["inputs"])),
        "CHAIN_PARAMETERS": str(len(parameters)),
        "CHAIN_RADIATION_STATES": str(radiation_states),
        "CHAIN_BODY_OUTPUTS": str(len(chain.get("body_outputs", []))),
        "CHAIN_HAS_LIMITS": str(int(any(j["limit"] for j in chain["joints"]))),
        "CHAIN_LINEAR_MODEL": str(int(linear)),
        "CHAIN_HAS_DRAG": str(int(drag)),
    }


def _sparse(name: str, matrix: list[list[float]], rows: int) -> list[str]:
    """A matrix's non-zero entries by rows (chain.py's _sparse), padded to `rows` rows."""
    start, cols, vals = [0], [], []
    for r in range(rows):
        for c, a in enumerate(matrix[r] if r < len(matrix) else []):
            if float(a) != 0.0:
                cols.append(c)
                vals.append(float(a))
        start.append(len(cols))
    return [
        "static const int %s_START[] = %s;" % (name, _ints(start)),
        "static const int %s_COL[] = %s;" % (name, _ints(cols)),
        "static const double %s_VAL[] = %s;" % (name, _doubles(vals)),
    ]


def _variants(module: ModuleType) -> list[tuple[Any, Any]]:
    """[(inertia rows, radiation {A, B, C})] by variant: a device's without and with body-to-body interaction (its
    b2b parameter picks), a body's one."""
    if isinstance(module.MASS, dict):  # (a device with b2b: false in its file has the one without)
        return [(module.MASS[b2b], module.RADIATION[b2b]) for b2b in (False, True) if b2b in module.MASS]
    return [(module.MASS, module.RADIATION)]


def generate_model_c(module: ModuleType) -> tuple[str, dict[str, str]]:
    """(C source, variables.h constants) of a body's or a device's data module."""
    if hasattr(module, "hydro_jacobian"):
        return _at_q_model_c(module)
    chain, names = module.CHAIN, tuple(module.PARAMETERS)
    n = len(chain["joints"])
    variants = _variants(module)
    states = max(len(rad["A"]) for _, rad in variants)
    drag = tuple(getattr(module, "DRAG", ()) or ())
    b2b = int(getattr(module, "_B2B", -1))
    lines = [
        "/* The model of %s, generated by orchestrator.ctarget.models from its data module: do not edit. */"
        % chain["name"],
        "#include <math.h>",
        "#include <string.h>",
        "",
        '#include "wec_model.h"',
        "",
    ]
    lines += chain_tables(chain, names)
    lines += [
        "",
        "#define B2B %d" % b2b,
        "static const double MASS[%d][%d] = {%s};"
        % (len(variants), n * n, ", ".join(_doubles([x for row in mass for x in row]) for mass, _ in variants)),
        "static const double HYDROSTATIC[%d] = %s;" % (n * n, _doubles([x for row in module.HYDROSTATIC for x in row])),
        "static const int SPRINGS[%d] = %s;" % (n, _ints(module._SPRINGS)),
    ]
    lines += _radiation_c([rad for _, rad in variants], n)
    lines += ["#define DRAG_TERMS %d" % len(drag), "#define DRAG_INDEX %d" % int(getattr(module, "_DRAG", -1))]
    if drag:
        lines += [
            "static const double DRAG_ROWS[%d][%d] = {%s};"
            % (len(drag), n, ", ".join(_doubles(row) for row, _ in drag)),
            "static const double DRAG_K[%d] = %s;" % (len(drag), _doubles([k for _, k in drag])),
        ]
    lines.append(_C_FUNCTIONS.replace("@N@", str(n)))
    constants = chain_constants(chain, names, states, linear=hasattr(module, "linear"), drag=bool(drag))
    return "\n".join(lines), constants


def _radiation_c(variants: list[dict], rows: int) -> list[str]:
    """The radiation state spaces of the variants (sparse and dense) and their table RADIATION; C has `rows` rows."""
    states = max(len(rad["A"]) for rad in variants)
    lines, radiation = [], []
    for k, rad in enumerate(variants):
        for key, count in (("A", states), ("B", states), ("C", rows)):
            lines += _sparse("RAD%d_%s" % (k, key), rad[key], count)
        for key in "ABC":
            lines.append(
                "static const double RAD%d_%s_DENSE[] = %s;"
                % (k, key, _doubles([float(x) for row in rad[key] for x in row]))
            )
        radiation.append(
            "{%d, {RAD{k}_A_START, RAD{k}_A_COL, RAD{k}_A_VAL}, {RAD{k}_B_START, RAD{k}_B_COL, RAD{k}_B_VAL}, "
            "{RAD{k}_C_START, RAD{k}_C_COL, RAD{k}_C_VAL}, RAD{k}_A_DENSE, RAD{k}_B_DENSE, RAD{k}_C_DENSE}".replace(
                "{k}", str(k)
            )
            % len(rad["A"])
        )
    return lines + ["static const ChainRadiation RADIATION[] = {%s};" % ", ".join(radiation), ""]


def _at_q_model_c(module: ModuleType) -> tuple[str, dict[str, str]]:
    """(C source, constants) of a device evaluated at q (devices.model._configuration_module): its generated
    kinematics (the module's C_CONFIGURATION) and the C twins of its functions over them."""
    chain, names = module.CHAIN, tuple(module.PARAMETERS)
    n, m = int(module.N), len(module.DOFS)
    keys = [b2b for b2b in (False, True) if b2b in module.ADDED_MASS]
    variants = [module.RADIATION[b2b] for b2b in keys]
    drag = tuple(module.DRAG)
    lines = [
        "/* The model of %s at its configuration q, generated by orchestrator.ctarget.models from its data module: do "
        "not edit. */" % chain["name"],
        "#include <math.h>",
        "#include <string.h>",
        "",
        '#include "wec_model.h"',
        "",
        *chain_tables(chain, names),
        "",
        "#define B2B %d" % int(module._B2B),
        "static const double ADDED_MASS[%d][%d] = {%s};"
        % (len(keys), m * m, ", ".join(_doubles([x for row in module.ADDED_MASS[b2b] for x in row]) for b2b in keys)),
        "static const double STIFFNESS[%d] = %s;" % (m * m, _doubles([x for row in module.STIFFNESS for x in row])),
        "static const int SPRINGS[%d] = %s;" % (n, _ints(module._SPRINGS)),
        *_radiation_c(variants, m),
        "#define DRAG_TERMS %d" % len(drag),
        "#define DRAG_INDEX %d" % int(module._DRAG),
        "static const int DRAG_DOF[] = %s;" % _ints([r for r, _ in drag]),
        "static const double DRAG_K[] = %s;" % _doubles([k for _, k in drag]),
        "",
        module.C_CONFIGURATION,
        _C_AT_Q_FUNCTIONS.replace("@N@", str(n)).replace("@M@", str(m)),
    ]
    states = max(len(rad["A"]) for rad in variants)
    constants = chain_constants(chain, names, states, linear=False, drag=bool(drag), dofs=m)
    return "\n".join(lines), constants


def generate_excitation_c(module: ModuleType) -> tuple[str, dict[str, str]]:
    """(C source, variables.h constants) of a body's or a device's excitation data module: the BEM grid, X(omega)
    of each DOF and its excitation output (blocks/c/wave_train.c reads them)."""
    from orchestrator.blocks.wecphys.excitation import EXCITATION

    names = getattr(module, "OUTPUTS", EXCITATION)
    omegas = [float(w) for w in module.OMEGAS]
    re = [float(x[0]) for dof in module.DOFS for x in module.X[dof]]
    im = [float(x[1]) for dof in module.DOFS for x in module.X[dof]]
    source = "\n".join(
        [
            "/* The BEM excitation of %s, generated by orchestrator.ctarget.models from its data module: do not edit. */"
            % module.BODY,
            '#include "wec_model.h"',
            "",
            "const double EXCITATION_OMEGAS[] = %s;" % _doubles(omegas),
            "const double EXCITATION_RE[] = %s;" % _doubles(re),
            "const double EXCITATION_IM[] = %s;" % _doubles(im),
            "const int EXCITATION_OUTPUT[] = {%s};" % ", ".join(_real(names[dof][0]) for dof in module.DOFS),
            "",
        ]
    )
    body = str(module.BODY).replace("\\", "").replace('"', "")
    return source, {"WAVE_DOFS": str(len(module.DOFS)), "WAVE_OMEGAS": str(len(omegas)), "WAVE_BODY": '"%s"' % body}


#: the functions of the generated modules (hydro.model.spring_functions, devices.model), in C
_C_FUNCTIONS = """
static int variant(const double *p) { return B2B >= 0 && p[B2B] != 0.0; }

const ChainRadiation *chain_radiation(const double *p) { return &RADIATION[variant(p)]; }

int chain_linear(const double *p) {
    (void)p;
    return !(DRAG_TERMS && p[DRAG_INDEX] != 0.0);
}

void chain_mass_matrix(const double *q, const double *p, double *inertia) {
    (void)q;
    memcpy(inertia, MASS[variant(p)], sizeof(double) * @N@ * @N@);
}

static void stiffness(const double *p, double *K) {
    int r, c;
    for (r = 0; r < @N@; r++)
        for (c = 0; c < @N@; c++) K[r * @N@ + c] = HYDROSTATIC[r * @N@ + c] + (r == c ? p[SPRINGS[r]] : 0.0);
}

double chain_potential(const double *q, const double *p) {
    double K[@N@ * @N@], s = 0.0;
    int r, c;
    stiffness(p, K);
    for (r = 0; r < @N@; r++)
        for (c = 0; c < @N@; c++) s += q[r] * K[r * @N@ + c] * q[c];
    return 0.5 * s;
}

/* the joints' drag forces J^T (k |v| v) [N, N.m] (zero when off or none) */
static void drag(const double *qd, const double *p, double *forces) {
    int j;
    for (j = 0; j < @N@; j++) forces[j] = 0.0;
#if DRAG_TERMS
    if (p[DRAG_INDEX] != 0.0) {
        int t;
        for (t = 0; t < DRAG_TERMS; t++) {
            double v = 0.0;
            for (j = 0; j < @N@; j++) v += DRAG_ROWS[t][j] * qd[j];
            for (j = 0; j < @N@; j++) forces[j] += DRAG_ROWS[t][j] * DRAG_K[t] * fabs(v) * v;
        }
    }
#else
    (void)qd, (void)p;
#endif
}

double chain_dissipation(const double *q, const double *qd, const double *p) {
    double forces[@N@], s = 0.0;
    int j;
    (void)q;
    drag(qd, p, forces);
    for (j = 0; j < @N@; j++) s += forces[j] * qd[j];
    return s;
}

void chain_dynamics_terms(const double *q, const double *qd, const double *p, double *inertia, double *bias) {
    double K[@N@ * @N@];
    int r, c;
    memcpy(inertia, MASS[variant(p)], sizeof(double) * @N@ * @N@);
    stiffness(p, K);
    for (r = 0; r < @N@; r++) {
        double s = 0.0;
        for (c = 0; c < @N@; c++) s += K[r * @N@ + c] * q[c];
        bias[r] = s;
    }
#if DRAG_TERMS
    {
        double forces[@N@];
        drag(qd, p, forces);
        for (r = 0; r < @N@; r++) bias[r] = bias[r] + forces[r];
    }
#else
    (void)qd;
#endif
}
"""


#: a device at q's functions (devices.model._CONFIGURATION_FUNCTIONS), in C, in the same order of operations
_C_AT_Q_FUNCTIONS = """
#define NC (@N@ * @N@ + @N@ + 2 * @M@ * @N@ + @M@)
#define J_AT (@N@ * @N@ + @N@)
#define JDQ_AT (J_AT + @M@ * @N@)
#define G_AT (JDQ_AT + @M@)

static int variant(const double *p) { return B2B >= 0 && p[B2B] != 0.0; }

const ChainRadiation *chain_radiation(const double *p) { return &RADIATION[variant(p)]; }

int chain_linear(const double *p) {
    (void)p;
    return 0;
}

/* the body DOFs' drag forces k |v| v [N, N.m] (zero when off or none) */
static void drag_forces(const double *J, const double *qd, const double *p, double *forces) {
    int r;
    for (r = 0; r < @M@; r++) forces[r] = 0.0;
#if DRAG_TERMS
    if (p[DRAG_INDEX] != 0.0) {
        int t, j;
        for (t = 0; t < DRAG_TERMS; t++) {
            double v = 0.0;
            for (j = 0; j < @N@; j++) v += J[DRAG_DOF[t] * @N@ + j] * qd[j];
            forces[DRAG_DOF[t]] = DRAG_K[t] * fabs(v) * v;
        }
    }
#else
    (void)J, (void)qd, (void)p;
#endif
}

static void terms(const double *q, const double *qd, const double *p, double *inertia, double *bias) {
    double c[NC], X[@M@], AJ[@M@ * @N@], inertial[@M@], drag[@M@], restoring[@M@];
    const double *A = ADDED_MASS[variant(p)], *J = c + J_AT, *G = c + G_AT;
    int r, s, i, j;
    configuration(q, qd, c);
    chain_displacement(q, p, X);
    for (r = 0; r < @M@; r++)
        for (j = 0; j < @N@; j++) {
            double t = 0.0;
            for (s = 0; s < @M@; s++) t += A[r * @M@ + s] * J[s * @N@ + j];
            AJ[r * @N@ + j] = t;
        }
    for (i = 0; i < @N@; i++)
        for (j = 0; j < @N@; j++) {
            double t = 0.0;
            for (r = 0; r < @M@; r++) t += J[r * @N@ + i] * AJ[r * @N@ + j];
            inertia[i * @N@ + j] = c[i * @N@ + j] + t;
        }
    for (r = 0; r < @M@; r++) {
        double t = 0.0, u = 0.0;
        for (s = 0; s < @M@; s++) t += A[r * @M@ + s] * c[JDQ_AT + s];
        inertial[r] = t;
        for (s = 0; s < @M@; s++) u += STIFFNESS[r * @M@ + s] * X[s];
        restoring[r] = u;
    }
    drag_forces(J, qd, p, drag);
    for (i = 0; i < @N@; i++) {
        double t = 0.0;
        for (r = 0; r < @M@; r++) t += J[r * @N@ + i] * (inertial[r] + drag[r]) + G[r * @N@ + i] * restoring[r];
        bias[i] = c[@N@ * @N@ + i] + t + p[SPRINGS[i]] * q[i];
    }
}

void chain_mass_matrix(const double *q, const double *p, double *inertia) {
    double qd[@N@] = {0.0}, bias[@N@];
    terms(q, qd, p, inertia, bias);
}

void chain_dynamics_terms(const double *q, const double *qd, const double *p, double *inertia, double *bias) {
    terms(q, qd, p, inertia, bias);
}

double chain_potential(const double *q, const double *p) {
    double X[@M@], s = 0.0, springs = 0.0;
    int r, c;
    chain_displacement(q, p, X);
    for (r = 0; r < @M@; r++)
        for (c = 0; c < @M@; c++) s += X[r] * STIFFNESS[r * @M@ + c] * X[c];
    for (r = 0; r < @N@; r++) springs += p[SPRINGS[r]] * q[r] * q[r];
    return 0.5 * (s + springs);
}

double chain_dissipation(const double *q, const double *qd, const double *p) {
    double J[@M@ * @N@], forces[@M@], total = 0.0;
    int r, j;
    chain_hydro_jacobian(q, p, J);
    drag_forces(J, qd, p, forces);
    for (r = 0; r < @M@; r++) {
        double v = 0.0;
        for (j = 0; j < @N@; j++) v += J[r * @N@ + j] * qd[j];
        total += forces[r] * v;
    }
    return total;
}
"""
