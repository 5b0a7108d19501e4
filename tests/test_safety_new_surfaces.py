"""Safe by construction for the new surfaces (issue 16): each reproduction of the red team's report as a regression
test. A run that failed says so (exit 1, INCOMPLETE, complete false); nothing is written through a link; imports
and builds never put two things under one name; bad input is one line with exit 2, never a traceback or a hang."""
import json
import os

import pytest

from conftest import REPO, run_cli

SYSTEM = REPO / "systems" / "paper_1dof.yaml"


def _one_line(err):
    lines = [line for line in err.splitlines() if line.strip()]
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
    from fmpy import read_model_description
    import yaml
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
