"""Two-way coupling: second order with and without stop contacts, feedthrough outputs at the reported
time, energy books with many contacts, and iterative coupling on stiff feedback."""
import math

import numpy as np
import pytest
from conftest import REPO, run_cli
from helpers import read_csv
from scipy.integrate import solve_ivp

from orchestrator.cosim.runner import run_system
from orchestrator.cosim.system import load_system

COUPLED = REPO / "systems" / "coupled_1dof.yaml"
# the paper's parameters (MODEL.md), as the blocks default them
M, K, RHO, G = 250.0, 10000.0, 1030.0, 9.81
N, L_COIL, R, L, B0 = 200.0, 0.4823, 0.045, 0.48, 0.75


def _load_energy(tmp_path, step, algorithm, overrides, stop_time):
    system = load_system(COUPLED, overrides, stop_time=stop_time, step_size=step, algorithm=algorithm)
    summary = run_system(system, tmp_path / ("%s_%g" % (algorithm, step)), warn=lambda m: None)
    return summary["energy_totals_J"]["generator.E"], summary


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("case, overrides, contacts", [
    ("no contacts", {"wave.H": 2.5, "wave.T": 1.5, "generator.R_load": 2.4606}, False),
    ("stop contacts", {"wave.H": 4.5, "wave.T": 3.5}, True),
])
def test_two_way_coupling_is_second_order(tmp_path, fmus, algorithm, case, overrides, contacts, measured):
    """The load energy after 10 s as the step halves (2, 1, 0.5, 0.25 ms): successive differences shrink
    by 2^p with p >= 1.8, with the generator's reaction fed back, also when the buoy hits its stops (the
    steps are split at each impact: every FMU steps to it, none integrates across the jump)."""
    results = [_load_energy(tmp_path, h, algorithm, overrides, 10.0) for h in (2e-3, 1e-3, 5e-4, 2.5e-4)]
    energies = [e for e, _ in results]
    hits = {s["stop_contacts"] for _, s in results}
    assert (min(hits) >= 4) if contacts else (hits == {0}), hits
    diffs = [energies[i] - energies[i + 1] for i in range(3)]
    orders = [math.log2(abs(diffs[i] / diffs[i + 1])) for i in range(2)]
    measured("two-way-order-%s-%s" % (case.replace(" ", "-"), algorithm), min(orders), "", 1.8, digits=3)
    assert all(p >= 1.8 for p in orders), (energies, orders)
    if contacts:
        assert all(s["events"]["steps_split"] >= s["stop_contacts"] for _, s in results)


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_energy_books_close_with_many_stop_contacts(tmp_path, fmus, algorithm, measured):
    """60 s of H = 4.5 m, T = 3.5 s two-way, 30+ impacts: the wave's work equals the change of mechanical
    energy + the energy lost at the stops + coil loss + load energy + magnetic energy, to 1e-5."""
    system = load_system(COUPLED, {"wave.H": 4.5, "wave.T": 3.5}, algorithm=algorithm)
    summary = run_system(system, tmp_path, warn=lambda m: None)
    e = summary["energy_totals_J"]
    data, _ = read_csv(tmp_path / "results.csv")
    assert summary["stop_contacts"] >= 30
    books = (data["buoy.E_mech"][-1] - data["buoy.E_mech"][0] + e["buoy.E_stop"] + e["generator.E_coil"]
             + e["generator.E"] + e["generator.E_mag"])
    work = e["buoy.W_F_wave"]
    measured("coupled-energy-books-" + algorithm, abs(work - books) / work, "", 1e-5)
    measured("coupled-stop-contacts-" + algorithm, summary["stop_contacts"], "", digits=3)
    assert abs(work - books) / work < 1e-5
    # the two sides of the coupling agree on the work of the reaction force
    assert abs(e["buoy.W_F_pto"] + e["generator.E_in"]) / work < 1e-5
    # summary.json's energy books (from the FMUs' EnergyBooks annotations) give the same residual
    reported = summary["energy_books"]
    assert reported["external_work_J"] == work
    assert reported["residual_J"] == pytest.approx(work - books, rel=1e-6, abs=1e-9 * work)
    assert all(abs(c["residual_J"]) < 1e-8 * work for c in reported["components"].values())


def test_a_one_way_system_shows_its_missing_reaction_in_the_books(tmp_path, fmus):
    """paper_1dof (the paper's one-way coupling: the generator's force never reaches the buoy): each FMU's own
    books close, and the system's residual is the generator's input energy, which no one paid for."""
    summary = run_system(load_system(REPO / "systems" / "paper_1dof.yaml", stop_time=20.0), tmp_path,
                         warn=lambda m: None)
    books, e = summary["energy_books"], summary["energy_totals_J"]
    assert all(abs(c["residual_J"]) < 1e-6 * books["external_work_J"] for c in books["components"].values())
    assert books["residual_J"] == pytest.approx(-e["generator.E_in"], rel=1e-6)


