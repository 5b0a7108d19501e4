"""One front end: each subcommand of `orchestrator` gives what its API function gives, file for file (the command
only parses its arguments and prints)."""
import json

import numpy as np
import xarray as xr
from conftest import REPO, run_cli

import orchestrator

SYSTEM = REPO / "systems" / "paper_1dof.yaml"
IRREGULAR = REPO / "systems" / "hydro_irregular.yaml"
#: what differs between two runs of the same thing: the wall time and the folder they were written to
VOLATILE = {"wall_time_s", "initialization_s", "real_time_factor", "out", "steps_per_second"}


def _summary(folder):
    return {k: v for k, v in json.loads((folder / "summary.json").read_text()).items() if k not in VOLATILE}


def test_run_is_simulate(fmus, tmp_path):
    code, _, err = run_cli("run", SYSTEM, "--stop-time", "5", "--set", "wave.H=0.5", "--out", tmp_path / "cli",
                           "--quiet")
    assert code == 0, err
    result = orchestrator.simulate(SYSTEM, {"wave.H": 0.5}, stop_time=5.0, out=tmp_path / "api", in_memory=False,
                                   progress=False)
    assert (tmp_path / "cli" / "results.csv").read_bytes() == (tmp_path / "api" / "results.csv").read_bytes()
    assert _summary(tmp_path / "cli") == _summary(tmp_path / "api")
    assert result.time[-1] == 5.0 and len(result["buoy.z"]) == len(result.time)   # read from the CSV when used


def test_resume_is_resume(fmus, tmp_path):
    """A run killed after a checkpoint, its folder copied twice: one continued by the command, one by the API."""
    import shutil

    from test_checkpoint import _kill_after_checkpoint
    _kill_after_checkpoint(tmp_path / "killed", 4.0, stop_time="60")
    for name in ("cli", "api"):
        shutil.copytree(tmp_path / "killed", tmp_path / name)
    code, _, err = run_cli("run", "--resume", tmp_path / "cli", "--quiet")
    assert code == 0, err
    result = orchestrator.resume(tmp_path / "api", progress=False)
    assert (tmp_path / "cli" / "results.csv").read_bytes() == (tmp_path / "api" / "results.csv").read_bytes()
    assert _summary(tmp_path / "cli") == _summary(tmp_path / "api")
    assert result.summary["complete"] and result.time[-1] == 60.0


def test_sweep_is_sweep(fmus, tmp_path):
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("system: %s\nparameters: {wave.H: [0.25, 0.5]}\nstop_time: 2.0\n" % SYSTEM)
    code, _, err = run_cli("sweep", sweep, "--out", tmp_path / "cli", "--workers", "1")
    assert code == 0, err
    dataset = orchestrator.sweep(sweep, out=tmp_path / "api", workers=1, progress=False)
    assert (tmp_path / "cli" / "cases.csv").read_text() == (tmp_path / "api" / "cases.csv").read_text()
    xr.testing.assert_identical(xr.load_dataset(tmp_path / "cli" / "sweep.nc"), dataset)
    assert dataset["mean_power_W"].attrs["units"] == "W" and np.all(dataset["mean_power_W"] > 0)


def test_power_matrix_and_aep_are_theirs(fmus, tmp_path):
    code, _, err = run_cli("power-matrix", IRREGULAR, "--hm0", "1:2:1", "--te", "7:7:2", "--duration", "80",
                           "--out", tmp_path / "cli", "--workers", "1")
    assert code == 0, err
    matrix = orchestrator.power_matrix(IRREGULAR, [1.0, 2.0], [7.0], te_step=2.0, duration=80.0,
                                       out=tmp_path / "api", workers=1, progress=False)
    for name in ("power_matrix.csv", "capture_length.csv"):
        assert (tmp_path / "cli" / name).read_text() == (tmp_path / "api" / name).read_text(), name
    assert float(matrix["mean_power_W"].sel(Hm0=2.0)[0]) > float(matrix["mean_power_W"].sel(Hm0=1.0)[0]) > 0
    sea = REPO / "data" / "pacwave_1995_hindcast.csv"
    code, _, err = run_cli("aep", "--power-matrix", tmp_path / "cli" / "power_matrix.csv", "--sea-states", sea,
                           "--out", tmp_path / "aep_cli")
    assert code == 0, err
    aep = orchestrator.annual_energy(tmp_path / "cli" / "power_matrix.csv", sea, out=tmp_path / "aep_api")
    cli = json.loads((tmp_path / "aep_cli" / "aep.json").read_text())
    assert cli == json.loads((tmp_path / "aep_api" / "aep.json").read_text())
    assert cli["aep_MWh"] == aep["aep_MWh"] > 0


def test_optimize_is_optimize(fmus, tmp_path):
    system = REPO / "systems" / "cylinder_pto_regular.yaml"
    code, out, err = run_cli("optimize", system, "--vary", "pto.c:1e3:2e5", "--stop-time", "10",
                             "--max-evaluations", "4", "--out", tmp_path / "cli", "--workers", "1")
    assert code == 0, err
    best = orchestrator.optimize(system, {"pto.c": (1e3, 2e5)}, stop_time=10.0, max_evaluations=4,
                                 out=tmp_path / "api", workers=1, progress=False)
    history = {name: (tmp_path / name / "history.csv").read_text().replace(str(tmp_path / name), "OUT")
               for name in ("cli", "api")}   # each evaluation's folder is in its study's folder
    assert history["cli"] == history["api"]
    optimum = json.loads((tmp_path / "cli" / "optimum.json").read_text().replace(str(tmp_path / "cli"), "OUT"))
    assert optimum == json.loads(json.dumps(best).replace(str(tmp_path / "api"), "OUT"))
    assert "pto.c = %.6g" % best["parameters"]["pto.c"] in out
