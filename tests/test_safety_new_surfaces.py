"""Safe by construction for the new surfaces (issue 16): each reproduction of the red team's report as a regression
test. A run that failed says so (exit 1, INCOMPLETE, complete false); nothing is written through a link; imports
and builds never put two things under one name; bad input is one line with exit 2, never a traceback or a hang."""
import json
import os

import pytest
from conftest import REPO, run_cli

SYSTEM = REPO / "systems" / "paper_1dof.yaml"


def _one_line(err):
    """The one line that says what is wrong (warnings, each a line of its own, aside)."""
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith("warning: ")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_a_non_finite_input_refused_by_an_fmu_is_a_failed_run(fmus, write_system, tmp_path):
    """The wave force scaled by 1e308 reaches the buoy as inf: the buoy refuses the step (fmi2Discard, its reason
    logged as an error). That is a failed run: exit 1, the CSV marked incomplete, complete false, the reason said."""
    path = write_system("""
    components:
      wave: {fmu: {fmus}/SineWave.fmu, start: {H: 1.0, T: 3.5}}
      buoy: {fmu: {fmus}/Buoy1DoF.fmu}
    connections:
      - {from: wave.F, to: buoy.F_wave, factor: 1.0e308}
    experiment: {stop_time: 1.0, step_size: 0.01}
    """)
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert code == 1, (out, err)
    line = _one_line(err)
    assert "refused the step" in line and "non-finite input" in line and "buoy" in line
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["complete"] is False and "non-finite input" in summary["error"]
    assert (tmp_path / "out" / "results.csv").read_text().splitlines()[-1].startswith("# INCOMPLETE")


@pytest.mark.parametrize("name", [".lock", "results.csv"])
def test_no_write_through_a_link_in_the_output_folder(fmus, tmp_path, name):
    """DIR/.lock or DIR/results.csv a symbolic link to a file elsewhere: the run refuses in one line (exit 2) and
    the file the link points to is untouched."""
    target = tmp_path / "precious.txt"
    target.write_text("keep me\n")
    out = tmp_path / "out"
    out.mkdir()
    os.symlink(target, out / name)
    code, _, err = run_cli("run", SYSTEM, "--out", out, "--stop-time", "0.1", "--quiet")
    assert code == 2 and "is a symbolic link" in _one_line(err)
    assert target.read_text() == "keep me\n"


def test_summary_and_checkpoint_replace_a_link_rather_than_follow_it(fmus, tmp_path):
    target = tmp_path / "precious.txt"
    target.write_text("keep me\n")
    out = tmp_path / "out"
    out.mkdir()
    os.symlink(target, out / "summary.json")
    os.symlink(target, out / "summary.json.tmp")
    code, _, err = run_cli("run", SYSTEM, "--out", out, "--stop-time", "0.1", "--quiet")
    assert code == 0, err
    assert target.read_text() == "keep me\n" and not (out / "summary.json").is_symlink()
    assert json.loads((out / "summary.json").read_text())["complete"] is True


def _osp(tmp_path, simulators):
    """An OSP configuration: simulators [(name, source, the FMU file to put at source or None)]."""
    folder = tmp_path / "osp"
    folder.mkdir()
    lines = ['<?xml version="1.0" encoding="utf-8"?>',
             '<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">',
             "<BaseStepSize>0.01</BaseStepSize><Simulators>"]
    for name, source, fmu in simulators:
        lines.append('<Simulator name="%s" source="%s"/>' % (name, source))
        if fmu is not None:
            (folder / source).parent.mkdir(parents=True, exist_ok=True)
            (folder / source).write_bytes(fmu.read_bytes())
    lines.append("</Simulators><Connections/></OspSystemStructure>")
    (folder / "OspSystemStructure.xml").write_text("\n".join(lines))
    return folder


