"""Diverged runs are failed runs (issue 29, items 1 and 9): a mean power beyond what the bodies can absorb from
the sea of the system's wave FMUs, or a signal grown beyond any physical magnitude, ends the run with exit 1, its
record marked incomplete and its summary written, in `run`, sweeps and `optimize` alike."""

import json
import math

import pytest
from conftest import REPO, run_cli

from orchestrator.cosim.absorption import DEPTH_FACTOR, absorbable_power, capture_length_limit, spectrum_grid
from orchestrator.cosim.introspect import fmu_annotation

CYLINDER = REPO / "systems" / "cylinder_pto_regular.yaml"


def test_the_absorption_limit_against_linear_wave_theory():
    """A regular wave: 3 lambda / (2 pi) times the energy flux rho g^2 H^2 T / (32 pi) (deep water, Airy), times
    the depth factor; JONSWAP: the capture length limit times MHKiT's energy flux of MHKiT's spectrum equals the
    power bound from our spectrum's m_-3 within 1 % (the two spectra's normalizations differ a little)."""
    import numpy as np
    from mhkit.wave import resource
    from orchestrator.blocks.wecphys.seastate import jonswap, moment
    rho, g, H, T = 1025.0, 9.81, 1.5, 7.0
    flux = rho * g**2 * H**2 * T / (32 * math.pi)
    wavelength = g * T**2 / (2 * math.pi)
    assert absorbable_power(H**2 * T**3 / 8, rho, g) == pytest.approx(DEPTH_FACTOR * 3 * wavelength / (2 * math.pi)
                                                                      * flux, rel=1e-12)
    f = spectrum_grid(9.0)
    S = resource.jonswap_spectrum(np.array(f), 9.0, 2.0, 3.3)
    J = float(np.asarray(resource.energy_flux(S, 1000.0, deep=True, rho=rho, g=g)).ravel()[0])
    ours = absorbable_power(moment(f, [jonswap(x, 2.0, 9.0, 3.3) for x in f], -3), rho, g) / DEPTH_FACTOR
    assert capture_length_limit(f, np.asarray(S).ravel(), g) * J == pytest.approx(ours, rel=1e-2)


def test_a_pto_too_stiff_for_the_step_fails_the_run(fmus, tmp_path):
    """The paper cylinder with pto.c = 3e6 (explicitly coupled at 0.01 s: unstable) reported 1.8e9 W as complete:
    now exit 1, the record marked incomplete, the summary says why, with the bound of its wave (H 1 m, T 3.5 s, the
    FMU's water)."""
    out = tmp_path / "run"
    code, _, err = run_cli("run", str(CYLINDER), "--set", "pto.c=3e6", "--out", str(out))
    assert code == 1, err
    assert "exceeds" in err and "diverged" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and "exceeds" in summary["error"]
    assert (out / "results.csv").read_text().splitlines()[-1].startswith("# INCOMPLETE")
    water = fmu_annotation(REPO / "fmus" / "PaperCylinderRegularWave.fmu", "Water")
    limit = absorbable_power(1.0**2 * 3.5**3 / 8, float(water["density"]), float(water["gravity"]))
    assert ("%.4g W the bodies" % limit) in summary["error"]
    assert summary["mean_power_W"] > limit


def test_a_run_within_the_bound_is_complete(fmus, tmp_path):
    """The same system at its own c = 2e4 N.s/m absorbs a fraction of the bound and completes."""
    out = tmp_path / "run"
    code, _, err = run_cli("run", str(CYLINDER), "--out", str(out), "--stop-time", "30")
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    water = fmu_annotation(REPO / "fmus" / "PaperCylinderRegularWave.fmu", "Water")
    limit = absorbable_power(3.5**3 / 8, float(water["density"]), float(water["gravity"]))
    assert summary["complete"] and 0 < summary["mean_power_W"] < limit


def test_a_device_wave_bounds_all_its_bodies(fmus):
    """A device's wave FMU says how many bodies it drives (RM3: float and spar), a body's one."""
    assert fmu_annotation(REPO / "fmus" / "Rm3WamitRegularWave.fmu", "Water")["bodies"] == "2.0"
    assert fmu_annotation(REPO / "fmus" / "PaperCylinderRegularWave.fmu", "Water")["bodies"] == "1.0"


def test_an_unstable_spring_fails_the_run_and_keeps_its_record(fmus, tmp_path):
    """RM3 with pto.k = -1e7 N/m grows until its values' sum overflows while each is finite: it raised
    StopIteration and lost its record; now exit 1 naming the largest signal, the rows kept, summary.json written."""
    out = tmp_path / "run"
    code, _, err = run_cli("run", str(REPO / "systems" / "rm3_regular.yaml"), "--set", "pto.k=-1e7", "--stop-time", "200",
                   "--out", str(out))
    assert code == 1, err
    assert "Traceback" not in err and "diverged" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["stopped_at_s"] < 200
    assert (out / "results.csv").read_text().splitlines()[-1].startswith("# INCOMPLETE")


