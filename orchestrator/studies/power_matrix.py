"""`orchestrator power-matrix`: the mean power of a device in irregular seas, binned by Hm0 and Te (the IEC TS
62600-100 way), one sea per bin centre and K seeds each, run on Dask; the capture length (mean power over the
wave energy flux, the flux from MHKiT); heat maps.

Te is the energy period m_-1 / m0 of the spectrum. The irregular-wave FMU takes a peak period Tp: for a spectrum
of fixed shape Te / Tp is a constant, computed here from MHKiT's spectrum (0.857 for Pierson-Moskowitz, 0.903
for JONSWAP with gamma = 3.3), and each bin runs Tp = Te / (Te / Tp).
"""

import csv
import json
import logging
import math
import re
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..cosim.absorption import DEFAULT_DENSITY, DEFAULT_GRAVITY, capture_length_limit, spectrum_grid
from ..cosim.outdir import clear_link, open_output, write_text
from ..errors import UserError
from .engine import Case, assign_keys
from .sweep import run_study_cases

LOG = logging.getLogger(__name__)

SPECTRA = ("jonswap", "pierson-moskowitz")
#: the variables that mark an irregular-wave component
WAVE_VARIABLES = ("Hs", "Tp", "seed", "spectrum")
#: the density [kg/m3] and gravity [m/s2] where a wave FMU does not declare its water (MHKiT's defaults)
DEFAULT_WATER = {"density": DEFAULT_DENSITY, "gravity": DEFAULT_GRAVITY, "depth": math.inf}


MAX_BINS = 200  # along an axis
MAX_SEEDS = 1000  # per bin
MIN_BIN = 0.01  # m or s: the narrowest bin
#: where a sea state's bin centres lie: Hm0 [m], Te [s]
BIN_RANGES = {"hm0": (0.01, 30.0, "m"), "te": (0.5, 40.0, "s")}


def parse_range(text, option):
    """Bin centres START:STOP:STEP (STOP included when on the grid) -> (centres, step)."""
    parts = str(text).split(":")
    try:
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        raise UserError(option, 0, str(text), "expected START:STOP:STEP in SI units, e.g. 0.5:5.5:1") from None
    if not all(math.isfinite(x) for x in (start, stop, step)) or step <= 0 or stop < start or start <= 0:
        raise UserError(option, 0, str(text), "need 0 < START <= STOP and STEP > 0")
    if stop - start > step * MAX_BINS:
        raise UserError(option, 0, str(text), "more than %d bins along an axis" % MAX_BINS)
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    return check_bins([round(start + k * step, 12) for k in range(n)], step, option)


def check_bins(centres, step, option):
    """(centres as floats, bin width): positive, finite, increasing, evenly spaced; the width is their spacing
    unless given (it must be, for a single bin)."""
    try:
        values = [float(x) for x in centres]
    except (TypeError, ValueError):
        raise UserError(option, 0, "", "expected a sequence of bin centres (numbers, SI units)") from None
    if not values or len(values) > MAX_BINS:
        raise UserError(option, 0, "", "%d bins: give 1 to %d" % (len(values), MAX_BINS))
    if not all(math.isfinite(x) and x > 0 for x in values) or any(b <= a for a, b in zip(values, values[1:])):
        raise UserError(option, 0, "", "bin centres must be positive, finite and increasing")
    lo, hi, unit = BIN_RANGES[option.lstrip("-")]
    if not lo <= values[0] <= values[-1] <= hi:
        raise UserError(
            option,
            0,
            "",
            "bin centres %g to %g %s: a sea state's lie in [%g, %g] %s" % (values[0], values[-1], unit, lo, hi, unit),
        )
    steps = np.diff(values)
    if len(values) > 1 and np.ptp(steps) > 1e-6 * steps.mean():
        raise UserError(option, 0, "", "bin centres must be evenly spaced (the bins' edges lie half-way)")
    if step is None:
        if len(values) == 1:
            raise UserError(option, 0, "", "one bin: give its width too")
        step = float(steps[0])
    if not (math.isfinite(step) and MIN_BIN <= step <= BIN_RANGES[option.lstrip("-")][1]):
        raise UserError(
            option,
            0,
            "",
            "the bin width %g must lie in [%g, %g] (bins closer than that print alike)"
            % (step, MIN_BIN, BIN_RANGES[option.lstrip("-")][1]),
        )
    return values, float(step)


def _mhkit_resource():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import mhkit.wave.resource as resource
    return resource


