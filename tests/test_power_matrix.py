"""The power matrix against the spectral frequency-domain prediction from the BEM data; the annual energy against
MHKiT's statistics on the same bins; bad input."""
import csv
import json
import math
import warnings

import numpy as np
import pandas as pd
import pytest
from conftest import REPO, run_cli

from orchestrator.hydro.bem import read_dataset

PACWAVE = REPO / "data" / "pacwave_1995_hindcast.csv"
NDBC = REPO / "data" / "ndbc_46097_stdmet_2019-04.txt"


@pytest.fixture(autouse=True)
def _quiet_mhkit():
    """MHKiT warns that bins coarser than the IEC's 0.5 m x 1 s are coarse: these tests' bins are, on purpose."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        yield


def _mhkit():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import mhkit.wave.performance as performance
        import mhkit.wave.resource as resource
    return resource, performance


def _read(path):
    return list(csv.DictReader(open(path)))


def _spectral_damper_power(Hm0, Tp, c, gamma=3.3):
    """P = int c w^2 |X / Z|^2 S(w) dw over the BEM band, with MHKiT's JONSWAP and the dataset's coefficients."""
    resource, _ = _mhkit()
    ds = read_dataset(REPO / "build" / "hydro" / "paper_cylinder.nc")
    finite = np.isfinite(ds.omega.values)
    sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
    w_bem = ds.omega.values[finite]
    w = np.linspace(w_bem[0], 5.0, 4000)
    A = np.interp(w, w_bem, ds.added_mass.sel(**sel).values[finite])
    B = np.interp(w, w_bem, ds.radiation_damping.sel(**sel).values[finite])
    X = ds.excitation_force.sel(wave_direction=0.0, influenced_dof="Heave").values[finite]
    X = np.interp(w, w_bem, X.real) + 1j * np.interp(w, w_bem, X.imag)
    M, C = float(ds.inertia_matrix.sel(**sel)), float(ds.hydrostatic_stiffness.sel(**sel))
    S_f = np.asarray(resource.jonswap_spectrum(w / (2 * np.pi), Tp, Hm0, gamma)).ravel()   # m^2/Hz
    S_w = S_f / (2 * np.pi)
    rao = X / (-w * w * (M + A) + 1j * w * (B + c) + C)
    return float(np.trapezoid(c * w * w * np.abs(rao) ** 2 * S_w, w))


@pytest.mark.validate  # (make validate: minutes of runs)
def test_linear_damper_power_matrix_against_the_frequency_domain(write_system, tmp_path, measured):
    """Each bin within 5 % of the spectral prediction (2 seeds of 600 s a bin; no travel limit reached), the
    capture length is the power over MHKiT's energy flux, and Tp = Te / 0.9033 (JONSWAP, gamma 3.3)."""
    c = 20000.0
    system = write_system("""
name: damper_buoy
components:
  wave: {fmu: {fmus}/PaperCylinderIrregularWave.fmu, start: {t_ramp: 20.0}}
  buoy: {fmu: {fmus}/PaperCylinderBuoy.fmu, start: {c: %r, z_max: 10.0}}   # m: no stop in these seas
connections:
  - {from: wave.F_exc, to: buoy.F_exc}
experiment: {stop_time: 600.0, step_size: 0.02}
record: {interval: 1.0, signals: [buoy.z, buoy.E_damping]}
report: {energy: buoy.E_damping, window: [100.0, 600.0], displacement: buoy.z, contacts: buoy.stop_hits}
""" % c)
    out = tmp_path / "pm"
    code, _, err = run_cli("power-matrix", system, "--hm0", "1:2:1", "--te", "5:9:4", "--seeds", "2", "--out", out,
                           "--workers", "2")
    assert code == 0, err
    bins = _read(out / "power_matrix.csv")
    assert len(bins) == 4
    resource, _ = _mhkit()
    for b in bins:
        Hm0, Te, Tp = float(b["Hm0_m"]), float(b["Te_s"]), float(b["Tp_s"])
        f = np.linspace(0.0005, 2.0, 20000)
        te_mhkit = float(np.asarray(resource.energy_period(resource.jonswap_spectrum(f, Tp, Hm0, 3.3))).ravel()[0])
        assert te_mhkit == pytest.approx(Te, rel=1e-3)
        assert float(b["max_abs_z_m"]) < 10.0 and int(b["stop_contacts"]) == 0 and int(b["seeds_ok"]) == 2
        expected = _spectral_damper_power(Hm0, Tp, c)
        measured("power-matrix-bin[Hm0=%g,Te=%g]" % (Hm0, Te), 100 * abs(float(b["mean_power_W"]) / expected - 1), "%",
                 5.0)
        assert float(b["mean_power_W"]) == pytest.approx(expected, rel=0.05), b
        J = 1030.0 * 9.81 ** 2 / (64 * math.pi) * Hm0 ** 2 * Te     # deep water, the body's water
        assert float(b["energy_flux_W_per_m"]) == pytest.approx(J, rel=1e-2)
        assert float(b["capture_length_m"]) == pytest.approx(float(b["mean_power_W"]) / float(b["energy_flux_W_per_m"]))
    meta = json.loads((out / "power_matrix.json").read_text())
    assert meta["te_over_tp"] == pytest.approx(0.9033, abs=1e-4) and meta["runs"] == 8 and meta["runs_failed"] == 0
    assert _read(out / "capture_length.csv")[0]["Hm0_m \\ Te_s"] == "1"
    for name in ("power_matrix.png", "capture_length.png", "cases.csv"):
        assert (out / name).stat().st_size > 100


