"""Device files: several rigid bodies joined by a kinematic chain (blocks/devices/*.yaml), checked.

A device is bodies (a mesh file each, placed in the still-water frame, mass or `equilibrium`, centre of
mass, inertia tensor about it; or `fixed: true` for a body held by the seabed), the water, the joints that
move them (prismatic or revolute, between the world and a body or between two bodies, with an axis and
an origin, optional stiffness, damping, travel limit) and where its BEM data comes from (a Capytaine
solve of all bodies together, or a file: Capytaine NetCDF or WAMIT .out). Every problem is a UserError
naming the file, the line and the entry. Units: m, kg, kg.m2, rad/s, N/m, N.s/m (N.m/rad, N.m.s/rad).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..hydro.body import RANGES, _in_range, _positive, frequency_grid
from ..yamlio import LineDict, check_keys, load_yaml, require_mapping, resolved_file, suggest
from .keys import default, keys, required

TOP_KEYS, BODY_KEYS, JOINT_KEYS, BEM_KEYS = keys("top"), keys("body"), keys("joint"), keys("bem")
#: Capytaine's formulations: indirect (sources, its default) and direct (potential; better for thin parts)
BEM_METHODS = ("indirect", "direct")
JOINT_TYPES = ("prismatic", "revolute", "planar", "free")
#: a floating joint's coordinates, each a prismatic or revolute joint along or about a still-water axis through
#: the joint's origin (WEC-Sim's Floating 3DOF and 6DOF): translations first, then rotations
FLOATING = {
    "planar": (
        ("surge", "prismatic", (1.0, 0.0, 0.0)),
        ("heave", "prismatic", (0.0, 0.0, 1.0)),
        ("pitch", "revolute", (0.0, 1.0, 0.0)),
    ),
    "free": (
        ("surge", "prismatic", (1.0, 0.0, 0.0)),
        ("sway", "prismatic", (0.0, 1.0, 0.0)),
        ("heave", "prismatic", (0.0, 0.0, 1.0)),
        ("roll", "revolute", (1.0, 0.0, 0.0)),
        ("pitch", "revolute", (0.0, 1.0, 0.0)),
        ("yaw", "revolute", (0.0, 0.0, 1.0)),
    ),
}
WORLD = "world"
#: Capytaine's names of a rigid body's six degrees of freedom, in order (surge ... yaw)
RIGID_DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
BEM_FORMATS = ("capytaine", "wamit")
MAX_REFINE = 3  # a mesh refined three times has 64 times its panels
MAX_SECTORS = 720  # a revolved body's sectors (half a degree each)
MAX_NAME = 64  # characters of a device's name (its FMUs' and folders' names; a file name holds 255 bytes)
MAX_DRAG_COEFFICIENT, MAX_DRAG_AREA = 100.0, 1e8  # a drag's Cd and its area [m2, m5 for a rotation]


@dataclass
class DeviceBody:
    name: str
    mesh: Path | None  # the mesh file (resolved), or None for a primitive
    offset: tuple  # m: the mesh moved by this into the still-water frame (waterline z = 0)
    fixed: bool  # held by the seabed: no joint, no degree of freedom (it still diffracts the waves)
    mass: float  # kg (0 for a fixed body)
    center_of_mass: tuple  # m, still-water frame
    inertia: list  # 3 x 3 kg.m2 about the centre of mass
    reference_point: tuple  # m: the point the body's rotational DOFs turn about in its BEM data
    bem_name: str  # the body's name in imported BEM data
    equilibrium: bool  # its mass is its buoyancy (that of the BEM data's displaced volume where the data gives it)
    lid: float | None  # z [m] of a lid that removes irregular frequencies (our solve), or None
    refine: int = 0  # times each panel is split in four for our solve (a coarse STL of a thin part needs it)
    drag: dict = field(default_factory=dict)  # Dof -> (Cd, area m2): quadratic viscous drag 0.5 rho Cd A |v| v
    line: int = 0
    #: (sectors, panel [m]): our solve re-panels the body of revolution from its meridian (hydro.revolution)
    revolve: tuple[int, float] | None = None
    geometry: dict | None = None  # a primitive (devices.geometry) in place of the mesh file
    inertia_given: bool = True  # False: no joint turns the body and its file gives no inertia (zero taken)

    @functools.cached_property
    def hull(self):
        """The body's closed hull as placed in the still-water frame (its mesh file moved by its offset, or its
        primitive), a Capytaine mesh."""
        if self.geometry is not None:
            from .geometry import hull

            return hull(self.geometry, self.name).translated(self.offset)
        from ..hydro.bem import _load_mesh

        return _load_mesh(self.mesh).translated(self.offset)

    @property
    def source(self) -> str:
        """What the hull is made from, for messages: the mesh file's name or the primitive."""
        return self.mesh.name if self.mesh is not None else "its %s" % self.geometry["type"]  # type: ignore[index]


