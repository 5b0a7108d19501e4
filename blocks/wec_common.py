"""What every block shares whatever its FMI version: units, checked parameters, FMU states.

Bundled into every FMU (FMI 2.0 and 3.0) beside its slave script; standard library only.
The FMI side is in wec_fmi (pythonfmu, FMI 2.0) and wec_fmi3 (pythonfmu3, FMI 3.0).
"""
import json
import math
import operator
from typing import TYPE_CHECKING, Any

#: Tag of the FMU states these blocks write (JSON: format, model, initialized, start_time, variables, internal).
STATE_FORMAT = "wec-fmu-state/3"


def plain_json(value):
    """A complex number of an internal state as JSON's [real, imaginary] (states in memory keep them complex)."""
    if isinstance(value, complex):
        return [value.real, value.imag]
    raise TypeError("a state holds %r, which JSON cannot take" % (value,))

# SI base-unit exponents (kg, m, s, A) of every unit the blocks use.
BASE_UNITS = {
    "1": {}, "s": {"s": 1}, "m": {"m": 1}, "m2": {"m": 2}, "kg": {"kg": 1},
    "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1}, "rad/s2": {"rad": 1, "s": -2},
    "m/s": {"m": 1, "s": -1}, "m/s2": {"m": 1, "s": -2},
    "N": {"kg": 1, "m": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2},
    "N/m": {"kg": 1, "s": -2}, "N.s/m": {"kg": 1, "s": -1},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1}, "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "N/rad": {"kg": 1, "m": 1, "s": -2, "rad": -1}, "N.s/rad": {"kg": 1, "m": 1, "s": -1, "rad": -1},
    "N.m/m": {"kg": 1, "m": 1, "s": -2}, "N.m.s/m": {"kg": 1, "m": 1, "s": -1},
    "J": {"kg": 1, "m": 2, "s": -2}, "J/m2": {"kg": 1, "s": -2}, "W": {"kg": 1, "m": 2, "s": -3},
    "kg.m2": {"kg": 1, "m": 2}, "kg/m3": {"kg": 1, "m": -3},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1}, "A": {"A": 1},
    "Ohm": {"kg": 1, "m": 2, "s": -3, "A": -2}, "H": {"kg": 1, "m": 2, "s": -2, "A": -2},
    "T": {"kg": 1, "s": -2, "A": -1}, "T/m2": {"kg": 1, "m": -2, "s": -2, "A": -1},
}