def _matrix(tmp_path, hm0s, tes, step_h, step_t, power=lambda h, t: 1000.0 * h * h * t, name="matrix"):
    """A power_matrix.csv (and .json) of a made-up device: P = 1 kW x Hm0^2 x Te."""
    folder = tmp_path / name
    folder.mkdir()
    with open(folder / "power_matrix.csv", "w") as f:
        f.write("Hm0_m,Te_s,mean_power_W\n")
        for h in hm0s:
            for t in tes:
                f.write("%g,%g,%r\n" % (h, t, power(h, t)))
    (folder / "power_matrix.json").write_text(json.dumps({
        "spectrum": "jonswap", "gamma": 3.3, "hm0_bins_m": {"centres": hm0s, "step": step_h},
        "te_bins_s": {"centres": tes, "step": step_t}}))
    return folder / "power_matrix.csv"


def test_annual_energy_against_mhkit_statistics(tmp_path, measured):
    """PacWave 1995 over a matrix that covers every record: the occurrence hours sum to the record's duration,
    MHKiT's binned statistics give the same hours per bin, and MHKiT's mean annual energy production from the
    capture length, flux and frequency matrices equals aep_MWh."""
    resource, performance = _mhkit()
    hm0s, tes = [0.5 + k for k in range(10)], [3.0 + 2 * k for k in range(11)]
    matrix = _matrix(tmp_path, hm0s, tes, 1.0, 2.0)
    code, _, err = run_cli("aep", "--power-matrix", matrix, "--sea-states", PACWAVE, "--out", tmp_path / "aep")
    assert code == 0, err
    result = json.loads((tmp_path / "aep" / "aep.json").read_text())
    occurrence = _read(tmp_path / "aep" / "occurrence.csv")
    hours = {(float(r["Hm0_m"]), float(r["Te_s"])): float(r["hours"]) for r in occurrence}
    record = pd.read_csv(PACWAVE, parse_dates=["time_index"])
    span = (record.time_index.iloc[-1] - record.time_index.iloc[0]) / pd.Timedelta(hours=1) + 1.0   # hourly
    assert sum(hours.values()) == pytest.approx(span, abs=1e-9) == result["hours_total"]
    assert result["hours_outside"] == 0
    # MHKiT: the hours per bin by scipy's binned statistic, each record standing for its interval
    te = record.peak_period_0.to_numpy() * result["record"]["te_over_period"]
    interval = np.append(np.diff(record.time_index.to_numpy()).astype("timedelta64[s]").astype(float) / 3600, 1.0)
    # (MHKiT takes the centres; its first bins reach down to 0, where the record has nothing below our edges)
    hours_mhkit = performance.capture_width_matrix(record.significant_wave_height_0, te, interval, "sum",
                                                   np.array(hm0s), np.array(tes), to_pandas=False)
    ours = np.array([[hours[(h, t)] for t in tes] for h in hm0s])
    assert np.allclose(np.nan_to_num(np.asarray(hours_mhkit)), ours)
    # MHKiT's mean annual energy production: capture length x flux x frequency, 8766 h
    P = np.array([[1000.0 * h * h * t for t in tes] for h in hm0s])
    J = np.array([[1030.0 * 9.81 ** 2 / (64 * math.pi) * h * h * t for t in tes] for h in hm0s])
    maep = performance.mean_annual_energy_production_matrix(pd.DataFrame(P / J), pd.DataFrame(J),
                                                            pd.DataFrame(ours / ours.sum()))
    measured("aep-mhkit", abs(result["aep_MWh"] / (float(maep) / 1e6) - 1), "", 1e-9)
    assert result["aep_MWh"] == pytest.approx(float(maep) / 1e6, rel=1e-9)
    assert result["mean_power_W"] == pytest.approx(float(np.sum(P * ours)) / span, rel=1e-12)
    assert (tmp_path / "aep" / "occurrence.png").stat().st_size > 1000