@dataclass
class Joint:
    name: str
    type: str  # prismatic or revolute
    parent: str  # a body name or 'world'
    child: str
    axis: tuple  # unit vector, still-water frame
    origin: tuple  # m: a point of the axis (a revolute joint turns about it)
    stiffness: float  # N/m or N.m/rad
    damping: float  # N.s/m or N.m.s/rad
    limit: float | None  # m or rad: |q| <= limit (an inelastic stop), or None
    line: int = 0
    floating: str = ""  # the planar or free joint this is a coordinate of (its name), or ""

    @property
    def units(self):
        """(position, rate, acceleration, force) units of the joint variable."""
        if self.type == "prismatic":
            return ("m", "m/s", "m/s2", "N")
        return ("rad", "rad/s", "rad/s2", "N.m")


@dataclass
class DeviceSpec:
    path: Path
    name: str
    description: str
    rho: float
    g: float
    water_depth: float  # m, inf for deep water
    bodies: list  # DeviceBody, in file order
    joints: list  # Joint, ordered from the world outward (the generalized coordinates q)
    bem_file: Path | None  # imported BEM data, or None for our own solve
    bem_format: str  # 'capytaine' or 'wamit' (of bem_file)
    omegas: list  # rad/s: the grid of our own solve ([] for imported data)
    bem_method: str  # Capytaine's formulation for our solve: indirect or direct
    wave_max: float | None  # rad/s: the wave FMUs accept waves up to this frequency (None: the grid's end)
    fit_max: float | None  # rad/s: the radiation is fitted up to this frequency at most (None: where B fades)
    lines: dict = field(default_factory=dict)
    #: build FMUs even from a radiation fit that misses its tolerance badly (their runs then say so in their warnings)
    accept_fit: bool = False
    #: the FMUs model the bodies' hydrodynamic interaction (their b2b parameter); False: never (no b2b parameter)
    b2b: bool = True

    def body(self, name):
        return next(b for b in self.bodies if b.name == name)

    @property
    def moving(self):
        return [b for b in self.bodies if not b.fixed]


def vector(path, node, key, where, default=None, unit=False):
    """node[key] as [x, y, z] [m] (or a unit direction): three finite numbers within the lengths' range, else one
    UserError at `where`."""
    value = node.get(key, default)
    if not (
        isinstance(value, list)
        and len(value) == 3
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in value)
    ):
        raise UserError(
            path, node.line_of(key), where, "expected [x, y, z]%s, got %r" % ("" if unit else " in m", value)
        )
    value = tuple(float(x) for x in value)
    if unit:
        largest = max(abs(x) for x in value)  # scaled first: [1e200, 1e200, 0] squared overflows
        if not largest > 0:
            raise UserError(path, node.line_of(key), where, "the axis is a direction: it cannot be [0, 0, 0]")
        scaled = [x / largest for x in value]
        norm = math.sqrt(sum(x * x for x in scaled))
        value = tuple(x / norm for x in scaled)
    if any(abs(x) > RANGES["length"][1] for x in value):
        raise UserError(
            path, node.line_of(key), where, "%r is beyond %g m: check the unit" % (value, RANGES["length"][1])
        )
    return value


