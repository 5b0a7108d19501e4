"""The paper's robotic derivation of a chain's equations of motion, and code generation.

Steps, with the paper's equation numbers: link transforms A_i from the DH rows and
their products H (eqs 4-5); Jacobians Jv, Jw of every mass centre (eqs 6-7);
kinetic energy and the inertia matrix D (eqs 8, 11); the Christoffel matrix C
(eq 12); the potential V and its gradient (eq 9); the Euler-Lagrange equations
D q'' + C q' + dV/dq = tau (eqs 10, 13-15). The generated module is plain Python
(math only) and is what the buoy FMUs run.
"""

import hashlib
import math
import pprint
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.pycode import PythonCodePrinter

from ..errors import UserError
from .chain import JOINT_VARIABLE, load_chain


@dataclass
class Derivation:
    spec: object
    q: list  # joint positions (sympy symbols named after the joints)
    qd: list  # joint rates
    qdd: list  # joint accelerations
    A: list  # link transforms A_i (4x4)
    H: list  # H_i = A_1 ... A_i
    jacobians: dict  # body name -> (Jv 3xn, Jw 3xn)
    D: sp.Matrix
    C: sp.Matrix
    V: sp.Expr
    gradV: sp.Matrix
    tau: sp.Matrix  # generalized forces: inputs, minus damping
    inputs: list  # input symbols

    def equations(self):
        """Euler-Lagrange equations, one per joint: lhs - rhs = 0 as (lhs, rhs)."""
        qdd = sp.Matrix(self.qdd)
        qd = sp.Matrix(self.qd)
        lhs = self.D * qdd + self.C * qd + self.gradV
        return [(sp.expand(lhs[i]), self.tau[i]) for i in range(len(self.q))]


def dh_transform(theta, d, a, alpha):
    """A_i = Rot(z, theta) Trans(z, d) Trans(x, a) Rot(x, alpha), eq. (4)."""
    ct, st, ca, sa = sp.cos(theta), sp.sin(theta), sp.cos(alpha), sp.sin(alpha)
    return sp.Matrix([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])


def _simplify(expr):
    return sp.trigsimp(sp.expand(sp.trigsimp(expr)))


def derive(spec):
    """Derive the equations of motion of a ChainSpec."""
    n = len(spec.joints)
    q = [sp.Symbol(j.name, real=True) for j in spec.joints]
    qd = [sp.Symbol(j.rate, real=True) for j in spec.joints]
    qdd = [sp.Symbol(j.acceleration, real=True) for j in spec.joints]
    psym = spec.symbols()
    qvar = sp.Symbol(JOINT_VARIABLE, real=True)

    A, H = [], []
    T = sp.eye(4)
    for j, qi in zip(spec.joints, q):
        dh = {k: v.subs(qvar, qi) for k, v in j.dh.items()}
        Ai = dh_transform(dh["theta"], dh["d"], dh["a"], dh["alpha"])
        A.append(Ai)
        T = (T * Ai).applyfunc(_simplify)
        H.append(T)
    frames = [sp.eye(4)] + H  # frames[i] = H_{i} (0 = base)
    z_axis = [F[:3, 2] for F in frames]
    origin = [F[:3, 3] for F in frames]

    D = sp.zeros(n, n)
    V = sp.Integer(0)
    g = sp.Matrix(spec.gravity)
    jacobians = {}
    for body in spec.bodies:
        i = body.link + 1  # the body rides on frame i
        R = frames[i][:3, :3]
        p_c = (R * sp.Matrix(body.centre) + origin[i]).applyfunc(_simplify)
        Jv, Jw = sp.zeros(3, n), sp.zeros(3, n)
        for j in range(i):
            if spec.joints[j].type == "prismatic":
                Jv[:, j] = z_axis[j]  # eq. (6)
            else:
                Jv[:, j] = z_axis[j].cross(p_c - origin[j])  # eq. (7)
                Jw[:, j] = z_axis[j]
        Jv, Jw = Jv.applyfunc(_simplify), Jw.applyfunc(_simplify)
        jacobians[body.name] = (Jv, Jw)
        I_body = sp.Matrix(body.inertia)
        D += body.mass * Jv.T * Jv + Jw.T * R * I_body * R.T * Jw  # eqs (8), (11)
        V += -(body.mass - body.buoyancy) * (g.T * p_c)[0]  # gravity and buoyancy
    D = D.applyfunc(_simplify)
    for j, qi in zip(spec.joints, q):
        if j.stiffness:
            V += psym[j.stiffness] * qi**2 / 2  # eq. (9): springs
    V = _simplify(V)

    C = christoffel(D, q, qd)
    gradV = sp.Matrix([_simplify(sp.diff(V, qi)) for qi in q])

    inputs = [sp.Symbol(inp.name, real=True) for inp in spec.inputs]
    tau = sp.zeros(n, 1)
    for inp, u in zip(spec.inputs, inputs):
        tau[inp.joint] += sp.nsimplify(inp.gain) * u
    for j, qdi, idx in zip(spec.joints, qd, range(n)):
        if j.damping:
            tau[idx] -= psym[j.damping] * qdi
    return Derivation(spec, q, qd, qdd, A, H, jacobians, D, C, V, gradV, tau, inputs)


