"""Bad input: one line naming the file and the place, exit code 2, before any FMU is loaded."""

import numpy as np
import pytest
from conftest import run_cli
from helpers import read_csv

GOOD = """
components:
  wave: {fmu: {fmus}/SineWave.fmu, start: {H: 1.75}}
  buoy: {fmu: {fmus}/Buoy1DoF.fmu}
  generator: {fmu: {fmus}/LinearGenerator.fmu}
connections:
  - {from: wave.F, to: buoy.F_wave}
  - {from: buoy.z, to: generator.z}
experiment: {stop_time: 1.0, step_size: 0.01}
"""


def _error(write_system, text, *extra):
    path = write_system(text)
    code, out, err = run_cli("validate", path, *extra)
    lines = [line for line in err.splitlines() if line.strip()]
    return code, lines, path


CASES = [
    ("yaml syntax", GOOD.replace("stop_time: 1.0,", "stop_time: [1.0,"), 9, "YAML syntax error"),
    ("unknown key", GOOD.replace("step_size:", "step_sise:"), 9, "unknown key 'step_sise' (did you mean 'step_size'?)"),
    ("unknown top key", GOOD + "conections: []\n", 10, "unknown key 'conections' (did you mean 'connections'?)"),
    ("missing fmu", GOOD.replace("Buoy1DoF.fmu", "Buoy9DoF.fmu"), 4, "FMU file"),
    ("unknown component", GOOD.replace("to: buoy.F_wave", "to: bouy.F_wave"), 7, "unknown component 'bouy' (did you mean 'buoy'?)"),
    ("unknown variable", GOOD.replace("to: buoy.F_wave", "to: buoy.F_wav"), 7, "unknown variable 'F_wav' of component 'buoy' (Buoy1DoF.fmu) (did you mean 'F_wave'?)"),
    ("unknown start", GOOD.replace("start: {H: 1.75}", "start: {Hs: 1.75}"), 3, "unknown variable 'Hs'"),
    ("output to output", GOOD.replace("to: generator.z", "to: generator.P"), 8, "is an output, not an input"),
    ("input driven twice", GOOD.replace("experiment:", "  - {from: wave.F, to: buoy.F_wave}\nexperiment:"), 9,
     "already driven by connections[0]"),
    ("units differ", GOOD.replace("from: buoy.z, to: generator.z", "from: buoy.v, to: generator.z"), 8, "units differ: buoy.v is in m/s, generator.z is in m"),
    ("step zero", GOOD.replace("step_size: 0.01", "step_size: 0.0"), 9, "step size 0 s must be > 0"),
    ("step negative", GOOD.replace("step_size: 0.01", "step_size: -0.01"), 9, "must be > 0"),
    ("stop before start", GOOD.replace("stop_time: 1.0", "start_time: 2.0, stop_time: 1.0"), 9, "stop time 1 s must be after the start time 2 s"),
    ("not a number", GOOD.replace("H: 1.75", "H: tall"), 3, "expected a number"),
    ("comma in a component name", GOOD.replace("  buoy: {fmu", "  'bu,oy': {fmu"), 4, "component name 'bu,oy' is not a name"),
    ("component name prefix", GOOD.replace("  buoy: {fmu", "  wave.x: {fmu"), 4,
     "'wave.x' starts with the name of component 'wave' and a dot"),
    ("system name not a name", "name: ../../escaped\n" + GOOD, 1, "system name '../../escaped' is not a name"),
]


@pytest.mark.parametrize("name, text, line, message", CASES, ids=[c[0] for c in CASES])
def test_bad_system_file(write_system, name, text, line, message):
    code, lines, path = _error(write_system, text)
    assert code == 2
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: %s:%d: " % (path, line)), lines[0]
    assert message in lines[0]


def test_dotted_component_names_connect(write_system, tmp_path):
    """Component names may hold dots (a system nested in an SSP keeps its path): signals are split at the
    longest component name they start with."""
    text = GOOD.replace("  buoy: {fmu", "  float.buoy: {fmu").replace("buoy.F_wave", "float.buoy.F_wave")
    text = text.replace("from: buoy.z", "from: float.buoy.z")
    path = write_system(text)
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--quiet", "--set", "float.buoy.m=300")
    assert code == 0, err
    header = (tmp_path / "out" / "results.csv").read_text().splitlines()[0]
    assert "float.buoy.z [m]" in header


def test_validate_takes_every_experiment_option(write_system):
    path = write_system(GOOD)
    code, out, err = run_cli("validate", path, "--input-approximation", "zoh", "--algorithm", "jacobi",
                             "--step-size", "0.02")
    assert code == 0, err
    assert "50 steps of 0.02 s (jacobi, zoh inputs, explicit coupling)" in out


