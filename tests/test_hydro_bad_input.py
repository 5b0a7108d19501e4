"""Bad hydro input: one line naming the file and the place, exit code 2."""
import pytest
from conftest import REPO, run_cli

CYLINDER = (REPO / "blocks" / "bodies" / "paper_cylinder.yaml").read_text()
NDBC = REPO / "data" / "ndbc_spectral_density_2018-01.txt"


def _one_line(code, err):
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith("  BEM")]
    assert code == 2 and len(lines) == 1, err
    return lines[0]


BAD_BODIES = [
    ("unknown geometry", CYLINDER.replace("type: cylinder", "type: cilinder"), "unknown geometry 'cilinder' (did you mean 'cylinder'?)"),
    ("negative draft", CYLINDER.replace("draft: 0.25", "draft: -0.25"), "geometry.draft: draft = -0.25 must be > 0"),
    ("draft beyond the height", CYLINDER.replace("draft: 0.25", "draft: 0.6"), "not less than the body's height 0.5 m"),
    ("mass it cannot float", CYLINDER.replace("draft: 0.25}", "}").replace("mass: equilibrium", "mass: 20000"),
     "cannot float 20000 kg: it floats at most 10112 kg"),
    ("mass and draft disagree", CYLINDER.replace("mass: equilibrium", "mass: 4000"), "does not float at the draft 0.25 m"),
    ("missing mesh file", CYLINDER.replace("geometry: {type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}",
                                           "geometry: {type: mesh, file: hull.stl}").replace(
        "mesh: {resolution: [24, 96, 8], lid: -0.05}", "mesh: {}"), "mesh file 'hull.stl' not found"),
    ("empty frequency grid", CYLINDER.replace("frequencies: {min: 0.1, max: 8.0, count: 80}",
                                              "frequencies: {min: 2.0, max: 1.0, count: 0}"), "give min < max [rad/s] and a whole count from 10 to 1000"),
]


@pytest.mark.parametrize("name, text, message", BAD_BODIES, ids=[b[0] for b in BAD_BODIES])
def test_bad_body_file(tmp_path, name, text, message):
    path = tmp_path / "body.yaml"
    path.write_text(text)
    line = _one_line(*run_cli("hydro", path, "--out", tmp_path / "x.nc")[::2])
    assert line.startswith("error: %s:" % path) and message in line, line
    assert not (tmp_path / "x.nc").exists()


def test_mesh_that_is_not_a_closed_hull(tmp_path):
    """An open surface (a box without its lid) is refused, naming the file."""
    (tmp_path / "open.stl").write_text("""solid open
facet normal 0 0 -1
 outer loop
  vertex 0 0 -1
  vertex 1 1 -1
  vertex 1 0 -1
 endloop
endfacet
facet normal 0 0 -1
 outer loop
  vertex 0 0 -1
  vertex 0 1 -1
  vertex 1 1 -1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 -1
  vertex 0 0 1
  vertex 0 1 1
 endloop
endfacet
endsolid open
""")
    path = tmp_path / "body.yaml"
    path.write_text(BAD_BODIES[5][1].replace("hull.stl", "open.stl"))
    line = _one_line(*run_cli("hydro", path)[::2])
    assert "open.stl is not a closed hull" in line, line


def _measured(write_system, text_file, when):
    return write_system("""
components:
  wave:
    fmu: {fmus}/PaperCylinderIrregularWave.fmu
    start: {spectrum: measured, spectrum_file: %s, spectrum_time: "%s"}
  buoy: {fmu: {fmus}/PaperCylinderBuoy.fmu}
connections:
  - {from: wave.F_exc, to: buoy.F_exc}
experiment: {stop_time: 1.0, step_size: 0.01}
""" % (text_file, when))


def test_spectrum_file_with_a_malformed_row(write_system, tmp_path):
    lines = NDBC.read_text().splitlines()
    lines[5] = lines[5][:30] + " x.yz " + lines[5][36:]
    bad = tmp_path / "swden.txt"
    bad.write_text("\n".join(lines) + "\n")
    line = _one_line(*run_cli("run", _measured(write_system, bad, "2018-01-13 11:40"), "--out", tmp_path / "o",
                              "--quiet")[::2])
    assert "%s:6: malformed row" % bad in line, line


def test_spectrum_file_without_that_date(write_system, tmp_path):
    line = _one_line(*run_cli("run", _measured(write_system, NDBC, "2018-02-30 11:40"), "--out", tmp_path / "o",
                              "--quiet")[::2])
    assert "not 'YYYY-MM-DD HH:MM'" in line, line
    line = _one_line(*run_cli("run", _measured(write_system, NDBC, "2018-03-01 11:40"), "--out", tmp_path / "o",
                              "--quiet")[::2])
    assert "no record at 2018-03-01 11:40 (the file holds 2018-01-01 00:40 to 2018-01-31 23:40)" in line, line


def test_wave_period_outside_the_bem_band(write_system, tmp_path):
    path = write_system("""
components:
  wave: {fmu: {fmus}/PaperCylinderRegularWave.fmu, start: {T: 1.0}}
  buoy: {fmu: {fmus}/PaperCylinderBuoy.fmu}
connections:
  - {from: wave.F_exc, to: buoy.F_exc}
experiment: {stop_time: 1.0, step_size: 0.01}
""")
    line = _one_line(*run_cli("run", path, "--out", tmp_path / "o", "--quiet")[::2])
    # refused before the run: the wave FMU declares the periods of its body's BEM band, [0.1, 5] rad/s, as T's range
    assert "T = 1.0 s is outside the range PaperCylinderRegularWave.fmu declares for it: [1.25664, 62.8319]" in line, line
