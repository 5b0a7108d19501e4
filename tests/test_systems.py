"""Whole systems through the master: accuracy, convergence order, energy books, stops."""
import json
import math

import numpy as np
import pytest
from helpers import read_csv
from orchestrator.blocks.wecphys.wave import forced_oscillator_from_rest, wave_energy_density

from orchestrator.cosim.kernel import execution_order
from orchestrator.cosim.runner import run_system
from orchestrator.cosim.system import load_system

REPO_SYSTEMS = __import__("pathlib").Path(__file__).resolve().parent.parent / "systems"

WAVE_BUOY = """
components:
  wave: {fmu: {fmus}/SineWave.fmu, start: {H: 1.75, T: 3.5}}
  buoy: {fmu: {fmus}/Buoy1DoF.fmu}
connections:
  - {from: wave.F, to: buoy.F_wave}
experiment: {stop_time: 10.0, step_size: 0.01}
record: {signals: [buoy.z]}
"""


def closed_form_z(t, H=1.75, T=3.5):
    F0 = wave_energy_density(H, 1030.0)
    return np.array([forced_oscillator_from_rest(x, F0, 2 * math.pi / T, 250.0, 10000.0) for x in t])


def test_paper_1dof_matches_closed_form(fmus, tmp_path, measured):
    """60 s at 1 ms: the heave agrees with the closed form to 1e-4 m (MODEL.md)."""
    system = load_system(REPO_SYSTEMS / "paper_1dof.yaml")
    assert system.step_size == 1e-3 and system.stop_time == 60.0
    summary = run_system(system, tmp_path)
    data, header = read_csv(tmp_path / "results.csv")
    assert header[0] == "time [s]" and "buoy.z [m]" in header and "generator.P [W]" in header
    error = np.max(np.abs(data["buoy.z"] - closed_form_z(data["time"])))
    measured("paper-1dof-closed-form", error, "m", 1e-4)
    assert error < 1e-4
    assert summary["complete"] and summary["stop_contacts"] == 0
    # the file's window [10, 60] s shortened to 14 whole periods of T = 3.5 s (a regular wave)
    assert summary["power_window_s"] == [11.0, 60.0] and "14 whole periods of wave.T = 3.5 s" in summary[
        "mean_power_method"]
    # mean power from the energy difference equals the trapezoid of the recorded P to sampling accuracy
    window = data["time"] >= 11.0 - 1e-9
    P_mean = np.trapezoid(data["generator.P"][window], data["time"][window]) / 49.0
    assert summary["mean_power_W"] == pytest.approx(P_mean, rel=2e-3)


def _max_error(write_system, tmp_path, step, algorithm, approximation):
    path = write_system(WAVE_BUOY)
    system = load_system(path, step_size=step, algorithm=algorithm, input_approximation=approximation)
    out = tmp_path / ("%s_%s_%g" % (algorithm, approximation, step))
    run_system(system, out)
    data, _ = read_csv(out / "results.csv")
    return np.max(np.abs(data["buoy.z"] - closed_form_z(data["time"])))


@pytest.mark.parametrize("algorithm, approximation, low, high", [
    ("gauss-seidel", "midpoint", 1.8, 2.3),
    ("jacobi", "midpoint", 1.8, 2.3),
    ("gauss-seidel", "zoh", 0.8, 1.2),
    ("jacobi", "zoh", 0.8, 1.2),
])
def test_convergence_order(write_system, tmp_path, algorithm, approximation, low, high, measured):
    """Halving the step divides the error by 2^order: 2 with midpoint inputs, 1 with zero-order hold."""
    steps = [0.02, 0.01, 0.005]
    errors = [_max_error(write_system, tmp_path, h, algorithm, approximation) for h in steps]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    measured("one-way-order-%s-%s" % (approximation, algorithm), min(orders), "", digits=2)
    assert all(low <= p <= high for p in orders), (errors, orders)


