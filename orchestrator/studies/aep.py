"""`orchestrator aep`: the annual energy production of a device at a site, from its power matrix and the
site's record of sea states.

The record is binned into the matrix's bins (edges halfway between the centres), each record weighted by its
duration: the time to the next usable record, at most MAX_GAP times the record's median interval (a longer
gap counts as missing data, the record standing for its median interval). The mean power is the
hours-weighted mean of the matrix's power over the record, the sea states outside the matrix (and bins whose
runs all failed) producing nothing; the annual energy is that mean power times 8766 h, whatever the record's
length.
"""

import csv
import json
import logging
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..cosim.outdir import open_output, write_text
from ..errors import UserError
from .power_matrix import heat_map, spectrum_density, te_over_tp

LOG = logging.getLogger(__name__)

HOURS_PER_YEAR = 8766.0  # h, the mean year (365.25 days), as IEC TS 62600-100 and MHKiT take it
MAX_GAP = 3.0
#: the column names the CSV flags default to (the WPTO hindcast's, as MHKiT ships it)
CSV_DEFAULTS = {"time": "time_index", "hm0": "significant_wave_height_0", "period": "peak_period_0"}
NDBC_DEFAULTS = {"hm0": "WVHT", "period": "DPD"}
PERIOD_KINDS = ("tp", "te", "tz")


def period_to_te(kind, spectrum, gamma):
    """The factor that turns a period of the kind (tp: peak, te: energy, tz: mean zero-crossing, like NDBC's APD)
    into the energy period Te, for the matrix's spectrum shape (MHKiT)."""
    if kind == "te":
        return 1.0
    ratio = te_over_tp(spectrum, gamma)
    if kind == "tp":
        return ratio
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import mhkit.wave.resource as resource
    f = np.linspace(0.002, 2.0, 8000)
    S = spectrum_density(spectrum, 1.0, 10.0, gamma, f)
    tz = float(np.asarray(resource.average_zero_crossing_period(S)).ravel()[0])
    return ratio * 10.0 / tz


def read_power_matrix(path):
    """(bins {(Hm0, Te): mean power W}, meta) from power_matrix.csv and the power_matrix.json beside it."""
    from ..yamlio import check_regular

    path = Path(path)
    check_regular(path, 64 * 1024 * 1024, "the power matrix")
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as exc:
        raise UserError(path, 0, "", "cannot read the power matrix: %s" % (exc.strerror or exc)) from None
    if not rows:
        raise UserError(path, 0, "", "empty: expected the power_matrix.csv that `orchestrator power-matrix` writes")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in ("Hm0_m", "Te_s", "mean_power_W") if c not in header]
    if missing:
        raise UserError(
            path,
            1,
            "header",
            "no column %s: expected the power_matrix.csv of `orchestrator "
            "power-matrix` (Hm0_m, Te_s, mean_power_W)" % ", ".join(missing),
        )
    col = {c: header.index(c) for c in ("Hm0_m", "Te_s", "mean_power_W")}
    bins = {}
    for n, row in enumerate(rows[1:], 2):
        if not any(cell.strip() for cell in row):
            continue
        try:
            h, t, p = (float(row[col[c]]) for c in ("Hm0_m", "Te_s", "mean_power_W"))
        except (ValueError, IndexError):
            raise UserError(path, n, "", "malformed row: expected numbers under Hm0_m, Te_s, mean_power_W") from None
        bins[(h, t)] = p
    if not bins:
        raise UserError(path, 0, "", "no bins")
    meta_path = path.with_name("power_matrix.json")
    meta = {}
    if meta_path.is_file():
        check_regular(meta_path, 16 * 1024 * 1024, "the power matrix's description")
        try:
            meta = json.loads(meta_path.read_text())
        except (ValueError, UnicodeDecodeError) as exc:
            raise UserError(meta_path, 0, "", "not the JSON `orchestrator power-matrix` writes (%s)" % exc) from None
    return bins, checked_meta(meta_path, meta)


