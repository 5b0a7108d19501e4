"""`orchestrator optimize` (issue 17): the paper's cylinder on a LinearPTO in a regular wave against the frequency
domain (the optimal passive damping |Z_i|, the reactive bound |F|^2 / (8 B)), an optimization stopped and
restarted, and bad input."""
import json
import math

import numpy as np
import pytest
from conftest import REPO, run_cli

from orchestrator.hydro.bem import read_dataset
from orchestrator.studies.optimize import Variable, optimize

SYSTEM = REPO / "systems" / "cylinder_pto_regular.yaml"
STOP = 40.0  # s: 5 s of ramp, the mean power over whole periods of [20, 40] s


@pytest.fixture(scope="module")
def cylinder(fmus):
    """The paper cylinder's heave at T = 3.5 s from its BEM data (e^{+i omega t}): M, A, B, C, the force of H = 1 m."""
    ds = read_dataset(REPO / "build" / "hydro" / "paper_cylinder.nc")
    finite = np.isfinite(ds.omega.values)
    sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
    w = 2 * math.pi / 3.5
    grid = ds.omega.values[finite]
    X = np.conj(ds.excitation_force.sel(wave_direction=0.0, influenced_dof="Heave").values[finite])
    return {"w": w, "M": float(ds.inertia_matrix.sel(**sel)), "C": float(ds.hydrostatic_stiffness.sel(**sel)),
            "A": float(np.interp(w, grid, ds.added_mass.sel(**sel).values[finite])),
            "B": float(np.interp(w, grid, ds.radiation_damping.sel(**sel).values[finite])),
            "F": abs(complex(np.interp(w, grid, X.real), np.interp(w, grid, X.imag))) * 0.5}


def test_optimal_passive_damping_is_the_intrinsic_impedance(cylinder, tmp_path, measured):
    """One parameter with a known answer: c_opt = |Z_i(w)| = |B + i (w (M + A) - C / w)| within 1 % (the issue asks
    3 %), its power 1/2 c |F|^2 / |Z_i + c|^2 within 1 %, in at most 30 evaluations."""
    c = cylinder
    reactance = c["w"] * (c["M"] + c["A"]) - c["C"] / c["w"]
    c_opt = math.hypot(c["B"], reactance)
    power = 0.5 * c_opt * c["F"] ** 2 / ((c["B"] + c_opt) ** 2 + reactance ** 2)
    doc = optimize(SYSTEM, [Variable("pto.c", 1e3, 2e5)], out=tmp_path / "opt", workers=1, stop_time=STOP,
                   log=lambda m: None)
    measured("passive-optimum-c", 100 * abs(doc["parameters"]["pto.c"] / c_opt - 1), "%", 1.0)
    measured("passive-optimum-power", 100 * abs(doc["objective"]["value"] / power - 1), "%", 1.0)
    measured("passive-optimum-evaluations", doc["evaluations"], "", 30)
    assert doc["parameters"]["pto.c"] == pytest.approx(c_opt, rel=1e-2)
    assert doc["objective"]["value"] == pytest.approx(power, rel=1e-2)
    assert doc["evaluations"] <= 30
    saved = json.loads((tmp_path / "opt" / "optimum.json").read_text())
    assert saved["parameters"] == doc["parameters"] and saved["evaluations"] == doc["evaluations"]
    rows = (tmp_path / "opt" / "history.csv").read_text().splitlines()
    assert rows[0].startswith("evaluation,pto.c [N.s/m],mean_power_W [W]") and len(rows) == doc["evaluations"] + 1
    assert (tmp_path / "opt" / "optimum.png").stat().st_size > 1000


