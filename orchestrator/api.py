"""The Python API: load and run systems of FMUs, sweep them, and get a device's power matrix and annual
energy, with typed values in and numpy / xarray out. The `orchestrator` command is a thin layer over
these functions.

The examples run from the repository's root once the FMUs are built (`make build`).
"""

from __future__ import annotations

import logging
import math
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .cosim import checkpoint
from .cosim.results import Result
from .cosim.runner import Progress, Runner
from .cosim.system import OPTIONS, System
from .cosim.system import load_system as _load_system
from .errors import Interrupted, RunError, UserError
from .progress import case_bar, run_bar

if TYPE_CHECKING:
    import xarray as xr

LOG = logging.getLogger("orchestrator")

PathLike = str | Path
SystemSource = System | PathLike | Mapping[str, Any]

__all__ = [
    "Interrupted",
    "Result",
    "RunError",
    "System",
    "UserError",
    "annual_energy",
    "load_system",
    "power_matrix",
    "resume",
    "simulate",
    "sweep",
]


def load_system(
    source: PathLike | Mapping[str, Any],
    start_values: Mapping[str, Any] | None = None,
    *,
    fmu_dir: PathLike | None = None,
    **experiment: Any,
) -> System:
    """Read and check a system of FMUs.

    Parameters
    ----------
    source : path or mapping
        A system YAML file, or the same document as a Python mapping (its relative FMU paths are then
        taken from the working directory).
    start_values : mapping, optional
        ``{"component.variable": value}`` over the file's start values, in SI units (a number, a
        bool, a text, a list for an array).
    fmu_dir : path, 'c' or 'python', optional
        Where to look for an FMU that is not where the file says; or 'c': each component's C FMU
        (``orchestrator build --target c``) where one is built beside its Python FMU, 'python' (the
        default): the FMUs the file names. ``summary["fmus"]`` says which ran.
    **experiment
        Experiment settings over the file's: ``stop_time``, ``step_size`` [s], ``algorithm``
        ('gauss-seidel', 'jacobi'), ``input_approximation`` ('midpoint', 'zoh'), ``coupling``,
        ``events``, ``feedthrough`` ..., and ``record_interval`` [s] over the file's ``record.interval``.

    Returns
    -------
    System
        The checked system (its FMUs' model descriptions read, nothing instantiated).

    Raises
    ------
    UserError
        A problem in the input, naming the file, the place and the fix.

    Examples
    --------
    >>> import orchestrator
    >>> s = orchestrator.load_system("systems/hydro_regular.yaml", {"wave.H": 2.0}, stop_time=20.0)
    >>> s.components["wave"].start["H"], s.stop_time, s.steps
    (2.0, 20.0, 2000)
    """
    unknown = set(experiment) - set(OPTIONS)
    if unknown:
        raise TypeError(
            "unknown experiment settings: %s (known: %s)" % (", ".join(sorted(unknown)), ", ".join(OPTIONS))
        )
    return _load_system(source, dict(start_values or {}), fmu_dir=fmu_dir, **experiment)


def _system(
    source: SystemSource, start_values: Mapping[str, Any] | None, fmu_dir: PathLike | None, experiment: dict[str, Any]
) -> System:
    """A System from any source; a System given with changes is loaded again from its provenance with them."""
    if isinstance(source, System):
        if not start_values and fmu_dir is None and all(v is None for v in experiment.values()):
            return source
        prov = source.provenance
        values = dict(prov.get("start_values") or {}, **dict(start_values or {}))
        options = dict(prov.get("options") or {}, **{k: v for k, v in experiment.items() if v is not None})
        return load_system(prov["system"] or prov["document"], values, fmu_dir=fmu_dir or prov.get("fmus"), **options)
    return load_system(source, start_values, fmu_dir=fmu_dir, **experiment)


