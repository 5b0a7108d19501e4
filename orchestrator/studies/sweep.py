"""`orchestrator sweep`: one system run over a grid of start values, or over the rows of a CSV file, on Dask.

A sweep file (YAML; paths relative to it):

    system: ../systems/hydro_regular.yaml
    parameters: {wave.H: [1.0, 2.0], wave.T: [6.0, 8.0]}   # the full grid; or
    # cases: cases_in.csv                                  # one column per component.variable
    stop_time: 300.0      # s (optional: the system file's)
    step_size: 0.01       # s (optional)
    collect: [mean_power_W, max_abs_displacement_m, stop_contacts]   # summary keys (this is the default)

It writes DIR/cases.csv (one row per case: its start values, status, the collected figures, the error of a
failed case, the run folder), DIR/runs/case-<key>/ (each run's results.csv, summary.json, case.json) and
DIR/sweep.json.
"""

import csv
import itertools
import json
import logging
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..cosim.outdir import clear_link, open_output, write_text
from ..errors import UserError
from ..keys import SWEEP
from ..yamlio import LineList, check_keys, load_yaml, require_mapping, resolved_file, suggest
from .engine import Case, assign_keys, run_cases

LOG = logging.getLogger(__name__)

SWEEP_KEYS = SWEEP.keys("top")
#: the cases a sweep may have at most (each a run and a folder): a grid's product is bounded before it is expanded
MAX_CASES = 100_000
DEFAULT_COLLECT = ("mean_power_W", "max_abs_displacement_m", "stop_contacts")
#: the summary keys with one number each (a sweep collects these, or one entry of the dictionaries below)
SCALAR_KEYS = (
    "mean_power_W",
    "max_abs_displacement_m",
    "stop_contacts",
    "stopped_at_s",
    "macro_steps",
    "wall_time_s",
    "steps_per_second",
    "complete",
)
DICT_KEYS = ("energy_totals_J", "counters")
#: the figures of a regular-wave run's response a sweep collects as '<component.variable>:<figure>'
RESPONSE_FIGURES = ("amplitude", "phase_rad", "mean", "rao")
#: a column header of a cases file: component.variable, with its unit in brackets if wanted
HEADER = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_.]*)\s*(?:\[([^\]]*)\])?\s*")  # fullmatch


@dataclass
class Sweep:
    path: Path
    system: Path
    columns: list  # [(component, variable)]
    rows: list  # [(line, [value per column])]: line 0 for a grid
    stop_time: float | None
    step_size: float | None
    collect: list
    grid: list | None = None  # a grid's values per column (rows are their product), None for a table of cases


