"""`orchestrator optimize`: tune start values (a PTO's damping and stiffness) to maximize a summary figure (the mean
power), within bounds and constraints, each evaluation a run on the study engine (Dask), resumable.

Derivative-free and bounded (scipy.optimize): a first grid of evaluations runs in parallel on the workers, then
Brent's bounded method (one parameter) or Nelder-Mead within the bounds (two or more) refines from the grid's
best point. Each evaluation is a case of the study engine in DIR/evaluations/<key>/: a restarted optimization
asks for the same points (the method is deterministic) and finds them finished, so it runs only what is left.
Outputs: DIR/history.csv (every evaluation in order), DIR/optimum.json, DIR/optimum.png.
"""

from __future__ import annotations

import json
import logging
import math
import re
import threading
from dataclasses import dataclass
from pathlib import Path

from ..cosim.outdir import write_atomic
from ..errors import UserError
from .engine import Case, assign_keys, dask_client, finished_record, run_case

LOG = logging.getLogger(__name__)

#: evaluations of the first grid: per parameter (one parameter), per axis (two or more)
GRID_1D, GRID_ND = 6, 4
#: the refinement stops when the parameters move less than this fraction of their ranges
XTOL = 1e-3
#: a variable whose positive bounds span this ratio or more is searched on a log scale (a damping from 1e3 to 1e9)
LOG_SPAN = 1e3
MAX_EVALUATIONS = 200
#: summary keys under a shorter name
ALIASES = {"max_abs_z_m": "max_abs_displacement_m"}
#: how often [s] an evaluation waiting for its cases looks whether the optimization was stopped (from another thread)
STOP_POLL = 0.2
_CONSTRAINT = re.compile(r"^\s*([A-Za-z_][\w.]*)\s*(<=|>=)\s*([-+0-9.eE]+)\s*$")


class Stopped(Exception):
    """An optimization ended by its `stopping` event (its caller was interrupted)."""


@dataclass
class Variable:
    """A start value the optimizer varies: 'component.variable' within [low, high] (SI units)."""

    name: str
    low: float
    high: float


@dataclass
class Constraint:
    """A summary key bounded: key <= limit or key >= limit."""

    key: str
    sense: str
    limit: float

    def violation(self, summary) -> float:
        value = summary.get(ALIASES.get(self.key, self.key))
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            return math.inf
        excess = value - self.limit if self.sense == "<=" else self.limit - value
        return max(0.0, excess)


def parse_vary(text: str) -> Variable:
    """'pto.c:1e4:1e6' -> Variable; UserError for anything else."""
    from ..cosim.types import from_text

    parts = text.split(":")
    try:
        if len(parts) != 3 or "." not in parts[0]:
            raise ValueError
        low, high = from_text(parts[1], "Real"), from_text(parts[2], "Real")  # decimal digits: not 1_0
    except ValueError:
        raise UserError("--vary", 0, text, "expected COMPONENT.VARIABLE:LOW:HIGH, e.g. pto.c:1e4:1e6") from None
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise UserError(
            "--vary",
            0,
            text,
            "the bounds must be finite with LOW < HIGH (got %g, %g): the range is empty" % (low, high),
        )
    return Variable(parts[0], low, high)


def parse_constraint(text: str) -> Constraint:
    """'max_abs_z_m<=2' -> Constraint; UserError for anything else."""
    match = _CONSTRAINT.match(text)
    try:
        if not match:
            raise ValueError
        limit = float(match.group(3))
    except ValueError:
        raise UserError(
            "--constraint", 0, text, "expected KEY<=LIMIT or KEY>=LIMIT with a summary key, e.g. max_abs_z_m<=2"
        ) from None
    return Constraint(match.group(1), match.group(2), limit)


