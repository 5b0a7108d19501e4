"""FMI side shared by the blocks: variables with units and ranges, and checked parameters.

Bundled into every FMU next to its slave script; standard library and pythonfmu only.
"""
import json
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Initial, Fmi2Status

#: Tag of the FMU states these blocks write (JSON: format, model, variables, internal).
STATE_FORMAT = "wec-fmu-state/1"

# SI base-unit exponents (kg, m, s, A) of every unit the blocks use.
BASE_UNITS = {
    "1": {}, "s": {"s": 1}, "m": {"m": 1}, "m2": {"m": 2}, "kg": {"kg": 1},
    "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1}, "rad/s2": {"rad": 1, "s": -2},
    "m/s": {"m": 1, "s": -1}, "m/s2": {"m": 1, "s": -2},
    "N": {"kg": 1, "m": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2},
    "N/m": {"kg": 1, "s": -2}, "N.s/m": {"kg": 1, "s": -1},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1}, "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "J": {"kg": 1, "m": 2, "s": -2}, "J/m2": {"kg": 1, "s": -2}, "W": {"kg": 1, "m": 2, "s": -3},
    "kg.m2": {"kg": 1, "m": 2}, "kg/m3": {"kg": 1, "m": -3},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1}, "A": {"A": 1},
    "Ohm": {"kg": 1, "m": 2, "s": -3, "A": -2}, "H": {"kg": 1, "m": 2, "s": -2, "A": -2},
    "T": {"kg": 1, "s": -2, "A": -1}, "T/m2": {"kg": 1, "m": -2, "s": -2, "A": -1},
}


def hold_namespace(namespace, count=100000):
    """Spare references to a slave module's namespace, for pythonfmu 0.7's loader.

    At every fmi2Instantiate, pythonfmu 0.7 (PySlaveInstance findClass) releases a
    reference to the slave module's globals that it never took (Py_DECREF of the
    borrowed PyModule_GetDict result). Without spare references the namespace is
    freed after a few instantiations in one process and the host crashes. Each slave
    script keeps the list this returns, allowing `count` instantiations per process.
    """
    return [namespace] * count


class UnitReal(Real):
    """A Real variable that also writes unit, min and max to the model description."""

    def __init__(self, name, unit, minimum=None, maximum=None, **kwargs):
        super().__init__(name, **kwargs)
        if unit not in BASE_UNITS:
            raise ValueError("unit %r of %s is not in wec_fmi.BASE_UNITS" % (unit, name))
        self.unit, self.minimum, self.maximum = unit, minimum, maximum

    def to_xml(self):
        node = super().to_xml()
        real = node.find("Real")
        real.set("unit", self.unit)
        if self.minimum is not None:
            real.set("min", "%.16g" % self.minimum)
        if self.maximum is not None:
            real.set("max", "%.16g" % self.maximum)
        return node


