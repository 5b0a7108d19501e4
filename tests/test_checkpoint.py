"""Checkpoints: a run killed part-way and resumed gives the same result as an uninterrupted one."""
import json
import subprocess
import sys
import time

import pytest
from conftest import REPO, run_cli

SYSTEM = REPO / "systems" / "coupled_1dof.yaml"


def _kill_after_checkpoint(out, at_least, stop_time="20"):
    """Start a checkpointing run, SIGKILL it once a checkpoint at >= at_least s exists."""
    p = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "run", str(SYSTEM), "--stop-time", stop_time,
                          "--checkpoint-every", "2", "--out", str(out), "--quiet"], cwd=REPO,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    try:
        while time.time() < deadline:
            try:
                if json.loads((out / "checkpoint.json").read_text())["time"] >= at_least:
                    break
            except (OSError, ValueError, KeyError):
                pass
            if p.poll() is not None:
                pytest.fail("the run ended before it could be killed")
            time.sleep(0.02)
    finally:
        p.kill()
        p.wait()


def test_killed_run_resumes_to_the_same_result(fmus, tmp_path):
    killed, whole = tmp_path / "killed", tmp_path / "whole"
    _kill_after_checkpoint(killed, 6.0)
    assert (killed / "checkpoint.json").exists() and not (killed / "summary.json").exists()
    code, out, err = run_cli("run", "--resume", killed, "--quiet")
    assert code == 0, err
    assert "resumed from the checkpoint at t = " in out
    code, _, err = run_cli("run", SYSTEM, "--stop-time", "20", "--out", whole, "--quiet")
    assert code == 0, err
    assert (killed / "results.csv").read_bytes() == (whole / "results.csv").read_bytes()
    a, b = (json.loads((d / "summary.json").read_text()) for d in (killed, whole))
    for key in ("mean_power_W", "energy_totals_J", "max_abs_displacement_m", "stop_contacts", "macro_steps"):
        assert a[key] == b[key], key
    assert not (killed / "checkpoint.json").exists()   # a finished run removes it


def test_resume_without_checkpoint(tmp_path):
    code, out, err = run_cli("run", "--resume", tmp_path)
    assert code == 2 and "no checkpoint here" in err


def test_resume_refuses_a_damaged_checkpoint(fmus, tmp_path):
    code, _, err = run_cli("run", SYSTEM, "--stop-time", "4", "--checkpoint-every", "1", "--out", tmp_path, "--quiet")
    assert code == 0
    (tmp_path / "checkpoint.json").write_text('{"format": "wec-fmu-checkpoint/2", "fmu_states": {"buoy": "@@"}}')
    code, _, err = run_cli("run", "--resume", tmp_path)
    assert code == 2 and "FMU states are damaged" in err


def test_resume_refuses_a_foreign_state(fmus, tmp_path):
    """A state blob of another FMU is refused by the FMU; the run stops with exit code 2."""
    killed = tmp_path / "k"
    _kill_after_checkpoint(killed, 2.0)
    doc = json.loads((killed / "checkpoint.json").read_text())
    doc["fmu_states"]["buoy"] = doc["fmu_states"]["wave"]
    (killed / "checkpoint.json").write_text(json.dumps(doc))
    code, _, err = run_cli("run", "--resume", killed)
    assert code == 2 and "fmu_states.buoy" in err and "the state is of FMU 'SineWave', this is 'Buoy1DoF'" in err


def test_resume_takes_no_other_options(tmp_path):
    code, _, err = run_cli("run", SYSTEM, "--resume", tmp_path)
    assert code == 2 and "give only --resume DIR" in err
