"""The BEM solve with Capytaine: radiation and diffraction at every frequency of the body's grid and at
infinite frequency, hydrostatics, and the dataset in Capytaine's own convention, cached on disk.

The dataset is what `capytaine.io.xarray` writes (`cpt.export_dataset`): `added_mass`,
`radiation_damping`, `excitation_force` (with `diffraction_force` and `Froude_Krylov_force`),
`hydrostatic_stiffness`, `inertia_matrix`, coordinate `omega` (its last value infinite: A_inf),
complex values split along a `complex` dimension; Capytaine's phasors are x(t) = Re(X e^{-i omega t}).
"""

import hashlib
import logging
import math
import os
import time
import warnings
from pathlib import Path

import numpy as np

from ..errors import UserError

LOG = logging.getLogger(__name__)

#: Capytaine's names of our degrees of freedom
DOF_NAMES = {"heave": "Heave", "pitch": "Pitch"}
#: frequencies solved per call, between two progress lines
CHUNK = 10
#: s between the progress lines of a BEM solve (about)
PROGRESS_INTERVAL = 10.0


def _capytaine():
    import capytaine as cpt

    cpt.set_logging("ERROR")
    return cpt


def mesh_properties(path, line, mesh_file, offset=(0.0, 0.0, 0.0), where="geometry.file"):
    """(volume, volume below z = 0 [m3], centroid [m], pitch inertia per kg of a uniform solid [m2]) of a mesh
    file moved by `offset` [m]; refuses one Capytaine cannot read or that is not a closed hull."""
    try:
        mesh = _load_mesh(mesh_file).translated(tuple(offset))
    except Exception as exc:
        raise UserError(path, line, where, "Capytaine cannot read %s: %s" % (mesh_file, exc)) from None
    return hull_properties(path, line, mesh, mesh_file, where)


def hull_properties(path, line, mesh, label, where):
    """mesh_properties of a Capytaine mesh as placed; `label` names it in the messages."""
    mesh = mesh.merged()
    volumes = [_divergence_volume(mesh, axis) for axis in range(3)]
    if min(volumes) <= 0 or (max(volumes) - min(volumes)) > 1e-3 * max(volumes):
        raise UserError(
            path,
            line,
            where,
            "%s is not a closed hull (its volume by the divergence theorem "
            "along x, y, z: %s m3; a closed hull gives one positive volume)"
            % (label, ", ".join("%.6g" % v for v in volumes)),
        )
    inside = _deepest_winding(mesh)
    if inside > OVERLAPPING:
        raise UserError(
            path,
            line,
            where,
            "%s holds parts that overlap (points inside it %d times: their volume, and a mass at equilibrium, "
            "would count twice): join them into one closed hull" % (label, round(inside)),
        )
    immersed = mesh.immersed_part()
    below = _divergence_volume(immersed, 2) if immersed.nb_faces else 0.0
    if not below > 0:
        raise UserError(
            path,
            line,
            where,
            "%s has nothing below z = 0: place the hull with its waterline at z = 0" % label,
        )
    c, n, a = mesh.faces_centers, mesh.faces_normals, mesh.faces_areas
    volume = volumes[2]
    centroid = tuple(float(np.sum(a * n[:, k] * c[:, k] ** 2) / (2 * volume)) for k in range(3))
    # second moments of the uniform solid about its centroid, by the divergence theorem: int x^2 dV = int x^3 n_x / 3 dA
    second = [float(np.sum(a * n[:, k] * c[:, k] ** 3) / 3.0) / volume - centroid[k] ** 2 for k in range(3)]
    return volume, below, centroid, second[0] + second[2]


#: points sampled just inside a hull's faces to find parts that overlap (a sample of its faces, spread over them)
WINDING_SAMPLES = 256
#: the winding number above which parts overlap: 2 inside two of them; parts that only touch give 1.5 at their
#: shared faces (the other part's face half surrounds a point beside it), one solid 1
OVERLAPPING = 1.75