def _system_file(system: SystemSource, study: str) -> PathLike:
    """The file of a system a study runs (its workers load it again): a path, or a System loaded from one."""
    path = system.provenance.get("system") if isinstance(system, System) else system
    if not path or isinstance(path, Mapping):
        raise TypeError("%s runs a system file (its workers load it): give its path" % study)
    return path


def simulate(
    system: SystemSource,
    start_values: Mapping[str, Any] | None = None,
    *,
    stop_time: float | None = None,
    step_size: float | None = None,
    out: PathLike | None = None,
    fmu_dir: PathLike | None = None,
    checkpoint_every: float | None = None,
    progress: Progress | bool = True,
    handle_signals: bool = False,
    kernel: str | None = None,
    in_memory: bool = True,
    **experiment: Any,
) -> Result:
    """Run a system of FMUs to its stop time.

    Parameters
    ----------
    system : System, path or mapping
        A loaded System, a system YAML file or its document as a mapping.
    start_values : mapping, optional
        ``{"component.variable": value}`` [SI units] over the system's start values.
    stop_time, step_size : float, optional
        [s], over the system's experiment; other experiment settings as keywords (see load_system).
    out : path, optional
        An output folder: results.csv and summary.json are written there as `orchestrator run` writes
        them (the folder is locked for the run). Without it the run stays in memory.
    checkpoint_every : float, optional
        [s] of simulated time between checkpoints in ``out`` (continue with :func:`resume`).
    progress : bool or callable
        True (default): a progress bar of the simulated time on stderr when it is a terminal, or in a notebook
        (into a pipe nothing); False: none;
        a callable: ``progress(t, t_start, t_stop, wall_s)``, called at most every 2 s.
    handle_signals : bool
        SIGINT and SIGTERM stop the run at a step boundary (main thread only; the CLI sets it).
    kernel : str, optional
        The step loop: ``"auto"`` (the compiled loop where the system allows it, else the Python kernel;
        ``result.summary["kernel"]`` says which ran, ``"kernel_note"`` why not the compiled one), ``"compiled"``
        (a UserError where it cannot run) or ``"python"``; default: $WEC_FMU_KERNEL, else ``"auto"``. Both give
        the same results.csv, bit for bit.
    in_memory : bool
        Keep every recorded row in memory (default); False, with ``out``: the rows go to out/results.csv only,
        and the Result reads it when first used (a long run, as `orchestrator run` makes it).

    Returns
    -------
    Result
        ``result.time`` [s], ``result["buoy.z"]`` (numpy arrays), ``result.units``,
        ``result.summary``, ``to_xarray()``, ``to_pandas()``.

    Raises
    ------
    UserError
        Bad input (file, place, fix).
    RunError
        The run stopped early (an FMU failed, a value became NaN): ``exc.result`` holds what was recorded
        (and ``out`` keeps it); Interrupted (a RunError) after SIGINT or SIGTERM with handle_signals.

    Examples
    --------
    >>> import orchestrator
    >>> r = orchestrator.simulate("systems/hydro_regular.yaml", {"wave.H": 2.0}, stop_time=20.0)
    >>> r.units["buoy.z"], len(r.time), float(r.time[-1])   # recorded every 50 ms
    ('m', 401, 20.0)
    >>> bool(abs(r["buoy.z"]).max() < 2.0), r.summary["complete"]
    (True, True)
    """
    if checkpoint_every is not None and (
        isinstance(checkpoint_every, bool)
        or not isinstance(checkpoint_every, (int, float))
        or not (math.isfinite(checkpoint_every) and checkpoint_every > 0)
        or out is None
    ):
        raise UserError(
            "checkpoint_every",
            0,
            repr(checkpoint_every),
            "a checkpoint interval is a number of seconds > 0, with `out` (the folder the checkpoints go to)",
        )
    if not in_memory and out is None:
        raise UserError("in_memory", 0, "False", "a run kept out of memory needs `out` (the folder its rows go to)")
    loaded = _system(system, start_values, fmu_dir, dict(experiment, stop_time=stop_time, step_size=step_size))
    folder = Path(out) if out is not None else None

    def result(summary: dict[str, Any]) -> Result:
        if runner.memory is None:
            assert folder is not None
            return Result.on_disk(folder / "results.csv", summary, folder)
        return Result.from_rows(runner.rows, runner.memory.times, runner.memory.values, summary, folder)

    with run_bar(progress, loaded.name, loaded.start_time, loaded.stop_time) as report:
        runner = Runner(
            loaded,
            out,
            report,
            LOG.warning,
            checkpoint_every=checkpoint_every,
            provenance=dict(loaded.provenance, checkpoint_every=checkpoint_every),
            memory=in_memory,
            handle_signals=handle_signals,
            kernel=kernel,
        )
        try:
            summary = runner.run()
        except RunError as exc:  # what was recorded goes with the error
            exc.result = result(getattr(runner, "summary", {}))
            raise
    return result(summary)