def test_an_import_never_puts_two_components_on_one_fmu(fmus, tmp_path):
    """a/X.fmu, b/X.fmu and b_X.fmu (three different FMUs): imported, each component keeps its own FMU."""
    import yaml
    from fmpy import read_model_description
    originals = {"wave": fmus / "SineWave.fmu", "buoy": fmus / "Buoy1DoF.fmu", "generator": fmus / "LinearGenerator.fmu"}
    folder = _osp(tmp_path, [("wave", "a/X.fmu", originals["wave"]), ("buoy", "b/X.fmu", originals["buoy"]),
                             ("generator", "b_X.fmu", originals["generator"])])
    code, _, err = run_cli("import", folder, "--out", tmp_path / "imported.yaml")
    assert code == 0, err
    doc = yaml.safe_load((tmp_path / "imported.yaml").read_text())
    files = {name: tmp_path / comp["fmu"] for name, comp in doc["components"].items()}
    assert len(set(files.values())) == 3
    for name, path in files.items():
        assert read_model_description(str(path)).modelName == read_model_description(str(originals[name])).modelName


@pytest.mark.parametrize("simulators, message", [
    ([("buoy", "A.fmu", "SineWave"), ("buoy", "B.fmu", "Buoy1DoF")], "a second simulator named 'buoy'"),
    ([("wave", "/etc/hostname", None)], "must be an FMU file inside the configuration's folder"),
    ([("wave", "../outside.fmu", None)], "must be an FMU file inside the configuration's folder"),
    ([("wave", "notes.fmu", "text")], "notes.fmu is not an FMU"),
])
def test_osp_configurations_that_cannot_be_imported_as_they_are(fmus, tmp_path, simulators, message):
    text = tmp_path / "notes.txt"
    text.write_text("not a zip\n")
    folder = _osp(tmp_path, [(n, s, text if f == "text" else fmus / ("%s.fmu" % f) if f else None)
                             for n, s, f in simulators])
    code, _, err = run_cli("import", folder, "--out", tmp_path / "imported.yaml")
    assert code == 2 and message in _one_line(err)


def _chain(tmp_path, name="MyBuoy", extra_parameter=None):
    text = (REPO / "blocks" / "chains" / "buoy1dof.yaml").read_text().replace("name: Buoy1DoF", "name: %s" % name)
    if extra_parameter:
        text = text.replace("parameters:\n", "parameters:\n  %s: {start: 1.0, unit: kg}\n" % extra_parameter)
    path = tmp_path / "chain.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("name, extra, message", [
    ("MyBuoy", "\uff4d", "is not in its normal form: Python reads it as 'm'"),
    ("SineWave", None, "the FMU name SineWave is taken (by SineWave)"),
    ("sinewave", None, "the FMU name sinewave is taken (by SineWave)"),
    ("Wec_common", None, "is that of a module every FMU carries"),
    ("Chain_buoy", None, "is that of a module every FMU carries"),
    ("Pythonfmu", None, "is that of a module every FMU carries"),
])
def test_a_chain_name_that_would_shadow_another_block_or_module_is_refused(tmp_path, name, extra, message):
    code, _, err = run_cli("build", _chain(tmp_path, name, extra), "--out", tmp_path / "fmus")
    assert code == 2 and message in _one_line(err)
    assert not list((tmp_path / "fmus").glob("*.fmu")) if (tmp_path / "fmus").exists() else True


@pytest.mark.parametrize("text", ["nl\n", "wave\n"])
def test_names_with_a_trailing_newline_are_refused(fmus, write_system, text):
    path = write_system("""
    name: %s
    components:
      wave: {fmu: {fmus}/SineWave.fmu}
    """ % json.dumps(text))
    code, _, err = run_cli("validate", path)
    assert code == 2 and "is not a name" in _one_line(err)


@pytest.mark.parametrize("edit, message", [
    ({"step_size: 0.001": "step_size: 5.0e-324"}, "give a step of at least 1e-09 s"),
    ({"interval: 0.01": "interval: 0.0015"}, "is not a whole number of steps"),
    ({"window: [10.0, 60.0]": "window: [60.0, 10.0]"}, "t_start < t_end"),
    ({"fmu: ../fmus/SineWave.fmu": "fmu: \"../fmus/Sine\\0Wave.fmu\""}, "cannot use the path"),
])
def test_system_files_refused_in_one_line(fmus, tmp_path, edit, message):
    text = SYSTEM.read_text()
    for old, new in edit.items():
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / "s.yaml"
    path.write_text(text.replace("../fmus/", str(fmus) + "/"))
    code, _, err = run_cli("validate", path)
    assert code == 2 and message in _one_line(err)


