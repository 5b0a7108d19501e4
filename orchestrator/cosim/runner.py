"""A run of one System: the kernel stepped to the stop time, with recording, summary and checkpoints.

In memory by default (the Python API); with an output folder the run holds the folder's lock and
streams DIR/results.csv, writes DIR/summary.json and, when asked, DIR/checkpoint.json. SIGINT and
SIGTERM stop it at a step boundary only where the caller asks (the CLI): library code takes over
no process.
"""

from __future__ import annotations

import json
import logging
import math
import os
import signal
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import Interrupted, RunError, UserError
from . import checkpoint, compiled, introspect, outdir, stepguard
from .absorption import system_absorption_limit
from .fmi import FmuFailure, Instance, Reader
from .kernel import Kernel, StepDiscarded, StepFailed, failed_call
from .outdir import write_atomic
from .results import CsvRecorder, MemoryRecorder, Rows, SummaryBuilder, WriteFailure
from .system import System
from .types import from_json, to_json

LOG = logging.getLogger(__name__)

#: What the step loop returns when an FMU asked to stop (fmi2Discard, terminateSimulation): not a failure.
STOPPED = "stopped"
#: a signal beyond this magnitude [SI] means the run diverged (the world's yearly energy use is 6e20 J)
MAX_MAGNITUDE = 1e30
#: the step loops a run may take (Runner(kernel=...)): the compiled one where the system allows it, or either
KERNELS = ("auto", "compiled", "python")
#: the environment variable that sets the step loop of runs that do not say (a study's on its workers too)
KERNEL_ENV = "WEC_FMU_KERNEL"
#: the two sides of a connection's books may differ by this fraction of its work (the step's truncation)
BOOKS_MISMATCH = 0.01

Progress = Callable[[float, float, float, float], None]