def resume(
    folder: PathLike,
    *,
    checkpoint_every: float | None = None,
    progress: Progress | bool = True,
    handle_signals: bool = False,
    kernel: str | None = None,
) -> Result:
    """Continue a checkpointed run (``simulate(..., out=DIR, checkpoint_every=S)`` or `orchestrator run
    --checkpoint-every S`) in its folder, to the same results as a run that was never stopped.

    progress, kernel
        As :func:`simulate`'s (either loop continues a checkpoint of either).

    Returns
    -------
    Result
        Every row of DIR/results.csv, those before the checkpoint included.

    Examples
    --------
    A run stopped part-way (here by a SIGINT 1 s after it started, as Ctrl-C would) and continued:

    >>> import orchestrator, os, signal, tempfile
    >>> folder = tempfile.mkdtemp()
    >>> _ = signal.signal(signal.SIGALRM, lambda *_: os.kill(os.getpid(), signal.SIGINT))
    >>> _ = signal.setitimer(signal.ITIMER_REAL, 1.0)
    >>> try:
    ...     orchestrator.simulate("systems/paper_2dof.yaml", stop_time=60.0, out=folder, checkpoint_every=1.0,
    ...                           handle_signals=True)
    ... except orchestrator.Interrupted as exc:
    ...     print("stopped at t = %.1f s" % exc.result.time[-1] if exc.result.time[-1] < 60 else "too fast")
    stopped at t = ...
    >>> r = orchestrator.resume(folder)
    >>> r.summary["complete"], len(r.time), float(r.time[-1])
    (True, 6001, 60.0)
    """
    data, states = checkpoint.read(folder)
    loaded = checkpoint.system_of(data)
    every = checkpoint_every or data["provenance"].get("checkpoint_every")
    with run_bar(progress, loaded.name, loaded.start_time, loaded.stop_time) as report:
        runner = Runner(
            loaded,
            folder,
            report,
            LOG.warning,
            checkpoint_every=every,
            resume=(data, states),
            provenance=dict(loaded.provenance, checkpoint_every=every),
            handle_signals=handle_signals,
            kernel=kernel,
        )
        summary = runner.run()
    return Result.on_disk(Path(folder) / "results.csv", summary, Path(folder))