def _number(path, node, key, where, default=0.0, minimum=0.0):
    value = node.get(key, default)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UserError(path, node.line_of(key), where, "expected a number, got %r" % (value,))
    if value < minimum:
        raise UserError(path, node.line_of(key), where, "%g must be >= %g" % (value, minimum))
    return float(value)


def _inertia(path, node, where):
    value = node.get("inertia")

    def number(x):
        return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)

    if isinstance(value, list) and len(value) == 3 and all(number(x) for x in value):
        tensor = [[float(value[i]) if i == j else 0.0 for j in range(3)] for i in range(3)]
    elif (
        isinstance(value, list)
        and len(value) == 3
        and all(isinstance(r, list) and len(r) == 3 and all(number(x) for x in r) for r in value)
    ):
        tensor = [[float(x) for x in r] for r in value]
    else:
        raise UserError(
            path,
            node.line_of("inertia"),
            where,
            "expected the inertia about the centre of mass [kg.m2]: [Ixx, Iyy, Izz] or a 3 x 3 tensor, got %r"
            % (value,),
        )
    if any(abs(tensor[i][j] - tensor[j][i]) > 1e-9 * max(1.0, abs(tensor[i][j])) for i in range(3) for j in range(3)):
        raise UserError(path, node.line_of("inertia"), where, "the inertia tensor is not symmetric")
    import numpy as np

    eig = np.linalg.eigvalsh(np.array(tensor))
    lo, hi, unit = RANGES["inertia"]
    if not (eig.min() > 0 and eig.max() <= hi):
        raise UserError(
            path,
            node.line_of("inertia"),
            where,
            "the principal inertias %s kg.m2 must be positive and at most %g %s"
            % (", ".join("%.6g" % e for e in eig), hi, unit),
        )
    return tensor


def _revolve(path, node, where, body, default=None):
    """(sectors, panel [m]) of a body's `revolve: {sectors: N, panel: m}`, its placed hull checked to be a body of
    revolution about the vertical axis through (0, 0); `default` without the key."""
    entry = node.get("revolve")
    if entry is None:
        return default
    require_mapping(path, entry, where + ".revolve", node, "revolve")
    check_keys(path, entry, where + ".revolve", {"sectors", "panel"}, required=("sectors", "panel"))
    sectors = entry["sectors"]
    if isinstance(sectors, bool) or not isinstance(sectors, int) or not 8 <= sectors <= MAX_SECTORS:
        raise UserError(
            path,
            entry.line_of("sectors"),
            where + ".revolve.sectors",
            "expected a whole number of sectors from 8 to %d, got %r" % (MAX_SECTORS, sectors),
        )
    panel = _positive(path, entry, "panel", where + ".revolve.panel")
    from ..hydro.revolution import REVOLVED_VOLUME_TOLERANCE, meridian, revolved_volume

    placed = body.hull
    try:
        revolved: float | None = revolved_volume(meridian(placed))
    except ValueError as exc:
        revolved, problem = None, str(exc)
    wetted = placed.immersed_part().volume
    if revolved is not None and abs(revolved - wetted) > REVOLVED_VOLUME_TOLERANCE * wetted:
        problem = "revolved, its wetted volume is %.6g m3 where the mesh's is %.6g m3" % (revolved, wetted)
        revolved = None
    if revolved is None:
        raise UserError(
            path,
            node.line_of("revolve"),
            where + ".revolve",
            "%s is not a body of revolution about the vertical axis through (0, 0) as placed: %s (leave revolve out "
            "for this mesh)" % (body.source, problem),
        )
    return int(sectors), float(panel)