def _deepest_winding(mesh) -> float:
    """The largest winding number of points just inside a closed hull's faces (a sample of WINDING_SAMPLES): 1 for
    one solid, 2 where two closed parts of the mesh overlap (an STL of two boxes through each other). The winding
    number is the solid angle the surface subtends at the point over 4 pi (Van Oosterom and Strackee's formula per
    triangle), exact for a closed mesh at any point off it."""
    faces = np.asarray(mesh.faces)
    v = np.asarray(mesh.vertices, dtype=float)
    triangles = np.concatenate([faces[:, [0, 1, 2]], faces[:, [0, 2, 3]]])
    triangles = triangles[(triangles[:, 0] != triangles[:, 1]) & (triangles[:, 1] != triangles[:, 2])]
    triangles = triangles[triangles[:, 0] != triangles[:, 2]]
    corners = v[triangles]  # (triangles, 3 corners, xyz)
    chosen = np.linspace(0, mesh.nb_faces - 1, min(WINDING_SAMPLES, mesh.nb_faces)).astype(int)
    step = 1e-3 * np.sqrt(np.asarray(mesh.faces_areas)[chosen])
    points = np.asarray(mesh.faces_centers)[chosen] - step[:, None] * np.asarray(mesh.faces_normals)[chosen]
    deepest = 0.0
    for start in range(0, len(points), 16):  # (16 points at a time: the arrays stay small)
        r = corners[None, :, :, :] - points[start : start + 16, None, None, :]
        a, b, c = r[:, :, 0], r[:, :, 1], r[:, :, 2]
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        det = np.einsum("ptk,ptk->pt", a, np.cross(b, c))
        dots = np.einsum("ptk,ptk->pt", a, b) * lc + np.einsum("ptk,ptk->pt", b, c) * la
        dots += np.einsum("ptk,ptk->pt", c, a) * lb
        winding = np.arctan2(det, la * lb * lc + dots).sum(axis=1) / (2 * math.pi)
        deepest = max(deepest, float(np.abs(winding).max()))
    return deepest


def _load_mesh(mesh_file):
    """A mesh file read by Capytaine (STL and the like through meshio); meshio's format-guessing warnings hidden."""
    cpt = _capytaine()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return cpt.load_mesh(str(mesh_file))


def _divergence_volume(mesh, axis):
    return float(np.sum(mesh.faces_areas * mesh.faces_normals[:, axis] * mesh.faces_centers[:, axis]))


