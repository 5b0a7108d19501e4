"""A body of revolution re-panelled from its mesh file: its meridian cut out and revolved.

A coarse STL of a body of revolution (WEC-Sim's RM3: a 0.1 m heave plate under 5 m fan triangles) is what the
body is, not how a panel method wants it: `revolved_mesh` cuts the mesh by a half-plane through the vertical axis,
keeps the wetted meridian (z <= 0) and revolves it in `sectors` equal sectors with panels of at most `panel` m along
it, cosine-spaced towards each corner of the meridian, as a Capytaine RotationSymmetricMesh: its solve exploits the
symmetry (one sector's interactions with the whole), so finer panels cost less than the STL refined.
Written here: Capytaine revolves a profile (sorted by height, one radius per height: not RM3's plate), but does not
cut a meridian out of a mesh.
"""

from __future__ import annotations

import math

import numpy as np

#: the wetted meridian's volume of revolution within this fraction of its mesh file's wetted volume (a mesh's
#: polygons lie inside the circles of revolution: 1.6 % for 20 sectors); beyond, it is not a body of revolution
REVOLVED_VOLUME_TOLERANCE = 0.05
#: of the mesh's size: points closer than this are one point
_SNAP = 1e-7
#: a corner of the meridian is where its direction turns by more than this [rad]
_CORNER = 1e-3


def _cut_segments(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray, scale: float):
    """The segments [((r, z), (r, z), (n_r, n_z))] where the half-plane y = 0, x >= 0 cuts the faces (each
    with its face's normal in that plane)."""
    eps = _SNAP * scale
    segments = []
    for face, normal in zip(faces, normals):
        corners = [vertices[i] for i in dict.fromkeys(face)]  # a triangle repeats its last vertex
        for tri in [(corners[0], corners[k], corners[k + 1]) for k in range(1, len(corners) - 1)]:
            points = []
            for k in range(3):
                a, b = tri[k], tri[(k + 1) % 3]
                if abs(a[1]) <= eps:
                    points.append(a)
                if (a[1] > eps and b[1] < -eps) or (a[1] < -eps and b[1] > eps):
                    points.append(a + (b - a) * (a[1] / (a[1] - b[1])))
            unique: list[np.ndarray] = []
            for p in points:
                if all(np.hypot(p[0] - q[0], p[2] - q[2]) > eps for q in unique):
                    unique.append(p)
            if len(unique) != 2:
                continue
            (x0, _, z0), (x1, _, z1) = unique
            if x0 < -eps and x1 < -eps:
                continue
            if x0 < 0 or x1 < 0:  # across the axis: keep the half x >= 0
                s = x0 / (x0 - x1)
                zc = z0 + s * (z1 - z0)
                x0, z0, x1, z1 = (0.0, zc, x1, z1) if x0 < 0 else (x0, z0, 0.0, zc)
            if math.hypot(x1 - x0, z1 - z0) > eps:
                segments.append(((max(x0, 0.0), z0), (max(x1, 0.0), z1), (normal[0], normal[2])))
    return segments


def _chains(segments, scale: float) -> list[list[tuple[float, float]]]:
    """The cut's segments joined into polylines of (r, z), each oriented so that its outward normal is its
    tangent turned by +90 degrees in the (r, z) plane; ValueError when they do not form simple lines."""
    eps = 1e-6 * scale
    keys: dict[tuple[int, int], tuple[float, float]] = {}

    def key(p):
        k = (round(p[0] / eps), round(p[1] / eps))
        for dk in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, -1), (1, -1), (-1, 1)):
            near = (k[0] + dk[0], k[1] + dk[1])
            if near in keys:
                return near
        keys[k] = p
        return k

    edges: dict[frozenset, tuple] = {}
    for a, b, normal in segments:
        ka, kb = key(a), key(b)
        if ka != kb:
            edges.setdefault(frozenset((ka, kb)), (ka, kb, normal))
    neighbours: dict[tuple[int, int], list] = {}
    for ka, kb, _ in edges.values():
        neighbours.setdefault(ka, []).append(kb)
        neighbours.setdefault(kb, []).append(ka)
    if any(len(n) > 2 for n in neighbours.values()):
        raise ValueError("its cut through the axis branches: it is not a body of revolution about the vertical axis")
    chains, seen = [], set()
    for start in sorted(neighbours, key=lambda k: len(neighbours[k])):  # open lines from their ends first
        if start in seen:
            continue
        line, previous, here = [start], None, start
        seen.add(start)
        while True:
            following = [k for k in neighbours[here] if k != previous and (k not in seen or k == start)]
            if not following:
                break
            previous, here = here, following[0]
            line.append(here)
            if here == start:
                break
            seen.add(here)
        vote = 0.0
        for ka, kb in zip(line[:-1], line[1:]):
            a, b = keys[ka], keys[kb]
            _, _, (nr, nz) = edges[frozenset((ka, kb))]
            vote += -(b[1] - a[1]) * nr + (b[0] - a[0]) * nz  # (tangent turned +90 degrees) . face normal
        points = [keys[k] for k in line]
        chains.append(points if vote >= 0 else points[::-1])
    return chains