def _body(path, node, index, rho, bem_file):
    where = "bodies[%d]" % index
    require_mapping(path, node, where)
    check_keys(path, node, where, BODY_KEYS, required=required("body"))
    name = node["name"]
    if not isinstance(name, str) or not name.isidentifier() or name == WORLD:
        raise UserError(
            path,
            node.line_of("name"),
            where + ".name",
            "%r is not a body name (letters, digits, _; not 'world')" % (name,),
        )
    where = "bodies.%s" % name
    if ("mesh" in node) == ("geometry" in node):
        raise UserError(
            path,
            node.line,
            where,
            "give the body's hull as a mesh file (`mesh:`) or a primitive (`geometry: {type: cylinder, ...}`), one of them",
        )
    mesh, geometry = None, None
    if "mesh" in node:
        file = node["mesh"]
        mesh = resolved_file(path.parent, file)
        if mesh is None or not mesh.is_file():
            raise UserError(
                path,
                node.line_of("mesh"),
                where + ".mesh",
                "mesh file %r not found; give a file Capytaine reads (STL, GDF, ...)" % (file,),
            )
    else:
        from .geometry import parse_geometry

        geometry = parse_geometry(path, node, where + ".geometry")
    offset = vector(path, node, "mesh_offset", where + ".mesh_offset", [0.0, 0.0, 0.0])
    fixed = node.get("fixed", False)
    if not isinstance(fixed, bool):
        raise UserError(path, node.line_of("fixed"), where + ".fixed", "expected true or false, got %r" % (fixed,))
    from ..hydro.bem import hull_properties, mesh_properties

    if mesh is not None:
        _, immersed, centroid, _ = mesh_properties(path, node.line_of("mesh"), mesh, offset, where + ".mesh")
    zero = [[0.0] * 3] * 3
    body = DeviceBody(
        name,
        mesh,
        offset,
        fixed,
        0.0,
        (0.0,) * 3,
        zero,
        (0.0,) * 3,
        name,
        False,
        None,
        line=node.line,
        geometry=geometry,
    )
    if geometry is not None:
        _, immersed, centroid, _ = hull_properties(
            path, node.line_of("geometry"), body.hull, body.source, where + ".geometry"
        )
    lid = node.get("lid")
    if lid is not None and (
        isinstance(lid, bool) or not isinstance(lid, (int, float)) or not math.isfinite(lid) or not lid < 0
    ):
        raise UserError(path, node.line_of("lid"), where + ".lid", "the lid is a depth below the free surface, z < 0 m")
    refine = node.get("refine", 0)
    if isinstance(refine, bool) or not isinstance(refine, int) or not 0 <= refine <= MAX_REFINE:
        raise UserError(
            path,
            node.line_of("refine"),
            where + ".refine",
            "expected a whole number of refinements from 0 to %d (each splits every panel in four), got %r"
            % (MAX_REFINE, refine),
        )
    from .geometry import default_revolve

    default = default_revolve(geometry) if geometry is not None else None
    revolve = _revolve(path, node, where, body, default)
    if refine and (revolve is not None or geometry is not None):
        raise UserError(
            path,
            node.line_of("refine"),
            where + ".refine",
            "a revolved body or a primitive is re-panelled: leave refine out",
        )
    bem_name = node.get("bem_name", name)
    if not isinstance(bem_name, str) or not bem_name:
        raise UserError(path, node.line_of("bem_name"), where + ".bem_name", "expected the body's name in the BEM data")
    if fixed:
        extra = sorted(set(node) & {"mass", "inertia", "center_of_mass", "reference_point"})
        if extra:
            raise UserError(
                path,
                node.line_of(extra[0]),
                where + "." + extra[0],
                "a fixed body does not move: leave %s out" % ", ".join(extra),
            )
        return _completed(
            body,
            center_of_mass=tuple(centroid),
            reference_point=tuple(centroid),
            bem_name=bem_name,
            lid=lid,
            refine=refine,
            revolve=revolve,
        )
    mass = node.get("mass", "equilibrium")
    equilibrium = mass == "equilibrium"
    if equilibrium:
        mass = rho * immersed
    else:
        mass = _in_range(path, node, "mass", where + ".mass", "mass", _positive(path, node, "mass", where + ".mass"))
    com = vector(path, node, "center_of_mass", where + ".center_of_mass", list(centroid))
    inertia = _inertia(path, node, where + ".inertia") if "inertia" in node else zero  # needed if a joint turns it
    reference = vector(path, node, "reference_point", where + ".reference_point", list(com))
    drag = {}
    table = node.get("drag") or LineDict()
    require_mapping(path, table, where + ".drag", node, "drag")
    names = {d.lower(): d for d in RIGID_DOFS}
    for dof, entry in table.items():
        if dof not in names:
            raise UserError(
                path,
                table.line_of(dof),
                where + ".drag",
                "unknown DOF %r%s; use %s" % (dof, suggest(dof, list(names)), ", ".join(names)),
            )
        require_mapping(path, entry, where + ".drag." + dof, table, dof)
        check_keys(path, entry, where + ".drag." + dof, {"Cd", "area"}, required=("Cd", "area"))
        drag[names[dof]] = (
            _number(path, entry, "Cd", where + ".drag.%s.Cd" % dof),
            _number(path, entry, "area", where + ".drag.%s.area" % dof),
        )
        if drag[names[dof]][0] > MAX_DRAG_COEFFICIENT or drag[names[dof]][1] > MAX_DRAG_AREA:
            raise UserError(
                path,
                table.line_of(dof),
                where + ".drag." + dof,
                "Cd %g and area %g m2 (m5 for a rotation): at most %g and %g (a drag coefficient is of order 1)"
                % (*drag[names[dof]], MAX_DRAG_COEFFICIENT, MAX_DRAG_AREA),
            )
    return _completed(
        body,
        mass=float(mass),
        center_of_mass=com,
        inertia=inertia,
        reference_point=reference,
        bem_name=bem_name,
        equilibrium=equilibrium,
        lid=lid,
        refine=refine,
        drag=drag,
        revolve=revolve,
        inertia_given="inertia" in node,
    )