def spectrum_density(spectrum, Hm0, Tp, gamma, f):
    """MHKiT's spectrum S(f) [m^2/Hz] (pandas, index f [Hz])."""
    resource = _mhkit_resource()
    if spectrum == "jonswap":
        return resource.jonswap_spectrum(f, Tp, Hm0, gamma)
    return resource.pierson_moskowitz_spectrum(f, Tp, Hm0)


def _grid(Tp):
    return np.array(spectrum_grid(Tp))


def te_over_tp(spectrum, gamma):
    """Te / Tp of the spectrum's shape (MHKiT's spectrum and energy period, on a grid to 20 fp)."""
    resource = _mhkit_resource()
    S = spectrum_density(spectrum, 1.0, 10.0, gamma, _grid(10.0))
    return float(np.asarray(resource.energy_period(S)).ravel()[0]) / 10.0


def energy_flux(spectrum, Hm0, Tp, gamma, water):
    """The sea state's energy flux per metre of crest [W/m] (MHKiT), deep water unless the water has a depth."""
    resource = _mhkit_resource()
    S = spectrum_density(spectrum, Hm0, Tp, gamma, _grid(Tp))
    depth = water["depth"]
    deep = math.isinf(depth)
    J = resource.energy_flux(S, 1000.0 if deep else depth, deep=deep, rho=water["density"], g=water["gravity"])
    return float(np.asarray(J).ravel()[0])


def wave_component(system):
    """(name, water) of the system's irregular-wave component (the one with Hs, Tp, seed, spectrum)."""
    from ..cosim.introspect import fmu_annotation

    names = [n for n, c in system.components.items() if all(v in c.variables for v in WAVE_VARIABLES)]
    if not names:
        raise UserError(
            system.path,
            0,
            "components",
            "no irregular-wave component (one with the parameters %s, "
            "such as <Body>IrregularWave.fmu): a power matrix needs one" % ", ".join(WAVE_VARIABLES),
        )
    name = "wave" if "wave" in names else names[0]
    attributes = fmu_annotation(system.components[name].fmu, "Water") or {}
    water = {k: float(attributes.get(k, DEFAULT_WATER[k])) for k in DEFAULT_WATER}
    return name, water


def matrix_cases(system_path, hm0s, tes, spectrum, gamma, ratio, duration, seeds, out, fmu_dir, wave, window):
    cases = []
    for Hm0 in hm0s:
        for Te in tes:
            Tp = Te / ratio
            for seed in range(1, seeds + 1):
                cases.append(
                    Case(
                        str(system_path),
                        {
                            "%s.spectrum" % wave: spectrum,
                            "%s.Hs" % wave: Hm0,
                            "%s.Tp" % wave: Tp,
                            "%s.gamma" % wave: gamma,
                            "%s.seed" % wave: seed,
                        },
                        "",
                        stop_time=duration,
                        window=window,
                        fmu_dir=fmu_dir,
                        labels={"Hm0": Hm0, "Te": Te, "seed": seed},
                    )
                )
    assign_keys(cases)
    for case in cases:
        case.out = str(
            Path(out)
            / "runs"
            / ("Hm0_%g_Te_%g_seed_%d-%s" % (case.labels["Hm0"], case.labels["Te"], case.labels["seed"], case.key))
        )
    return cases


