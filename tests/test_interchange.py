"""Our systems in SSP and OSP form, run in libcosim and in fmpy's SSP runner, and imported back."""
import zipfile

import numpy as np
import pytest
from conftest import REPO, run_cli
from helpers import read_csv

from orchestrator.cosim.runner import run_system
from orchestrator.cosim.system import load_system
from orchestrator.interchange import export_osp, export_ssp, import_system
from orchestrator.interchange.peers import run_fmpy_ssp, run_libcosim

SYSTEMS = ["paper_1dof", "paper_2dof"]
SIGNALS = ["buoy.z", "buoy.v", "generator.i", "generator.P"]
STOP, STEP = 2.0, 1e-3


def _reference(name, tmp_path, feedthrough=None):
    """orchestrator run --algorithm jacobi --input-approximation zoh [--feedthrough F], recorded at every step."""
    system = load_system(REPO / "systems" / ("%s.yaml" % name), stop_time=STOP, step_size=STEP, algorithm="jacobi",
                         input_approximation="zoh", feedthrough=feedthrough)
    system.record_interval = STEP
    run_system(system, tmp_path / "ours", warn=lambda m: None)
    data, _ = read_csv(tmp_path / "ours" / "results.csv")
    return system, data


@pytest.mark.parametrize("name", SYSTEMS)
def test_libcosim_runs_our_ssp_and_osp_alike(fmus, tmp_path, name):
    system, ours = _reference(name, tmp_path)
    ssp = export_ssp(system, tmp_path / ("%s.ssp" % name))
    osp = export_osp(system, tmp_path / "osp").parent
    for source in (ssp, osp):
        values, _ = run_libcosim(source, STOP, STEP, SIGNALS, every_step=True)
        for sig in SIGNALS:
            theirs = np.array(values[sig])
            assert len(theirs) == 2000
            scale = max(1.0, np.max(np.abs(ours[sig])))
            assert np.max(np.abs(theirs - ours[sig][1:])) <= 1e-9 * scale, (source, sig)


@pytest.mark.parametrize("name", SYSTEMS)
def test_fmpy_ssp_runner_agrees(fmus, tmp_path, name):
    system, ours = _reference(name, tmp_path)
    ssp = export_ssp(system, tmp_path / ("%s.ssp" % name))
    result, _ = run_fmpy_ssp(ssp, STOP, STEP)
    for sig in SIGNALS:
        theirs = result[sig][:2000]          # fmpy may take one step more (its time accumulates)
        scale = max(1.0, np.max(np.abs(ours[sig])))
        assert np.max(np.abs(theirs - ours[sig][1:])) <= 1e-9 * scale, sig


TWO_WAY = {"coupled_1dof": ["buoy.z", "buoy.v", "generator.i", "generator.P", "generator.F_pto"],
           "hydro_regular": ["buoy.z", "buoy.v", "buoy.F_rad", "generator.P", "generator.E"]}


@pytest.mark.parametrize("name", sorted(TWO_WAY))
def test_two_way_systems_equal_plain_jacobi_masters_with_feedthrough_none(fmus, tmp_path, name, measured):
    """A system whose generator feeds its force back to the buoy (a loop of feedthrough: the generator's force
    depends directly on the buoy's velocity): with --feedthrough none the master reads every output right after
    doStep, as libcosim and fmpy's SSP runner do, and equals both within 1e-9 at every step. The default
    (feedthrough corrected) differs from them by more than that: the comparison can fail."""
    signals = TWO_WAY[name]
    system, ours = _reference(name, tmp_path, feedthrough="none")
    _, corrected = _reference(name, tmp_path / "corrected")
    ssp = export_ssp(system, tmp_path / ("%s.ssp" % name))
    libcosim, _ = run_libcosim(ssp, STOP, STEP, signals, every_step=True)
    fmpy_result, _ = run_fmpy_ssp(ssp, STOP, STEP)
    for peer, result, rows in (("libcosim", libcosim, None), ("fmpy", fmpy_result, 2000)):
        deviations = {}  # each signal's largest difference from ours, relative to max(1, its largest value)
        for sig in signals:
            theirs = np.array(result[sig])[:rows]
            assert len(theirs) == 2000, (peer, sig)
            deviations[sig] = np.max(np.abs(theirs - ours[sig][1:])) / max(1.0, np.max(np.abs(ours[sig])))
        measured("two-way-peer-%s[%s]" % (peer, name), max(deviations.values()), "", 1e-9)
        for sig, deviation in deviations.items():
            assert deviation <= 1e-9, (peer, sig)
    assert max(np.max(np.abs(corrected[s] - ours[s])) / max(1.0, np.max(np.abs(ours[s]))) for s in signals) > 1e-8