class CheckedSlave(Fmi2Slave):
    """A slave whose variables carry units and whose parameters are range-checked."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._ranges = []   # (name, unit, min, exclusive_min, max)
        self._real_vars = None

    def parameter(self, name, start, unit, description, minimum=None, maximum=None, exclusive_min=False):
        setattr(self, name, float(start))
        self._ranges.append((name, unit, minimum, exclusive_min, maximum))
        self.register_variable(UnitReal(name, unit, minimum, maximum, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.fixed, description=description))

    def input(self, name, unit, description, start=0.0):
        setattr(self, name, float(start))
        self.register_variable(UnitReal(name, unit, causality=Fmi2Causality.input,
                                        variability=Fmi2Variability.continuous, description=description))

    def output(self, name, unit, description, start=0.0):
        setattr(self, name, float(start))
        self.register_variable(UnitReal(name, unit, causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.continuous,
                                        initial=Fmi2Initial.exact, description=description))

    def counter(self, name, description):
        setattr(self, name, 0)
        self.register_variable(Integer(name, causality=Fmi2Causality.output, variability=Fmi2Variability.discrete,
                                       initial=Fmi2Initial.exact, description=description))

    def _real_access(self):
        """{value reference: (getter, setter)} of the Real variables, built on first use."""
        if self._real_vars is None:
            self._real_vars = {vr: (v.getter, v.setter) for vr, v in self.vars.items() if isinstance(v, Real)}
        return self._real_vars

    def get_real(self, vrs):
        """Fast path of Fmi2Slave.get_real (called at every step); same result and errors."""
        access = self._real_access()
        try:
            return [access[vr][0]() for vr in vrs]
        except KeyError:
            return super().get_real(vrs)

    def set_real(self, vrs, values):
        """Fast path of Fmi2Slave.set_real."""
        access = self._real_access()
        try:
            for vr, value in zip(vrs, values):
                access[vr][1](value)
        except (KeyError, TypeError):
            super().set_real(vrs, values)

    def check_parameters(self):
        """Raise ValueError naming every parameter outside its physical range."""
        problems = []
        for name, unit, lo, exclusive, hi in self._ranges:
            value = getattr(self, name)
            if value != value or value in (float("inf"), float("-inf")):
                problems.append("%s = %r %s is not a finite number" % (name, value, unit))
            elif lo is not None and (value < lo or (exclusive and value <= lo)):
                problems.append("%s = %g %s must be %s %g" % (name, value, unit, ">" if exclusive else ">=", lo))
            elif hi is not None and value > hi:
                problems.append("%s = %g %s must be <= %g" % (name, value, unit, hi))
        if problems:
            raise ValueError("%s: parameter out of its physical range: %s"
                             % (self.instance_name, "; ".join(problems)))

    # -- FMU state (fmi2GetFMUstate / fmi2SetFMUstate / serialization) --------------------
    # pythonfmu turns any exception in these into fmi2Fatal and releases the instance, so a
    # state that does not fit is refused by logging an error and leaving the FMU as it is.

    def internal_state(self):
        """What the block keeps beyond its FMI variables, as JSON-able data (blocks override)."""
        return {}

    def restore_internal_state(self, data):
        """Restore internal_state() data (blocks override)."""

    def _get_fmu_state(self):
        return {"format": STATE_FORMAT, "model": self.modelName,
                "variables": {v.name: v.getter() for v in self.vars.values()},
                "internal": self.internal_state()}

    def _state_problem(self, state):
        """Why `state` cannot be restored into this FMU, or None."""
        if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
            reason = state.get("reason") if isinstance(state, dict) and "reason" in state else "unknown format"
            return "not a %s state (%s)" % (STATE_FORMAT, reason)
        if state.get("model") != self.modelName:
            return "the state is of FMU %r, this is %r" % (state.get("model"), self.modelName)
        names = {v.name for v in self.vars.values()}
        variables = state.get("variables")
        if not isinstance(variables, dict) or set(variables) != names:
            return "the state's variables do not match this FMU's"
        if any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in variables.values()):
            return "the state holds a value that is not a number"
        if not isinstance(state.get("internal"), dict):
            return "the state has no internal part"
        return None

    def _set_fmu_state(self, state):
        problem = self._state_problem(state)
        if problem:
            self.log("%s: FMU state refused, the FMU keeps its current state: %s" % (self.instance_name, problem),
                     Fmi2Status.error)
            return
        by_name = {v.name: v for v in self.vars.values()}
        for name, value in state["variables"].items():
            if by_name[name].setter is not None:
                by_name[name].setter(value)
        self.restore_internal_state(state["internal"])

    @staticmethod
    def _fmu_state_to_bytes(state):
        return json.dumps(state, sort_keys=True).encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(data):
        try:
            return json.loads(bytes(data).decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as exc:
            return {"format": "invalid", "reason": "the bytes are not a JSON state: %s" % exc}

    def refuse(self, message):
        """Log an error and raise, so the host gets fmi2Error with the reason in its log."""
        self.log(message, Fmi2Status.error)
        raise ValueError(message)

    def warn(self, message):
        self.log(message, Fmi2Status.warning)

    def to_xml(self, model_options=dict()):
        root = super().to_xml(model_options)
        used = sorted({v.unit for v in self.vars.values() if isinstance(v, UnitReal)})
        definitions = Element("UnitDefinitions")
        for unit in used:
            node = SubElement(definitions, "Unit", {"name": unit})
            exponents = BASE_UNITS[unit]
            SubElement(node, "BaseUnit", {k: str(v) for k, v in exponents.items()})
        root.insert(list(root).index(root.find("CoSimulation")) + 1, definitions)
        return root
