"""The kernel's fixed-step loop compiled (loop.c): the FMUs called through their own C function pointers, with no
Python between set, doStep and get, the recorded rows and the summary's samples kept in buffers for Python to
write out in bulk.

Why C through ctypes: the loop is a few hundred lines over function pointers the FMUs already export; ctypes (in
the standard library) loads it and hands it the pointers fmpy has resolved, and the C compiler the C FMUs need
builds it (once per version of loop.c, into a cache folder). Cython or cffi would add a build dependency for no
gain here. The plan (who is stepped when, each input's weights, the feedthrough order) is the Python kernel's
(kernel.Kernel: its plans, _pass_tuples, _feedthrough_order, _late): this module hands it over, it does not make
its own.

What the compiled loop runs: an explicit coupling (Gauss-Seidel or Jacobi, any input approximation, feedthrough
or not) whose connections and recorded signals are all Real scalars, in steps of the regular length. A step in
which an FMU reports an event is put back (the FMUs' states saved before each step, as the Python kernel saves
them) and handed to the Python kernel, which splits it at the event and takes the steps of other lengths that
follow; the compiled loop goes on from there. Iterative coupling and typed connections run in the Python kernel;
`unavailable` says why.
"""

from __future__ import annotations

import ctypes
import hashlib
import logging
import os
import shutil
import subprocess
import tempfile
from ctypes import POINTER, Structure, c_double, c_int, c_long, c_uint, c_void_p
from pathlib import Path

from . import introspect

LOG = logging.getLogger(__name__)

SOURCE = Path(__file__).with_name("loop.c")
SHORTEST = Path(__file__).with_name("shortest.cc")
#: the environment variable naming the folder of the compiled loop (default: ~/.cache/wec-fmu)
CACHE_ENV = "WEC_FMU_LOOP_CACHE"
#: what wec_run returns (loop.c)
DONE, CALL_FAILED, NOT_FINITE, TERMINATE, ROWS_FULL, EVENT = range(6)
#: the steps of one call of the loop at most (its buffers' size); between calls Python writes the rows out, takes
#: the samples, and looks for signals, progress and checkpoints
MAX_CHUNK = 65536
#: steps between two saves of the FMU states of our C FMUs for a step split at an event (a step with an event puts
#: them back by taking the steps since the save again; others' FMUs are saved every step, as the Python kernel does)
SAVE_EVERY = 64
#: the wall time [s] a call of the loop aims at (the chunk grows from 64 steps until a call takes this long)
CHUNK_SECONDS = 0.05


class _Component(Structure):
    _fields_ = [
        ("fmi3", c_int),
        ("set_real", c_void_p),
        ("do_step", c_void_p),
        ("get_real", c_void_p),
        ("instance", c_void_p),
        ("n_in", c_int),
        ("in_vrs", POINTER(c_uint)),
        ("in_values", POINTER(c_double)),
        ("term_slot", POINTER(c_int)),
        ("term_a", POINTER(c_double)),
        ("term_b", POINTER(c_double)),
        ("term_c", POINTER(c_double)),
        ("link_before", POINTER(c_int)),
        ("link_factor", POINTER(c_double)),
        ("link_offset", POINTER(c_double)),
        ("n_out", c_int),
        ("out_vrs", POINTER(c_uint)),
        ("out_values", POINTER(c_double)),
        ("out_slots", POINTER(c_int)),
        ("feedthrough", c_int),
        ("n_ft", c_int),
        ("ft_vrs", POINTER(c_uint)),
        ("ft_values", POINTER(c_double)),
        ("ft_slots", POINTER(c_int)),
        ("ft_recorded", c_int),
        ("n_rec", c_int),
        ("rec_vrs", POINTER(c_uint)),
        ("rec_values", POINTER(c_double)),
        ("rec_columns", POINTER(c_int)),
        ("n_irec", c_int),
        ("get_integer", c_void_p),
        ("irec_vrs", POINTER(c_uint)),
        ("irec_values", POINTER(c_int)),
        ("irec_columns", POINTER(c_int)),
        ("event_index", c_int),
        ("rollback", c_int),
        ("get_state", c_void_p),
        ("set_state", c_void_p),
        ("free_state", c_void_p),
        ("keep_state", c_int),
        ("kept", c_void_p),
    ]