def christoffel(D, q, qd, simplify=_simplify):
    """The Christoffel matrix C(q, q') of an inertia matrix D(q), eq. (12): C_kj = sum_i (dD_kj/dq_i + dD_ki/dq_j
    - dD_ij/dq_k) q'_i / 2, so that D q'' + C q' are the Euler-Lagrange equations' inertial terms."""
    n = len(q)
    C = sp.zeros(n, n)
    for k in range(n):
        for jj in range(n):
            C[k, jj] = simplify(
                sum(
                    sp.Rational(1, 2)
                    * (sp.diff(D[k, jj], q[i]) + sp.diff(D[k, i], q[jj]) - sp.diff(D[i, jj], q[k]))
                    * qd[i]
                    for i in range(n)
                )
            )
    return C


def check_regular(der, samples=20, seed=1):
    """Refuse a chain whose D is singular at its start state or at sampled states."""
    import random

    spec = der.spec
    values = {sp.Symbol(n, real=True): p.start for n, p in spec.parameters.items()}
    D_num = sp.lambdify(der.q, der.D.subs(values).tolist(), "math")
    rng = random.Random(seed)
    start = [spec.parameters[j.start_position].start for j in spec.joints]
    states = [start] + [
        [
            rng.uniform(-math.pi, math.pi)
            if j.type == "revolute"
            else rng.uniform(-1.0, 1.0) * (spec.parameters[j.limit].start if j.limit else 1.0)
            for j in spec.joints
        ]
        for _ in range(samples)
    ]
    for state in states:
        with np.errstate(over="ignore", invalid="ignore"):
            D = np.array(D_num(*state), dtype=float)
        if not np.all(np.isfinite(D)):
            raise UserError(
                spec.path,
                0,
                "bodies",
                "the inertia matrix D is not finite at %s (a mass or inertia formula overflows a double, 1.8e308, at "
                "the parameters' start values): check the bodies' masses and inertias"
                % dict(zip([j.name for j in spec.joints], np.round(state, 4).tolist())),
            )
        eig = np.linalg.eigvalsh(D)
        if eig.min() <= 1e-12 * max(1.0, abs(eig).max()):
            raise UserError(
                spec.path,
                0,
                "bodies",
                "the inertia matrix D is singular at %s (eigenvalues %s): every joint must move "
                "some mass or inertia; give the links masses or inertias"
                % (dict(zip([j.name for j in spec.joints], np.round(state, 4).tolist())), np.round(eig, 6).tolist()),
            )


# --- code generation -------------------------------------------------------------------


class _Printer(PythonCodePrinter):
    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 1 < int(exp) <= 4:
            b = self.parenthesize(base, 100)
            return "*".join([b] * int(exp))
        return super()._print_Pow(expr, rational)


class _CPrinter(C99CodePrinter):
    """C of the same expressions as _Printer's Python: the same small powers as products, every symbol prefixed (a
    parameter may be named as a C keyword)."""

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 1 < int(exp) <= 4:
            b = self.parenthesize(base, 100)
            return "*".join([b] * int(exp))
        return super()._print_Pow(expr)

    def _print_Symbol(self, expr):
        return "s_" + expr.name


def _c_function(signature, vectors, outputs, doc):
    """C source of one function that writes `outputs` (a flat list of expressions) into its output arrays.

    signature: the C declaration; vectors: (argument, element names) of each input array; outputs: [(array, [exprs])].
    The expressions are reduced by the same common subexpressions as _function's, so both compute alike."""
    printer = _CPrinter()
    flat = [e for _, exprs in outputs for e in exprs]
    reps, reduced = sp.cse(flat, symbols=sp.numbered_symbols("x_"), optimizations="basic")
    used = set()
    for e in list(reduced) + [e for _, e in reps]:
        used |= {str(x) for x in e.free_symbols}
    lines = ["/* %s */" % doc, signature + " {"]
    for vector, names in vectors:
        lines += ["    const double s_%s = %s[%d];" % (n, vector, names.index(n)) for n in names if n in used]
    lines += ["    const double %s = %s;" % (printer.doprint(x), printer.doprint(e)) for x, e in reps]
    values = iter(reduced)
    for array, exprs in outputs:
        for k in range(len(exprs)):
            e = next(values)
            text = printer.doprint(sp.Float(e) if e.is_Number else e)
            lines.append("    return %s;" % text if array is None else "    %s[%d] = %s;" % (array, k, text))
    for vector, names in vectors:  # arrays whose elements no expression uses
        if not any(n in used for n in names):
            lines.insert(2, "    (void)%s;" % vector)
    lines.append("}")
    return "\n".join(lines)