def test_a_window_without_a_power_is_refused(fmus, write_system):
    path = write_system("""
    components:
      wave: {fmu: {fmus}/SineWave.fmu}
    report: {window: [1.0, 2.0]}
    """)
    code, _, err = run_cli("validate", path)
    assert code == 2 and "give report.power" in _one_line(err)


def test_a_symlink_loop_as_an_fmu_path(fmus, write_system, tmp_path):
    os.symlink(tmp_path / "loop", tmp_path / "loop")
    path = write_system("""
    components:
      wave: {fmu: %s}
    """ % (tmp_path / "loop"))
    code, _, err = run_cli("validate", path)
    assert code == 2 and "cannot use the path" in _one_line(err)


def test_stop_time_moves_the_window_and_says_so(fmus, tmp_path):
    code, out, err = run_cli("run", SYSTEM, "--stop-time", "20", "--out", tmp_path / "out", "--quiet")
    assert code == 0 and "report.window [10, 60] s moved to [10, 20] s by --stop-time 20 s" in err
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())   # then cut to 2 whole periods of 3.5 s
    assert summary["power_window_s"] == [pytest.approx(13.0), 20.0]


@pytest.mark.parametrize("args, message", [
    (["--stop-time", "1e308", "--step-size", "1e-308"], "give a step of at least"),
    (["--set", "wave.H=1_0"], "in decimal digits"),
    (["--set", "wave.H=\u0661\u0662"], "in decimal digits"),
])
def test_run_options_refused_in_one_line(fmus, tmp_path, args, message):
    code, _, err = run_cli("run", SYSTEM, *args, "--out", tmp_path / "out")
    assert code == 2 and message in _one_line(err)


@pytest.mark.parametrize("args, message", [
    (["--hm0", "1:2:1e-320", "--te", "8:10:2"], "more than 200 bins"),
    (["--hm0", "1:1e308:1e-308", "--te", "8:10:2"], "more than 200 bins"),
    (["--hm0", "1:2:1", "--te", "1e-300:1e-300:1"], "bin centres must be positive"),
    (["--hm0", "1:2:1", "--te", "100:110:2"], "a sea state's lie in [0.5, 40] s"),
    (["--hm0", "1e300:1e300:1", "--te", "8:10:2"], "a sea state's lie in [0.01, 30] m"),
    (["--hm0", "1:1.000001:0.0000001", "--te", "8:10:2"], "the bin width 1e-07 must lie in"),
    (["--hm0", "1:2:1", "--te", "8:10:2", "--seeds", "100000000"], "give 1 to 1000"),
])
def test_power_matrix_arguments_refused_in_one_line(fmus, tmp_path, args, message):
    code, _, err = run_cli("power-matrix", REPO / "systems" / "hydro_irregular.yaml", *args, "--out", tmp_path / "pm")
    assert code == 2 and message in _one_line(err)


def test_aep_refuses_a_fifo_and_a_garbage_description(tmp_path):
    fifo = tmp_path / "power_matrix.csv"
    os.mkfifo(fifo)
    sea = REPO / "data" / "pacwave_1995_hindcast.csv"
    code, _, err = run_cli("aep", "--power-matrix", fifo, "--sea-states", sea, "--out", tmp_path / "a")
    assert code == 2 and "not a regular file" in _one_line(err)
    folder = tmp_path / "pm"
    folder.mkdir()
    (folder / "power_matrix.csv").write_text("Hm0_m,Te_s,mean_power_W\n1.0,8.0,100.0\n")
    (folder / "power_matrix.json").write_text("{not json")
    code, _, err = run_cli("aep", "--power-matrix", folder / "power_matrix.csv", "--sea-states", sea, "--out",
                           tmp_path / "a")
    assert code == 2 and "not the JSON" in _one_line(err)


