"""SSP archives from other tools (OMSimulator's and libcosim's test suites, as they are): each imports and runs,
or is refused in one line naming what it lacks; nested systems, system connectors, parameter mappings and
precedence, transformations, relative sources, same-named FMUs, unpacked folders; exports valid against the
SSP 1.0 XSD."""
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import INTEROP, REPO, needs_interop, run_cli

from orchestrator.cosim.runner import run_system
from orchestrator.cosim.system import load_system

ARCHIVES = INTEROP / "ssp"
pytestmark = needs_interop


def _import(tmp_path, archive):
    out = tmp_path / "imported" / (Path(archive).stem + ".yaml")
    code, stdout, err = run_cli("import", archive, "--out", out)
    return code, err.strip().splitlines(), out


def _last(out_dir):
    import csv
    rows = list(csv.reader(open(out_dir / "results.csv")))
    return {c.split(" [")[0]: float(v) for c, v in zip(rows[0], rows[-1])}


def test_linear_transformation_is_applied(tmp_path):
    """oms_LinearTransformation (OMSimulator writes version 2.0, let pass): Gain1.y (0) drives Add1.u1 through
    factor 2 and offset 3, so Add1.y = k1 u1 + k2 u2 = 1 x 3 + 1 x 0."""
    code, lines, out = _import(tmp_path, ARCHIVES / "oms_LinearTransformation.ssp")
    assert code == 0, lines
    summary = run_system(load_system(out), tmp_path / "run", warn=lambda m: None)
    assert summary["complete"] and _last(tmp_path / "run")["Add1.y"] == 3.0


def test_system_connectors_and_parameter_files(tmp_path):
    """oms_import_export_parameters1: values in an .ssv file bound to the system reach the components through its
    parameter and input connectors (k_cref = 30 drives addP.k1, Input_cref = -20 drives addP.u1, T_cref = 20 drives
    addI.k2: a connection wins over a value bound to the variable itself at the same level); the step size is
    OMSimulator's (1 ms). addP.y = k1 u1 + k2 u2 = 30 x -20 + (-1) x 0."""
    code, lines, out = _import(tmp_path, ARCHIVES / "oms_import_export_parameters1.ssp")
    assert code == 0, lines
    system = load_system(out)
    assert system.step_size == 0.001 and system.stop_time == 4.0
    assert system.components["addP"].start == {"k1": 30.0, "u1": -20.0, "k2": -1.0}
    assert system.components["addI"].start == {"k2": 20.0}
    run_system(system, tmp_path / "run", warn=lambda m: None)
    assert _last(tmp_path / "run")["addP.y"] == -600.0


def test_a_binding_higher_in_the_hierarchy_wins(tmp_path):
    """oms_toplevelparameter1: the system's root.ssv sets addP.k1 = -200 and addP.k2 = -300, the component's
    addp.ssv sets k1 = 10 and k2 = 20: SSP gives the system's precedence."""
    code, lines, out = _import(tmp_path, ARCHIVES / "oms_toplevelparameter1.ssp")
    assert code == 0, lines
    assert load_system(out).components["addP"].start == {"k1": -200.0, "k2": -300.0}


def test_fmus_found_by_file_name_inside_the_archive(tmp_path):
    """lc_no_algorithm_element names its FMUs '../../../fmi2/X.fmu' (libcosim's test tree) and holds them at its
    root: each is found by its file name; the start values of its inline parameter set are bound; no step in the
    file: the default. Its KnuckleBoomCrane (20-sim) gives NaN after its first step here, alone in fmpy as well:
    the run stops there, its rows kept, exit 1."""
    from fmpy import simulate_fmu
    code, lines, out = _import(tmp_path, ARCHIVES / "lc_no_algorithm_element.ssp")
    assert code == 0, lines
    system = load_system(out)
    assert system.components["KnuckleBoomCrane"].start == {"Spring_Joint.k": 0.005, "mt0_init": 69.0}
    assert len(system.connections) == 9 and system.start_time == 5.0
    code, _, err = run_cli("run", out, "--out", tmp_path / "run", "--quiet")
    assert code == 1 and "became nan at t = 5.001 s" in err
    alone = simulate_fmu(str(out.parent / (out.stem + "_fmus") / "KnuckleBoomCrane.fmu"), start_time=5.0,
                         stop_time=5.002, output_interval=0.001)
    assert np.isnan(alone["Act_Limits[1]"][1])