@pytest.mark.validate  # (make validate: minutes of runs)
def test_unconstrained_reactive_control_reaches_the_bound(cylinder, tmp_path, measured):
    """Two parameters: c and a negative spring k reach |F|^2 / (8 B) within 2 % (c -> B, k -> w^2 (M + A) - C), in at
    most 80 evaluations."""
    c = cylinder
    bound = c["F"] ** 2 / (8 * c["B"])
    doc = optimize(SYSTEM, [Variable("pto.c", 1e3, 1e5), Variable("pto.k", -1.5e5, 5e4)], out=tmp_path / "opt",
                   workers=1, stop_time=STOP, log=lambda m: None)
    k_bound = c["w"] ** 2 * (c["M"] + c["A"]) - c["C"]
    measured("reactive-bound-power", 100 * (doc["objective"]["value"] / bound - 1), "%", 2.0)
    measured("reactive-bound-c", 100 * (doc["parameters"]["pto.c"] / c["B"] - 1), "%", 5.0)
    measured("reactive-bound-k", 100 * (doc["parameters"]["pto.k"] / k_bound - 1), "%", 5.0)
    measured("reactive-bound-k-value", k_bound, "N/m", digits=3)
    measured("reactive-bound-evaluations", doc["evaluations"], "", 80)
    assert doc["objective"]["value"] == pytest.approx(bound, rel=2e-2)
    assert doc["parameters"]["pto.c"] == pytest.approx(c["B"], rel=5e-2)
    assert doc["parameters"]["pto.k"] == pytest.approx(c["w"] ** 2 * (c["M"] + c["A"]) - c["C"], rel=5e-2)
    assert doc["evaluations"] <= 80


@pytest.mark.validate  # (make validate: minutes of runs)
def test_a_stopped_optimization_restarts_from_its_evaluations(tmp_path):
    """Stopped after 4 evaluations (as a killed one leaves its finished cases), the optimization started again runs
    only what is left: it reuses the 4 and ends where an uninterrupted one ends."""
    variables = [Variable("pto.c", 1e3, 2e5)]
    first = optimize(SYSTEM, variables, out=tmp_path / "opt", workers=1, stop_time=STOP, max_evaluations=4,
                     log=lambda m: None)
    assert first["evaluations"] == 4
    again = optimize(SYSTEM, variables, out=tmp_path / "opt", workers=1, stop_time=STOP, log=lambda m: None)
    whole = optimize(SYSTEM, variables, out=tmp_path / "whole", workers=1, stop_time=STOP, log=lambda m: None)
    assert again["reused"] == 4 and again["evaluations"] == whole["evaluations"] and whole["reused"] == 0
    assert again["parameters"] == whole["parameters"]


@pytest.mark.parametrize("args, message", [
    (["--vary", "pto.c:5e4:1e3"], "the range is empty"),
    (["--vary", "pto.c:-10:1e3"], "leave the FMU's declared range [0, inf]"),
    (["--vary", "pto.q:0:1"], "the system has no start value pto.q"),
    (["--vary", "pto.c"], "expected COMPONENT.VARIABLE:LOW:HIGH"),
    (["--vary", "pto.c:0:1e5", "--objective", "mean_pwr_W"], "not a figure the runs of cylinder_pto_regular.yaml report"),
    (["--vary", "pto.c:0:1e5", "--constraint", "max_abs_q_m<=2"], "not a figure the runs"),
    (["--vary", "pto.c:0:1e5", "--constraint", "max_abs_z_m<2"], "expected KEY<=LIMIT or KEY>=LIMIT"),
    (["--vary", "pto.c:0:1e5", "--sea", "2,8"], "no irregular-wave component"),
    (["--vary", "pto.c:0:1e5", "--max-evaluations", "0"], "--max-evaluations: 0: give a whole number of evaluations"),
    (["--vary", "pto.c:0:1e5", "--regular", "1,1"], "--regular: T: T = 1.0 s is outside the range"),
])
def test_bad_optimize_input(fmus, tmp_path, args, message):
    """One line naming the option and the fix, exit code 2, nothing run."""
    code, out, err = run_cli("optimize", SYSTEM, *args, "--out", tmp_path / "opt", "--workers", "1")
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and message in lines[0], err
    assert not (tmp_path / "opt" / "evaluations").exists()