def power_matrix(
    system_file: Any,
    hm0s: Any,
    tes: Any,
    hm0_step: float | None = None,
    te_step: float | None = None,
    spectrum: str = "jonswap",
    duration: float | None = None,
    seeds: int = 1,
    out: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    fmu_dir: Any = None,
    log: Any = LOG.info,
    optimize: Any = None,
    constraints: Any = (),
    max_evaluations: int | None = None,
) -> tuple[Any, Any, Any]:
    """Run the matrix (bin centres hm0s [m] x tes [s]); writes out/power_matrix.csv, power_matrix.nc,
    capture_length.csv, power_matrix.json and the heat maps. Returns (the bins [{Hm0_m, Te_s, Tp_s,
    mean_power_W, ...}], out, the matrix as an xarray.Dataset).

    optimize: start values to tune in each bin (studies.optimize.Variable, with bounds), for the best mean power
    under `constraints`: each bin runs its own optimization (every evaluation on the bin's same seeds), its power is
    the optimum's and its row gives the optimal values (`opt <name> [unit]`); max_evaluations bounds each bin's
    (default studies.optimize.MAX_EVALUATIONS)."""
    from ..cosim.system import load_system

    if spectrum not in SPECTRA:
        raise UserError("--spectrum", 0, spectrum, "use one of %s" % ", ".join(SPECTRA))
    if isinstance(seeds, bool) or not isinstance(seeds, int) or not 1 <= seeds <= MAX_SEEDS:
        raise UserError("--seeds", 0, "", "%r seeds: give 1 to %d" % (seeds, MAX_SEEDS))
    from .optimize import evaluation_budget

    if not optimize and (constraints or max_evaluations is not None):
        raise UserError(
            "--constraint" if constraints else "--max-evaluations",
            0,
            "",
            "only with --optimize (the PTO tuned per bin): a plain power matrix runs each bin's system as it is",
        )
    max_evaluations = evaluation_budget(max_evaluations)
    (hm0s, hm0_step), (tes, te_step) = check_bins(hm0s, hm0_step, "hm0"), check_bins(tes, te_step, "te")
    window = load_system(system_file, fmu_dir=fmu_dir).report.get("window")  # the file's, before --duration
    system = load_system(system_file, fmu_dir=fmu_dir, stop_time=duration)
    wave, water = wave_component(system)
    gamma = float(
        system.components[wave].start.get("gamma", system.components[wave].variables["gamma"].start)
        if "gamma" in system.components[wave].variables
        else 3.3
    )
    if spectrum == "pierson-moskowitz":
        gamma = 1.0
    ratio = te_over_tp(spectrum, gamma)
    if window is None or "power" not in system.report and "energy" not in system.report:
        raise UserError(
            system.path, 0, "report", "the system reports no power: give report.power (or report.energy) and its window"
        )
    if duration is not None and not window[0] < duration:
        raise UserError(
            "--duration",
            0,
            "",
            "the run of %g s ends before the system's averaging window starts "
            "(%g s, report.window): give a longer duration" % (duration, window[0]),
        )
    duration = system.stop_time
    window = (window[0], duration)
    out = Path(out or Path("results") / "power_matrix" / system.name)
    cases = matrix_cases(system.path, hm0s, tes, spectrum, gamma, ratio, duration, seeds, out, fmu_dir, wave, window)
    log(
        "power matrix of %s: %d Hm0 x %d Te bins x %d seeds = %d runs of %g s (%s, Te / Tp = %.4f)"
        % (system.path.name, len(hm0s), len(tes), seeds, len(cases), duration, spectrum, ratio)
    )
    limits = {Te: absorption_limit(spectrum, Te / ratio, gamma, water["gravity"]) for Te in tes}
    if optimize:
        ceilings = {  # no evaluation may absorb more than any body can: one that does diverged
            (Hm0, Te): limits[Te] * energy_flux(spectrum, Hm0, Te / ratio, gamma, water) for Hm0 in hm0s for Te in tes
        }
        cases, records, facts, optima = _optimized_bins(
            system, cases, optimize, constraints, out, workers, scheduler, log, max_evaluations, ceilings
        )
    else:
        records, facts = run_study_cases(cases, out, log=log)
    bins = summarize(cases, records, hm0s, tes, spectrum, gamma, ratio, water)
    for message in beyond_absorption_limit(bins, limits):
        LOG.warning(message)
        log("warning: " + message)
    if optimize:
        for row in bins:
            row.update(optima[(row["Hm0_m"], row["Te_s"])])
    meta = {
        "system": str(system.path),
        "wave_component": wave,
        "spectrum": spectrum,
        "gamma": gamma,
        "te_over_tp": ratio,
        "hm0_bins_m": {"centres": hm0s, "step": hm0_step},
        "te_bins_s": {"centres": tes, "step": te_step},
        "duration_s": duration,
        "window_s": list(window),
        "seeds": seeds,
        "water": {k: (v if math.isfinite(v) else "inf") for k, v in water.items()},
        "runs": len(cases),
        "runs_failed": sum(r["status"] != "ok" for r in records),
        **facts,
    }
    if optimize:
        meta["optimized"] = {v.name: [v.low, v.high] for v in optimize}
        meta["constraints"] = ["%s %s %g" % (c.key, c.sense, c.limit) for c in constraints]
    dataset = to_dataset(bins, hm0s, tes, meta)
    write_outputs(out, bins, hm0s, tes, meta, dataset)
    log(
        "power matrix: %d runs (%d failed)%s, %.1f s; written %s/power_matrix.csv, capture_length.csv, "
        "power_matrix.nc, power_matrix.png, capture_length.png"
        % (
            len(cases),
            meta["runs_failed"],
            ", the optima of %d evaluations" % facts["evaluations"] if optimize else "",
            facts["wall_time_s"],
            out,
        )
    )
    return bins, out, dataset


