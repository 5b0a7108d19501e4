"""The fixed-step master: initialize, step in Gauss-Seidel or Jacobi order, record, report.

Inputs are handed to an FMU as one constant value per step. With
input_approximation 'midpoint' that value is the source's value at the middle of
the step: the mean of its values at both ends when the source has already stepped
(Gauss-Seidel, source first), else extrapolated from its last two values
(u_n + (u_n - u_{n-1}) / 2). Either is second-order accurate; 'zoh' holds the latest
value (first order).
"""
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

from . import checkpoint
from ..errors import RunError, UserError
from fmpy.fmi1 import FMICallException

from .fmi import FmuFailure, open_instance
from .results import CsvRecorder, SummaryBuilder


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
    in_terms: list      # (slot, weight of current value, weight of previous value)
    out_vrs: object
    out_values: object
    out_slots: list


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
        of checkpoint.read() to continue from."""
        self.system = system
        self.out_dir = Path(out_dir)
        self.progress = progress
        self.log = log
        self.checkpoint_steps = (max(1, int(round(checkpoint_every / system.step_size)))
                                 if checkpoint_every else None)
        self.provenance = provenance or {}
        self.resume = resume
        self.order = execution_order(system)
        self.instances = {}
        self.warnings = []

    # -- set-up ------------------------------------------------------------------------
    def _slots(self):
        """Slot numbers of the Real outputs read every step: connection sources and report signals."""
        s = self.system
        wanted = [c.source for c in s.connections]
        for key in ("power", "energy", "displacement"):
            if key in s.report:
                wanted.append(s.report[key])
        slots = {}
        for sig in wanted:
            if sig not in slots and s.components[sig[0]].variables[sig[1]].type == "Real":
                slots[sig] = len(slots)
        return slots

    def _plan(self, slots):
        s = self.system
        position = {n: i for i, n in enumerate(self.order)}
        plans = {}
        for name in self.order:
            inst = self.instances[name]
            conns = [c for c in s.connections if c.target[0] == name]
            terms = []
            for c in conns:
                source_first = s.algorithm == "gauss-seidel" and position[c.source[0]] < position[name]
                a, b = _weights(s.input_approximation, source_first)
                terms.append((slots[c.source], a, b))
            in_vrs, in_values = inst.real_buffers([c.target[1] for c in conns])
            outs = [sig for sig in slots if sig[0] == name]
            out_vrs, out_values = inst.real_buffers([sig[1] for sig in outs])
            plans[name] = _Plan(inst, in_vrs, in_values, terms, out_vrs, out_values, [slots[o] for o in outs])
        return plans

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
            plan.instance.exit_initialization()
            self._read_outputs(plan, cur)
            for w in plan.instance.warnings():
                self.warnings.append("%s: %s" % (name, w))
                self.log("warning: %s: %s" % (name, w))

    @staticmethod
    def _set_inputs(plan, cur, prev):
        values = plan.in_values
        for k, (slot, a, b) in enumerate(plan.in_terms):
            values[k] = a * cur[slot] + b * prev[slot]
        if plan.in_terms:
            plan.instance.set_reals(plan.in_vrs, values)

    @staticmethod
    def _read_outputs(plan, cur):
        if plan.out_slots:
            plan.instance.get_reals(plan.out_vrs, plan.out_values)
            values = plan.out_values
            for k, slot in enumerate(plan.out_slots):
                cur[slot] = values[k]

    # -- run ---------------------------------------------------------------------------
    def run(self):
        s = self.system
        self.out_dir.mkdir(parents=True, exist_ok=True)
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
            failure = self._loop(plans, cur, prev, recorder, summary, wall0, first_step, next_record)
        finally:
            t_end = recorder.last_time
            wall = time.perf_counter() - wall0 + wall_before
            finals = self._final_values() if self.instances else {}
            recorder.close(incomplete=failure)
            for inst in self.instances.values():
                inst.close()
        result = summary.finish(finals, wall, t_end, failure)
        result["warnings"] = self.warnings
        if self.resume is not None:
            result["resumed_at_s"] = self.resume[0]["time"]
        if failure is None:
            checkpoint.remove(self.out_dir)
        (self.out_dir / "summary.json").write_text(json.dumps(result, indent=2) + "\n")
        if failure:
            raise RunError(failure)
        return result

    @staticmethod
    def _fast(plan):
        """A plan's FMI functions and buffers bound into one tuple, for the step loop."""
        set_real, do_step, get_real = plan.instance.raw_functions()
        return (set_real, do_step, get_real, plan.instance.fmu.component, plan.in_vrs, len(plan.in_vrs),
                plan.in_values, plan.in_terms, plan.out_vrs, len(plan.out_vrs), plan.out_values, plan.out_slots)

    def _checkpoint(self, step, next_record, cur, prev, recorder, summary, wall):
        s = self.system
        states = {name: inst.get_state() for name, inst in self.instances.items()}
        data = {"provenance": self.provenance, "step": step, "time": s.start_time + step * s.step_size,
                "next_record": next_record, "cur": cur, "prev": prev, "summary": summary.state(),
                "csv_offset": recorder.position(), "csv_last_time": recorder.last_time, "wall_time_s": wall,
                "fmu_digests": {n: checkpoint.fmu_digest(c.fmu) for n, c in s.components.items()},
                "warnings": self.warnings}
        checkpoint.write(self.out_dir, data, states)

    def _restore(self, cur, prev, recorder, summary):
        """Put the FMUs and the master back to a checkpoint; returns (step, next_record, wall so far)."""
        data, states = self.resume
        checkpoint.check_fmus(self.out_dir, data, self.system)
        for name, inst in self.instances.items():
            try:
                inst.set_state(states[name])
            except (FmuFailure, KeyError) as exc:
                raise UserError(self.out_dir / checkpoint.FILE, 0, "fmu_states.%s" % name,
                                "the state cannot be restored: %s" % exc) from None
        cur[:], prev[:] = data["cur"], data["prev"]
        summary.restore(data["summary"])
        self.warnings = list(data["warnings"])
        recorder.open(self.instances, resume_at=(data["csv_offset"], data["csv_last_time"]))
        return data["step"], data["next_record"], data["wall_time_s"]

    def _loop(self, plans, cur, prev, recorder, summary, wall0, first_step=0, next_record=None):
        """Step from first_step to the stop time; returns None, or why the run stopped early."""
        s = self.system
        h, t0, n = s.step_size, s.start_time, s.steps
        every = max(1, int(round(s.record_interval / h)))
        ordered = [plans[name] for name in self.order]
        fast = [self._fast(plan) for plan in ordered]
        gauss_seidel = s.algorithm == "gauss-seidel"
        sample = summary.sample if summary.active else None
        next_record = next_record or every
        next_checkpoint = self.checkpoint_steps and (first_step // self.checkpoint_steps + 1) * self.checkpoint_steps
        next_report = time.perf_counter() + 2.0
        for step in range(first_step, n):
            t = t0 + step * h
            k = 0
            try:
                # Gauss-Seidel: each FMU steps with the newest outputs of those before it.
                # Jacobi: the outputs are read only once every FMU has stepped, so all step
                # with the values at the start of the step.
                for k, (set_real, do_step, get_real, comp, in_vrs, n_in, in_values, terms,
                        out_vrs, n_out, out_values, out_slots) in enumerate(fast):
                    if n_in:
                        for i, (slot, a, b) in enumerate(terms):
                            in_values[i] = a * cur[slot] + b * prev[slot]
                        status = set_real(comp, in_vrs, n_in, in_values)
                        if status > 1:
                            raise FMICallException("fmi2SetReal", status)
                    status = do_step(comp, t, h, 1)
                    if status > 1:
                        raise FMICallException("fmi2DoStep", status)
                    if gauss_seidel and n_out:
                        status = get_real(comp, out_vrs, n_out, out_values)
                        if status > 1:
                            raise FMICallException("fmi2GetReal", status)
                        for i, slot in enumerate(out_slots):
                            prev[slot] = cur[slot]
                            cur[slot] = out_values[i]
                        total = sum(out_values)
                        if total - total != 0.0:  # NaN or Inf: stop before it reaches another FMU
                            break
                if not gauss_seidel:
                    prev[:] = cur
                    for k, (_, _, get_real, comp, _, _, _, _, out_vrs, n_out, out_values, out_slots) in enumerate(fast):
                        if n_out:
                            status = get_real(comp, out_vrs, n_out, out_values)
                            if status > 1:
                                raise FMICallException("fmi2GetReal", status)
                            for i, slot in enumerate(out_slots):
                                cur[slot] = out_values[i]
            except FMICallException as exc:
                inst = ordered[k].instance
                return "component '%s' failed at t = %.6g s: %s" % (
                    inst.name, t, FmuFailure(inst.name, exc.function, exc.status, inst.failure_log(exc.status)))
            t_next = t0 + (step + 1) * h
            total = sum(cur)
            if total - total != 0.0:
                return self._nonfinite(recorder, cur, t_next)
            if sample is not None:
                sample(t_next, cur)
            if step + 1 == next_record or step + 1 == n:
                next_record += every
                bad = recorder.record(t_next)
                if bad:
                    return "signal %s became %r at t = %.6g s" % (bad[0], bad[1], t_next)
                if self.progress is not None:
                    now = time.perf_counter()
                    if now >= next_report:
                        self.progress(t_next, s.start_time, s.stop_time, now - wall0)
                        next_report = now + 2.0
            if next_checkpoint and step + 1 == next_checkpoint and step + 1 < n:
                next_checkpoint += self.checkpoint_steps
                self._checkpoint(step + 1, next_record, cur, prev, recorder, summary,
                                 time.perf_counter() - wall0 + self._wall_before)
        return None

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
            reals = [v.name for v in comp.outputs() if v.type == "Real" and v.unit == "J"]
            ints = [v.name for v in comp.outputs() if v.type == "Integer"]
            try:
                if reals:
                    vrs, vals = inst.real_buffers(reals)
                    inst.get_reals(vrs, vals)
                    finals.update({(name, r): vals[i] for i, r in enumerate(reals)})
                if ints:
                    vrs, vals = inst.integer_buffers(ints)
                    inst.get_integers(vrs, vals)
                    finals.update({(name, r): vals[i] for i, r in enumerate(ints)})
            except FmuFailure:
                continue
        return finals


def run_system(system, out_dir, progress=None, log=print, **options):
    """Run a checked System; returns the summary dict (raises RunError if it stopped early).

    options: checkpoint_every, provenance, resume (see Master)."""
    return Master(system, out_dir, progress, log, **options).run()