class Runner:
    """Runs one System to its stop time (or to where it must stop)."""

    def __init__(
        self,
        system: System,
        out_dir: str | Path | None = None,
        progress: Progress | None = None,
        warn: Callable[[str], None] = LOG.warning,
        checkpoint_every: float | None = None,
        provenance: dict | None = None,
        resume: tuple | None = None,
        memory: bool = False,
        handle_signals: bool = False,
        kernel: str | None = None,
    ):
        """out_dir: the folder for results.csv and summary.json (None: nothing written); progress: called as
        progress(t, t_start, t_stop, wall) at most every 2 s; checkpoint_every: simulated seconds between
        checkpoints (needs out_dir); provenance: how the system was loaded (file, overrides, options), stored in
        checkpoints; resume: (data, states) of checkpoint.read() to continue from; memory: keep every row in
        memory (self.memory); handle_signals: SIGINT and SIGTERM stop the run at a step boundary; kernel: the step
        loop, "auto" (the compiled loop where the system allows it, else the Python kernel), "compiled" (or a
        UserError saying why not) or "python"; None: $WEC_FMU_KERNEL, else "auto" (studies' runs take it too)."""
        kernel = kernel or os.environ.get(KERNEL_ENV) or "auto"
        if kernel not in KERNELS:
            raise UserError(
                "kernel", 0, repr(kernel), "give one of %s (or leave %s unset)" % (", ".join(KERNELS), KERNEL_ENV)
            )
        if (checkpoint_every or resume) and out_dir is None:
            raise ValueError("checkpoints and resuming need an output folder")
        self.system = system
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.progress = progress
        self.warn = warn
        self.checkpoint_steps = max(1, int(round(checkpoint_every / system.step_size))) if checkpoint_every else None
        self.provenance = provenance or system.provenance
        self.system_digest = checkpoint.system_digest(self.provenance) if checkpoint_every else None
        self.resume = resume
        self.handle_signals = handle_signals
        self.kernel = Kernel(system, warn)
        self.rows = Rows(system)
        self.csv = CsvRecorder(self.out_dir / "results.csv", self.rows, system.start_time) if self.out_dir else None
        self.memory = MemoryRecorder(self.rows, system.start_time) if memory else None
        self.recorders = [r for r in (self.csv, self.memory) if r is not None]
        self.stopped_by: dict | None = None  # who stopped the run early, when and why
        self.interrupt: dict[str, Any] = {"signum": None}  # set by SIGINT/SIGTERM (outdir.stop_on_signals)
        self.kernel_option = kernel
        self.loop_kind = "python"  # the loop that ran: "compiled" or "python" (and why, kernel_note)
        self.kernel_note: str | None = None
        self._wall_before = 0.0

    def record(self, t: float) -> tuple[str, Any] | None:
        """A row at time t into every recorder; returns (signal, value) of a non-finite value, else None."""
        values, bad = self.rows.read()
        self._write_row(t, values)
        return bad

    def _write_row(self, t: float, values: list) -> None:
        for recorder in self.recorders:
            recorder.write(t, values)
        self._summary.sample_row(t, values)
        self._t_recorded = t

    def run(self) -> dict:
        """Run; returns the summary (raises RunError, or Interrupted, if the run stopped early)."""
        if self.out_dir is None:
            return self._run()
        with outdir.locked(self.out_dir, outdir.command_line()):
            if not self.handle_signals:
                return self._run()
            with outdir.stop_on_signals(self.interrupt):
                return self._run()

    def _run(self) -> dict:
        s = self.system
        kernel = self.kernel
        summary = SummaryBuilder(s, kernel.slots)
        self._summary = summary
        self._t_recorded = s.start_time
        wall0 = time.perf_counter()
        failure = None
        first_step, next_record = 0, None
        try:
            try:
                kernel.initialize()
            except FmuFailure as exc:
                raise UserError(s.path, 0, "initialization", str(exc)) from None
            self.rows.prepare(kernel.instances)
            self._initialization_s = time.perf_counter() - wall0
            if self.resume is None:
                summary.books_start = self._stored_energies()
                if self.csv is not None:
                    self.csv.open()
                self.record(s.start_time)
                summary.sample(s.start_time, kernel.cur)
            else:
                first_step, next_record, self._wall_before = self._restore(summary)
            failure = self._loop(summary, wall0, first_step, next_record)
            if failure == STOPPED:
                failure = None
            if failure is None:
                failure = self._beyond_absorption(summary)
        except WriteFailure as exc:
            failure = str(exc)
        finally:
            t_end = self.csv.last_time if self.csv is not None else self._t_recorded
            wall = time.perf_counter() - wall0 + self._wall_before
            finals = kernel.final_values() if kernel.instances else {}
            if self.csv is not None:
                self.csv.close(incomplete=failure)
            kernel.close()
        return self._finish(summary, finals, wall, t_end, failure)

    def _finish(self, summary: SummaryBuilder, finals: dict, wall: float, t_end: float, failure: str | None) -> dict:
        kernel = self.kernel
        result = summary.finish(finals, wall, t_end, failure)
        result["initialization_s"] = round(getattr(self, "_initialization_s", wall), 4)  # of wall_time_s
        result["kernel"] = self.loop_kind
        if self.kernel_note and self.kernel_option == "auto":
            result["kernel_note"] = self.kernel_note
        result["coupling"] = self.system.coupling
        result["feedthrough"] = self.system.feedthrough
        result["events"] = {
            "split": self.system.events == "split",
            "reported_by": list(kernel.event_components),
            "steps_split": kernel.split_steps,
        }
        if self.system.coupling == "iterative":
            it = kernel.iterations
            result["coupling_iterations"] = {
                "tolerance": self.system.coupling_tolerance,
                "max_allowed": self.system.max_iterations,
                "steps": it["steps"],
                "mean_per_step": round(it["total"] / it["steps"], 3) if it["steps"] else None,
                "max_per_step": it["max"],
                "steps_not_converged": it["not_converged"],
            }
        result["warnings"] = kernel.warnings + self._book_warnings(result.get("energy_books"))
        if self.stopped_by is not None:
            result["stopped_by"] = self.stopped_by
        if self.resume is not None:
            result["resumed_at_s"] = self.resume[0]["time"]
        signum = self.interrupt.get("signum")
        if signum is not None and failure:
            result["signal"] = signal.Signals(signum).name
            result["checkpoint"] = self.interrupt.get("checkpoint")
        elif signum is not None:  # after the last step, while the run closed: complete, and the signal still honoured
            result["signal"] = signal.Signals(signum).name
            result["signal_after_last_step"] = True
        if self.out_dir is not None:
            if failure is None:
                checkpoint.remove(self.out_dir)
            try:
                write_atomic(self.out_dir / "summary.json", json.dumps(result, indent=2) + "\n")
            except OSError as exc:
                raise RunError(
                    "%s; and summary.json could not be written: %s" % (failure or "the run finished", exc.strerror)
                ) from None
        self.summary = result
        if signum is not None:  # the caller stops as after any signal (the CLI exits with 128 + its number)
            raise Interrupted(
                failure or "%s after the last step: the run is complete, every row recorded" % result["signal"],
                signum,
                complete=not failure,
            )
        if failure:
            raise RunError(failure)
        return result

    def _stored_energies(self) -> dict[str, float]:
        """{"comp.var": J} of the energies the FMUs with energy books store, now (at the start)."""
        values = {}
        for name, comp in self.system.components.items():
            if comp.energy_books and comp.energy_books["stored"]:
                read = Reader(self.kernel.instances[name], comp.energy_books["stored"]).read()
                values.update({"%s.%s" % (name, v): x for v, x in zip(comp.energy_books["stored"], read)})
        return values

    # -- the step loop ---------------------------------------------------------------------
    def _loop(self, summary: SummaryBuilder, wall0: float, first_step: int, next_record: int | None) -> str | None:
        """Step from first_step to the stop time; returns None, or why the run stopped early."""
        s = self.system
        kernel = self.kernel
        every = max(1, int(round(s.record_interval / s.step_size)))
        state: dict[str, Any] = {
            "every": every,
            "next_record": next_record or every,
            "next_report": time.perf_counter() + 2.0,
            "sample": summary.sample if summary.active else None,
            "next_checkpoint": self.checkpoint_steps
            and (first_step // self.checkpoint_steps + 1) * self.checkpoint_steps,
        }
        why = compiled.unavailable(kernel, self.kernel_option)
        if why is None:
            self.loop_kind = "compiled"
            return self._compiled_loop(summary, wall0, first_step, state)
        if self.kernel_option == "compiled":
            raise UserError("kernel", 0, "compiled", "the compiled loop cannot run %s: %s" % (s.name, why))
        self.kernel_note = why
        return self._python_steps(first_step, summary, wall0, state)

    def _python_steps(
        self, first_step: int, summary: SummaryBuilder, wall0: float, state: dict, until_regular: bool = False
    ) -> str | None:
        """The Python kernel's steps from first_step to the stop time (until_regular: until a step of the regular
        length comes next, kernel.h_last None); state["step"]: the next step to take. None, or why it stopped."""
        s, kernel = self.system, self.kernel
        h, t0, n = s.step_size, s.start_time, s.steps
        advance, cur, sample, interrupt = kernel.advance, kernel.cur, state["sample"], self.interrupt
        for step in range(first_step, n):
            state["step"] = step + 1
            recording = step + 1 == state["next_record"] or step + 1 == n
            try:
                advance(step, recording)
            except StepDiscarded as exc:
                return self._discarded(exc.instance, exc.time)
            except StepFailed as exc:
                return str(exc)
            t_next = t0 + (step + 1) * h
            total = sum(cur)
            if total - total != 0.0 or abs(total) > MAX_MAGNITUDE:  # NaN, Inf, or a run that diverged
                return self._nonfinite(t_next)
            if sample is not None:
                sample(t_next, cur)
            if recording or interrupt["signum"] is not None or step + 1 == state["next_checkpoint"]:
                stop = self._after_step(step, t_next, summary, wall0, state)
                if stop:
                    return stop
            if kernel.stop_request is not None:
                return self._terminated(*kernel.stop_request)
            if until_regular and kernel.h_last is None:
                break
        return None

    def _compiled_loop(self, summary: SummaryBuilder, wall0: float, first_step: int, state: dict) -> str | None:
        """_loop's steps in the compiled loop (compiled.CompiledLoop), a chunk at a time: between chunks the rows
        are written, the samples taken, and signals, progress and checkpoints seen to, as after each step of the
        Python loop (a signal is seen at the end of its chunk, some hundredths of a second later)."""
        kernel = self.kernel
        sample = state["sample"]
        state["step"] = first_step
        if kernel.h_last is not None:  # resumed right after a split step: the steps that follow in Python
            stop = self._python_steps(first_step, summary, wall0, state, until_regular=True)
            if stop:
                return stop
        loop = compiled.CompiledLoop(
            kernel, state["every"], state["next_record"], state["step"], sample is not None, MAX_MAGNITUDE
        )
        try:
            return self._compiled_chunks(loop, summary, wall0, state)
        finally:
            loop.close()

    def _compiled_chunks(
        self, loop: compiled.CompiledLoop, summary: SummaryBuilder, wall0: float, state: dict
    ) -> str | None:
        s, kernel = self.system, self.kernel
        h, t0, n = s.step_size, s.start_time, s.steps
        sample = state["sample"]
        while loop.step < n:
            code = loop.run(min(n, state["next_checkpoint"] or n))
            while code == compiled.CALL_FAILED:  # a doStep discarded that reached the end of the step all the same
                k, function, status = loop.failure()
                inst = kernel.plans[kernel.order[k]].instance
                t_next = t0 + (loop.step + 1) * h
                if not (function == 1 and status == 2 and inst.completed_to(t_next)):
                    break
                kernel.stop_request = (inst, t_next)
                code = loop.finish_step(k + 1)
            loop.sync()
            if sample is not None:  # (after the samples the Python kernel's steps kept, if any)
                summary.flush()
                summary.sample_block(*loop.take_samples())
            stop = self._write_rows(loop)
            if stop:
                return stop
            state["next_record"] = loop.next_record
            t_done = t0 + loop.step * h
            if code == compiled.CALL_FAILED:
                k, function, status = loop.failure()
                exc = failed_call(kernel.plans[kernel.order[k]].instance, function, status, t_done)
                return self._discarded(exc.instance, exc.time) if isinstance(exc, StepDiscarded) else str(exc)
            if code == compiled.NOT_FINITE:
                return self._nonfinite(t_done)
            if code == compiled.EVENT:  # the step is put back: the Python kernel splits it, then goes on until a
                stop = self._python_steps(loop.step, summary, wall0, state, until_regular=True)  # regular step
                if stop:
                    return stop
                loop.go_on(state["step"], state["next_record"])
                continue
            if code == compiled.TERMINATE:
                kernel.stop_request = (kernel.plans[kernel.order[loop.terminated_by()]].instance, t_done)
            self._report_progress(t_done, wall0, state)
            if self.interrupt["signum"] is not None or loop.step == state["next_checkpoint"]:
                stop = self._checkpoint_or_stop(loop.step - 1, t_done, summary, wall0, state)
                if stop:
                    return stop
            if kernel.stop_request is not None:
                return self._terminated(*kernel.stop_request)
        return None

    def _write_rows(self, loop: compiled.CompiledLoop) -> str | None:
        """The compiled loop's rows into every recorder and the summary's fit, up to the first with a value that is
        not finite (then why the run stops), as record() writes them one by one; the loop's rows emptied."""
        n = loop.n_rows
        if not n:
            return None
        bad = loop.first_bad_row()
        count = n if bad is None else bad + 1
        times, values = loop.row_block(count)
        t_last = float(times[-1])
        if self.csv is not None:
            self.csv.write_text(loop.row_text(count), t_last)
        if self.memory is not None:
            self.memory.write_reals(loop.row_values(count))
        self._summary.flush()
        self._summary.fit_block(times, values)
        self._t_recorded = t_last
        last = values[-1].tolist()
        loop.clear_rows()
        if bad is None:
            return None
        k, value = next((k, v) for k, v in enumerate(last) if not math.isfinite(v))
        return "signal %s became %r at t = %.6g s" % (self.rows.signals[k], value, t_last)

    def _report_progress(self, t: float, wall0: float, state: dict) -> None:
        if self.progress is not None:
            now = time.perf_counter()
            if now >= state["next_report"]:
                self.progress(t, self.system.start_time, self.system.stop_time, now - wall0)
                state["next_report"] = now + 2.0

    def _after_step(self, step: int, t_next: float, summary: SummaryBuilder, wall0: float, state: dict) -> str | None:
        """Recording, progress and checkpoints after a macro step where one falls due or a signal came; returns
        why the run stops, or None. After SIGINT or SIGTERM (outdir.stop_on_signals) the step is complete: its
        row is written when one falls due, a checkpoint when checkpoints are on, and the run stops."""
        s = self.system
        if step + 1 == state["next_record"] or step + 1 == s.steps:
            state["next_record"] += state["every"]
            bad = self.record(t_next)
            if bad:
                return "signal %s became %r at t = %.6g s" % (bad[0], bad[1], t_next)
            self._report_progress(t_next, wall0, state)
        return self._checkpoint_or_stop(step, t_next, summary, wall0, state)

    def _checkpoint_or_stop(
        self, step: int, t_next: float, summary: SummaryBuilder, wall0: float, state: dict
    ) -> str | None:
        """After step `step`: a checkpoint when one falls due or a signal came (checkpoints on); why the run stops
        after a signal, or None."""
        s = self.system
        signum = self.interrupt["signum"]
        due = state["next_checkpoint"] and step + 1 == state["next_checkpoint"]
        if (due or signum is not None and self.checkpoint_steps) and step + 1 < s.steps:
            if due:
                state["next_checkpoint"] += self.checkpoint_steps
            self._checkpoint(step + 1, state["next_record"], summary, time.perf_counter() - wall0 + self._wall_before)
            if signum is not None and self.out_dir is not None:
                self.interrupt["checkpoint"] = str(self.out_dir / checkpoint.FILE)
        if signum is not None:
            return "interrupted by %s at t = %.6g s (step boundary)" % (signal.Signals(signum).name, t_next)
        return None

    def _nonfinite(self, t: float) -> str:
        """Record the row with the bad value and describe it (signal, time, the FMU's log): the first signal that is
        not finite, else the largest (beyond MAX_MAGNITUDE, or finite values whose sum overflows)."""
        self.record(t)
        kernel = self.kernel
        cur = kernel.cur
        bad = [sig for sig, slot in kernel.slots.items() if not cur[slot] - cur[slot] == 0.0]
        sig = bad[0] if bad else max(kernel.slots, key=lambda k: abs(cur[kernel.slots[k]]))
        value = cur[kernel.slots[sig]]
        return "signal %s.%s became %r at t = %.6g s%s; FMU log of %s: %s" % (
            sig[0],
            sig[1],
            value,
            t,
            ""
            if bad
            else ": the run diverged (no quantity of a wave-energy converter in SI units comes near %g; a coupling "
            "too stiff for the step, or an unstable spring, grows without bound)" % MAX_MAGNITUDE,
            sig[0],
            " | ".join(kernel.instances[sig[0]].warnings()) or "(nothing logged)",
        )

    def _book_warnings(self, books: dict | None) -> list[str]:
        """A warning per connection whose two sides' books differ by more than BOOKS_MISMATCH of the work across it
        (a PTO counting energy the device did not give it), with the step that keeps the coupling accurate."""
        warnings = []
        steps = None
        for pair in (books or {}).get("connections", []):
            relative = pair["relative_mismatch"]
            if relative is None or abs(relative) <= BOOKS_MISMATCH:
                continue
            if steps is None:
                steps = stepguard.accurate_steps(self.system)
            a, b = pair["between"]
            step = steps.get(a) or steps.get(b)
            warnings.append(
                "energy books of %s and %s: the work %s did on %s is %.4g J by %s's books and %.4g J by %s's, %.2g %% "
                "of the largest work in the books apart: the coupling is too stiff for the step %g s%s"
                % (
                    a,
                    b,
                    a,
                    b,
                    -pair["work_on_J"][a],
                    a,
                    pair["work_on_J"][b],
                    b,
                    100 * abs(relative),
                    self.system.step_size,
                    "; it stays accurate below about %.3g s (c dt below a third of the joint's inertia)" % step
                    if step
                    else "; shorten the step, or use coupling: iterative",
                )
            )
        return warnings

    def _beyond_absorption(self, summary: SummaryBuilder) -> str | None:
        """Why the run failed when its mean power exceeds what its bodies can absorb from the sea of its wave FMUs
        (cosim.absorption): it diverged; else None."""
        power = summary.mean_power()
        if power is None or not power[0] > 0.0:
            return None
        limit = system_absorption_limit(
            self.system.components, lambda comp, tag: introspect.fmu_annotation(comp.fmu, tag)
        )
        if limit is None or power[0] <= limit:
            return None
        return (
            "the mean power %.4g W exceeds the %.4g W the bodies can absorb from this sea (3 lambda / 2 pi of its "
            "energy flux, at any depth): the run diverged; a PTO or a coupling too stiff for the step %g s does "
            "this: shorten the step or soften the PTO" % (power[0], limit, self.system.step_size)
        )

    # -- an FMU that asks to stop -----------------------------------------------------------
    def _discarded(self, instance: Instance, t: float) -> str:
        """Discard from doStep: the step from t did not complete. With an error in the FMU's log (our FMUs refusing
        a non-finite input or a step they cannot take) the run failed at t; without one the FMU stopped the run,
        which ends cleanly at t."""
        told = [" ".join(m.split()) for m in instance.failure_log(2) if m and m.strip()]
        errors = [m for m in told if m.startswith(("[error]", "[fatal]"))]
        self.stopped_by = {
            "component": instance.name,
            "at_s": t,
            "reason": "%s returned %sDiscard for the step from t = %.6g s%s"
            % (instance.RAW_NAMES[1], instance.PREFIX, t, "; FMU log: " + " | ".join(told[-3:]) if told else ""),
        }
        if self._t_recorded < t - 1e-12 * max(1.0, abs(t)):
            self.record(t)
        if errors:
            return "component '%s' refused the step from t = %.6g s (%sDiscard): %s" % (
                instance.name,
                t,
                instance.PREFIX,
                " | ".join(errors[-3:]),
            )
        return STOPPED

    def _terminated(self, instance: Instance, t: float) -> str:
        """FMI 3.0 terminateSimulation from doStep: the step completed; the run ends cleanly at its end."""
        self.stopped_by = {
            "component": instance.name,
            "at_s": t,
            "reason": (
                "fmi3DoStep set terminateSimulation in the step to t = %.6g s" % t
                if instance.PREFIX == "fmi3"
                else "fmi2DoStep returned fmi2Discard after "
                "completing the step to t = %.6g s (its last successful time)" % t
            ),
        }
        if self._t_recorded < t - 1e-12 * max(1.0, abs(t)):
            self.record(t)
        return STOPPED

    # -- checkpoints -------------------------------------------------------------------------
    def _checkpoint(self, step: int, next_record: int, summary: SummaryBuilder, wall: float) -> None:
        s = self.system
        kernel = self.kernel
        assert self.out_dir is not None and self.csv is not None
        states = {name: inst.get_state() for name, inst in kernel.instances.items()}
        data = {
            "provenance": self.provenance,
            "step": step,
            "time": s.start_time + step * s.step_size,
            "next_record": next_record,
            "cur": kernel.cur,
            "prev": kernel.prev,
            "summary": summary.state(),
            "csv_offset": self.csv.position(),
            "csv_last_time": self.csv.last_time,
            "wall_time_s": wall,
            "fmu_digests": {n: checkpoint.fmu_digest(c.fmu) for n, c in s.components.items()},
            "system_digest": self.system_digest,
            "warnings": kernel.warnings,
            "iterations": kernel.iterations,
            "h_last": kernel.h_last,
            "split_steps": kernel.split_steps,
            "held": [[c, v, to_json(value)] for (c, v), value in kernel.held.items()],
        }
        checkpoint.write(self.out_dir, data, states)

    def _restore(self, summary: SummaryBuilder) -> tuple[int, int, float]:
        """Put the FMUs and the kernel back to a checkpoint; returns (step, next_record, wall so far)."""
        assert self.out_dir is not None and self.csv is not None and self.resume is not None
        data, states = self.resume
        kernel = self.kernel
        checkpoint.check(self.out_dir, data, self.system, len(kernel.cur), self.csv.path, self.csv.header())
        checkpoint.check_fmus(self.out_dir, data, self.system)
        for name, inst in kernel.instances.items():
            try:
                inst.set_state(states[name])
            except (FmuFailure, KeyError) as exc:
                raise UserError(
                    self.out_dir / checkpoint.FILE, 0, "fmu_states.%s" % name, "the state cannot be restored: %s" % exc
                ) from None
            checkpoint.check_parameters(self.out_dir, self.system.components[name], inst)
        kernel.cur[:], kernel.prev[:] = [float(x) for x in data["cur"]], [float(x) for x in data["prev"]]
        try:
            summary.restore(data["summary"])
            kernel.held = {(c, v): from_json(value) for c, v, value in data["held"]}
        except (KeyError, TypeError, ValueError) as exc:
            raise UserError(
                self.out_dir / checkpoint.FILE,
                0,
                "summary/held",
                "damaged (%s); start the run again without --resume" % exc,
            ) from None
        kernel.warnings = list(data["warnings"])
        kernel.iterations = dict(data["iterations"])
        kernel.h_last, kernel.split_steps = data["h_last"], data["split_steps"]
        kernel.rescale()
        self.csv.open(resume_at=(data["csv_offset"], data["csv_last_time"]))
        self._t_recorded = data["csv_last_time"]
        return data["step"], data["next_record"], data["wall_time_s"]


def run_system(
    system: System,
    out_dir: str | Path | None = None,
    progress: Progress | None = None,
    warn: Callable[[str], None] = LOG.warning,
    **options: Any,
) -> dict:
    """Run a checked System; returns the summary dict (raises RunError if it stopped early).

    options: checkpoint_every, provenance, resume, memory, handle_signals (see Runner)."""
    return Runner(system, out_dir, progress, warn, **options).run()