def test_bad_override_on_the_command_line(write_system):
    code, lines, _ = _error(write_system, GOOD, "--set", "buoy.z_mx=3")
    assert code == 2 and len(lines) == 1
    assert "--set" in lines[0] and "unknown variable 'z_mx'" in lines[0] and "did you mean 'z_max'?" in lines[0]


def test_bad_step_on_the_command_line(write_system):
    code, lines, _ = _error(write_system, GOOD, "--step-size", "0")
    assert code == 2 and lines[0].startswith("error: --step-size: ")


def test_no_fmu_is_loaded_before_the_checks(write_system, monkeypatch):
    """The checks read only modelDescription.xml: no FMU is unpacked or instantiated, for a good file or a bad one."""
    import fmpy
    import fmpy.fmi2
    import fmpy.fmi3

    from orchestrator.cosim.system import load_system
    from orchestrator.errors import UserError
    touched = []

    def forbidden(name):
        def call(*args, **kwargs):
            touched.append(name)
            raise AssertionError("%s called while checking a system file" % name)
        return call
    for module, name in ((fmpy, "extract"), (fmpy.fmi2.FMU2Slave, "__init__"), (fmpy.fmi3.FMU3Slave, "__init__")):
        monkeypatch.setattr(module, name, forbidden(name))
    assert load_system(write_system(GOOD)).components["buoy"].variables["z"].causality == "output"
    with pytest.raises(UserError):
        load_system(write_system(GOOD.replace("to: generator.z", "to: generator.P"), "bad.yaml"))
    assert touched == []


def test_parameter_out_of_range_stops_the_run(write_system, tmp_path):
    """Below the FMU's declared min: refused by validate; at an exclusive minimum (which FMI cannot declare; our FMUs
    say it in their org.wec-fmu annotation, ExclusiveMinimum): refused by validate too, in one line."""
    path = write_system(GOOD.replace("buoy: {fmu: {fmus}/Buoy1DoF.fmu}", "buoy: {fmu: {fmus}/Buoy1DoF.fmu, start: {m: -250}}"))
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert code == 2 and len(err.splitlines()) == 1
    assert "components.buoy.start.m: m = -250.0 kg is outside the range Buoy1DoF.fmu declares for it: [0, inf]" in err
    path = write_system(GOOD.replace("buoy: {fmu: {fmus}/Buoy1DoF.fmu}", "buoy: {fmu: {fmus}/Buoy1DoF.fmu, start: {m: 0}}"))
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert code == 2 and len(err.splitlines()) == 1
    assert "components.buoy.start.m: m = 0.0 kg must be above 0 (Buoy1DoF.fmu declares that it may not be 0)" in err


def test_breaking_wave_warns(write_system, tmp_path):
    path = write_system(GOOD.replace("start: {H: 1.75}", "start: {H: 2.5, T: 1.5}"))
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert code == 0
    assert "breaking limit" in err


def _faulty_system(write_system, faulty_fmu, mode):
    return write_system("""
components:
  faulty: {fmu: %s, start: {mode: %g}}
  buoy: {fmu: {fmus}/Buoy1DoF.fmu}
connections:
  - {from: faulty.F, to: buoy.F_wave}
  - {from: buoy.z, to: faulty.u}
experiment: {stop_time: 1.0, step_size: 0.01}
record: {interval: 0.01, signals: [buoy.z, faulty.F]}
""" % (faulty_fmu, mode))


@pytest.mark.parametrize("mode, expect", [(0, "failed in fmi2DoStep (status fatal); FMU log: [fatal] Fatal py exception "
                                              "encountered: [doStep] PyObject_CallMethod RuntimeError('faulty block broke on purpose"),
                                          (1, "faulty.F became nan"),
                                          (2, "failed in fmi2GetReal (status fatal)"),
                                          (3, "failed in fmi2SetReal (status fatal)")],
                         ids=["doStep raises", "NaN output", "getReal raises", "setReal raises"])
def test_failure_mid_run_keeps_the_rows(write_system, faulty_fmu, tmp_path, mode, expect):
    import json
    path = _faulty_system(write_system, faulty_fmu, mode)
    out = tmp_path / "out"
    code, stdout, err = run_cli("run", path, "--out", out, "--quiet")
    assert code == 1
    assert expect in err and "t = 0.5" in err
    data, _ = read_csv(out / "results.csv")
    assert data["time"][-1] == pytest.approx(0.5, abs=0.011) and len(data["time"]) >= 50
    assert np.all(np.isfinite(data["buoy.z"][:-1]))
    assert (out / "results.csv").read_text().splitlines()[-1].startswith("# INCOMPLETE")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["stopped_at_s"] == pytest.approx(0.5, abs=0.011)
    assert expect in summary["error"]
