"""The hydro FMUs in the time domain against the frequency domain, an independent Cummins solution, MHKiT's
spectra and the energy books."""
import math

import numpy as np
import pytest
from conftest import REPO
from helpers import read_csv, simulate

from orchestrator.cosim.runner import run_system
from orchestrator.cosim.system import load_system
from orchestrator.hydro.bem import read_dataset

DATA = REPO / "build" / "hydro" / "paper_cylinder.nc"


@pytest.fixture(scope="module")
def body(fmus):
    """The paper cylinder's BEM coefficients (e^{+i omega t}: X conjugated from Capytaine's)."""
    ds = read_dataset(DATA)
    finite = np.isfinite(ds.omega.values)
    sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
    X = ds.excitation_force.sel(wave_direction=0.0, influenced_dof="Heave").values[finite]
    return {"w": ds.omega.values[finite], "A": ds.added_mass.sel(**sel).values[finite],
            "B": ds.radiation_damping.sel(**sel).values[finite], "X": np.conj(X),
            "A_inf": float(ds.added_mass.sel(**sel).values[~finite][0]),
            "M": float(ds.inertia_matrix.sel(**sel)), "C": float(ds.hydrostatic_stiffness.sel(**sel)),
            "rho": float(ds.rho), "g": float(ds.g)}


def _interp(body, w):
    return {k: np.interp(w, body["w"], body[k].real) + (1j * np.interp(w, body["w"], body[k].imag) if k == "X" else 0)
            for k in ("A", "B", "X")}


def _run(write_system, tmp_path, wave, wave_start, buoy_start, stop, step=0.01, signals="[wave.eta, buoy.z, buoy.E_damping]",
         name="system.yaml"):
    path = write_system("""
components:
  wave: {fmu: {fmus}/%s.fmu, start: %s}
  buoy: {fmu: {fmus}/PaperCylinderBuoy.fmu, start: %s}
connections:
  - {from: wave.F_exc, to: buoy.F_exc}
experiment: {stop_time: %r, step_size: %r}
record: {interval: %r, signals: %s}
""" % (wave, wave_start, buoy_start, stop, step, step, signals), name)
    out = tmp_path / name.replace(".yaml", "")
    summary = run_system(load_system(path), out, warn=lambda m: None)
    return read_csv(out / "results.csv")[0], summary


@pytest.mark.parametrize("T", [3.0, 4.5, 6.0, 9.0, 12.0])
def test_regular_wave_steady_state_against_the_frequency_domain(write_system, tmp_path, body, T, measured):
    """Heave amplitude and phase after the start-up against X / (-w^2 (M + A) + i w (B + c) + C_hs) within 1 %;
    the damper's mean power against c w^2 |z|^2 / 2 within 1 %, and never above |X a|^2 / (8 B)."""
    c, H = 20000.0, 1.0
    d, _ = _run(write_system, tmp_path, "PaperCylinderRegularWave", "{H: %r, T: %r, t_ramp: 10}" % (H, T),
                "{c: %r}" % c, 20 * T + 60)
    w = 2 * math.pi / T
    k = _interp(body, w)
    z = k["X"] * H / 2 / (-w * w * (body["M"] + k["A"]) + 1j * w * (k["B"] + c) + body["C"])
    t = d["time"]
    last = t >= t[-1] - 5 * T
    cos_sin = np.linalg.lstsq(np.column_stack([np.cos(w * t[last]), np.sin(w * t[last])]), d["buoy.z"][last],
                              rcond=None)[0]
    simulated = cos_sin[0] - 1j * cos_sin[1]          # z(t) = Re(simulated e^{i w t})
    power = np.polyfit(t[last], d["buoy.E_damping"][last], 1)[0]
    case = "[T=%g]" % T
    measured("regular-heave-amplitude" + case, 100 * abs(abs(simulated) / abs(z) - 1), "%", 1.0)
    measured("regular-heave-phase" + case, abs(np.angle(simulated / z)), "rad", 1e-2)
    damper_power = c * w * w * abs(z) ** 2 / 2
    measured("regular-damper-power" + case, 100 * abs(power / damper_power - 1), "%", 1.0)
    assert abs(simulated) == pytest.approx(abs(z), rel=1e-2)
    assert abs(np.angle(simulated / z)) < 1e-2       # rad
    assert power == pytest.approx(damper_power, rel=1e-2)
    assert power <= abs(k["X"] * H / 2) ** 2 / (8 * k["B"])


