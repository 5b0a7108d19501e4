"""A device's BEM data: the rigid-body DOFs its joints move, from our own Capytaine solve of all its bodies
together (their hydrodynamic interaction included), or every rigid-body DOF of each moving body from a file
someone else wrote (a Capytaine NetCDF, a WAMIT .out), in one shape, and checked.

The dataset (xarray, Capytaine's names and e^{-i omega t} convention): `added_mass`, `radiation_damping`
(omega, radiating_dof, influenced_dof), `excitation_force` (omega, influenced_dof; complex; head seas),
`added_mass_inf`, `hydrostatic_stiffness` (influenced_dof, radiating_dof), DOFs named `<body>__<Dof>` with
the device's body names; omega finite, in rad/s; SI units. `check_dataset` says what a user should know
before trusting it and drops what cannot be trusted.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import logging
import math
import operator
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..hydro import revolution
from ..hydro.bem import _capytaine, cache_folder, fill_in_chunks, hull_properties
from ..hydro.body import MAX_PANELS
from ..hydro.revolution import revolved_mesh
from . import geometry
from .kinematics import check_hydrostatics, moved_dofs
from .spec import RIGID_DOFS, DeviceSpec

LOG = logging.getLogger(__name__)

#: a damping matrix is positive semi-definite at a frequency when its smallest eigenvalue is at least -PSD_TOLERANCE
#: times its largest (a radiating body gives energy away at every frequency); frequencies below are dropped
PSD_TOLERANCE = 0.02
#: panels per wavelength a mesh needs over the waves' band (a panel's size is the square root of its area)
PANELS_PER_WAVELENGTH = 5.0


def all_dofs(spec: DeviceSpec) -> list[str]:
    """Every rigid-body DOF of the device's moving bodies, `<body>__<Dof>`, six a body in file order (what an
    imported file holds, and what our solve covered before it solved only the moved DOFs)."""
    return ["%s__%s" % (b.name, d) for b in spec.moving for d in RIGID_DOFS]


def refined(mesh):
    """The mesh with every panel split in four (a quadrilateral at its edges' midpoints and its centre, a triangle at
    its edges' midpoints). Written here: Capytaine meshes its own primitives finely but cannot refine a mesh file,
    and a coarse STL of a thin part (RM3's 0.1 m heave plate under 5 m panels) needs finer panels."""
    cpt = _capytaine()
    v = mesh.vertices
    panels = []
    for face in mesh.faces:
        a, b, c, d = (v[i] for i in face)
        if face[2] == face[3]:  # a triangle (its last vertex repeated)
            ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
            panels += [[a, ab, ca, ca], [ab, b, bc, bc], [ca, bc, c, c], [ab, bc, ca, ca]]
        else:
            ab, bc, cd, da, m = (a + b) / 2, (b + c) / 2, (c + d) / 2, (d + a) / 2, (a + b + c + d) / 4
            panels += [[a, ab, m, da], [ab, b, bc, m], [m, bc, c, cd], [da, m, cd, d]]
    return cpt.Mesh.from_list_of_faces(np.array(panels), name=mesh.name)


#: the panels of our solve of a device at most: of its bodies together (RM3's two revolved bodies: 21 216, in 96
#: sectors of 221), and of a body without symmetry, hydro.body's MAX_PANELS (a dense solve grows as their square)
MAX_DEVICE_PANELS = 40_000


def check_panels(spec: DeviceSpec) -> None:
    """Refuse, before any mesh is made, a device whose solve would have more panels than MAX_DEVICE_PANELS (a body of
    revolution: its sectors times its meridian's panels, the meridian at most twice the radius and the draft), or a
    body without symmetry more than MAX_PANELS (its mesh's panels times 4 per refinement); or a lid below its body's
    keel (the lid would not remove the body's irregular frequencies, and its panels would be the water's)."""
    total = 0
    for b in spec.bodies:
        where = "bodies.%s" % b.name
        keel = float(b.hull.vertices[:, 2].min())
        if b.lid is not None and not b.lid > keel:  # (body files refuse it too: hydro.body)
            raise UserError(
                spec.path,
                b.line,
                where + ".lid",
                "the lid at z = %g m is not inside the body (its keel is at z = %.4g m): give a lid between them"
                % (b.lid, keel),
            )
        if b.revolve is not None:
            sectors, panel = b.revolve
            v = b.hull.vertices
            meridian = 2.0 * float(np.hypot(v[:, 0], v[:, 1]).max()) + max(0.0, -float(v[:, 2].min()))
            panels = sectors * math.ceil(meridian / panel)
            if panels > MAX_DEVICE_PANELS:
                raise UserError(
                    spec.path,
                    b.line,
                    where + ".revolve",
                    "%d sectors of panels of %g m make up to %d panels (a meridian of %.3g m), more than the %d a "
                    "device's solve takes: give fewer sectors or longer panels"
                    % (sectors, panel, panels, meridian, MAX_DEVICE_PANELS),
                )
        else:
            below = int((b.hull.faces_centers[:, 2] < 0).sum())
            panels = below * 4**b.refine
            if panels > MAX_PANELS:
                raise UserError(
                    spec.path,
                    b.line,
                    where + (".refine" if b.refine else ".mesh"),
                    "%s has %d panels under water%s, more than the %d a body without symmetry takes (a dense solve "
                    "grows as their square): give a coarser mesh%s, or `revolve:` for a body of revolution"
                    % (
                        b.source,
                        panels,
                        " after %d refinements" % b.refine if b.refine else "",
                        MAX_PANELS,
                        " or fewer refinements" if b.refine else "",
                    ),
                )
        total += panels
    if total > MAX_DEVICE_PANELS:
        raise UserError(
            spec.path,
            0,
            "bodies",
            "the bodies have %d panels together, more than the %d a device's solve "
            "takes: coarsen their meshes" % (total, MAX_DEVICE_PANELS),
        )


def body_mesh(body):
    """A device body's immersed mesh as our solve takes it: placed, then re-panelled as a body of revolution
    (`body.revolve`) or refined `body.refine` times and clipped at z = 0."""
    mesh = body.hull
    if body.revolve is not None:
        sectors, panel = body.revolve
        return revolved_mesh(mesh, sectors, panel, name=mesh.name)
    for _ in range(body.refine):
        mesh = refined(mesh)
    return mesh.immersed_part()


#: m: a panel this close to the seabed, or to another body's panel facing it, is in contact (not wetted)
CONTACT = 1e-3


def _inside(points, face):
    """Which points (k x 3, on the face's plane) lie inside a planar quadrilateral or triangle face (4 x 3)."""
    inside = np.zeros(len(points), dtype=bool)
    for tri in ((face[0], face[1], face[2]), (face[0], face[2], face[3])):
        a, b, c = tri
        v0, v1, v2 = c - a, b - a, points - a
        d00, d01, d11 = v0 @ v0, v0 @ v1, v1 @ v1
        det = d00 * d11 - d01 * d01
        if det <= 1e-18:
            continue
        d20, d21 = v2 @ v0, v2 @ v1
        u, v = (d11 * d20 - d01 * d21) / det, (d00 * d21 - d01 * d20) / det
        inside |= (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9)
    return inside


def wetted_meshes(spec: DeviceSpec):
    """The bodies' immersed meshes (body_mesh) without the panels that water does not reach: those lying on the
    seabed, and those lying on a panel of another body that faces them (OSWEC's flap on its base). Returns
    (meshes, panels removed per body)."""
    meshes = [body_mesh(b) for b in spec.bodies]
    keep = [np.ones(m.nb_faces, dtype=bool) for m in meshes]
    for k, m in enumerate(meshes):
        c, n = m.faces_centers, m.faces_normals
        if not math.isinf(spec.water_depth):
            keep[k] &= ~((c[:, 2] <= -spec.water_depth + CONTACT) & (n[:, 2] < -0.99))
        for other_k, other in enumerate(meshes):
            if other_k == k:
                continue
            for face, normal, centre in zip(other.vertices[other.faces], other.faces_normals, other.faces_centers):
                facing = (n @ normal < -0.99) & (np.abs((c - centre) @ normal) < CONTACT)
                if facing.any():
                    hit = np.zeros(len(c), dtype=bool)
                    hit[facing] = _inside(c[facing], face)
                    keep[k] &= ~hit
    removed = [int((~mask).sum()) for mask in keep]
    meshes = [m if mask.all() else m.extract_faces(np.nonzero(mask)[0]) for m, mask in zip(meshes, keep)]
    return meshes, removed


def _capytaine_bodies(spec, dofs):
    """The Capytaine bodies of the device, each with the rigid-body DOFs of `dofs` (`<body>__<Dof>`) about its
    reference point; a body none of them moves (fixed, or held still by the joints) radiates nothing."""
    cpt = _capytaine()
    bodies = []
    meshes, removed = wetted_meshes(spec)
    for b, mesh, gone in zip(spec.bodies, meshes, removed):
        if gone:
            LOG.info(
                "%s: %d panels of body %s are not wetted (on the seabed or on another body): left out",
                spec.name,
                gone,
                b.name,
            )
        lid = mesh.generate_lid(z=b.lid) if b.lid is not None else None
        own = [d for d in RIGID_DOFS if "%s__%s" % (b.name, d) in dofs]
        bodies.append(
            cpt.FloatingBody(
                mesh=mesh,
                lid_mesh=lid,
                dofs=cpt.rigid_body_dofs(only=own, rotation_center=b.reference_point) if own else {},
                center_of_mass=b.center_of_mass,
                mass=None if b.fixed else b.mass,
                name=b.name,
            )
        )
    return bodies


def solve(spec: DeviceSpec, log=LOG.info, dofs: list[str] | None = None):
    """Our Capytaine solve of all the device's bodies together: radiation of the DOFs its joints move (`dofs`,
    default kinematics.moved_dofs; every rigid-body DOF of the moving bodies with `dofs=all_dofs(spec)`),
    diffraction of head seas with the excitation in them, at the device's frequencies and at infinite frequency;
    hydrostatics per body (about its reference point, gravity included). Returns the dataset."""
    import xarray as xr

    cpt = _capytaine()
    check_panels(spec)  # (device_dataset checks first; a caller of solve alone too)
    names = moved_dofs(spec)[0] if dofs is None else list(dofs)
    parts = _capytaine_bodies(spec, names)
    body = functools.reduce(operator.add, parts)
    t0 = time.perf_counter()
    ds = fill_in_chunks(cpt.BEMSolver(method=spec.bem_method), body, list(spec.omegas) + [math.inf], spec, log)
    if len(parts) == 1:  # Capytaine names the DOFs of a body alone without its name
        prefixed = ["%s__%s" % (parts[0].name, d) for d in ds.radiating_dof.values]
        ds = ds.assign_coords(radiating_dof=prefixed, influenced_dof=prefixed)
    ds = ds.sel(radiating_dof=names, influenced_dof=names)
    stiffness = np.zeros((len(names), len(names)))
    for b, part in zip(spec.bodies, parts):
        if not part.dofs:
            continue
        own = [names.index("%s__%s" % (b.name, d)) for d in part.dofs]
        stiffness[np.ix_(own, own)] = part.compute_hydrostatic_stiffness(rho=spec.rho, g=spec.g).values
    finite = np.isfinite(ds.omega.values)
    out = xr.Dataset(
        {
            "added_mass": ds.added_mass.isel(omega=finite),
            "radiation_damping": ds.radiation_damping.isel(omega=finite),
            "excitation_force": ds.excitation_force.sel(wave_direction=0.0).isel(omega=finite),
            "added_mass_inf": ds.added_mass.isel(omega=~finite).squeeze("omega", drop=True),
            "hydrostatic_stiffness": (("influenced_dof", "radiating_dof"), stiffness),
        }
    )
    out.attrs.update(
        {
            "source": "Capytaine %s solve of device %s (orchestrator.devices.bem)" % (cpt.__version__, spec.name),
            "panels": int(body.mesh.nb_faces),
            "solve_time_s": round(time.perf_counter() - t0, 3),
        }
    )
    return _clean(out)


def _clean(ds):
    """Only the variables of the device dataset, coordinates plain."""
    keep = ["added_mass", "radiation_damping", "excitation_force", "added_mass_inf", "hydrostatic_stiffness"]
    ds = ds[keep]
    drop = [c for c in ds.coords if c not in ("omega", "radiating_dof", "influenced_dof")]
    ds = ds.drop_vars(drop)
    return ds.assign_coords(
        radiating_dof=[str(x) for x in ds.radiating_dof.values],
        influenced_dof=[str(x) for x in ds.influenced_dof.values],
    )


def _renamed(spec, ds, source):
    """ds with its DOFs renamed from the data's body names (bem_name) to the device's; refuses missing ones."""
    rename = {}
    for b in spec.moving:
        for d in RIGID_DOFS:
            rename["%s__%s" % (b.bem_name, d)] = "%s__%s" % (b.name, d)
    have = [str(x) for x in ds.radiating_dof.values]
    missing = [k for k in rename if k not in have]
    if missing:
        bodies = sorted({h.split("__")[0] for h in have})
        raise UserError(
            spec.path,
            spec.lines.get("bem", 0),
            "bem.file",
            "%s has no DOF %s: its bodies are %s; give each body's `bem_name` as the data names it"
            % (source, missing[0], ", ".join(bodies)),
        )
    ds = ds.sel(radiating_dof=list(rename), influenced_dof=list(rename))
    return ds.assign_coords(
        radiating_dof=[rename[str(x)] for x in ds.radiating_dof.values],
        influenced_dof=[rename[str(x)] for x in ds.influenced_dof.values],
    )


#: an imported dataset has at least this many finite frequencies (the radiation fit needs a grid)
MIN_IMPORTED_FREQUENCIES = 3


#: how far [rad] from 0 an imported dataset's wave direction may be and still be the head seas our waves make
HEAD_SEAS = 1e-6


def _checked_frequencies(spec: DeviceSpec, ds):
    """The dataset with its frequencies ascending, once checked: no NaN, none <= 0, at most one infinite, no
    duplicate, at least MIN_IMPORTED_FREQUENCIES finite; every coefficient finite; head seas among its wave
    directions. One line naming the file otherwise (a NaN frequency became A_inf; two infinite ones, one or
    descending frequencies broke the fit; beam seas alone were taken for head seas, the nearest direction)."""
    where = ("bem.file", spec.lines.get("bem", 0))

    def refuse(why):
        raise UserError(spec.path, where[1], where[0], "%s: %s" % (Path(spec.bem_file or "").name, why))

    omegas = np.asarray(ds.omega.values, dtype=float)
    if np.isnan(omegas).any():
        refuse("a frequency is NaN (at index %d)" % int(np.nonzero(np.isnan(omegas))[0][0]))
    if (omegas <= 0).any():
        refuse("a frequency is %g rad/s: they must be > 0 (infinity for A_inf)" % float(omegas[omegas <= 0][0]))
    if np.isinf(omegas).sum() > 1:
        refuse("%d infinite frequencies: at most one (A_inf)" % int(np.isinf(omegas).sum()))
    finite = np.sort(omegas[np.isfinite(omegas)])
    if len(np.unique(finite)) < len(finite):
        refuse("the frequency %g rad/s is given twice" % float(finite[np.nonzero(np.diff(finite) == 0)[0][0]]))
    if len(finite) < MIN_IMPORTED_FREQUENCIES:
        refuse("%d finite frequencies: the radiation fit needs at least %d" % (len(finite), MIN_IMPORTED_FREQUENCIES))
    at = np.isfinite(omegas)
    for name in ("added_mass", "radiation_damping", "excitation_force", "hydrostatic_stiffness"):
        values = ds[name].isel(omega=at) if "omega" in ds[name].dims else ds[name]  # at omega = inf only A_inf
        if not np.isfinite(np.asarray(values.values)).all():
            refuse("%s holds NaN or infinite values" % name)
    if (~at).any() and not np.isfinite(np.asarray(ds.added_mass.isel(omega=~at).values)).all():
        refuse("the infinite-frequency added mass holds NaN or infinite values")
    if "wave_direction" in ds.excitation_force.dims:
        directions = np.asarray(ds.wave_direction.values, dtype=float)
        if not (np.abs(np.angle(np.exp(1j * directions))) <= HEAD_SEAS).any():
            refuse(
                "no head seas in it (wave_direction %s rad): our waves run along +x, wave_direction 0; solve it with "
                "that direction too" % ", ".join("%.4g" % d for d in directions)
            )
    return ds.sortby("omega") if np.any(np.diff(omegas[np.isfinite(omegas)]) < 0) else ds


def imported(spec: DeviceSpec):
    """The device's dataset from its BEM file (Capytaine NetCDF or WAMIT .out)."""
    import xarray as xr

    path = spec.bem_file
    assert path is not None
    if spec.bem_format == "wamit":
        from ..hydro.wamit import read_wamit_out

        ds = read_wamit_out(path, spec.rho)  # its bodies named body1, body2, ... in its order
        note = "WAMIT output %s" % path.name
    else:
        from capytaine.io.xarray import merge_complex_values

        try:
            with xr.open_dataset(path) as raw:
                ds = merge_complex_values(raw.load())
        except (OSError, ValueError) as exc:
            raise UserError(
                spec.path, spec.lines.get("bem", 0), "bem.file", "cannot read %s as NetCDF: %s" % (path, exc)
            ) from None
        needed = {"added_mass", "radiation_damping", "excitation_force", "hydrostatic_stiffness"}
        if not needed <= set(ds.data_vars):
            raise UserError(
                spec.path,
                spec.lines.get("bem", 0),
                "bem.file",
                "%s is not a Capytaine dataset (it lacks %s)"
                % (path.name, ", ".join(sorted(needed - set(ds.data_vars)))),
            )
        note = "Capytaine dataset %s" % path.name
        ds = _checked_frequencies(spec, ds)
        omegas = ds.omega.values
        finite = np.isfinite(omegas)
        if (~finite).any():
            ds["added_mass_inf"] = ds.added_mass.isel(omega=~finite).squeeze("omega", drop=True)
            ds = ds.isel(omega=finite)
        else:  # no infinite-frequency solve in the file: A at the highest frequency stands for A_inf
            ds["added_mass_inf"] = ds.added_mass.isel(omega=-1, drop=True)
            note += (
                " (no infinite-frequency added mass in it: that of its highest frequency, %.3g rad/s, taken)"
                % omegas[-1]
            )
        if "rho" in ds.coords and abs(float(ds.rho) - spec.rho) > 1e-6 * spec.rho:
            raise UserError(
                spec.path,
                spec.lines.get("water", 0),
                "water.rho",
                "the BEM data is for rho = %g kg/m3, the device says %g" % (float(ds.rho), spec.rho),
            )
        if (
            "water_depth" in ds.coords
            and float(ds.water_depth) != spec.water_depth
            and not (math.isinf(float(ds.water_depth)) and math.isinf(spec.water_depth))
        ):
            raise UserError(
                spec.path,
                spec.lines.get("water", 0),
                "water.depth",
                "the BEM data is for a depth of %g m, the device says %g" % (float(ds.water_depth), spec.water_depth),
            )
    if "wave_direction" in ds.excitation_force.dims:  # head seas (0 or 2 pi; _checked_frequencies: it has them)
        head = int(np.argmin(np.abs(np.angle(np.exp(1j * np.asarray(ds.wave_direction.values, dtype=float))))))
        ds["excitation_force"] = ds.excitation_force.isel(wave_direction=head, drop=True)
    volumes = {b.name: ds.attrs.get("displaced_volume_m3 %s" % b.bem_name) for b in spec.moving}
    ds = _renamed(spec, _clean(ds), path.name)
    for name, volume in volumes.items():
        if volume is not None:
            ds.attrs["displaced_volume_m3 %s" % name] = float(volume)
    ds.attrs["source"] = note
    return ds


def cache_key(spec: DeviceSpec) -> str:
    """A digest of what our solve depends on: the water, the frequencies and method, each body as the solve takes it
    (its mesh's bytes, placement, mass, centres, lid, refinement or revolution), Capytaine's version and the solve's code (not
    the waves' band or the comments: a change there does not solve again; nor the joints, but a joint that moves a
    DOF the cached solve lacks is solved again, see device_dataset)."""
    import json

    import capytaine

    inputs = {
        "water": [spec.rho, spec.g, repr(spec.water_depth)],
        "omegas": [repr(w) for w in spec.omegas],
        "method": spec.bem_method,
        "bodies": [
            [
                b.name,
                hashlib.sha256(Path(b.mesh).read_bytes()).hexdigest() if b.mesh is not None else repr(b.geometry),
                list(b.offset),
                b.fixed,
                repr(b.mass),
                list(b.center_of_mass),
                list(b.reference_point),
                b.lid,
                b.refine,
                b.revolve,
            ]
            for b in spec.bodies
        ],
    }
    h = hashlib.sha256(json.dumps(inputs, sort_keys=True).encode())
    h.update(capytaine.__version__.encode())
    for function in (solve, fill_in_chunks, _clean, _capytaine_bodies, wetted_meshes, _inside, body_mesh, refined):
        h.update(inspect.getsource(function).encode())  # the code of the solve (not the checks that follow it)
    if any(b.revolve for b in spec.bodies):
        h.update(inspect.getsource(revolution).encode())
    if any(b.geometry for b in spec.bodies):
        h.update(inspect.getsource(geometry).encode())
    return h.hexdigest()[:16]


def device_dataset(spec: DeviceSpec, out=None, cache_dir=None, log=LOG.info):
    """(the device's dataset, solved now?). Imported data is read each time; our solve is cached in
    cache_folder(cache_dir)/<device>.nc (or written to `out`) and solved again only when its inputs change or the
    joints move a DOF the cached solve lacks."""
    import xarray as xr

    dofs = moved_dofs(spec)[0]
    for b in spec.moving:  # drag on a DOF no joint moves would be dropped without a word
        for dof in b.drag:
            if "%s__%s" % (b.name, dof) not in dofs:
                raise UserError(
                    spec.path,
                    b.line,
                    "bodies.%s.drag.%s" % (b.name, dof.lower()),
                    "no joint moves body %s in %s: its drag would act on nothing; leave it out" % (b.name, dof.lower()),
                )
    if spec.bem_file is not None:
        ds = imported(spec)
        if out:
            _write(ds, Path(out))
        return ds, False
    path = Path(out) if out else cache_folder(cache_dir) / ("%s.nc" % spec.name)
    key = cache_key(spec)
    if path.is_file():
        try:
            with xr.open_dataset(path) as old:
                solved = {str(d) for d in old.radiating_dof.values}
                if old.attrs.get("wec_fmu_cache_key") == key and set(moved_dofs(spec)[0]) <= solved:
                    return _read(path), False
        except (OSError, ValueError):
            pass
    check_panels(spec)  # a mesh bomb is refused before anything is made of it
    volumes = displaced_volumes(spec)  # a device its joints cannot hold is refused before the solve, not after it
    check_hydrostatics(spec, {name: spec.rho * v for name, v in volumes.items()})
    ds = solve(spec, log)
    ds.attrs["wec_fmu_cache_key"] = key
    _write(ds, path)
    return ds, True


def displaced_volumes(spec: DeviceSpec) -> dict[str, float]:
    """{moving body: its mesh's volume below z = 0, as placed [m3]}."""
    return {b.name: hull_properties(spec.path, b.line, b.hull, b.source, "bodies.%s" % b.name)[1] for b in spec.moving}


def _write(ds, path):
    from capytaine.io.xarray import separate_complex_values

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.nc")
    separate_complex_values(ds).to_netcdf(tmp)
    tmp.replace(path)


def _read(path):
    import xarray as xr
    from capytaine.io.xarray import merge_complex_values

    with xr.open_dataset(path) as ds:
        return merge_complex_values(ds.load())


#: Haskind: for heave of a device symmetric about the vertical axis, B = k |X|^2 / (4 rho g c_g) (deep water:
#: w^3 |X|^2 / (2 rho g^3)); a frequency whose ratio of the two jumps by more than HASKIND_JUMP from the mean of
#: its neighbours' is an irregular frequency (radiation and diffraction spoiled differently) and is dropped; a
#: smooth deviation beyond HASKIND_WARNING is said (the data is not accurate there)
HASKIND_JUMP = 0.2
HASKIND_WARNING = 0.1
HASKIND_FLOOR = 0.05  # of the DOF's largest damping: below, the relation is not judged


def haskind_ratio(ds, dof, rho, g, depth):
    """B_Haskind / B of a heave DOF at each frequency of the dataset (one wave direction: exact for an axisymmetric
    device)."""
    w = ds.omega.values
    B = ds.radiation_damping.sel(radiating_dof=dof, influenced_dof=dof).values
    X = ds.excitation_force.sel(influenced_dof=dof).values
    if math.isinf(depth):
        k, cg = w**2 / g, g / (2 * w)
    else:
        k = np.array([_wavenumber(x, g, depth) for x in w])
        cg = w / (2 * k) * (1 + 2 * k * depth / np.sinh(2 * k * depth))
    with np.errstate(divide="ignore", invalid="ignore"):
        return k * np.abs(X) ** 2 / (4 * rho * g * cg) / B


def _wavenumber(w, g, depth):
    """k of w^2 = g k tanh(k h) (Newton from the deep-water k)."""
    k = max(w * w / g, w / math.sqrt(g * depth))
    for _ in range(50):
        f = g * k * math.tanh(k * depth) - w * w
        k -= f / (g * math.tanh(k * depth) + g * k * depth / math.cosh(k * depth) ** 2)
    return k


def axisymmetric(spec: DeviceSpec) -> bool:
    """Whether every body's mesh maps onto itself, within its largest panel, turned by 90 degrees about the vertical
    axis through (0, 0) (a revolved mesh of any angular step passes, a flap does not): then a heave DOF's excitation
    does not depend on the wave's direction, and one direction is enough for Haskind's relation."""
    from scipy.spatial import cKDTree

    for b in spec.bodies:
        mesh = b.hull
        v = mesh.vertices
        turned = np.column_stack([-v[:, 1], v[:, 0], v[:, 2]])
        if np.max(cKDTree(v).query(turned)[0]) > float(np.sqrt(mesh.faces_areas.max())):
            return False
    return True


@dataclass
class Check:
    """What check_dataset found: the frequencies kept, what was dropped and why, figures for the report."""

    kept: np.ndarray  # bool per frequency
    notes: list = field(default_factory=list)  # one sentence each
    worst_eigenvalue: float = 0.0  # smallest eigenvalue / largest of the damping matrices kept
    panels_per_wavelength: dict = field(default_factory=dict)  # body -> at the highest wave frequency
    haskind: dict = field(default_factory=dict)  # heave dof -> the largest |B_Haskind / B - 1| over the waves' band


def check_dataset(
    ds, dofs: list[str], panel_sizes: dict | None = None, wave_max: float | None = None, haskind: dict | None = None
) -> Check:
    """Check the damping of the DOFs used: positive semi-definite at each frequency (within PSD_TOLERANCE), else the
    frequency is dropped and said; the excitation finite; panels per wavelength at the waves' highest frequency."""
    B = ds.radiation_damping.sel(radiating_dof=dofs, influenced_dof=dofs).values
    omegas = ds.omega.values
    eig = np.linalg.eigvalsh(0.5 * (B + np.swapaxes(B, 1, 2)))  # ascending, per frequency
    ratios = np.where(eig[:, -1] > 0, eig[:, 0] / np.where(eig[:, -1] > 0, eig[:, -1], 1.0), -1.0)
    kept = ratios >= -PSD_TOLERANCE
    if not kept.any():
        raise ValueError(
            "the radiation damping of %s is not positive semi-definite at any of its %d frequencies (the smallest "
            "eigenvalue is down to %.2g of the largest): the bodies would gain energy from the waves they radiate; "
            "the mesh is too coarse for its thinnest parts (refine it) or the data is not for these DOFs"
            % (", ".join(dofs), len(omegas), ratios.min())
        )
    X = ds.excitation_force.sel(influenced_dof=dofs).values
    kept &= np.all(np.isfinite(X), axis=-1) & np.all(np.isfinite(B.reshape(len(omegas), -1)), axis=-1)
    check = Check(kept, worst_eigenvalue=float(ratios[kept].min()) if kept.any() else -1.0)
    if (~kept).any():
        bad = omegas[~kept]
        check.notes.append(
            "radiation damping not positive semi-definite (smallest eigenvalue below -%g of the largest: the body would "
            "gain energy from the waves it radiates) at %d of %d frequencies, %.3g to %.3g rad/s: dropped"
            % (PSD_TOLERANCE, len(bad), len(omegas), bad.min(), bad.max())
        )
    if check.worst_eigenvalue < 0:
        check.notes.append(
            "the damping matrices kept are positive semi-definite within %.2g %% of their largest eigenvalue"
            % (-100 * check.worst_eigenvalue)
        )
    for dof, ratio in (haskind or {}).items():  # {heave dof: haskind_ratio}, for an axisymmetric device
        damping = np.abs(ds.radiation_damping.sel(radiating_dof=dof, influenced_dof=dof).values)
        judged = damping >= HASKIND_FLOOR * damping.max()  # where the body radiates: elsewhere the ratio is 0 / 0
        ratio = np.where(judged, ratio, 1.0)
        jump = np.zeros(len(ratio), dtype=bool)
        idx = np.nonzero(judged & check.kept)[0]  # among the frequencies kept so far, neighbours in that order
        jump[idx[1:-1]] = np.abs(ratio[idx[1:-1]] - 0.5 * (ratio[idx[:-2]] + ratio[idx[2:]])) > HASKIND_JUMP
        if jump.any():
            check.notes.append(
                "%s fails Haskind at %d frequencies (%s rad/s) where its neighbours pass: irregular frequencies, dropped"
                % (dof, jump.sum(), ", ".join("%.3g" % w for w in omegas[jump]))
            )
            check.kept &= ~jump
        top = wave_max or omegas[check.kept].max()
        band = check.kept & (omegas <= top)
        worst = float(np.max(np.abs(ratio[band] - 1.0))) if band.any() else 0.0
        check.haskind[dof] = worst
        if worst > HASKIND_WARNING:
            bad = omegas[band & (np.abs(ratio - 1.0) > HASKIND_WARNING)]
            check.notes.append(
                "%s's damping and excitation disagree by up to %.0f %% by Haskind's relation at %.3g-%.3g rad/s: its "
                "damping is not accurate there" % (dof, 100 * worst, bad.min(), bad.max())
            )
    for body, size in (panel_sizes or {}).items():
        top = wave_max or omegas[kept].max()
        per_wavelength = 2 * math.pi * 9.81 / top**2 / size
        check.panels_per_wavelength[body] = per_wavelength
        if per_wavelength < PANELS_PER_WAVELENGTH:
            check.notes.append(
                "body %s's mesh has %.1f panels per wavelength at %.3g rad/s (fewer than %g; panels up to %.2f m): "
                "BEM results there are coarse" % (body, per_wavelength, top, PANELS_PER_WAVELENGTH, size)
            )
    return check


def panel_sizes(spec: DeviceSpec) -> dict[str, float]:
    """The largest panel size sqrt(area) [m] of each body's wetted mesh, as our solve takes it."""
    meshes, _ = wetted_meshes(spec)
    return {b.name: float(np.sqrt(m.faces_areas.max())) for b, m in zip(spec.bodies, meshes)}