def sweep(
    system: SystemSource,
    parameters: Mapping[str, Sequence[Any]] | None = None,
    cases: Any = None,
    *,
    stop_time: float | None = None,
    step_size: float | None = None,
    collect: Sequence[str] | None = None,
    out: PathLike | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    fmu_dir: PathLike | None = None,
    log: Callable[[str], None] = LOG.info,
    progress: bool = True,
) -> xr.Dataset:
    """Run a system over a grid of start values or a table of cases, on Dask, and collect summary figures.

    Parameters
    ----------
    system : System or path
        A system file (or a System loaded from one: the workers load it again); or, with neither
        ``parameters`` nor ``cases``, a sweep file (the YAML `orchestrator sweep` runs: its system, grid or
        cases, stop time, step and collected keys).
    parameters : mapping, optional
        A grid: ``{"component.variable": [values]}``; every combination is a case.
    cases : pandas.DataFrame or mapping of columns, optional
        A table: one column a ``component.variable`` (optionally ``"wave.H [m]"``), one row a case.
    stop_time, step_size : float, optional
        [s] of every run.
    collect : sequence of str, optional
        Summary keys to gather (default ``mean_power_W``, ``max_abs_displacement_m``, ``stop_contacts``;
        also ``energy_totals_J.<component.variable>`` ...).
    out : path, optional
        The study folder (cases.csv, sweep.json, sweep.nc, one folder a run); started again into the same
        folder, only the cases that did not finish run. Default: a temporary folder, removed after.
    workers, scheduler
        Dask: local worker processes (default: the number of cores), or a scheduler's address.
    progress : bool
        A progress bar of the cases done on stderr (default); Dask's own log lines are kept out unless
        ``dask.config.set({"wec-fmu.dask-logs": True})``.

    Returns
    -------
    xarray.Dataset
        A grid along one dimension a parameter; a table along ``case``. One variable a collected figure
        (units in attrs), and ``status``, ``error`` per case.

    Examples
    --------
    >>> import orchestrator
    >>> ds = orchestrator.sweep("systems/paper_1dof.yaml", {"wave.H": [0.25, 0.5]}, stop_time=2.0, workers=1)
    >>> ds["mean_power_W"].dims, ds["wave.H"].values.tolist(), ds["wave.H"].attrs["units"]
    (('wave.H',), [0.25, 0.5], 'm')
    >>> round(float(ds["mean_power_W"][1] / ds["mean_power_W"][0]), 1)   # the paper's force grows as H^2
    16.0
    """
    from .studies import sweep as study

    if parameters is None and cases is None:
        if stop_time is not None or step_size is not None or collect is not None:
            raise TypeError("a sweep file sets its own stop_time, step_size and collect: give them there")
        sweep_file = _system_file(system, "a sweep")
        spec = study.load_sweep(sweep_file, fmu_dir)
        spec.path = Path(sweep_file).resolve()
        return _run_sweep(spec, out, workers, scheduler, fmu_dir, log, progress)
    if parameters is not None and cases is not None:
        raise TypeError("give either parameters (a grid) or cases (a table), one of the two")
    collect = DEFAULT_COLLECT if collect is None else collect
    path = _system_file(system, "a sweep")
    loaded = load_system(path, fmu_dir=fmu_dir)
    if parameters is not None:
        columns, rows, grid = study.grid_rows("<parameters>", loaded, parameters)
    else:
        header = [str(c) for c in getattr(cases, "columns", [])]
        if len(set(header)) != len(header):  # to_dict would keep one of a column given twice
            twice = sorted({c for c in header if header.count(c) > 1})
            raise UserError("<cases>", 0, "header", "%s is a column twice: give it once" % ", ".join(twice))
        table = cases.to_dict(orient="list") if hasattr(cases, "to_dict") else dict(cases)
        names = list(table)
        lengths = {len(v) for v in table.values()}
        if len(lengths) != 1:
            raise UserError("<cases>", 0, "", "the columns have different lengths: %s" % sorted(lengths))
        numbered = [(0, names)] + [(k + 1, [table[n][k] for n in names]) for k in range(lengths.pop())]
        (columns, rows), grid = study.table_rows("<cases>", loaded, numbered, Path.cwd()), None
    for key in collect:
        study.check_collect_key("<collect>", 0, key)
    spec = study.Sweep(Path("<api>"), Path(path).resolve(), columns, rows, stop_time, step_size, list(collect), grid)
    return _run_sweep(spec, out, workers, scheduler, fmu_dir, log, progress)


#: the summary keys a sweep gathers unless told
DEFAULT_COLLECT = ("mean_power_W", "max_abs_displacement_m", "stop_contacts")


