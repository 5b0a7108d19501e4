"""Chain files: a buoy's kinematic chain as data (DH table, bodies, inputs), validated.

A chain file is YAML; see blocks/chains/*.yaml and the README. Every problem is a
UserError naming the file, the line and the entry.
"""

import keyword
import math
import re
import unicodedata
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..errors import UserError
from ..formula import FormulaError, parse
from ..keys import CHAIN
from ..yamlio import LineDict, LineList, check_keys, load_yaml, require_mapping, suggest

JOINT_TYPES = ("revolute", "prismatic")
DH_KEYS = ("theta", "d", "a", "alpha")
JOINT_VARIABLE = "q"
RESERVED = {"q", "qd", "p", "math", "pi", "t", "D", "h"}
_UNITS = {"revolute": ("rad", "rad/s", "rad/s2", "N.m"), "prismatic": ("m", "m/s", "m/s2", "N")}


@dataclass
class Parameter:
    name: str
    start: float
    unit: str
    description: str
    min: float | None = None
    max: float | None = None
    exclusive_min: bool = False


@dataclass
class Joint:
    name: str
    type: str
    dh: dict  # DH entry -> sympy expression (in parameter symbols and q)
    rate: str
    acceleration: str
    start_position: str
    start_rate: str
    stiffness: str | None = None
    damping: str | None = None
    limit: str | None = None
    description: str = ""
    line: int = 0

    @property
    def units(self):
        """(position, rate, acceleration, generalized force) units."""
        return _UNITS[self.type]


@dataclass
class Body:
    name: str
    link: int  # 0-based index of the joint whose link carries the body
    mass: object  # sympy expressions
    buoyancy: object
    centre: list
    inertia: list
    line: int = 0


@dataclass
class Input:
    name: str
    joint: int
    gain: float
    unit: str
    description: str


@dataclass
class ChainSpec:
    path: str
    name: str
    description: str
    gravity: list
    parameters: dict = field(default_factory=dict)
    joints: list = field(default_factory=list)
    bodies: list = field(default_factory=list)
    inputs: list = field(default_factory=list)

    def symbols(self):
        return {name: sp.Symbol(name, real=True) for name in self.parameters}

    def start_values(self):
        return {name: p.start for name, p in self.parameters.items()}


def _identifier(path, line, where, name):
    if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
        raise UserError(path, line, where, "'%s' is not a valid name (letters, digits, _)" % (name,))
    if unicodedata.normalize("NFKC", name) != name:  # Python reads identifiers in NFKC: 'ｍ' is 'm'
        raise UserError(
            path,
            line,
            where,
            "'%s' is not in its normal form: Python reads it as '%s', which another "
            "name may be; write it as '%s'"
            % (name, unicodedata.normalize("NFKC", name), unicodedata.normalize("NFKC", name)),
        )
    if name in RESERVED:
        raise UserError(path, line, where, "'%s' is reserved; choose another name" % name)
    return name


def _expr(path, line, where, value, params, allow_q=False):
    """A number or a formula of parameters ('90 deg', 'm*r**2/2', 'q + 90deg'), read by formula.parse."""
    if isinstance(value, bool):
        raise UserError(path, line, where, "expected a number or a formula, got %r" % value)
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise UserError(path, line, where, "%r is not a finite number" % value)
        return sp.nsimplify(value) if float(value).is_integer() else sp.Float(value)
    names = dict(params)
    if allow_q:
        names[JOINT_VARIABLE] = sp.Symbol(JOINT_VARIABLE, real=True)
    try:
        return parse(value, names)
    except FormulaError as exc:
        unknown = re.match(r"unknown name '(\w+)'", str(exc))
        if unknown:
            raise UserError(
                path,
                line,
                where,
                "unknown name '%s' in '%s'%s; declare it under parameters"
                % (unknown.group(1), value, suggest(unknown.group(1), list(params))),
            ) from None
        raise UserError(path, line, where, str(exc)) from None