@pytest.mark.validate  # (make validate: minutes of runs)
def test_power_matrix_tunes_each_bin(fmus, tmp_path, measured):
    """`power-matrix --optimize`: every bin tuned on its own seeds. The cylinder is linear below its travel, so the
    best damping does not depend on Hm0 (the same sea scaled): the two bins' optima agree within 1 % (with a budget
    of 9 evaluations a bin, kept: the two searches see the same objective up to a factor, so they stop at the same
    point); each optimum gives at least the power of the file's fixed damper in the same seas; `aep` takes the
    tuned matrix."""
    from orchestrator import annual_energy, power_matrix
    system = REPO / "systems" / "cylinder_pto_irregular.yaml"
    tuned = power_matrix(system, [0.5, 1.0], [6.0], te_step=2.0, duration=100.0, out=tmp_path / "tuned", workers=1,
                         optimize=[Variable("pto.c", 1e3, 3e5)], max_evaluations=9)
    fixed = power_matrix(system, [0.5, 1.0], [6.0], te_step=2.0, duration=100.0, out=tmp_path / "fixed", workers=1)
    c = tuned["opt_pto.c"].values[:, 0]
    measured("bins-same-optimum", 100 * abs(c[0] / c[1] - 1), "%", 1.0)
    assert c[0] == pytest.approx(c[1], rel=1e-2)
    assert np.all(tuned["mean_power_W"].values >= fixed["mean_power_W"].values)
    header = (tmp_path / "tuned" / "power_matrix.csv").read_text().splitlines()[0]
    assert "opt pto.c [N.s/m]" in header and "evaluations" in header
    assert list(tuned["evaluations"].values[:, 0]) == [9, 9]  # the budget (the two bins' searches are the same)
    energy = annual_energy(tmp_path / "tuned" / "power_matrix.csv", REPO / "data" / "pacwave_1995_hindcast.csv")
    assert energy["aep_MWh"] > 0


@pytest.mark.validate  # (make validate: minutes of runs)
def test_rm3_optimal_passive_damping_is_its_port_impedance(fmus, tmp_path, measured):
    """A real device (issue 18's RM3, WEC-Sim's WAMIT data, b2b off, WEC-Sim's wave H = 2.5 m, T = 8 s): the best
    PTO damping on the float-spar stroke is |Z_th|, the impedance the PTO sees at its joint with the other joint
    free (from the frequency domain of the same BEM data: 1 / v_stroke is linear in c, v = F_th / (Z_th + c)):
    within 3 % (measured 0.1 %), its power 1/2 c |v|^2 within 1 % (0.5 %)."""
    from orchestrator.devices.model import device_data, frequency_response
    from orchestrator.devices.spec import load_device
    data, _ = device_data(load_device(REPO / "blocks" / "devices" / "rm3_wamit.yaml"), log=lambda m: None)
    w = 2 * math.pi / 8.0

    def stroke_rate(c):
        return 1j * w * frequency_response(data, w, False, damping={"stroke": c})[1] * 1.25

    c1 = 1e6
    slope = (1 / stroke_rate(c1) - 1 / stroke_rate(0.0)) / c1  # 1 / F_th
    c_opt = abs((1 / stroke_rate(0.0)) / slope)
    doc = optimize(REPO / "systems" / "rm3_wamit_regular.yaml", [Variable("pto.c", 1e5, 1e7)], out=tmp_path / "opt",
                   workers=1, log=lambda m: None)
    measured("rm3-optimum-c", 100 * abs(doc["parameters"]["pto.c"] / c_opt - 1), "%", 3.0)
    measured("rm3-optimum-c-value", doc["parameters"]["pto.c"], "N.s/m", digits=3)
    power = 0.5 * c_opt * abs(stroke_rate(c_opt)) ** 2
    measured("rm3-optimum-power", 100 * abs(doc["objective"]["value"] / power - 1), "%", 1.0)
    measured("rm3-optimum-evaluations", doc["evaluations"], "", 30)
    assert doc["parameters"]["pto.c"] == pytest.approx(c_opt, rel=0.03)
    assert doc["objective"]["value"] == pytest.approx(power, rel=0.01)
    assert doc["evaluations"] <= 30