def _run_sweep(
    spec: Any,
    out: PathLike | None,
    workers: int | None,
    scheduler: str | None,
    fmu_dir: PathLike | None,
    log: Callable[[str], None],
    progress: bool,
) -> xr.Dataset:
    """Run a checked sweep (studies.sweep.Sweep) into out (a temporary folder without it): its Dataset, written to
    out/sweep.nc beside the study's files."""
    from .studies import sweep as study

    with tempfile.TemporaryDirectory(prefix="wec-sweep-") as scratch:
        folder = Path(out) if out is not None else Path(scratch)
        with case_bar(progress, "sweep %s" % spec.system.stem):
            cases_run, records = study.execute(spec, folder, workers, scheduler, fmu_dir, log)
        dataset: xr.Dataset = study.to_dataset(spec, cases_run, records)
        if out is not None:
            dataset.to_netcdf(folder / "sweep.nc")
    return dataset


def power_matrix(
    system: SystemSource,
    hm0: Sequence[float],
    te: Sequence[float],
    *,
    hm0_step: float | None = None,
    te_step: float | None = None,
    spectrum: str = "jonswap",
    duration: float | None = None,
    seeds: int = 1,
    out: PathLike | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    fmu_dir: PathLike | None = None,
    log: Callable[[str], None] = LOG.info,
    optimize: Mapping[str, tuple[float, float]] | Sequence[Any] = (),
    constraints: Mapping[str, tuple[str, float]] | Sequence[Any] = (),
    max_evaluations: int | None = None,
    progress: bool = True,
) -> xr.Dataset:
    """Mean power per sea state: a system with an irregular-wave component run over Hm0 x Te bins, on Dask.

    Parameters
    ----------
    system : System or path
        A system file with an irregular-wave component (e.g. ``systems/hydro_irregular.yaml``).
    hm0, te : sequence of float
        Bin centres, evenly spaced: significant wave height [m] and energy period [s].
    hm0_step, te_step : float, optional
        Bin widths (default: the spacing of the centres; needed for a single bin).
    spectrum : str
        'jonswap' (with the wave component's gamma) or 'pierson-moskowitz'.
    duration : float, optional
        [s] of each run (default: the system's); the mean power is taken over its second half.
    seeds : int
        Random seas per bin, averaged (the same seeds in every bin).
    out : path, optional
        The study folder (power_matrix.csv, power_matrix.nc, capture_length.csv, power_matrix.json, heat
        maps, a folder a run). Default: results/power_matrix/<system name>.
    optimize : mapping, optional
        Start values to tune in each bin for the best mean power, ``{"pto.c": (1e3, 1e6)}`` as
        :func:`optimize`'s ``vary`` (or a sequence of ``studies.optimize.Variable``): each bin runs its own bounded
        optimization on its seeds; the bin's power is the optimum's.
    constraints : mapping, optional
        With ``optimize``: summary keys bounded in every evaluation, ``{"max_abs_z_m": ("<=", 2.0)}`` as
        :func:`optimize`'s (or a sequence of ``studies.optimize.Constraint``).
    max_evaluations : int, optional
        With ``optimize``: the evaluations a bin may take at most (default 200).
    progress : bool
        A progress bar of the runs done on stderr (default), as :func:`sweep`'s.

    Returns
    -------
    xarray.Dataset
        Along ``Hm0`` [m] x ``Te`` [s]: ``mean_power_W``, its spread over the seeds, ``energy_flux_W_per_m``
        and ``capture_length_m`` (MHKiT), ``max_abs_z_m``, ``stop_contacts`` (units in attrs); with ``optimize``
        also ``opt_<component.variable>`` (the optimal values) and ``evaluations``.

    Examples
    --------
    >>> import orchestrator, tempfile
    >>> pm = orchestrator.power_matrix("systems/hydro_irregular.yaml", [1.0, 2.0], [7.0], te_step=2.0,
    ...                                duration=120.0, out=tempfile.mkdtemp(), workers=1)
    >>> pm["mean_power_W"].dims, pm["mean_power_W"].attrs["units"], pm.Hm0.attrs["units"]
    (('Hm0', 'Te'), 'W', 'm')
    >>> bool(pm["mean_power_W"].sel(Hm0=2.0) > pm["mean_power_W"].sel(Hm0=1.0))
    True
    """
    from .studies.power_matrix import power_matrix as run_matrix

    path = _system_file(system, "a power matrix")
    with case_bar(progress, "power matrix %s" % Path(path).stem):
        studied = run_matrix(
            path,
            hm0,
            te,
            hm0_step,
            te_step,
            spectrum=spectrum,
            duration=duration,
            seeds=seeds,
            out=out,
            workers=workers,
            scheduler=scheduler,
            fmu_dir=fmu_dir,
            log=log,
            optimize=_variables(optimize) if optimize else [],
            constraints=_constraints(constraints) if constraints else [],
            max_evaluations=max_evaluations,
        )
    dataset: xr.Dataset = studied[2]  # (bins, folder, dataset)
    return dataset