class _Loop(Structure):
    _fields_ = [
        ("n_components", c_int),
        ("components", POINTER(_Component)),
        ("gauss_seidel", c_int),
        ("n_ft_order", c_int),
        ("ft_order", POINTER(c_int)),
        ("n_late", c_int),
        ("late", POINTER(c_int)),
        ("n_slots", c_int),
        ("cur", POINTER(c_double)),
        ("prev", POINTER(c_double)),
        ("t0", c_double),
        ("h", c_double),
        ("max_magnitude", c_double),
        ("n_steps", c_long),
        ("every", c_long),
        ("step", c_long),
        ("next_record", c_long),
        ("n_columns", c_int),
        ("integer_columns", POINTER(c_int)),
        ("n_slot_columns", c_int),
        ("slot_column_slots", POINTER(c_int)),
        ("slot_column_columns", POINTER(c_int)),
        ("rows", POINTER(c_double)),
        ("max_rows", c_long),
        ("n_rows", c_long),
        ("sampling", c_int),
        ("samples", POINTER(c_double)),
        ("n_samples", c_long),
        ("terminate", c_int),
        ("events", c_int),
        ("margin", c_double),
        ("start_cur", POINTER(c_double)),
        ("start_prev", POINTER(c_double)),
        ("event_time", c_double),
        ("save_every", c_int),
        ("saved_step", c_long),
        ("saved_next_record", c_long),
        ("fail_component", c_int),
        ("fail_call", c_int),
        ("fail_status", c_int),
    ]


