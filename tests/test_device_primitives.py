"""Device bodies from primitives (`geometry:`), inertia only where a joint turns a body, and a BEM solve of the DOFs
the joints move: the hulls against their closed-form volumes, a cylinder device against the body file's cylinder
(another mesh of the same hull, Capytaine's), the moved-DOF solve against a solve of every rigid-body DOF, and a
float around a spar with a 0.25 m gap (a gap resonance) refused by the build in one line."""
import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import REPO, run_cli

from orchestrator import UserError
from orchestrator.devices import bem
from orchestrator.devices.geometry import hull
from orchestrator.devices.model import device_data
from orchestrator.devices.spec import load_device
from orchestrator.hydro.bem import read_dataset

SHAPES = [  # (shape, its volume, its volume below z = 0) [m3]
    ({"type": "cylinder", "radius": 2.0, "height": 3.0, "draft": 1.0}, math.pi * 4 * 3, math.pi * 4 * 1),
    ({"type": "annulus", "inner_radius": 1.0, "outer_radius": 3.0, "height": 2.0, "draft": 1.5},
     math.pi * 8 * 2, math.pi * 8 * 1.5),
    ({"type": "disk", "radius": 4.0, "thickness": 0.2, "z": -10.0}, math.pi * 16 * 0.2, math.pi * 16 * 0.2),
    ({"type": "sphere", "radius": 2.0, "draft": 1.0}, 4 / 3 * math.pi * 8, math.pi * 1 * (3 * 2 - 1) / 3),
    ({"type": "box", "length": 4.0, "width": 2.0, "height": 3.0, "draft": 1.0}, 24.0, 8.0),
    ({"type": "profile", "points": [[0, 1], [2, 1], [0, -3]]}, math.pi * 4 * 4 / 3, math.pi * 4 * 4 / 3 * (27 / 64)),
]


@pytest.mark.parametrize("shape, volume, below", SHAPES, ids=[s[0]["type"] for s in SHAPES])
def test_a_primitive_hull_has_its_closed_form_volume(shape, volume, below):
    """Closed (the divergence theorem gives one volume along x, y and z), outward, and within 2e-3 of the shape's
    volume above and below the free surface (an inscribed polygon of 128 sides is 4e-4 short, a sphere's meridian of
    64 points 1.1e-3 more; our solve's 64 sectors are 1.6e-3 short)."""
    mesh = hull(shape, "body")
    volumes = [float(np.sum(mesh.faces_areas * mesh.faces_normals[:, k] * mesh.faces_centers[:, k])) for k in range(3)]
    assert max(volumes) - min(volumes) < 1e-9 * volume and volumes[0] > 0
    assert volumes[0] == pytest.approx(volume, rel=2e-3)
    assert mesh.immersed_part().volume == pytest.approx(below, rel=2e-3)


CYLINDER = """\
name: cyl
water: {rho: 1030.0, g: 9.81, depth: infinite}
bem:
  solve: capytaine
  frequencies: {min: 0.5, max: 5.0, count: 10}
bodies:
  - name: buoy
    geometry: {type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}
    lid: -0.05
joints:
  - {name: z, type: prismatic, parent: world, child: buoy, axis: [0, 0, 1]}
"""


@pytest.fixture(scope="module")
def cylinder(tmp_path_factory):
    """The paper's cylinder as a device of one primitive body on a heave joint, no inertia given."""
    folder = tmp_path_factory.mktemp("cylinder")
    (folder / "cyl.yaml").write_text(CYLINDER)
    return load_device(folder / "cyl.yaml")