def _wetted(line: list[tuple[float, float]]) -> list[list[tuple[float, float]]]:
    """The parts of a polyline at z <= 0, cut where it crosses the free surface (a closed line is first turned to
    start above it, so that its wetted part stays one line)."""
    if line[0] == line[-1] and any(z > 0 for _, z in line):
        k = next(i for i, (_, z) in enumerate(line) if z > 0)
        line = line[k:-1] + line[: k + 1]

    def surface(a, b):
        s = a[1] / (a[1] - b[1])
        return (a[0] + s * (b[0] - a[0]), 0.0)

    parts: list[list[tuple[float, float]]] = []
    current: list[tuple[float, float]] = []
    for a, b in zip(line[:-1], line[1:]):
        if a[1] <= 0 and not current:
            current = [a]
        if a[1] <= 0 and b[1] <= 0:
            current.append(b)
        elif a[1] <= 0:  # up through the surface
            if a[1] < 0:
                current.append(surface(a, b))
            if len(current) > 1:
                parts.append(current)
            current = []
        elif b[1] <= 0:  # down through it
            current = [surface(a, b), b] if b[1] < 0 else [b]
    if len(current) > 1:
        parts.append(current)
    return parts


def _corners(line: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The polyline's corners (its ends and where it turns): collinear points in between dropped."""
    kept = [line[0]]
    for a, b in zip(line[1:-1], line[2:]):
        p = kept[-1]
        turn = math.atan2(
            (a[0] - p[0]) * (b[1] - a[1]) - (a[1] - p[1]) * (b[0] - a[0]),
            (a[0] - p[0]) * (b[0] - a[0]) + (a[1] - p[1]) * (b[1] - a[1]),
        )
        if abs(turn) > _CORNER:
            kept.append(a)
    kept.append(line[-1])
    return kept


#: a corner of the cut within this fraction of a vertex's radius at its height takes that radius
_SNAP_RADIUS = 0.02


def _snapped(line, radius: np.ndarray, height: np.ndarray, scale: float) -> list[tuple[float, float]]:
    """The corners with the radius of the mesh's nearest vertex at their height: a cut between two of a ring's
    vertices lies inside the circle they are on (by 1 - cos(pi / sectors)), the vertices lie on it."""
    snapped = []
    for r, z in line:
        ring = radius[np.abs(height - z) <= _SNAP * scale]
        if r > 0 and ring.size:
            nearest = float(ring[np.argmin(np.abs(ring - r))])
            if abs(nearest - r) <= _SNAP_RADIUS * r:
                r = nearest
        snapped.append((float(r), float(z)))
    return snapped


def meridian(mesh) -> list[list[tuple[float, float]]]:
    """The wetted meridian of a mesh of a body of revolution about the vertical axis through (0, 0): polylines of
    (r, z) [m] at z <= 0 from corner to corner, oriented as _chains says. The cut is taken through the azimuth of
    the vertex farthest from the axis (a revolved STL's vertices lie on meridians: there the radii are exact)."""
    v = np.asarray(mesh.vertices, dtype=float)
    radius = np.hypot(v[:, 0], v[:, 1])
    scale = float(max(np.ptp(v, axis=0).max(), 1e-9))
    phi = math.atan2(v[int(np.argmax(radius)), 1], v[int(np.argmax(radius)), 0])
    c, s = math.cos(-phi), math.sin(-phi)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    lines = _chains(
        _cut_segments(v @ turn.T, np.asarray(mesh.faces), np.asarray(mesh.faces_normals) @ turn.T, scale), scale
    )
    wet = [_corners(part) for line in lines for part in _wetted(_snapped(_corners(line), radius, v[:, 2], scale))]
    if not wet:
        raise ValueError("no part of its meridian is below the free surface")
    return wet


def revolved_volume(lines: list[list[tuple[float, float]]]) -> float:
    """The volume [m3] the wetted meridian (meridian's lines) encloses with the free surface and the axis, revolved:
    sum of pi (r0^2 + r0 r1 + r1^2) (z1 - z0) / 3 over its segments (exact for the frustums they sweep)."""
    return abs(
        sum(
            math.pi * (r0 * r0 + r0 * r1 + r1 * r1) * (z1 - z0) / 3.0
            for line in lines
            for (r0, z0), (r1, z1) in zip(line[:-1], line[1:])
        )
    )


def _graded(a, b, panel: float) -> list[np.ndarray]:
    """Points from a to b, cosine-spaced (finest at the corners), no step longer than panel [m]."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    divisions = max(1, math.ceil(math.pi * float(np.linalg.norm(b - a)) / (2.0 * panel)))
    return [a + (b - a) * 0.5 * (1.0 - math.cos(math.pi * k / divisions)) for k in range(divisions + 1)]


def revolved_mesh(mesh, sectors: int, panel: float, name: str | None = None):
    """The wetted part of a mesh of a body of revolution, re-panelled: its meridian revolved in `sectors` sectors,
    panels of at most `panel` m along the meridian (a Capytaine RotationSymmetricMesh); ValueError when the mesh is
    not a body of revolution about the vertical axis through (0, 0)."""
    from .bem import _capytaine

    cpt = _capytaine()
    angle = 2.0 * math.pi / sectors
    faces = []
    for line in meridian(mesh):
        points: list[np.ndarray] = []
        for a, b in zip(line[:-1], line[1:]):
            piece = _graded(a, b, panel)
            points += piece if not points else piece[1:]
        for (r0, z0), (r1, z1) in zip(points[:-1], points[1:]):
            quad = np.array(
                [
                    [r0, 0.0, z0],
                    [r1, 0.0, z1],
                    [r1 * math.cos(angle), r1 * math.sin(angle), z1],
                    [r0 * math.cos(angle), r0 * math.sin(angle), z0],
                ]
            )
            outward = np.array([-(z1 - z0) * math.cos(angle / 2), -(z1 - z0) * math.sin(angle / 2), r1 - r0])
            if np.cross(quad[2] - quad[0], quad[3] - quad[1]) @ outward < 0:
                quad = quad[::-1]
            faces.append(quad)
    wedge = cpt.Mesh.from_list_of_faces(np.array(faces))
    return cpt.RotationSymmetricMesh(wedge=wedge, n=sectors, name=name)
