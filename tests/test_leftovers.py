"""Leftovers of the last hardening (issue 30): each a one-line refusal (exit 2) where a traceback, a hang or a wrong
acceptance was, or what a killed run left behind removed."""
import ctypes
import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import REPO, run_cli

CHAIN = (REPO / "blocks" / "chains" / "buoy1dof.yaml").read_text()


def _one_line_error(code, err, *fragments):
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    assert code == 2 and len(errors) == 1 and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in errors[0], errors[0]
    return errors[0]


@pytest.mark.parametrize("edit, message", [
    (("    mass: m\n", "    mass: (1e20*m)**16\n"), "the inertia matrix D is not finite"),
    (("dh: {theta: 0, d: q,", "dh: {theta: 0, d: (((q+2)**-16)**-16)**-16,"), "degree in its names is above 64"),
    (("dh: {theta: 0, d: q,", "dh: {theta: 0, d: (((q+2)**16)**16)**16,"), "degree in its names is above 64"),
], ids=["mass-overflow", "negative-tower", "positive-tower"])
def test_a_chain_that_would_overflow_or_take_minutes_is_refused_at_once(tmp_path, edit, message):
    """Before: FileNotFoundError of an FMU never written (the overflow), 51 s of sympy (the negative tower)."""
    path = tmp_path / "chain.yaml"
    path.write_text(CHAIN.replace("name: Buoy1DoF", "name: Odd").replace(*edit))
    t0 = time.perf_counter()
    code, out, err = run_cli("build", path, "--out", tmp_path / "fmus")
    _one_line_error(code, err, str(path), message)
    assert time.perf_counter() - t0 < 20 and not (tmp_path / "fmus" / "Odd.fmu").exists()


@pytest.mark.parametrize("name", ["wec_common", "Chain_buoy", "pythonfmu"])
def test_a_chain_named_as_a_bundled_module_is_refused(tmp_path, name):
    path = tmp_path / "chain.yaml"
    path.write_text(CHAIN.replace("name: Buoy1DoF", "name: %s" % name))
    code, out, err = run_cli("build", path, "--out", tmp_path / "fmus")
    _one_line_error(code, err, "is that of a module every FMU carries")
    assert not list((tmp_path / "fmus").glob("*.fmu"))


@pytest.mark.parametrize("address", ["tls://127.0.0.1:8786", "ucx://127.0.0.1:8786", "tcp://127.0.0.1:99999999999",
                                     "tcp://127.0.0.1", "inproc://x", "tcp://h:" + "9" * 5000])
def test_a_scheduler_address_dask_would_misread_is_refused(tmp_path, address):
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("system: %s\nparameters: {wave.H: [0.5]}\nstop_time: 0.1\n" % (REPO / "systems" / "paper_1dof.yaml"))
    code, out, err = run_cli("sweep", sweep, "--out", tmp_path / "out", "--scheduler", address)
    _one_line_error(code, err, "--scheduler", "tcp://HOST:PORT")


def test_writing_into_a_full_disk_or_onto_a_folder_is_one_line(tmp_path, fmus):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full on this machine")
    code, out, err = run_cli("export", REPO / "systems" / "paper_1dof.yaml", "--format", "ssp", "--out", "/dev/full")
    _one_line_error(code, err, "/dev/full", "No space left on device")
    exported = tmp_path / "p.ssp"
    assert run_cli("export", REPO / "systems" / "paper_1dof.yaml", "--format", "ssp", "--out", exported)[0] == 0
    (tmp_path / "imp.yaml").mkdir()
    code, out, err = run_cli("import", exported, "--out", tmp_path / "imp.yaml")
    _one_line_error(code, err, "is a folder: give the system file's name")


def test_a_grid_whose_product_explodes_is_refused_before_it_is_expanded(tmp_path):
    values = "[%s]" % ", ".join(str(0.1 * k + 0.1) for k in range(10))
    names = ["wave.H", "wave.phase", "wave.t_ramp", "wave.lever", "wave.width", "wave.rho"]
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("system: %s\nparameters: {%s}\nstop_time: 0.1\n" % (
        REPO / "systems" / "paper_1dof.yaml", ", ".join("%s: %s" % (n, values) for n in names)))
    t0 = time.perf_counter()
    code, out, err = run_cli("sweep", sweep, "--out", tmp_path / "out")
    _one_line_error(code, err, "more than 100000 cases")
    assert time.perf_counter() - t0 < 20 and not (tmp_path / "out" / "cases.csv").exists()


