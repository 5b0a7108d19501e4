"""Recording (CSV streamed to disk, or rows kept in memory), the run summary (mean power, extremes,
energies) and the Result of the Python API."""

import csv
import math
import os
from typing import Any, NoReturn

import numpy as np

from ..errors import RunError
from .introspect import fmu_kind
from .outdir import open_output, truncate_to_whole_rows
from .system import regular_wave_period
from .types import to_json


class WriteFailure(RunError):
    """The results could not be written (full disk, a file-size limit, a folder gone); what was written
    before is kept, cut to whole rows."""


def header_name(component: str, variable: Any) -> str:
    """CSV column name with unit, e.g. 'buoy.z [m]'."""
    return "%s.%s [%s]" % (component, variable.name, variable.unit)


class Rows:
    """The recorded signals of a run (record.signals, in that order): their columns and their values now."""

    def __init__(self, system: Any) -> None:
        self.system = system
        self.signals = ["%s.%s" % sig for sig in system.record_signals]
        self.columns = ["time [s]"] + [
            header_name(c, system.components[c].variables[v]) for c, v in system.record_signals
        ]
        self.units = {
            "time": "s",
            **{"%s.%s" % (c, v): system.components[c].variables[v].unit for c, v in system.record_signals},
        }
        self._reads: list[Any] | None = None  # made by prepare()

    def prepare(self, instances: dict[str, Any]) -> None:
        """One read per FMU of its recorded signals (once the FMUs are instantiated)."""
        from .fmi import Reader

        if self._reads is not None:
            return
        by_comp: dict[str, list[Any]] = {}
        for k, (comp, var) in enumerate(self.system.record_signals):
            by_comp.setdefault(comp, []).append((k, var))
        self._reads = [
            (Reader(instances[comp], [v for _, v in items]), [k for k, _ in items]) for comp, items in by_comp.items()
        ]

    def read(self) -> tuple[list[Any], tuple[str, float] | None]:
        """(values in record.signals order, (signal, value) of the first non-finite Real or None)."""
        values: list[Any] = [None] * len(self.signals)
        bad: tuple[str, float] | None = None
        assert self._reads is not None, "Rows.read before Rows.prepare"
        for reader, places in self._reads:
            for k, v in zip(places, reader.read()):
                if bad is None and isinstance(v, float) and not math.isfinite(v):
                    bad = (self.signals[k], v)
                values[k] = v
        return values, bad


class CsvRecorder:
    """Writes one row per output interval to a CSV file; nothing is kept in memory."""

    def __init__(self, path: Any, rows: Rows, start_time: float) -> None:
        self.path = path
        self.rows = rows
        self.last_time = start_time
        self._file: Any = None

    def open(self, resume_at: tuple[int, float] | None = None) -> None:
        """Create the file with its header, or resume_at=(byte offset, time) continues a checkpointed file."""
        try:
            if resume_at is None:
                self._file = open_output(self.path, "w", buffering=1 << 16)
                self._file.write(self.header() + "\n")
            else:
                offset, self.last_time = resume_at
                self._file = open_output(self.path, "r+", buffering=1 << 16)
                self._file.seek(offset)
                self._file.truncate()
        except OSError as exc:
            self._failed(exc)

    def header(self) -> str:
        """The CSV's header line (columns with units)."""
        return ",".join(self.rows.columns)

    def position(self) -> int:
        """Byte offset of the end of what is written, flushed and synced to the disk (a checkpoint taken
        after it finds every row it counts)."""
        try:
            self._file.flush()
            os.fsync(self._file.fileno())
            return int(self._file.tell())
        except OSError as exc:
            self._failed(exc)

    def _failed(self, exc: OSError) -> NoReturn:
        """A write failed: close, cut the file to its whole rows, and stop the run saying what is kept."""
        f, self._file = self._file, None
        if f is not None:
            try:
                f.close()
            except OSError:
                pass
        try:
            truncate_to_whole_rows(self.path)
            with open(self.path, "rb") as f:
                f.seek(max(0, f.seek(0, os.SEEK_END) - 65536))
                last = f.read().splitlines()[-1:] or [b""]
            self.last_time = float(last[0].split(b",")[0])
        except (OSError, ValueError):
            pass
        raise WriteFailure(
            "cannot write %s: %s; the rows up to t = %g s are kept (whole rows); free some "
            "space or give another --out" % (self.path, exc.strerror or exc, self.last_time)
        ) from None

    def write(self, t: float, values: list[Any]) -> None:
        """Write the row of time t."""
        from .types import csv_text

        try:
            self._file.write(repr(t) + "".join("," + csv_text(v) for v in values) + "\n")
        except OSError as exc:
            self._failed(exc)
        self.last_time = t

    def write_text(self, text: str, last_time: float) -> None:
        """Rows already written as text (the compiled loop's: as write() writes them), the last at last_time [s]."""
        try:
            self._file.write(text)
        except OSError as exc:
            self._failed(exc)
        self.last_time = last_time

    def close(self, incomplete: str | None = None) -> None:
        """Close the file, with the INCOMPLETE marker after the last row when the run stopped early (a
        disk too full to take the marker keeps the rows, cut to whole rows)."""
        if self._file is None:
            return
        try:
            if incomplete:
                self._file.write(
                    "# INCOMPLETE: the run stopped at t = %r s: %s\n" % (self.last_time, incomplete.replace("\n", " "))
                )
            self._file.close()
            self._file = None
        except OSError as exc:
            try:
                self._failed(exc)
            except WriteFailure:
                pass


