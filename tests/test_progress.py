"""The API shows its progress where someone watches: a bar of the simulated time for a run, of the cases for a study,
on a terminal (here a pseudo-terminal), off with progress=False and into a pipe; and keeps Dask's own log lines out
of a script that logs at INFO unless it asks for them."""
import os
import pty
import subprocess
import sys

from conftest import REPO

SCRIPT = '''
import logging, sys
logging.basicConfig(level=logging.INFO)   # a user's script that logs, at import (the workers import it again)
import dask, orchestrator
if __name__ == "__main__":
    if sys.argv[1] == "asked":
        dask.config.set({"wec-fmu.dask-logs": True})
    if sys.argv[1] == "run":
        r = orchestrator.simulate("systems/paper_1dof.yaml", stop_time=3.0, progress=sys.argv[2] == "on")
    else:
        ds = orchestrator.sweep("systems/paper_1dof.yaml", {"wave.H": [0.25, 0.5]}, stop_time=1.0, workers=1)
    print("ok")
'''


def _script(tmp_path, *args, terminal=False):
    """Run the user's script: (its stderr, on a pseudo-terminal when terminal, else a pipe)."""
    (tmp_path / "user.py").write_text(SCRIPT)
    command = [sys.executable, str(tmp_path / "user.py"), *args]
    if not terminal:
        p = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=600)
        assert p.returncode == 0 and "ok" in p.stdout, p.stderr[-3000:]
        return p.stderr
    leader, follower = pty.openpty()
    p = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=follower, text=True, cwd=REPO)
    os.close(follower)
    chunks = []
    while True:
        try:
            data = os.read(leader, 65536)
        except OSError:  # the terminal closed with the process
            break
        if not data:
            break
        chunks.append(data)
    out, _ = p.communicate(timeout=600)
    os.close(leader)
    err = b"".join(chunks).decode(errors="replace")
    assert p.returncode == 0 and "ok" in out, err[-3000:]
    return err


def test_a_run_shows_a_bar_of_its_simulated_time_where_someone_watches(tmp_path, fmus):
    shown = _script(tmp_path, "run", "on", terminal=True)
    assert "paper_1dof" in shown and "3/3 s" in shown
    assert "3/3 s" not in _script(tmp_path, "run", "off", terminal=True)
    assert "3/3 s" not in _script(tmp_path, "run", "on")   # into a pipe: nothing


def test_a_sweep_shows_its_cases_and_keeps_dasks_lines_out_unless_asked(tmp_path, fmus):
    err = _script(tmp_path, "sweep", terminal=True)
    assert "2/2 cases" in err and "INFO:orchestrator:  [2/2]" in err
    dask_lines = [line for line in err.splitlines() if "distributed." in line]
    assert len(dask_lines) <= 1, dask_lines   # the worker's own line that it loads the quieting preload
    asked = _script(tmp_path, "asked")
    assert len([line for line in asked.splitlines() if "distributed." in line]) > 10