#: the units of a bin's figures
BIN_UNITS = {
    "Tp_s": "s",
    "mean_power_W": "W",
    "std_power_W": "W",
    "min_power_W": "W",
    "max_power_W": "W",
    "seeds_ok": "1",
    "seeds_failed": "1",
    "energy_flux_W_per_m": "W/m",
    "capture_length_m": "m",
    "stop_contacts": "1",
}


def displacement_key(summaries) -> str:
    """The bins' largest displacement's key, in its unit: max_abs_z_m, or max_abs_z_rad for a hinge (OSWEC's flap)."""
    unit = next((s["displacement_unit"] for s in summaries if s.get("displacement_unit")), "m")
    return "max_abs_z_%s" % re.sub(r"\W", "_", unit.replace("/", "_per_"))


def _optimized_bins(system, cases, variables, constraints, out, workers, scheduler, log, max_evaluations, ceilings):
    """Tune the variables in every bin (concurrently, on one Dask cluster), no evaluation above its bin's ceiling [W]
    (the absorption limit: one above diverged); returns (the cases of each bin's optimum,
    their records, facts, {(Hm0, Te): the bin's optimal values and evaluations})."""
    import time
    from concurrent.futures import ThreadPoolExecutor

    from ..cosim import outdir
    from .engine import dask_client, finished_record
    from .optimize import Constraint, Optimization, check_problem, units_of

    check_problem(system, variables, "mean_power_W", constraints)
    wave, _ = wave_component(system)
    for v in variables:  # each bin is its own sea: tuning it would report another sea as that bin
        component, _, name = v.name.partition(".")
        if component == wave and name in WAVE_VARIABLES + ("gamma", "spectrum", "spectrum_file", "spectrum_time"):
            raise UserError(
                "--optimize",
                0,
                v.name,
                "%s is the bin's sea (each bin sets it): tune the PTO or the device, not the wave" % v.name,
            )
    units = units_of(system, variables)
    by_bin: dict = {}
    for case in cases:
        by_bin.setdefault((case.labels["Hm0"], case.labels["Te"]), []).append(case)
    t0 = time.perf_counter()
    with outdir.locked(out, outdir.command_line()), dask_client(workers, scheduler) as client:
        runs = {}
        for (Hm0, Te), bin_cases in by_bin.items():
            seed_key = next(k for k in bin_cases[0].parameters if k.endswith(".seed"))
            fixed = {k: v for k, v in bin_cases[0].parameters.items() if k != seed_key}
            runs[(Hm0, Te)] = Optimization(
                system.path,
                variables,
                "mean_power_W",
                True,
                list(constraints) + [Constraint("mean_power_W", "<=", ceilings[(Hm0, Te)])],
                fixed,
                Path(out) / "bins" / ("Hm0_%g_Te_%g" % (Hm0, Te)),
                client,
                stop_time=bin_cases[0].stop_time,
                window=bin_cases[0].window,
                fmu_dir=bin_cases[0].fmu_dir,
                variants=[{seed_key: c.parameters[seed_key]} for c in bin_cases],
                log=lambda m: None,
            )
        threads = max(2, 2 * len(client.scheduler_info().get("workers", {})))
        log("  %d bins tuned at once on %d threads (%s)" % (len(runs), threads, next(iter(runs.values())).method))
        done = 0

        def tune(key):
            nonlocal done
            best = runs[key].tune(max_evaluations)
            done += 1
            log(
                "  [%d/%d] Hm0 = %g, Te = %g: %s (%d evaluations, %.1f s elapsed)"
                % (
                    done,
                    len(runs),
                    key[0],
                    key[1],
                    ", ".join("%s = %.4g" % (v.name, x) for v, x in zip(variables, best.point))
                    if best
                    else "no feasible point",
                    len(runs[key].history),
                    time.perf_counter() - t0,
                )
            )
            return best

        pool = ThreadPoolExecutor(threads)
        try:
            optima = dict(zip(runs, pool.map(tune, runs)))
        except BaseException:  # interrupted (SIGINT, SIGTERM): the bins' threads stop too, not after their tuning
            for run in runs.values():
                run.stopping.set()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown()
    chosen, records, rows = [], [], {}
    for key, run in runs.items():
        best = optima[key]
        point_cases = run.cases(best.point) if best else by_bin[key]
        chosen += point_cases
        records += [finished_record(c) or {"status": "failed", "summary": None, "key": c.key} for c in point_cases]
        rows[key] = {
            **{
                "opt %s [%s]" % (v.name, units[v.name]): (float(x) if best else math.nan)
                for v, x in zip(variables, best.point if best else [math.nan] * len(variables))
            },
            "evaluations": len(run.history),
        }
        for c, original in zip(point_cases, by_bin[key]):
            c.labels = original.labels
    facts = {
        "wall_time_s": time.perf_counter() - t0,
        "evaluations": sum(len(r.history) for r in runs.values()),
        "reused": sum(sum(e.reused for e in r.history) for r in runs.values()),
    }
    return chosen, records, facts, rows


