"""The fixed-step master: initialize, step in Gauss-Seidel or Jacobi order, record, report.

Inputs are handed to an FMU as one constant value per step. With input_approximation
'midpoint' that value is the source's value at the middle of the step: the mean of its
values at both ends when the source has already stepped (Gauss-Seidel, source first), else
extrapolated from its last two values (u_n + (u_n - u_{n-1}) / 2). Either is second-order
accurate; 'zoh' holds the latest value (first order).

Outputs that depend directly on inputs (feedthrough, as the FMU's ModelStructure declares;
undeclared means every input) are read only after the FMU has been given the end-of-step
values of those inputs, so that every output read or recorded at t_{n+1} is that of the
state and the inputs at t_{n+1}. With coupling 'iterative' a step is repeated from the FMUs'
saved states until the coupled values at its end agree within a tolerance.
"""
import json
import math
import signal
import time
from dataclasses import dataclass
from pathlib import Path

from fmpy.fmi1 import FMICallException

from . import checkpoint, outdir
from ..errors import Interrupted, RunError, UserError
from .fmi import FmuFailure, Reader, Writer, open_instance
from .outdir import write_atomic
from .results import CsvRecorder, SummaryBuilder, WriteFailure
from .types import from_json, to_json

#: An event closer than this fraction of the step to either end of a (sub-)step is not split off.
SPLIT_MARGIN = 1e-6
#: Nested splits of one step at most (each split halves no interval in particular: a bound, not a goal).
SPLIT_DEPTH = 6
#: What a step loop returns when an FMU asked to stop (fmi2Discard, terminateSimulation): not a failure.
STOPPED = "stopped"


def execution_order(system):
    """Components in dependency order (sources first); a cycle is broken in file order."""
    names = list(system.components)
    deps = {n: {c.source[0] for c in system.connections if c.target[0] == n} for n in names}
    order, placed = [], set()
    while len(order) < len(names):
        ready = [n for n in names if n not in placed and deps[n] <= placed]
        pick = ready[0] if ready else next(n for n in names if n not in placed)
        order.append(pick)
        placed.add(pick)
    return order


@dataclass
class _Plan:
    """Per component: where its inputs come from and which outputs are read every step."""
    instance: object    # fmi.Instance or fmi.Instance3
    in_vrs: object
    in_values: object
    in_terms: list      # (slot, weight of current value, weight of previous value, offset), one per connected
                        # input: the weights carry the connection's factor, the offset its offset
    end_terms: list     # (slot, source not yet stepped in this step, factor, offset): the end-of-step input
    out_vrs: object
    out_values: object
    out_slots: list
    ft_vrs: object      # the outputs read every step that depend directly on connected inputs
    ft_values: object
    ft_slots: list
    ft_recorded: bool   # some recorded output depends directly on a connected input
    late: bool          # a feedthrough input comes from a component stepped after this one (Gauss-Seidel)
    event_index: int = -1   # position in out_values of the FMU's event-time output (-1: none)
    raw: tuple = None       # (set_real, do_step, get_real, component): the bare FMI calls (Instance.raw_functions)
    typed_in: object = None     # fmi.Writer of the inputs off the fast path (other types, array elements), or None
    typed_terms: list = None    # per such input: (source slot or None, held key or None, FMI type, factor, offset)
    typed_out: object = None    # fmi.Reader of the outputs off the fast path that others read, or None
    typed_keys: list = None     # their keys in Master.held

    @property
    def feedthrough(self):
        return bool(self.ft_slots) or self.ft_recorded


def comp_var(system, signal):
    """The Variable of a (component, variable) signal."""
    return system.components[signal[0]].variables[signal[1]]


def _weights(approximation, source_first):
    if approximation == "zoh":
        return 1.0, 0.0
    return (0.5, 0.5) if source_first else (1.5, -0.5)