@pytest.mark.parametrize("name", SYSTEMS)
def test_yaml_ssp_yaml_round_trip(fmus, tmp_path, name):
    code, out, err = run_cli("export", REPO / "systems" / ("%s.yaml" % name), "--format", "ssp",
                             "--out", tmp_path / "s.ssp")
    assert code == 0, err
    with zipfile.ZipFile(tmp_path / "s.ssp") as z:
        assert "SystemStructure.ssd" in z.namelist() and any(n.startswith("resources/") for n in z.namelist())
    code, out, err = run_cli("import", tmp_path / "s.ssp", "--out", tmp_path / "back" / "system.yaml")
    assert code == 0, err
    for label, path in (("original", REPO / "systems" / ("%s.yaml" % name)), ("back", tmp_path / "back" / "system.yaml")):
        run_system(load_system(path, stop_time=STOP), tmp_path / label, warn=lambda m: None)
    assert (tmp_path / "back" / "results.csv").read_bytes() == (tmp_path / "original" / "results.csv").read_bytes()


def test_osp_import(fmus, tmp_path):
    system = load_system(REPO / "systems" / "paper_1dof.yaml")
    export_osp(system, tmp_path / "osp")
    out = import_system(tmp_path / "osp", tmp_path / "imported.yaml")
    back = load_system(out)
    assert back.algorithm == "jacobi" and back.step_size == 1e-3
    assert [(c.source, c.target) for c in back.connections] == [(c.source, c.target) for c in system.connections]
    assert back.components["generator"].start == {"R_load": 1.317}


def _ssp_with(tmp_path, edit, name="bad.ssp"):
    """The exported paper_1dof SSP with its SystemStructure.ssd edited (text -> text) or its files filtered."""
    system = load_system(REPO / "systems" / "paper_1dof.yaml")
    good = export_ssp(system, tmp_path / "good.ssp")
    bad = tmp_path / name
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(bad, "w") as dst:
        for item in src.namelist():
            data = src.read(item)
            if item == "SystemStructure.ssd":
                data = edit(data.decode()).encode()
            elif edit("__keep__ " + item) is None:
                continue
            dst.writestr(item, data)
    return bad


def _keep_all_but(fmu):
    def edit(text):
        if text.startswith("__keep__ "):
            return None if text.endswith(fmu) else text
        return text
    return edit


BAD_SSP = [
    ("malformed", lambda t: t.replace("</ssd:System>", "") if not t.startswith("__keep__") else t, "malformed XML"),
    ("an encoding Python does not know", lambda t: t.replace("encoding='UTF-8'", "encoding='TF-8'", 1),
     "malformed XML: unknown encoding: TF-8"),   # found by test_fuzz (a LookupError, not a one-line refusal)
    ("missing fmu", _keep_all_but("Buoy1DoF.fmu"), "its FMU 'resources/Buoy1DoF.fmu' is not in the archive"),
    ("unknown variable", lambda t: t.replace('endConnector="F_wave"', 'endConnector="F_wav"'), "unknown variable 'F_wav'"),
    ("unknown component", lambda t: t.replace('endElement="generator"', 'endElement="gen"', 1),
     "refers to unknown element 'gen'"),
    ("missing parameter file", lambda t: t.replace("<ssd:ParameterBinding>", '<ssd:ParameterBinding source="p.ssv">', 1),
     "its parameter file 'p.ssv' is not in the archive"),
    ("an attribute SSP does not allow", lambda t: t.replace('<ssd:Connector name="z"', '<ssd:Connector type="Real" name="z"', 1),
     "not valid SSP 1.0: Element 'Connector', attribute 'type': The attribute 'type' is not allowed"),
    ("an unsupported transformation", lambda t: t.replace(
        'endConnector="z" />', 'endConnector="z"><ssc:BooleanMappingTransformation><ssc:MapEntry source="true" '
        'target="false"/></ssc:BooleanMappingTransformation></ssd:Connection>', 1).replace(
        'endConnector="z"></ssd:Connection>', 'endConnector="z"/>'), "BooleanMappingTransformation is not supported"),
    ("step size not a number", lambda t: t.replace('step_size="0.001"', 'step_size="1ms"'), "step_size '1ms' is not a number"),
]