def check_variables(system, variables: list[Variable]) -> None:
    """Refuse a variable the system does not have, one given twice, one that is not a Real parameter or input start
    (or an input a connection drives: it overwrites the start every step), bounds that are not numbers with low <
    high, and bounds outside the range the FMU declares."""
    driven = {"%s.%s" % c.target for c in system.connections}
    seen = set()
    for v in variables:
        if not isinstance(v, Variable):
            raise UserError("vary", 0, repr(v), "expected {component.variable: (low, high)} or Variable objects")
        if v.name in seen:
            raise UserError("--vary", 0, v.name, "%s is varied twice: give it once" % v.name)
        seen.add(v.name)
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in (v.low, v.high)) or not (
            math.isfinite(v.low) and math.isfinite(v.high) and v.low < v.high
        ):
            raise UserError(
                "--vary", 0, v.name, "the bounds must be finite numbers with low < high (got %r, %r)" % (v.low, v.high)
            )
        if v.name in driven:
            raise UserError(
                "--vary",
                0,
                v.name,
                "%s is an input a connection drives: it is overwritten every step; vary a parameter" % v.name,
            )
        component, _, name = v.name.partition(".")
        if component not in system.components or name not in system.components[component].variables:
            raise UserError("--vary", 0, v.name, "the system has no start value %s" % v.name)
        var = system.components[component].variables[name]
        if var.type != "Real" or var.causality not in ("parameter", "input"):
            raise UserError(
                "--vary",
                0,
                v.name,
                "%s is a %s %s; the optimizer varies Real parameters" % (v.name, var.causality, var.type),
            )
        lo, hi = var.minimum, var.maximum
        if (lo is not None and v.low < lo) or (hi is not None and v.high > hi):
            raise UserError(
                "--vary",
                0,
                v.name,
                "the bounds [%g, %g] %s leave the FMU's declared range [%s, %s]"
                % (v.low, v.high, var.unit, "-inf" if lo is None else "%g" % lo, "inf" if hi is None else "%g" % hi),
            )


def wave_start_values(system, kind: str, values: tuple[float, float]) -> dict:
    """{'wave.Hs': .., 'wave.Tp': ..} (kind 'irregular') or {'wave.H': .., 'wave.T': ..} ('regular') for the
    system's wave component of that kind; UserError when it has none."""
    names = ("Hs", "Tp") if kind == "irregular" else ("H", "T")
    found = [n for n, c in system.components.items() if all(v in c.variables for v in names)]
    if not found:
        raise UserError(
            system.path, 0, "components", "no %s-wave component (with %s and %s) to set" % (kind, names[0], names[1])
        )
    from ..cosim.system import check_start

    wave = "wave" if "wave" in found else found[0]
    option = "--sea" if kind == "irregular" else "--regular"
    for name, value in zip(names, values):
        if not (math.isfinite(value) and value > 0):
            raise UserError(option, 0, name, "%g must be > 0" % value)
        check_start(option, 0, name, system.components[wave], name, float(value))  # within the FMU's range
    return {"%s.%s" % (wave, n): float(v) for n, v in zip(names, values)}


def summary_keys(system) -> list[str]:
    """The scalar summary keys a run of the system reports (what an objective or a constraint may name)."""
    keys = []
    if "power" in system.report:
        keys.append("mean_power_W")
    if "displacement" in system.report:
        keys += ["max_abs_displacement_m", "max_abs_z_m"]
    if "contacts" in system.report:
        keys.append("stop_contacts")
    return keys


@dataclass
class Evaluation:
    point: tuple  # the variables' values
    objective: float  # nan when the run failed
    violations: tuple  # per constraint, 0 when met
    status: str
    run_dir: str
    reused: bool

    @property
    def feasible(self) -> bool:
        return self.status == "ok" and math.isfinite(self.objective) and not any(self.violations)