@pytest.mark.parametrize("formula, message", [
    ("((9**16)**16)**16", "out of range"), ("exp(exp(exp(exp(100))))", "math range error"),
    ("sqrt(-1)", "math domain error"), ("asin(2)", "math domain error"), ("1/0", "division by zero"),
    ("log(0)", "math domain error"), ("0**-1", "cannot be raised"), ("m*exp(exp(7))", "math range error"),
    ("(((9**-16)**-16)**-16)**-16", "out of range"),
])
def test_chain_formulas_that_would_hang_or_fail_are_refused(tmp_path, formula, message):
    import time
    text = (REPO / "blocks" / "chains" / "buoy1dof.yaml").read_text().replace(
        "name: Buoy1DoF", "name: Formula").replace("  k:     {start: 10000.0,", "  k:     {start: 10000.0,", 1)
    text = text.replace("    mass: m\n", "    mass: %s\n" % json.dumps(formula), 1)
    path = tmp_path / "chain.yaml"
    path.write_text(text)
    t0 = time.time()
    code, _, err = run_cli("derive", path)
    assert time.time() - t0 < 30
    assert code == 2 and message in _one_line(err)


@pytest.mark.parametrize("edit, message", [
    ({"count: 80": "count: 3"}, "a whole count from 10 to 1000"),
    ({"count: 80": "count: 10000000"}, "a whole count from 10 to 1000"),
    ({"max: 8.0, count": "max: 1.0e300, count"}, "outside the range a body can have"),
    ({"min: 0.1, max": "min: 1.0e-300, max"}, "outside the range a body can have"),
    ({"water_depth: infinite": "water_depth: 0.1"}, "not deeper than the body's draft"),
    ({"water_depth: infinite": "water_depth: 1.0e300"}, "outside the range a body can have"),
    ({"water_depth: infinite": "water_depth: 1.0e-300"}, "outside the range a body can have"),
    ({"rho: 1030.0": "rho: 1.0e308"}, "outside the range a body can have"),
    ({"g: 9.81": "g: 1.0e-300"}, "outside the range a body can have"),
    ({"radius: 2.5": "radius: 1.0e-300"}, "outside the range a body can have"),
    ({"radius: 2.5": "radius: 1.0e300"}, "outside the range a body can have"),
    ({"lid: -0.05": "lid: -1.0e300"}, "is not inside the body"),
    ({"lid: -0.05": "lid: -10.0"}, "is not inside the body"),
    ({"[24, 96, 8]": "[100000, 100000, 100000]"}, "panels: the BEM solve would take hours"),
])
def test_body_files_refused_in_one_line(tmp_path, edit, message):
    text = (REPO / "blocks" / "bodies" / "paper_cylinder.yaml").read_text()
    for old, new in edit.items():
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / "body.yaml"
    path.write_text(text)
    code, _, err = run_cli("hydro", path, "--out", tmp_path / "b.nc")
    assert code == 2 and message in _one_line(err)


def test_a_mesh_path_with_a_nul_is_refused(tmp_path):
    text = (REPO / "blocks" / "bodies" / "paper_cylinder.yaml").read_text().replace(
        "geometry: {type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}", 'geometry: {type: mesh, file: "a\\0b.stl"}')
    path = tmp_path / "body.yaml"
    path.write_text(text.replace("mesh: {resolution: [24, 96, 8], lid: -0.05}", "mesh: {}"))
    code, _, err = run_cli("hydro", path, "--out", tmp_path / "b.nc")
    assert code == 2 and "NUL" in _one_line(err)


def test_an_unknown_unit_in_a_chain_file(tmp_path):
    text = (REPO / "blocks" / "chains" / "buoy1dof.yaml").read_text().replace("unit: N/m,", "unit: furlong,", 1)
    path = tmp_path / "chain.yaml"
    path.write_text(text.replace("name: Buoy1DoF", "name: Units"))
    code, _, err = run_cli("derive", path)
    assert code == 2 and "unknown unit 'furlong'" in _one_line(err)


