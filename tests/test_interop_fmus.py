"""Other people's FMUs in the orchestrator: the Modelica Association's Reference FMUs (FMI 2.0 and 3.0) against
fmpy, every variable type relayed, the FMI status contract, a model-exchange-only FMU, FMUs it cannot run."""
import csv
import math
import os
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import INTEROP, REPO, needs_interop, run_cli
from fmpy import read_model_description, simulate_fmu

from orchestrator.cosim.runner import run_system
from orchestrator.cosim.system import load_system

REFERENCE = INTEROP / "reference-fmus"
SSP = INTEROP / "ssp"
pytestmark = needs_interop
CO_SIMULATION = sorted(p for p in REFERENCE.glob("fmi*/*.fmu") if read_model_description(str(p)).coSimulation)


def _system(tmp_path, text, name="system.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _results(path):
    rows = list(csv.reader(open(path)))
    names = [c.split(" [")[0] for c in rows[0]]
    return {n: [row[i] for row in rows[1:]] for i, n in enumerate(names)}


@pytest.mark.parametrize("fmu", CO_SIMULATION, ids=["%s-%s" % (p.parent.name, p.stem) for p in CO_SIMULATION])
def test_reference_fmu_alone_equals_fmpy(tmp_path, fmu):
    """Each co-simulation Reference FMU run alone at its default step equals `fmpy simulate` at the same step:
    every output fmpy records (array elements too), at every step, exactly."""
    md = read_model_description(str(fmu))
    experiment = md.defaultExperiment
    h = float(experiment.stepSize) if experiment and experiment.stepSize else 0.01
    stop = float(experiment.stopTime) if experiment and experiment.stopTime else 3.0
    path = _system(tmp_path, "name: alone\ncomponents:\n  m: {fmu: %s}\nexperiment: {stop_time: %r, step_size: %r}\n"
                   % (fmu, stop, h))
    run_system(load_system(path), tmp_path / "out", warn=lambda m: None)
    ours = _results(tmp_path / "out" / "results.csv")
    reference = simulate_fmu(str(fmu), stop_time=stop, step_size=h, output_interval=h)
    assert np.array_equal(np.array(ours["time"], float), reference["time"])
    compared = 0
    for name in reference.dtype.names[1:]:
        column = reference[name]
        columns = {name: column} if column.ndim == 1 else {
            "%s[%d]" % (name, k + 1): column.reshape(len(column), -1)[:, k] for k in range(column[0].size)}
        for key, values in columns.items():
            if values.dtype.kind in "fiub":
                assert np.array_equal(np.array(ours["m." + key], float), values.astype(float)), key
                compared += 1
    assert compared >= 1


FEEDTHROUGH_START = {
    "fmi3": {"Float32_continuous_input": 1.5, "Float64_continuous_input": 2.5, "Int8_input": -3, "UInt8_input": 200,
             "Int16_input": -300, "UInt16_input": 60000, "Int32_input": -70000, "UInt32_input": 4000000000,
             "Int64_input": -5000000000, "UInt64_input": 10000000000, "Boolean_input": True,
             "String_input": "hello, world", "Binary_input": "cafe", "Enumeration_input": "Option 2"},
    "fmi2": {"Float64_continuous_input": 2.5, "Int32_input": -70000, "Boolean_input": True, "String_input": "a, b",
             "Enumeration_input": "Option 2"},
}


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_feedthrough_relays_every_type(tmp_path, version):
    """Two Feedthrough instances, every output of the first wired to the input of its type of the second: both
    give the same value of every type at every step (the first's inputs are start values: Booleans from
    `true`, the enumeration by its item name, Binary as hexadecimal)."""
    import yaml
    fmu = REFERENCE / version / "Feedthrough.fmu"
    start = FEEDTHROUGH_START[version]
    connections = [{"from": "a.%s" % n.replace("_input", "_output"), "to": "b.%s" % n} for n in start]
    path = _system(tmp_path, yaml.safe_dump({"name": "relay", "components": {
        "a": {"fmu": str(fmu), "start": start}, "b": {"fmu": str(fmu)}}, "connections": connections,
        "experiment": {"stop_time": 0.05, "step_size": 0.01}}))
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert code == 0, err
    d = _results(tmp_path / "out" / "results.csv")
    for name in start:
        output = name.replace("_input", "_output")
        assert d["a." + output] == d["b." + output], output
    first = {n: d["a." + n.replace("_input", "_output")][0] for n in start}
    assert first["Boolean_input"] == "1" and first["Enumeration_input"] == "2"
    assert first["String_input"] == start["String_input"] and float(first["Float64_continuous_input"]) == 2.5
    if version == "fmi3":
        assert first["Binary_input"] == "cafe" and int(first["UInt64_input"]) == 10 ** 10


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_stair_stops_at_9_s_with_exit_0(tmp_path, version):
    """Stair asks to stop at t = 9 s (FMI 2.0: fmi2Discard after completing the step; FMI 3.0:
    terminateSimulation): the run ends there cleanly and the summary says who asked and when."""
    import json
    path = _system(tmp_path, "name: stair\ncomponents:\n  m: {fmu: %s}\nexperiment: {stop_time: 12.0, step_size: 0.2}\n"
                   % (REFERENCE / version / "Stair.fmu"))
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert code == 0, err
    d = _results(tmp_path / "out" / "results.csv")
    assert float(d["time"][-1]) == pytest.approx(9.0) and d["m.counter"][-1] == "10"
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["complete"] and summary["stopped_by"]["component"] == "m"
    assert summary["stopped_by"]["at_s"] == pytest.approx(9.0) and "stopped by m at t = 9 s" in out
    assert ("terminateSimulation" if version == "fmi3" else "fmi2Discard") in summary["stopped_by"]["reason"]


def _bouncing_ball(t, h0=1.0, g=9.81, e=0.7, v_min=0.1):
    """The exact height of the Reference FMUs' BouncingBall: free fall, bounces that keep e of the speed, at
    rest once the speed after a bounce would be below v_min."""
    t0, v0, h = 0.0, 0.0, h0
    while True:
        # next contact: h + v0 s - g s^2 / 2 = 0
        s = (v0 + math.sqrt(v0 * v0 + 2 * g * h)) / g
        if t < t0 + s:
            return h + v0 * (t - t0) - 0.5 * g * (t - t0) ** 2
        speed = e * (g * s - v0)
        t0, v0, h = t0 + s, speed, 0.0
        if speed < v_min:
            return 0.0


def test_model_exchange_only_bouncing_ball(tmp_path):
    """BouncingBall with model exchange only, wrapped by the master (CVODE, relative tolerance 1e-8, the bounces
    located as state events): its height equals the exact solution within 2e-5 m while it bounces; its
    co-simulation twin (the FMU's own fixed-step solver, which drifts: its third bounce is a step late) bounces in
    the same communication steps for the first two bounces and follows within 2.5 cm (that solver's error)."""
    path = _system(tmp_path, "name: bb\ncomponents:\n  me: {fmu: %s}\n  cs: {fmu: %s}\n"
                   "experiment: {stop_time: 3.0, step_size: 0.01}\n"
                   % (REFERENCE / "fmi2" / "BouncingBall_ME_only.fmu", REFERENCE / "fmi2" / "BouncingBall.fmu"))
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert code == 0 and "offers model exchange only: the master wraps it" in err, err
    d = {k: np.array(v, float) for k, v in _results(tmp_path / "out" / "results.csv").items()}
    t = d["time"]
    bouncing = t < 2.3
    exact = np.array([_bouncing_ball(x) for x in t[bouncing]])
    assert np.max(np.abs(d["me.h"][bouncing] - exact)) < 2e-5   # measured 8e-6 after 7 bounces
    bounces = {name: [t[i + 1] for i in range(len(t) - 1) if d[name][i] < 0 < d[name][i + 1]] for name in ("me.v", "cs.v")}
    assert bounces["me.v"][:2] == bounces["cs.v"][:2] and len(bounces["me.v"]) >= 6
    assert np.max(np.abs(d["me.h"] - d["cs.h"])) < 0.025


def _extract(archive, member, tmp_path):
    with zipfile.ZipFile(archive) as z:
        target = tmp_path / Path(member).name
        target.write_bytes(z.read(member))
    return target


@pytest.mark.parametrize("fmu, message", [
    ("Clocks", "it offers scheduled execution only; the master runs co-simulation FMUs and FMI 2.0 model exchange"),
    ("win64 only", "it has no binary for this platform, linux64 (it has: win64)"),
    ("source only", "it has no binaries at all (a source-code FMU"),
])
def test_fmus_it_cannot_run_are_refused_by_validate(tmp_path, fmu, message):
    path = {"Clocks": REFERENCE / "fmi3" / "Clocks.fmu",
            "win64 only": _extract(SSP / "oms_pwmtest.ssp", "resources/0004_circuit.fmu", tmp_path),
            "source only": _extract(SSP / "oms_replaceSubmodel4.ssp", "resources/0001_A.fmu", tmp_path)}[fmu]
    system = _system(tmp_path, "name: x\ncomponents:\n  m: {fmu: %s}\n" % path)
    code, out, err = run_cli("validate", system)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and message in lines[0] and "%s:3: components.m.fmu" % system in lines[0], err


def test_no_unpacked_fmu_is_left_behind(tmp_path):
    """A run that completes, one that stops at an FMU's request and one that fails at initialization leave no
    unpacked FMU in the temporary folder."""
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    env = dict(os.environ, TMPDIR=str(scratch))
    import subprocess
    import sys
    good = _system(tmp_path, "name: a\ncomponents:\n  m: {fmu: %s}\nexperiment: {stop_time: 12.0, step_size: 0.2}\n"
                   % (REFERENCE / "fmi3" / "Stair.fmu"), "a.yaml")
    bad = _system(tmp_path, "name: b\ncomponents:\n  gen: {fmu: %s, start: {R_load: -1.0}}\n"
                  % (REPO / "fmus" / "LinearGenerator.fmu"), "b.yaml")
    codes = []
    for system in (good, bad):
        p = subprocess.run([sys.executable, "-m", "orchestrator.cli", "run", str(system), "--out",
                            str(tmp_path / system.stem), "--quiet"], cwd=REPO, env=env, capture_output=True, text=True)
        codes.append(p.returncode)
    assert codes == [0, 2] and list(scratch.iterdir()) == []


BAD_CONNECTIONS = [
    ("Real into Boolean", "a.Float64_continuous_output", "b.Boolean_input", "",
     "a.Float64_continuous_output is Float64, b.Boolean_input is Boolean: an output of that type cannot drive"),
    ("String into Int32", "a.String_output", "b.Int32_input", "", "a.String_output is String, b.Int32_input is Int32"),
    ("factor on an integer", "a.Int32_output", "b.Int32_input", ", factor: 2",
     "factor and offset apply to a Real input; b.Int32_input is Int32"),
]


@pytest.mark.parametrize("name, source, target, extra, message", BAD_CONNECTIONS, ids=[c[0] for c in BAD_CONNECTIONS])
def test_incompatible_connections_are_refused(tmp_path, name, source, target, extra, message):
    fmu = REFERENCE / "fmi3" / "Feedthrough.fmu"
    path = _system(tmp_path, "name: x\ncomponents:\n  a: {fmu: %s}\n  b: {fmu: %s}\nconnections:\n"
                   "  - {from: %s, to: %s%s}\n" % (fmu, fmu, source, target, extra))
    code, _, err = run_cli("validate", path)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and message in lines[0], err


@pytest.mark.parametrize("setting, message", [
    ("a.Boolean_input=maybe", "expected true or false (Boolean), got 'maybe'"),
    ("a.Int8_input=300", "300 is outside the range of Int8 [-128, 127]"),
    ("a.Enumeration_input=Option 9", "expected a whole number (Enumeration) or an item: Option 1, Option 2"),
    ("a.Float32_continuous_input=abc", "expected a number (Float32) in decimal digits, got 'abc'"),
])
def test_a_start_value_of_the_wrong_type_names_the_expected_one(tmp_path, setting, message):
    path = _system(tmp_path, "name: x\ncomponents:\n  a: {fmu: %s}\n" % (REFERENCE / "fmi3" / "Feedthrough.fmu"))
    code, _, err = run_cli("validate", path, "--set", setting)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and message in lines[0], err


def test_units_are_a_check_not_a_wall(tmp_path, fmus):
    """A unitless output may drive an input in N (a warning, silenced by unit_check: false); m into N is refused
    unless the connection converts (factor, offset), which the master applies: the buoy then feels 2 F + 10 N."""
    ft = REFERENCE / "fmi2" / "Feedthrough.fmu"
    base = ("name: u\ncomponents:\n  a: {fmu: %s, start: {Float64_continuous_input: 3.0}}\n  wave: {fmu: %s}\n"
            "  buoy: {fmu: %s}\nconnections:\n" % (ft, fmus / "SineWave.fmu", fmus / "Buoy1DoF.fmu"))
    warned = _system(tmp_path, base + "  - {from: a.Float64_continuous_output, to: buoy.F_pto}\n", "w.yaml")
    code, _, err = run_cli("validate", warned)
    assert code == 0 and "a.Float64_continuous_output (no unit) drives buoy.F_pto (N)" in err, err
    quiet = _system(tmp_path, base + "  - {from: a.Float64_continuous_output, to: buoy.F_pto, unit_check: false}\n",
                    "q.yaml")
    code, _, err = run_cli("validate", quiet)
    assert code == 0 and "warning" not in err, err
    refused = _system(tmp_path, base + "  - {from: wave.eta, to: buoy.F_wave}\n", "r.yaml")
    code, _, err = run_cli("validate", refused)
    assert code == 2 and "units differ: wave.eta is in m, buoy.F_wave is in N" in err and "factor and offset" in err
    converted = _system(tmp_path, base + "  - {from: wave.F, to: buoy.F_wave, factor: 2.0, offset: 10.0}\n"
                        "record: {signals: [wave.F, buoy.z, buoy.a]}\nexperiment: {stop_time: 1.0, step_size: 0.001}\n",
                        "c.yaml")
    code, _, err = run_cli("run", converted, "--out", tmp_path / "c", "--quiet")
    assert code == 0, err
    d = {k: np.array(v, float) for k, v in _results(tmp_path / "c" / "results.csv").items()}
    # buoy.a is the acceleration from the state and the input at the same instant: m a + k z = the force it felt
    felt = 250.0 * d["buoy.a"] + 10000.0 * d["buoy.z"]
    assert np.allclose(felt, 2.0 * d["wave.F"] + 10.0, rtol=1e-9, atol=1e-6)