def _cummins_free_decay(body, z0, t_end, dt=0.005):
    """Free decay of (M + A_inf) z'' + int_0^t K(t - s) z'(s) ds + C z = 0 from z0 at rest, the convolution
    done directly (no state space): K(t) = 2/pi int B(w) cos(w t) dw over the BEM band; Heun's method (second
    order) with the trapezoid rule for the memory integral."""
    n = int(round(t_end / dt))
    t = np.arange(n + 1) * dt
    K = np.array([2 / np.pi * np.trapezoid(body["B"] * np.cos(body["w"] * x), body["w"]) for x in t])
    z, v = np.zeros(n + 1), np.zeros(n + 1)
    z[0] = z0
    m = body["M"] + body["A_inf"]

    def memory(i):   # int_0^{t_i} K(t_i - s) v(s) ds, trapezoid over v[0..i]
        if i == 0:
            return 0.0
        k = K[i::-1]
        return dt * (np.dot(k, v[:i + 1]) - 0.5 * (k[0] * v[0] + k[-1] * v[i]))

    a = -body["C"] * z0 / m
    for i in range(n):
        v[i + 1], z[i + 1] = v[i] + dt * a, z[i] + dt * v[i]          # predictor
        a_new = (-memory(i + 1) - body["C"] * z[i + 1]) / m
        v[i + 1] = v[i] + 0.5 * dt * (a + a_new)                       # corrector
        z[i + 1] = z[i] + 0.5 * dt * (v[i] + v[i + 1])
        a = (-memory(i + 1) - body["C"] * z[i + 1]) / m
    return t, z


def test_free_decay_against_a_direct_convolution(write_system, tmp_path, body, measured):
    """Released from z0 = 0.2 m in still water: the FMU (radiation as a state space) follows the Cummins
    equation solved with the convolution itself, within 1 % of z0."""
    d, _ = _run(write_system, tmp_path, "PaperCylinderRegularWave", "{H: 0.0, T: 3.5}", "{z0: 0.2}", 12.0,
                step=0.005, signals="[buoy.z]")
    t, z = _cummins_free_decay(body, 0.2, 12.0)
    deviation = np.max(np.abs(d["buoy.z"] - np.interp(d["time"], t, z))) / 0.2
    measured("free-decay", 100 * deviation, "%", 1.0)
    assert deviation < 0.01
    assert np.max(np.abs(d["buoy.z"][d["time"] > 6.0])) < 0.1 * 0.2     # it decays: radiation damps it


@pytest.mark.validate  # (make validate: 8 hours of sea each; the bem_irregular tutorial checks Hm0 in make test)
@pytest.mark.parametrize("spectrum, gamma", [("jonswap", 3.3), ("pierson-moskowitz", 1.0)])
def test_irregular_sea_against_mhkit(fmus, spectrum, gamma, measured):
    """Hours of eta: Hm0 = 4 std(eta) within 2 % of Hs in each; the spectrum against MHKiT's within 5 % over the
    energetic band (bands where S averages 20 % of its peak or more): periodograms (Hann window) integrated over
    bands of five of the components' bins and averaged over 8 seeds (one sea's close components beat within an
    hour), against the integral of MHKiT's S(f) over the same bands. The same seed gives the same sea, another
    seed another."""
    import mhkit.wave.resource as resource
    Hs, Tp, dt, n = 2.0, 8.0, 0.2, 200
    fine = np.linspace(1e-3, 2.0, 20000)
    reference = (resource.jonswap_spectrum(fine, Tp, Hs, gamma) if spectrum == "jonswap"
                 else resource.pierson_moskowitz_spectrum(fine, Tp, Hs)).values.ravel()
    f_lo, df = 0.5 / Tp, (5.0 - 0.5) / Tp / n      # the components' bins (blocks/irregular_wave.py)
    edges = f_lo + df * np.arange(0, n + 1, 5)
    bands = [(lo, hi) for lo, hi in zip(edges[:-1], edges[1:])
             if reference[(fine >= lo) & (fine < hi)].mean() >= 0.2 * reference.max()]
    assert len(bands) >= 3
    sums, hm0_deviation = np.zeros(len(bands)), 0.0
    for seed in range(1, 9):
        start = {"Hs": Hs, "Tp": Tp, "gamma": gamma, "spectrum": spectrum, "seed": seed, "n_components": n}
        eta = simulate(fmus / "PaperCylinderIrregularWave.fmu", 3600.0, dt, start, outputs=["eta"])["eta"][:-1]
        hm0_deviation = max(hm0_deviation, abs(4 * np.std(eta) / Hs - 1))
        assert 4 * np.std(eta) == pytest.approx(Hs, rel=0.02)
        window = np.hanning(len(eta))      # against the leakage of components that fall between the lines
        f = np.fft.rfftfreq(len(eta), dt)
        energy = 2 * np.abs(np.fft.rfft(eta * window)) ** 2 / (len(eta) * np.sum(window ** 2))   # m^2 per line
        sums += [energy[(f >= lo) & (f < hi)].sum() for lo, hi in bands]
        if seed == 1:
            first = eta
        elif seed == 2:
            assert not np.array_equal(eta, first)
    inside = [(fine >= lo) & (fine < hi) for lo, hi in bands]
    expected = np.array([np.trapezoid(reference[band], fine[band]) for band in inside])
    measured("irregular-hm0[%s]" % spectrum, 100 * hm0_deviation, "%", 2.0)
    measured("irregular-spectrum[%s]" % spectrum, 100 * np.max(np.abs(sums / 8 / expected - 1)), "%", 5.0)
    for (lo, hi), band_energy, reference_energy in zip(bands, sums / 8, expected):
        assert band_energy == pytest.approx(reference_energy, rel=0.05), (lo, hi)
    start = {"Hs": Hs, "Tp": Tp, "gamma": gamma, "spectrum": spectrum, "seed": 1, "n_components": n}
    again = simulate(fmus / "PaperCylinderIrregularWave.fmu", 600.0, dt, start, outputs=["eta"])
    assert np.array_equal(again["eta"], first[:len(again["eta"])])