def cache_folder() -> Path:
    """Where the compiled loop is kept: $WEC_FMU_LOOP_CACHE, else $XDG_CACHE_HOME/wec-fmu, else ~/.cache/wec-fmu."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "wec-fmu"


_library: list = []  # the loaded library, or the reason it could not be built (once per process)


def library():
    """The compiled loop (ctypes.CDLL), built on first use; a str saying why not when it cannot be built."""
    if _library:
        return _library[0]
    _library.append(_load())
    return _library[0]


def _load():
    from ..ctarget.build import fmi_headers

    digest = hashlib.sha256(SOURCE.read_bytes() + SHORTEST.read_bytes() + str(fmi_headers()).encode()).hexdigest()
    folder = cache_folder()
    built = [folder / ("loop-%s%s.so" % (digest[:16], kind)) for kind in ("-shortest", "")]
    target = next((path for path in built if path.is_file()), None)
    if target is None:
        compiler = next((c for c in ("cc", "gcc", "clang") if shutil.which(c)), None)
        if compiler is None:
            return "no C compiler on PATH (cc, gcc or clang) to build the compiled loop"
        try:
            folder.mkdir(parents=True, exist_ok=True)
            target, why = _build(compiler, built)
        except OSError as exc:
            return "cannot build the compiled loop in %s: %s" % (folder, exc.strerror or exc)
        if target is None:
            return why
    lib = ctypes.CDLL(str(target))  # (the loop releases the GIL: the FMUs take it if they need it)
    for name in ("wec_run", "wec_finish_step"):
        getattr(lib, name).restype = c_int
    lib.wec_run.argtypes = [POINTER(_Loop), c_long]
    lib.wec_finish_step.argtypes = [POINTER(_Loop), c_int]
    lib.wec_free_states.restype = c_int
    lib.wec_free_states.argtypes = [POINTER(_Loop)]
    text = ctypes.PyDLL(str(target))  # the CSV's text is Python's repr (the C API's, or the same by double-conversion)
    text.wec_format_rows.restype = c_long
    text.wec_format_rows.argtypes = [POINTER(_Loop), c_long, c_void_p, c_void_p, ctypes.c_char_p, c_long]
    lib.format_rows = text.wec_format_rows  # type: ignore[attr-defined]
    return lib


def _build(compiler: str, targets: list[Path]) -> tuple[Path | None, str]:
    """Build the loop: with shortest.cc and double-conversion (Python's repr ten times faster) where a C++ compiler
    and libdouble-conversion-dev are there, else the loop alone (the CSV by the C API's repr); (library, why not)."""
    from ..ctarget.build import fmi_headers

    flags = ["-O2", "-ffp-contract=off", "-fPIC", "-I", str(fmi_headers())]
    with tempfile.TemporaryDirectory(dir=targets[0].parent) as work:
        cxx = next((c for c in ("c++", "g++", "clang++") if shutil.which(c)), None)
        if cxx is not None:
            objects = [Path(work) / "loop.o", Path(work) / "shortest.o"]
            steps = [
                [compiler, *flags, "-DWEC_SHORTEST", "-c", str(SOURCE), "-o", str(objects[0])],
                [cxx, "-O2", "-fPIC", "-c", str(SHORTEST), "-o", str(objects[1])],
                [cxx, "-shared", "-o", str(Path(work) / "lib.so"), *map(str, objects), "-ldouble-conversion", "-lm"],
            ]
            if all(subprocess.run(step, capture_output=True).returncode == 0 for step in steps):
                (Path(work) / "lib.so").replace(targets[0])
                return targets[0], ""
            LOG.info("the compiled loop without double-conversion (libdouble-conversion-dev): the CSV by the C API")
        done = subprocess.run(
            [compiler, *flags, "-shared", "-o", str(Path(work) / "lib.so"), str(SOURCE), "-lm"],
            capture_output=True,
            text=True,
        )
        if done.returncode != 0:
            return None, "the compiled loop did not compile: %s" % done.stderr.strip()[-300:]
        (Path(work) / "lib.so").replace(targets[1])
        return targets[1], ""


def unavailable(kernel, option: str = "auto") -> str | None:
    """Why the compiled loop cannot run this kernel's system (after initialize), or None."""
    s = kernel.system
    if option == "python":
        return "the Python kernel was asked for"
    if s.coupling != "explicit":
        return "iterative coupling runs in the Python kernel"
    from .model_exchange import ModelExchangeInstance

    for name, plan in kernel.plans.items():
        if plan.typed_in is not None or plan.typed_out is not None:
            return "%s has connections other than Real scalars" % name
        if isinstance(plan.instance, ModelExchangeInstance):
            return "%s is a model-exchange FMU stepped by the master's integrator (in Python)" % name
    for comp, var in s.record_signals:
        v = s.components[comp].variables[var]
        if not (v.fast or _recorded_integer(v)):
            return "the recorded signal %s.%s is not a Real or an Integer scalar" % (comp, var)
    lib = library()
    return lib if isinstance(lib, str) else None


#: Python's own repr of a double and the free of its text (the C API), for the CSV's text
_REPR = ctypes.cast(ctypes.pythonapi.PyOS_double_to_string, c_void_p).value
_FREE = ctypes.cast(ctypes.pythonapi.PyMem_Free, c_void_p).value


def _recorded_integer(variable) -> bool:
    """Whether the loop records the variable as an integer: an FMI 2.0 Integer or FMI 3.0 Int32 scalar."""
    return variable.fmi_type in ("Integer", "Int32") and not variable.shape and variable.element is None


def _array(kind, values):
    return (kind * max(1, len(values)))(*values)


def _address(function) -> int:
    return ctypes.cast(function, c_void_p).value or 0


class CompiledLoop:
    """The compiled loop over an initialized Kernel (unavailable(kernel) is None), from `first_step`, with the next
    row due after step `next_record`. Its cur and prev are its own: sync() copies them into the kernel's."""

    def __init__(self, kernel, every: int, next_record: int, first_step: int, sampling: bool, max_magnitude: float):
        s = kernel.system
        self.kernel, self.lib = kernel, library()
        self._keep: list = []  # the arrays the structures point into
        order = kernel.order
        position = {name: k for k, name in enumerate(order)}
        columns: dict = {}
        for k, (comp, var) in enumerate(s.record_signals):
            columns.setdefault(comp, []).append((k, var))
        components = (_Component * len(order))()
        for k, (name, fast) in enumerate(zip(order, kernel._regular)):
            plan = kernel.plans[name]
            c = components[k]
            terms = fast[7]  # (slot, a, b, c) of each input (kernel._pass_tuples, ratio 1)
            inst = plan.instance
            c.fmi3 = int(inst.PREFIX == "fmi3")
            dll = inst.fmu.dll
            c.set_real, c.do_step, c.get_real = (_address(getattr(dll, n)) for n in inst.RAW_NAMES)
            c.instance = inst.fmu.component
            c.n_in = len(plan.links)
            c.in_vrs, c.in_values = self._keep_all(plan.in_vrs, plan.in_values)
            c.term_slot = self._new(c_int, [t[0] for t in terms])
            c.term_a, c.term_b, c.term_c = (self._new(c_double, [t[i] for t in terms]) for i in (1, 2, 3))
            c.link_before = self._new(c_int, [int(link.stepped_before) for link in plan.links])
            c.link_factor = self._new(c_double, [link.factor for link in plan.links])
            c.link_offset = self._new(c_double, [link.offset for link in plan.links])
            c.n_out = len(plan.out_slots)
            c.out_vrs, c.out_values = self._keep_all(plan.out_vrs, plan.out_values)
            c.out_slots = self._new(c_int, plan.out_slots)
            c.feedthrough = int(plan.feedthrough)
            c.n_ft = len(plan.ft_slots)
            c.ft_vrs, c.ft_values = self._keep_all(plan.ft_vrs, plan.ft_values)
            c.ft_slots = self._new(c_int, plan.ft_slots)
            c.ft_recorded = int(plan.ft_recorded)
            variables = s.components[name].variables
            recorded = [(k, v) for k, v in columns.get(name, []) if variables[v].fast and (name, v) not in kernel.slots]
            rec_vrs, rec_values = inst.real_buffers([v for _, v in recorded])
            c.n_rec = len(recorded)
            c.rec_vrs, c.rec_values = self._keep_all(rec_vrs, rec_values)
            c.rec_columns = self._new(c_int, [k for k, _ in recorded])
            integers = [(k, v) for k, v in columns.get(name, []) if not variables[v].fast]
            irec_vrs, irec_values = inst.integer_buffers([v for _, v in integers])
            c.n_irec, c.get_integer = (
                len(integers),
                _address(getattr(dll, "fmi3GetInt32" if c.fmi3 else "fmi2GetInteger")),
            )
            c.irec_vrs, c.irec_values = self._keep_all(irec_vrs, irec_values)
            c.irec_columns = self._new(c_int, [k for k, _ in integers])
            c.event_index = plan.event_index
            c.rollback = int(name in kernel.rollback)
            c.get_state, c.set_state, c.free_state = (_address(getattr(dll, n)) for n in inst._state_names)
            c.keep_state = int(introspect.fmu_kind(s.components[name].model_description) == "c")
        self._keep.append(components)
        loop = _Loop()
        loop.n_components, loop.components = len(order), components
        loop.gauss_seidel = int(kernel._gauss_seidel)
        loop.n_ft_order = len(kernel._ft)
        loop.ft_order = self._new(c_int, [position[p.instance.name] for p in kernel._ft])
        loop.n_late = len(kernel._late)
        loop.late = self._new(c_int, [position[p.instance.name] for p in kernel._late])
        n = len(kernel.cur)
        self.cur, self.prev = _array(c_double, kernel.cur), _array(c_double, kernel.prev)
        loop.n_slots, loop.cur, loop.prev = n, self.cur, self.prev
        loop.t0, loop.h, loop.max_magnitude = s.start_time, s.step_size, max_magnitude
        loop.n_steps, loop.every, loop.step, loop.next_record = s.steps, every, first_step, next_record
        self.n_columns = 1 + len(s.record_signals)
        self.integer_columns = [
            1 + k for k, (comp, var) in enumerate(s.record_signals) if not s.components[comp].variables[var].fast
        ]
        loop.integer_columns = self._new(c_int, [int(j in self.integer_columns) for j in range(self.n_columns)])
        read = [(kernel.slots[sig], k) for k, sig in enumerate(s.record_signals) if sig in kernel.slots]
        loop.n_slot_columns = len(read)  # (their values at the step's end are in cur: no getReal again)
        loop.slot_column_slots = self._new(c_int, [slot for slot, _ in read])
        loop.slot_column_columns = self._new(c_int, [k for _, k in read])
        self.max_rows = MAX_CHUNK // every + 2
        self.rows = (c_double * (self.max_rows * self.n_columns))()
        loop.n_columns, loop.rows, loop.max_rows = self.n_columns, self.rows, self.max_rows
        loop.events, loop.margin = int(bool(kernel.rollback)), kernel._margin
        ours = all(c.keep_state for c in components)  # (all are saved and stepped again)
        loop.save_every, loop.saved_step = SAVE_EVERY if ours else 1, -1
        loop.start_cur, loop.start_prev = self._new(c_double, [0.0] * n), self._new(c_double, [0.0] * n)
        loop.sampling = int(sampling)
        self.samples = (c_double * ((MAX_CHUNK if sampling else 1) * (1 + n)))()
        loop.samples = self.samples
        self.loop = loop
        self._chunk = 64
        self._text = ctypes.create_string_buffer(1)  # the rows' text, grown as needed

    def _new(self, kind, values):
        array = _array(kind, values)
        self._keep.append(array)
        return array

    def _keep_all(self, *arrays):
        self._keep.extend(arrays)
        return arrays

    @property
    def step(self) -> int:
        return self.loop.step

    @property
    def next_record(self) -> int:
        return self.loop.next_record

    def run(self, until: int) -> int:
        """Step up to `until` (at most a chunk: its length grows to take about CHUNK_SECONDS); what wec_run says."""
        import time

        until = min(until, self.loop.step + self._chunk)
        t0 = time.perf_counter()
        code = self.lib.wec_run(ctypes.byref(self.loop), until)
        if time.perf_counter() - t0 < CHUNK_SECONDS and self._chunk < MAX_CHUNK:
            self._chunk *= 2
        return code

    def finish_step(self, first: int) -> int:
        """The rest of the step after the FMU before `first` in the order discarded it yet reached its end."""
        return self.lib.wec_finish_step(ctypes.byref(self.loop), first)

    def close(self) -> None:
        """Free the FMU states the loop kept from step to step (while the FMUs are alive)."""
        if all(plan.instance.alive for plan in self.kernel.plans.values()):
            self.lib.wec_free_states(ctypes.byref(self.loop))

    def sync(self) -> None:
        """The loop's values into the kernel's cur and prev."""
        n = len(self.kernel.cur)
        self.kernel.cur[:] = self.cur[:n]
        self.kernel.prev[:] = self.prev[:n]

    def go_on(self, step: int, next_record: int) -> None:
        """Go on from `step` (the Python kernel took the steps before), the kernel's cur and prev, the next row due
        after step `next_record`."""
        self.loop.step, self.loop.next_record, self.loop.saved_step = step, next_record, -1
        for i, (x, y) in enumerate(zip(self.kernel.cur, self.kernel.prev)):
            self.cur[i], self.prev[i] = x, y

    @property
    def n_rows(self) -> int:
        """The rows recorded since clear_rows()."""
        return self.loop.n_rows

    def first_bad_row(self) -> int | None:
        """The first recorded row holding a value that is not finite, or None."""
        import numpy as np

        rows = np.ctypeslib.as_array(self.rows)[: self.loop.n_rows * self.n_columns].reshape(-1, self.n_columns)
        bad = np.nonzero(~np.isfinite(rows).all(axis=1))[0]
        return int(bad[0]) if len(bad) else None

    def row_values(self, n: int) -> list[list[float]]:
        """The first n recorded rows, [t, value, ...] each."""
        w = self.n_columns
        flat = self.rows[: n * w]
        rows = [flat[i : i + w] for i in range(0, n * w, w)]
        for j in self.integer_columns:  # an Integer signal's values are ints, as Rows.read gives them
            for row in rows:
                row[j] = int(row[j])
        return rows

    def row_text(self, n: int) -> str:
        """The first n recorded rows as CsvRecorder.write writes them (Python's repr of each value, in C)."""
        capacity = n * self.n_columns * 26 + 32  # a double's repr is at most 24 characters
        if len(self._text) < capacity:
            self._text = ctypes.create_string_buffer(capacity)
        used = self.lib.format_rows(ctypes.byref(self.loop), n, _REPR, _FREE, self._text, capacity)
        if used < 0:
            raise MemoryError("the rows' text did not fit")
        return ctypes.string_at(self._text, used).decode("ascii")

    def clear_rows(self) -> None:
        self.loop.n_rows = 0

    def take_samples(self):
        """(times (n,), values by slot (n, slots)) of the steps since the last call, numpy copies; buffer emptied."""
        import numpy as np

        w = 1 + len(self.kernel.cur)
        block = np.ctypeslib.as_array(self.samples)[: self.loop.n_samples * w].reshape(-1, w).copy()
        self.loop.n_samples = 0
        return block[:, 0], block[:, 1:]

    def row_block(self, n: int):
        """(times (n,), values (n, signals)) of the first n recorded rows, numpy views (valid until clear_rows)."""
        import numpy as np

        block = np.ctypeslib.as_array(self.rows)[: n * self.n_columns].reshape(-1, self.n_columns)
        return block[:, 0], block[:, 1:]

    def failure(self) -> tuple[int, int, int]:
        """(place in the order, call: 0 set, 1 doStep, 2 get, status) of the call that failed."""
        return self.loop.fail_component, self.loop.fail_call, self.loop.fail_status

    def terminated_by(self) -> int:
        """The place in the order of the FMU that asked to stop."""
        return self.loop.terminate - 1
