"""Saved FMU state: get/set and serialize/deserialize cover all internal state."""
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

CASES = {
    "Buoy1DoF": ({"z0": 0.4, "v0": 0.3}, {"F_wave": 3000.0, "F_pto": 10.0}),
    "Buoy2DoF": ({"z0": 0.4, "omega0": 0.8}, {"F_wave": 3000.0, "tau_wave": 500.0, "F_pto": 0.0}),
    "Buoy3DoF": ({"z0": 0.4, "omega_phi0": 0.5}, {"F_wave": 3000.0, "tau_wave": 500.0, "tau_roll": 50.0,
                                                  "F_pto": 0.0}),
    "LinearGenerator": ({}, {"z": 0.5, "v": 1.1}),
    "SineWave": ({"H": 2.0}, {}),
}


class Runner:
    """One FMU instance driven by fmpy with constant inputs."""

    def __init__(self, path, start, inputs):
        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="s")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        for name, value in {**start, **inputs}.items():
            self.fmu.setReal([self.vr[name]], [value])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = 0.0

    def run(self, steps, h=0.01):
        rows = []
        for _ in range(steps):
            self.fmu.doStep(self.t, h)
            self.t += h
            rows.append(self.fmu.getReal([self.vr[n] for n in self.outputs]))
        return np.array(rows)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


@pytest.mark.parametrize("name", sorted(CASES))
def test_restored_fmu_continues_bit_identically(fmus, name):
    start, inputs = CASES[name]
    a = Runner(fmus / ("%s.fmu" % name), start, inputs)
    try:
        a.run(150)
        state = a.fmu.getFMUstate()
        blob = a.fmu.serializeFMUstate(state)
        t_saved = a.t
        reference = a.run(200)
        # the same instance, rewound
        a.fmu.setFMUstate(state)
        a.t = t_saved
        assert np.array_equal(a.run(200), reference)
        a.fmu.freeFMUstate(state)
    finally:
        a.close()
    # a fresh instance with other start values, restored from the serialized bytes
    b = Runner(fmus / ("%s.fmu" % name), {}, {k: 0.0 for k in inputs})
    try:
        for k, v in inputs.items():
            b.fmu.setReal([b.vr[k]], [v])
        restored = b.fmu.deSerializeFMUstate(blob)
        b.fmu.setFMUstate(restored)
        b.t = t_saved
        assert np.array_equal(b.run(200), reference)
    finally:
        b.close()


@pytest.mark.parametrize("name", sorted(CASES))
def test_state_saved_before_initialization_restores_there(fmus, name):
    """A state taken before initialization, restored into another instance before its initialization,
    gives the same run as the original (the start values travel with it; nothing is initialized twice)."""
    start, inputs = CASES[name]
    md = read_model_description(str(fmus / ("%s.fmu" % name)))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]

    def instance():
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmus / ("%s.fmu" % name))),
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="s")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        return fmu

    def run(fmu):
        for k, value in inputs.items():
            fmu.setReal([vr[k]], [value])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        rows = []
        for i in range(100):
            fmu.doStep(i * 0.01, 0.01)
            rows.append(fmu.getReal([vr[n] for n in outputs]))
        return np.array(rows)
    a, b = instance(), instance()
    try:
        for k, value in start.items():
            a.setReal([vr[k]], [value])
        blob = a.serializeFMUstate(a.getFMUstate())
        reference = run(a)
        b.setFMUstate(b.deSerializeFMUstate(blob))
        assert np.array_equal(run(b), reference)
    finally:
        for fmu in (a, b):
            fmu.terminate()
            fmu.freeInstance()


def _logged_instance(fmus, name="Buoy1DoF"):
    """(fmu, vr, messages) of an instance with logging on, initialized with z0 = 0.5 m."""
    from fmpy.fmi2 import defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
    messages = []

    def log(env, instance, status, category, message):
        messages.append(message.decode())
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    callbacks.allocateMemory, callbacks.freeMemory = defaultCallbacks.allocateMemory, defaultCallbacks.freeMemory
    path = fmus / ("%s.fmu" % name)
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=name, instanceName="b")
    fmu._keep = callbacks
    fmu.instantiate(callbacks=callbacks, loggingOn=True)
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr["z0"]], [0.5])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return fmu, vr, messages