@pytest.mark.validate  # (make validate: minutes of runs)
def test_irregular_damper_power_against_the_frequency_domain(write_system, tmp_path, body, measured):
    """The damper's mean power over an hour of JONSWAP sea against the spectral prediction
    sum c w^2 |z_i|^2 / 2 over the components' frequency responses, within 5 %."""
    from orchestrator.blocks.wecphys import seastate
    c, Hs, Tp, n = 20000.0, 2.0, 8.0, 200
    start = "{Hs: %r, Tp: %r, seed: 3, n_components: %d, t_ramp: 20}" % (Hs, Tp, n)
    d, _ = _run(write_system, tmp_path, "PaperCylinderIrregularWave", start, "{c: %r}" % c, 3600.0, step=0.05,
                signals="[buoy.E_damping]")
    window = d["time"] >= 100.0
    power = (d["buoy.E_damping"][-1] - d["buoy.E_damping"][window][0]) / (d["time"][-1] - d["time"][window][0])
    fp = 1 / Tp
    comps = seastate.components(lambda f: seastate.jonswap(f, Hs, Tp, 3.3), 0.5 * fp, 5 * fp, n, 3)
    expected = 0.0
    for w, a, _ in comps:
        k = _interp(body, w)
        z = k["X"] * a / (-w * w * (body["M"] + k["A"]) + 1j * w * (k["B"] + c) + body["C"])
        expected += c * w * w * abs(z) ** 2 / 2
    measured("irregular-damper-power", 100 * abs(power / expected - 1), "%", 5.0)
    assert power == pytest.approx(expected, rel=0.05)


@pytest.mark.parametrize("system", ["hydro_regular", "hydro_irregular"])
def test_two_way_energy_books(fmus, tmp_path, system, measured):
    """With the generator fed back: the excitation's work = change of mechanical energy + radiated + coil + load
    + magnetic + stops, within 1e-4."""
    s = load_system(REPO / "systems" / ("%s.yaml" % system), stop_time=300.0)
    for signal in [("buoy", "E_mech"), ("buoy", "W_F_exc"), ("buoy", "E_rad"), ("buoy", "E_stop"),
                   ("generator", "E_coil"), ("generator", "E_mag")]:
        if signal not in s.record_signals:
            s.record_signals.append(signal)
    summary = run_system(s, tmp_path, warn=lambda m: None)
    d, _ = read_csv(tmp_path / "results.csv")
    e = summary["energy_totals_J"]
    work = e["buoy.W_F_exc"]
    books = (d["buoy.E_mech"][-1] - d["buoy.E_mech"][0] + e["buoy.E_rad"] + e["buoy.E_stop"] + e["generator.E_coil"]
             + e["generator.E"] + e["generator.E_mag"])
    assert work > 1e4
    measured("hydro-energy-books[%s]" % system, abs(work - books) / work, "", 1e-4)
    assert abs(work - books) / work < 1e-4
    assert summary["energy_books"]["residual_J"] == pytest.approx(work - books, rel=1e-6, abs=1e-9 * work)


def test_a_big_sea_at_the_travel_limit_does_not_hang_and_keeps_the_books(fmus, tmp_path):
    """Regression: Hs = 4.5 m at the 2 m travel limit; a buoy released at rest at its stop that came back to it
    within the same sub-step was located at s = 0 for ever (doStep never returned, at t = 110 s). It now stays
    held to the end of the sub-step; every contact is still counted and the books close."""
    s = load_system(REPO / "systems" / "hydro_irregular.yaml", {"wave.Hs": 4.5, "wave.Tp": 8.8564, "wave.seed": 1},
                    stop_time=200.0)
    for signal in [("buoy", "E_mech"), ("buoy", "W_F_exc"), ("buoy", "E_rad"), ("buoy", "E_stop"),
                   ("generator", "E_coil"), ("generator", "E_mag")]:
        if signal not in s.record_signals:
            s.record_signals.append(signal)
    summary = run_system(s, tmp_path, warn=lambda m: None)
    d, _ = read_csv(tmp_path / "results.csv")
    e = summary["energy_totals_J"]
    books = (d["buoy.E_mech"][-1] - d["buoy.E_mech"][0] + e["buoy.E_rad"] + e["buoy.E_stop"] + e["generator.E_coil"]
             + e["generator.E"] + e["generator.E_mag"])
    assert summary["stop_contacts"] >= 5 and np.max(np.abs(d["buoy.z"])) <= 2.0 + 1e-9
    assert abs(e["buoy.W_F_exc"] - books) / e["buoy.W_F_exc"] < 1e-4
