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


@pytest.mark.parametrize("blob, reason", [
    (b"\x00garbage", "not a JSON state"),
    (b'{"format": "wec-fmu-state/2", "model": "SineWave", "variables": {}, "internal": {}}', "of FMU 'SineWave'"),
    (b'{"format": "other"}', "unknown format"),
])
def test_foreign_or_corrupt_state_is_refused(fmus, blob, reason):
    messages = []
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, defaultCallbacks

    def log(env, instance, status, category, message):
        messages.append(message.decode())
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    callbacks.allocateMemory, callbacks.freeMemory = defaultCallbacks.allocateMemory, defaultCallbacks.freeMemory
    path = fmus / "Buoy1DoF.fmu"
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier="Buoy1DoF", instanceName="b")
    fmu.instantiate(callbacks=callbacks, loggingOn=True)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.setReal([vr["z0"]], [0.5])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        for i in range(10):
            fmu.doStep(i * 0.01, 0.01)
        before = fmu.getReal([vr["z"], vr["v"]])
        fmu.setFMUstate(fmu.deSerializeFMUstate(blob))
        assert fmu.getReal([vr["z"], vr["v"]]) == before
        assert any("FMU state refused" in m and reason in m for m in messages), messages
        fmu.doStep(0.1, 0.01)   # still alive and stepping
        assert fmu.getReal([vr["z"]])[0] == pytest.approx(0.5 * np.cos(np.sqrt(40.0) * 0.11), abs=1e-9)
    finally:
        fmu.terminate()
        fmu.freeInstance()