def test_annual_energy_of_an_ndbc_record_with_gaps_and_records_outside(tmp_path):
    """NDBC 46097 (10-minute records, `MM` where missing, DPD every other record) read by MHKiT: the hours are
    the span of the usable records; those outside a small matrix count at zero power."""
    matrix = _matrix(tmp_path, [1.5, 2.5], [11.0, 13.0], 1.0, 2.0)
    code, _, err = run_cli("aep", "--power-matrix", matrix, "--sea-states", NDBC, "--out", tmp_path / "aep")
    assert code == 0, err
    result = json.loads((tmp_path / "aep" / "aep.json").read_text())
    usable = [line.split() for line in NDBC.read_text().splitlines()[2:]]
    usable = [r for r in usable if r[8] != "MM" and r[9] != "MM"]
    first, last = (pd.Timestamp("%s-%s-%s %s:%s" % tuple(r[:5])) for r in (usable[-1], usable[0]))
    assert result["record"]["records_used"] == len(usable)
    assert 0.95 < result["hours_total"] / ((last - first) / pd.Timedelta(hours=1)) < 1.05
    assert 0 < result["hours_outside"] < result["hours_total"]
    inside = sum(float(r["hours"]) for r in _read(tmp_path / "aep" / "occurrence.csv"))
    assert inside + result["hours_outside"] == pytest.approx(result["hours_total"])
    energy = sum(float(r["hours"]) * float(r["mean_power_W"]) for r in _read(tmp_path / "aep" / "occurrence.csv"))
    assert result["aep_MWh"] == pytest.approx(energy / result["hours_total"] * 8766 / 1e6)


def _one_line(code, err):
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    return lines[0]


def test_bad_sea_states_and_matrices(tmp_path):
    matrix = _matrix(tmp_path, [1.5, 2.5], [11.0, 13.0], 1.0, 2.0)
    empty = tmp_path / "empty.csv"
    empty.write_text("time_index,significant_wave_height_0,peak_period_0\n2020-01-01 00:00,nan,\n"
                     "2020-01-01 01:00,-1,8\n")
    line = _one_line(*run_cli("aep", "--power-matrix", matrix, "--sea-states", empty)[::2])
    assert line.startswith("error: %s: no usable record" % empty), line
    line = _one_line(*run_cli("aep", "--power-matrix", matrix, "--sea-states", PACWAVE, "--hm0-column", "Hs")[::2])
    assert "%s:1: header: no column 'Hs'" % PACWAVE in line and "--hm0-column" in line, line
    far = _matrix(tmp_path, [20.5], [40.0], 1.0, 2.0, name="far")
    line = _one_line(*run_cli("aep", "--power-matrix", far, "--sea-states", PACWAVE, "--out", tmp_path / "a")[::2])
    assert "no record falls inside the power matrix" in line and "widen the matrix" in line, line
    assert not (tmp_path / "a").exists()
    broken = tmp_path / "broken.csv"
    broken.write_text("Hm0_m,Te_s,mean_power_W\n1.5,11,100\n2.5,eleven,200\n")
    line = _one_line(*run_cli("aep", "--power-matrix", broken, "--sea-states", PACWAVE)[::2])
    assert line.startswith("error: %s:3: malformed row" % broken), line