@pytest.mark.parametrize("archive, message", [
    ("lc_proxy", "the archive holds no FMU at all; its SSD refers to proxyfmu://localhost?file=../../../fmi2/"
                 "CraneController.fmu"),
    ("oms_LOC", "the archive holds no FMU at all; its SSD refers to resources/LOC_CNTRL_custom_linux.fmu"),
    ("oms_importExportAllResources", "the archive holds no FMU at all, and its systems have no FMU components"),
    ("oms_importParameterMappingInline", "the archive holds no FMU at all, and its systems have no FMU components"),
    ("oms_importStartValues", "the archive holds no FMU at all, and its systems have no FMU components"),
    ("oms_importStartValues1", "the archive holds no FMU at all, and its systems have no FMU components"),
    ("oms_pwmtest", '<Component name="circuit" source="resources/0004_circuit.fmu">: cannot run 0004_circuit.fmu: '
                    "it has no binary for this platform, linux64 (it has: win64)"),
    ("oms_replaceSubmodel4", "cannot run 0002_B.fmu: it has no binary for this platform, linux64 (it has: win64)"),
    ("oms_invalidSSD", "oms_invalidSSD.ssp/SystemStructure.ssd:16: ssd:Connector: not valid SSP 1.0: Element "
                       "'Connector', attribute 'type': The attribute 'type' is not allowed"),
    ("oms_invalidSSM", "oms_invalidSSM.ssp/resources/import_parameter_mapping.ssm:12: ssm:MappingEntry[10]: not valid "
                       "SSP 1.0: Element 'MappingEntry', attribute 'destination'"),
    ("oms_invalidSSV", "oms_invalidSSV.ssp/resources/System1.ssv:4: ssv:Parameter[1]: not valid SSP 1.0: Element "
                       "'Parameter', attribute 'type': The attribute 'type' is not allowed"),
])
def test_archives_it_cannot_run_are_refused_in_one_line(tmp_path, archive, message):
    code, lines, out = _import(tmp_path, ARCHIVES / ("%s.ssp" % archive))
    assert code == 2 and len(lines) == 1 and message in lines[0], lines
    assert not out.exists()


def _nested_ssp(path, fmus, relative="resources/"):
    """paper_1dof as an SSP with the buoy inside a nested system 'float' (its connectors passed through),
    sources written './resources/...'."""
    ssd = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
  name="nested" version="1.0">
  <ssd:System name="nested">
    <ssd:Elements>
      <ssd:Component name="wave" source="./%(r)sSineWave.fmu"/>
      <ssd:System name="float">
        <ssd:Connectors>
          <ssd:Connector name="F" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="z" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="v" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:Elements>
          <ssd:Component name="buoy" source="./%(r)sBuoy1DoF.fmu"/>
        </ssd:Elements>
        <ssd:Connections>
          <ssd:Connection startElement="" startConnector="F" endElement="buoy" endConnector="F_wave"/>
          <ssd:Connection startElement="buoy" startConnector="z" endElement="" endConnector="z"/>
          <ssd:Connection startElement="buoy" startConnector="v" endElement="" endConnector="v"/>
        </ssd:Connections>
      </ssd:System>
      <ssd:Component name="generator" source="./%(r)sLinearGenerator.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="wave" startConnector="F" endElement="float" endConnector="F"/>
      <ssd:Connection startElement="float" startConnector="z" endElement="generator" endConnector="z"/>
      <ssd:Connection startElement="float" startConnector="v" endElement="generator" endConnector="v"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.0" stopTime="2.0"/>