class BlockMixin:
    """Declaring variables, checking parameters, inputs and FMU states, for either FMI version.

    A backend provides _declare(kind, name, unit, description, minimum, maximum, calculated) (kinds:
    parameter, input, output, counter, integer, string, file),
    the statuses ERROR and WARNING, and log(); it calls _host_sets(names) before the host's
    values are set and inputs_changed() after, and writes each output's input dependencies
    (self.dependencies) into the model structure.
    """

    if TYPE_CHECKING:  # what the backend (wec_fmi, wec_fmi3 over pythonfmu's slave classes) provides
        instance_name: str
        modelName: str
        vars: dict[int, Any]
        ERROR: Any
        WARNING: Any

        def _declare(self, kind: str, name: str, unit: str | None, description: str, minimum: float | None = None,
                     maximum: float | None = None, calculated: bool = False) -> None: ...

        def log(self, msg: str, status: Any = None, category: str | None = None, debug: bool = False) -> None: ...

        def step_refused(self, message: str) -> Any: ...

    #: Name of an output holding the time of the first discontinuity in the last step (or the step's end):
    #: declared in the model description's annotations, so that a master can split its step there.
    event_time_output: str | None = None
    #: The annotation's tool name (FMI 2.0 VendorAnnotations) or type (FMI 3.0 Annotations), and the one element
    #: that holds ours there (the schemas allow one element in a tool's annotation).
    ANNOTATION = "org.wec-fmu"
    ANNOTATION_WRAPPER = "WecFmu"
    #: The water a wave block's sea lives in, {"density": kg/m3, "gravity": m/s2, "depth": m or "inf"}: declared
    #: in the same annotations, so that a master computes the sea's energy flux as the FMU's BEM data assume.
    water: dict[str, Any] | None = None
    #: The block's energy books, {"work": ["output:input", ...], "stored": [...], "dissipated": [...]}: outputs [J]
    #: of the work done on it through an input (named after the colon), of the energy it stores and of the energy
    #: that left it since the start (work = change of stored + dissipated), declared in the annotations so that
    #: a master checks them.
    energy_books: dict[str, list[str]] | None = None
    #: step() computes every output from the inputs and the state it reached (a buoy, the generator), so the
    #: outputs of the inputs set before doStep need not be brought up first; a block whose step integrates its
    #: feedthrough outputs (a PTO's power into its energy) keeps False
    step_publishes_outputs = False
    #: what the checks and fits of the block's data said (a body's or a device's BEM data), declared in the
    #: annotations so that every run of the FMU repeats it in its warnings
    data_notes: tuple[str, ...] = ()

    def annotation_elements(self):
        """[(tag, attributes)] of this block's annotation, or []."""
        elements = []
        if self.energy_books:
            elements.append(("EnergyBooks", {k: " ".join(v) for k, v in self.energy_books.items()}))
        if self.event_time_output:
            elements.append(("Events", {"timeOutput": self.event_time_output}))
        if self.water:
            elements.append(("Water", {k: repr(float(v)) if v != float("inf") else "inf" for k, v in self.water.items()}))
        elements += [("Note", {"text": note}) for note in self.data_notes]
        exclusive = [name for name, _, lo, exclusive, _ in self._ranges if exclusive and lo is not None]
        if exclusive:   # FMI's min is inclusive: the parameters whose min is not a value they may take
            elements.append(("ExclusiveMinimum", {"variables": " ".join(exclusive)}))
        return elements

    def _init_block(self):
        self._ranges: list[tuple[str, str, float | None, bool, float | None]] = []   # (name, unit, min, exclusive_min, max)
        self._kinds: dict[str, str] = {}   # variable name -> 'parameter', 'input', 'output', 'counter'
        self._booleans: set[str] = set()   # the Boolean parameters
        self._input_names: list[str] = []
        self.dependencies: dict[str, tuple[str, ...]] = {}   # output name -> names of the inputs it depends on directly
        self.explicitly_set: set[str] = set()   # parameters and inputs the host set before initialization
        self.initialized = False
        self.start_time = 0.0
        self.inputs_pending = False   # inputs set since the outputs with feedthrough were computed
        self._state_access: tuple[tuple[str, ...], Any] | None = None
        self.terminated = False

    def parameter(self, name, start, unit, description, minimum=None, maximum=None, exclusive_min=False):
        setattr(self, name, float(start))
        self._ranges.append((name, unit, minimum, exclusive_min, maximum))
        self._kinds[name] = "parameter"
        self._declare("parameter", name, unit, description, minimum, maximum)

    def integer_parameter(self, name, start, description, minimum=None, maximum=None):
        """A whole-number parameter (FMI Integer / Int32): a seed, a count."""
        setattr(self, name, int(start))
        self._ranges.append((name, "", minimum, False, maximum))
        self._kinds[name] = "parameter"
        self._declare("integer", name, None, description, minimum, maximum)

    def boolean_parameter(self, name, start, description):
        """A true/false parameter (FMI Boolean): a switch."""
        setattr(self, name, bool(start))
        self._kinds[name] = "parameter"
        self._booleans.add(name)
        self._declare("boolean", name, None, description)

    def string_parameter(self, name, start, description, file=False):
        """A text parameter (FMI String); file: it holds a file path, declared with the type `File`, which the
        orchestrator resolves against the system file (another host passes it on as it is)."""
        setattr(self, name, str(start))
        self._kinds[name] = "parameter"
        self._declare("file" if file else "string", name, None, description)

    def input(self, name, unit, description, start=0.0):
        setattr(self, name, float(start))
        self._kinds[name] = "input"
        self._input_names.append(name)
        self._declare("input", name, unit, description)

    def output(self, name, unit, description, depends_on=(), accumulated=False):
        """An output. depends_on: the inputs it depends on directly (feedthrough); accumulated: it
        counts from 0 at the start whatever the parameters (an energy since the start), so its start
        value is exact; else the block computes it at initialization (initial = calculated)."""
        setattr(self, name, 0.0)
        self._kinds[name] = "output"
        self.dependencies[name] = tuple(depends_on)
        self._declare("output", name, unit, description, calculated=not accumulated)

    def counter(self, name, description):
        setattr(self, name, 0)
        self._kinds[name] = "counter"
        self.dependencies[name] = ()
        self._declare("counter", name, None, description)

    # -- initialization --------------------------------------------------------------------
    def exit_initialization_mode(self):
        """Check the parameters, then initialize() the block; a restored running state is kept."""
        if not self.initialized:
            self.check_parameters()
            self.initialize()
            self.initialized = True

    def initialize(self):
        """Set up the physics from the parameters and publish the initial outputs (blocks override)."""

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = start_time

    # -- what the host sets -------------------------------------------------------------
    def _host_sets(self, names):
        """Check that the host may set these variables (by name) now; raises ValueError (the host gets
        an error status) for outputs, and for fixed parameters after initialization. Before it,
        remembers what was set. The backend sets the values, then calls inputs_changed() once the
        block runs, so that the outputs with direct feedthrough follow their inputs."""
        if self.terminated:
            self.refuse("%s: %s set after terminate; instantiate the FMU again" % (self.instance_name, ", ".join(names)))
        if not self.initialized:
            bad = [n for n in names if self._kinds.get(n) in ("output", "counter")]
            if bad:
                self.refuse("%s: %s is an output and cannot be set" % (self.instance_name, ", ".join(bad)))
            self.explicitly_set.update(names)
            return
        bad = [n for n in names if self._kinds.get(n) != "input"]
        if bad:
            self.refuse("%s: %s cannot be set after initialization (only inputs can)"
                        % (self.instance_name, ", ".join(bad)))

    def inputs_changed(self):
        """Recompute the outputs with direct feedthrough from the current inputs (blocks override)."""

    def _follow_inputs(self):
        """Bring the outputs with feedthrough up to the inputs set since (called before outputs are read)."""
        self.inputs_pending = False
        self.inputs_changed()

    def check_parameters(self):
        """Raise ValueError naming every parameter outside its physical range."""
        problems = []
        for name, unit, lo, exclusive, hi in self._ranges:
            value = getattr(self, name)
            unit = unit or "(a whole number)"
            if not math.isfinite(value):
                problems.append("%s = %r %s is not a finite number" % (name, value, unit))
            elif lo is not None and (value < lo or (exclusive and value <= lo)):
                problems.append("%s = %g %s must be %s %g" % (name, value, unit, ">" if exclusive else ">=", lo))
            elif hi is not None and value > hi:
                problems.append("%s = %g %s must be <= %g" % (name, value, unit, hi))
        if problems:
            self.refuse("%s: parameter out of its physical range: %s" % (self.instance_name, "; ".join(problems)))

    # -- stepping ----------------------------------------------------------------------------
    def do_step(self, current_time, step_size):
        """Check the call and the inputs, then step() the block; the outputs then follow the inputs set before."""
        if self.terminated or not self.initialized:
            return self.step_refused("%s: doStep %s" % (self.instance_name, "after terminate" if self.terminated
                                                         else "before the end of initialization"))
        if not (step_size >= 0.0 and math.isfinite(step_size) and math.isfinite(current_time)):
            return self.step_refused("%s: doStep from t = %r s with step %r s: the step must be finite and >= 0"
                                     % (self.instance_name, current_time, step_size))
        bad = {n: getattr(self, n) for n in self._input_names if not math.isfinite(getattr(self, n))}
        if bad:
            return self.step_refused("%s: non-finite input at t = %g s: %s" % (self.instance_name, current_time, bad))
        if self.inputs_pending and not self.step_publishes_outputs:
            self._follow_inputs()   # the step integrates the outputs of the inputs set, read or not (FMI order)
        self.step(current_time, step_size)
        self.inputs_pending = False
        return True

    def terminate(self):
        """After fmi2Terminate/fmi3Terminate the FMU only answers gets (its final values)."""
        self.terminated = True

    def step(self, current_time, step_size):
        """Advance the physics over [current_time, current_time + step_size] and publish the outputs."""

    # -- FMU state (get/set and serialization) ------------------------------------------
    # pythonfmu turns any exception in these into a fatal status (it has no error status for them),
    # so a state that does not fit is refused with fatal, the reason logged at error level.

    def internal_state(self):
        """What the block keeps beyond its FMI variables, as JSON-able data (blocks override)."""
        return {}

    def restore_internal_state(self, data):
        """Restore internal_state() data (blocks override)."""

    def _state_names(self):
        """(names of every FMI variable, a getter of all their values), built on first use. Every
        variable of these blocks is a plain attribute of the slave."""
        if self._state_access is None:
            names = tuple(v.name for v in self.vars.values())
            self._state_access = (names, operator.attrgetter(*names))
        return self._state_access

    def _get_fmu_state(self):
        """The state in memory: a tuple (format, model, initialized, start time, variable names,
        their values, internal state); _fmu_state_to_bytes turns it into JSON."""
        if self.inputs_pending:
            self._follow_inputs()
        names, values = self._state_names()
        return (STATE_FORMAT, self.modelName, self.initialized, self.start_time, names, values(self),
                self.internal_state() if self.initialized else {})

    def _state_problem(self, state):
        """Why a deserialized `state` (a dict) cannot be restored into this FMU, or None."""
        if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
            reason = state.get("reason") if isinstance(state, dict) and "reason" in state else "unknown format"
            return "not a %s state (%s)" % (STATE_FORMAT, reason)
        if state.get("model") != self.modelName:
            return "the state is of FMU %r, this is %r" % (state.get("model"), self.modelName)
        variables = state.get("variables")
        if not isinstance(variables, dict) or set(variables) != set(self._state_names()[0]):
            return "the state's variables do not match this FMU's"
        if any(not isinstance(x, (int, float, str)) or isinstance(x, bool) != (name in self._booleans)
               for name, x in variables.items()):
            return "the state holds a value that is not of its variable's type"
        if not isinstance(state.get("internal"), dict) or not isinstance(state.get("initialized"), bool):
            return "the state has no internal part"
        if isinstance(state.get("start_time"), bool) or not isinstance(state.get("start_time"), (int, float)):
            return "the state has no start time"
        return None

    def _set_fmu_state(self, state):
        names = self._state_names()[0]
        if isinstance(state, tuple) and len(state) == 7 and state[4] is names:   # from this FMU's own get
            _, _, initialized, start_time, _, values, internal = state
        else:
            state = self._state_dict(state)
            problem = self._state_problem(state)
            if problem:
                self.refuse("%s: FMU state refused: %s" % (self.instance_name, problem))
            initialized, start_time, internal = state["initialized"], state["start_time"], state["internal"]
            values = [state["variables"][name] for name in names]
        self.__dict__.update(zip(names, values))
        self.inputs_pending = False
        self.initialized, self.start_time = initialized, float(start_time)
        if self.initialized:
            try:
                self.restore_internal_state(internal)
            except (KeyError, TypeError, ValueError, IndexError) as exc:
                self.refuse("%s: FMU state refused: its internal part is not this FMU's (%s)"
                            % (self.instance_name, exc))

    @staticmethod
    def _state_dict(state):
        """A state as the JSON document that serializes it (states in memory are tuples)."""
        if isinstance(state, tuple) and len(state) == 7:
            fmt, model, initialized, start_time, names, values, internal = state
            return {"format": fmt, "model": model, "initialized": initialized, "start_time": start_time,
                    "variables": dict(zip(names, values)), "internal": internal}
        return state

    @classmethod
    def _fmu_state_to_bytes(cls, state):
        return json.dumps(cls._state_dict(state), sort_keys=True, default=plain_json).encode("utf-8")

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