def test_a_cylinder_device_equals_the_body_files_cylinder(cylinder, fmus, tmp_path):
    """Mass rho pi R^2 d (the hull of 128 sides is 4e-4 short) and hydrostatic stiffness rho g pi R^2 (our solve's
    64-sector revolution is 1.6e-3 short of the circle), added mass and damping within 3 % of the paper cylinder's
    body file solve (Capytaine's own mesh of the same hull, 2688 panels) at every frequency of the device's grid, its
    excitation within 3 %."""
    data, solved = device_data(cylinder, cache_dir=tmp_path, log=lambda m: None)
    rho, g, area = 1030.0, 9.81, math.pi * 2.5**2
    assert solved and data.dofs == ["buoy__Heave"]
    assert cylinder.body("buoy").mass == pytest.approx(rho * area * 0.25, rel=1e-3)
    assert data.stiffness[0, 0] == pytest.approx(rho * g * area, rel=3e-3)
    paper = read_dataset(REPO / "build" / "hydro" / "paper_cylinder.nc").sel(omega=data.omegas, method="nearest")
    assert np.allclose(paper.omega.values, data.omegas)
    scale = float(np.max(paper.radiation_damping.values))
    assert np.max(np.abs(data.damping[:, 0, 0] - paper.radiation_damping.values.ravel())) < 0.03 * scale
    assert np.allclose(data.added_mass[:, 0, 0], paper.added_mass.values.ravel(), rtol=0.03)
    excitation = np.conj(paper.excitation_force.values.ravel())  # Capytaine's phasor to ours (e^{+i omega t})
    assert np.max(np.abs(data.excitation[:, 0] - excitation)) < 0.03 * np.max(np.abs(excitation))
    assert any("has no inertia in its file: none is needed" in w for w in data.warnings)


def test_the_solve_covers_the_moved_dofs_and_equals_a_solve_of_every_dof(cylinder):
    """A heave joint moves one of the six DOFs: the dataset has that one, equal within 1e-9 to the same entry of a
    solve of all six (each radiation problem is its own; the diffraction force is integrated per DOF)."""
    moved = bem.solve(cylinder, log=lambda m: None)
    every = bem.solve(cylinder, log=lambda m: None, dofs=bem.all_dofs(cylinder))
    assert list(moved.radiating_dof.values) == ["buoy__Heave"] and len(every.radiating_dof) == 6
    for name in ("added_mass", "radiation_damping", "excitation_force", "added_mass_inf", "hydrostatic_stiffness"):
        a, b = moved[name], every[name]
        b = b.sel({d: ["buoy__Heave"] for d in ("radiating_dof", "influenced_dof") if d in b.dims})
        assert np.max(np.abs(a.values - b.values)) <= 1e-9 * np.max(np.abs(b.values)), name


def test_a_cached_solve_is_taken_while_it_holds_the_moved_dofs(cylinder, tmp_path):
    """A second build takes the cached dataset; a joint that moves a DOF the cache lacks solves again."""
    _, first = bem.device_dataset(cylinder, cache_dir=tmp_path, log=lambda m: None)
    _, second = bem.device_dataset(cylinder, cache_dir=tmp_path, log=lambda m: None)
    assert first and not second
    text = CYLINDER.replace("axis: [0, 0, 1]}", "axis: [1, 0, 1]}")  # surge and heave
    (tmp_path / "cyl2.yaml").write_text(text)
    tilted = load_device(tmp_path / "cyl2.yaml")
    ds, third = bem.device_dataset(tilted, cache_dir=tmp_path, log=lambda m: None)
    assert third and list(ds.radiating_dof.values) == ["buoy__Surge", "buoy__Heave"]


def test_inertia_is_required_where_a_joint_turns_the_body(tmp_path):
    text = CYLINDER.replace("type: prismatic, parent: world, child: buoy, axis: [0, 0, 1]",
                            "type: revolute, parent: world, child: buoy, axis: [0, 1, 0]")
    (tmp_path / "turned.yaml").write_text(text)
    with pytest.raises(UserError) as refused:
        load_device(tmp_path / "turned.yaml")
    assert "missing required key 'inertia'" in str(refused.value) and "joint z turns body buoy" in str(refused.value)


BAD_SHAPES = [
    ("mesh and geometry", "    lid: -0.05\n", "    lid: -0.05\n    mesh: x.stl\n", "a primitive (`geometry:"),
    ("unknown shape", "type: cylinder", "type: cylindre", "unknown shape 'cylindre' (did you mean 'cylinder'?)"),
    ("missing key", ", draft: 0.25}", "}", "missing required key 'draft'"),
    ("draft over height", "draft: 0.25}", "draft: 0.75}", "the draft must be less than the height"),
    ("open profile", "{type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}",
     "{type: profile, points: [[0, 1], [2, 1], [2, -1]]}", "must start and end on the axis"),
]