def checked_meta(where, meta):
    """A power matrix's description as `orchestrator power-matrix` writes it, checked: a mapping whose spectrum is a
    word, gamma a number, and bin steps numbers; one line naming the file otherwise."""

    def refuse(why):
        raise UserError(where, 0, "", "not the description `orchestrator power-matrix` writes: %s" % why)

    if not isinstance(meta, dict):
        refuse("not a mapping")
    if not isinstance(meta.get("spectrum", "jonswap"), str):
        refuse("spectrum %r is not a word" % (meta.get("spectrum"),))
    gamma = meta.get("gamma", 3.3)
    if isinstance(gamma, bool) or not isinstance(gamma, (int, float)) or not math.isfinite(gamma):
        refuse("gamma %r is not a number" % (gamma,))
    for key in ("hm0_bins_m", "te_bins_s"):
        bins = meta.get(key, {})
        step = bins.get("step") if isinstance(bins, dict) else "?"
        if not isinstance(bins, dict) or not (
            step is None or (isinstance(step, (int, float)) and not isinstance(step, bool) and math.isfinite(step))
        ):
            refuse("%s's step %r is not a number" % (key, step))
    return meta


def _edges(centres, step):
    c = np.array(sorted(centres))
    if step is None:
        steps = np.diff(c)
        if len(c) > 1 and np.ptp(steps) > 1e-6 * steps.mean():
            raise ValueError("the bin centres are not evenly spaced")
        step = steps[0] if len(c) > 1 else 1.0
    return np.concatenate([c - step / 2, [c[-1] + step / 2]]), list(c)


def read_sea_states(path, hm0_column=None, period_column=None, time_column=None):
    """(times [numpy datetime64], Hm0 [m], period [s], dropped rows) of a CSV of sea states or an NDBC standard
    meteorological file (read with MHKiT); rows without a finite positive Hm0 and period are dropped."""
    import pandas as pd

    from ..yamlio import check_regular

    path = Path(path)
    check_regular(path, 2 * 1024 * 1024 * 1024, "the sea states")
    try:
        head = path.open(encoding="utf-8", errors="replace").readline()
    except OSError as exc:
        raise UserError(path, 0, "", "cannot read the sea states: %s" % (exc.strerror or exc)) from None
    if head.lstrip().startswith(("#YY", "YY")):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            from mhkit.wave.io import ndbc

            try:
                frame, _ = ndbc.read_file(str(path))
            except Exception as exc:
                raise UserError(path, 0, "", "MHKiT cannot read it as an NDBC file: %s" % exc) from None
        names = {"hm0": hm0_column or NDBC_DEFAULTS["hm0"], "period": period_column or NDBC_DEFAULTS["period"]}
        times = frame.index
    else:
        try:
            frame = pd.read_csv(path)
        except Exception as exc:
            raise UserError(path, 0, "", "not a CSV of sea states: %s" % " ".join(str(exc).split())) from None
        names = {"hm0": hm0_column or CSV_DEFAULTS["hm0"], "period": period_column or CSV_DEFAULTS["period"]}
        tcol = time_column or CSV_DEFAULTS["time"]
        if tcol not in frame.columns:
            raise UserError(
                path,
                1,
                "header",
                "no time column %r (the columns: %s): name it with --time-column"
                % (tcol, ", ".join(map(str, frame.columns))),
            )
        times = pd.to_datetime(frame[tcol], errors="coerce", utc=True)
    for what, name in names.items():
        if name not in frame.columns:
            raise UserError(
                path,
                1,
                "header",
                "no column %r (the columns: %s): name the %s column with --%s-column"
                % (name, ", ".join(map(str, frame.columns)), "Hm0" if what == "hm0" else "period", what),
            )
    hm0 = pd.to_numeric(pd.Series(np.asarray(frame[names["hm0"]])), errors="coerce").to_numpy(float)
    period = pd.to_numeric(pd.Series(np.asarray(frame[names["period"]])), errors="coerce").to_numpy(float)
    t = pd.to_datetime(pd.Series(np.asarray(times)), errors="coerce", utc=True)
    good = (
        np.isfinite(hm0)
        & np.isfinite(period)
        & (hm0 > 0)
        & (period > 0)
        & ~t.isna().to_numpy()
        & (hm0 < 90)
        & (period < 90)
    )  # NDBC writes 99 and 999 for missing values
    if not good.any():
        raise UserError(
            path,
            0,
            "",
            "no usable record: no row has a time and finite positive values under %r and "
            "%r" % (names["hm0"], names["period"]),
        )
    order = np.argsort(t[good].to_numpy())
    return (t[good].to_numpy()[order], hm0[good][order], period[good][order], int((~good).sum()), names)