class MemoryRecorder:
    """Keeps every row in memory (the Python API's Result)."""

    def __init__(self, rows: Rows, start_time: float) -> None:
        self.rows = rows
        self.last_time = start_time
        self.times: list[float] = []
        self.values: list[Any] = []

    def write(self, t: float, values: list[Any]) -> None:
        self.times.append(t)
        self.values.append(values)
        self.last_time = t

    def write_reals(self, rows: list[list[float]]) -> None:
        self.times.extend(row[0] for row in rows)
        self.values.extend(row[1:] for row in rows)
        self.last_time = rows[-1][0]


class SummaryBuilder:
    """Streaming statistics of the report signals, sampled at every macro step."""

    def __init__(self, system: Any, slots: dict[Any, int]) -> None:
        self.system = system
        rep = system.report
        self.window = rep.get("window")
        self.p_slot = slots.get(rep["power"]) if "power" in rep else None
        self.e_slot = slots.get(rep["energy"]) if "energy" in rep else None
        self.z_slot = slots.get(rep["displacement"]) if "displacement" in rep else None
        self.max_abs_z = 0.0
        self._last: tuple[float, float] | None = None  # (t, P) of the previous sample in the window
        self._integral = 0.0
        self._e_start: float | None = None
        self._e_end: float | None = None
        self._t_start: float | None = None
        self._t_end: float | None = None
        self.books_start: dict[str, float] | None = None  # {"comp.var": J} of the stored energies at the start (Runner)
        self.active = self.window is not None or self.z_slot is not None
        if self.window is not None:  # the window's ends, with a little slack for the sampled times' round-off
            eps = 1e-9 * max(1.0, abs(self.window[1]))
            self._lo, self._hi = self.window[0] - eps, self.window[1] + eps
        if self.e_slot is not None:  # the mean comes from the energy: no trapezoid of the power
            self.p_slot = None
        #: a regular-wave run: (wave component, period [s]); its recorded rows in the window are fitted by harmonics
        self.wave: Any = regular_wave_period(system.components) if self.window is not None else None
        self.omega: float | None = 2.0 * math.pi / self.wave[1] if self.wave else None
        #: {"basis": [n, sum c, sum s, sum cc, sum ss, sum cs], "signals": [[sum y, yc, ys], ...]}
        self.fit: dict[str, Any] | None = None
        self._samples: list[tuple[float, ...]] = []  # (t, values by slot...) of the steps not yet taken
        self._rows: list[tuple[Any, ...]] = []  # (t, recorded values...) in the window not yet fitted

    #: samples and rows kept before they are taken in a block (sample_block, fit_block)
    PENDING = 4096

    def sample(self, t: float, cur: Any) -> None:
        """The report signals at a step's end t [s] (cur: the kernel's values by slot), taken in blocks."""
        self._samples.append((t, *cur))
        if len(self._samples) >= self.PENDING:
            self.flush()

    def sample_row(self, t: float, values: list[Any]) -> None:
        """A recorded row (the values of system.record_signals at t [s]) for the harmonic fit, taken in blocks."""
        if self.omega is not None and self._lo <= t <= self._hi:
            self._rows.append((t, *values))
            if len(self._rows) >= self.PENDING:
                self.flush()

    def flush(self) -> None:
        """Take the samples and rows kept so far (before the figures are read, or a checkpoint saves them)."""
        if self._samples:
            block = np.array(self._samples, dtype=float)
            self._samples = []
            self.sample_block(block[:, 0], block[:, 1:])
        if self._rows:
            try:
                block = np.array(self._rows, dtype=float)
            except (TypeError, ValueError):  # a recorded signal that is no number (a String): no fit
                self.omega, self.fit = None, None
                block = np.zeros((0, 1))
            self._rows = []
            self.fit_block(block[:, 0], block[:, 1:])

    def sample_block(self, times: np.ndarray, values: np.ndarray) -> None:
        """Steps' ends times [s] (n,) and the values there by slot (n, slots), in order: the largest displacement,
        and over the window the first and last times and energies and the trapezoid of the power. The sums run
        sequentially (np.cumsum from the running total), as a step at a time would add them."""
        if not len(times):
            return
        if self.z_slot is not None:
            z = float(np.max(np.abs(values[:, self.z_slot])))
            if z > self.max_abs_z:
                self.max_abs_z = z
        if self.window is None:
            return
        inside = (times >= self._lo) & (times <= self._hi)
        if not inside.any():
            return
        t, v = times[inside], values[inside]
        if self._t_start is None:
            self._t_start = float(t[0])
            if self.e_slot is not None:
                self._e_start = float(v[0, self.e_slot])
        self._t_end = float(t[-1])
        if self.e_slot is not None:
            self._e_end = float(v[-1, self.e_slot])
        if self.p_slot is not None:
            p = v[:, self.p_slot]
            if self._last is not None:
                t, p = np.concatenate(([self._last[0]], t)), np.concatenate(([self._last[1]], p))
            terms = 0.5 * (p[1:] + p[:-1]) * (t[1:] - t[:-1])
            if len(terms):
                self._integral = float(np.cumsum(np.concatenate(([self._integral], terms)))[-1])
            self._last = (float(t[-1]), float(p[-1]))

    def fit_block(self, times: np.ndarray, rows: np.ndarray) -> None:
        """Recorded rows, times [s] (n,) and values (n, signals), those in the window into the harmonic fit of a
        regular-wave run: each signal as mean + a cos(omega t) + b sin(omega t), least squares over the rows. The
        sums run sequentially from the running totals, as a row at a time would add them."""
        if not len(times) or self.omega is None:
            return
        inside = (times >= self._lo) & (times <= self._hi)
        times, rows = times[inside], rows[inside]
        if not len(times):
            return
        c = np.array([math.cos(self.omega * t) for t in times.tolist()])
        s = np.array([math.sin(self.omega * t) for t in times.tolist()])
        if self.fit is None:
            self.fit = {"basis": [0.0] * 6, "signals": [[0.0, 0.0, 0.0] for _ in range(rows.shape[1])]}
        m = rows.shape[1]
        terms = np.empty((len(c) + 1, 6 + 3 * m))  # a row per step after the running totals; sums down the columns
        terms[0, :6], terms[0, 6:] = self.fit["basis"], np.array(self.fit["signals"]).T.ravel()
        terms[1:, :6] = np.column_stack((np.ones_like(c), c, s, c * c, s * s, c * s))
        terms[1:, 6:] = np.hstack((rows, rows * c[:, None], rows * s[:, None]))
        totals = np.cumsum(terms, axis=0)[-1]
        self.fit["basis"] = totals[:6].tolist()
        self.fit["signals"] = totals[6:].reshape(3, m).T.tolist()

    def regular_wave_response(self) -> dict[str, Any] | None:
        """Each recorded signal's steady amplitude, phase (relative to the wave's eta when it is recorded) and mean, and
        its amplitude per metre of wave amplitude (a motion's RAO), from the harmonic fit; None without one."""
        self.flush()
        if self.fit is None or self.fit["basis"][0] < 3:
            return None
        n, sc, ss, scc, sss, scs = self.fit["basis"]
        normal = np.array([[n, sc, ss], [sc, scc, scs], [ss, scs, sss]])
        if np.linalg.cond(normal) > 1e10:  # rows too sparse in a period to tell the phase
            return None
        s = self.system
        fitted = {}
        for (comp, var), sums in zip(s.record_signals, self.fit["signals"]):
            mean, a, b = np.linalg.solve(normal, sums)
            unit = s.components[comp].variables[var].unit or "1"
            fitted["%s.%s" % (comp, var)] = (float(mean), float(math.hypot(a, b)), float(math.atan2(-b, a)), unit)
        name, period = self.wave
        reference = "%s.eta" % name if "%s.eta" % name in fitted else None
        eta_amplitude, eta_phase = (fitted[reference][1], fitted[reference][2]) if reference else (None, 0.0)
        signals = {}
        for signal, (mean, amplitude, phase, unit) in fitted.items():
            relative = (phase - eta_phase + math.pi) % (2.0 * math.pi) - math.pi
            entry = {"amplitude": amplitude, "unit": unit, "phase_rad": relative, "mean": mean}
            if eta_amplitude:
                entry["rao"] = amplitude / eta_amplitude
                entry["rao_unit"] = "%s/m" % unit
            signals[signal] = entry
        return {
            "wave": name,
            "period_s": period,
            "samples": int(n),
            "phase_reference": reference or "cos(2 pi t / T)",
            "method": "least squares of mean + a cos(2 pi t / T) + b sin(2 pi t / T) over the recorded rows of the "
            "averaging window; a signal is mean + amplitude cos(2 pi t / T + phase + the reference's phase)",
            "signals": signals,
        }

    _STATE = ("max_abs_z", "_last", "_integral", "_e_start", "_e_end", "_t_start", "_t_end", "books_start", "fit")

    #: what the summary's energy_books says it computes
    BOOKS = (
        "each FMU that declares its energy books: work done on it through its inputs = change of the energy it "
        "stores + energy dissipated (its own residual); the system: the work through inputs driven by FMUs "
        "without books (the sea) = the change of every stored energy + everything dissipated. Work between "
        "two FMUs with books cancels when the coupling is two-way; a one-way system shows its missing "
        "reaction as a system residual"
    )

    def energy_books(self, finals: dict[tuple[str, str], Any]) -> dict[str, Any] | None:
        """The energy books of the run (see BOOKS) from the stored energies at the start and the final values."""
        s = self.system
        booked = {n: c.energy_books for n, c in s.components.items() if c.energy_books}
        if (
            not booked
            or self.books_start is None
            or any(
                (n, v) not in finals
                for n, b in booked.items()
                for v in [w for w, _ in b["work"]] + b["stored"] + b["dissipated"]
            )
        ):
            return None
        driver = {c.target: c.source[0] for c in s.connections}
        components, external, spent, scale = {}, 0.0, 0.0, 0.0
        for name, b in booked.items():
            work = sum(finals[(name, w)] for w, _ in b["work"])
            stored = sum(finals[(name, v)] - self.books_start["%s.%s" % (name, v)] for v in b["stored"])
            dissipated = sum(finals[(name, v)] for v in b["dissipated"])
            components[name] = {
                "work_J": work,
                "stored_change_J": stored,
                "dissipated_J": dissipated,
                "residual_J": work - stored - dissipated,
            }
            external += sum(finals[(name, w)] for w, i in b["work"] if driver.get((name, i)) not in booked)
            spent += stored + dissipated
            scale = max([scale] + [abs(finals[(name, w)]) for w, _ in b["work"]])
        return {
            "components": components,
            "connections": self._connections(finals, booked, driver, scale),
            "external_work_J": external,
            "residual_J": external - spent,
            "relative_residual": (external - spent) / scale if scale else None,
            "method": self.BOOKS,
        }

    def mean_power(self) -> tuple[float, str] | None:
        """(mean power [W] over the window so far, how it was taken), or None without a window or samples in it."""
        self.flush()
        if self.window is None or self._t_end is None or self._t_start is None or not self._t_end > self._t_start:
            return None
        span = self._t_end - self._t_start
        if self.e_slot is not None:
            assert self._e_end is not None and self._e_start is not None  # the window has samples
            return (self._e_end - self._e_start) / span, "energy difference of %s.%s over the window" % (
                self.system.report["energy"]
            )
        return self._integral / span, "trapezoidal mean of %s.%s at every step" % self.system.report["power"]

    @staticmethod
    def _connections(
        finals: dict[tuple[str, str], Any], booked: dict[str, Any], driver: dict[tuple[str, str], str], scale: float
    ) -> list[dict[str, Any]]:
        """Both sides of each connection between two FMUs with books: the work each does on the other (through the
        inputs the other drives); energy conserved across the connection makes them sum to zero, and an explicit
        coupling too stiff for its step does not (a PTO counting energy the device never gave it). The mismatch is
        relative to `scale`, the largest work in the books (a mooring's net work over a run is near zero)."""
        pairs: list[dict[str, Any]] = []
        names = sorted(booked)
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                on_a = [finals[(a, w)] for w, inp in booked[a]["work"] if driver.get((a, inp)) == b]
                on_b = [finals[(b, w)] for w, inp in booked[b]["work"] if driver.get((b, inp)) == a]
                if not on_a or not on_b:
                    continue
                work_a, work_b = sum(on_a), sum(on_b)
                pairs.append(
                    {
                        "between": [a, b],
                        "work_on_J": {a: work_a, b: work_b},
                        "mismatch_J": work_a + work_b,
                        "relative_mismatch": (work_a + work_b) / scale if scale else None,
                    }
                )
        return pairs

    def state(self) -> dict[str, Any]:
        self.flush()
        return {k: getattr(self, k) for k in self._STATE}

    def restore(self, data: dict[str, Any]) -> None:
        self._samples, self._rows = [], []
        for k in self._STATE:
            value = data[k]
            setattr(self, k, tuple(value) if k == "_last" and value is not None else value)

    def finish(self, finals: dict[tuple[str, str], Any], wall: float, t_end: float, failure: Any) -> dict[str, Any]:
        self.flush()
        s = self.system
        steps_done = int(round((t_end - s.start_time) / s.step_size))
        out = {
            "system": s.name,
            "file": str(s.path),
            "complete": failure is None,
            "stopped_at_s": t_end,
            "error": failure,
            "algorithm": s.algorithm,
            "input_approximation": s.input_approximation,
            "start_time_s": s.start_time,
            "stop_time_s": s.stop_time,
            "step_size_s": s.step_size,
            "macro_steps": steps_done,
            "wall_time_s": round(wall, 4),
            "steps_per_second": round(steps_done / wall, 1) if wall > 0 else None,
            "start_values": {
                c.name: {k: to_json(v) for k, v in c.start.items()} for c in s.components.values() if c.start
            },
            "fmus": {
                c.name: {"path": str(c.fmu), "kind": fmu_kind(c.model_description)} for c in s.components.values()
            },
        }
        rep = s.report
        power = self.mean_power()
        if power is not None:
            mean, method = power
            out["mean_power_W"] = mean
            out["power_window_s"] = [self._t_start, self._t_end]
            periods = rep.get("periods")
            if periods:
                method += " (%d whole periods of %s.T = %g s)" % (
                    periods["count"],
                    periods["component"],
                    periods["period_s"],
                )
            out["mean_power_method"] = method
        if self.z_slot is not None:
            out["max_abs_displacement_m"] = self.max_abs_z
            out["displacement_signal"] = "%s.%s" % rep["displacement"]
            c, v = rep["displacement"]
            out["displacement_unit"] = s.components[c].variables[v].unit  # the key says m; a hinge's is rad
        if "contacts" in rep and rep["contacts"] in finals:
            out["stop_contacts"] = int(finals[rep["contacts"]])
        out["energy_totals_J"] = {
            "%s.%s" % k: v for k, v in finals.items() if s.components[k[0]].variables[k[1]].unit == "J"
        }
        out["counters"] = {
            "%s.%s" % k: v for k, v in finals.items() if s.components[k[0]].variables[k[1]].type != "Real"
        }
        books = self.energy_books(finals)
        if books is not None:
            out["energy_books"] = books
        response = self.regular_wave_response()
        if response is not None:
            out["regular_wave_response"] = response
        return out


