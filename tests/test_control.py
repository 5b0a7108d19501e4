"""Controllers as blocks (issue 17): latching against the best passive damper, the controllers' energy books, the
PTO's efficiency."""
import math

import numpy as np
import pytest
from conftest import REPO
from orchestrator.blocks.wecphys.pto import Declutching, Latching, electric_power, pto_force

from orchestrator import simulate
from orchestrator.hydro.bem import read_dataset
from orchestrator.studies.optimize import Variable, optimize


def _system(pto, start, T=6.0, H=1.0, stop=80.0):
    """The paper's cylinder (BEM) in a regular wave with a PTO block on its heave."""
    return {
        "name": "control",
        "components": {
            "wave": {"fmu": str(REPO / "fmus" / "PaperCylinderRegularWave.fmu"), "start": {"H": H, "T": T, "t_ramp": 5.0}},
            "buoy": {"fmu": str(REPO / "fmus" / "PaperCylinderBuoy.fmu")},
            "pto": {"fmu": str(REPO / "fmus" / ("%s.fmu" % pto)), "start": start},
        },
        "connections": [{"from": "wave.F_exc", "to": "buoy.F_exc"}, {"from": "buoy.z", "to": "pto.x"},
                        {"from": "buoy.v", "to": "pto.v"}, {"from": "pto.F_pto", "to": "buoy.F_pto"}],
        "experiment": {"stop_time": stop, "step_size": 0.01},
        "record": {"interval": 0.05, "signals": ["buoy.z", "pto.P", "pto.E", "pto.E_elec"]},
        "report": {"power": "pto.P", "energy": "pto.E", "window": [30.0, stop], "displacement": "buoy.z"},
    }


def _passive_optimum(T, H=1.0):
    """(c_opt = |Z_i|, its mean power) of the paper cylinder in the frequency domain at period T [s]."""
    ds = read_dataset(REPO / "build" / "hydro" / "paper_cylinder.nc")
    finite = np.isfinite(ds.omega.values)
    sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
    grid, w = ds.omega.values[finite], 2 * math.pi / T
    A = np.interp(w, grid, ds.added_mass.sel(**sel).values[finite])
    B = np.interp(w, grid, ds.radiation_damping.sel(**sel).values[finite])
    X = np.conj(ds.excitation_force.sel(wave_direction=0.0, influenced_dof="Heave").values[finite])
    F = abs(complex(np.interp(w, grid, X.real), np.interp(w, grid, X.imag))) * H / 2
    reactance = w * (float(ds.inertia_matrix.sel(**sel)) + A) - float(ds.hydrostatic_stiffness.sel(**sel)) / w
    c = math.hypot(B, reactance)
    return c, 0.5 * c * F ** 2 / ((B + c) ** 2 + reactance ** 2)


@pytest.mark.validate  # (make validate: minutes of runs)
def test_latching_beats_the_best_passive_damper(fmus, tmp_path, measured):
    """The cylinder's natural period (2.96 s) is shorter than the wave's (6 s): latching (its t_latch tuned by the
    optimizer, c = 1e5 N.s/m while free) gives at least 30 % more useful power than the best passive damper
    (the frequency domain's |Z_i|, which the time domain reproduces within 1 %); the latch's own dissipation
    is not counted as power."""
    c_opt, best_passive = _passive_optimum(6.0)
    passive = simulate(_system("LinearPTO", {"c": c_opt}))
    assert passive.summary["mean_power_W"] == pytest.approx(best_passive, rel=1e-2)
    system = tmp_path / "latching.yaml"
    import yaml
    doc = _system("LatchingPTO", {"c": 1e5, "c_latch": 1e6})
    system.write_text(yaml.safe_dump(doc))
    tuned = optimize(system, [Variable("pto.t_latch", 0.2, 2.5)], out=tmp_path / "opt", workers=1, log=lambda m: None)
    measured("latching-gain", tuned["objective"]["value"] / best_passive, "", 1.3, digits=3)
    measured("latching-t", tuned["parameters"]["pto.t_latch"], "s", digits=3)
    measured("latching-evaluations", tuned["evaluations"], "")
    measured("latching-power", tuned["objective"]["value"] / 1e3, "kW", digits=3)
    measured("latching-passive-power", best_passive / 1e3, "kW", digits=2)
    assert tuned["objective"]["value"] > 1.3 * best_passive, (tuned, best_passive)


@pytest.mark.parametrize("pto, start", [
    ("LinearPTO", {"c": 2.7e4, "k": -8.8e4, "eta": 0.8}),           # reactive, power both ways
    ("LinearPTO", {"c": 5e4, "F_max": 2e4}),                          # passive within a force limit
    ("LatchingPTO", {"c": 1e5, "t_latch": 1.2, "c_latch": 1e6}),
    ("DeclutchingPTO", {"c": 5e4, "fraction": 0.3}),
], ids=["reactive", "force-limit", "latching", "declutching"])
def test_controllers_energy_books(fmus, pto, start, measured):
    """The wave's work on the buoy = its stored energy's change + radiated + what the controller took, within 1e-4
    (the master's books over the buoy's declared ones); what the PTO counts as absorbed (with its brake, for the
    latch) matches the work the buoy did on it within 1 % (inputs held over each 10 ms step)."""
    result = simulate(_system(pto, start, T=3.5))
    books = result.summary["energy_books"]["components"]["buoy"]
    measured("controller-energy-books[%s]" % pto, abs(books["residual_J"]) / abs(books["work_J"]), "", 1e-4)
    assert abs(books["residual_J"]) < 1e-4 * abs(books["work_J"]), books
    totals = result.summary["energy_totals_J"]
    absorbed = totals["pto.E"] + totals.get("pto.E_brake", 0.0)
    assert absorbed == pytest.approx(-totals["buoy.W_F_pto"], rel=1e-2, abs=1e-3 * abs(books["work_J"]))
    if start.get("eta", 1.0) < 1.0:   # reactive: it drives the body part of each cycle, at a cost
        assert totals["pto.E_elec"] < start["eta"] * totals["pto.E"]


def test_pto_physics():
    """The force law, the efficiency in each direction, the latch and the clutch as plain functions."""
    assert pto_force(0.1, 2.0, 100.0, 50.0) == pytest.approx(205.0)
    assert pto_force(0.1, 2.0, 100.0, 50.0, force_limit=150.0) == 150.0
    assert pto_force(1.5, 0.0, 0.0, 0.0, x_max=1.0, k_guard=1000.0) == pytest.approx(500.0)
    assert electric_power(100.0, 0.8) == pytest.approx(80.0) and electric_power(-100.0, 0.8) == pytest.approx(-125.0)
    latch = Latching(t_latch=1.0)
    held = [latch.update(t, math.cos(t), 0.0) for t in np.arange(0.0, 6.0, 0.01)]   # v crosses zero at pi/2, 3 pi/2
    t = np.arange(0.0, 6.0, 0.01)
    assert not any(np.array(held)[t < math.pi / 2]) and all(np.array(held)[(t > math.pi / 2 + 0.02) & (t < math.pi / 2 + 0.98)])
    assert latch.count == 2
    clutch = Declutching(0.5)
    on = np.array([clutch.update(x, math.sin(x)) for x in np.arange(0.0, 20.0, 0.01)])
    t = np.arange(0.0, 20.0, 0.01)
    assert not on[(t > 3 * math.pi + 0.05) & (t < 3.5 * math.pi - 0.05)].any()    # off for half the half-cycle
    assert on[(t > 3.5 * math.pi + 0.05) & (t < 4 * math.pi - 0.05)].all()