def test_a_sweep_counts_a_diverged_case_as_failed(fmus, tmp_path):
    """A sweep over pto.c of 2e4 and 3e6 N.s/m: the first case finishes, the second failed (it diverged; its figures
    stay beside its status, as any failed case's, those of the part it ran)."""
    from orchestrator import sweep
    data = sweep(CYLINDER, {"pto.c": [2e4, 3e6]}, out=tmp_path / "sweep", workers=1, stop_time=30.0,
                 progress=False, log=lambda m: None)
    status = [str(x) for x in data["status"].values]
    assert status[0] == "ok" and status[1] != "ok", status
    assert "exceeds" in str(data["error"].values[1])


@pytest.mark.validate  # (make validate: minutes of runs)
def test_optimize_over_decades_skips_the_diverged_dampers(fmus, tmp_path):
    """`optimize --vary pto.c:1e3:1e9` returned 1.16e15 W at c = 4e8 (a diverged run): now the dampers that diverge
    are failed evaluations, the range of six decades is searched on a log scale, and the optimum is a run that
    completed, below the bound and above the system's own c = 2e4 N.s/m (8 evaluations: 6 083 W at
    c = 3.0e4 against 4 933 W)."""
    from orchestrator import optimize, simulate
    doc = optimize(CYLINDER, {"pto.c": (1e3, 1e9)}, out=tmp_path / "opt", workers=1, stop_time=30.0,
                   max_evaluations=8, log=lambda m: None, progress=False)
    history = (tmp_path / "opt" / "history.csv").read_text().splitlines()[1:]
    assert any(",failed," in row for row in history)
    water = fmu_annotation(REPO / "fmus" / "PaperCylinderRegularWave.fmu", "Water")
    limit = absorbable_power(3.5**3 / 8, float(water["density"]), float(water["gravity"]))
    own = simulate(CYLINDER, stop_time=30.0, progress=False).summary["mean_power_W"]
    assert own < doc["objective"]["value"] < limit
    assert "log scale of pto.c" in doc["method"]


def _latching(c_latch):
    """The paper cylinder in a regular wave H 1 m, T 3.5 s on a LatchingPTO (c 1e5 N.s/m, t_latch 1.2 s), 60 s."""
    return {
        "name": "latching",
        "components": {
            "wave": {"fmu": str(REPO / "fmus" / "PaperCylinderRegularWave.fmu"),
                     "start": {"H": 1.0, "T": 3.5, "t_ramp": 5.0}},
            "buoy": {"fmu": str(REPO / "fmus" / "PaperCylinderBuoy.fmu")},
            "pto": {"fmu": str(REPO / "fmus" / "LatchingPTO.fmu"),
                    "start": {"c": 1e5, "t_latch": 1.2, "c_latch": c_latch}},
        },
        "connections": [{"from": "wave.F_exc", "to": "buoy.F_exc"}, {"from": "buoy.z", "to": "pto.x"},
                        {"from": "buoy.v", "to": "pto.v"}, {"from": "pto.F_pto", "to": "buoy.F_pto"}],
        "experiment": {"stop_time": 60.0, "step_size": 0.01},
        "report": {"power": "pto.P", "energy": "pto.E", "window": [30.0, 60.0], "displacement": "buoy.z"},
    }


@pytest.mark.parametrize("c_latch, warned", [(1e6, False), (3e6, True)])
def test_a_pto_counting_energy_the_device_never_gave_is_a_warning(fmus, c_latch, warned):
    """Both sides of the buoy-PTO connection: the buoy's books count the work the latch's force did on it, the
    latch's books what it absorbed (E + E_brake, its inputs held over each step). At c_latch = 1e6 N.s/m they agree
    (within 1 % of the largest work in the books); at 3e6 (c dt above the third of the buoy's inertia, 2.95e4 kg,
    that keeps the coupling accurate) they do not, and the summary's warning says so, with the step m / (3 c) that
    keeps it accurate (the buoy's inertia from its Joints annotation)."""
    import numpy as np

    from orchestrator import simulate
    result = simulate(_latching(c_latch), progress=False)
    books = result.summary["energy_books"]
    (pair,) = books["connections"]
    assert pair["between"] == ["buoy", "pto"]
    totals = result.summary["energy_totals_J"]
    assert pair["work_on_J"]["pto"] == pytest.approx(totals["pto.E"] + totals["pto.E_brake"], rel=1e-12)
    assert pair["work_on_J"]["buoy"] == pytest.approx(totals["buoy.W_F_pto"], rel=1e-12)
    warnings = [w for w in result.summary["warnings"] if w.startswith("energy books")]
    assert bool(warnings) is warned, warnings
    if warned:
        joints = fmu_annotation(REPO / "fmus" / "PaperCylinderBuoy.fmu", "Joints")
        mass = float(np.array(joints["mass"].split(), dtype=float)[0])
        assert "too stiff for the step 0.01 s" in warnings[0]
        assert "below about %.3g s" % (mass / (3 * c_latch)) in warnings[0]