@pytest.mark.parametrize("name, old, new, message", BAD_SHAPES, ids=[b[0] for b in BAD_SHAPES])
def test_a_bad_primitive_is_refused_in_one_line(tmp_path, name, old, new, message):
    path = tmp_path / "device.yaml"
    path.write_text(CYLINDER.replace(old, new))
    code, out, err = run_cli("hydro", path, "--out", tmp_path / "x.nc")
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("error: %s:" % path) and message in lines[0], err
    assert not (tmp_path / "x.nc").exists()


GAP = """\
# a float around a spar, 0.25 m between them: the water in the gap resonates near 2.6 rad/s
name: gapspar
water: {rho: 1000.0, g: 9.81, depth: infinite}
bem:
  solve: capytaine
  frequencies: {min: 0.5, max: 4.0, count: 15}
bodies:
  - name: float
    geometry: {type: annulus, inner_radius: 1.5, outer_radius: 4.0, height: 2.0, draft: 1.0}
    revolve: {sectors: 32, panel: 0.25}
  - name: spar
    geometry: {type: cylinder, radius: 1.25, height: 8.0, draft: 6.0}
    revolve: {sectors: 32, panel: 0.5}
joints:
  - {name: spar_z, type: prismatic, parent: world, child: spar, axis: [0, 0, 1]}
  - {name: stroke, type: prismatic, parent: spar, child: float, axis: [0, 0, 1]}
"""


def test_a_gap_resonance_is_refused_by_the_build_and_fits_below_it(tmp_path):
    """The fit over the resonance misses its 2 % by more than 5 times: `orchestrator build` says so in one line naming
    the device file and the fixes, after printing the checks' notes, and writes no FMU; fitted below the resonance
    (`fit: {max: 2.0}`, waves too) every entry is within the tolerance and the FMUs are built."""
    path = tmp_path / "gap.yaml"
    path.write_text(GAP)

    def build():  # in tmp_path: its build/ folder (BEM cache, derived modules) there
        p = subprocess.run([sys.executable, "-m", "orchestrator.cli", "build", str(path), "--out", "fmus"],
                           capture_output=True, text=True, cwd=tmp_path, timeout=600)
        return p.returncode, p.stdout, p.stderr

    code, out, err = build()
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    assert code == 2 and len(errors) == 1, err
    assert errors[0].startswith("error: %s:" % path) and "misses the 2 % tolerance by more than 5 times" in errors[0]
    assert "fit: {max: ...}" in errors[0] and "accept_fit: true" in errors[0]
    assert "Haskind" in out + err  # the checks' notes printed before the refusal
    assert not list((tmp_path / "fmus").glob("*.fmu"))
    path.write_text(GAP.replace("bodies:", "fit: {max: 2.0}\nwaves: {max: 2.0}\nbodies:"))
    code, out, err = build()
    assert code == 0, err
    assert {p.name for p in (tmp_path / "fmus").glob("Gapspar*.fmu")} == {
        "GapsparDevice.fmu", "GapsparIrregularWave.fmu", "GapsparRegularWave.fmu", "GapsparElevationWave.fmu"}


