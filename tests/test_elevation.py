"""The imported wave (WEC-Sim's elevationImport): a sampled regular wave given as a series gives the regular-wave
FMU's excitation; the record's components against numpy's FFT; WEC-Sim's record read from its .mat file; bad
records get one line."""
import math

import numpy as np
import pytest
from conftest import REPO, run_cli
from fmu_driver import Driver
from orchestrator.blocks.wecphys.elevation import elevation_components, read_elevation

SYSTEM = REPO / "systems" / "rm3_mooring_matrix.yaml"
OUTPUTS = ["F_exc_float_surge", "F_exc_float_heave", "F_exc_float_pitch", "F_exc_spar_surge", "F_exc_spar_heave",
           "F_exc_spar_pitch"]


def _record(path, T, H=2.5, phase=0.4, duration=400.0, dt=0.01):
    t = np.arange(0.0, duration, dt)
    np.savetxt(path, np.column_stack([t, H / 2 * np.cos(2 * math.pi / T * t + phase)]), delimiter=",",
               header="time [s],eta [m]", comments="")
    return path


def _excitation(fmu, start, stop=400.0, h=0.05):
    d = Driver(fmu, start)
    rows = []
    try:
        for n in range(int(round(stop / h))):
            d.step(n * h, h)
            rows.append(d.get(["eta"] + OUTPUTS))
    finally:
        d.close()
    return np.array(rows)


@pytest.mark.parametrize("T", [8.0, 9.3])
def test_a_sampled_regular_wave_gives_the_regular_waves_excitation(fmus, tmp_path, T):
    """H 2.5 m over 400 s at 0.01 s: T = 8 s (50 periods: one component) and T = 9.3 s (43.01 periods: the record's
    end does not meet its start, 77 components): each excitation output within 0.5 % of the regular-wave FMU's
    amplitude over 50-350 s (measured 1e-12 and 0.07 %)."""
    record = _record(tmp_path / "eta.csv", T)
    ours = _excitation(fmus / "Rm3MooredElevationWave.fmu", {"elevation_file": str(record)})
    regular = _excitation(fmus / "Rm3MooredRegularWave.fmu", {"H": 2.5, "T": T, "phase": 0.4})
    t = np.arange(1, len(ours) + 1) * 0.05
    middle = (t >= 50.0) & (t <= 350.0)
    for k, name in enumerate(["eta"] + OUTPUTS):
        amplitude = np.max(np.abs(regular[middle, k]))
        assert np.max(np.abs(ours[middle, k] - regular[middle, k])) <= 5e-3 * amplitude, name


def test_the_components_against_numpys_fft():
    """WEC-Sim's record (its .mat file, through scipy): its components over 0.2-1.25 rad/s against numpy's rfft of
    the whole record at the same frequencies, amplitudes within 1e-3 of the largest (the block averages' response
    divided out; what remains is the record's content above the averaged record's Nyquist frequency, 5 rad/s,
    folded into the band: 3e-4 measured), and the share of the record's variance inside the band as numpy's
    spectrum says (82 %: the rest lies above 1.25 rad/s, where the moored RM3's waves stop)."""
    times, eta = read_elevation(REPO / "data" / "rm3_mooring_eta.mat")
    assert len(times) == 360000 and times[1] - times[0] == pytest.approx(0.01)
    comps, share = elevation_components(times, eta, 0.2, 1.25)
    x = np.array(eta) - np.mean(eta)
    spectrum = np.fft.rfft(x) * 2 / len(x)
    w = 2 * np.pi * np.fft.rfftfreq(len(x), 0.01)
    ours = np.array([a for _, a, _ in comps])
    theirs = np.abs(np.interp([c[0] for c in comps], w, spectrum.real) + 1j * np.interp([c[0] for c in comps], w,
                                                                                         spectrum.imag))
    assert np.max(np.abs(ours - theirs)) <= 1e-3 * theirs.max()
    power = np.abs(spectrum) ** 2
    inside = (w >= 0.2) & (w <= 1.25)
    assert share == pytest.approx(power[inside].sum() / power[1:].sum(), abs=0.02)


@pytest.mark.parametrize("text, message", [
    ("time [s],eta [m]\n0,0\n0.1,0.1\n0.2,nan\n" + "".join("%.1f,0\n" % (0.3 + 0.1 * k) for k in range(20)),
     "row 4: (0.2, nan) is not a finite number"),
    ("0,0\n0.1,0.1\n0.5,0\n" + "".join("%.1f,0\n" % (0.6 + 0.1 * k) for k in range(20)),
     "row 3: the time steps from 0.1 s to 0.5 s"),
    ("0,0\n0.1,0\n", "2 samples: an elevation record needs at least 16"),
])
def test_a_bad_record_is_one_line(tmp_path, text, message):
    (tmp_path / "eta.csv").write_text(text)
    code, out, err = run_cli("run", SYSTEM, "--set", "wave.elevation_file=%s" % (tmp_path / "eta.csv"),
                             "--stop-time", "1", "--out", tmp_path / "out")
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    assert code == 2 and len(errors) == 1 and message in errors[0] and "eta.csv" in errors[0], err
