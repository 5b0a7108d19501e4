"""Body files: a floating body as data (geometry, water, degrees of freedom, mass, BEM settings), checked.

See blocks/bodies/*.yaml and the README. Every problem is a UserError naming the file, the line and
the entry. Lengths m, masses kg, inertias kg.m2, angular frequencies rad/s.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..keys import BODY
from ..yamlio import LineDict, check_keys, load_yaml, require_mapping, resolved_file, suggest

GEOMETRIES = {
    "cylinder": {"type", "radius", "height", "draft"},
    "sphere": {"type", "radius", "draft"},
    "mesh": {"type", "file"},
}
DOFS = ("heave", "pitch")
TOP_KEYS = BODY.keys("top")


@dataclass
class BodySpec:
    path: Path
    name: str
    description: str
    geometry: dict  # type, and radius/height/draft or file (resolved)
    water_depth: float  # m (inf: deep water)
    rho: float  # kg/m3
    g: float  # m/s2
    dofs: list  # 'heave', optionally 'pitch'
    mass: float  # kg
    center_of_mass: tuple  # m
    inertia: float | None  # kg.m2, about the centre of mass and the y axis (pitch); None without pitch
    omegas: list  # rad/s, the BEM frequency grid
    wave_max: float  # rad/s: the wave FMUs accept waves up to this frequency (a part of the grid)
    resolution: tuple  # Capytaine's mesh resolution for the geometry
    lid: float | None = None  # z of the lid that removes irregular frequencies (m, below 0), or None
    travel: float = 2.0  # m: the heave travel limit |z| <= travel of the buoy FMU
    lines: dict = field(default_factory=dict)  # entry -> line, for messages

    def fail(self, entry, message):
        raise UserError(self.path, self.lines.get(entry.split(".")[0], 0), entry, message)


def _positive(path, node, key, where, default=None, allow_inf=False):
    value = node.get(key, default)
    if value is None:
        raise UserError(path, getattr(node, "line", 0), where, "missing required key '%s'" % key)
    if allow_inf and value in ("infinite", "inf", float("inf")):
        return math.inf
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UserError(
            path,
            node.line_of(key) if key in node else getattr(node, "line", 0),
            where,
            "expected a number%s, got %r" % (" or 'infinite'" if allow_inf else "", value),
        )
    if not value > 0:
        raise UserError(path, node.line_of(key), where, "%s = %g must be > 0" % (key, value))
    return float(value)


#: the physical ranges a body file's numbers must lie in (SI units): beyond them a unit is wrong, or the BEM solve
#: would not end (frequencies, panels)
RANGES = {
    "rho": (100.0, 5000.0, "kg/m3"),
    "g": (0.1, 100.0, "m/s2"),
    "water_depth": (0.1, 1e5, "m"),
    "length": (1e-3, 1e4, "m"),  # radius, height, draft
    "mass": (1e-3, 1e10, "kg"),
    "inertia": (1e-6, 1e14, "kg.m2"),
    "travel": (1e-3, 1e3, "m"),
    "frequency": (1e-3, 50.0, "rad/s"),
}
MAX_FREQUENCIES = 1000
MIN_FREQUENCIES = 10  # the radiation fit needs a grid to fit
MAX_PANELS = 10_000  # of a primitive's mesh (a dense BEM solve grows as its square)


def _in_range(path, node, key, where, kind, value):
    lo, hi, unit = RANGES[kind]
    if not lo <= value <= hi:
        raise UserError(
            path,
            node.line_of(key) if key in node else getattr(node, "line", 0),
            where,
            "%g %s is outside the range a body can have, [%g, %g] %s: check the unit" % (value, unit, lo, hi, unit),
        )
    return value


def frequency_grid(path, parent, key, where):
    """The equally spaced BEM frequencies [rad/s] of `parent[key]`, {min, max, count} (a body's or a device's),
    checked: a bad one is one line naming the file and `where`."""
    freq = parent.get(key)
    require_mapping(path, freq, where, parent, key)
    check_keys(path, freq, where, {"min", "max", "count"}, required=("min", "max", "count"))
    w0 = _in_range(path, freq, "min", where + ".min", "frequency", _positive(path, freq, "min", where + ".min"))
    w1 = _in_range(path, freq, "max", where + ".max", "frequency", _positive(path, freq, "max", where + ".max"))
    count = freq["count"]
    if (
        isinstance(count, bool)
        or not isinstance(count, int)
        or not MIN_FREQUENCIES <= count <= MAX_FREQUENCIES
        or not w1 > w0
    ):
        raise UserError(
            path,
            freq.line,
            where,
            "give min < max [rad/s] and a whole count from %d to %d (got min %g, max %g, count %r)"
            % (MIN_FREQUENCIES, MAX_FREQUENCIES, w0, w1, count),
        )
    return [w0 + (w1 - w0) * k / (count - 1) for k in range(count)]


def cylinder_volume(radius, depth):
    """Volume [m3] of a vertical cylinder of the given radius below z = -depth ... 0."""
    return math.pi * radius * radius * depth


def sphere_cap_volume(radius, depth):
    """Volume [m3] of a sphere of the given radius, centred at z = depth - radius, below z = 0."""
    return math.pi * depth * depth * (3.0 * radius - depth) / 3.0


def _sphere_draft(radius, volume):
    """The depth of a sphere's cap of the given volume (bisection: the volume rises with the depth)."""
    lo, hi = 0.0, 2.0 * radius
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if sphere_cap_volume(radius, mid) < volume else (lo, mid)
    return 0.5 * (lo + hi)