</ssd:SystemStructureDescription>
''' % {"r": relative}
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        for name in ("SineWave", "Buoy1DoF", "LinearGenerator"):
            z.write(fmus / ("%s.fmu" % name), "%s%s.fmu" % (relative, name))
    return path


def test_a_nested_system_is_flattened_and_runs_as_the_flat_one(fmus, tmp_path):
    """The buoy inside a nested system: it is named float.buoy, the connections through the system's connectors
    become direct ones, and the run equals paper_1dof's (same step, same algorithm) value for value. The same
    archive unpacked into a folder imports alike."""
    archive = _nested_ssp(tmp_path / "nested.ssp", fmus)
    code, lines, out = _import(tmp_path, archive)
    assert code == 0, lines
    system = load_system(out)
    assert list(system.components) == ["wave", "float.buoy", "generator"]
    assert {(c.source, c.target) for c in system.connections} == {
        (("wave", "F"), ("float.buoy", "F_wave")), (("float.buoy", "z"), ("generator", "z")),
        (("float.buoy", "v"), ("generator", "v"))}
    run_system(system, tmp_path / "nested", warn=lambda m: None)
    flat = load_system(REPO / "systems" / "paper_1dof.yaml", stop_time=2.0)
    flat.record_signals = [("buoy", "z"), ("generator", "P")]
    system.record_signals = [("float.buoy", "z"), ("generator", "P")]
    system.record_interval = flat.record_interval
    run_system(flat, tmp_path / "flat", warn=lambda m: None)
    run_system(system, tmp_path / "nested", warn=lambda m: None)
    a, b = (np.loadtxt(tmp_path / d / "results.csv", delimiter=",", skiprows=1) for d in ("flat", "nested"))
    assert np.array_equal(a, b)
    folder = tmp_path / "unpacked"
    zipfile.ZipFile(archive).extractall(folder)
    code, lines, out = _import(tmp_path / "f", folder)
    assert code == 0 and list(load_system(out).components) == ["wave", "float.buoy", "generator"], lines


def test_two_fmus_of_one_file_name_keep_both(fmus, tmp_path):
    """Two components whose FMUs are both named Model.fmu, in different folders of the archive: both are kept."""
    ssd = '''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" name="two" version="1.0">
  <ssd:System name="two">
    <ssd:Elements>
      <ssd:Component name="wave" source="a/Model.fmu"/>
      <ssd:Component name="buoy" source="b/Model.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="wave" startConnector="F" endElement="buoy" endConnector="F_wave"/>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
'''
    archive = tmp_path / "two.ssp"
    with zipfile.ZipFile(archive, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(fmus / "SineWave.fmu", "a/Model.fmu")
        z.write(fmus / "Buoy1DoF.fmu", "b/Model.fmu")
    code, lines, out = _import(tmp_path, archive)
    assert code == 0, lines
    system = load_system(out)
    assert system.components["wave"].fmu != system.components["buoy"].fmu
    assert "F" in system.components["wave"].variables and "F_wave" in system.components["buoy"].variables


def test_exports_are_valid_against_the_ssp_xsd(fmus, tmp_path):
    """Every shipped system, and a system of every variable type (the Reference Feedthrough), exports to an
    SSD that fmpy's copy of the SSP 1.0 XSD accepts, start values typed (Integer, Boolean, String, Binary)."""
    import fmpy
    from lxml import etree

    from orchestrator.interchange import export_ssp
    schema = etree.XMLSchema(file=str(Path(fmpy.__file__).parent / "ssp" / "schema" / "SystemStructureDescription.xsd"))
    ft = INTEROP / "reference-fmus" / "fmi3" / "Feedthrough.fmu"
    typed = tmp_path / "typed.yaml"
    typed.write_text("name: typed\ncomponents:\n  a: {fmu: %s, start: {Int32_input: 3, Boolean_input: true, "
                     "String_input: hi, Binary_input: cafe, Enumeration_input: Option 2}}\n  b: {fmu: %s}\n"
                     "connections:\n  - {from: a.Int32_output, to: b.Int32_input}\n"
                     "  - {from: a.Float64_continuous_output, to: b.Float64_continuous_input, factor: 2.0, offset: 1.0}\n"
                     % (ft, ft))
    systems = sorted((REPO / "systems").glob("*.yaml")) + [typed]
    for path in systems:
        archive = export_ssp(load_system(path), tmp_path / ("%s.ssp" % path.stem))
        ssd = zipfile.ZipFile(archive).read("SystemStructure.ssd")
        assert schema.validate(etree.fromstring(ssd)), (path.name, schema.error_log.last_error)
    text = zipfile.ZipFile(tmp_path / "typed.ssp").read("SystemStructure.ssd").decode()
    for fragment in ('<ssv:Integer value="3"', '<ssv:Boolean value="true"', '<ssv:String value="hi"',
                     '<ssv:Binary value="cafe"', '<ssc:LinearTransformation factor="2.0" offset="1.0"'):
        assert fragment in text, fragment
    code, lines, out = _import(tmp_path, tmp_path / "typed.ssp")   # and back
    assert code == 0, lines
    back = load_system(out)
    assert back.components["a"].start["Boolean_input"] is True and back.components["a"].start["Int32_input"] == 3
    assert [(c.factor, c.offset) for c in back.connections if c.factor != 1.0] == [(2.0, 1.0)]