def read_results(path: Any) -> tuple[list[str], dict[str, list[Any]]]:
    """(columns, {column: list of floats}) of a results.csv, skipping comment lines."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    columns = rows[0]
    data: dict[str, list[Any]] = {c: [] for c in columns}
    for r in rows[1:]:
        for c, v in zip(columns, r):
            data[c].append(float(v))
    return columns, data


def column(data: dict[str, list[Any]], signal: str) -> list[Any]:
    """The column of results for 'component.variable' (whatever its unit)."""
    for name, values in data.items():
        if name.split(" [")[0] == signal:
            return values
    raise KeyError(signal)


class Result:
    """The recorded signals of a run as numpy arrays, with their units and the run's summary.

    ``result.time`` [s], ``result["buoy.z"]`` (one array a recorded signal, in record.signals order),
    ``result.units["buoy.z"]``, ``result.summary`` (as summary.json), ``result.out`` (the output
    folder, or None for a run in memory); ``to_xarray()`` and ``to_pandas()`` give the same table.
    A Result of a run kept on disk (``Result.on_disk``) reads its results.csv when it is first used.
    """

    def __init__(
        self, time: Any, columns: dict[str, np.ndarray], units: dict[str, str], summary: dict[str, Any], out: Any = None
    ) -> None:
        self._time = np.asarray(time, dtype=float)
        self._columns = columns
        self._units = units
        self.summary = summary
        self.out = out
        self._csv = None

    @classmethod
    def on_disk(cls, path: Any, summary: dict[str, Any], out: Any = None) -> "Result":
        """The Result of a results.csv, read when first used (a long run's rows stay out of memory until then)."""
        result = cls([], {}, {}, summary, out)
        result._csv = path
        return result

    def _read(self) -> None:
        if self._csv is not None:
            other = Result.from_csv(self._csv, self.summary, self.out)
            self._time, self._columns, self._units, self._csv = other._time, other._columns, other._units, None

    @property
    def time(self) -> np.ndarray:
        """The recorded times [s]."""
        self._read()
        return self._time

    @property
    def units(self) -> dict[str, str]:
        """{signal: its unit}."""
        self._read()
        return self._units

    @classmethod
    def from_rows(cls, rows: Any, times: Any, values: Any, summary: dict[str, Any], out: Any = None) -> "Result":
        """From a recorder's rows (each a list of values in rows.signals order)."""
        columns = {}
        for k, name in enumerate(rows.signals):
            column = [row[k] for row in values]
            kinds = {type(v) for v in column}
            dtype = float if kinds <= {float} else bool if kinds == {bool} else int if kinds <= {int} else object
            columns[name] = np.array(column, dtype=dtype)
        return cls(times, columns, dict(rows.units), summary, out)

    @classmethod
    def from_csv(cls, path: Any, summary: dict[str, Any], out: Any = None) -> "Result":
        """From a results.csv (comment lines skipped; every column read as numbers)."""
        names, data = read_results(path)
        units = {}
        columns = {}
        for name in names:
            signal, _, unit = name.partition(" [")
            units[signal] = unit.rstrip("]") or "1"
            columns[signal] = np.array(data[name], dtype=float)
        time = columns.pop("time")
        return cls(time, columns, units, summary, out)

    def keys(self) -> list[str]:
        """The recorded signals' names ('component.variable')."""
        self._read()
        return list(self._columns)

    def __getitem__(self, name: str) -> np.ndarray:
        self._read()
        try:
            return self._columns[name]
        except KeyError:
            raise KeyError("%r was not recorded; recorded: %s" % (name, ", ".join(self._columns))) from None

    def __contains__(self, name: object) -> bool:
        self._read()
        return name in self._columns

    def __len__(self) -> int:
        return len(self.time)

    def __repr__(self) -> str:
        self._read()
        return "<Result of %s: %d rows, t = %g to %g s, %d signals>" % (
            self.summary.get("system", "?"),
            len(self.time),
            self.time[0] if len(self.time) else math.nan,
            self.time[-1] if len(self.time) else math.nan,
            len(self._columns),
        )

    def to_xarray(self) -> Any:
        """An xarray.Dataset: one variable a signal along the coordinate ``time``; units in attrs."""
        self._read()
        import xarray as xr

        data = {name: ("time", values, {"units": self.units.get(name, "1")}) for name, values in self._columns.items()}
        ds = xr.Dataset(data, coords={"time": ("time", self.time, {"units": "s"})})
        ds.attrs.update(
            {"system": str(self.summary.get("system", "")), "complete": int(bool(self.summary.get("complete")))}
        )
        return ds

    def to_pandas(self) -> Any:
        """A pandas.DataFrame indexed by time [s], one column a signal; units in ``df.attrs["units"]``."""
        self._read()
        import pandas as pd

        df = pd.DataFrame(self._columns, index=pd.Index(self.time, name="time"))
        df.attrs["units"] = dict(self.units)
        return df
