"""What every block shares whatever its FMI version: units, checked parameters, FMU states.

Bundled into every FMU (FMI 2.0 and 3.0) beside its slave script; standard library only.
The FMI side is in wec_fmi (pythonfmu, FMI 2.0) and wec_fmi3 (pythonfmu3, FMI 3.0).
"""
import json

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


class BlockMixin:
    """Declaring variables, checking parameters and FMU states, for either FMI version.

    A backend provides _declare(kind, name, unit, description, minimum, maximum), the
    statuses ERROR and WARNING, and log().
    """

    def _init_block(self):
        self._ranges = []   # (name, unit, min, exclusive_min, max)

    def parameter(self, name, start, unit, description, minimum=None, maximum=None, exclusive_min=False):
        setattr(self, name, float(start))
        self._ranges.append((name, unit, minimum, exclusive_min, maximum))
        self._declare("parameter", name, unit, description, minimum, maximum)

    def input(self, name, unit, description, start=0.0):
        setattr(self, name, float(start))
        self._declare("input", name, unit, description)

    def output(self, name, unit, description, start=0.0):
        setattr(self, name, float(start))
        self._declare("output", name, unit, description)

    def counter(self, name, description):
        setattr(self, name, 0)
        self._declare("counter", name, None, description)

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

    # -- FMU state (get/set and serialization) ------------------------------------------
    # pythonfmu turns any exception in these into a fatal status and releases the instance,
    # so a state that does not fit is refused by logging an error and leaving the FMU as it is.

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
                     self.ERROR)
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
        """Log an error and raise, so the host gets an error status with the reason in its log."""
        self.log(message, self.ERROR)
        raise ValueError(message)

    def warn(self, message):
        self.log(message, self.WARNING)