class Optimization:
    """The evaluations of one optimization, run on a Dask client, kept in order; see optimize(). An evaluation of a
    point runs one case per variant (the seeds of a sea: every point sees the same seas) and takes the mean of
    their objectives and the worst of their constraints."""

    def __init__(
        self,
        system_path,
        variables,
        objective,
        maximize,
        constraints,
        start_values,
        out,
        client,
        stop_time=None,
        window=None,
        fmu_dir=None,
        variants=None,
        log=LOG.info,
    ):
        self.system_path, self.variables, self.objective = str(system_path), variables, objective
        self.maximize, self.constraints, self.start_values = maximize, constraints, dict(start_values or {})
        self.out, self.client, self.stop_time, self.log = Path(out), client, stop_time, log
        self.window, self.fmu_dir, self.variants = window, fmu_dir, list(variants or [{}])
        self.history: list[Evaluation] = []
        self._known: dict = {}
        self.units: dict = {}
        #: set (by the thread that was interrupted) to end the optimization running in another thread within STOP_POLL
        self.stopping = threading.Event()

    def cases(self, point):
        """The point's cases, one per variant, with their keys and folders (out/evaluations/<key>)."""
        cases = []
        for variant in self.variants:
            parameters = {**self.start_values, **variant, **{v.name: float(x) for v, x in zip(self.variables, point)}}
            cases.append(
                Case(
                    self.system_path, parameters, "", stop_time=self.stop_time, window=self.window, fmu_dir=self.fmu_dir
                )
            )
        assign_keys(cases)
        for case in cases:
            case.out = str(self.out / "evaluations" / case.key)
        return cases

    def evaluate(self, points) -> list[Evaluation]:
        """Run the points not run before (their cases in parallel), in order; finished cases are reused."""
        points = [tuple(float(x) for x in p) for p in points]
        todo = {}
        for p in points:
            if p not in self._known and p not in todo:
                todo[p] = [(case, finished_record(case)) for case in self.cases(p)]
        if self.stopping.is_set():
            raise Stopped
        futures = {
            (p, k): self.client.submit(run_case, case, pure=False)
            for p, pairs in todo.items()
            for k, (case, record) in enumerate(pairs)
            if record is None
        }
        results = []
        for p in points:
            if p not in self._known:
                records = [
                    record if record is not None else self._wait(futures[(p, k)])
                    for k, (case, record) in enumerate(todo[p])
                ]
                reused = all(record is not None for _, record in todo[p])
                self._known[p] = self._record(p, records, reused)
                self.history.append(self._known[p])
                self._progress(self._known[p])
            results.append(self._known[p])
        return results

    def _wait(self, future):
        """The record of a case's future, polled every STOP_POLL so that a stop ends the wait.

        (Not ``future.result(timeout=...)``: Dask's timeout can race the result and raise from inside its
        ``sync``; ``done()`` is a local look at the future's state.)
        """
        while not future.done():
            if self.stopping.wait(STOP_POLL):  # (the cluster's end cancels the case)
                raise Stopped
        return future.result()

    def _record(self, point, records, reused):
        key = ALIASES.get(self.objective, self.objective)
        values, violations = [], [0.0] * len(self.constraints)
        ok = all(r.get("status") == "ok" for r in records)
        for record in records:
            summary = record.get("summary") or {}
            value = summary.get(key)
            if record.get("status") == "ok" and not isinstance(value, (int, float)):
                raise UserError(
                    "--objective",
                    0,
                    self.objective,
                    "the runs' summaries have no number %s; the summary has %s"
                    % (self.objective, ", ".join(sorted(k for k, v in summary.items() if isinstance(v, (int, float))))),
                )
            if ok:
                assert isinstance(value, (int, float))  # checked above for every run that is ok
                values.append(float(value))
            violations = [max(a, c.violation(summary)) for a, c in zip(violations, self.constraints)]
        status = "ok" if ok else "failed"
        objective = sum(values) / len(values) if ok else math.nan
        return Evaluation(point, objective, tuple(violations), status, str(records[0].get("run_dir")), reused)

    def _progress(self, e):
        self.log(
            "  [%d] %s: %s = %.6g%s%s"
            % (
                len(self.history),
                ", ".join("%s = %.6g" % (v.name, x) for v, x in zip(self.variables, e.point)),
                self.objective,
                e.objective,
                "" if e.feasible else " (infeasible)" if e.status == "ok" else " (failed)",
                " (reused)" if e.reused else "",
            )
        )

    def unit(self, point) -> list[float]:
        """A point's place in the unit box the method searches (a log scale for a variable spanning LOG_SPAN)."""
        return [
            math.log(x / v.low) / math.log(v.high / v.low) if self.logarithmic(v) else (x - v.low) / (v.high - v.low)
            for v, x in zip(self.variables, point)
        ]

    @staticmethod
    def logarithmic(v) -> bool:
        return v.low > 0 and v.high / v.low >= LOG_SPAN

    def score(self, e: Evaluation, scale: float) -> float:
        """What the method minimizes: -objective (or +) and, for a constraint not met, a penalty above every
        feasible score; a failed run (one that diverged) scores above them all, the more the farther it is from
        the best feasible evaluation (so that the method turns back towards it)."""
        if e.status != "ok" or not math.isfinite(e.objective):
            best = self.best()
            if best is None:
                return 1e3 * scale
            distance = math.dist(self.unit(e.point), self.unit(best.point))
            return 1e3 * scale * (1.0 + distance)
        value = -e.objective if self.maximize else e.objective
        excess = sum(e.violations)
        return value + (10.0 * scale * (1.0 + excess) if excess else 0.0)

    def best(self) -> Evaluation | None:
        feasible = [e for e in self.history if e.feasible]
        if not feasible:
            return None
        return max(feasible, key=lambda e: e.objective) if self.maximize else min(feasible, key=lambda e: e.objective)

    def tune(self, max_evaluations=MAX_EVALUATIONS) -> Evaluation | None:
        """Run the method (the grid, then Brent or Nelder-Mead in the unit box of the bounds); the best feasible
        evaluation, or None."""
        import numpy as np
        from scipy import optimize as scipy_optimize

        def point(u):
            return tuple(
                v.low * (v.high / v.low) ** x if self.logarithmic(v) else v.low + x * (v.high - v.low)
                for v, x in zip(self.variables, np.clip(np.asarray(u, dtype=float), 0.0, 1.0))
            )

        n = len(self.variables)
        axis = np.linspace(0.0, 1.0, GRID_1D if n == 1 else GRID_ND)
        grid = [tuple(u) for u in np.array(np.meshgrid(*[axis] * n, indexing="ij")).reshape(n, -1).T]
        try:
            first = self.evaluate([point(u) for u in grid[:max_evaluations]])
            if len(grid) > max_evaluations:
                raise StopIteration
            scale = max([abs(e.objective) for e in first if math.isfinite(e.objective)] + [1e-300])
            ranked = sorted(range(len(grid)), key=lambda k: self.score(first[k], scale))

            def f(u):
                if len(self.history) >= max_evaluations:
                    raise StopIteration
                return self.score(self.evaluate([point(np.atleast_1d(u))])[0], scale)

            best_u = np.array(grid[ranked[0]])
            if n == 1:
                step = axis[1] - axis[0]
                lo, hi = max(0.0, best_u[0] - step), min(1.0, best_u[0] + step)
                scipy_optimize.minimize_scalar(
                    lambda u: f(np.array([u])), bounds=(lo, hi), method="bounded", options={"xatol": XTOL}
                )
            else:
                scipy_optimize.minimize(
                    f,
                    best_u,
                    method="Nelder-Mead",
                    bounds=[(0.0, 1.0)] * n,
                    options={
                        "xatol": XTOL,
                        "fatol": 1e-5 * scale,
                        "initial_simplex": _simplex(best_u, 0.5 / (GRID_ND - 1)),
                    },
                )
        except StopIteration:
            self.log("  stopped at %d evaluations (max_evaluations)" % len(self.history))
        return self.best()

    @property
    def method(self) -> str:
        n = len(self.variables)
        logs = [v.name for v in self.variables if self.logarithmic(v)]
        return "a grid of %d, then %s%s" % (
            GRID_1D if n == 1 else GRID_ND**n,
            "Brent's bounded method (scipy.optimize.minimize_scalar)"
            if n == 1
            else "Nelder-Mead within the bounds (scipy.optimize.minimize)",
            ", on a log scale of %s (bounds %g times apart or more)" % (", ".join(logs), LOG_SPAN) if logs else "",
        )