def _vector(path, line, where, value, params, n):
    if not isinstance(value, list) or len(value) != n:
        raise UserError(path, line, where, "expected a list of %d numbers or formulas" % n)
    return [_expr(path, line, "%s[%d]" % (where, i), v, params) for i, v in enumerate(value)]


def _inertia(path, line, where, value, params):
    if value in (0, None):
        return [[sp.Integer(0)] * 3 for _ in range(3)]
    if not isinstance(value, list) or len(value) != 3 or not all(isinstance(r, list) and len(r) == 3 for r in value):
        raise UserError(path, line, where, "expected a 3x3 matrix [[Ixx, Ixy, Ixz], [..], [..]] in kg.m2, or 0")
    return [[_expr(path, line, "%s[%d][%d]" % (where, r, c), value[r][c], params) for c in range(3)] for r in range(3)]


def _numeric(expr, spec):
    return float(expr.subs({sp.Symbol(n, real=True): p.start for n, p in spec.parameters.items()}))


def _parameter(path, node, name, spec_node):
    where = "parameters.%s" % name
    require_mapping(path, spec_node, where, node, name)
    check_keys(
        path,
        spec_node,
        where,
        CHAIN.keys("parameter"),
        required=CHAIN.required("parameter"),
    )
    for key in ("start", "min", "max"):
        if key in spec_node and (isinstance(spec_node[key], bool) or not isinstance(spec_node[key], (int, float))):
            raise UserError(path, spec_node.line_of(key), "%s.%s" % (where, key), "expected a number")
    from orchestrator.blocks.wec_common import BASE_UNITS  # the units the FMUs declare (one list for blocks and chains)

    if str(spec_node["unit"]) not in BASE_UNITS:
        raise UserError(
            path,
            spec_node.line_of("unit"),
            where + ".unit",
            "unknown unit %r%s; use one of %s"
            % (spec_node["unit"], suggest(str(spec_node["unit"]), BASE_UNITS), ", ".join(BASE_UNITS)),
        )
    p = Parameter(
        name,
        float(spec_node["start"]),
        str(spec_node["unit"]),
        str(spec_node["description"]),
        spec_node.get("min"),
        spec_node.get("max"),
        bool(spec_node.get("exclusive_min", False)),
    )
    if p.min is not None and (p.start < p.min or (p.exclusive_min and p.start <= p.min)):
        raise UserError(path, spec_node.line_of("start"), where, "start %g is below its minimum %g" % (p.start, p.min))
    if p.max is not None and p.start > p.max:
        raise UserError(path, spec_node.line_of("start"), where, "start %g is above its maximum %g" % (p.start, p.max))
    return p