class Master:
    """Runs one System; results stream to out_dir/results.csv."""

    def __init__(self, system, out_dir, progress=None, log=print, checkpoint_every=None, provenance=None,
                 resume=None):
        """checkpoint_every: simulated seconds between checkpoints (None: none); provenance: how the
        system was loaded (file, overrides, options), stored in checkpoints; resume: (data, states)
        of checkpoint.read() to continue from. The system's experiment sets the algorithm and the
        coupling: 'iterative' repeats each step until the coupled outputs agree to
        coupling_tolerance (relative), at most max_iterations times; events 'split' rolls a step
        back and splits it at the discontinuities that FMUs report (see _setup_events)."""
        self.system = system
        self.out_dir = Path(out_dir)
        self.progress = progress
        self.log = log
        self.checkpoint_steps = (max(1, int(round(checkpoint_every / system.step_size)))
                                 if checkpoint_every else None)
        self.provenance = provenance or {}
        self.system_digest = checkpoint.system_digest(self.provenance) if checkpoint_every else None
        self.resume = resume
        self.coupling = system.coupling
        self.tolerance = system.coupling_tolerance
        self.max_iterations = system.max_iterations
        self.iterations = {"steps": 0, "total": 0, "max": 0, "not_converged": 0}
        self.events = system.events
        self.split_steps = 0
        self._h_last = None    # length of the last step when it was split (the next step's weights differ)
        self.order = execution_order(system)
        self.instances = {}
        self.warnings = list(system.warnings)
        for warning in system.warnings:
            log("warning: " + warning)
        self.held = {}              # the values off the fast path (other types, array elements): (comp, var) -> value
        self._stop_request = None   # (plan index, time) of an FMU that asked to stop (FMI 3.0 terminateSimulation)
        self.stopped_by = None      # who stopped the run early, when and why
        self.interrupt = {"signum": None}   # set by SIGINT/SIGTERM (outdir.stop_on_signals)

    # -- set-up ------------------------------------------------------------------------
    def _slots(self):
        """Slot numbers of the Real outputs read every step: connection sources and report signals."""
        s = self.system
        wanted = [c.source for c in s.connections]
        for key in ("power", "energy", "displacement"):
            if key in s.report:
                wanted.append(s.report[key])
        wanted += [(name, s.components[name].event_output) for name in self.event_components]
        slots = {}
        for sig in wanted:
            if sig not in slots and s.components[sig[0]].variables[sig[1]].fast:
                slots[sig] = len(slots)
        return slots

    def _is_fast(self, connection):
        comps = self.system.components
        return (comps[connection.source[0]].variables[connection.source[1]].fast
                and comps[connection.target[0]].variables[connection.target[1]].fast)

    def _plan(self, slots):
        s = self.system
        position = {n: i for i, n in enumerate(self.order)}
        gauss_seidel = s.algorithm == "gauss-seidel"
        plans = {}
        for name in self.order:
            inst = self.instances[name]
            comp = s.components[name]
            every = [c for c in s.connections if c.target[0] == name]
            conns = [c for c in every if self._is_fast(c)]
            connected = [c.target[1] for c in every]
            terms, end_terms = [], []
            for c in conns:
                stepped_before = gauss_seidel and position[c.source[0]] < position[name]
                a, b = _weights(s.input_approximation, stepped_before)
                terms.append((slots[c.source], c.factor * a, c.factor * b, c.offset))
                end_terms.append((slots[c.source], gauss_seidel and not stepped_before, c.factor, c.offset))
            typed = [c for c in every if not self._is_fast(c)]
            typed_in = Writer(inst, [c.target[1] for c in typed], comp.start) if typed else None
            typed_terms = [(slots.get(c.source) if comp_var(s, c.source).fast else None,
                            None if comp_var(s, c.source).fast else c.source, comp_var(s, c.target).fmi_type,
                            c.factor, c.offset) for c in typed]
            typed_keys = sorted({c.source for c in s.connections if c.source[0] == name and not self._is_fast(c)
                                 and not comp_var(s, c.source).fast})
            typed_out = Reader(inst, [v for _, v in typed_keys]) if typed_keys else None
            in_vrs, in_values = inst.real_buffers([c.target[1] for c in conns])
            outs = [sig for sig in slots if sig[0] == name]
            out_vrs, out_values = inst.real_buffers([sig[1] for sig in outs])
            ft = [sig for sig in outs if comp.feedthrough(sig[1], connected)]
            ft_vrs, ft_values = inst.real_buffers([sig[1] for sig in ft])
            recorded = [v for c, v in s.record_signals if c == name]
            ft_recorded = any(comp.feedthrough(v, connected) for v in recorded)
            late = any(t[1] for t in end_terms)
            event = (name, comp.event_output) if name in self.event_components else None
            plans[name] = _Plan(inst, in_vrs, in_values, terms, end_terms, out_vrs, out_values,
                                [slots[o] for o in outs], ft_vrs, ft_values, [slots[o] for o in ft], ft_recorded,
                                late, outs.index(event) if event else -1, (*inst.raw_functions(), inst.fmu.component),
                                typed_in, typed_terms, typed_out, typed_keys)
        return plans

    def _setup_events(self):
        """Which FMUs report discontinuities, and which FMUs a split step must roll back.

        An FMU may name, in its model description's annotations, an output holding the time of the
        first discontinuity inside its last step (our buoys: a stop impact, where the velocity
        jumps), or the end of the step when there was none. A step in which one occurs is rolled
        back (fmi2SetFMUstate) and taken again as two steps that meet at the event, so that no
        other FMU integrates across the jump with inputs held over it. Gauss-Seidel rolls back the
        FMUs up to the last such FMU in the order; Jacobi steps them first and rolls back only them.
        """
        s = self.system
        names = [n for n in self.order if s.components[n].event_output] if self.events == "split" else []
        if not names:
            return [], []
        if s.algorithm == "jacobi":
            self.order = names + [n for n in self.order if n not in names]
            rollback = names
        else:
            last = max(self.order.index(n) for n in names)
            rollback = self.order[:last + 1]
        unable = [n for n in rollback if not s.components[n].can_save_state]
        if unable:
            msg = ("the events of %s are stepped over, not split off: %s cannot save its state "
                   "(canGetAndSetFMUstate)" % (", ".join(names), ", ".join(unable)))
            self.warnings.append(msg)
            self.log("warning: " + msg)
            return [], []
        return names, rollback

    def _feedthrough_order(self, plans):
        """The plans with feedthrough outputs, each after those whose feedthrough outputs feed it
        (so that one pass gives every such output its end-of-step value); a loop of feedthrough
        (an algebraic loop) is broken in execution order."""
        ft_sources = {(name, v) for name, plan in plans.items() for (c, v), slot in self._slot_map.items()
                      if c == name and slot in plan.ft_slots}
        waiting = [name for name in self.order if plans[name].feedthrough]
        needs = {name: {c.source[0] for c in self.system.connections
                        if c.target[0] == name and c.source in ft_sources and c.source[0] != name} for name in waiting}
        order = []
        while waiting:
            ready = [n for n in waiting if not (needs[n] & set(waiting))] or waiting[:1]
            order.append(ready[0])
            waiting.remove(ready[0])
        return [plans[name] for name in order]

    def _initialize(self, plans, cur):
        s = self.system
        for name in self.order:
            inst = open_instance(s.components[name], s.start_time, s.stop_time)
            self.instances[name] = inst
            inst.set_start_values(s.components[name].start)
            inst.enter_initialization()
        plans.update(self._plan(self._slot_map))
        for name in self.order:
            plan = plans[name]
            self._set_inputs(plan, cur, cur)
            if plan.typed_in is not None:
                self._typed_set(plan, cur)
            plan.instance.exit_initialization()
            self._read_outputs(plan, cur)
            if plan.typed_out is not None:
                self._typed_get(plan)
            for w in plan.instance.warnings():
                self.warnings.append("%s: %s" % (name, w))
                self.log("warning: %s: %s" % (name, w))
        for plan in self._feedthrough_order(plans):   # outputs with feedthrough, from every input's initial value
            self._update_feedthrough(plan, cur, cur, True, exact=True)

    @staticmethod
    def _set_inputs(plan, cur, prev):
        values = plan.in_values
        for k, (slot, a, b, c) in enumerate(plan.in_terms):
            values[k] = a * cur[slot] + b * prev[slot] + c
        if plan.in_terms:
            plan.instance.set_reals(plan.in_vrs, values)

    def _typed_set(self, plan, cur):
        """Set the inputs off the fast path, each from its source's latest value (held over the step)."""
        from .types import convert
        if plan.typed_in is None:
            return
        values = []
        for (slot, key, target, factor, offset), name in zip(plan.typed_terms, plan.typed_in.names):
            if slot is not None:
                value = cur[slot]
            elif key in self.held:
                value = self.held[key]
            else:   # the source has not been read yet (initialization, a source later in the order): keep it
                value = plan.typed_in.current(name)
            try:
                value = convert(value, target)
            except (ValueError, TypeError) as exc:
                raise FmuFailure(plan.instance.name, "%sSet%s" % (plan.instance.PREFIX, target), 3,
                                 ["input %s cannot take %r: %s" % (name, value, exc)]) from None
            if factor != 1.0 or offset != 0.0:
                value = factor * value + offset
            values.append(value)
        plan.typed_in.write(values)

    def _typed_get(self, plan):
        """Read the outputs off the fast path that others take, into self.held."""
        if plan.typed_out is None:
            return
        for key, value in zip(plan.typed_keys, plan.typed_out.read()):
            self.held[key] = value

    @staticmethod
    def _read_outputs(plan, cur):
        if plan.out_slots:
            plan.instance.get_reals(plan.out_vrs, plan.out_values)
            values = plan.out_values
            for k, slot in enumerate(plan.out_slots):
                cur[slot] = values[k]

    @staticmethod
    def _update_feedthrough(plan, cur, prev, recording, exact, ratio=1.0):
        """Give the FMU the end-of-step values of its inputs, then read its outputs with feedthrough.

        exact: every source is at the end of the step; else a source not yet stepped (Gauss-Seidel,
        a cycle) is extrapolated linearly, u_n + ratio (u_n - u_{n-1}), ratio = this step's length
        over the last one's."""
        if not (plan.ft_slots or (recording and plan.ft_recorded)):
            return
        values = plan.in_values
        for k, (slot, extrapolated, f, c) in enumerate(plan.end_terms):
            values[k] = f * (cur[slot] + ratio * (cur[slot] - prev[slot]) if extrapolated and not exact
                             else cur[slot]) + c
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

    # -- run ---------------------------------------------------------------------------
    def run(self):
        with outdir.locked(self.out_dir, outdir.command_line()), outdir.stop_on_signals(self.interrupt):
            return self._run()

    def _run(self):
        s = self.system
        self.event_components, self.rollback = self._setup_events()
        self._slot_map = self._slots()
        n_slots = len(self._slot_map)
        cur, prev = [0.0] * n_slots, [0.0] * n_slots
        plans = {}
        recorder = CsvRecorder(self.out_dir / "results.csv", s)
        summary = SummaryBuilder(s, self._slot_map)
        wall0 = time.perf_counter()
        t = s.start_time
        failure = None
        first_step, next_record, wall_before = 0, None, 0.0
        try:
            try:
                self._initialize(plans, cur)
            except FmuFailure as exc:
                raise UserError(s.path, 0, "initialization", str(exc)) from None
            prev[:] = cur
            if self.resume is None:
                recorder.open(self.instances)
                recorder.record(t)
                summary.sample(t, cur)
            else:
                first_step, next_record, wall_before = self._restore(cur, prev, recorder, summary)
            self._wall_before = wall_before
            loop = self._loop_iterative if self.coupling == "iterative" else self._loop
            failure = loop(plans, cur, prev, recorder, summary, wall0, first_step, next_record)
            if failure == STOPPED:
                failure = None
        except WriteFailure as exc:
            failure = str(exc)
        finally:
            t_end = recorder.last_time
            wall = time.perf_counter() - wall0 + wall_before
            finals = self._final_values() if self.instances else {}
            recorder.close(incomplete=failure)
            for inst in self.instances.values():
                inst.close()
        result = summary.finish(finals, wall, t_end, failure)
        result["coupling"] = self.coupling
        result["events"] = {"split": self.events == "split", "reported_by": list(self.event_components),
                            "steps_split": self.split_steps}
        if self.coupling == "iterative":
            it = self.iterations
            result["coupling_iterations"] = {
                "tolerance": self.tolerance, "max_allowed": self.max_iterations, "steps": it["steps"],
                "mean_per_step": round(it["total"] / it["steps"], 3) if it["steps"] else None,
                "max_per_step": it["max"], "steps_not_converged": it["not_converged"]}
        result["warnings"] = self.warnings
        if self.stopped_by is not None:
            result["stopped_by"] = self.stopped_by
        if self.resume is not None:
            result["resumed_at_s"] = self.resume[0]["time"]
        signum = self.interrupt.get("signum")
        if signum is not None and failure:
            result["signal"] = signal.Signals(signum).name
            result["checkpoint"] = self.interrupt.get("checkpoint")
        if failure is None:
            checkpoint.remove(self.out_dir)
        try:
            write_atomic(self.out_dir / "summary.json", json.dumps(result, indent=2) + "\n")
        except OSError as exc:
            failure = "%s; and summary.json could not be written: %s" % (failure or "the run finished",
                                                                        exc.strerror)
            raise RunError(failure) from None
        if failure:
            if signum is not None:
                raise Interrupted(failure, signum)
            raise RunError(failure)
        return result

    @staticmethod
    def _fast(plan):
        """A plan's FMI functions and buffers bound into one tuple, for the step loop."""
        set_real, do_step, get_real, comp = plan.raw
        return (set_real, do_step, get_real, comp, plan.in_vrs, len(plan.in_vrs),
                plan.in_values, plan.in_terms, plan.out_vrs, len(plan.out_vrs), plan.out_values, plan.out_slots,
                plan if plan.feedthrough else None, plan.event_index,
                plan if plan.typed_in is not None or plan.typed_out is not None else None)

    def _checkpoint(self, step, next_record, cur, prev, recorder, summary, wall):
        s = self.system
        states = {name: inst.get_state() for name, inst in self.instances.items()}
        data = {"provenance": self.provenance, "step": step, "time": s.start_time + step * s.step_size,
                "next_record": next_record, "cur": cur, "prev": prev, "summary": summary.state(),
                "csv_offset": recorder.position(), "csv_last_time": recorder.last_time, "wall_time_s": wall,
                "fmu_digests": {n: checkpoint.fmu_digest(c.fmu) for n, c in s.components.items()},
                "system_digest": self.system_digest,
                "warnings": self.warnings, "iterations": self.iterations, "h_last": self._h_last,
                "split_steps": self.split_steps,
                "held": [[c, v, to_json(value)] for (c, v), value in self.held.items()]}
        checkpoint.write(self.out_dir, data, states)

    def _restore(self, cur, prev, recorder, summary):
        """Put the FMUs and the master back to a checkpoint; returns (step, next_record, wall so far)."""
        data, states = self.resume
        recorder.prepare(self.instances)
        checkpoint.check(self.out_dir, data, self.system, len(cur), recorder.path, recorder.header())
        checkpoint.check_fmus(self.out_dir, data, self.system)
        for name, inst in self.instances.items():
            try:
                inst.set_state(states[name])
            except (FmuFailure, KeyError) as exc:
                raise UserError(self.out_dir / checkpoint.FILE, 0, "fmu_states.%s" % name,
                                "the state cannot be restored: %s" % exc) from None
        cur[:], prev[:] = [float(x) for x in data["cur"]], [float(x) for x in data["prev"]]
        try:
            summary.restore(data["summary"])
            self.held = {(c, v): from_json(value) for c, v, value in data["held"]}
        except (KeyError, TypeError, ValueError) as exc:
            raise UserError(self.out_dir / checkpoint.FILE, 0, "summary/held", "damaged (%s); start the run "
                            "again without --resume" % exc) from None
        self.warnings = list(data["warnings"])
        self.iterations = dict(data["iterations"])
        self._h_last, self.split_steps = data["h_last"], data["split_steps"]
        recorder.open(self.instances, resume_at=(data["csv_offset"], data["csv_last_time"]))
        return data["step"], data["next_record"], data["wall_time_s"]

    def _failed(self, plan, t, exc):
        """Why the run stops after a bare FMI call failed (exc.function: the call's name, or its index in
        Instance.RAW_NAMES)."""
        inst = plan.instance
        call = inst.RAW_NAMES[exc.function] if isinstance(exc.function, int) else exc.function
        return "component '%s' failed at t = %.6g s: %s" % (
            inst.name, t, FmuFailure(inst.name, call, exc.status, inst.failure_log(exc.status)))

    def _after_step(self, step, t_next, cur, prev, recorder, summary, wall0, state):
        """Sampling, recording, progress and checkpoints after a macro step; returns why the run stops, or None.
        After SIGINT or SIGTERM (outdir.stop_on_signals) the step is complete: its row is written when one
        falls due, a checkpoint when checkpoints are on, and the run stops."""
        s = self.system
        total = sum(cur)
        if total - total != 0.0:
            return self._nonfinite(recorder, cur, t_next)
        if state["sample"] is not None:
            state["sample"](t_next, cur)
        if step + 1 == state["next_record"] or step + 1 == s.steps:
            state["next_record"] += state["every"]
            bad = recorder.record(t_next)
            if bad:
                return "signal %s became %r at t = %.6g s" % (bad[0], bad[1], t_next)
            if self.progress is not None:
                now = time.perf_counter()
                if now >= state["next_report"]:
                    self.progress(t_next, s.start_time, s.stop_time, now - wall0)
                    state["next_report"] = now + 2.0
        signum = self.interrupt["signum"]
        due = state["next_checkpoint"] and step + 1 == state["next_checkpoint"]
        if (due or signum is not None and self.checkpoint_steps) and step + 1 < s.steps:
            if due:
                state["next_checkpoint"] += self.checkpoint_steps
            self._checkpoint(step + 1, state["next_record"], cur, prev, recorder, summary,
                             time.perf_counter() - wall0 + self._wall_before)
            if signum is not None:
                self.interrupt["checkpoint"] = str(self.out_dir / checkpoint.FILE)
        if signum is not None:
            return "interrupted by %s at t = %.6g s (step boundary)" % (signal.Signals(signum).name, t_next)
        return None

    def _loop_state(self, summary, first_step, next_record):
        s = self.system
        every = max(1, int(round(s.record_interval / s.step_size)))
        return {"every": every, "next_record": next_record or every, "next_report": time.perf_counter() + 2.0,
                "sample": summary.sample if summary.active else None,
                "next_checkpoint": self.checkpoint_steps and (first_step // self.checkpoint_steps + 1)
                * self.checkpoint_steps}

    def _loop(self, plans, cur, prev, recorder, summary, wall0, first_step=0, next_record=None):
        """Step from first_step to the stop time; returns None, or why the run stopped early."""
        s = self.system
        h, t0, n = s.step_size, s.start_time, s.steps
        ordered = [plans[name] for name in self.order]
        fast = [self._fast(plan) for plan in ordered]
        flags = [plan.instance.terminate_flag for plan in ordered]
        feedthrough = self._feedthrough_order(plans)
        late = [plan for plan in feedthrough if plan.late]
        rollback = [plans[name].instance for name in self.rollback]
        gauss_seidel = s.algorithm == "gauss-seidel"
        update = self._update_feedthrough
        margin = SPLIT_MARGIN * h
        state = self._loop_state(summary, first_step, next_record)
        for step in range(first_step, n):
            t = t0 + step * h
            t_next = t0 + (step + 1) * h
            recording = step + 1 == state["next_record"] or step + 1 == n
            k = 0
            try:
                if self._h_last is not None:    # the last step was split: the weights of a regular step do not hold
                    self._h_last = self._advance(plans, t, t_next, cur, prev, self._h_last, recording, 1)
                    if abs(self._h_last - h) <= margin:
                        self._h_last = None
                    stop = self._after_step(step, t_next, cur, prev, recorder, summary, wall0, state)
                    if stop:
                        return stop
                    continue
                event_at = None
                if rollback:
                    saved = [inst.save_state() for inst in rollback]
                    start = (list(cur), list(prev))
                # Gauss-Seidel: each FMU steps with the newest outputs of those before it.
                # Jacobi: the outputs are read only once every FMU has stepped, so all step
                # with the values at the start of the step.
                for k, (set_real, do_step, get_real, comp, in_vrs, n_in, in_values, terms,
                        out_vrs, n_out, out_values, out_slots, ft, ev, typed) in enumerate(fast):
                    if n_in:
                        for i, (slot, a, b, c) in enumerate(terms):
                            in_values[i] = a * cur[slot] + b * prev[slot] + c
                        status = set_real(comp, in_vrs, n_in, in_values)
                        if status > 1:
                            raise FMICallException(0, status)
                    if typed is not None:
                        self._typed_set(typed, cur)
                    status = do_step(comp, t, h, 1)
                    if status > 1:
                        if not (status == 2 and ordered[k].instance.completed_to(t_next)):
                            raise FMICallException(1, status)
                        self._stop_request = (k, t_next)   # discarded, yet it reached the end of the step
                    if flags[k] is not None and flags[k].value:
                        self._stop_request = (k, t_next)
                    if gauss_seidel:
                        if n_out:
                            status = get_real(comp, out_vrs, n_out, out_values)
                            if status > 1:
                                raise FMICallException(2, status)
                            for i, slot in enumerate(out_slots):
                                prev[slot] = cur[slot]
                                cur[slot] = out_values[i]
                        if typed is not None:
                            self._typed_get(typed)
                        if ev >= 0 and t + margin < out_values[ev] < t_next - margin:
                            event_at = out_values[ev]
                            break
                        if ft is not None:
                            update(ft, cur, prev, recording, exact=False)
                        if n_out:
                            total = sum(out_values)
                            if total - total != 0.0:  # NaN or Inf: stop before it reaches another FMU
                                break
                    elif ev >= 0:   # Jacobi steps the FMUs with events first: none other has stepped yet
                        status = get_real(comp, out_vrs, n_out, out_values)
                        if status > 1:
                            raise FMICallException(2, status)
                        if t + margin < out_values[ev] < t_next - margin:
                            event_at = out_values[ev]
                            break
                if event_at is not None:
                    for inst, blob in zip(rollback, saved):
                        inst.restore_state(blob)
                    cur[:], prev[:] = start
                    self._h_last = self._split(plans, t, event_at, t_next, cur, prev, h, recording, 1)
                elif gauss_seidel:
                    for plan in late:   # inputs from later in the cycle, now stepped
                        update(plan, cur, prev, recording, exact=True)
                else:
                    prev[:] = cur
                    for k, (_, _, get_real, comp, _, _, _, _, out_vrs, n_out, out_values, out_slots, _, _,
                            typed) in enumerate(fast):
                        if n_out:
                            status = get_real(comp, out_vrs, n_out, out_values)
                            if status > 1:
                                raise FMICallException(2, status)
                            for i, slot in enumerate(out_slots):
                                cur[slot] = out_values[i]
                        if typed is not None:
                            self._typed_get(typed)
                    for plan in feedthrough:
                        update(plan, cur, prev, recording, exact=True)
                if rollback:
                    for inst, blob in zip(rollback, saved):
                        inst.free_state(blob)
            except FMICallException as exc:
                if exc.function == 1 and exc.status == 2:
                    return self._discarded(ordered[k].instance, t, recorder)
                return self._failed(ordered[k], t, exc)
            except FmuFailure as exc:
                if exc.status == 2:
                    return self._discarded(self.instances[exc.instance], t, recorder)
                return "component '%s' failed at t = %.6g s: %s" % (exc.instance, t, exc)
            stop = self._after_step(step, t_next, cur, prev, recorder, summary, wall0, state)
            if stop:
                return stop
            if self._stop_request is not None:
                return self._terminated(ordered[self._stop_request[0]].instance, t_next, recorder)
        return None

    # -- an FMU that asks to stop -----------------------------------------------------------
    def _discarded(self, instance, t, recorder):
        """fmi2Discard from doStep: the step from t did not complete; the run ends cleanly at t."""
        told = [" ".join(m.split()) for m in instance.failure_log(2) if m and m.strip()]
        self.stopped_by = {"component": instance.name, "at_s": t,
                           "reason": "%s returned %sDiscard for the step from t = %.6g s%s" % (
                               instance.RAW_NAMES[1], instance.PREFIX, t,
                               "; FMU log: " + " | ".join(told[-3:]) if told else "")}
        if recorder.last_time < t - 1e-12 * max(1.0, abs(t)):
            recorder.record(t)
        return STOPPED

    def _terminated(self, instance, t, recorder):
        """FMI 3.0 terminateSimulation from doStep: the step completed; the run ends cleanly at its end."""
        self.stopped_by = {"component": instance.name, "at_s": t,
                           "reason": ("fmi3DoStep set terminateSimulation in the step to t = %.6g s" % t
                                      if instance.PREFIX == "fmi3" else "fmi2DoStep returned fmi2Discard after "
                                      "completing the step to t = %.6g s (its last successful time)" % t)}
        if recorder.last_time < t - 1e-12 * max(1.0, abs(t)):
            recorder.record(t)
        return STOPPED

    # -- steps split at events ------------------------------------------------------------
    def _advance(self, plans, t_a, t_b, cur, prev, h_last, recording, depth):
        """Step every FMU from t_a to t_b, splitting at the events FMUs report; returns the length of
        the last step taken. cur, prev: the values at t_a and at t_a - h_last."""
        rollback = [plans[name].instance for name in self.rollback] if depth <= SPLIT_DEPTH else []
        saved = [inst.save_state() for inst in rollback]
        start = (list(cur), list(prev))
        try:
            event_at = self._general_step(plans, t_a, t_b - t_a, cur, prev, h_last, recording)
            if event_at is None or not rollback:
                return t_b - t_a
            for inst, blob in zip(rollback, saved):
                inst.restore_state(blob)
            cur[:], prev[:] = start
        finally:
            for inst, blob in zip(rollback, saved):
                inst.free_state(blob)
        return self._split(plans, t_a, event_at, t_b, cur, prev, h_last, recording, depth + 1)

    def _split(self, plans, t_a, t_event, t_b, cur, prev, h_last, recording, depth):
        """Step from t_a to the event, then on to t_b; returns the length of the last step taken.

        The outputs of the FMUs that report events may jump at the event: right after it they are
        held, not extrapolated from their values before the jump (first order for one step)."""
        self.split_steps += 1
        h_last = self._advance(plans, t_a, t_event, cur, prev, h_last, recording, depth)
        for (name, _), slot in self._slot_map.items():
            if name in self.event_components:
                prev[slot] = cur[slot]
        return self._advance(plans, t_event, t_b, cur, prev, h_last, recording, depth)

    def _general_step(self, plans, t, h, cur, prev, h_last, recording):
        """One step of length h after one of length h_last (the hot loop's step for any pair of lengths).

        Returns the time of an event an FMU reports inside the step (the step is then incomplete:
        the FMUs after it have not stepped), or None."""
        s = self.system
        gauss_seidel = s.algorithm == "gauss-seidel"
        zoh = s.input_approximation == "zoh"
        ratio = h / h_last
        margin = SPLIT_MARGIN * s.step_size
        ordered = [plans[name] for name in self.order]
        for plan in ordered:
            inst = plan.instance
            values = plan.in_values
            for i, (slot, extrapolated, f, c) in enumerate(plan.end_terms):
                if zoh:
                    values[i] = f * cur[slot] + c
                elif gauss_seidel and not extrapolated:   # the source has stepped: mean of both ends
                    values[i] = f * 0.5 * (cur[slot] + prev[slot]) + c
                else:
                    values[i] = f * (cur[slot] + 0.5 * ratio * (cur[slot] - prev[slot])) + c
            if plan.in_terms:
                inst.set_reals(plan.in_vrs, values)
            if plan.typed_in is not None:
                self._typed_set(plan, cur)
            inst.do_step(t, h)
            if inst.terminate_flag is not None and inst.terminate_flag.value:
                self._stop_request = (self.order.index(inst.name), t + h)
            if gauss_seidel or plan.event_index >= 0:
                if plan.out_slots:
                    inst.get_reals(plan.out_vrs, plan.out_values)
                if plan.event_index >= 0 and t + margin < plan.out_values[plan.event_index] < t + h - margin:
                    return plan.out_values[plan.event_index]
            if gauss_seidel:
                for i, slot in enumerate(plan.out_slots):
                    prev[slot] = cur[slot]
                    cur[slot] = plan.out_values[i]
                if plan.typed_out is not None:
                    self._typed_get(plan)
                if plan.feedthrough:
                    self._update_feedthrough(plan, cur, prev, recording, exact=False, ratio=ratio)
        feedthrough = self._feedthrough_order(plans)
        if gauss_seidel:
            for plan in feedthrough:
                if plan.late:
                    self._update_feedthrough(plan, cur, prev, recording, exact=True)
            return None
        prev[:] = cur
        for plan in ordered:
            if plan.out_slots:
                plan.instance.get_reals(plan.out_vrs, plan.out_values)
                for i, slot in enumerate(plan.out_slots):
                    cur[slot] = plan.out_values[i]
            if plan.typed_out is not None:
                self._typed_get(plan)
        for plan in feedthrough:
            self._update_feedthrough(plan, cur, prev, recording, exact=True)
        return None

    # -- iterative coupling ---------------------------------------------------------------
    def _loop_iterative(self, plans, cur, prev, recorder, summary, wall0, first_step=0, next_record=None):
        """Each step repeated from the FMUs' saved states until the coupled outputs at its end agree.

        Iteration 0 is the explicit step. Then every input takes the midpoint (u_n + u_{n+1}) / 2 of
        its source's values at the start of the step and at its end in the latest iteration (with
        'zoh', the end value: an implicit hold), Gauss-Seidel using the values of this iteration
        where the source has stepped already."""
        s = self.system
        h, t0, n = s.step_size, s.start_time, s.steps
        ordered = [plans[name] for name in self.order]
        gauss_seidel = s.algorithm == "gauss-seidel"
        zoh = s.input_approximation == "zoh"
        connected = sorted({term[0] for plan in ordered for term in plan.in_terms})
        feedthrough = self._feedthrough_order(plans)
        scale = [abs(x) for x in cur]   # the largest magnitude of each coupled value so far
        state = self._loop_state(summary, first_step, next_record)
        for step in range(first_step, n):
            t = t0 + step * h
            recording = step + 1 == state["next_record"] or step + 1 == n
            start, before = list(cur), list(prev)
            saved = {}
            k = 0
            try:
                for plan in ordered:
                    saved[plan.instance.name] = plan.instance.save_state()
                end = None
                for iteration in range(self.max_iterations + 1):
                    if iteration:
                        for plan in ordered:
                            plan.instance.restore_state(saved[plan.instance.name])
                    new = list(start) if end is None else list(end)
                    for k, plan in enumerate(ordered):
                        self._set_iterate_inputs(plan, start, before, new, end, zoh, gauss_seidel)
                        if plan.typed_in is not None:
                            self._typed_set(plan, new)
                        plan.instance.do_step(t, h)
                        if plan.typed_out is not None:
                            self._typed_get(plan)
                        if plan.out_slots:
                            plan.instance.get_reals(plan.out_vrs, plan.out_values)
                            for i, slot in enumerate(plan.out_slots):
                                new[slot] = plan.out_values[i]
                    for plan in feedthrough:
                        self._update_feedthrough(plan, new, start, recording, exact=True)
                    for i in connected:
                        scale[i] = max(scale[i], abs(new[i]))
                    change = 0.0 if end is None else max(
                        (abs(new[i] - end[i]) / max(scale[i], 1e-300) for i in connected), default=0.0)
                    end = new
                    if iteration and change <= self.tolerance or not connected:
                        break
                else:
                    self.iterations["not_converged"] += 1
                    if self.iterations["not_converged"] == 1:
                        msg = ("coupling did not converge within %d iterations at t = %g s (change %.3g of the "
                               "values' scale, tolerance %g); the run goes on" % (self.max_iterations, t, change,
                                                                                 self.tolerance))
                        self.warnings.append(msg)
                        self.log("warning: " + msg)
            except FmuFailure as exc:
                if exc.status == 2:
                    return self._discarded(self.instances[exc.instance], t, recorder)
                return "component '%s' failed at t = %.6g s: %s" % (exc.instance, t, exc)
            finally:
                for plan in ordered:
                    if plan.instance.name in saved:
                        plan.instance.free_state(saved[plan.instance.name])
            done = iteration + 1
            it = self.iterations
            it["steps"] += 1
            it["total"] += done
            it["max"] = max(it["max"], done)
            prev[:], cur[:] = start, end
            stop = self._after_step(step, t0 + (step + 1) * h, cur, prev, recorder, summary, wall0, state)
            if stop:
                return stop
            asking = [p.instance for p in ordered if p.instance.terminate_flag is not None
                      and p.instance.terminate_flag.value]
            if asking:
                return self._terminated(asking[0], t0 + (step + 1) * h, recorder)
        return None

    @staticmethod
    def _set_iterate_inputs(plan, start, before, new, end, zoh, gauss_seidel):
        """Inputs of one FMU in one coupling iteration (see _loop_iterative)."""
        values = plan.in_values
        for k, ((slot, a, b, c), (_, extrapolated, f, _)) in enumerate(zip(plan.in_terms, plan.end_terms)):
            if end is None:                      # iteration 0: the explicit step
                known = gauss_seidel and not extrapolated
                values[k] = (a * (new[slot] if known else start[slot]) + b * (start[slot] if known else before[slot])
                             + c)
            else:
                latest = new[slot] if gauss_seidel and not extrapolated else end[slot]
                values[k] = f * (latest if zoh else 0.5 * (start[slot] + latest)) + c
        if plan.in_terms:
            plan.instance.set_reals(plan.in_vrs, values)

    def _nonfinite(self, recorder, cur, t):
        """Record the row with the bad value and describe it (signal, time, the FMU's log)."""
        recorder.record(t)
        sig = next(sig for sig, slot in self._slot_map.items() if not math.isfinite(cur[slot]))
        return ("signal %s.%s became %r at t = %.6g s; FMU log of %s: %s"
                % (sig[0], sig[1], cur[self._slot_map[sig]], t, sig[0],
                   " | ".join(self.instances[sig[0]].warnings()) or "(nothing logged)"))

    def _final_values(self):
        """Last values of every Real output in J (energies) and of every Integer output."""
        finals = {}
        for name, inst in self.instances.items():
            if not inst.alive:   # after fmi2Fatal nothing may be asked of it
                continue
            comp = self.system.components[name]
            names = [v.name for v in comp.outputs() if (v.fast and v.unit == "J") or v.type == "Integer"]
            try:
                if names:
                    finals.update({(name, n): value for n, value in zip(names, Reader(inst, names).read())})
            except FmuFailure:
                continue
        return finals


def run_system(system, out_dir, progress=None, log=print, **options):
    """Run a checked System; returns the summary dict (raises RunError if it stopped early).

    options: checkpoint_every, provenance, resume (see Master)."""
    return Master(system, out_dir, progress, log, **options).run()
