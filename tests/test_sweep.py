"""Sweeps on a real Dask cluster: each case equals the same run alone, a killed worker's case is run again, a
killed sweep resumes without rerunning what finished, a failing case is recorded; bad input."""
import csv
import json
import logging
import os
import signal
import subprocess
import sys
import threading
import time

import pytest
from conftest import REPO, run_cli

SYSTEM = REPO / "systems" / "coupled_1dof.yaml"


@pytest.fixture(scope="module")
def cluster(fmus):
    """A local Dask cluster of 2 worker processes (with nannies, which replace a worker that dies)."""
    from dask.distributed import Client, LocalCluster
    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                     scheduler_kwargs={"dashboard_address": ":0"}, silence_logs=logging.ERROR)
    client = Client(c)
    yield c, client
    client.close()
    c.close()


def _sweep_file(tmp_path, heights, periods, stop_time, name="sweep.yaml"):
    path = tmp_path / name
    path.write_text("system: %s\nparameters: {wave.H: %s, wave.T: %s}\nstop_time: %r\n"
                    % (SYSTEM, list(heights), list(periods), stop_time))
    return path


def _rows(out):
    return list(csv.DictReader(open(out / "cases.csv")))


def _data_lines(path):
    return [line for line in path.read_text().splitlines() if not line.startswith("#")]


def test_every_case_equals_the_same_run_alone(cluster, tmp_path):
    """To the last digit: results.csv of each sweep case and of `orchestrator run --set` are the same text."""
    sweep = _sweep_file(tmp_path, [0.5, 1.75], [1.5, 3.5], 2.0)
    code, _, err = run_cli("sweep", sweep, "--out", tmp_path / "s", "--scheduler", cluster[0].scheduler_address)
    assert code == 0, err
    rows = _rows(tmp_path / "s")
    assert len(rows) == 4 and {r["status"] for r in rows} == {"ok"}
    for r in rows:
        alone = tmp_path / ("alone_%s" % r["case"])
        code, _, err = run_cli("run", SYSTEM, "--set", "wave.H=%s" % r["wave.H [m]"], "--set", "wave.T=%s" % r["wave.T [s]"],
                               "--stop-time", "2", "--out", alone, "--quiet")
        assert code == 0, err
        assert _data_lines(tmp_path / "s" / r["run_dir"] / "results.csv") == _data_lines(alone / "results.csv")
        summary = json.loads((alone / "summary.json").read_text())
        assert float(r["mean_power_W"]) == summary["mean_power_W"]
        assert float(r["max_abs_displacement_m"]) == summary["max_abs_displacement_m"]


def test_a_sweep_collects_the_regular_wave_response(cluster, tmp_path):
    """collect: buoy.z:amplitude, buoy.z:phase_rad: each case's steady amplitude and phase of the buoy's heave, as its
    run alone's summary gives them (regular_wave_response)."""
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("system: %s\nparameters: {wave.H: [0.5, 1.0]}\nstop_time: 6.0\n"
                     "collect: [mean_power_W, 'buoy.z:amplitude', 'buoy.z:phase_rad']\n" % SYSTEM)
    code, _, err = run_cli("sweep", sweep, "--out", tmp_path / "s", "--scheduler", cluster[0].scheduler_address)
    assert code == 0, err
    rows = _rows(tmp_path / "s")
    assert len(rows) == 2 and {r["status"] for r in rows} == {"ok"}
    for r in rows:
        alone = tmp_path / ("alone_%s" % r["case"])
        code, _, err = run_cli("run", SYSTEM, "--set", "wave.H=%s" % r["wave.H [m]"], "--stop-time", "6", "--out", alone,
                               "--quiet")
        assert code == 0, err
        z = json.loads((alone / "summary.json").read_text())["regular_wave_response"]["signals"]["buoy.z"]
        assert float(r["buoy.z:amplitude"]) == z["amplitude"] > 0 and float(r["buoy.z:phase_rad"]) == z["phase_rad"]


def test_a_worker_killed_mid_case_is_replaced_and_its_case_rerun(cluster, tmp_path):
    import orchestrator
    c, client = cluster
    sweep = _sweep_file(tmp_path, [0.5, 1.0, 1.5], [1.5, 3.5], 8.0)
    outcome = {}
    thread = threading.Thread(target=lambda: outcome.update(result=orchestrator.sweep(
        sweep, out=tmp_path / "s", scheduler=c.scheduler_address, log=lambda m: None, progress=False)))
    thread.start()
    killed = None
    deadline = time.time() + 120
    while killed is None and time.time() < deadline:
        busy = [w for w, tasks in client.processing().items() if tasks]
        if busy:
            pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed = pid
        time.sleep(0.05)
    thread.join(300)
    assert killed is not None and not thread.is_alive()
    rows = _rows(tmp_path / "s")
    assert len(rows) == 6 and len({r["key"] for r in rows}) == 6
    assert {r["status"] for r in rows} == {"ok"}
    client.wait_for_workers(2, timeout=60)   # the nanny started a new worker