@pytest.mark.parametrize("args, message", [
    (["--hm0", "1:0:1", "--te", "6:8:2"], "--hm0: 1:0:1: need 0 < START <= STOP and STEP > 0"),
    (["--hm0", "1-2", "--te", "6:8:2"], "--hm0: 1-2: expected START:STOP:STEP"),
    (["--hm0", "1:2:1", "--te", "6:8:2", "--duration", "30"], "--duration: the run of 30 s ends before"),
])
def test_bad_power_matrix_options(fmus, tmp_path, args, message):
    line = _one_line(*run_cli("power-matrix", REPO / "systems" / "hydro_irregular.yaml", *args, "--out",
                              tmp_path / "pm")[::2])
    assert message in line, line
    assert not (tmp_path / "pm").exists()


def test_power_matrix_needs_an_irregular_wave(fmus, tmp_path):
    line = _one_line(*run_cli("power-matrix", REPO / "systems" / "hydro_regular.yaml", "--hm0", "1:1:1", "--te",
                              "6:6:1", "--out", tmp_path / "pm")[::2])
    assert "no irregular-wave component" in line, line


def test_absorption_limit_against_its_closed_form():
    """The most any body absorbs (3 lambda / 2 pi at each frequency, weighted by the energy flux): for a
    Pierson-Moskowitz sea it is 3 g / (4 pi^2) Tp^2 (4/5)^(1/2) Gamma(7/4) / Gamma(5/4) (its moments m_-3 / m_-1
    in closed form): within 0.5 %; a bin beyond it is said, one below is not."""
    from scipy.special import gamma as Gamma

    from orchestrator.studies.power_matrix import absorption_limit, beyond_absorption_limit
    Tp, g = 9.0, 9.81
    closed = 3 * g / (4 * math.pi ** 2) * Tp ** 2 * math.sqrt(0.8) * Gamma(1.75) / Gamma(1.25)
    assert absorption_limit("pierson-moskowitz", Tp, 3.3, g) == pytest.approx(closed, rel=5e-3)
    limit = absorption_limit("jonswap", Tp, 3.3, g)
    bins = [{"Hm0_m": 2.0, "Te_s": 8.1, "Tp_s": Tp, "capture_length_m": c} for c in (0.9 * limit, 1.1 * limit)]
    said = beyond_absorption_limit(bins, {8.1: limit})
    assert len(said) == 1 and "Te = 8.1 s" in said[0] and "diverge" in said[0]


def test_a_hinge_s_largest_displacement_is_labelled_in_radians():
    """A power matrix of a flap (OSWEC: its displacement a hinge angle) labelled its largest displacement
    max_abs_z_m: now max_abs_z_rad, with units rad in the NetCDF, from the runs' displacement_unit."""
    import types

    from orchestrator.studies.power_matrix import summarize, to_dataset
    water = {"density": 1025.0, "gravity": 9.81, "depth": math.inf}
    cases = [types.SimpleNamespace(labels={"Hm0": 1.0, "Te": 8.0})]
    summary = {"mean_power_W": 1e4, "max_abs_displacement_m": 0.3, "displacement_unit": "rad", "stop_contacts": 0}
    bins = summarize(cases, [{"status": "ok", "summary": summary}], [1.0], [8.0], "jonswap", 3.3, 0.9, water)
    assert bins[0]["max_abs_z_rad"] == 0.3 and "max_abs_z_m" not in bins[0]
    ds = to_dataset(bins, [1.0], [8.0], {"spectrum": "jonswap", "system": "x"})
    assert ds["max_abs_z_rad"].attrs["units"] == "rad"
    summary.pop("displacement_unit")
    metres = summarize(cases, [{"status": "ok", "summary": summary}], [1.0], [8.0], "jonswap", 3.3, 0.9, water)
    assert metres[0]["max_abs_z_m"] == 0.3
