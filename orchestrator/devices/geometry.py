"""A device body's hull from a primitive (`geometry:` in place of `mesh:`), closed, in the still-water frame.

The shapes and their keys (lengths in m; z up, the free surface at z = 0; each about the vertical axis through
(0, 0), moved by the body's `mesh_offset`):

- `cylinder`: radius, height, draft (a vertical cylinder, its bottom at z = -draft)
- `annulus`: inner_radius, outer_radius, height, draft (a ring: a float around a spar)
- `disk`: radius, thickness, z (a submerged plate, its mid-plane at height z < 0)
- `sphere`: radius, draft
- `box`: length (along x), width (along y), height, draft
- `profile`: points, [[r, z], ...] a meridian from the axis to the axis or a closed loop, revolved

All but the box are bodies of revolution: our solve revolves their wetted meridian (the body's `revolve`, by
default DEFAULT_SECTORS sectors and panels of the largest dimension / PANELS_PER_SIZE along the meridian), which
lets Capytaine use the symmetry. The box is meshed by Capytaine with panels of that size.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import UserError
from ..hydro.body import RANGES, _in_range, _positive
from ..yamlio import check_keys, require_mapping, suggest

#: the keys of each shape (besides `type`)
SHAPES = {
    "cylinder": ("radius", "height", "draft"),
    "annulus": ("inner_radius", "outer_radius", "height", "draft"),
    "disk": ("radius", "thickness", "z"),
    "sphere": ("radius", "draft"),
    "box": ("length", "width", "height", "draft"),
    "profile": ("points",),
}
#: sectors of a primitive revolved for our solve, unless its `revolve` says otherwise
DEFAULT_SECTORS = 64
#: a primitive's panels are at most its largest dimension over this, unless its `revolve` says otherwise
PANELS_PER_SIZE = 16
#: sectors of the closed hull a primitive of revolution is described by (its volume 4e-4 short of the exact: our solve revolves it in fewer, 1.6e-3 short at 64)
HULL_SECTORS = 128
#: points on a sphere's meridian (a half circle)
SPHERE_POINTS = 64


def parse_geometry(path, node, where: str) -> dict:
    """The body's `geometry:` checked: {"type": shape, its keys as floats (points as [(r, z)])}."""
    geo = node["geometry"]
    require_mapping(path, geo, where, node, "geometry")
    kind = geo.get("type")
    if kind not in SHAPES:
        raise UserError(
            path,
            geo.line_of("type") if "type" in geo else node.line_of("geometry"),
            where + ".type",
            "unknown shape %r%s; use one of: %s" % (kind, suggest(str(kind), list(SHAPES)), ", ".join(SHAPES)),
        )
    check_keys(path, geo, where, {"type", *SHAPES[kind]}, required=("type", *SHAPES[kind]))
    shape: dict = {"type": kind}
    for key in SHAPES[kind]:
        if key == "points":
            shape["points"] = _points(path, geo, where + ".points")
        elif key == "z":
            value = geo["z"]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not -RANGES["length"][1] < value < 0:
                raise UserError(
                    path, geo.line_of("z"), where + ".z", "the disk's mid-plane is a height below the surface, z < 0 m"
                )
            shape["z"] = float(value)
        else:
            shape[key] = _in_range(
                path, geo, key, where + "." + key, "length", _positive(path, geo, key, where + "." + key)
            )
    if kind in ("cylinder", "annulus", "box") and not shape["draft"] < shape["height"]:
        raise UserError(
            path, geo.line_of("draft"), where + ".draft", "the draft must be less than the height (a floating hull)"
        )
    if kind == "sphere" and not shape["draft"] < 2 * shape["radius"]:
        raise UserError(path, geo.line_of("draft"), where + ".draft", "the draft must be less than the diameter")
    if kind == "annulus" and not shape["inner_radius"] < shape["outer_radius"]:
        raise UserError(
            path, geo.line_of("inner_radius"), where + ".inner_radius", "the inner radius must be less than the outer"
        )
    if kind == "disk" and not shape["z"] + shape["thickness"] / 2 < 0:
        raise UserError(
            path, geo.line_of("thickness"), where + ".thickness", "the disk reaches the surface: lower z or thin it"
        )
    return shape


def _points(path, geo, where):
    points = geo["points"]
    ok = isinstance(points, list) and len(points) >= 3
    ok = ok and all(
        isinstance(p, list)
        and len(p) == 2
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in p)
        for p in points
    )
    if not ok or any(p[0] < 0 for p in points):
        raise UserError(
            path,
            geo.line_of("points"),
            where,
            "expected at least 3 points [r, z] in m (r >= 0), a meridian from the axis to the axis or a closed loop",
        )
    line = [(float(r), float(z)) for r, z in points]
    if not (line[0][0] == 0 and line[-1][0] == 0) and line[0] != line[-1]:
        raise UserError(
            path,
            geo.line_of("points"),
            where,
            "the meridian must start and end on the axis (r = 0), or end where it starts (a ring)",
        )
    return line