def _completed(body: DeviceBody, **fields) -> DeviceBody:
    """The body with the fields read after its hull, keeping the hull made meanwhile (it depends on none of them)."""
    done = replace(body, **fields)
    if "hull" in body.__dict__:
        done.__dict__["hull"] = body.__dict__["hull"]
    return done


def _joint(path, node, index, bodies):
    where = "joints[%d]" % index
    require_mapping(path, node, where)
    check_keys(path, node, where, JOINT_KEYS, required=required("joint"))
    name = node["name"]
    if not isinstance(name, str) or not name.isidentifier():
        raise UserError(
            path, node.line_of("name"), where + ".name", "%r is not a joint name (letters, digits, _)" % (name,)
        )
    where = "joints.%s" % name
    kind = node["type"]
    if kind not in JOINT_TYPES:
        raise UserError(
            path,
            node.line_of("type"),
            where + ".type",
            "unknown joint type %r%s; use %s" % (kind, suggest(kind, JOINT_TYPES), ", ".join(JOINT_TYPES)),
        )
    if kind in FLOATING:
        extra = sorted(set(node) & {"axis", "stiffness", "damping", "limit"})
        if extra:
            raise UserError(
                path,
                node.line_of(extra[0]),
                where + "." + extra[0],
                "a %s joint takes no %s: its axes are the still-water frame's; give a mooring or a spring as a block "
                "(MooringMatrix) on the body" % (kind, extra[0]),
            )
    elif "axis" not in node:
        raise UserError(path, node.line, where, "missing required key 'axis' ([x, y, z]) of a %s joint" % kind)
    for key in ("parent", "child"):
        other = node[key]
        allowed = [b.name for b in bodies] + ([WORLD] if key == "parent" else [])
        if other not in allowed:
            raise UserError(
                path,
                node.line_of(key),
                where + "." + key,
                "no body named %r%s; the bodies are %s" % (other, suggest(other, allowed), ", ".join(allowed)),
            )
    child = next(b for b in bodies if b.name == node["child"])
    if child.fixed:
        raise UserError(
            path, node.line_of("child"), where + ".child", "body %s is fixed: a joint cannot move it" % child.name
        )
    limit = _number(path, node, "limit", where + ".limit", None, 0.0)
    if limit is not None and not limit >= 1e-3:
        raise UserError(path, node.line_of("limit"), where + ".limit", "a travel limit is at least 0.001 (m or rad)")
    if kind in FLOATING:
        return _floating(path, node, where, kind)
    return [
        Joint(
            name,
            kind,
            node["parent"],
            node["child"],
            vector(path, node, "axis", where + ".axis", unit=True),
            vector(path, node, "origin", where + ".origin", [0.0, 0.0, 0.0]),
            _number(path, node, "stiffness", where + ".stiffness"),
            _number(path, node, "damping", where + ".damping"),
            limit,
            node.line,
        )
    ]


