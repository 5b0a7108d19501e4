"""One FMU instance driven call by call through fmpy's raw API (FMI 2.0 or 3.0), as a plain master would:
the tests choose the order of set, get and doStep themselves."""
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

#: a small input signal per unit that keeps every shipped block in its linear range: amplitude of a sine
INPUT_AMPLITUDE = {"m": 0.05, "rad": 0.02, "m/s": 0.1, "rad/s": 0.05, "N": 200.0, "N.m": 100.0}


def input_signal(k, unit, t):
    """Input k's value at t [s]: a sine of its unit's amplitude, its own frequency and phase."""
    import math
    return INPUT_AMPLITUDE.get(unit, 1.0) * math.sin((0.7 + 0.13 * k) * t + k)


class Driver:
    """path: an FMU; start: {name: value} set before initialization."""

    def __init__(self, path, start=None, instance="driver"):
        md = read_model_description(str(path))
        self.md = md
        self.fmi3 = md.fmiVersion.startswith("3")
        self.variables = {v.name: v for v in md.modelVariables}
        self.inputs = [v for v in md.modelVariables if v.causality == "input"]
        self.outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type in ("Real", "Float64")]
        self.unzipped = extract(str(path))
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = cls(guid=md.guid, unzipDirectory=self.unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                       instanceName=instance)
        self.fmu.instantiate()
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        for name, value in (start or {}).items():
            self.set({name: value})
        self.fmu.exitInitializationMode()

    def set(self, values):
        for name, value in values.items():
            v = self.variables[name]
            if v.type in ("Real", "Float64"):
                (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)([v.valueReference], [float(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            elif v.type in ("Integer", "Int32"):
                (self.fmu.setInt32 if self.fmi3 else self.fmu.setInteger)([v.valueReference], [int(value)])
            else:
                self.fmu.setString([v.valueReference], [str(value)])

    def get(self, names=None):
        refs = [self.variables[n].valueReference for n in (names or self.outputs)]
        return list((self.fmu.getFloat64 if self.fmi3 else self.fmu.getReal)(refs))

    def step(self, t, h):
        self.fmu.doStep(t, h)

    def input_values(self, t):
        """{input name: input_signal} at t [s] for every Real input."""
        return {v.name: input_signal(k, v.unit, t) for k, v in enumerate(self.inputs)
                if v.type in ("Real", "Float64")}

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