@pytest.mark.validate  # (make validate: a sweep killed and run again)
def test_a_killed_sweep_resumes_without_rerunning_what_finished(cluster, tmp_path):
    sweep = _sweep_file(tmp_path, [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0], [3.5], 6.0)
    out = tmp_path / "s"
    command = [sys.executable, "-m", "orchestrator.cli", "sweep", str(sweep), "--out", str(out), "--workers", "2"]
    p = subprocess.Popen(command, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 180
    while time.time() < deadline and p.poll() is None:
        if (out / "cases.csv").is_file() and len((out / "cases.csv").read_text().splitlines()) >= 3:
            break
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)   # the sweep and its local cluster, at once
    p.wait()
    finished = len(_rows(out))
    assert 2 <= finished < 8, "the sweep was not killed half-way (%d cases had finished)" % finished
    code, _, err = run_cli("sweep", sweep, "--out", out, "--scheduler", cluster[0].scheduler_address)
    assert code == 0, err
    facts = json.loads((out / "sweep.json").read_text())
    assert facts["cases_reused"] >= finished and facts["cases_run"] == 8 - facts["cases_reused"]
    assert "already finished in their folders: not run again" in err
    code, _, err = run_cli("sweep", sweep, "--out", tmp_path / "whole", "--scheduler", cluster[0].scheduler_address)
    assert code == 0, err
    resumed, whole = _rows(out), _rows(tmp_path / "whole")
    assert len(resumed) == 8
    for a, b in zip(resumed, whole):
        assert (a["wave.H [m]"], a["mean_power_W"], a["max_abs_displacement_m"], a["key"]) == (
            b["wave.H [m]"], b["mean_power_W"], b["max_abs_displacement_m"], b["key"])


def test_a_failing_case_is_recorded_and_the_others_finish(cluster, tmp_path):
    # a = 1 T/m2 passes the declared range (a >= 0) but makes B(z) change sign inside the 2 m travel: the
    # generator refuses it at initialization, so that case fails at run time
    (tmp_path / "cases.csv").write_text("generator.a [T/m2],wave.T [s]\n0.1,3.5\n1.0,3.5\n0.1,1.5\n")
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("system: %s\ncases: cases.csv\nstop_time: 1.0\ncollect: [mean_power_W, energy_totals_J.generator.E]\n"
                     % SYSTEM)
    code, _, err = run_cli("sweep", sweep, "--out", tmp_path / "s", "--scheduler", cluster[0].scheduler_address)
    assert code == 1, err
    rows = _rows(tmp_path / "s")
    assert [r["status"] for r in rows] == ["ok", "failed", "ok"]
    assert "changes sign" in rows[1]["error"] and rows[1]["mean_power_W"] == ""
    assert float(rows[0]["energy_totals_J.generator.E"]) > 0 and "failed: generator.a = 1.0" in err


BAD_SWEEPS = [
    ("unknown variable", "parameters: {wave.Hx: [1.0]}", "sweep.yaml:2: parameters.wave.Hx: unknown variable 'wave.Hx'"),
    ("empty grid", "parameters: {wave.H: []}", "sweep.yaml:2: parameters.wave.H: the list of values is empty"),
    ("a value the variable cannot take", "parameters: {wave.H: [1.0, abc]}", "sweep.yaml:2: parameters.wave.H:"),
    ("grid and cases", "parameters: {wave.H: [1.0]}\ncases: c.csv", "give either parameters"),
    ("unknown key", "parameters: {wave.H: [1.0]}\nstop_tme: 2", "unknown key 'stop_tme' (did you mean 'stop_time'?)"),
    ("unknown collect", "parameters: {wave.H: [1.0]}\ncollect: [mean_power]", "collect[0]: unknown summary key"),
    ("malformed cases row", "cases: c.csv", "c.csv:3: malformed row: 1 fields where the header has 2"),
    ("cases unit", "cases: u.csv", "u.csv:1: column 1: wave.H is in m, not ft"),
]


@pytest.mark.parametrize("name, body, message", BAD_SWEEPS, ids=[b[0] for b in BAD_SWEEPS])
def test_bad_sweep_file(fmus, tmp_path, name, body, message):
    (tmp_path / "c.csv").write_text("wave.H [m],wave.T [s]\n1.0,3.5\n2.0\n")
    (tmp_path / "u.csv").write_text("wave.H [ft]\n1.0\n")
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("system: %s\n%s\n" % (SYSTEM, body))
    code, _, err = run_cli("sweep", sweep, "--out", tmp_path / "s")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and message in lines[0], err
    assert not (tmp_path / "s").exists()


@pytest.mark.validate  # (make validate: it waits out the 10 s)
def test_an_unreachable_scheduler_is_told_within_10_s(fmus, tmp_path):
    sweep = _sweep_file(tmp_path, [1.0], [3.5], 1.0)
    t0 = time.time()
    code, _, err = run_cli("sweep", sweep, "--out", tmp_path / "s", "--scheduler", "tcp://127.0.0.1:9")
    lines = err.strip().splitlines()
    assert code == 2 and time.time() - t0 < 20   # 10 s to give up, and the interpreter's start
    assert lines[-1].startswith("error: --scheduler: tcp://127.0.0.1:9: cannot reach a Dask scheduler there"), err
    assert len([line for line in lines if line.startswith("error")]) == 1


def test_a_script_without_a_main_guard_is_told_what_to_add(fmus, tmp_path):
    """A script that calls sweep at its top level: Dask's worker processes import it again; the script stops with
    orchestrator's UserError naming the script and the `if __name__ == "__main__":` it needs (not "Nanny failed to
    start"), within a minute."""
    script = tmp_path / "no_guard.py"
    script.write_text("import orchestrator\norchestrator.sweep(%r, {'wave.H': [0.5, 1.0]}, stop_time=1.0, workers=2)\n"
                      % str(SYSTEM))
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode != 0
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("orchestrator.errors.UserError: %s:" % script) and 'if __name__ == "__main__":' in last