def test_coupled_energy_balance(fmus, tmp_path, measured):
    """Work of the wave = change of mechanical energy + magnetic energy + coil loss + load energy (0.5 %)."""
    system = load_system(REPO_SYSTEMS / "coupled_1dof.yaml", stop_time=20.0)
    summary = run_system(system, tmp_path)
    assert summary["stop_contacts"] == 0
    data, _ = read_csv(tmp_path / "results.csv")
    e = summary["energy_totals_J"]
    work = e["buoy.W_F_wave"]
    books = (data["buoy.E_mech"][-1] - data["buoy.E_mech"][0]) + e["generator.E_mag"] + e["generator.E_coil"] + e["generator.E"]
    assert work > 1000.0
    measured("coupled-energy-balance", abs(books - work) / work, "", 5e-3)
    assert abs(books - work) / work < 5e-3
    # the wave's work computed independently from the recorded force and velocity (trapezoid, 10 ms samples)
    v = np.gradient(data["buoy.z"], data["time"])
    assert np.trapezoid(data["wave.F"] * v, data["time"]) == pytest.approx(work, rel=1e-2)
    # the feedback takes power out: less heave, and less load energy, than the one-way system in the same wave
    one_way = run_system(load_system(REPO_SYSTEMS / "paper_1dof.yaml", stop_time=20.0), tmp_path / "one_way")
    assert summary["max_abs_displacement_m"] < 0.8 * one_way["max_abs_displacement_m"]
    assert e["generator.E"] < one_way["energy_totals_J"]["generator.E"]


def test_travel_limit_in_the_steepest_wave(fmus, tmp_path):
    """H = 2.5 m, T = 1.5 s exceeds 2 m in the free solution: the stop holds and counts contacts."""
    system = load_system(REPO_SYSTEMS / "paper_1dof.yaml", {"wave.H": 2.5, "wave.T": 1.5, "generator.R_load": 2.4606},
                         stop_time=10.0)
    summary = run_system(system, tmp_path)
    data, _ = read_csv(tmp_path / "results.csv")
    assert np.max(np.abs(data["buoy.z"])) <= 2.0
    assert np.max(np.abs(closed_form_z(data["time"], 2.5, 1.5))) > 2.2
    assert summary["stop_contacts"] >= 1 and 1.999 < summary["max_abs_displacement_m"] <= 2.0
    assert any("breaking limit" in w for w in summary["warnings"])


def test_execution_order_breaks_cycles_in_file_order(fmus):
    system = load_system(REPO_SYSTEMS / "coupled_1dof.yaml")
    assert execution_order(system) == ["wave", "buoy", "generator"]


def test_2dof_pitch_runs_away_and_is_reported(fmus, tmp_path):
    """No pitch restoring moment: a sine torque from rest gives the pitch rate a non-zero mean."""
    system = load_system(REPO_SYSTEMS / "paper_2dof.yaml", stop_time=20.0)
    run_system(system, tmp_path)
    data, _ = read_csv(tmp_path / "results.csv")
    omega = data["buoy.omega"]
    tau0 = 0.5 * wave_energy_density(1.75, 1030.0)
    # lower bound of the mean rate: tau0 / ((I + m z_max^2) w), the rate of a body with the largest inertia
    assert np.mean(omega) > tau0 / ((395.83 + 250 * 4.0) * 2 * math.pi / 3.5)
    assert data["buoy.theta"][-1] > 10.0


def test_jacobi_and_gauss_seidel_agree(fmus, tmp_path):
    runs = {}
    for algorithm in ("gauss-seidel", "jacobi"):
        system = load_system(REPO_SYSTEMS / "coupled_1dof.yaml", stop_time=10.0, algorithm=algorithm)
        runs[algorithm] = run_system(system, tmp_path / algorithm)
        runs[algorithm]["data"] = read_csv(tmp_path / algorithm / "results.csv")[0]
    diff = np.max(np.abs(runs["jacobi"]["data"]["buoy.z"] - runs["gauss-seidel"]["data"]["buoy.z"]))
    assert diff < 1e-4
    assert runs["jacobi"]["mean_power_W"] == pytest.approx(runs["gauss-seidel"]["mean_power_W"], rel=1e-3)