@pytest.mark.parametrize("name, edit, message", BAD_SSP, ids=[b[0] for b in BAD_SSP])
def test_bad_ssp_is_refused(fmus, tmp_path, name, edit, message):
    bad = _ssp_with(tmp_path, edit)
    code, out, err = run_cli("import", bad, "--out", tmp_path / "x.yaml")
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and str(bad) in lines[0] and message in lines[0], lines
    assert not (tmp_path / "x.yaml").exists()


def test_not_a_zip(tmp_path):
    bad = tmp_path / "x.ssp"
    bad.write_text("hello")
    code, _, err = run_cli("import", bad, "--out", tmp_path / "x.yaml")
    assert code == 2 and "not a zip archive" in err


@pytest.mark.parametrize("old, new, message", [
    ('<Real value="1.317" />', '<Real value="abc" />', "<InitialValue variable=\"R_load\">: value 'abc' is not a number"),
    ("<BaseStepSize>0.001</BaseStepSize>", "<BaseStepSize>1ms</BaseStepSize>",
     "<BaseStepSize>: BaseStepSize (seconds) '1ms' is not a number"),
])
def test_osp_numbers_that_are_not_numbers(fmus, tmp_path, old, new, message):
    xml = export_osp(load_system(REPO / "systems" / "paper_1dof.yaml"), tmp_path / "osp")
    assert old in xml.read_text()
    xml.write_text(xml.read_text().replace(old, new))
    code, _, err = run_cli("import", tmp_path / "osp", "--out", tmp_path / "x.yaml")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and str(xml) in lines[0] and message in lines[0], lines


def test_bad_osp_is_refused(fmus, tmp_path):
    system = load_system(REPO / "systems" / "paper_1dof.yaml")
    xml = export_osp(system, tmp_path / "osp")
    (tmp_path / "osp" / "Buoy1DoF.fmu").unlink()
    code, _, err = run_cli("import", tmp_path / "osp", "--out", tmp_path / "x.yaml")
    assert code == 2 and "Buoy1DoF.fmu is missing" in err and str(xml) in err
    export_osp(system, tmp_path / "osp")
    xml.write_text(xml.read_text().replace('name="F_wave"', 'name="F_wav"'))
    code, _, err = run_cli("import", tmp_path / "osp", "--out", tmp_path / "x.yaml")
    assert code == 2 and "unknown variable 'F_wav'" in err


def test_a_connection_written_from_an_input_to_an_output_is_taken_by_causality(fmus, tmp_path):
    """As pyssp_standard writes them (and OMSimulator's acvs_compositeModel has them): the connection
    buoy.z -> generator.z written generator.z -> buoy.z. The import turns it round with a warning (said on the
    command line and in the file) and the system runs as the original."""
    import re

    def reverse(text):
        if text.startswith("__keep__ "):
            return text
        pattern = r'<ssd:Connection startElement="buoy" startConnector="z" endElement="generator" endConnector="z"'
        assert re.search(pattern, text), text[:2000]
        return re.sub(pattern, '<ssd:Connection startElement="generator" startConnector="z" endElement="buoy" '
                      'endConnector="z"', text)
    ssp = _ssp_with(tmp_path, reverse, "reversed.ssp")
    code, out, err = run_cli("import", ssp, "--out", tmp_path / "back.yaml")
    assert code == 0, err
    assert "warning:" in err and "runs from an input to an output: taken as buoy.z -> generator.z" in err
    text = (tmp_path / "back.yaml").read_text()
    assert "# warning:" in text.splitlines()[1]
    for label, path in (("original", REPO / "systems" / "paper_1dof.yaml"), ("back", tmp_path / "back.yaml")):
        run_system(load_system(path, stop_time=STOP), tmp_path / label, warn=lambda m: None)
    assert (tmp_path / "back" / "results.csv").read_bytes() == (tmp_path / "original" / "results.csv").read_bytes()