def durations_h(times):
    """Hours each record stands for (see the module's docstring)."""
    if len(times) == 1:
        return np.array([1.0])
    gaps = np.diff(times).astype("timedelta64[s]").astype(float) / 3600.0
    typical = float(np.median(gaps[gaps > 0])) if (gaps > 0).any() else 1.0
    hours = np.append(gaps, typical)
    return np.where(hours > MAX_GAP * typical, typical, hours)


def matrix_bins(power_matrix):
    """(bins {(Hm0, Te): mean power W}, meta, where from) of a power matrix: the xarray.Dataset that
    power_matrix returns, its power_matrix.nc, its power_matrix.csv (with the .json beside it) or their folder."""
    where: Any
    if hasattr(power_matrix, "data_vars"):
        ds, where = power_matrix, "<dataset>"
    else:
        where = Path(power_matrix)
        if where.is_dir():
            where = where / "power_matrix.csv"
        if where.suffix != ".nc":
            bins, meta = read_power_matrix(where)
            return bins, meta, where
        import xarray as xr

        try:
            ds = xr.load_dataset(where)
        except (OSError, ValueError) as exc:
            raise UserError(where, 0, "", "cannot read the power matrix: %s" % exc) from None
    if (
        "mean_power_W" not in ds
        or "wec_fmu_power_matrix" not in ds.attrs
        or set(ds["mean_power_W"].dims) != {"Hm0", "Te"}
        or not {"Hm0", "Te"} <= set(ds.coords)
    ):
        raise UserError(where, 0, "", "not a power matrix of `orchestrator power-matrix` (mean_power_W along Hm0 x Te)")
    try:
        meta = json.loads(str(ds.attrs["wec_fmu_power_matrix"]))
    except ValueError:
        raise UserError(where, 0, "wec_fmu_power_matrix", "its description is not JSON") from None
    meta = checked_meta(where, meta)
    power = ds["mean_power_W"]
    bins = {(float(h), float(t)): float(power.sel(Hm0=h, Te=t)) for h in ds.Hm0.values for t in ds.Te.values}
    return bins, meta, where