def load_body(path):
    """Read and check a body file; returns a BodySpec (mass, draft and inertia settled)."""
    path = Path(path)
    doc = load_yaml(path)
    require_mapping(path, doc, "top level")
    check_keys(path, doc, "top level", TOP_KEYS, required=BODY.required("top"))
    name = doc["name"]
    if not isinstance(name, str) or not name.isidentifier():
        raise UserError(path, doc.line_of("name"), "name", "'%s' is not a name (letters, digits, _)" % (name,))
    lines = {k: doc.line_of(k) for k in doc}

    geo = doc["geometry"]
    require_mapping(path, geo, "geometry", doc, "geometry")
    kind = geo.get("type")
    if not isinstance(kind, str) or kind not in GEOMETRIES:
        raise UserError(
            path,
            geo.line_of("type") if "type" in geo else doc.line_of("geometry"),
            "geometry.type",
            "unknown geometry '%s'%s; use one of: %s" % (kind, suggest(kind, GEOMETRIES), ", ".join(GEOMETRIES)),
        )
    check_keys(path, geo, "geometry", GEOMETRIES[kind], required=("type",))
    rho = _in_range(path, doc, "rho", "rho", "rho", _positive(path, doc, "rho", "rho", 1030.0))
    g = _in_range(path, doc, "g", "g", "g", _positive(path, doc, "g", "g", 9.81))
    depth = _positive(path, doc, "water_depth", "water_depth", math.inf, allow_inf=True)
    if depth != math.inf:
        _in_range(path, doc, "water_depth", "water_depth", "water_depth", depth)

    dofs = doc.get("dofs", ["heave"])
    if (
        not isinstance(dofs, list)
        or not dofs
        or any(d not in DOFS for d in dofs)
        or "heave" not in dofs
        or len(set(dofs)) != len(dofs)
    ):
        raise UserError(path, doc.line_of("dofs"), "dofs", "expected [heave] or [heave, pitch], got %r" % (dofs,))
    dofs = [d for d in DOFS if d in dofs]

    mass = doc.get("mass", "equilibrium")
    if mass != "equilibrium":
        mass = _in_range(path, doc, "mass", "mass", "mass", _positive(path, doc, "mass", "mass"))
    geometry: dict[str, Any] = {"type": kind}
    if kind in ("cylinder", "sphere"):
        radius = _in_range(
            path, geo, "radius", "geometry.radius", "length", _positive(path, geo, "radius", "geometry.radius")
        )
        geometry["radius"] = radius
        if kind == "cylinder":
            height = _in_range(
                path, geo, "height", "geometry.height", "length", _positive(path, geo, "height", "geometry.height")
            )
            geometry["height"] = height
            full = cylinder_volume(radius, height)
            volume_at = lambda d: cylinder_volume(radius, d)  # noqa: E731
        else:
            height = 2.0 * radius
            full = 4.0 / 3.0 * math.pi * radius**3
            volume_at = lambda d: sphere_cap_volume(radius, d)  # noqa: E731
        if "draft" in geo:
            draft = _in_range(
                path, geo, "draft", "geometry.draft", "length", _positive(path, geo, "draft", "geometry.draft")
            )
            if draft >= height:
                raise UserError(
                    path,
                    geo.line_of("draft"),
                    "geometry.draft",
                    "draft %g m is not less than the "
                    "body's height %g m: it would sink; give a smaller draft" % (draft, height),
                )
            equilibrium = rho * volume_at(draft)
            if mass != "equilibrium" and abs(mass - equilibrium) > 1e-6 * equilibrium:
                raise UserError(
                    path,
                    doc.line_of("mass"),
                    "mass",
                    "mass %g kg does not float at the draft %g m "
                    "(rho V = %.6g kg): give the mass or the draft, not both" % (mass, draft, equilibrium),
                )
            mass = equilibrium
        elif mass == "equilibrium":
            raise UserError(path, geo.line, "geometry", "give the draft (or the mass) of the %s" % kind)
        else:
            if mass >= rho * full:
                raise UserError(
                    path,
                    doc.line_of("mass"),
                    "mass",
                    "a %s of %.6g m3 cannot float %g kg: it floats "
                    "at most %.6g kg (rho V); lighten it" % (kind, full, mass, rho * full),
                )
            draft = mass / (rho * math.pi * radius**2) if kind == "cylinder" else _sphere_draft(radius, mass / rho)
        geometry["draft"] = draft
        # a uniform solid: its centroid (above the keel at height/2) and its inertia about a horizontal axis
        centroid = (0.0, 0.0, height / 2.0 - draft)
        pitch_inertia = mass * (3.0 * radius**2 + height**2) / 12.0 if kind == "cylinder" else 0.4 * mass * radius**2
    else:
        file = geo.get("file")
        if isinstance(file, str) and "\0" in file:
            raise UserError(path, geo.line_of("file"), "geometry.file", "the mesh path holds a NUL character")
        mesh_file = resolved_file(path.parent, file)
        if mesh_file is None or not mesh_file.is_file():
            raise UserError(
                path,
                geo.line_of("file") if "file" in geo else geo.line,
                "geometry.file",
                "mesh file %r not found%s; give a file Capytaine reads (STL, GDF, MAR, ...)"
                % (file, " (looked for %s)" % mesh_file if mesh_file else ""),
            )
        geometry["file"] = mesh_file
        from .bem import mesh_properties

        volume, immersed, centroid, pitch_per_kg = mesh_properties(path, geo.line_of("file"), mesh_file)
        equilibrium = rho * immersed
        if mass == "equilibrium":
            mass = equilibrium
        elif abs(mass - equilibrium) > 1e-3 * equilibrium:
            raise UserError(
                path,
                doc.line_of("mass"),
                "mass",
                "mass %g kg does not float the mesh as placed "
                "(rho V = %.6g kg below z = 0): move the mesh or leave the mass out" % (mass, equilibrium),
            )
        pitch_inertia = pitch_per_kg * mass

    com = doc.get("center_of_mass", list(centroid))
    if not (
        isinstance(com, list)
        and len(com) == 3
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in com)
    ):
        raise UserError(path, doc.line_of("center_of_mass"), "center_of_mass", "expected [x, y, z] in m")
    inertia = None
    if "pitch" in dofs:
        inertia = (
            pitch_inertia
            if "inertia" not in doc
            else _in_range(path, doc, "inertia", "inertia", "inertia", _positive(path, doc, "inertia", "inertia"))
        )

    omegas = frequency_grid(path, doc, "frequencies", "frequencies")
    w0, w1 = omegas[0], omegas[-1]
    waves = doc.get("waves") or LineDict()
    require_mapping(path, waves, "waves", doc, "waves")
    check_keys(path, waves, "waves", {"max"})
    wave_max = _positive(path, waves, "max", "waves.max", w1)
    if not w0 < wave_max <= w1:
        raise UserError(
            path,
            waves.line_of("max"),
            "waves.max",
            "the waves' band must end inside the frequency grid (%g to %g rad/s), got %g" % (w0, w1, wave_max),
        )

    mesh = doc["mesh"]
    require_mapping(path, mesh, "mesh", doc, "mesh")
    check_keys(path, mesh, "mesh", {"resolution", "lid"}, required=() if kind == "mesh" else ("resolution",))
    sizes = {"cylinder": 3, "sphere": 2, "mesh": 0}[kind]
    resolution = mesh.get("resolution", [])
    if kind == "mesh":
        if resolution:
            raise UserError(
                path,
                mesh.line_of("resolution"),
                "mesh.resolution",
                "a mesh file has its own panels; leave the resolution out",
            )
    elif not (
        isinstance(resolution, list)
        and len(resolution) == sizes
        and all(isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in resolution)
    ):
        raise UserError(
            path,
            mesh.line_of("resolution"),
            "mesh.resolution",
            "a %s's resolution is %d whole numbers "
            "%s" % (kind, sizes, "[radial, azimuthal, vertical]" if kind == "cylinder" else "[polar, azimuthal]"),
        )
    panels = (
        (resolution[1] * (2 * resolution[0] + resolution[2]) if kind == "cylinder" else math.prod(resolution))
        if (kind != "mesh")
        else 0
    )  # a closed cylinder: two discs and the side, each ring of `azimuthal` panels
    if panels > MAX_PANELS:
        raise UserError(
            path,
            mesh.line_of("resolution"),
            "mesh.resolution",
            "%s gives more than %d panels: the BEM solve would take hours; give a coarser mesh"
            % (resolution, MAX_PANELS),
        )
    lid = mesh.get("lid")
    if lid is not None and (
        isinstance(lid, bool) or not isinstance(lid, (int, float)) or not math.isfinite(lid) or not lid < 0
    ):
        raise UserError(path, mesh.line_of("lid"), "mesh.lid", "the lid is a depth below the free surface, z < 0 m")
    keel: float | None = geometry.get("draft")
    if lid is not None and keel is not None and not -lid < keel:
        raise UserError(
            path,
            mesh.line_of("lid"),
            "mesh.lid",
            "the lid at z = %g m is not inside the body (its keel is at z = %g m): give a lid between them"
            % (lid, -keel),
        )
    if depth != math.inf and keel is not None and not depth > keel:
        raise UserError(
            path,
            doc.line_of("water_depth"),
            "water_depth",
            "the water (%g m) is not deeper than the body's draft (%g m): it would sit on the seabed" % (depth, keel),
        )
    travel = _in_range(path, doc, "travel", "travel", "travel", _positive(path, doc, "travel", "travel", 2.0))
    return BodySpec(
        path,
        name,
        str(doc.get("description", "")),
        geometry,
        depth,
        rho,
        g,
        dofs,
        float(mass),
        tuple(float(x) for x in com),
        inertia,
        omegas,
        wave_max,
        tuple(resolution),
        lid,
        travel,
        lines,
    )
