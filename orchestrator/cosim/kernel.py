"""The stepping kernel: the FMUs of one System stepped together, with no files, signals or locks.

One pass steps every FMU once from t to t + h, in Gauss-Seidel or Jacobi order. Each input is
handed to its FMU as one constant value per step, a linear combination of its source's values
at the start of the step (`cur`), one step before (`prev`) and, where the source has stepped
already (Gauss-Seidel), at the end of the step:

- explicit, 'midpoint': the mean of both ends when the source has stepped, else extrapolated
  from its last two values, u_n + r (u_n - u_{n-1}) / 2 (r: this step's length over the last
  one's). Either is second-order accurate;
- explicit, 'zoh': the latest value (first order);
- an iteration of iterative coupling: the mean (u_n + u_{n+1}) / 2 of the start and of the
  latest value of the end (this iteration's where the source has stepped, else the last
  iteration's); with 'zoh' that latest value (an implicit hold).

Outputs that depend directly on inputs (feedthrough, as the FMU's ModelStructure declares;
undeclared means every input) are read only after the FMU has been given the end-of-step
values of those inputs, so that every output read or recorded at t_{n+1} is that of the state
and the inputs at t_{n+1} (experiment `feedthrough: none` reads them as plain masters do, right
after doStep). Events: a step in which an FMU reports a discontinuity is rolled back from the
FMUs' saved states and taken again as two steps that meet at it. Iterative coupling repeats the
step from the saved states until the coupled values at its end agree within a tolerance.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from .fmi import FmuFailure, Instance, Reader, Writer
from .instances import open_instance
from .system import System
from .types import convert

LOG = logging.getLogger(__name__)

#: An event closer than this fraction of the step to either end of a (sub-)step is not split off.
SPLIT_MARGIN = 1e-6
#: Nested splits of one step at most (each split halves no interval in particular: a bound, not a goal).
SPLIT_DEPTH = 6

Signal = tuple[str, str]


class StepDiscarded(Exception):
    """An FMU refused a step (fmi2Discard, or a call that failed with discard): the run ends at `time`."""

    def __init__(self, instance: Instance, time: float):
        super().__init__("%s discarded the step from t = %g s" % (instance.name, time))
        self.instance, self.time = instance, time


class StepFailed(Exception):
    """An FMU call failed (error or fatal): the message names the component, the time and the FMU's log."""


class _CallFailed(Exception):
    """A bare FMI call of the pass returned error or worse: the FMU's place in the order, the call (its index in
    Instance.RAW_NAMES) and the status."""

    def __init__(self, index: int, function: int, status: int):
        super().__init__(index, function, status)
        self.index, self.function, self.status = index, function, status


def failed_call(inst: Instance, function: int, status: int, t: float) -> Exception:
    """The exception of a bare FMI call of a pass (function: its index in inst.RAW_NAMES) that returned `status` in
    the step from t [s]: StepDiscarded for a doStep that discarded, else StepFailed naming the call and the log."""
    if function == 1 and status == 2:
        return StepDiscarded(inst, t)
    call = inst.RAW_NAMES[function]
    return StepFailed(
        "component '%s' failed at t = %.6g s: %s"
        % (inst.name, t, FmuFailure(inst.name, call, status, inst.failure_log(status)))
    )


def execution_order(system: System) -> list[str]:
    """Components in dependency order (sources first); a cycle is broken in file order."""
    names = list(system.components)
    deps = {n: {c.source[0] for c in system.connections if c.target[0] == n} for n in names}
    order: list[str] = []
    placed: set[str] = set()
    while len(order) < len(names):
        ready = [n for n in names if n not in placed and deps[n] <= placed]
        pick = ready[0] if ready else next(n for n in names if n not in placed)
        order.append(pick)
        placed.add(pick)
    return order


def comp_var(system: System, signal: Signal):
    """The Variable of a (component, variable) signal."""
    return system.components[signal[0]].variables[signal[1]]


