"""The same blocks exported as FMI 3.0 (pythonfmu3): valid, and the same results as FMI 2.0."""
import numpy as np
import pytest
from conftest import FMUS, REPO
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from helpers import simulate

from orchestrator.cosim.runner import run_system
from orchestrator.cosim.system import load_system

NAMES = ["SineWave", "Buoy1DoF", "Buoy2DoF", "Buoy3DoF", "LinearGenerator"]


@pytest.mark.parametrize("name", NAMES)
def test_fmi3_fmu_validates(fmus3, name):
    path = fmus3 / ("%s.fmu" % name)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    md2 = read_model_description(str(FMUS / ("%s.fmu" % name)))
    fmi2 = {v.name: (v.causality, v.unit) for v in md2.modelVariables}
    fmi3 = {v.name: (v.causality, v.unit) for v in md.modelVariables if v.causality != "independent"}
    assert fmi3 == fmi2
    assert all(v.description for v in md.modelVariables)


CASES = [("SineWave", {"H": 2.0, "phase": 0.3}, {}),
         ("Buoy1DoF", {"z0": 0.3}, {"F_wave": 2500.0, "F_pto": 100.0}),
         ("Buoy2DoF", {"z0": 0.3, "omega0": 0.5}, {"F_wave": 2000.0, "tau_wave": 100.0, "F_pto": 0.0}),
         ("Buoy3DoF", {"z0": 0.3, "omega_phi0": 0.5}, {"F_wave": 2000.0, "tau_wave": 100.0, "tau_roll": 10.0,
                                                       "F_pto": 0.0}),
         ("LinearGenerator", {}, {"z": 0.5, "v": 1.0})]


@pytest.mark.parametrize("name, start, inputs", CASES, ids=[c[0] for c in CASES])
def test_fmi3_equals_fmi2(fmus3, name, start, inputs):
    a = simulate(FMUS / ("%s.fmu" % name), 3.0, 0.01, start, inputs)
    b = simulate(fmus3 / ("%s.fmu" % name), 3.0, 0.01, start, inputs)
    for n in a.dtype.names:
        assert np.array_equal(a[n], b[n]), n


def _system(path, tmp_path, versions):
    """paper_1dof with each component's FMU from fmus/ (2) or fmus/fmi3/ (3)."""
    text = path.read_text()
    for comp, fmu in (("wave", "SineWave"), ("buoy", "Buoy1DoF"), ("generator", "LinearGenerator")):
        folder = FMUS if versions[comp] == 2 else FMUS / "fmi3"
        text = text.replace("../fmus/%s.fmu" % fmu, str(folder / ("%s.fmu" % fmu)))
    out = tmp_path / ("system_%d%d%d.yaml" % tuple(versions.values()))
    out.write_text(text)
    return out


@pytest.mark.parametrize("versions", [{"wave": 3, "buoy": 3, "generator": 3}, {"wave": 3, "buoy": 2, "generator": 3},
                                      {"wave": 2, "buoy": 3, "generator": 2}])
def test_systems_of_fmi3_or_mixed_fmus(fmus3, tmp_path, versions):
    """The orchestrator runs FMI 3.0 FMUs, alone or mixed with FMI 2.0 ones, to the same result."""
    reference = tmp_path / "ref"
    run_system(load_system(REPO / "systems" / "paper_1dof.yaml", stop_time=5.0), reference)
    out = tmp_path / "mixed"
    run_system(load_system(_system(REPO / "systems" / "paper_1dof.yaml", tmp_path, versions), stop_time=5.0), out)
    assert (out / "results.csv").read_bytes() == (reference / "results.csv").read_bytes()


def test_fmi3_state_round_trip(fmus3):
    from orchestrator.cosim.instances import open_instance
    from orchestrator.cosim.introspect import read_fmu_variables
    from orchestrator.cosim.system import Component
    path = fmus3 / "Buoy2DoF.fmu"
    md, variables = read_fmu_variables(path)
    inst = open_instance(Component("b", path, {}, md, variables), 0.0, 10.0)
    try:
        inst.set_start_values({"z0": 0.4, "omega0": 0.7, "F_wave": 1000.0})
        inst.enter_initialization()
        inst.exit_initialization()
        vrs, vals = inst.real_buffers(["z", "theta", "E_mech"])
        for k in range(50):
            inst.do_step(k * 0.01, 0.01)
        blob = inst.get_state()
        run = []
        for k in range(50, 100):
            inst.do_step(k * 0.01, 0.01)
            inst.get_reals(vrs, vals)
            run.append(list(vals))
        inst.set_state(blob)
        again = []
        for k in range(50, 100):
            inst.do_step(k * 0.01, 0.01)
            inst.get_reals(vrs, vals)
            again.append(list(vals))
        assert again == run
    finally:
        inst.close()


def _refusal_log(path, fmi3, logging_on):
    """(status of exitInitializationMode, messages logged) for Buoy1DoF with m = -1, with logging on or off."""
    from fmpy import extract
    from fmpy.fmi1 import FMICallException
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    messages = []
    if fmi3:
        from fmpy.fmi3 import FMU3Slave
        fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier="Buoy1DoF", instanceName="b")
        fmu.instantiate(loggingOn=logging_on, logMessage=lambda env, status, cat, msg: messages.append(msg.decode()))
        fmu.setFloat64([vr["m"]], [-1.0])
        fmu.enterInitializationMode()
    else:
        from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: messages.append(msg.decode()))
        callbacks.allocateMemory, callbacks.freeMemory = defaultCallbacks.allocateMemory, defaultCallbacks.freeMemory
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier="Buoy1DoF", instanceName="b")
        fmu.instantiate(callbacks=callbacks, loggingOn=logging_on)
        fmu.setupExperiment(startTime=0.0)
        fmu.setReal([vr["m"]], [-1.0])
        fmu.enterInitializationMode()
    try:
        fmu.exitInitializationMode()
        status = 0
    except FMICallException as exc:
        status = exc.status
    return status, messages


@pytest.mark.parametrize("fmi3", [False, True], ids=["FMI 2.0", "FMI 3.0"])
def test_parameter_out_of_range_reason_in_the_log(fmus3, fmi3):
    """What pythonfmu allows: an exception in exitInitializationMode is fmi2Fatal / fmi3Fatal in both (neither
    can return an error status there); pythonfmu3 passes the reason to the logger whatever the logging
    setting, pythonfmu 0.7 only with logging on."""
    path = (fmus3 if fmi3 else FMUS) / "Buoy1DoF.fmu"
    for logging_on in (True, False):
        status, messages = _refusal_log(path, fmi3, logging_on)
        assert status == 4   # fatal
        reason = any("m = -1 kg must be > 0" in m for m in messages)
        assert reason == (logging_on or fmi3), (logging_on, messages)