@pytest.mark.parametrize("body, resolution, message", [
    ("    geometry: {type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}\n    revolve: {sectors: 720, panel: 0.001}\n",
     10, "more than the 40000"),
    ("    mesh: many.stl\n    mass: equilibrium\n    refine: 3\n", 40, "after 3 refinements"),
    pytest.param("    mesh: many.stl\n    mass: equilibrium\n", 110, "a body without symmetry takes",
                 marks=pytest.mark.validate),   # (make validate: Capytaine cleans the 24 200 triangles twice, 13 s)
], ids=["revolve", "refine", "stl"])
def test_a_mesh_bomb_is_refused_before_the_solve(tmp_path, body, resolution, message):
    """Bounds on our solve (device solves had none; body files 10 000): 720 sectors of 1 mm panels, an STL of 3 200
    triangles refined three times (64 times its panels), an STL of 24 200 triangles. Each is one line naming the
    body, within seconds, before any solve."""
    import time

    import capytaine as cpt

    from orchestrator.devices.bem import device_dataset
    _stl_of(cpt.mesh_sphere(radius=2.0, center=(0.0, 0.0, 0.0), resolution=(resolution, resolution)),
            tmp_path / "many.stl")
    text = CYLINDER.replace("    geometry: {type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}\n    lid: -0.05\n", body)
    (tmp_path / "bomb.yaml").write_text(text)
    t0 = time.perf_counter()
    with pytest.raises(UserError, match=message):
        device_dataset(load_device(tmp_path / "bomb.yaml"), cache_dir=tmp_path)
    assert time.perf_counter() - t0 < 30


@pytest.mark.parametrize("old, new, message", [
    ("axis: [0, 0, 1]}", "axis: [1e200, 1e200, 1e200]}", None),
    ("    lid: -0.05\n", "    lid: -0.05\n    mass: 1.5e4\n", "would sink"),
    ("    lid: -0.05\n", "    lid: -0.05\n    drag: {surge: {Cd: 1.0, area: 2.0}}\n", "no joint moves body buoy in surge"),
    ("    lid: -0.05\n", "    lid: -0.5\n", "the lid at z = -0.5 m is not inside the body"),
], ids=["huge-axis", "heavy", "drag", "lid-below-keel"])
def test_device_files_that_meant_something_else(tmp_path, old, new, message):
    """A joint axis [1e200, 1e200, 1e200] was the zero axis (its square overflowed): now the diagonal; a float of
    three times its buoyancy on a free heave joint, and drag on a DOF no joint moves, were taken without a word:
    now one line each, before any solve."""
    from orchestrator.devices.bem import device_dataset
    (tmp_path / "d.yaml").write_text(CYLINDER.replace(old, new))
    spec = load_device(tmp_path / "d.yaml")
    if message is None:
        assert np.allclose(spec.joints[0].axis, [3**-0.5] * 3, rtol=1e-15)
        return
    with pytest.raises(UserError, match=message):
        device_dataset(spec, cache_dir=tmp_path)


@pytest.mark.parametrize("old, new, message", [
    ("{name: z, type: prismatic", "{name: E_mech, type: prismatic", "also the FMU's own E_mech"),
    ("{name: z, type: prismatic, parent: world, child: buoy, axis: [0, 0, 1]}",
     "{name: z, type: prismatic, parent: world, child: buoy, axis: [0, 0, 1]}\n"
     "  - {name: z_rate, type: prismatic, parent: buoy, child: top, axis: [0, 0, 1]}", "also joint z's z_rate"),
    ("name: cyl\n", "name: cyl\ndescription: \"a bell \\a here\"\n", "control character"),
    ("name: cyl\n", "name: %s\n" % ("c" * 260), "at most 64"),
    ("    lid: -0.05\n", "    lid: -0.05\n    drag: {heave: {Cd: 1e300, area: 1e300}}\n", "at most 100"),
], ids=["E_mech", "z_rate", "control", "long-name", "drag-inf"])
def test_device_files_that_failed_with_a_traceback(tmp_path, old, new, message):
    """Names that collide among the FMU's variables (pythonfmu refused them after the solve, leaving FMUs behind), a
    control character in the description (ExpatError), a 260-character name (ENAMETOOLONG), a drag of 1e300 x 1e300
    (inf in the generated module): one line each when the file is read."""
    text = CYLINDER.replace(old, new)
    if "z_rate" in new:  # a second body for the second joint
        text = text.replace("joints:", "  - name: top\n    geometry: {type: sphere, radius: 0.5, draft: 0.5}\n"
                            "    mass: 10.0\n    inertia: [1.0, 1.0, 1.0]\njoints:")
    (tmp_path / "d.yaml").write_text(text)
    with pytest.raises(UserError, match=message):
        load_device(tmp_path / "d.yaml")