def input_weights(
    approximation: str, source_stepped: bool, ratio: float = 1.0, iterate: bool = False
) -> tuple[float, float]:
    """(weight of cur, weight of prev) of an input in one pass (see the module's docstring). In a
    Gauss-Seidel pass `cur` of a source that has stepped holds its end-of-step value and `prev` its
    start (explicit), or `prev` holds the start throughout (iterate)."""
    if approximation == "zoh":
        return 1.0, 0.0
    if iterate or source_stepped:
        return 0.5, 0.5
    return 1.0 + 0.5 * ratio, -0.5 * ratio


class Link(NamedTuple):
    """A connected Real input: its source's slot, whether the source steps before it, factor, offset (a tuple:
    the feedthrough update of every step unpacks it)."""

    slot: int
    stepped_before: bool
    factor: float
    offset: float


@dataclass
class Plan:
    """Per component: where its inputs come from and which outputs are read every step."""

    instance: Any  # fmi.Instance or fmi.Instance3
    links: list[Link]  # the connected Real inputs, in the order of in_vrs
    in_vrs: Any
    in_values: Any
    out_vrs: Any
    out_values: Any
    out_slots: list[int]
    ft_vrs: Any  # the outputs read every step that depend directly on connected inputs
    ft_values: Any
    ft_slots: list[int]
    ft_recorded: bool  # some recorded output depends directly on a connected input
    late: bool  # a feedthrough input comes from a component stepped after this one (Gauss-Seidel)
    event_index: int = -1  # position in out_values of the FMU's event-time output (-1: none)
    raw: tuple = ()  # (set_real, do_step, get_real, component): the bare FMI calls
    typed_in: Writer | None = None  # the inputs off the fast path (other types, array elements)
    typed_terms: list = field(default_factory=list)  # per such input: (source slot or None, held key or None,
    #                                                    FMI type, factor, offset)
    typed_out: Reader | None = None  # the outputs off the fast path that others read
    typed_keys: list = field(default_factory=list)  # their keys in Kernel.held

    @property
    def feedthrough(self) -> bool:
        return bool(self.ft_slots) or self.ft_recorded