@pytest.mark.parametrize("blob, reason", [
    (b"\x00garbage", "not a JSON state"),
    (b'{"format": "wec-fmu-state/3", "model": "SineWave", "variables": {}, "internal": {}}', "of FMU 'SineWave'"),
    (b'{"format": "other"}', "unknown format"),
])
def test_foreign_or_corrupt_state_is_refused(fmus, blob, reason):
    """Bytes that are not a state this FMU wrote: the guard in front of pythonfmu's binary refuses them at
    fmi2DeSerializeFMUstate with fmi2Error (the instance goes on). Under a header made as the guard makes it (someone
    who knows the format), the FMU's own checks refuse them at fmi2SetFMUstate: pythonfmu 0.7 has no fmi2Error
    there, so the refusal is fmi2Fatal (the instance is released by pythonfmu itself, so it is not freed again),
    with the reason in the log."""
    from fmpy.fmi1 import FMICallException
    from test_checkpoint import GUARD_HEADER, _fnv1a
    fmu, vr, messages = _logged_instance(fmus)
    for i in range(10):
        fmu.doStep(i * 0.01, 0.01)
    with pytest.raises(FMICallException) as refused:
        fmu.deSerializeFMUstate(blob)
    assert refused.value.status == 3 and any("deserializeFMUState" in m and "refused" in m for m in messages)
    magic, token, _, _, time = GUARD_HEADER.unpack_from(fmu.serializeFMUstate(fmu.getFMUstate()))
    headed = GUARD_HEADER.pack(magic, token, len(blob), _fnv1a(blob), time) + blob
    with pytest.raises(FMICallException) as refused:
        fmu.setFMUstate(fmu.deSerializeFMUstate(headed))
    assert refused.value.status == 4    # fmi2Fatal
    assert any("FMU state refused" in m and reason in m for m in messages), messages


@pytest.mark.parametrize("misuse, reason", [
    (lambda fmu, vr: fmu.doStep(0.0, -0.01), "the step must be finite and >= 0"),
    (lambda fmu, vr: fmu.doStep(0.0, float("nan")), "the step must be finite and >= 0"),
    (lambda fmu, vr: (fmu.terminate(), fmu.doStep(0.0, 0.01)), "doStep after terminate"),
])
def test_misuse_of_dostep_is_refused(fmus, misuse, reason):
    """A negative or NaN step, or doStep after fmi2Terminate: not fmi2OK (pythonfmu 0.7 turns the refusal into
    fmi2Discard, its only non-fatal status for doStep), the reason logged; the FMU is not changed by it."""
    from fmpy.fmi1 import FMICallException
    fmu, vr, messages = _logged_instance(fmus)
    try:
        before = fmu.getReal([vr["z"], vr["v"]])
        with pytest.raises(FMICallException) as refused:
            misuse(fmu, vr)
        assert refused.value.status == 2    # fmi2Discard
        assert any(reason in m for m in messages), messages
        assert fmu.getReal([vr["z"], vr["v"]]) == before
    finally:
        fmu.freeInstance()


@pytest.mark.parametrize("name, value", [("z", 1.0), ("z_max", 3.0)])
def test_writes_to_outputs_or_fixed_parameters_after_initialization_are_refused(fmus, name, value):
    from fmpy.fmi1 import FMICallException
    fmu, vr, messages = _logged_instance(fmus)
    with pytest.raises(FMICallException) as refused:
        fmu.setReal([vr[name]], [value])
    assert refused.value.status == 4    # fmi2Fatal: pythonfmu 0.7 has no fmi2Error
    assert any("cannot be set after initialization" in m for m in messages), messages