def load_chain(path):
    """Read and validate a chain file; returns a ChainSpec."""
    path = str(path)
    doc = load_yaml(path)
    require_mapping(path, doc, "top level")
    check_keys(
        path,
        doc,
        "top level",
        CHAIN.keys("top"),
        required=CHAIN.required("top"),
    )
    name = _identifier(path, doc.line_of("name"), "name", doc["name"])
    spec = ChainSpec(path, name, str(doc.get("description", "")), [])

    params_node = doc.get("parameters") or LineDict()
    require_mapping(path, params_node, "parameters", doc, "parameters")
    for pname, pnode in params_node.items():
        _identifier(path, params_node.line_of(pname), "parameters", pname)
        spec.parameters[pname] = _parameter(path, params_node, pname, pnode)
    symbols = spec.symbols()

    spec.gravity = _vector(path, doc.line_of("gravity"), "gravity", doc.get("gravity", [0, 0, -9.81]), symbols, 3)

    joints = doc["joints"]
    if not isinstance(joints, LineList) or not joints:
        raise UserError(path, doc.line_of("joints"), "joints", "expected a non-empty list of joints")
    joint_names = []
    for idx, jnode in enumerate(joints):
        where = "joints[%d]" % idx
        line = joints.line_of(idx)
        require_mapping(path, jnode, where)
        check_keys(
            path,
            jnode,
            where,
            CHAIN.keys("joint"),
            required=CHAIN.required("joint"),
        )
        jname = _identifier(path, jnode.line_of("name"), where + ".name", jnode["name"])
        where = "joints[%d] (%s)" % (idx, jname)
        jtype = jnode["type"]
        if jtype not in JOINT_TYPES:
            raise UserError(
                path,
                jnode.line_of("type"),
                where + ".type",
                "unknown joint type '%s'%s; use one of: %s"
                % (jtype, suggest(jtype, JOINT_TYPES), ", ".join(JOINT_TYPES)),
            )
        dh_node = jnode["dh"]
        require_mapping(path, dh_node, where + ".dh", jnode, "dh")
        check_keys(path, dh_node, where + ".dh", set(DH_KEYS), required=DH_KEYS)
        dh = {
            key: _expr(path, dh_node.line_of(key), "%s.dh.%s" % (where, key), dh_node[key], symbols, allow_q=True)
            for key in DH_KEYS
        }
        qsym = sp.Symbol(JOINT_VARIABLE, real=True)
        variable_entry = "theta" if jtype == "revolute" else "d"
        for key in DH_KEYS:
            has_q = qsym in dh[key].free_symbols
            if has_q != (key == variable_entry):
                raise UserError(
                    path,
                    dh_node.line_of(key),
                    "%s.dh.%s" % (where, key),
                    "a %s joint has its variable q in dh.%s and only there" % (jtype, variable_entry),
                )
        start = jnode.get("start") or LineDict()
        require_mapping(path, start, where + ".start", jnode, "start")
        check_keys(path, start, where + ".start", {"position", "rate"})
        units = _UNITS[jtype]
        joint = Joint(
            jname,
            jtype,
            dh,
            _identifier(path, jnode.line_of("rate"), where + ".rate", jnode["rate"]),
            _identifier(path, line, where + ".acceleration", jnode.get("acceleration", jname + "_ddot")),
            start.get("position", jname + "0"),
            start.get("rate", jnode["rate"] + "0"),
            description=str(jnode.get("description", "joint %s (%s)" % (jname, jtype))),
            line=line,
        )
        for key, unit, what in (
            ("start_position", units[0], "Initial value of %s at t = 0: %s" % (jname, joint.description)),
            (
                "start_rate",
                units[1],
                "Initial value of %s = d%s/dt at t = 0, the rate of %s (%s)"
                % (joint.rate, jname, jname, joint.description),
            ),
        ):
            pname = _identifier(path, line, where + ".start", getattr(joint, key))
            if pname not in spec.parameters:
                spec.parameters[pname] = Parameter(pname, 0.0, unit, what)
        for key in ("stiffness", "damping", "limit"):
            if key in jnode and jnode[key] is not None:
                pname = jnode[key]
                if not isinstance(pname, str) or pname not in spec.parameters:
                    raise UserError(
                        path,
                        jnode.line_of(key),
                        "%s.%s" % (where, key),
                        "%r is not a declared parameter%s" % (pname, suggest(pname, list(spec.parameters))),
                    )
                setattr(joint, key, pname)
        if joint.limit and jtype != "prismatic":
            raise UserError(
                path, jnode.line_of("limit"), where + ".limit", "travel limits are for prismatic joints only"
            )
        spec.joints.append(joint)
        joint_names.append(jname)
    symbols = spec.symbols()
    _check_names_unique(path, spec)

    bodies = doc["bodies"]
    if not isinstance(bodies, LineList) or not bodies:
        raise UserError(path, doc.line_of("bodies"), "bodies", "expected a non-empty list of bodies")
    for idx, bnode in enumerate(bodies):
        where = "bodies[%d]" % idx
        line = bodies.line_of(idx)
        require_mapping(path, bnode, where)
        check_keys(
            path,
            bnode,
            where,
            CHAIN.keys("body"),
            required=CHAIN.required("body"),
        )
        bname = str(bnode["name"])
        where = "bodies[%d] (%s)" % (idx, bname)
        link = bnode["link"]
        if link not in joint_names:
            raise UserError(
                path,
                bnode.line_of("link"),
                where + ".link",
                "link '%s' does not exist%s; links are named after their joints: %s"
                % (link, suggest(link, joint_names), ", ".join(joint_names)),
            )
        body = Body(
            bname,
            joint_names.index(link),
            _expr(path, bnode.line_of("mass"), where + ".mass", bnode["mass"], symbols),
            _expr(path, bnode.line_of("buoyancy"), where + ".buoyancy", bnode.get("buoyancy", 0), symbols),
            _vector(path, bnode.line_of("centre"), where + ".centre", bnode.get("centre", [0, 0, 0]), symbols, 3),
            _inertia(path, bnode.line_of("inertia"), where + ".inertia", bnode.get("inertia", 0), symbols),
            line,
        )
        mass = _numeric(body.mass, spec)
        if mass < 0:
            raise UserError(path, bnode.line_of("mass"), where + ".mass", "negative mass %g kg; a mass is >= 0" % mass)
        inertia = np.array([[_numeric(e, spec) for e in row] for row in body.inertia])
        if not np.allclose(inertia, inertia.T, rtol=1e-12, atol=1e-12):
            raise UserError(
                path,
                bnode.line_of("inertia"),
                where + ".inertia",
                "the inertia tensor is not symmetric; make I[r][c] equal I[c][r]",
            )
        if np.linalg.eigvalsh(inertia).min() < -1e-9 * max(1.0, abs(inertia).max()):
            raise UserError(
                path,
                bnode.line_of("inertia"),
                where + ".inertia",
                "the inertia tensor is not positive (semi-)definite: eigenvalues %s kg.m2"
                % np.round(np.linalg.eigvalsh(inertia), 6).tolist(),
            )
        spec.bodies.append(body)

    inputs = doc["inputs"]
    require_mapping(path, inputs, "inputs", doc, "inputs")
    for iname, inode in inputs.items():
        where = "inputs.%s" % iname
        _identifier(path, inputs.line_of(iname), where, iname)
        require_mapping(path, inode, where, inputs, iname)
        check_keys(path, inode, where, CHAIN.keys("input"), required=CHAIN.required("input"))
        jname = inode.get("joint")
        if jname not in joint_names:
            raise UserError(
                path,
                inode.line_of("joint") if "joint" in inode else inputs.line_of(iname),
                where + ".joint",
                "input is mapped to no joint ('%s')%s; give one of: %s"
                % (jname, suggest(jname, joint_names), ", ".join(joint_names)),
            )
        jidx = joint_names.index(jname)
        unit = inode.get("unit", spec.joints[jidx].units[3])
        if unit != spec.joints[jidx].units[3]:
            raise UserError(
                path,
                inode.line_of("unit"),
                where + ".unit",
                "a %s joint takes a generalized force in %s, not %s"
                % (spec.joints[jidx].type, spec.joints[jidx].units[3], unit),
            )
        gain = inode.get("gain", 1.0)
        if isinstance(gain, bool) or not isinstance(gain, (int, float)) or not math.isfinite(gain):
            raise UserError(path, inode.line_of("gain"), where + ".gain", "expected a finite number, got %r" % (gain,))
        spec.inputs.append(Input(iname, jidx, float(gain), unit, str(inode["description"])))
    _check_names_unique(path, spec)
    return spec


def _check_names_unique(path, spec):
    seen = {}
    names = list(spec.parameters)
    for j in spec.joints:
        names += [j.name, j.rate, j.acceleration]
    names += [i.name for i in spec.inputs]
    for n in names:
        if n in seen:
            raise UserError(
                path, 0, "names", "'%s' is used twice (parameters, joint outputs and inputs share one namespace)" % n
            )
        seen[n] = True