def _floating(path, node, where, kind):
    """A planar or free joint as its chain of one-DOF joints `<name>_<dof>` (FLOATING) through frames between the
    parent and the child (named `<child>.<dof>`, not bodies), all through the joint's origin."""
    origin = vector(path, node, "origin", where + ".origin", [0.0, 0.0, 0.0])
    dofs = FLOATING[kind]
    frames = [node["parent"]] + ["%s.%s" % (node["child"], dof) for dof, _, _ in dofs[:-1]] + [node["child"]]
    return [
        Joint(
            "%s_%s" % (node["name"], dof),
            one,
            frames[k],
            frames[k + 1],
            axis,
            origin,
            0.0,
            0.0,
            None,
            node.line,
            floating=node["name"],
        )
        for k, (dof, one, axis) in enumerate(dofs)
    ]


def _ordered(path, joints, bodies):
    """The joints from the world outward; refuses a loop, a body moved by two joints, a moving body without one."""
    by_child: dict[str, Any] = {}
    for j in joints:
        if j.child in by_child:
            raise UserError(
                path,
                j.line,
                "joints.%s" % j.name,
                "body %s is the child of two joints (%s and %s): a chain is a tree, each body has one joint to its parent"
                % (j.child, by_child[j.child].floating or by_child[j.child].name, j.floating or j.name),
            )
        by_child[j.child] = j
    for b in bodies:
        if not b.fixed and b.name not in by_child:
            raise UserError(
                path,
                b.line,
                "bodies.%s" % b.name,
                "body %s has no joint and is not fixed: give it a joint (parent world for a free heave) or `fixed: true`"
                % b.name,
            )
    ordered: list[Any] = []
    placed = {WORLD} | {b.name for b in bodies if b.fixed}
    while len(ordered) < len(joints):
        ready = [j for j in joints if j not in ordered and j.parent in placed]
        if not ready:
            j = next(j for j in joints if j not in ordered)
            raise UserError(
                path,
                j.line,
                "joints.%s" % j.name,
                "the joints form a loop (body %s never reaches the world): a chain is a tree from the world" % j.child,
            )
        for j in ready:
            ordered.append(j)
            placed.add(j.child)
    if len({j.name for j in joints}) != len(joints):
        raise UserError(path, 0, "joints", "two joints have one name")
    return ordered


def _check_inertia(path, bodies, joints):
    """Refuse a body without `inertia` that a revolute joint turns (through its chain of joints to the world)."""
    by_child = {j.child: j for j in joints}
    for b in bodies:
        if b.fixed or b.inertia_given:
            continue
        name = b.name
        while name in by_child:
            joint = by_child[name]
            if joint.type == "revolute":
                raise UserError(
                    path,
                    b.line,
                    "bodies.%s" % b.name,
                    "missing required key 'inertia' ([Ixx, Iyy, Izz] about the centre of mass, kg.m2): joint %s turns "
                    "body %s" % (joint.name, b.name),
                )
            name = joint.parent


#: the variables every device FMU has besides its joints' and bodies' (blocks/chain_buoy.py, devices.model)
FIXED_VARIABLES = ("max_substep", "E_mech", "E_damping", "E_stop", "stop_hits", "E_rad", "t_event", "quad_drag", "b2b")