def c_constants(spec):
    """The chain's sizes and switches for its C FMU's variables.h (see blocks/c/chain_buoy.h)."""
    from ..ctarget.models import chain_constants

    return chain_constants(chain_metadata(spec), list(spec.parameters))


def generate_c_module(der):
    """C source of the chain's D, V and the combined terms, with the tables of its joints and inputs over the
    variables of its FMU (blocks/c/chain_buoy.c integrates it as chain_buoy.py integrates generate_module's)."""
    from ..ctarget.models import chain_tables

    spec = der.spec
    qn, qdn, pn = [str(x) for x in der.q], [str(x) for x in der.qd], list(spec.parameters)
    h = der.C * sp.Matrix(der.qd) + der.gradV
    parts = [
        "/* Equations of motion of chain %s, generated by orchestrator.derive: do not edit. */" % spec.name,
        "#include <math.h>",
        "",
        '#include "wec_model.h"',
        "",
        *chain_tables(chain_metadata(spec), pn),
        "",
        _c_function(
            "void chain_mass_matrix(const double *q, const double *p, double *inertia)",
            [("q", qn), ("p", pn)],
            [("inertia", list(der.D))],
            "Inertia matrix D(q) [kg, kg.m, kg.m2], rows.",
        ),
        "",
        _c_function(
            "void chain_dynamics_terms(const double *q, const double *qd, const double *p, double *inertia, "
            "double *bias)",
            [("q", qn), ("qd", qdn), ("p", pn)],
            [("inertia", list(der.D)), ("bias", list(h))],
            "(D(q), C(q, q') q' + dV/dq): the terms of D q'' = tau - h, in one pass.",
        ),
        "",
        _c_function(
            "double chain_potential(const double *q, const double *p)",
            [("q", qn), ("p", pn)],
            [(None, [der.V])],
            "Potential energy V(q) [J].",
        ),
        "",
    ]
    return "\n".join(parts)


def _function(name, args, vectors, outputs, shape, doc):
    """Source of one function returning `outputs` (flat list of expressions) in `shape`.

    vectors: (argument name, element names) of each sequence argument; only the elements
    the outputs use are taken out of it, as one would write by hand.
    """
    printer = _Printer({"fully_qualified_modules": True})
    reps, reduced = sp.cse(outputs, symbols=sp.numbered_symbols("x_"), optimizations="basic")
    used = set()
    for e in list(reduced) + [e for _, e in reps]:
        used |= {str(s) for s in e.free_symbols}
    lines = ["def %s(%s):" % (name, ", ".join(args)), '    """%s"""' % doc]
    for vector, names in vectors:
        wanted = [n for n in names if n in used]
        if not wanted:
            continue
        if len(wanted) == len(names):
            lines.append("    %s, = %s" % (", ".join(names), vector))
        else:
            lines += ["    %s = %s[%d]" % (n, vector, names.index(n)) for n in wanted]
    lines += ["    %s = %s" % (printer.doprint(s), printer.doprint(e)) for s, e in reps]
    vals = [printer.doprint(sp.Float(e) if e.is_Number else e) for e in reduced]
    if shape[0] == "pair":
        n = shape[1]
        D_rows = ", ".join("(%s,)" % ", ".join(vals[r * n : (r + 1) * n]) for r in range(n))
        lines.append("    return (%s,), (%s,)" % (D_rows, ", ".join(vals[n * n :])))
    elif shape == "scalar":
        lines.append("    return %s" % vals[0])
    elif shape == "vector":
        lines.append("    return (%s,)" % ", ".join(vals))
    else:
        rows, cols = shape
        body = ", ".join("(%s,)" % ", ".join(vals[r * cols : (r + 1) * cols]) for r in range(rows))
        lines.append("    return (%s,)" % body)
    return "\n".join(lines)