class Kernel:
    """The FMUs of a checked System, instantiated, initialized and stepped macro step by macro step.

    `cur` and `prev` hold the Real values read every step (connection sources, report signals,
    event outputs) at the last two communication points, by slot (`slots`). Counters and state
    for checkpoints: `split_steps`, `h_last`, `iterations`, `held`, `stop_request`.
    """

    def __init__(self, system: System, warn: Callable[[str], None] = LOG.warning):
        self.system = system
        self.warn = warn
        self.warnings = list(system.warnings)
        for warning in system.warnings:
            warn(warning)
        self.order = execution_order(system)
        self.instances: dict[str, Instance] = {}
        self.held: dict[Signal, Any] = {}  # the values off the fast path: (comp, var) -> value
        self.split_steps = 0
        self.h_last: float | None = None  # length of the last step when it was split (the next step's weights differ)
        self.iterations = {"steps": 0, "total": 0, "max": 0, "not_converged": 0}
        self.stop_request: tuple[Instance, float] | None = None  # an FMU asked to stop: (instance, time)
        self.event_components, self.rollback = self._setup_events()
        self.slots = self._slots()
        self.cur = [0.0] * len(self.slots)
        self.prev = [0.0] * len(self.slots)
        self.plans: dict[str, Plan] = {}
        self._rollback_instances: list[Instance] = []  # the instances of self.rollback, once instantiated
        self._passes: dict[tuple[float, bool], list] = {}
        self._scale: list[float] = []

    # -- set-up ------------------------------------------------------------------------
    def _slots(self) -> dict[Signal, int]:
        """Slot numbers of the Real outputs read every step: connection sources and report signals."""
        s = self.system
        wanted: list[tuple[str, Any]] = [c.source for c in s.connections]
        for key in ("power", "energy", "displacement"):
            if key in s.report:
                wanted.append(s.report[key])
        wanted += [(name, s.components[name].event_output) for name in self.event_components]
        slots: dict[Signal, int] = {}
        for sig in wanted:
            if sig not in slots and comp_var(s, sig).fast:
                slots[sig] = len(slots)
        return slots

    def _is_fast(self, connection) -> bool:
        return comp_var(self.system, connection.source).fast and comp_var(self.system, connection.target).fast

    def _setup_events(self) -> tuple[list[str], list[str]]:
        """Which FMUs report discontinuities, and which FMUs a split step must roll back.

        An FMU may name, in its model description's annotations, an output holding the time of the
        first discontinuity inside its last step (our buoys: a stop impact, where the velocity
        jumps), or the end of the step when there was none. Gauss-Seidel rolls back the FMUs up to
        the last such FMU in the order; Jacobi steps them first and rolls back only them.
        """
        s = self.system
        names = (
            [n for n in self.order if s.components[n].event_output]
            if s.events == "split" and s.coupling == "explicit"
            else []
        )
        if not names:
            return [], []
        if s.algorithm == "jacobi":
            self.order = names + [n for n in self.order if n not in names]
            rollback = names
        else:
            last = max(self.order.index(n) for n in names)
            rollback = self.order[: last + 1]
        unable = [n for n in rollback if not s.components[n].can_save_state]
        if unable:
            msg = (
                "the events of %s are stepped over, not split off: %s cannot save its state "
                "(canGetAndSetFMUstate)" % (", ".join(names), ", ".join(unable))
            )
            self.warnings.append(msg)
            self.warn(msg)
            return [], []
        return names, rollback

    def _plan(self, name: str) -> Plan:
        s = self.system
        position = {n: i for i, n in enumerate(self.order)}
        gauss_seidel = s.algorithm == "gauss-seidel"
        inst = self.instances[name]
        comp = s.components[name]
        every = [c for c in s.connections if c.target[0] == name]
        conns = [c for c in every if self._is_fast(c)]
        connected = [c.target[1] for c in every]
        links = [
            Link(self.slots[c.source], gauss_seidel and position[c.source[0]] < position[name], c.factor, c.offset)
            for c in conns
        ]
        typed = [c for c in every if not self._is_fast(c)]
        typed_in = Writer(inst, [c.target[1] for c in typed], comp.start) if typed else None
        typed_terms = [
            (
                self.slots.get(c.source) if comp_var(s, c.source).fast else None,
                None if comp_var(s, c.source).fast else c.source,
                comp_var(s, c.target).fmi_type,
                c.factor,
                c.offset,
            )
            for c in typed
        ]
        typed_keys = sorted(
            {
                c.source
                for c in s.connections
                if c.source[0] == name and not self._is_fast(c) and not comp_var(s, c.source).fast
            }
        )
        typed_out = Reader(inst, [v for _, v in typed_keys]) if typed_keys else None
        in_vrs, in_values = inst.real_buffers([c.target[1] for c in conns])
        outs = [sig for sig in self.slots if sig[0] == name]
        out_vrs, out_values = inst.real_buffers([sig[1] for sig in outs])
        with_ft = s.feedthrough != "none"
        ft = [sig for sig in outs if with_ft and comp.feedthrough(sig[1], connected)]
        ft_vrs, ft_values = inst.real_buffers([sig[1] for sig in ft])
        recorded = [v for c, v in s.record_signals if c == name]
        ft_recorded = with_ft and any(comp.feedthrough(v, connected) for v in recorded)
        late = any(gauss_seidel and not link.stepped_before for link in links)
        event: Any = (name, comp.event_output) if name in self.event_components else None
        return Plan(
            inst,
            links,
            in_vrs,
            in_values,
            out_vrs,
            out_values,
            [self.slots[o] for o in outs],
            ft_vrs,
            ft_values,
            [self.slots[o] for o in ft],
            ft_recorded,
            late,
            outs.index(event) if event else -1,
            (*inst.raw_functions(), inst.fmu.component),
            typed_in,
            typed_terms,
            typed_out,
            typed_keys,
        )

    def _feedthrough_order(self) -> list[Plan]:
        """The plans with feedthrough outputs, each after those whose feedthrough outputs feed it
        (so that one pass gives every such output its end-of-step value); a loop of feedthrough
        (an algebraic loop) is broken in execution order."""
        plans = self.plans
        ft_sources = {sig for sig, slot in self.slots.items() if slot in plans[sig[0]].ft_slots}
        waiting = [name for name in self.order if plans[name].feedthrough]
        needs = {
            name: {
                c.source[0]
                for c in self.system.connections
                if c.target[0] == name and c.source in ft_sources and c.source[0] != name
            }
            for name in waiting
        }
        order = []
        while waiting:
            ready = [n for n in waiting if not (needs[n] & set(waiting))] or waiting[:1]
            order.append(ready[0])
            waiting.remove(ready[0])
        return [plans[name] for name in order]

    def initialize(self) -> None:
        """Instantiate every FMU, set its start values, initialize it; outputs into cur (and prev)."""
        s = self.system
        cur = self.cur
        for name in self.order:
            inst = open_instance(s.components[name], s.start_time, s.stop_time)
            self.instances[name] = inst
            inst.set_start_values(s.components[name].start)
            inst.enter_initialization()
        self.plans = {name: self._plan(name) for name in self.order}
        self._rollback_instances = [self.plans[name].instance for name in self.rollback]
        for name in self.order:
            plan = self.plans[name]
            for k, link in enumerate(plan.links):
                plan.in_values[k] = link.factor * cur[link.slot] + link.offset
            if plan.links:
                plan.instance.set_reals(plan.in_vrs, plan.in_values)
            self._typed_set(plan, cur)
            plan.instance.exit_initialization()
            if plan.out_slots:
                plan.instance.get_reals(plan.out_vrs, plan.out_values)
                for k, slot in enumerate(plan.out_slots):
                    cur[slot] = plan.out_values[k]
            self._typed_get(plan)
            for w in plan.instance.warnings():
                self.warnings.append("%s: %s" % (name, w))
                self.warn("%s: %s" % (name, w))
        self._reads = [
            (
                p.raw[2],
                p.raw[3],
                p.out_vrs,
                len(p.out_vrs),
                p.out_values,
                p.out_slots,
                p if p.typed_in is not None or p.typed_out is not None else None,
            )
            for p in (self.plans[name] for name in self.order)
        ]  # a Jacobi pass's reads, in order
        self._ft = self._feedthrough_order()
        self._gauss_seidel = self.system.algorithm == "gauss-seidel"
        self._margin = SPLIT_MARGIN * self.system.step_size
        self._regular = self._pass_tuples(1.0, False)  # the pass of most steps
        self._late = [plan for plan in self._ft if plan.late]
        for plan in self._ft:  # outputs with feedthrough, from every input's initial value
            self._update_feedthrough(plan, cur, cur, True, exact=True)
        self.prev[:] = cur
        self.rescale()

    def rescale(self) -> None:
        """The scale of each coupled value (iterative coupling's relative change) from cur (after a restore)."""
        self._scale = [abs(x) for x in self.cur]

    def close(self) -> None:
        for inst in self.instances.values():
            inst.close()

    # -- inputs and outputs off the fast path --------------------------------------------
    def _typed_set(self, plan: Plan, cur: list[float]) -> None:
        """Set the inputs off the fast path, each from its source's latest value (held over the step)."""
        if plan.typed_in is None:
            return
        values = []
        for (slot, key, target, factor, offset), name in zip(plan.typed_terms, plan.typed_in.names):
            if slot is not None:
                value = cur[slot]
            elif key in self.held:
                value = self.held[key]
            else:  # the source has not been read yet (initialization, a source later in the order): keep it
                value = plan.typed_in.current(name)
            try:
                value = convert(value, target)
            except (ValueError, TypeError) as exc:
                raise FmuFailure(
                    plan.instance.name,
                    "%sSet%s" % (plan.instance.PREFIX, target),
                    3,
                    ["input %s cannot take %r: %s" % (name, value, exc)],
                ) from None
            if factor != 1.0 or offset != 0.0:
                value = factor * value + offset
            values.append(value)
        plan.typed_in.write(values)

    def _typed_get(self, plan: Plan) -> None:
        """Read the outputs off the fast path that others take, into self.held."""
        if plan.typed_out is None:
            return
        for key, value in zip(plan.typed_keys, plan.typed_out.read()):
            self.held[key] = value

    @staticmethod
    def _update_feedthrough(
        plan: Plan, cur: list[float], prev: list[float], recording: bool, exact: bool, ratio: float = 1.0
    ) -> None:
        """Give the FMU the end-of-step values of its inputs, then read its outputs with feedthrough.

        exact: every source is at the end of the step; else a source not yet stepped (Gauss-Seidel,
        a cycle) is extrapolated linearly, u_n + ratio (u_n - u_{n-1})."""
        if not (plan.ft_slots or (recording and plan.ft_recorded)):
            return
        values = plan.in_values
        for k, (slot, stepped_before, factor, offset) in enumerate(plan.links):
            x = cur[slot]
            if not exact and not stepped_before:
                x = x + ratio * (x - prev[slot])
            values[k] = factor * x + offset
        set_real, _, get_real, comp = plan.raw
        inst = plan.instance
        status = set_real(comp, plan.in_vrs, len(values), values)
        if status > 1:
            raise FmuFailure(inst.name, inst.RAW_NAMES[0], status, inst.failure_log(status))
        if plan.ft_slots:
            status = get_real(comp, plan.ft_vrs, len(plan.ft_slots), plan.ft_values)
            if status > 1:
                raise FmuFailure(inst.name, inst.RAW_NAMES[2], status, inst.failure_log(status))
            for k, slot in enumerate(plan.ft_slots):
                cur[slot] = plan.ft_values[k]

    # -- one pass ------------------------------------------------------------------------
    def _pass_tuples(self, ratio: float, iterate: bool) -> list:
        """Each plan's FMI functions, buffers and input terms (slot, a, b, c) bound into one tuple, for
        a pass with the given step-length ratio (cached: most steps have ratio 1)."""
        key = (ratio, iterate)
        tuples = self._passes.get(key)
        if tuples is None:
            if len(self._passes) > 64:
                self._passes.clear()
            approximation = self.system.input_approximation
            tuples = []
            for name in self.order:
                plan = self.plans[name]
                terms = []
                for link in plan.links:
                    a, b = input_weights(approximation, link.stepped_before, ratio, iterate)
                    terms.append((link.slot, link.factor * a, link.factor * b, link.offset))
                set_real, do_step, get_real, comp = plan.raw
                tuples.append(
                    (
                        set_real,
                        do_step,
                        get_real,
                        comp,
                        plan.in_vrs,
                        len(plan.in_vrs),
                        plan.in_values,
                        terms,
                        plan.out_vrs,
                        len(plan.out_vrs),
                        plan.out_values,
                        plan.out_slots,
                        plan if plan.feedthrough else None,
                        plan.event_index,
                        plan if plan.typed_in is not None or plan.typed_out is not None else None,
                        plan.instance.terminate_flag,
                    )
                )
            self._passes[key] = tuples
        return tuples

    def _pass(
        self,
        t: float,
        h: float,
        cur: list[float],
        prev: list[float],
        ratio: float,
        recording: bool,
        iterate: bool = False,
        events: bool = True,
    ) -> float | None:
        """Step every FMU once from t to t + h; cur, prev: the values at t and at the last communication
        point (an iteration: the latest values of the end and the values at t). Returns the time of an
        event an FMU reports inside the step (the step is then incomplete and must be rolled back), or None.

        Gauss-Seidel: each FMU steps with the newest outputs of those before it. Jacobi: the outputs
        are read only once every FMU has stepped, so all step with the values at the start of the step.
        In an explicit pass a Gauss-Seidel source's prev becomes its value at t once it has stepped."""
        gauss_seidel = self._gauss_seidel
        t_next = t + h
        margin = self._margin
        update = self._update_feedthrough
        fast = self._regular if ratio == 1.0 and not iterate else self._pass_tuples(ratio, iterate)
        last = len(fast) - 1  # after the last FMU of the order no other steps (the runner checks every value)
        reads = self._reads
        try:
            for k, (
                set_real,
                do_step,
                get_real,
                comp,
                in_vrs,
                n_in,
                in_values,
                terms,
                out_vrs,
                n_out,
                out_values,
                out_slots,
                ft,
                ev,
                typed,
                flag,
            ) in enumerate(fast):
                if n_in:
                    for i, (slot, a, b, c) in enumerate(terms):
                        in_values[i] = a * cur[slot] + b * prev[slot] + c
                    status = set_real(comp, in_vrs, n_in, in_values)
                    if status > 1:
                        raise _CallFailed(k, 0, status)
                if typed is not None:
                    self._typed_set(typed, cur)
                status = do_step(comp, t, h, 1)
                if status > 1:
                    inst = self.plans[self.order[k]].instance
                    if not (status == 2 and inst.completed_to(t_next)):
                        raise _CallFailed(k, 1, status)
                    self.stop_request = (inst, t_next)  # discarded, yet it reached the end of the step
                if flag is not None and flag.value:
                    self.stop_request = (self.plans[self.order[k]].instance, t_next)
                if gauss_seidel:
                    if n_out:
                        status = get_real(comp, out_vrs, n_out, out_values)
                        if status > 1:
                            raise _CallFailed(k, 2, status)
                        if iterate:
                            for i, slot in enumerate(out_slots):
                                cur[slot] = out_values[i]
                        else:
                            for i, slot in enumerate(out_slots):
                                prev[slot] = cur[slot]
                                cur[slot] = out_values[i]
                    if typed is not None:
                        self._typed_get(typed)
                    if events and ev >= 0 and t + margin < out_values[ev] < t_next - margin:
                        return out_values[ev]
                    if ft is not None and not iterate:
                        update(ft, cur, prev, recording, exact=False, ratio=ratio)
                    if n_out and k < last:
                        total = sum(out_values)
                        if total - total != 0.0:  # NaN or Inf: stop before it reaches another FMU
                            return None
                elif events and ev >= 0:  # Jacobi steps the FMUs with events first: none other has stepped yet
                    status = get_real(comp, out_vrs, n_out, out_values)
                    if status > 1:
                        raise _CallFailed(k, 2, status)
                    if t + margin < out_values[ev] < t_next - margin:
                        return out_values[ev]
            if gauss_seidel:
                for plan in self._ft if iterate else self._late:  # inputs from later in the cycle, now stepped
                    update(plan, cur, prev, recording, exact=True)
                return None
            if not iterate:
                prev[:] = cur
            for k, (get_real, comp, out_vrs, n_out, out_values, out_slots, typed) in enumerate(reads):
                if n_out:
                    status = get_real(comp, out_vrs, n_out, out_values)
                    if status > 1:
                        raise _CallFailed(k, 2, status)
                    for i, slot in enumerate(out_slots):
                        cur[slot] = out_values[i]
                if typed is not None:
                    self._typed_get(typed)
            for plan in self._ft:
                update(plan, cur, prev, recording, exact=True)
        except _CallFailed as exc:
            raise failed_call(self.plans[self.order[exc.index]].instance, exc.function, exc.status, t) from None
        except FmuFailure as exc:
            if exc.status == 2:
                raise StepDiscarded(self.instances[exc.instance], t) from None
            raise StepFailed("component '%s' failed at t = %.6g s: %s" % (exc.instance, t, exc)) from None
        return None

    # -- a macro step --------------------------------------------------------------------
    def advance(self, step: int, recording: bool) -> None:
        """Take macro step `step` (from t_step to t_step+1) into cur and prev; raises StepDiscarded or
        StepFailed. recording: a row is recorded at its end (the recorded feedthrough outputs are then
        brought to their end-of-step values too)."""
        s = self.system
        h = s.step_size
        t = s.start_time + step * h
        t_next = s.start_time + (step + 1) * h
        if s.coupling == "iterative":
            self._iterate(t, h, recording)
            return
        if self.h_last is None and not self.rollback:
            self._pass(t, h, self.cur, self.prev, 1.0, recording)
            return
        h_done = self._advance(t, t_next, h, self.h_last or h, recording, 0)
        self.h_last = None if abs(h_done - h) <= SPLIT_MARGIN * h else h_done

    def _advance(self, t_a: float, t_b: float, h: float, h_last: float, recording: bool, depth: int) -> float:
        """Step every FMU from t_a to t_b (a step of length h), splitting at the events FMUs report; returns
        the length of the last step taken."""
        cur, prev = self.cur, self.prev
        rollback = self._rollback_instances if depth <= SPLIT_DEPTH else []
        saved = [inst.save_state() for inst in rollback]
        start = (list(cur), list(prev))
        try:
            event_at = self._pass(t_a, h, cur, prev, h / h_last, recording, events=bool(rollback))
            if event_at is None:
                return h
            for inst, blob in zip(rollback, saved):
                inst.restore_state(blob)
            cur[:], prev[:] = start
        finally:
            for inst, blob in zip(rollback, saved):
                inst.free_state(blob)
        return self._split(t_a, event_at, t_b, h_last, recording, depth + 1)

    def _split(self, t_a: float, t_event: float, t_b: float, h_last: float, recording: bool, depth: int) -> float:
        """Step from t_a to the event, then on to t_b; returns the length of the last step taken.

        The outputs of the FMUs that report events may jump at the event: right after it they are
        held, not extrapolated from their values before the jump (first order for one step)."""
        self.split_steps += 1
        h_last = self._advance(t_a, t_event, t_event - t_a, h_last, recording, depth)
        for (name, _), slot in self.slots.items():
            if name in self.event_components:
                self.prev[slot] = self.cur[slot]
        return self._advance(t_event, t_b, t_b - t_event, h_last, recording, depth)

    def _iterate(self, t: float, h: float, recording: bool) -> None:
        """The step repeated from the FMUs' saved states until the coupled outputs at its end agree.

        Iteration 0 is the explicit step; then every input takes the iterate weights (input_weights)."""
        s = self.system
        cur, prev = self.cur, self.prev
        plans = [self.plans[name] for name in self.order]
        connected = sorted({link.slot for plan in plans for link in plan.links})
        scale = self._scale
        start, before = list(cur), list(prev)
        saved: dict[str, Any] = {}
        end: list[float] | None = None
        change = 0.0
        iteration = 0
        try:
            for plan in plans:
                saved[plan.instance.name] = plan.instance.save_state()
            for iteration in range(s.max_iterations + 1):
                if iteration:
                    for plan in plans:
                        plan.instance.restore_state(saved[plan.instance.name])
                    new, base = list(end or start), list(start)
                else:
                    new, base = list(start), list(before)
                self._pass(t, h, new, base, 1.0, recording, iterate=bool(iteration), events=False)
                for i in connected:
                    scale[i] = max(scale[i], abs(new[i]))
                change = (
                    0.0
                    if end is None
                    else max((abs(new[i] - end[i]) / max(scale[i], 1e-300) for i in connected), default=0.0)
                )
                end = new
                if iteration and change <= s.coupling_tolerance or not connected:
                    break
            else:
                self.iterations["not_converged"] += 1
                if self.iterations["not_converged"] == 1:
                    msg = (
                        "coupling did not converge within %d iterations at t = %g s (change %.3g of the values' "
                        "scale, tolerance %g); the run goes on" % (s.max_iterations, t, change, s.coupling_tolerance)
                    )
                    self.warnings.append(msg)
                    self.warn(msg)
        finally:
            for plan in plans:
                if plan.instance.name in saved:
                    plan.instance.free_state(saved[plan.instance.name])
        done = iteration + 1
        it = self.iterations
        it["steps"] += 1
        it["total"] += done
        it["max"] = max(it["max"], done)
        assert end is not None
        prev[:], cur[:] = start, end

    # -- after the run -------------------------------------------------------------------
    def final_values(self) -> dict[Signal, Any]:
        """Last values of every Real output in J (energies) and of every Integer output."""
        finals: dict[Signal, Any] = {}
        for name, inst in self.instances.items():
            if not inst.alive:  # after fmi2Fatal nothing may be asked of it
                continue
            comp = self.system.components[name]
            names = [v.name for v in comp.outputs() if (v.fast and v.unit == "J") or v.type == "Integer"]
            try:
                if names:
                    finals.update({(name, n): value for n, value in zip(names, Reader(inst, names).read())})
            except FmuFailure:
                continue
        return finals
