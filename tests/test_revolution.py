"""A body of revolution re-panelled from its mesh file (orchestrator.hydro.revolution), and refused when it is not."""
import math

import capytaine as cpt
import numpy as np
import pytest
from conftest import REPO, run_cli

from orchestrator.hydro.bem import _load_mesh
from orchestrator.hydro.revolution import meridian, revolved_mesh

WECSIM = REPO / "blocks" / "devices" / "wecsim"


def test_the_meridian_of_a_coarse_cylinder_is_its_profile():
    """Capytaine's 12-sector vertical cylinder (r 2 m, 6 m long, centred 1 m below the surface): the cut through a
    vertex's azimuth gives the exact radius; the wetted meridian from the surface down the side and in to the axis;
    revolved in 60 sectors its volume is pi r^2 draft to the circle's polygon (1 - sin(2 pi / 60) 60 / (2 pi))."""
    mesh = cpt.mesh_vertical_cylinder(radius=2.0, length=6.0, center=(0, 0, -1.0), resolution=(2, 12, 10))
    (line,) = meridian(mesh)
    assert np.allclose(line, [(2.0, 0.0), (2.0, -4.0), (0.0, -4.0)], atol=1e-9)
    revolved = revolved_mesh(mesh, 60, 0.3)
    polygon = 60 / (2 * math.pi) * math.sin(2 * math.pi / 60)
    assert revolved.volume == pytest.approx(math.pi * 4.0 * 4.0 * polygon, rel=1e-9)
    assert revolved.faces_areas.max() <= 0.3 * 2 * math.pi * 2.0 / 60   # at most 0.3 m along the meridian
    normals, centres = revolved.faces_normals, revolved.faces_centers
    outward = np.where(np.abs(centres[:, 2] + 4.0) < 1e-9, -normals[:, 2],
                       (normals[:, 0] * centres[:, 0] + normals[:, 1] * centres[:, 1]))
    assert np.all(outward > 0)


@pytest.mark.parametrize("stl, offset, corners", [
    # WEC-Sim's RM3 (blocks/devices/wecsim/README.md): spar column r 3 m, heave plate r 15 m from 29.9 to 30 m deep;
    # float: an annulus r 3.04-10 m, its bottom flat to r 5.03 m at 3.03 m then sloping up to r 10 m at 2 m
    ("rm3_plate.stl", -21.29, [(3.0, 0.0), (3.0, -29.9), (15.0, -29.9), (15.0, -30.0), (0.0, -30.0)]),
    ("rm3_float.stl", -0.72, [(10.0, 0.0), (10.0, -2.0), (5.03, -3.03), (3.04, -3.03), (3.04, 0.0)]),
])
def test_rm3_meridians_from_wecsim_stls(stl, offset, corners):
    """The meridians cut out of WEC-Sim's STLs are RM3's drawn dimensions (to the STLs' 1 cm rounding); revolved,
    the wetted volumes are the STLs' within 0.5 % (their 54- and 62-sided polygons hold 0.2-0.3 % less area than
    the circles; measured 0.33 % and 0.03 %)."""
    mesh = _load_mesh(WECSIM / stl).translated((0, 0, offset))
    (line,) = meridian(mesh)
    assert np.allclose(line, corners, atol=0.011)
    wetted = mesh.immersed_part().volume
    assert revolved_mesh(mesh, 64, 0.8).volume == pytest.approx(wetted, rel=0.005)


def test_a_flap_is_not_a_body_of_revolution(tmp_path):
    """OSWEC's flap: revolved, its volume is not the mesh's: the device file is refused at its `revolve` line."""
    device = (REPO / "blocks" / "devices" / "oswec.yaml").read_text().replace("mesh: wecsim/", "mesh: %s/" % WECSIM)
    lines = device.splitlines()
    k = next(i for i, line in enumerate(lines) if "oswec_flap.stl" in line)
    lines.insert(k + 1, " " * (len(lines[k]) - len(lines[k].lstrip())) + "revolve: {sectors: 32, panel: 1.0}")
    path = tmp_path / "flap.yaml"
    path.write_text("\n".join(lines) + "\n")
    code, _, err = run_cli("hydro", str(path), "--out", tmp_path / "flap.nc")
    assert code == 2
    assert "%s:%d:" % (path, k + 2) in err and "not a body of revolution" in err, err
