"""An FMI 2.0 model-exchange FMU run as a co-simulation slave: the master's wrapper of its own.

fmpy 0.3 no longer ships its co-simulation wrapper, so the master integrates the model itself: between
communication points with CVODE (BDF, fmpy's SUNDIALS build), relative tolerance RELATIVE_TOLERANCE, the
absolute tolerance from the states' nominal values; state events (the zero crossings of the event
indicators, located by CVODE's root finding), time events and step events are handled at their instant
by the FMI event iteration (fmi2NewDiscreteStates), after which the solver restarts. The inputs the master
sets before a step are held over it (set in continuous-time mode; the solver restarts at each step, where
they may jump). It cannot save its state (no rollback, no iterative coupling).
"""

from typing import Any

from fmpy.fmi2 import FMU2Model

from .fmi import FmuFailure, Instance

#: CVODE's relative tolerance for a wrapped model-exchange FMU
RELATIVE_TOLERANCE = 1e-8


class _HeldInputs:
    """The solver's input hook: the master sets the inputs itself, once a step."""

    @staticmethod
    def apply(*args, **kwargs):
        return None


class _Flag:
    """A terminateSimulation flag like FMI 3.0's (the model's fmi2NewDiscreteStates may ask to stop)."""

    value = False


class ModelExchangeInstance(Instance):
    """An FMI 2.0 model-exchange FMU behind the co-simulation interface of Instance (see the module docstring)."""

    RAW_NAMES = ("fmi2SetReal", "doStep of the model-exchange wrapper (CVODE)", "fmi2GetReal")
    FMU_CLASS = FMU2Model

    @staticmethod
    def interface(md):
        return md.modelExchange

    def __init__(self, component, start_time, stop_time):
        md = component.model_description
        self.nx, self.nz = md.numberOfContinuousStates, md.numberOfEventIndicators
        self.completed_step_needed = bool(md.modelExchange.needsCompletedIntegratorStep)
        self.time, self.stop_time = start_time, stop_time
        self.next_event = None
        self.solver: Any = None  # the CVodeSolver, made at initialization
        self.terminate_flag: Any = _Flag()
        super().__init__(component, start_time, stop_time)

    def exit_initialization(self):
        from fmpy.sundials import CVodeSolver

        self._call("fmi2ExitInitializationMode", self.fmu.exitInitializationMode)
        self._event_iteration()
        self._call("fmi2EnterContinuousTimeMode", self.fmu.enterContinuousTimeMode)
        f = self.fmu
        self.solver = CVodeSolver(
            nx=self.nx,
            nz=self.nz,
            get_x=f.getContinuousStates,
            set_x=f.setContinuousStates,
            get_dx=f.getDerivatives,
            get_z=f.getEventIndicators,
            get_nominals=f.getNominalsOfContinuousStates,
            set_time=f.setTime,
            input=_HeldInputs(),
            startTime=self.time,
            maxStep=max(self.stop_time - self.time, 1e-12) / 50.0,
            relativeTolerance=RELATIVE_TOLERANCE,
        )

    def _event_iteration(self):
        """fmi2NewDiscreteStates until the discrete states settle; notes the next time event."""
        needed, terminate = True, False
        while needed and not terminate:
            needed, terminate, _, _, defined, next_time = self._call(
                "fmi2NewDiscreteStates", self.fmu.newDiscreteStates
            )
        self.next_event = next_time if defined else None
        if terminate:
            self.terminate_flag.value = True

    def _integrate(self, t, h):
        """Integrate from t to t + h, handling the events on the way."""
        end = t + h
        eps = 1e-12 * max(1.0, abs(end))
        self.solver.reset(t)  # the inputs may have changed at t
        time = t
        while time < end - eps and not self.terminate_flag.value:
            target = end if self.next_event is None or self.next_event >= end - eps else self.next_event
            state_event, _, time = self.solver.step(time, target)
            self._call("fmi2SetTime", self.fmu.setTime, time)
            step_event = False
            if self.completed_step_needed:
                step_event, terminate = self._call("fmi2CompletedIntegratorStep", self.fmu.completedIntegratorStep)
                if terminate:
                    self.terminate_flag.value = True
                    break
            time_event = self.next_event is not None and abs(time - self.next_event) <= eps
            if state_event or time_event or step_event:
                self._call("fmi2EnterEventMode", self.fmu.enterEventMode)
                self._event_iteration()
                self._call("fmi2EnterContinuousTimeMode", self.fmu.enterContinuousTimeMode)
                self.solver.reset(time)
        self.time = time

    def do_step(self, t, h):
        try:
            self._integrate(t, h)
        except FmuFailure:
            raise
        except Exception as exc:  # CVODE's failures
            raise FmuFailure(self.name, self.RAW_NAMES[1], 3, self.warnings() + [str(exc)]) from None

    def raw_functions(self):
        """fmi2SetReal and fmi2GetReal bare (a model-exchange FMU has them too); the step through do_step."""
        dll = self.fmu.dll

        def step(component, t, h, flag):
            try:
                self.do_step(t, h)
            except FmuFailure as exc:
                self.messages.append("[error] %s" % exc)
                return 3
            return 0

        return dll.fmi2SetReal, step, dll.fmi2GetReal

    def get_reals(self, vrs, values):
        self._call("fmi2GetReal", self.fmu.fmi2GetReal, self.fmu.component, vrs, len(vrs), values)

    def set_reals(self, vrs, values):
        self._call("fmi2SetReal", self.fmu.fmi2SetReal, self.fmu.component, vrs, len(vrs), values)

    def completed_to(self, t):
        return False

    def close(self):
        self.solver = None
        super().close()