def floating_body(spec):
    """The Capytaine FloatingBody of a BodySpec: the immersed hull (axially symmetric for a cylinder or a
    sphere), its lid if any, the rigid-body dofs about the centre of mass."""
    cpt = _capytaine()
    geo = spec.geometry
    if geo["type"] == "cylinder":
        height, draft = geo["height"], geo["draft"]
        mesh = cpt.mesh_vertical_cylinder(
            length=height,
            radius=geo["radius"],
            center=(0, 0, height / 2 - draft),
            resolution=spec.resolution,
            axial_symmetry=True,
        ).immersed_part()
    elif geo["type"] == "sphere":
        mesh = cpt.mesh_sphere(
            radius=geo["radius"],
            center=(0, 0, geo["radius"] - geo["draft"]),
            resolution=spec.resolution,
            axial_symmetry=True,
        ).immersed_part()
    else:
        mesh = _load_mesh(geo["file"]).immersed_part()
    lid = None
    if spec.lid is not None:
        if geo["type"] == "mesh":
            lid = mesh.generate_lid(z=spec.lid)
        else:  # the lid of an axisymmetric hull: a disk at that depth, axisymmetric too
            radius = (
                geo["radius"]
                if geo["type"] == "cylinder"
                else math.sqrt(geo["radius"] ** 2 - (geo["radius"] - geo["draft"] - spec.lid) ** 2)
            )
            rings = max(2, spec.resolution[0] // 2)
            lid = cpt.mesh_disk(
                radius=radius, center=(0, 0, spec.lid), resolution=(rings, spec.resolution[1]), axial_symmetry=True
            )
    dofs = cpt.rigid_body_dofs(only=[DOF_NAMES[d] for d in spec.dofs], rotation_center=spec.center_of_mass)
    return cpt.FloatingBody(
        mesh=mesh, lid_mesh=lid, dofs=dofs, center_of_mass=spec.center_of_mass, mass=spec.mass, name=spec.name
    )


def fill_in_chunks(solver, body, omegas, water, log=LOG.info):
    """Capytaine's fill_dataset for every DOF of `body` at omegas [rad/s] (inf: the infinite frequency) in head
    seas, a chunk of frequencies at a time; `water` has rho, g and water_depth. The problem is announced before the
    first solve, then each chunk with the time spent and left: chunks are sized from the time a frequency takes so
    that a line comes about every PROGRESS_INTERVAL seconds (at most CHUNK frequencies). Returns the dataset."""
    import xarray as xr

    n = len(omegas)
    log(
        "  BEM %s: %d panels, %d frequencies x %d DOFs: solving (a line about every %g s)"
        % (water.name, body.mesh.nb_faces, n, len(body.dofs), PROGRESS_INTERVAL)
    )
    t0 = time.perf_counter()
    parts, done, size = [], 0, 1
    while done < n:
        chunk = omegas[done : done + size]
        grid = xr.Dataset(
            coords={
                "omega": chunk,
                "wave_direction": [0.0],
                "radiating_dof": list(body.dofs),
                "rho": [water.rho],
                "g": [water.g],
                "water_depth": [water.water_depth],
            }
        )
        parts.append(solver.fill_dataset(grid, body, hydrostatics=False, progress_bar=False))
        done += len(chunk)
        elapsed = time.perf_counter() - t0
        per_frequency = elapsed / done
        log(
            "  BEM %s: %d/%d frequencies, %.0f s elapsed, about %.0f s left"
            % (water.name, done, n, elapsed, per_frequency * (n - done))
        )
        # each call costs Capytaine's set-up too (RM3: frequencies one a call took 20 % longer than ten a call)
        size = max(1, min(CHUNK, round(PROGRESS_INTERVAL / max(per_frequency, 1e-9))))
    return xr.concat(parts, dim="omega", data_vars="minimal", coords="minimal", compat="override")


def solve(spec, log=LOG.info):
    """Solve the body's BEM problems; returns the dataset (see the module docstring) and the wall time [s]."""
    import xarray as xr

    cpt = _capytaine()
    body = floating_body(spec)
    t0 = time.perf_counter()
    dataset = fill_in_chunks(cpt.BEMSolver(), body, list(spec.omegas) + [math.inf], spec, log)
    hydrostatics = body.compute_hydrostatics(rho=spec.rho, g=spec.g)
    dataset["hydrostatic_stiffness"] = hydrostatics["hydrostatic_stiffness"]
    dofs = [DOF_NAMES[d] for d in spec.dofs]
    inertia = np.diag([spec.mass] + ([spec.inertia] if "pitch" in spec.dofs else []))
    dataset["inertia_matrix"] = xr.DataArray(
        inertia, coords={"influenced_dof": dofs, "radiating_dof": dofs}, dims=("influenced_dof", "radiating_dof")
    )
    dataset.attrs.update(
        {
            "wec_fmu_body": spec.name,
            "wec_fmu_panels": int(body.mesh.nb_faces),
            "wec_fmu_waterplane_area_m2": float(hydrostatics["waterplane_area"]),
            "wec_fmu_displaced_volume_m3": float(hydrostatics["disp_volume"]),
            "wec_fmu_solve_time_s": round(time.perf_counter() - t0, 3),
        }
    )
    return dataset, time.perf_counter() - t0


def cache_key(spec):
    """A digest of what the solve depends on: the body file (and its mesh file) and the Capytaine version."""
    import capytaine

    h = hashlib.sha256()
    h.update(Path(spec.path).read_bytes())
    if spec.geometry["type"] == "mesh":
        h.update(Path(spec.geometry["file"]).read_bytes())
    h.update(capytaine.__version__.encode())
    h.update(Path(__file__).read_bytes())
    return h.hexdigest()[:16]


#: the environment variable that moves the BEM cache (default: build/hydro under the working directory)
CACHE_ENV = "WEC_FMU_BEM_CACHE"


def cache_folder(cache_dir=None):
    """The folder of cached BEM solves: cache_dir if given, else $WEC_FMU_BEM_CACHE, else build/hydro."""
    return Path(cache_dir or os.environ.get(CACHE_ENV) or Path("build") / "hydro")


def hydro_dataset(spec, out=None, cache_dir=None, log=LOG.info):
    """(path of the body's NetCDF dataset, solved now?): solved and written unless the file there has the
    same cache key. Default file: cache_folder(cache_dir)/<body name>.nc."""
    import xarray as xr

    cpt = _capytaine()
    path = Path(out) if out else cache_folder(cache_dir) / ("%s.nc" % spec.name)
    key = cache_key(spec)
    if path.is_file():
        try:
            with xr.open_dataset(path) as old:
                if old.attrs.get("wec_fmu_cache_key") == key:
                    return path, False
        except (OSError, ValueError):
            pass
    dataset, wall = solve(spec, log)
    dataset.attrs["wec_fmu_cache_key"] = key
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.nc")
    cpt.export_dataset(str(tmp), dataset)
    tmp.replace(path)
    return path, True


def read_dataset(path):
    """A dataset written by hydro_dataset, complex values merged back (capytaine.io.xarray)."""
    import xarray as xr
    from capytaine.io.xarray import merge_complex_values

    with xr.open_dataset(path) as ds:
        return merge_complex_values(ds.load())