@pytest.mark.parametrize("key", ["waves", "fit"])
def test_a_band_below_the_imported_data_is_one_line(tmp_path, key):
    """`waves: {max: 0.001}` or `fit: {max: 0.001}` on WEC-Sim's WAMIT data (0.02 to 5.2 rad/s): IndexError before;
    now one line naming the key and the data's band."""
    folder = REPO / "blocks" / "devices"
    text = (folder / "rm3_wamit.yaml").read_text().replace("wecsim/", str(folder / "wecsim") + "/")
    text = "\n".join(line for line in text.splitlines() if not line.startswith(("waves:", "fit:")))
    (tmp_path / "d.yaml").write_text(text + "\n%s: {max: 0.001}\n" % key)
    with pytest.raises(UserError, match=r"%s\.max: 0\.001 rad/s leaves fewer than 3" % key):
        device_data(load_device(tmp_path / "d.yaml"), log=lambda m: None)


@pytest.mark.parametrize("body, bem", [
    ("    mesh: loop.stl\n    mass: equilibrium\n", "  solve: capytaine\n  frequencies: {min: 0.5, max: 5.0, count: 10}\n"),
    ("    geometry: {type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}\n", "  file: loop.nc\n"),
], ids=["mesh", "bem-file"])
def test_a_loop_of_symbolic_links_is_a_file_not_found(tmp_path, body, bem):
    """A mesh or BEM file that is a loop of symbolic links (a -> b -> a) was a RuntimeError traceback: one line."""
    for suffix in ("stl", "nc"):
        (tmp_path / ("loop.%s" % suffix)).symlink_to(tmp_path / ("back.%s" % suffix))
        (tmp_path / ("back.%s" % suffix)).symlink_to(tmp_path / ("loop.%s" % suffix))
    text = CYLINDER.replace("    geometry: {type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}\n    lid: -0.05\n", body)
    text = text.replace("  solve: capytaine\n  frequencies: {min: 0.5, max: 5.0, count: 10}\n", bem)
    (tmp_path / "d.yaml").write_text(text)
    with pytest.raises(UserError, match="not found"):
        load_device(tmp_path / "d.yaml")


def _stl_of(mesh, path):
    """An ASCII STL of a Capytaine mesh (its quads as two triangles each)."""
    lines = ["solid parts"]
    for face in mesh.faces:
        corners = [mesh.vertices[k] for k in face]
        for tri in ((corners[0], corners[1], corners[2]), (corners[0], corners[2], corners[3])):
            lines += ["facet normal 0 0 0", "outer loop"] + ["vertex %r %r %r" % tuple(float(x) for x in p) for p in tri]
            lines += ["endloop", "endfacet"]
    path.write_text("\n".join(lines + ["endsolid parts"]) + "\n")


@pytest.mark.parametrize("shift, overlapping", [(0.3, True), (3.0, False)], ids=["overlapping", "apart"])
def test_a_mesh_of_parts_that_overlap_is_refused(tmp_path, shift, overlapping):
    """An STL of two boxes through each other counted their common volume twice (the mass at equilibrium doubled
    there): refused in one line. Two boxes apart are taken, their volume the two boxes' sum (closed form
    2 x 1 m x 1 m x 0.6 m below the water)."""
    import capytaine as cpt

    from orchestrator.devices.bem import displaced_volumes
    box = cpt.mesh_parallelepiped(size=(1.0, 1.0, 1.0), resolution=(4, 4, 4), center=(0.0, 0.0, -0.1))
    _stl_of(box + box.translated_x(shift), tmp_path / "parts.stl")
    text = CYLINDER.replace("    geometry: {type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}\n    lid: -0.05\n",
                            "    mesh: parts.stl\n    mass: equilibrium\n")
    (tmp_path / "parts.yaml").write_text(text)
    if overlapping:
        with pytest.raises(UserError, match="parts.stl holds parts that overlap"):
            load_device(tmp_path / "parts.yaml")
    else:
        assert displaced_volumes(load_device(tmp_path / "parts.yaml"))["buoy"] == pytest.approx(2 * 0.6, rel=1e-9)