def optimize(
    system: PathLike,
    vary: Mapping[str, tuple[float, float]] | Sequence[Any],
    *,
    objective: str = "mean_power_W",
    maximize: bool = True,
    constraints: Mapping[str, tuple[str, float]] | Sequence[Any] | None = None,
    start_values: Mapping[str, Any] | None = None,
    out: PathLike = "results/optimize",
    workers: int | None = None,
    scheduler: str | None = None,
    stop_time: float | None = None,
    max_evaluations: int | None = None,
    log: Callable[[str], None] = LOG.info,
    progress: bool = True,
) -> dict[str, Any]:
    """Tune start values (a PTO's damping and stiffness) for the best summary figure, bounded, on Dask, resumable.

    Parameters
    ----------
    system : path
        A system file (e.g. ``systems/cylinder_pto_regular.yaml``).
    vary : mapping
        ``{"pto.c": (low, high), ...}`` in the variables' SI units, within their declared ranges (or a sequence
        of ``studies.optimize.Variable``).
    objective : str
        A summary key (default ``mean_power_W``), maximized unless ``maximize=False``.
    constraints : mapping, optional
        ``{"max_abs_z_m": ("<=", 2.0)}``: summary keys bounded in every evaluation (or a sequence of
        ``studies.optimize.Constraint``: one key bounded on both sides).
    start_values : mapping, optional
        Fixed start values (the sea: ``{"wave.H": 1.0, "wave.T": 3.5}``).
    out : path
        history.csv, optimum.json, optimum.png and one folder an evaluation (a restart reuses them).
    max_evaluations : int, optional
        The evaluations the optimization may take at most (default 200); it stops there with the best so far.
    progress : bool
        A progress bar of the evaluations done on stderr (default), as :func:`sweep`'s.

    Returns
    -------
    dict
        As optimum.json: ``parameters`` {name: value}, ``objective`` {key, value, sense}, ``evaluations``,
        ``reused``, ``feasible``, ``method``.

    Examples
    --------
    >>> import orchestrator, tempfile
    >>> best = orchestrator.optimize("systems/cylinder_pto_regular.yaml", {"pto.c": (1e3, 2e5)}, stop_time=30.0,
    ...                              out=tempfile.mkdtemp(), workers=1)
    >>> 5e4 < best["parameters"]["pto.c"] < 6e4, best["evaluations"] <= 30
    (True, True)
    """
    from .studies.optimize import optimize as run_optimization

    with case_bar(progress, "optimize %s" % Path(system).stem):
        return run_optimization(
            system,
            _variables(vary),
            objective,
            maximize,
            _constraints(constraints),
            dict(start_values or {}),
            out,
            workers=workers,
            scheduler=scheduler,
            stop_time=stop_time,
            max_evaluations=max_evaluations,
            log=log,
        )