def evaluation_budget(max_evaluations) -> int:
    """The evaluation budget: MAX_EVALUATIONS for None; UserError unless a whole number of at least 1."""
    if max_evaluations is None:
        return MAX_EVALUATIONS
    if isinstance(max_evaluations, bool) or not isinstance(max_evaluations, int) or max_evaluations < 1:
        raise UserError(
            "--max-evaluations",
            0,
            str(max_evaluations),
            "give a whole number of evaluations, at least 1 (default %d)" % MAX_EVALUATIONS,
        )
    return max_evaluations


def check_constraints(constraints) -> None:
    """Refuse a constraint that is not key <= limit or key >= limit with a finite limit (the API's Constraint)."""
    for c in constraints:
        if not isinstance(c, Constraint):
            raise UserError("constraints", 0, repr(c), "expected {key: (sense, limit)} or Constraint objects")
        if c.sense not in ("<=", ">="):
            raise UserError(
                "--constraint", 0, c.key, "the sense %r is not one of <= and >= (a bound includes its limit)" % c.sense
            )
        if isinstance(c.limit, bool) or not isinstance(c.limit, (int, float)) or not math.isfinite(c.limit):
            raise UserError("--constraint", 0, c.key, "the limit %r is not a finite number" % (c.limit,))


def check_problem(system, variables, objective, constraints):
    """Refuse variables, an objective or constraints the system cannot take (see check_variables, summary_keys)."""
    check_variables(system, variables)
    check_constraints(constraints)
    keys = summary_keys(system)
    for key, option in [(objective, "--objective")] + [(c.key, "--constraint") for c in constraints]:
        if key not in keys:
            raise UserError(
                option,
                0,
                key,
                "not a figure the runs of %s report; use one of %s (the system's report section decides which)"
                % (Path(system.path).name, ", ".join(keys) or "none"),
            )