def test_outputs_that_are_the_wrong_kind_of_path(fmus, tmp_path):
    (tmp_path / "folder.ssp").mkdir()
    (tmp_path / "file").write_text("x")
    code, _, err = run_cli("export", SYSTEM, "--format", "ssp", "--out", tmp_path / "folder.ssp")
    assert code == 2 and "is a folder" in _one_line(err)
    code, _, err = run_cli("export", SYSTEM, "--format", "osp", "--out", tmp_path / "file")
    assert code == 2 and "is a file" in _one_line(err)
    code, _, err = run_cli("hydro", REPO / "blocks" / "bodies" / "paper_cylinder.yaml", "--out", tmp_path)
    assert code == 2 and "is a folder" in _one_line(err)


def test_a_study_stopped_by_sigterm_exits_at_once_and_leaves_no_unpacked_fmu(fmus, tmp_path):
    """SIGTERM mid-study (the workers inside their cases): exit 143 within 5 s, no worker process left, and the
    workers' temporary folder (their unpacked FMUs) removed."""
    import signal
    import subprocess
    import sys
    import time
    temp = tmp_path / "tmp"
    temp.mkdir()
    p = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "power-matrix",
                          str(REPO / "systems" / "hydro_irregular.yaml"), "--hm0", "1:3:1", "--te", "7:11:2",
                          "--duration", "300", "--workers", "2", "--out", str(tmp_path / "pm")],
                         cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=dict(os.environ, TMPDIR=str(temp)))
    deadline = time.time() + 120
    while time.time() < deadline and not list(temp.glob("wec-fmu-workers-*/fmu_*")):
        time.sleep(0.1)   # a worker has unpacked an FMU: a case is running
    assert list(temp.glob("wec-fmu-workers-*/fmu_*")), p.stderr.read() if p.poll() is not None else "no case ran"
    t0 = time.time()
    p.send_signal(signal.SIGTERM)
    p.wait(timeout=30)
    assert p.returncode == 143 and time.time() - t0 < 5.0
    assert not list(temp.glob("wec-fmu-workers-*")) and not list(temp.glob("fmu_*"))
    assert "Traceback" not in p.stderr.read()


def test_regular_waves_average_over_whole_periods(fmus, tmp_path):
    """hydro_regular at T = 12 s to 250 s: the window [60, 250] s (moved by --stop-time) is shortened to 15 whole
    periods, [70, 250] s. In the steady state a mean over whole periods does not depend on where they start: the
    same 15 periods shifted by T/3 give the same mean power within 0.2 % (a window of 15.83 periods would not:
    the power oscillates about its mean by as much as the mean, at twice the wave frequency)."""
    import numpy as np
    from helpers import read_csv
    code, _, err = run_cli("run", REPO / "systems" / "hydro_regular.yaml", "--set", "wave.T=12", "--stop-time", "250",
                           "--out", tmp_path / "out", "--quiet")
    assert code == 0, err
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["power_window_s"] == [pytest.approx(70.0), 250.0]
    assert "15 whole periods of wave.T = 12 s" in summary["mean_power_method"]
    data, _ = read_csv(tmp_path / "out" / "results.csv")
    t, E = data["time"], data["generator.E"]
    shifted = (np.interp(246.0, t, E) - np.interp(66.0, t, E)) / 180.0
    assert summary["mean_power_W"] == pytest.approx(shifted, rel=2e-3)


def test_a_checkpoint_with_a_key_given_twice_is_refused(fmus, tmp_path):
    """A checkpoint edited to hold an FMU's state twice (JSON keeps the last one silently): refused naming the key."""
    import signal
    import subprocess
    import sys
    import time
    out = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "run", str(SYSTEM), "--out", str(out),
                          "--checkpoint-every", "0.5", "--quiet"], cwd=REPO, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while not (out / "checkpoint.json").exists() and time.time() < deadline:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    p.wait(timeout=60)
    text = (out / "checkpoint.json").read_text()
    name = next(iter(json.loads(text)["fmu_states"]))
    (out / "checkpoint.json").write_text(text.replace('"fmu_states": {', '"fmu_states": {"%s": "AAAA", ' % name, 1))
    code, _, err = run_cli("run", "--resume", out)
    assert code == 2 and "given twice" in _one_line(err)
