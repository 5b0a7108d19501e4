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
]


@pytest.mark.parametrize("name, text, line, message", CASES, ids=[c[0] for c in CASES])
def test_bad_system_file(write_system, name, text, line, message):
    code, lines, path = _error(write_system, text)
    assert code == 2
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: %s:%d: " % (path, line)), lines[0]
    assert message in lines[0]


def test_bad_override_on_the_command_line(write_system):
    code, lines, _ = _error(write_system, GOOD, "--set", "buoy.z_mx=3")
    assert code == 2 and len(lines) == 1
    assert "--set" in lines[0] and "unknown variable 'z_mx'" in lines[0] and "did you mean 'z_max'?" in lines[0]


def test_bad_step_on_the_command_line(write_system):
    code, lines, _ = _error(write_system, GOOD, "--step-size", "0")
    assert code == 2 and lines[0].startswith("error: --step-size: ")


def test_no_fmu_is_loaded_before_the_checks(write_system, monkeypatch):
    """The checks use only modelDescription.xml: instantiating is never reached."""
    import orchestrator.cosim.fmi as fmi
    from orchestrator.errors import UserError
    from orchestrator.cosim.system import load_system
    monkeypatch.setattr(fmi, "Instance", None)
    monkeypatch.setattr(fmi, "Instance3", None)
    path = write_system(GOOD.replace("to: generator.z", "to: generator.P"))
    with pytest.raises(UserError):
        load_system(path)


def test_parameter_out_of_range_stops_the_run(write_system, tmp_path):
    path = write_system(GOOD.replace("buoy: {fmu: {fmus}/Buoy1DoF.fmu}", "buoy: {fmu: {fmus}/Buoy1DoF.fmu, start: {m: -250}}"))
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert code == 2
    assert "buoy" in err and "m = -250 kg must be > 0" in err


def test_breaking_wave_warns(write_system, tmp_path):
    path = write_system(GOOD.replace("start: {H: 1.75}", "start: {H: 2.5, T: 1.5}"))
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert code == 0
    assert "breaking limit" in err


FAULTY = '''
from wec_fmi import CheckedSlave, balance_loader_reference

balance_loader_reference(globals(), locals())


class FaultyBlock(CheckedSlave):
    """Test block: outputs 1 N, then fails at t >= fail_at (mode 0: raises, mode 1: NaN)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.parameter("fail_at", 0.5, "s", "time of the failure")
        self.parameter("mode", 0.0, "1", "0 raise, 1 NaN")
        self.output("F", "N", "a force")

    def initialize(self):
        self.F = 1.0

    def do_step(self, t, h):
        if t + h > self.fail_at + 1e-12:
            if self.mode == 0.0:
                raise RuntimeError("faulty block broke on purpose at t = %g s" % t)
            self.F = float("nan")
        return True
'''


@pytest.fixture(scope="module")
def faulty_fmu(tmp_path_factory):
    from pythonfmu import FmuBuilder
    from orchestrator.build import BLOCKS
    d = tmp_path_factory.mktemp("faulty")
    script = d / "faulty_block_for_tests.py"
    script.write_text(FAULTY)
    import sys
    sys.path.insert(0, str(BLOCKS))
    return FmuBuilder.build_FMU(script, dest=d, project_files=[str(BLOCKS / "wec_common.py"), str(BLOCKS / "wec_fmi.py")])


def _faulty_system(write_system, faulty_fmu, mode):
    return write_system("""
components:
  faulty: {fmu: %s, start: {mode: %g}}
  buoy: {fmu: {fmus}/Buoy1DoF.fmu}
connections:
  - {from: faulty.F, to: buoy.F_wave}
experiment: {stop_time: 1.0, step_size: 0.01}
record: {interval: 0.01, signals: [buoy.z, faulty.F]}
""" % (faulty_fmu, mode))


@pytest.mark.parametrize("mode, expect", [(0, "faulty block broke on purpose"), (1, "faulty.F became nan")])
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