def test_feedthrough_outputs_are_those_of_the_reported_instant(tmp_path, fmus, measured):
    """The generator's B and F_pto and the buoy's acceleration, recorded at t, are those of z(t), i(t) and
    the inputs at t (they depend on their inputs directly, and are read after the end-of-step inputs)."""
    path = tmp_path / "coupled.yaml"
    text = COUPLED.read_text().replace("signals: [wave.F, buoy.z,", "signals: [wave.F, buoy.a, generator.B, buoy.z,")
    path.write_text(text.replace("../fmus", str(fmus)))
    for algorithm in ("gauss-seidel", "jacobi"):
        run_system(load_system(path, {"wave.H": 2.5, "wave.T": 1.5}, stop_time=5.0, algorithm=algorithm),
                   tmp_path / algorithm, warn=lambda m: None)
        d, _ = read_csv(tmp_path / algorithm / "results.csv")
        a = B0 / 4.0
        flux_error = np.max(np.abs(d["generator.B"] - (B0 - a * d["buoy.z"] ** 2)))
        measured("feedthrough-B[%s]" % algorithm, flux_error, "T", 1e-14)
        assert flux_error < 1e-14
        assert np.max(np.abs(d["generator.F_pto"] - N * (B0 - a * d["buoy.z"] ** 2) * L_COIL * d["generator.i"])) < 1e-9
        expected = (d["wave.F"] - d["generator.F_pto"] - K * d["buoy.z"]) / M
        acceleration_error = np.max(np.abs(d["buoy.a"] - expected))
        measured("feedthrough-a[%s]" % algorithm, acceleration_error, "m/s2", 1e-9)
        assert acceleration_error < 1e-9


def _coupled_reference(N_turns, stop_time, H=1.75, T=3.5, R_load=1.317):
    """The coupled 1-DoF buoy and coil from the equations alone (scipy Radau, tight tolerances):
    m z'' + k z = F0 sin(w t) - N B(z) l i, L i' = N B(z) l z' - (R + R_load) i, E' = R_load i^2."""
    F0, w, a = RHO * G * H ** 2 / 8.0, 2 * math.pi / T, B0 / 4.0

    def rhs(t, y):
        z, v, i, _ = y
        kb = N_turns * (B0 - a * z * z) * L_COIL
        return [v, (F0 * math.sin(w * t) - K * z - kb * i) / M, (kb * v - (R + R_load) * i) / L, R_load * i * i]
    return solve_ivp(rhs, (0.0, stop_time), [0.0, 0.0, 0.0, 0.0], method="Radau", rtol=1e-11, atol=1e-12,
                     dense_output=True)


def test_iterative_coupling_holds_stiff_feedback(tmp_path, fmus, measured):
    """A generator with 50 times the turns (a force factor 50x, its damping 2500x): at a 2 ms step the
    explicit coupling blows up, the iterative one (steps repeated from saved FMU states until the coupled
    values agree) follows the independent solution; the summary gives the iterations per step."""
    overrides, stop, step = {"generator.N": 10000}, 2.0, 2e-3
    reference = _coupled_reference(10000.0, stop)
    explicit = run_system(load_system(COUPLED, overrides, stop_time=stop, step_size=step), tmp_path / "explicit",
                          warn=lambda m: None)
    iterative = run_system(load_system(COUPLED, overrides, stop_time=stop, step_size=step, coupling="iterative"),
                           tmp_path / "iterative", warn=lambda m: None)
    E_ref = reference.sol(stop)[3]
    measured("iterative-load-energy", abs(iterative["energy_totals_J"]["generator.E"] / E_ref - 1), "", 1e-3)
    measured("explicit-load-energy-ratio", explicit["energy_totals_J"]["generator.E"] / E_ref, "", 100)
    assert explicit["energy_totals_J"]["generator.E"] > 100 * E_ref        # unstable
    assert iterative["energy_totals_J"]["generator.E"] == pytest.approx(E_ref, rel=1e-3)
    d, _ = read_csv(tmp_path / "iterative" / "results.csv")
    z_ref = reference.sol(d["time"])[0]
    error, scale = np.abs(d["buoy.z"] - z_ref), np.max(np.abs(z_ref))
    # the coil and the buoy now form a fast mode, w = N B l / sqrt(m L) = 330 rad/s, which a 2 ms step
    # resolves to about (w h)^2 / 12 = 4 % while it rings at the start; it dies out within 0.5 s
    measured("iterative-heave", np.max(error[d["time"] >= 0.5]) / scale, "", 2e-3)
    assert np.max(error) < 1e-2 * scale
    assert np.max(error[d["time"] >= 0.5]) < 2e-3 * scale
    it = iterative["coupling_iterations"]
    assert it["steps"] == 1000 and 2 <= it["mean_per_step"] <= it["max_per_step"] <= 30 and it["steps_not_converged"] == 0


def test_iterative_coupling_is_refused_for_fmus_that_cannot_save_state(write_system, faulty_fmu):
    path = write_system("""
components:
  faulty: {fmu: %s}
  buoy: {fmu: {fmus}/Buoy1DoF.fmu}
connections:
  - {from: faulty.F, to: buoy.F_wave}
experiment: {stop_time: 1.0, step_size: 0.01, coupling: iterative}
""" % faulty_fmu)
    code, out, err = run_cli("validate", path)
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1
    assert "experiment.coupling" in lines[0] and "'faulty'" in lines[0] and "cannot save its state" in lines[0]