def _pairs(mapping: Any, what: str, example: str, expected: str, make: Callable[[str, Any, Any], Any]) -> list[Any]:
    """[make(key, a, b)] of a mapping {key: (a, b)}; UserError naming `what` for another shape."""
    if not isinstance(mapping, Mapping):
        raise UserError(what, 0, type(mapping).__name__, "expected a mapping %s" % example)
    found = []
    for key, pair in mapping.items():
        try:
            a, b = pair
            found.append(make(str(key), a, b))
        except (TypeError, ValueError):
            raise UserError(what, 0, str(key), "expected %s, got %r" % (expected, pair)) from None
    return found


def _variables(vary: Any) -> list[Any]:
    """{"pto.c": (low, high)} (or Variables already) as optimize's Variables; UserError for another shape."""
    from .studies.optimize import Variable

    if isinstance(vary, (list, tuple)) and all(isinstance(v, Variable) for v in vary):
        return list(vary)
    return _pairs(
        vary,
        "vary",
        '{"pto.c": (low, high), ...}',
        "(low, high) numbers",
        lambda name, low, high: Variable(name, float(low), float(high)),
    )


def _constraints(constraints: Any) -> list[Any]:
    """{"max_abs_z_m": ("<=", 2.0)} (or Constraints already) as optimize's Constraints; UserError for another
    shape."""
    from .studies.optimize import Constraint

    if constraints is None:
        return []
    if isinstance(constraints, (list, tuple)) and all(isinstance(c, Constraint) for c in constraints):
        return list(constraints)
    return _pairs(
        constraints,
        "constraints",
        '{"max_abs_z_m": ("<=", 2.0)}',
        '("<=" or ">=", limit)',
        lambda key, sense, limit: Constraint(key, str(sense), float(limit)),
    )


def annual_energy(
    power_matrix: Any,
    sea_states: PathLike,
    *,
    out: PathLike | None = None,
    hm0_column: str | None = None,
    period_column: str | None = None,
    time_column: str | None = None,
    period_kind: str | None = None,
    log: Callable[[str], None] = LOG.info,
) -> dict[str, Any]:
    """Annual energy production: a site's sea-state record binned into a power matrix's bins, weighted by it.

    Parameters
    ----------
    power_matrix : xarray.Dataset or path
        What :func:`power_matrix` returns, or its power_matrix.nc, power_matrix.csv or folder.
    sea_states : path
        A CSV of sea states (hourly or any interval; default columns ``significant_wave_height_0`` [m],
        ``peak_period_0`` [s], ``time_index``) or an NDBC standard meteorological file (WVHT, DPD).
    out : path, optional
        Write occurrence.csv, aep.json and occurrence.png there.
    period_kind : str, optional
        What the period column holds: 'tp' (default), 'te' or 'tz'; converted to Te by the matrix's spectrum.

    Returns
    -------
    dict
        ``aep_MWh``, ``mean_power_W``, ``hours_total``, ``hours_outside`` (the matrix), ``occurrence_h``
        (hours per bin), the record's facts.

    Examples
    --------
    >>> import orchestrator, tempfile
    >>> pm = orchestrator.power_matrix("systems/hydro_irregular.yaml", [2.0], [7.0], hm0_step=20.0, te_step=40.0,
    ...                                duration=120.0, out=tempfile.mkdtemp(), workers=1)
    >>> aep = orchestrator.annual_energy(pm, "data/pacwave_1995_hindcast.csv")
    >>> round(aep["aep_MWh"] / (float(pm["mean_power_W"][0, 0]) * 8766e-6), 2)   # one bin: all year in it
    1.0
    """
    from .studies.aep import annual_energy as run_aep

    result, _ = run_aep(
        power_matrix,
        sea_states,
        out,
        hm0_column=hm0_column,
        period_column=period_column,
        time_column=time_column,
        period_kind=period_kind,
        log=log,
    )
    return result