def units_of(system, variables) -> dict:
    """{variable name: its unit} in the system's FMUs."""
    return {
        v.name: system.components[v.name.partition(".")[0]].variables[v.name.partition(".")[2]].unit for v in variables
    }


def optimize(
    system,
    variables,
    objective="mean_power_W",
    maximize=True,
    constraints=(),
    start_values=None,
    out="results/optimize",
    workers=None,
    scheduler=None,
    stop_time=None,
    max_evaluations=MAX_EVALUATIONS,
    log=LOG.info,
) -> dict:
    """Tune `variables` (Variable: a start value and its bounds) of the system file to maximize (or minimize) a
    summary key (`objective`, default the mean power [W]) under constraints (Constraint); start_values fixes others
    (a sea: {"wave.Hs": 2.0, "wave.Tp": 8.0}). Writes out/history.csv, optimum.json, optimum.png; returns the
    optimum document (`parameters` {name: value}, `objective`, `evaluations`, `reused`, `feasible`...)."""
    from ..cosim.system import load_system

    max_evaluations = evaluation_budget(max_evaluations)
    loaded = load_system(system, start_values or {}, stop_time=stop_time)  # a stop time is checked here, not per run
    check_problem(loaded, variables, objective, constraints)
    from ..cosim import outdir

    out = outdir.prepare(out)
    for name in ("evaluations", "history.csv"):  # never followed out of the folder, nor a folder for a file
        path = out / name
        if path.is_symlink() or (name != "evaluations" and path.is_dir()):
            raise UserError(path, 0, "--out", "is a link or a folder where the optimization writes its own: remove it")
    with outdir.locked(out, outdir.command_line()), dask_client(workers, scheduler) as client:
        run = Optimization(
            system, variables, objective, maximize, constraints, start_values, out, client, stop_time=stop_time, log=log
        )
        run.units = units_of(loaded, variables)
        log("optimize %s: %d parameter(s), %s" % (Path(system).name, len(variables), run.method))
        best = run.tune(max_evaluations)
    document = {
        "system": str(system),
        "parameters": {v.name: float(x) for v, x in zip(variables, best.point)} if best else None,
        "objective": {
            "key": objective,
            "value": best.objective if best else None,
            "sense": "max" if maximize else "min",
        },
        "evaluations": len(run.history),
        "reused": sum(e.reused for e in run.history),
        "feasible": best is not None,
        "constraints": ["%s %s %g" % (c.key, c.sense, c.limit) for c in constraints],
        "bounds": {v.name: [v.low, v.high] for v in variables},
        "start_values": dict(start_values or {}),
        "method": run.method,
        "run_dir": best.run_dir if best else None,
    }
    _write_history(out / "history.csv", run)
    write_atomic(out / "optimum.json", json.dumps(document, indent=1) + "\n")
    _plot(outdir.clear_link(out / "optimum.png"), run, best)
    return document