@pytest.mark.parametrize("system, value, message", [
    ("paper_1dof", "0", "outside the range"), ("paper_1dof", "1e-300", "outside the range"),
    ("paper_1dof", "-0.0", "outside the range"), ("hydro_regular", "0", "outside the range"),
    ("hydro_regular", "100", "outside the range"),
])
def test_validate_refuses_a_period_the_fmu_cannot_take(fmus, system, value, message):
    """Before: validate passed wave.T = 0 (or 1e-300, -0.0), which failed at initialization with an FMU fatal. The
    SineWave's T is at least 0.1 s (gravity waves); a body's regular wave declares the periods of its BEM band."""
    code, out, err = run_cli("validate", REPO / "systems" / ("%s.yaml" % system), "--set", "wave.T=%s" % value)
    _one_line_error(code, err, "wave.T", message)


def test_an_exclusive_minimum_is_refused_at_validation(fmus):
    code, out, err = run_cli("validate", REPO / "systems" / "paper_1dof.yaml", "--set", "wave.rho=0")
    _one_line_error(code, err, "must be above 0", "may not be 0")


def _c_instance(fmu):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(fmu))
    f = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="x")
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.exitInitializationMode()
    return f


def test_the_c_fmus_refuse_a_freed_state_and_garbage_bytes(cfmus):
    """A state freed twice (the pointer kept) and bytes that are no state: fmi2Error, the FMU still usable."""
    from fmpy.fmi1 import FMICallException
    f = _c_instance(cfmus / "LinearPTO.fmu")
    state = f.getFMUstate()
    kept = ctypes.c_void_p(state.value)
    f.freeFMUstate(state)
    with pytest.raises(FMICallException, match="status 3"):
        f.freeFMUstate(kept)
    with pytest.raises(FMICallException, match="status 3"):
        f.deSerializeFMUstate(b"garbage, not a state")
    f.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)
    f.terminate()
    f.freeInstance()


def test_a_killed_runs_unpacked_fmus_are_removed_by_the_next_start(tmp_path, fmus):
    """SIGKILL leaves fmu_<pid>_* in the temporary folder; the next run removes those of processes no longer alive
    and keeps a live process's."""
    env = dict(os.environ, TMPDIR=str(tmp_path))
    run = [sys.executable, "-m", "orchestrator.cli", "run", str(REPO / "systems" / "rm3_regular.yaml"),
           "--stop-time", "100000", "--out"]
    p = subprocess.Popen(run + [str(tmp_path / "killed")], cwd=REPO, env=env, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and not list(tmp_path.glob("fmu_%d_*" % p.pid)):
        time.sleep(0.2)
    left = list(tmp_path.glob("fmu_%d_*" % p.pid))
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    assert left and all(folder.exists() for folder in left)
    mine = tmp_path / ("fmu_%d_kept" % os.getpid())
    mine.mkdir()
    done = subprocess.run([sys.executable, "-m", "orchestrator.cli", "run", str(REPO / "systems" / "paper_1dof.yaml"),
                           "--stop-time", "0.1", "--out", str(tmp_path / "next")], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert not any(folder.exists() for folder in left) and mine.exists()


def test_signals_after_the_last_step_still_stop_the_run(tmp_path, fmus, monkeypatch):
    """Both SIGINTs while the run closes, after its last step, the second raised inside an FMU's Python code (where
    pythonfmu swallows it; here the close swallows it the same way): before, the run returned as if nothing had come
    (the CLI's exit 0); now it stops as asked, Interrupted (the CLI's exit 130), its summary complete and saying so."""
    import json

    import orchestrator
    from orchestrator.cosim.kernel import Kernel

    original = Kernel.close

    def close(self):
        os.kill(os.getpid(), signal.SIGINT)
        try:
            os.kill(os.getpid(), signal.SIGINT)  # the second one: KeyboardInterrupt, swallowed as pythonfmu does
        except KeyboardInterrupt:
            pass
        original(self)

    monkeypatch.setattr(Kernel, "close", close)
    with pytest.raises(orchestrator.Interrupted) as stopped:
        orchestrator.simulate(REPO / "systems" / "paper_1dof.yaml", stop_time=0.5, out=tmp_path / "run",
                              handle_signals=True, progress=False)
    assert stopped.value.signum == signal.SIGINT and stopped.value.complete
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["complete"] and summary["signal"] == "SIGINT" and summary["signal_after_last_step"]
    assert float(stopped.value.result.time[-1]) == 0.5 and len(stopped.value.result.time) == 51   # every row


def test_a_signal_while_the_cluster_starts_waits_for_it(monkeypatch):
    """A SIGINT while the local Dask cluster starts (issue 29 item 11: a half-made cluster printed Dask's atexit
    AssertionError) waits until the block that starts it ends, then stops the process as it would have: the block
    runs to its end, the KeyboardInterrupt comes after it, and the handler is the one before."""
    from orchestrator.cosim.outdir import signals_held

    handler = signal.getsignal(signal.SIGINT)
    finished = []
    with pytest.raises(KeyboardInterrupt):
        with signals_held():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)  # (a signal is handled between bytecodes: it would have come by now)
            finished.append(True)
    assert finished == [True] and signal.getsignal(signal.SIGINT) is handler
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, [])
