"""Checkpoints: a run killed part-way and resumed gives the same result as an uninterrupted one."""
import json
import struct
import subprocess
import sys
import time

import pytest
from conftest import REPO, run_cli

SYSTEM = REPO / "systems" / "coupled_1dof.yaml"


def _kill_after_checkpoint(out, at_least, stop_time="20", system=SYSTEM):
    """Start a checkpointing run, SIGKILL it once a checkpoint at >= at_least s exists."""
    p = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "run", str(system), "--stop-time", stop_time,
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
    assert code == 2 and "fmu_states.buoy" in err and "the state of another FMU (its GUID differs)" in err


def test_resume_takes_no_other_options(tmp_path):
    code, _, err = run_cli("run", SYSTEM, "--resume", tmp_path)
    assert code == 2 and "give only --resume DIR" in err


@pytest.fixture(scope="module")
def rm3_checkpoint(fmus, tmp_path_factory):
    """A checkpoint of RM3 in its regular wave (a device with radiation states, a LinearPTO, a regular wave)."""
    out = tmp_path_factory.mktemp("rm3") / "killed"
    _kill_after_checkpoint(out, 4.0, stop_time="200", system=REPO / "systems" / "rm3_regular.yaml")
    return out


#: the header the Python FMUs' guard (blocks/c/guard/state_guard.c) writes before a state's JSON: magic, token,
#: size, checksum (FNV-1a, 64 bits), time
GUARD_HEADER = struct.Struct("<8sQQQd")


def _fnv1a(data):
    h = 1469598103934665603
    for byte in data:
        h = ((h ^ byte) * 1099511628211) % 2 ** 64
    return h


def _edit_state(doc, component, edit, checksum=True):
    """Edit a Python FMU's state in a checkpoint as someone who knows its format would (its checksum made again
    unless checksum=False)."""
    import base64
    blob = base64.b64decode(doc["fmu_states"][component])
    magic, token, _, old, time = GUARD_HEADER.unpack_from(blob)
    state = json.loads(blob[GUARD_HEADER.size:])
    edit(state)
    payload = json.dumps(state).encode()
    header = GUARD_HEADER.pack(magic, token, len(payload), _fnv1a(payload) if checksum else old, time)
    doc["fmu_states"][component] = base64.b64encode(header + payload).decode()


@pytest.mark.parametrize("component, edit, checksum, message", [
    ("device", lambda s: s["internal"]["x"].append(0.0), True, "its x has"),
    ("device", lambda s: s["internal"]["q"].pop(), True, "its q has 1 values, this chain's 2"),
    ("pto", lambda s: s["variables"].update(c=0.0), True, "the state holds c = 0.0, the system 1200000.0"),
    ("wave", lambda s: s["variables"].update(T=4.0), True, "the state holds T = 4.0, the system 8.0"),
    ("pto", lambda s: s["variables"].update(c=0.0), False, "altered (its checksum differs)"),
], ids=["radiation-state", "joint", "pto-damping", "wave-period", "checksum"])
def test_resume_refuses_a_state_that_is_not_of_this_run(rm3_checkpoint, tmp_path, component, edit, checksum,
                                                        message):
    """States edited in a checkpoint (issue 29 item 5) were resumed: an extra radiation state in the device's, a
    PTO damping of 0 where the system says 1.2e6 N.s/m, a wave period of 4 s where it says 8 s. Now one line naming
    the state, exit 2, and the run folder as it was; an edit that leaves the checksum as it was is refused by the
    FMU's guard itself."""
    import shutil
    run = tmp_path / "run"
    shutil.copytree(rm3_checkpoint, run)
    doc = json.loads((run / "checkpoint.json").read_text())
    _edit_state(doc, component, edit, checksum)
    (run / "checkpoint.json").write_text(json.dumps(doc))
    before = (run / "results.csv").read_bytes()
    code, _, err = run_cli("run", "--resume", run)
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    assert code == 2 and len(errors) == 1 and "fmu_states.%s" % component in errors[0] and message in errors[0], err
    assert (run / "results.csv").read_bytes() == before and (run / "checkpoint.json").exists()


def test_an_untouched_rm3_checkpoint_resumes(rm3_checkpoint, tmp_path):
    """The same checkpoint unedited resumes (the checks above refuse only the edits)."""
    import shutil
    run = tmp_path / "run"
    shutil.copytree(rm3_checkpoint, run)
    code, out, err = run_cli("run", "--resume", run, "--quiet")
    assert code == 0 and "resumed from the checkpoint at t = " in out, err