def to_dataset(bins, hm0s, tes, meta):
    """The matrix as an xarray.Dataset along Hm0 [m] x Te [s], one variable a figure of the bins (units in attrs);
    the study's facts as JSON in attrs['wec_fmu_power_matrix']."""
    import xarray as xr

    cell = {(b["Hm0_m"], b["Te_s"]): b for b in bins}
    units = dict(BIN_UNITS)
    units.update({k: k.rsplit("[", 1)[1].rstrip("]") for k in bins[0] if k.startswith("opt ")})
    units.update({k: k[len("max_abs_z_") :].replace("_per_", "/") for k in bins[0] if k.startswith("max_abs_z_")})
    if "evaluations" in bins[0]:
        units["evaluations"] = "1"
    data = {
        key.replace("opt ", "opt_").split(" [")[0]: (
            ("Hm0", "Te"),
            np.array([[cell[(h, t)][key] for t in tes] for h in hm0s], dtype=float),
            {"units": unit},
        )
        for key, unit in units.items()
    }
    return xr.Dataset(
        data,
        coords={
            "Hm0": ("Hm0", np.array(hm0s), {"units": "m", "long_name": "significant wave height (bin centre)"}),
            "Te": ("Te", np.array(tes), {"units": "s", "long_name": "energy period (bin centre)"}),
        },
        attrs={"wec_fmu_power_matrix": json.dumps(meta), "spectrum": meta["spectrum"], "system": meta["system"]},
    )


def absorption_limit(spectrum, Tp, gamma, g):
    """The largest capture length [m] any body can have in the sea state (deep water): 3 lambda / (2 pi) at each
    frequency, heave, surge and pitch together (cosim.absorption), weighted by the spectrum's energy flux."""
    f = _grid(Tp)
    return capture_length_limit(f, np.asarray(spectrum_density(spectrum, 1.0, Tp, gamma, f)).ravel(), g)


def beyond_absorption_limit(bins, limits):
    """A message per bin whose capture length exceeds its sea's absorption limit ({Te [s]: absorption_limit [m]}):
    no body absorbs that; a run that diverged does (a PTO too stiff for the co-simulation step)."""
    messages = []
    for b in bins:
        limit = limits[b["Te_s"]]
        if b["capture_length_m"] > limit:
            messages.append(
                "bin Hm0 = %g m, Te = %g s: capture length %.4g m exceeds the %.3g m any body can absorb there (3 "
                "lambda / 2 pi over the spectrum): did its runs diverge? (a damper with c dt above a third of the "
                "moving mass, explicitly coupled, does: shorten the step or lower the bound)"
                % (b["Hm0_m"], b["Te_s"], b["capture_length_m"], limit)
            )
    return messages