def chain_metadata(spec):
    """What the buoy slave needs to know about the chain, as plain data."""
    return {
        "name": spec.name,
        "description": spec.description,
        "parameters": [
            {
                "name": p.name,
                "start": p.start,
                "unit": p.unit,
                "description": p.description,
                "min": p.min,
                "max": p.max,
                "exclusive_min": p.exclusive_min,
            }
            for p in spec.parameters.values()
        ],
        "joints": [
            {
                "name": j.name,
                "type": j.type,
                "description": j.description,
                "rate": j.rate,
                "acceleration": j.acceleration,
                "units": list(j.units),
                "start_position": j.start_position,
                "start_rate": j.start_rate,
                "stiffness": j.stiffness,
                "damping": j.damping,
                "limit": j.limit,
            }
            for j in spec.joints
        ],
        "inputs": [
            {"name": i.name, "joint": i.joint, "gain": i.gain, "unit": i.unit, "description": i.description}
            for i in spec.inputs
        ],
    }


def generate_module(der):
    """Python source (math only) of the chain's D, C, V, dV/dq and the combined terms."""
    spec = der.spec
    n = len(der.q)
    qn = [str(s) for s in der.q]
    qdn = [str(s) for s in der.qd]
    pn = list(spec.parameters)
    uq, uqd, up = [("q", qn)], [("qd", qdn)], [("p", pn)]
    D_flat = list(der.D)
    h = der.C * sp.Matrix(der.qd) + der.gradV
    parts = [
        '"""Equations of motion of chain %s, generated by orchestrator.derive: do not edit."""' % spec.name,
        "import math",
        "",
        "CHAIN = %s" % pprint.pformat(chain_metadata(spec), sort_dicts=False),
        "PARAMETERS = %r" % (tuple(pn),),
        "",
        _function("mass_matrix", ["q", "p"], uq + up, D_flat, (n, n), "Inertia matrix D(q) [kg, kg.m, kg.m2]."),
        "",
        _function(
            "coriolis_matrix",
            ["q", "qd", "p"],
            uq + uqd + up,
            list(der.C),
            (n, n),
            "Christoffel matrix C(q, q'), eq. (12).",
        ),
        "",
        _function("potential", ["q", "p"], uq + up, [der.V], "scalar", "Potential energy V(q) [J]."),
        "",
        _function("potential_gradient", ["q", "p"], uq + up, list(der.gradV), "vector", "dV/dq [N or N.m]."),
        "",
        _function("bias_terms", ["q", "qd", "p"], uq + uqd + up, list(h), "vector", "C(q, q') q' + dV/dq [N or N.m]."),
        "",
        _function(
            "dynamics_terms",
            ["q", "qd", "p"],
            uq + uqd + up,
            D_flat + list(h),
            ("pair", n),
            "(D(q), C(q, q') q' + dV/dq): the terms of D q'' = tau - h, in one pass.",
        ),
        "",
    ]
    return "\n".join(parts)


# --- cache ----------------------------------------------------------------------------


def _cache_key(chain_path):
    h = hashlib.sha256()
    h.update(Path(chain_path).read_bytes())
    here = Path(__file__).parent
    for module in (here / "derive.py", here / "chain.py", here.parent / "ctarget" / "models.py"):
        h.update(module.read_bytes())
    return h.hexdigest()[:16]


def module_name(chain_name):
    """Python module name of a chain's generated code (unique per chain)."""
    return chain_name.lower() + "_dynamics"


def generated_module(chain_path, cache_dir):
    """Path of the chain's generated module, derived anew only when the chain file changed.

    Returns (spec, path, derived_now).
    """
    spec = load_chain(chain_path)
    cache_dir = Path(cache_dir)
    key = _cache_key(chain_path)
    target = cache_dir / key / (module_name(spec.name) + ".py")
    if target.exists() and c_module_path(target).exists():
        return spec, target, False
    derivation = derive(spec)
    check_regular(derivation)
    target.parent.mkdir(parents=True, exist_ok=True)
    for path, source in ((c_module_path(target), generate_c_module(derivation)), (target, generate_module(derivation))):
        tmp = path.with_suffix(".tmp")
        tmp.write_text(source)
        tmp.replace(path)
    return spec, target, True


def c_module_path(module_path):
    """Where the C of a chain's generated module is, beside it: <chain>_chain.c."""
    module_path = Path(module_path)
    return module_path.with_name(module_path.stem.replace("_dynamics", "") + "_chain.c")


def load_generated(path):
    """Import a generated module from its path (for tests and benchmarks)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(Path(path).stem, path)
    assert spec is not None and spec.loader is not None, path
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