def test_a_diverged_evaluation_is_no_optimum(fmus, tmp_path):
    """RM3 at dt 0.1 s with a damper near c dt = the stroke mode's mass (1.67e6 kg): the explicit coupling diverges
    and such a run "absorbed" 1e57 W or more. Such a run now fails (its power beyond what its bodies can absorb
    from the wave FMU's sea, or its values beyond any physical magnitude), and `power-matrix --optimize` bounds each
    evaluation by what any body can absorb in the bin's sea (3 lambda / 2 pi over the spectrum): the diverged runs
    are among the evaluations, failed, and the optimum is not one of them."""
    import glob

    from orchestrator import power_matrix
    from orchestrator.studies.power_matrix import absorption_limit, te_over_tp
    pm = power_matrix(REPO / "systems" / "rm3_irregular.yaml", [1.0], [10.0], hm0_step=2.0, te_step=2.0,
                      duration=200.0, out=tmp_path / "pm", workers=1, optimize=[Variable("pto.c", 1e5, 2e7)],
                      fmu_dir="c")  # the C FMUs (equal to the Python ones, test_c_fmus): the same divergence, faster
    records = [json.loads(open(f).read())
               for f in glob.glob(str(tmp_path / "pm" / "bins" / "*" / "evaluations" / "*" / "case.json"))]
    limit = absorption_limit("jonswap", 10.0 / te_over_tp("jonswap", 3.3), 3.3, 9.81)  # the wave FMU's gamma, g
    ceiling = limit * float(pm["energy_flux_W_per_m"].values[0, 0])
    failed = [r for r in records if not r["summary"].get("complete", False)]
    assert failed and all("diverged" in r["summary"]["error"] for r in failed)
    assert all(r["summary"]["mean_power_W"] <= ceiling for r in records if r not in failed)
    assert 0 < float(pm["mean_power_W"].values[0, 0]) <= ceiling
    assert float(pm["capture_length_m"].values[0, 0]) < limit


@pytest.mark.parametrize("signum", [pytest.param("SIGINT", marks=pytest.mark.validate), "SIGTERM"])  # SIGINT: + resume
def test_a_power_matrix_tuning_stops_at_once_and_resumes_to_the_same_answer(fmus, tmp_path, signum):
    """Ctrl-C (SIGINT to the process group, as a terminal sends it) or SIGTERM while `power-matrix --optimize` tunes
    its bins on two workers: before, SIGINT hung (each bin's tuning thread went on) and SIGTERM waited for every
    bin's tuning; now the command ends within the README's 2 s (5 s here: measured 1.6-2.0 s alone, 3.1 s beside another
    pytest worker's Dask cluster on 2 cores; the tuning it stops has ~30 s left) with its exit code,
    no traceback, no worker and no temporary folder left; started again it reuses what finished and ends with the
    matrix of a run never stopped."""
    import os
    import signal
    import subprocess
    import sys
    import time
    temp = tmp_path / "tmp"
    temp.mkdir()
    args = [sys.executable, "-m", "orchestrator.cli", "power-matrix", str(REPO / "systems" / "cylinder_pto_irregular.yaml"),
            "--hm0", "0.5:1:0.5", "--te", "6:6:2", "--duration", "100", "--optimize", "pto.c:1e3:3e5",
            "--max-evaluations", "6", "--workers", "2"]
    env = dict(os.environ, TMPDIR=str(temp))
    p = subprocess.Popen(args + ["--out", str(tmp_path / "pm")], cwd=REPO, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env, start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and not list((tmp_path / "pm").glob("bins/*/evaluations/*/summary.json")):
        time.sleep(0.1)  # an evaluation has finished: the bins are being tuned
    assert p.poll() is None, p.communicate()
    t0 = time.time()
    os.killpg(p.pid, getattr(signal, signum))
    _, err = p.communicate(timeout=60)
    assert p.returncode == 128 + getattr(signal, signum) and time.time() - t0 < 5.0, err
    assert "Traceback" not in err and not list(temp.iterdir()), err
    assert not (tmp_path / "pm" / "power_matrix.csv").exists()
    if signum == "SIGTERM":
        return  # (the resume is the same after either)
    for out in ("pm", "whole"):
        done = subprocess.run(args + ["--out", str(tmp_path / out)], cwd=REPO, capture_output=True, text=True,
                              env=env, timeout=300)
        assert done.returncode == 0, done.stderr
    assert (tmp_path / "pm" / "power_matrix.csv").read_text() == (tmp_path / "whole" / "power_matrix.csv").read_text()