def _finite(value) -> bool:
    """A number that is not NaN or infinite (a seed whose mean power is NaN did not finish)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def summarize(cases, records, hm0s, tes, spectrum, gamma, ratio, water):
    """One row a bin: the mean power over its seeds and their spread, the flux, the capture length."""
    by_bin: dict[Any, list[Any]] = {}
    for case, record in zip(cases, records):
        by_bin.setdefault((case.labels["Hm0"], case.labels["Te"]), []).append(record)
    z_key = displacement_key([r["summary"] for r in records if isinstance(r.get("summary"), dict)])
    bins = []
    for Hm0 in hm0s:
        for Te in tes:
            recs = by_bin[(Hm0, Te)]
            ok = [
                r["summary"] for r in recs if r["status"] == "ok" and _finite((r["summary"] or {}).get("mean_power_W"))
            ]
            powers = np.array([s["mean_power_W"] for s in ok])
            J = energy_flux(spectrum, Hm0, Te / ratio, gamma, water)
            mean = float(powers.mean()) if len(powers) else math.nan
            bins.append(
                {
                    "Hm0_m": Hm0,
                    "Te_s": Te,
                    "Tp_s": Te / ratio,
                    "mean_power_W": mean,
                    "std_power_W": float(powers.std(ddof=1)) if len(powers) > 1 else (0.0 if len(powers) else math.nan),
                    "min_power_W": float(powers.min()) if len(powers) else math.nan,
                    "max_power_W": float(powers.max()) if len(powers) else math.nan,
                    "seeds_ok": len(powers),
                    "seeds_failed": len(recs) - len(powers),
                    "energy_flux_W_per_m": J,
                    "capture_length_m": mean / J,
                    z_key: max((s.get("max_abs_displacement_m", math.nan) for s in ok), default=math.nan),
                    "stop_contacts": sum(s.get("stop_contacts", 0) for s in ok),
                }
            )
    return bins


def write_outputs(out, bins, hm0s, tes, meta, dataset):
    out = Path(out)
    dataset.to_netcdf(clear_link(out / "power_matrix.nc"))
    keys = list(bins[0])
    with open_output(out / "power_matrix.csv", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(keys)
        for b in bins:
            writer.writerow([repr(b[k]) if isinstance(b[k], float) else b[k] for k in keys])
    with open_output(out / "capture_length.csv", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["Hm0_m \\ Te_s"] + ["%g" % te for te in tes])
        for Hm0 in hm0s:
            writer.writerow(["%g" % Hm0] + ["%.6g" % b["capture_length_m"] for b in bins if b["Hm0_m"] == Hm0])
    write_text(out / "power_matrix.json", json.dumps(meta, indent=2) + "\n")
    grid = {
        k: np.array([[next(b[k] for b in bins if b["Hm0_m"] == h and b["Te_s"] == t) for t in tes] for h in hm0s])
        for k in ("mean_power_W", "capture_length_m")
    }
    heat_map(
        grid["mean_power_W"],
        hm0s,
        tes,
        "mean power [kW]",
        1e-3,
        out / "power_matrix.png",
        "Power matrix of %s (%s, %d seeds a bin, %g s each)"
        % (Path(meta["system"]).stem, meta["spectrum"], meta["seeds"], meta["duration_s"]),
    )
    heat_map(
        grid["capture_length_m"],
        hm0s,
        tes,
        "capture length [m]",
        1.0,
        out / "capture_length.png",
        "Capture length of %s: mean power / wave energy flux (MHKiT)" % Path(meta["system"]).stem,
    )


def heat_map(values, hm0s, tes, label, scale, path, title, overlay=None):
    """A heat map of values[Hm0 bin][Te bin] with every cell labelled; overlay: a second matrix printed under
    each value (e.g. the hours of occurrence)."""
    from .plots import _pyplot

    plt = _pyplot()
    import textwrap

    width = max(6.5, 2.2 + 0.9 * len(tes))
    fig, ax = plt.subplots(
        figsize=(width, max(4.5, 2.0 + (0.75 if overlay is not None else 0.5) * len(hm0s))), layout="constrained"
    )
    data = np.ma.masked_invalid(values * scale)
    image = ax.imshow(
        data, origin="lower", aspect="auto", cmap="viridis", extent=(-0.5, len(tes) - 0.5, -0.5, len(hm0s) - 0.5)
    )
    for i in range(len(hm0s)):
        for j in range(len(tes)):
            v = values[i][j] * scale
            text = "-" if not np.isfinite(v) else "%.3g" % v
            if overlay is not None:
                text += "\n%s" % overlay[i][j]
            ax.text(
                j,
                i,
                text,
                ha="center",
                va="center",
                fontsize=7,
                color="white" if np.isfinite(v) and v < 0.5 * (np.nanmax(data) or 1) else "black",
            )
    ax.set_xticks(range(len(tes)), ["%g" % t for t in tes])
    ax.set_yticks(range(len(hm0s)), ["%g" % h for h in hm0s])
    ax.set_xlabel("energy period Te [s] (bin centre)")
    ax.set_ylabel("significant wave height Hm0 [m] (bin centre)")
    ax.set_title("\n".join(textwrap.wrap(title, int(width * 11))), fontsize=9)
    fig.colorbar(image, ax=ax, label=label)
    fig.savefig(clear_link(path), dpi=110)
    plt.close(fig)
    return path