def _check_variable_names(path, bodies, joints):
    """Refuse joints and bodies whose FMU variables would share a name (a joint spar_z_rate beside spar_z's rate, a
    joint E_mech): pythonfmu would refuse the FMU after the BEM solve."""
    owner = {name: "the FMU's own %s" % name for name in FIXED_VARIABLES}
    for b in bodies:
        for dof in RIGID_DOFS:
            out = "%s_%s" % (b.name, dof.lower())
            for name in (out, "F_exc_" + out, "W_F_exc_" + out):
                owner.setdefault(name, "body %s's %s" % (b.name, name))
    for j in joints:
        force = ("F_" if j.floating else "F_pto_") + j.name
        suffixes = ("", "_rate", "_acc", "_0", "_rate0", "_k", "_c", "_limit")
        for name in [j.name + s for s in suffixes] + ["F_rad_" + j.name, force, "W_" + force]:
            mine = "joint %s's %s" % (j.floating or j.name, name)
            if owner.setdefault(name, mine) != mine:
                raise UserError(
                    path,
                    j.line,
                    "joints.%s" % (j.floating or j.name),
                    "its FMU variable %s is also %s: rename the joint" % (name, owner[name]),
                )


def load_device(path):
    """Read and check a device file; returns a DeviceSpec."""
    path = Path(path)
    doc = load_yaml(path)
    require_mapping(path, doc, "top level")
    check_keys(path, doc, "top level", TOP_KEYS, required=required("top"))
    name = doc["name"]
    if not isinstance(name, str) or not name.isidentifier() or len(name) > MAX_NAME:
        raise UserError(
            path,
            doc.line_of("name"),
            "name",
            "'%s' is not a name (letters, digits, _; at most %d: it names files)" % (str(name)[:80], MAX_NAME),
        )
    water = doc.get("water") or {}
    require_mapping(path, water, "water", doc, "water")
    check_keys(path, water, "water", keys("water"))
    rho = _positive(path, water, "rho", "water.rho", default("water", "rho"))
    rho = _in_range(path, water, "rho", "water.rho", "rho", rho)
    g = _in_range(path, water, "g", "water.g", "g", _positive(path, water, "g", "water.g", default("water", "g")))
    depth = _positive(path, water, "depth", "water.depth", default("water", "depth"), allow_inf=True)
    if depth != math.inf:
        _in_range(path, water, "depth", "water.depth", "water_depth", depth)

    bem = doc["bem"]
    require_mapping(path, bem, "bem", doc, "bem")
    check_keys(path, bem, "bem", BEM_KEYS)
    bem_file, bem_format, omegas = None, "capytaine", []
    if ("file" in bem) == ("solve" in bem):
        raise UserError(
            path,
            doc.line_of("bem"),
            "bem",
            "give either `solve: capytaine` (with frequencies) or `file:` (BEM data: Capytaine NetCDF or WAMIT .out)",
        )
    if "file" in bem:
        file = bem["file"]
        bem_file = resolved_file(path.parent, file)
        if bem_file is None or not bem_file.is_file():
            raise UserError(path, bem.line_of("file"), "bem.file", "BEM data file %r not found" % (file,))
        bem_format = bem.get("format", "wamit" if bem_file.suffix.lower() == ".out" else "capytaine")
        if bem_format not in BEM_FORMATS:
            raise UserError(
                path,
                bem.line_of("format"),
                "bem.format",
                "unknown format %r; use %s" % (bem_format, " or ".join(BEM_FORMATS)),
            )
        if "frequencies" in bem:
            raise UserError(
                path,
                bem.line_of("frequencies"),
                "bem.frequencies",
                "imported BEM data has its own frequencies: leave them out",
            )
    else:
        if bem["solve"] != "capytaine":
            raise UserError(
                path, bem.line_of("solve"), "bem.solve", "the solver is capytaine, got %r" % (bem["solve"],)
            )
        omegas = frequency_grid(path, bem, "frequencies", "bem.frequencies")
    method = bem.get("method", default("bem", "method"))
    if method not in BEM_METHODS or (bem_file is not None and "method" in bem):
        raise UserError(
            path,
            bem.line_of("method"),
            "bem.method",
            "Capytaine's method is indirect or direct (for our own solve only), got %r" % (method,),
        )
    waves = doc.get("waves") or LineDict()
    require_mapping(path, waves, "waves", doc, "waves")
    check_keys(path, waves, "waves", keys("waves"))
    wave_max = _positive(path, waves, "max", "waves.max") if "max" in waves else None
    if wave_max is not None and omegas and not omegas[0] < wave_max <= omegas[-1]:
        raise UserError(
            path,
            waves.line_of("max"),
            "waves.max",
            "the waves' band must end inside the frequency grid (%g to %g rad/s)" % (omegas[0], omegas[-1]),
        )

    fit = doc.get("fit") or {}
    require_mapping(path, fit, "fit", doc, "fit")
    check_keys(path, fit, "fit", keys("fit"))
    fit_max = _positive(path, fit, "max", "fit.max") if "max" in fit else None
    accept_fit = doc.get("accept_fit", default("top", "accept_fit"))
    if not isinstance(accept_fit, bool):
        raise UserError(path, doc.line_of("accept_fit"), "accept_fit", "expected true or false, got %r" % (accept_fit,))
    b2b = doc.get("b2b", default("top", "b2b"))
    if not isinstance(b2b, bool):
        raise UserError(path, doc.line_of("b2b"), "b2b", "expected true or false, got %r" % (b2b,))
    nodes = doc["bodies"]
    if not isinstance(nodes, list) or not nodes:
        raise UserError(path, doc.line_of("bodies"), "bodies", "expected a list of bodies")
    bodies = [_body(path, node, k, rho, bem_file) for k, node in enumerate(nodes)]
    names = [b.name for b in bodies]
    for b in bodies:
        if names.count(b.name) > 1:
            raise UserError(path, b.line, "bodies.%s" % b.name, "two bodies are named %s" % b.name)
    if not any(not b.fixed for b in bodies):
        raise UserError(path, doc.line_of("bodies"), "bodies", "every body is fixed: nothing moves")
    nodes = doc["joints"]
    if not isinstance(nodes, list) or not nodes:
        raise UserError(path, doc.line_of("joints"), "joints", "expected a list of joints")
    joints = _ordered(path, [j for k, node in enumerate(nodes) for j in _joint(path, node, k, bodies)], bodies)
    body_outputs = {"%s_%s" % (b.name, d.lower()) for b in bodies for d in RIGID_DOFS}
    for j in joints:
        if j.name in body_outputs or j.name in names:
            raise UserError(
                path,
                j.line,
                "joints.%s" % j.name,
                "the joint's name %s is that of a body or a body's DOF output; rename the joint" % j.name,
            )
    _check_variable_names(path, bodies, joints)
    description = str(doc.get("description", ""))
    bad = next((k for k, c in enumerate(description) if ord(c) < 32 or 127 <= ord(c) < 160), None)
    if bad is not None:
        raise UserError(
            path,
            doc.line_of("description"),
            "description",
            "a control character (U+%04X) at character %d: the FMUs' XML cannot hold it" % (ord(description[bad]), bad),
        )
    if depth != math.inf:
        for b in bodies:
            bottom = float(b.hull.vertices[:, 2].min())
            if bottom < -depth - 1e-6:
                raise UserError(
                    path,
                    b.line,
                    "bodies.%s.%s" % (b.name, "mesh" if b.mesh is not None else "geometry"),
                    "the %s reaches z = %g m, below the seabed at %g m"
                    % ("mesh" if b.mesh is not None else "hull", bottom, -depth),
                )
    _check_inertia(path, bodies, joints)
    return DeviceSpec(
        path,
        name,
        description,
        rho,
        g,
        depth,
        bodies,
        joints,
        bem_file,
        bem_format,
        omegas,
        method,
        wave_max,
        fit_max,
        {k: doc.line_of(k) for k in doc},
        accept_fit,
        b2b,
    )