def _positive(path, doc, key):
    if key not in doc:
        return None
    value = doc[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise UserError(path, doc.line_of(key), key, "%r is not a positive number of seconds" % (value,))
    return float(value)


def _collect(path, doc):
    if "collect" not in doc:
        return list(DEFAULT_COLLECT)
    node = doc["collect"]
    if not isinstance(node, LineList) or not node:
        raise UserError(
            path,
            doc.line_of("collect"),
            "collect",
            "expected a list of summary keys, e.g. [%s]" % ", ".join(DEFAULT_COLLECT),
        )
    for i, key in enumerate(node):
        check_collect_key(path, node.line_of(i), key, "collect[%d]" % i)
    return [str(k) for k in node]


def check_collect_key(path: Any, line: int, key: Any, where: str = "collect") -> None:
    """A summary key a sweep can collect (a scalar of the summary, or energy_totals_J./counters. a signal)."""
    head = str(key).split(".", 1)[0]
    signal, colon, figure = str(key).rpartition(":")
    if colon and "." in signal and figure in RESPONSE_FIGURES:
        return
    if not (key in SCALAR_KEYS or (head in DICT_KEYS and "." in str(key))):
        raise UserError(
            path,
            line,
            where,
            "unknown summary key %r%s; collect one of %s, "
            "or energy_totals_J.<component.variable>, counters.<component.variable>, or in a regular wave "
            "<component.variable>:<figure> (figure: amplitude, phase_rad, mean, rao)"
            % (key, suggest(key, SCALAR_KEYS + DICT_KEYS), ", ".join(SCALAR_KEYS)),
        )


def _variable(path, line, where, name, system):
    from ..cosim.system import split_signal

    comp, var = split_signal(str(name), system.components)
    if var is None or var not in system.components[comp].variables:
        choices = system.components[comp].variables if var is not None else system.components
        raise UserError(
            path,
            line,
            where,
            "unknown variable '%s' of system %s%s" % (name, system.path.name, suggest(var or comp, choices)),
        )
    return comp, var


def load_sweep(path: Any, fmu_dir: Any = None) -> Any:
    """Read and check a sweep file: the system, every start value against its variable's type, the options."""
    from ..cosim.system import load_system

    path = Path(path)
    doc = load_yaml(path)
    require_mapping(path, doc, "top level")
    check_keys(path, doc, "top level", SWEEP_KEYS, required=SWEEP.required("top"))
    if ("parameters" in doc) == ("cases" in doc):
        raise UserError(
            path,
            doc.line_of("parameters") if "parameters" in doc else 0,
            "",
            "give either parameters (a grid) or cases (a CSV file), one of the two",
        )
    system_path = resolved_file(path.parent, str(doc["system"]))
    if system_path is None or not system_path.is_file():
        raise UserError(path, doc.line_of("system"), "system", "system file %r not found" % (doc["system"],))
    system = load_system(system_path, fmu_dir=fmu_dir)
    if "parameters" in doc:
        node = doc["parameters"]
        require_mapping(path, node, "parameters", doc, "parameters")
        columns, rows, values = grid_rows(path, system, node, node.line_of)
    else:
        (columns, rows), values = _read_cases(path.parent / str(doc["cases"]), system), None
    return Sweep(
        path,
        system_path,
        columns,
        rows,
        _positive(path, doc, "stop_time"),
        _positive(path, doc, "step_size"),
        _collect(path, doc),
        values,
    )


def grid_rows(path: Any, system: Any, parameters: Any, line_of: Any = lambda name: 0) -> tuple[Any, Any, Any]:
    """(columns, rows, values per column) of a grid: {component.variable: [values]}, each value checked against
    its variable's type (a text value read by the type); the rows are the product of the values."""
    from ..cosim.system import check_start

    if not parameters:
        raise UserError(path, 0, "parameters", "no parameters: name at least one component.variable with its values")
    columns, values, product = [], [], 1
    for name, items in parameters.items():
        where = "parameters.%s" % name
        comp, var = _variable(path, line_of(name), where, name, system)
        items = list(items) if isinstance(items, (list, tuple)) or hasattr(items, "tolist") else [items]
        product *= max(1, len(items))
        if product > MAX_CASES:
            raise UserError(
                path,
                line_of(name),
                where,
                "the grid has more than %d cases with this parameter (each a run): give fewer values, or a table of "
                "the cases you want (cases: FILE.csv)" % MAX_CASES,
            )
        if not items:
            raise UserError(
                path,
                line_of(name),
                where,
                "the list of values is empty: the grid would have no case; give at least one value",
            )
        columns.append((comp, var))
        values.append(
            [
                check_start(
                    path,
                    line_of(name),
                    where,
                    system.components[comp],
                    var,
                    v.item() if hasattr(v, "item") else v,
                    Path(path).parent,
                    from_text=isinstance(v, str),
                )
                for v in items
            ]
        )
    return columns, [(0, list(combo)) for combo in itertools.product(*values)], values


def _read_cases(csv_path, system):
    """(columns, rows) of a cases CSV: a header of component.variable [unit], one case a row."""
    from ..yamlio import check_regular

    check_regular(csv_path, 256 * 1024 * 1024, "the cases file")
    try:
        with open(csv_path, newline="", encoding="utf-8") as f:
            lines = list(csv.reader(f))
    except OSError as exc:
        raise UserError(csv_path, 0, "", "cannot read the cases file: %s" % (exc.strerror or exc)) from None
    except (csv.Error, UnicodeDecodeError) as exc:
        raise UserError(csv_path, 0, "", "not a CSV text file: %s" % exc) from None
    numbered = [(n, row) for n, row in enumerate(lines, 1) if any(cell.strip() for cell in row)]
    if not numbered:
        raise UserError(csv_path, 0, "", "empty: give a header of component.variable names and one row a case")
    return table_rows(csv_path, system, numbered, csv_path.parent)


def table_rows(path: Any, system: Any, numbered: Any, base: Any) -> tuple[Any, Any]:
    """(columns, rows) of a table of cases: numbered = [(line, cells)], the first the header (component.variable,
    optionally with its unit in brackets), then one case a row; each cell checked against its variable's type."""
    from ..cosim.system import check_start

    head_line, header = numbered[0]
    columns = []
    for j, cell in enumerate(header):
        m = HEADER.fullmatch(str(cell))
        if not m:
            raise UserError(
                path,
                head_line,
                "column %d" % (j + 1),
                "header %r is not component.variable (optionally followed by its unit in brackets)" % cell,
            )
        comp, var = _variable(path, head_line, "column %d" % (j + 1), m.group(1), system)
        unit = system.components[comp].variables[var].unit
        if m.group(2) is not None and m.group(2).strip() != unit:
            raise UserError(
                path,
                head_line,
                "column %d" % (j + 1),
                "%s is in %s, not %s: fix the header" % (m.group(1), unit, m.group(2).strip()),
            )
        columns.append((comp, var))
    if len(set(columns)) != len(columns):
        raise UserError(path, head_line, "header", "a variable is named twice")
    if len(numbered) - 1 > MAX_CASES:
        raise UserError(
            path, numbered[MAX_CASES + 1][0], "", "more than %d cases (each a run): split the table" % MAX_CASES
        )
    rows = []
    for n, row in numbered[1:]:
        if len(row) != len(columns):
            raise UserError(path, n, "", "malformed row: %d fields where the header has %d" % (len(row), len(columns)))
        values = []
        for (comp, var), cell in zip(columns, row):
            where = "column %s.%s" % (comp, var)
            if isinstance(cell, str):
                cell = cell.strip()
                if not cell:
                    raise UserError(path, n, where, "empty cell: give a value")
            elif hasattr(cell, "item"):
                cell = cell.item()
            values.append(
                check_start(path, n, where, system.components[comp], var, cell, base, from_text=isinstance(cell, str))
            )
        rows.append((n, values))
    if not rows:
        raise UserError(path, head_line, "", "a header and no case: add one row a case")
    return columns, rows


def sweep_cases(sweep, out, fmu_dir=None):
    """The Cases of a sweep, keyed; each runs into out/runs/case-<key>."""
    cases = [
        Case(
            str(sweep.system),
            {"%s.%s" % c: v for c, v in zip(sweep.columns, values)},
            "",
            sweep.stop_time,
            sweep.step_size,
            fmu_dir=fmu_dir,
            labels={"row": line} if line else {},
        )
        for line, values in sweep.rows
    ]
    assign_keys(cases)
    for case in cases:
        case.out = str(Path(out) / "runs" / ("case-%s" % case.key))
    return cases


def collected(summary, key):
    """The figure `key` of a run's summary ('energy_totals_J.generator.E' reaches into a dictionary), or None."""
    if not summary:
        return None
    if key in summary:
        return summary[key]
    signal, colon, figure = key.rpartition(":")
    if colon:  # a regular-wave run's response
        return ((summary.get("regular_wave_response") or {}).get("signals", {}).get(signal) or {}).get(figure)
    head, _, rest = key.partition(".")
    return (summary.get(head) or {}).get(rest)


def _relative(path, base):
    try:
        return str(Path(path).resolve().relative_to(Path(base).resolve()))
    except ValueError:
        return str(path)


class CasesTable:
    """DIR/cases.csv: a row appended as each case finishes (nothing is lost if the sweep is killed), the whole
    table rewritten in case order at the end."""

    def __init__(self, path, names, units, collect):
        self.path, self.names, self.collect = Path(path), names, collect
        self.header = (
            ["case"]
            + ["%s [%s]" % (n, units[n]) if units.get(n, "1") != "1" else n for n in names]
            + ["status"]
            + list(collect)
            + ["error", "run_dir", "key"]
        )
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open_output(self.path, newline="")
        self._writer = csv.writer(self._file)
        self._writer.writerow(self.header)
        self._file.flush()

    def row(self, index, case, record):
        def cell(v):
            return "" if v is None else repr(v) if isinstance(v, float) else v

        return (
            [index]
            + [cell(case.parameters.get(n)) for n in self.names]
            + [record["status"]]
            + [cell(collected(record.get("summary"), k)) for k in self.collect]
            + [record.get("error") or "", _relative(case.out, self.path.parent), case.key]
        )

    def append(self, index, case, record):
        self._writer.writerow(self.row(index, case, record))
        self._file.flush()

    def close(self):
        self._file.close()

    def finish(self, cases, records):
        self.close()
        tmp = self.path.with_name(self.path.name + ".tmp")
        clear_link(tmp)
        with open_output(tmp, newline="") as f:
            writer = csv.writer(f)
            writer.writerow(self.header)
            for i, (case, record) in enumerate(zip(cases, records)):
                if record is not None:
                    writer.writerow(self.row(i, case, record))
        tmp.replace(self.path)


def parameter_columns(cases):
    """(names, units): the start values the cases set, in order of first appearance, and their units."""
    from ..cosim.system import load_system, split_signal

    names, units, systems = [], {}, {}
    for case in cases:
        for name in case.parameters:
            if name not in units:
                if (case.system, case.fmu_dir) not in systems:
                    systems[(case.system, case.fmu_dir)] = load_system(case.system, fmu_dir=case.fmu_dir)
                components = systems[(case.system, case.fmu_dir)].components
                comp, var = split_signal(name, components)
                names.append(name)
                units[name] = components[comp].variables[var].unit
    return names, units


def run_study_cases(cases, out, collect=DEFAULT_COLLECT, workers=None, scheduler=None, log=LOG.info):
    """Run keyed cases on Dask with out/cases.csv kept up to date; returns (records, engine facts). The study
    folder is locked for the study's time (a second study into it is refused)."""
    from ..cosim import outdir

    index = {id(c): i for i, c in enumerate(cases)}
    names, units = parameter_columns(cases)
    with outdir.locked(out, outdir.command_line()):
        table = CasesTable(Path(out) / "cases.csv", names, units, collect)
        records = None
        try:
            records, facts = run_cases(
                cases,
                workers=workers,
                scheduler=scheduler,
                done=lambda record, case: table.append(index[id(case)], case, record),
                log=log,
            )
        finally:
            if records is None:  # interrupted: the finished rows stay in cases.csv, in the order they finished
                table.close()
        table.finish(cases, records)
    return records, facts


def execute(
    sweep: Any, out: Any, workers: Any = None, scheduler: Any = None, fmu_dir: Any = None, log: Any = LOG.info
) -> tuple[Any, Any]:
    """Run a Sweep's cases into out (out/cases.csv, out/sweep.json, out/runs/); returns (cases, records)."""
    out = Path(out)
    cases = sweep_cases(sweep, out, fmu_dir)
    log("sweep %s: %d cases of %s" % (sweep.path, len(cases), sweep.system.name))
    records, facts = run_study_cases(cases, out, sweep.collect, workers, scheduler, log)
    failed = [(c, r) for c, r in zip(cases, records) if r["status"] != "ok"]
    write_text(
        out / "sweep.json",
        json.dumps(
            {
                "sweep": str(sweep.path),
                "system": str(sweep.system),
                "cases": len(cases),
                "ok": len(cases) - len(failed),
                "failed": len(failed),
                **facts,
            },
            indent=2,
        )
        + "\n",
    )
    log(
        "sweep: %d cases, %d ok, %d failed, %d run now, %d reused, %.1f s; written %s/cases.csv"
        % (
            len(cases),
            len(cases) - len(failed),
            len(failed),
            facts["cases_run"],
            facts["cases_reused"],
            facts["wall_time_s"],
            out,
        )
    )
    for case, record in failed[:5]:
        log("  failed: %s: %s" % (", ".join("%s = %s" % kv for kv in case.parameters.items()), record["error"]))
    return cases, records


def to_dataset(sweep: Any, cases: Any, records: Any) -> Any:
    """The sweep's collected figures as an xarray.Dataset: a grid along one dimension a parameter (its values as
    coordinates), a table of cases along `case` (each parameter a coordinate); `status` and `error` per case."""
    import numpy as np
    import xarray as xr

    names = ["%s.%s" % c for c in sweep.columns]
    units = parameter_columns(cases)[1]
    if sweep.grid is not None:
        dims = names
        shape = [len(v) for v in sweep.grid]
        coords: dict[str, tuple[Any, ...]] = {
            n: (
                n,
                np.array(v, dtype=object if any(isinstance(x, str) for x in v) else None),
                {"units": units.get(n, "1")},
            )
            for n, v in zip(names, sweep.grid)
        }
    else:
        dims, shape = ["case"], [len(cases)]
        coords = {"case": ("case", np.arange(len(cases)))}
        for k, n in enumerate(names):
            column = [values[k] for _, values in sweep.rows]
            coords[n] = (
                "case",
                np.array(column, dtype=object if any(isinstance(x, str) for x in column) else None),
                {"units": units.get(n, "1")},
            )
    data: dict[str, tuple[Any, ...]] = {}
    for key in sweep.collect:
        column = [collected(r.get("summary"), key) if r else None for r in records]
        values = np.array([np.nan if v is None else float(v) for v in column]).reshape(shape)
        data[key] = (dims, values, {"units": summary_unit(key)})
    data["status"] = (dims, np.array([r["status"] for r in records], dtype=object).reshape(shape))
    data["error"] = (dims, np.array([r.get("error") or "" for r in records], dtype=object).reshape(shape))
    return xr.Dataset(data, coords=coords, attrs={"system": str(sweep.system)})


def summary_unit(key):
    """The SI unit of a summary figure, from its name's suffix (mean_power_W: W, max_abs_displacement_m: m)."""
    for suffix, unit in (("_W", "W"), ("_J", "J"), ("_m", "m"), ("_s", "s")):
        if key.endswith(suffix) or suffix[1:] + "." in key:
            return unit
    return "1"