def test_3dof_system_runs(fmus, tmp_path):
    system = load_system(REPO_SYSTEMS / "buoy3dof.yaml", stop_time=5.0)
    summary = run_system(system, tmp_path)
    data, _ = read_csv(tmp_path / "results.csv")
    assert summary["complete"] and np.max(np.abs(data["buoy.phi"])) > 1e-4
    assert json.loads((tmp_path / "summary.json").read_text())["system"] == "buoy3dof"


def test_mean_power_by_trapezoid_when_no_energy_is_reported(write_system, tmp_path):
    """Without report.energy the mean power is the trapezoidal mean of the power at every step."""
    path = write_system("""
components:
  wave: {fmu: {fmus}/SineWave.fmu, start: {H: 1.75, T: 3.5}}
  buoy: {fmu: {fmus}/Buoy1DoF.fmu}
  generator: {fmu: {fmus}/LinearGenerator.fmu}
connections:
  - {from: wave.F, to: buoy.F_wave}
  - {from: buoy.z, to: generator.z}
  - {from: buoy.v, to: generator.v}
experiment: {stop_time: 8.0, step_size: 0.001}
record: {interval: 0.001, signals: [generator.P, generator.E]}
report: {power: generator.P, window: [2.0, 8.0]}
""")
    summary = run_system(load_system(path), tmp_path / "out")
    data, _ = read_csv(tmp_path / "out" / "results.csv")
    w0, w1 = summary["power_window_s"]   # [2, 8] s shortened to one whole period of 3.5 s: [4.5, 8]
    assert (w0, w1) == (pytest.approx(4.5), 8.0)
    window = data["time"] >= w0 - 1e-9
    assert summary["mean_power_method"].startswith("trapezoidal mean of generator.P")
    assert summary["mean_power_W"] == pytest.approx(np.trapezoid(data["generator.P"][window], data["time"][window]) /
                                                    (w1 - w0), rel=1e-12)
    # and the trapezoid agrees with the exact energy difference to its own accuracy (1 ms samples)
    exact = (data["generator.E"][-1] - data["generator.E"][window][0]) / (w1 - w0)
    assert summary["mean_power_W"] == pytest.approx(exact, rel=1e-4)


def test_regular_wave_response_is_the_forced_oscillators(write_system):
    """A regular-wave run's summary gives each recorded signal's steady amplitude and phase (relative to the wave's
    eta) and its RAO: the damped 1-DoF buoy, m z'' + c z' + k z = F0 sin(w t), is the closed form's
    F0 / sqrt((k - m w^2)^2 + (c w)^2), lagging the force by atan2(c w, k - m w^2)."""
    import math

    from orchestrator.cosim.runner import run_system
    from orchestrator.cosim.system import load_system
    m, k, c, H, T = 250.0, 1.0e4, 400.0, 0.5, 2.5
    path = write_system("""
name: forced
components:
  wave: {fmu: {fmus}/SineWave.fmu, start: {H: %r, T: %r}}
  buoy: {fmu: {fmus}/Buoy1DoF.fmu, start: {m: %r, k: %r, c: %r}}
connections:
  - {from: wave.F, to: buoy.F_wave}
experiment: {stop_time: 60.0, step_size: 0.001}
record: {interval: 0.01, signals: [wave.eta, wave.F, buoy.z]}
report: {power: buoy.E_damping, displacement: buoy.z, window: [40.0, 60.0]}
""" % (H, T, m, k, c))
    response = run_system(load_system(path), None, warn=lambda msg: None)["regular_wave_response"]
    w = 2 * math.pi / T
    F0 = 1030.0 * 9.81 * H * H / 8.0   # the SineWave's E_w width, width 1 m
    z = response["signals"]["buoy.z"]
    assert response["phase_reference"] == "wave.eta" and response["period_s"] == T
    assert z["amplitude"] == pytest.approx(F0 / math.hypot(k - m * w * w, c * w), rel=1e-4)
    assert z["phase_rad"] == pytest.approx(-math.atan2(c * w, k - m * w * w), abs=1e-4)
    assert z["rao"] == pytest.approx(z["amplitude"] / (H / 2), rel=1e-9) and z["rao_unit"] == "m/m"
    assert response["signals"]["wave.F"]["phase_rad"] == pytest.approx(0.0, abs=1e-9)