def _simplex(u0, size):
    """A Nelder-Mead start simplex about u0 inside the unit box: a step of `size` along each axis, inward."""
    import numpy as np

    vertices = [np.array(u0, dtype=float)]
    for k in range(len(u0)):
        v = np.array(u0, dtype=float)
        v[k] = v[k] + size if v[k] + size <= 1.0 else v[k] - size
        vertices.append(v)
    return np.array(vertices)


def _write_history(path, run):
    names = ["%s [%s]" % (v.name, run.units.get(v.name, "1")) for v in run.variables]
    header = (
        ["evaluation"]
        + names
        + ["%s [%s]" % (run.objective, _key_unit(run.objective))]
        + ["violation %s%s%g" % (c.key, c.sense, c.limit) for c in run.constraints]
        + ["feasible", "status", "run_dir"]
    )
    lines = [",".join(header)]
    for k, e in enumerate(run.history, 1):
        lines.append(
            ",".join(
                [str(k)]
                + ["%.17g" % x for x in e.point]
                + ["%.17g" % e.objective]
                + ["%.17g" % v for v in e.violations]
                + [str(e.feasible).lower(), e.status, e.run_dir]
            )
        )
    write_atomic(path, "\n".join(lines) + "\n")


def _key_unit(key):
    """The unit a summary key's name ends with (mean_power_W: W), or 1."""
    tail = key.rsplit("_", 1)[-1]
    return tail if tail in ("W", "m", "J", "s") else "1"


def _plot(path, run, best):
    from .plots import _pyplot

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    points = [e for e in run.history if math.isfinite(e.objective)]
    if len(run.variables) == 1:
        xs = [e.point[0] for e in points]
        ax.plot(xs, [e.objective for e in points], "o", color="C0", label="evaluations")
        if best:
            ax.plot([best.point[0]], [best.objective], "*", color="C3", ms=14, label="optimum")
        ax.set_xlabel("%s [%s]" % (run.variables[0].name, run.units.get(run.variables[0].name, "1")))
        ax.set_ylabel("%s [%s]" % (run.objective, _key_unit(run.objective)))
    else:
        sc = ax.scatter([e.point[0] for e in points], [e.point[1] for e in points], c=[e.objective for e in points])
        fig.colorbar(sc, ax=ax, label="%s [%s]" % (run.objective, _key_unit(run.objective)))
        if best:
            ax.plot([best.point[0]], [best.point[1]], "*", color="C3", ms=14, label="optimum")
        ax.set_xlabel("%s [%s]" % (run.variables[0].name, run.units.get(run.variables[0].name, "1")))
        ax.set_ylabel("%s [%s]" % (run.variables[1].name, run.units.get(run.variables[1].name, "1")))
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("%d evaluations" % len(run.history))
    fig.savefig(path, dpi=100)
    plt.close(fig)