def annual_energy(
    power_matrix: Any,
    sea_states: Any,
    out: Any = None,
    hm0_column: str | None = None,
    period_column: str | None = None,
    time_column: str | None = None,
    period_kind: str | None = None,
    spectrum: str | None = None,
    gamma: float | None = None,
    log: Any = LOG.info,
) -> tuple[dict[str, Any], Any]:
    """Bin the record, weight the matrix; returns (the result as aep.json has it, out). With out, writes
    out/occurrence.csv, aep.json, occurrence.png."""
    bins, meta, power_matrix_file = matrix_bins(power_matrix)
    spectrum = spectrum or meta.get("spectrum", "jonswap")
    gamma = gamma if gamma is not None else meta.get("gamma", 3.3 if spectrum == "jonswap" else 1.0)
    times, hm0, period, dropped, names = read_sea_states(sea_states, hm0_column, period_column, time_column)
    if period_kind is None:
        period_kind = (
            "tz" if names["period"] == "APD" else "te" if names["period"].lower().startswith(("te", "energy")) else "tp"
        )
    if period_kind not in PERIOD_KINDS:
        raise UserError("--period-kind", 0, period_kind, "use one of %s" % ", ".join(PERIOD_KINDS))
    factor = period_to_te(period_kind, spectrum, gamma)
    te = period * factor
    hours = durations_h(times)
    try:
        h_edges, h_centres = _edges({h for h, _ in bins}, meta.get("hm0_bins_m", {}).get("step"))
        t_edges, t_centres = _edges({t for _, t in bins}, meta.get("te_bins_s", {}).get("step"))
    except ValueError as exc:
        raise UserError(power_matrix_file, 0, "", "%s: give the power_matrix.json beside it" % exc) from None
    occurrence = np.histogram2d(hm0, te, bins=[h_edges, t_edges], weights=hours)[0]
    hours_total = float(hours.sum())
    hours_inside = float(occurrence.sum())
    if hours_inside == 0:
        raise UserError(
            sea_states,
            0,
            "",
            "no record falls inside the power matrix %s (Hm0 %g to %g m, Te %g to %g s); "
            "the records span Hm0 %.3g to %.3g m, Te %.3g to %.3g s: widen the matrix"
            % (
                power_matrix_file,
                h_edges[0],
                h_edges[-1],
                t_edges[0],
                t_edges[-1],
                hm0.min(),
                hm0.max(),
                te.min(),
                te.max(),
            ),
        )
    power = np.array([[bins.get((h, t), math.nan) for t in t_centres] for h in h_centres])
    no_power = float(occurrence[~np.isfinite(power)].sum())
    energy_Wh = float(np.nansum(np.where(np.isfinite(power), power, 0.0) * occurrence))
    mean_power = energy_Wh / hours_total
    result: dict[str, Any] = {
        "aep_MWh": mean_power * HOURS_PER_YEAR / 1e6,
        "mean_power_W": mean_power,
        "hours_total": hours_total,
        "hours_outside": hours_total - hours_inside,
        "hours_in_bins_without_power": no_power,
        "outside_treatment": "sea states outside the matrix, and in bins whose runs all failed, produce nothing "
        "(their hours count in hours_total at zero power)",
        "hours_per_year": HOURS_PER_YEAR,
        "record": {
            "file": str(Path(sea_states).resolve()),
            "first": str(times[0]),
            "last": str(times[-1]),
            "records_used": int(len(times)),
            "rows_dropped": dropped,
            "hm0_column": names["hm0"],
            "period_column": names["period"],
            "period_kind": period_kind,
            "te_over_period": factor,
            "max_gap_factor": MAX_GAP,
        },
        "power_matrix": str(Path(power_matrix_file).resolve())
        if power_matrix_file != "<dataset>"
        else meta.get("system", "<dataset>"),
        "spectrum": spectrum,
        "gamma": gamma,
        "occurrence_h": {"Hm0_m": h_centres, "Te_s": t_centres, "hours": occurrence.tolist()},
    }
    log(
        "aep: %.4g MWh a year (mean power %.4g W over %.0f h of record, %.0f h outside the matrix)"
        % (result["aep_MWh"], mean_power, hours_total, result["hours_outside"])
    )
    if out is None:
        return result, None
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open_output(out / "occurrence.csv", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["Hm0_m", "Te_s", "hours", "mean_power_W", "energy_MWh"])
        for i, h in enumerate(h_centres):
            for j, t in enumerate(t_centres):
                writer.writerow(
                    [
                        "%g" % h,
                        "%g" % t,
                        repr(float(occurrence[i, j])),
                        repr(float(power[i, j])),
                        repr(float(power[i, j] * occurrence[i, j] / 1e6)) if np.isfinite(power[i, j]) else "nan",
                    ]
                )
    write_text(out / "aep.json", json.dumps(result, indent=2) + "\n")
    kw = np.where(np.isfinite(power), power / 1e3, math.nan)
    overlay = [
        ["%.3g kW" % kw[i, j] if np.isfinite(kw[i, j]) else "-" for j in range(len(t_centres))]
        for i in range(len(h_centres))
    ]
    heat_map(
        occurrence,
        h_centres,
        t_centres,
        "occurrence [h]",
        1.0,
        out / "occurrence.png",
        "Occurrence at %s (%d records, %.0f h; %.0f h outside the matrix), power per cell: AEP %.4g MWh"
        % (Path(sea_states).name, len(times), hours_total, hours_total - hours_inside, result["aep_MWh"]),
        overlay=overlay,
    )
    log("aep: written %s/occurrence.csv, aep.json, occurrence.png" % out)
    return result, out