def meridian_points(shape: dict) -> list[tuple[float, float]]:
    """The closed meridian (r, z) [m] of a shape of revolution: from the axis to the axis, or a loop."""
    kind = shape["type"]
    if kind == "cylinder":
        top, bottom, r = shape["height"] - shape["draft"], -shape["draft"], shape["radius"]
        return [(0.0, top), (r, top), (r, bottom), (0.0, bottom)]
    if kind == "annulus":
        top, bottom = shape["height"] - shape["draft"], -shape["draft"]
        inner, outer = shape["inner_radius"], shape["outer_radius"]
        return [(inner, top), (outer, top), (outer, bottom), (inner, bottom), (inner, top)]
    if kind == "disk":
        r, half, z = shape["radius"], shape["thickness"] / 2, shape["z"]
        return [(0.0, z + half), (r, z + half), (r, z - half), (0.0, z - half)]
    if kind == "sphere":
        r, centre = shape["radius"], shape["radius"] - shape["draft"]
        angles = np.linspace(0.0, math.pi, SPHERE_POINTS + 1)
        return [
            (0.0 if k in (0, SPHERE_POINTS) else r * math.sin(a), centre + r * math.cos(a))
            for k, a in enumerate(angles)
        ]
    return list(shape["points"])


def size(shape: dict) -> float:
    """The shape's largest dimension [m] (its panels' scale)."""
    if shape["type"] == "box":
        return max(shape["length"], shape["width"], shape["height"])
    points = np.array(meridian_points(shape))
    return float(max(2 * points[:, 0].max(), np.ptp(points[:, 1])))


def default_revolve(shape: dict) -> tuple[int, float] | None:
    """(sectors, panel [m]) our solve revolves the shape with unless the body says; None for a box."""
    if shape["type"] == "box":
        return None
    return DEFAULT_SECTORS, size(shape) / PANELS_PER_SIZE


def hull(shape: dict, name: str):
    """The shape's closed hull, a Capytaine mesh (normals outward), in the still-water frame before mesh_offset."""
    from ..hydro.bem import _capytaine

    cpt = _capytaine()
    if shape["type"] == "box":
        length, width, height = shape["length"], shape["width"], shape["height"]
        panel = size(shape) / PANELS_PER_SIZE
        return cpt.mesh_parallelepiped(
            size=(length, width, height),
            center=(0.0, 0.0, height / 2 - shape["draft"]),
            resolution=tuple(max(1, math.ceil(x / panel)) for x in (length, width, height)),
            name=name,
        )
    points = np.array(meridian_points(shape))
    angles = np.linspace(0.0, 2 * math.pi, HULL_SECTORS, endpoint=False)
    # vertex (i, j): meridian point i turned by angle j
    vertices = np.stack(
        [
            np.outer(points[:, 0], np.cos(angles)),
            np.outer(points[:, 0], np.sin(angles)),
            np.repeat(points[:, 1:], len(angles), 1),
        ],
        axis=-1,
    ).reshape(-1, 3)
    sectors = len(angles)
    j = np.arange(sectors)
    faces = []
    for i, ((r0, _), (r1, _)) in enumerate(zip(points[:-1], points[1:])):
        a, b = i * sectors + j, (i + 1) * sectors + j  # this point's and the next one's vertices
        a1, b1 = i * sectors + (j + 1) % sectors, (i + 1) * sectors + (j + 1) % sectors
        if r0 == 0 and r1 == 0:
            continue
        if r0 == 0:  # a triangle at the axis (Capytaine's: its last vertex repeated)
            faces.append(np.stack([a, b, b1, b1], axis=1))
        elif r1 == 0:
            faces.append(np.stack([a, b, a1, a1], axis=1))
        else:
            faces.append(np.stack([a, b, b1, a1], axis=1))
    quads = np.concatenate(faces)
    mesh = cpt.Mesh(vertices, quads, name=name, auto_clean=False, auto_check=False)
    if float(np.sum(mesh.faces_areas * mesh.faces_normals[:, 2] * mesh.faces_centers[:, 2])) < 0:  # inward
        triangle = quads[:, 2] == quads[:, 3]
        flipped = np.where(triangle[:, None], quads[:, [2, 1, 0, 0]], quads[:, ::-1])
        mesh = cpt.Mesh(vertices, flipped, name=name, auto_clean=False, auto_check=False)
    return mesh
