"""Safe by construction: each reproduction of the safety review as a regression test.

Outputs stay in their folder and are taken by one run at a time; SIGINT, SIGTERM, SIGKILL, a file-size
limit lose nothing (whole rows, marker, summary, checkpoint; resume byte-identical); a checkpoint that does
not fit the run is refused naming the field; bounded input; one line for every bad input, never a traceback.
"""
import json
import os
import pickle
import random
import resource
import signal
import subprocess
import sys
import time
import zipfile

import pytest
from conftest import REPO, run_cli

SYSTEM = REPO / "systems" / "paper_1dof.yaml"


def _one_line(err):
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith("warning: ")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def _start(args, env=None, **kw):
    return subprocess.Popen([sys.executable, "-m", "orchestrator.cli", *map(str, args)], cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, **kw)


def _wait_for(path, predicate=lambda p: True, timeout=120, process=None):
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            if path.exists() and predicate(path):
                return
        except (OSError, ValueError, KeyError):
            pass
        if process is not None and process.poll() is not None:
            pytest.fail("the process ended first: %s" % process.stderr.read())
        time.sleep(0.02)
    pytest.fail("timed out waiting for %s" % path)


def _rows_whole(csv_path):
    """Every data row has the header's number of fields (comment lines aside), and the file ends a line."""
    text = csv_path.read_text()
    assert text.endswith("\n")
    lines = [line for line in text.splitlines() if not line.startswith("#")]
    width = len(lines[0].split(","))
    assert all(len(line.split(",")) == width for line in lines), "a torn row"
    return len(lines) - 1


def _tmp_env(tmp_path):
    """An environment whose temporary folder is ours, to count what FMU folders are left behind."""
    tmp = tmp_path / "tmp"
    tmp.mkdir(exist_ok=True)
    return dict(os.environ, TMPDIR=str(tmp)), tmp


# -- outputs stay where they belong -------------------------------------------------------------------------
def test_two_runs_into_one_folder_second_refused_first_intact(fmus, tmp_path):
    out = tmp_path / "out"
    first = _start(["run", SYSTEM, "--out", out, "--stop-time", "20", "--quiet"])
    _wait_for(out / "results.csv", process=first)
    code, _, err = run_cli("run", SYSTEM, "--out", out, "--stop-time", "1", "--quiet")
    line = _one_line(err)
    assert code == 2 and "in use by another run (process %d" % first.pid in line
    assert first.wait(timeout=120) == 0
    assert _rows_whole(out / "results.csv") == 2001   # 20 s every 10 ms, and t = 0: untouched by the second
    code, _, err = run_cli("run", SYSTEM, "--out", out, "--stop-time", "1", "--quiet")
    assert code == 0, err     # the lock went with the first run


def test_names_from_files_are_identifiers(tmp_path):
    text = SYSTEM.read_text().replace("name: paper_1dof", "name: ../../../escaped").replace("../fmus", str(REPO / "fmus"))
    path = tmp_path / "s.yaml"
    path.write_text(text)
    code, _, err = run_cli("run", path)
    assert code == 2 and "system name '../../../escaped' is not a name" in _one_line(err)
    assert not (REPO.parent / "escaped").exists() and not (tmp_path.parent / "escaped").exists()


def test_paper_study_folders_are_unique(tmp_path):
    code, _, err = run_cli("paper", "--periods", "3.5", "3.5000001", "--out", tmp_path)
    assert code == 2 and "3.5 and 3.5000001 both print as 3.5" in _one_line(err)
    code, _, err = run_cli("paper", "--periods", "0", "--out", tmp_path)
    assert code == 2 and "0.0 is not a positive number" in _one_line(err)


def test_user_errors_cross_process_boundaries():
    """A worker's UserError reaches the parent whole (it used to make the pool's pickling fail)."""
    from orchestrator.errors import Interrupted, UserError
    e = pickle.loads(pickle.dumps(UserError("f.yaml", 3, "x.y", "bad")))
    assert e.text() == "f.yaml:3: x.y: bad"
    i = pickle.loads(pickle.dumps(Interrupted("stopped", signal.SIGTERM)))
    assert i.signum == signal.SIGTERM and str(i) == "stopped"


# -- interruptions and faults lose nothing ----------------------------------------------------------------
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_stops_at_a_step_boundary_and_resumes_byte_identical(fmus, tmp_path, sig, code):
    env, tmp = _tmp_env(tmp_path)
    out, whole = tmp_path / "out", tmp_path / "whole"
    p = _start(["run", SYSTEM, "--out", out, "--stop-time", "30", "--checkpoint-every", "1", "--quiet"], env=env)
    _wait_for(out / "checkpoint.json", process=p)
    time.sleep(random.Random(sig).uniform(0.1, 1.0))
    p.send_signal(sig)
    assert p.wait(timeout=60) == code
    err = p.stderr.read()
    assert "interrupted by %s at t = " % sig.name in _one_line(err) and "--resume" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["signal"] == sig.name
    assert summary["checkpoint"].endswith("checkpoint.json")
    assert (out / "results.csv").read_text().splitlines()[-1].startswith("# INCOMPLETE")
    _rows_whole(out / "results.csv")
    assert list(tmp.iterdir()) == []     # no unpacked FMU left
    code, _, err = run_cli("run", "--resume", out, "--quiet")
    assert code == 0, err
    code, _, err = run_cli("run", SYSTEM, "--out", whole, "--stop-time", "30", "--quiet")
    assert (out / "results.csv").read_bytes() == (whole / "results.csv").read_bytes()


@pytest.mark.validate  # (make validate: kills at random times; the signal tests stay in make test)
def test_sigkill_at_random_times_resumes_byte_identical(fmus, tmp_path):
    whole = tmp_path / "whole"
    assert run_cli("run", SYSTEM, "--out", whole, "--stop-time", "12", "--quiet")[0] == 0
    rng = random.Random(11)
    for trial in range(3):
        out = tmp_path / ("k%d" % trial)
        p = _start(["run", SYSTEM, "--out", out, "--stop-time", "12", "--checkpoint-every", "0.5", "--quiet"])
        _wait_for(out / "checkpoint.json", process=p)
        time.sleep(rng.uniform(0.0, 0.8))
        p.kill()
        p.wait()
        if (out / "summary.json").exists():     # it finished first
            continue
        code, _, err = run_cli("run", "--resume", out, "--quiet")
        assert code == 0, err
        assert (out / "results.csv").read_bytes() == (whole / "results.csv").read_bytes(), trial


@pytest.mark.validate  # (make validate: a run to its file-size limit)
def test_file_size_limit_keeps_whole_rows(fmus, tmp_path):
    """A file-size limit (or a full disk: the same write error) stops the run in one line, exit 1, the CSV
    cut to whole rows."""
    out = tmp_path / "out"
    env, tmp = _tmp_env(tmp_path)
    limit = 3 * 1024 * 1024

    def limited():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    p = _start(["run", SYSTEM, "--out", out, "--stop-time", "600", "--quiet"], env=env, preexec_fn=limited)
    _, err = p.communicate(timeout=300)
    assert p.returncode == 1
    line = _one_line(err)
    assert "cannot write" in line and "File too large" in line and "whole rows" in line
    rows = _rows_whole(out / "results.csv")
    assert 0 < rows and (out / "results.csv").stat().st_size <= limit
    assert json.loads((out / "summary.json").read_text())["complete"] is False
    assert list(tmp.iterdir()) == []


def test_an_output_folder_that_cannot_be_made(tmp_path):
    (tmp_path / "file").write_text("")
    code, _, err = run_cli("run", SYSTEM, "--out", tmp_path / "file" / "out")
    assert code == 2 and "cannot create the folder" in _one_line(err)


def test_sweep_parent_sigterm_ends_its_workers(fmus, tmp_path):
    psutil = pytest.importorskip("psutil")
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("system: %s\nparameters: {wave.H: [0.5, 1.0, 1.5, 2.0]}\nstop_time: 60.0\n" % SYSTEM)
    p = _start(["sweep", sweep, "--out", tmp_path / "out", "--workers", "2"])
    _wait_for(tmp_path / "out" / "cases.csv", process=p)
    deadline = time.time() + 60
    while time.time() < deadline and len(psutil.Process(p.pid).children(recursive=True)) < 2:
        time.sleep(0.1)
    children = psutil.Process(p.pid).children(recursive=True)
    assert children
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=60) == 143
    gone, alive = psutil.wait_procs(children, timeout=30)
    assert not alive, alive


# -- resume refuses what it cannot continue exactly ---------------------------------------------------------
@pytest.fixture(scope="module")
def interrupted(tmp_path_factory):
    """A run of paper_1dof stopped by SIGINT with a checkpoint: (folder, checkpoint document, CSV bytes)."""
    out = tmp_path_factory.mktemp("interrupted") / "out"
    system = out.parent / "system.yaml"
    system.write_text(SYSTEM.read_text().replace("../fmus", str(REPO / "fmus")))
    p = _start(["run", system, "--out", out, "--stop-time", "30", "--checkpoint-every", "0.5", "--quiet"])
    _wait_for(out / "checkpoint.json", lambda c: json.loads(c.read_text())["time"] >= 1.0, process=p)
    p.send_signal(signal.SIGINT)
    assert p.wait(timeout=60) == 130
    return out, (out / "checkpoint.json").read_text(), (out / "results.csv").read_bytes(), system


def _damaged(tmp_path, interrupted, checkpoint=None, csv=None):
    import shutil
    out = tmp_path / "d"
    shutil.copytree(interrupted[0], out)
    if checkpoint is not None:
        (out / "checkpoint.json").write_text(checkpoint)
    if csv is not None:
        (out / "results.csv").write_bytes(csv)
    return out


@pytest.mark.parametrize("field, value", [
    ("step", -5), ("step", 10 ** 9), ("step", "3"), ("time", 1e9), ("next_record", 0), ("cur", [0.0]),
    ("prev", ["x"]), ("csv_offset", 17), ("csv_offset", 10 ** 12), ("csv_offset", -1), ("csv_last_time", -1.0),
    ("wall_time_s", None), ("summary", []), ("iterations", {}), ("held", "x"), ("split_steps", -1),
    ("h_last", 1e9), ("system_digest", "0" * 64), ("fmu_digests", None), ("provenance", []),
])
def test_resume_refuses_a_damaged_field(tmp_path, interrupted, field, value):
    doc = json.loads(interrupted[1])
    doc[field] = value
    out = _damaged(tmp_path, interrupted, checkpoint=json.dumps(doc))
    code, _, err = run_cli("run", "--resume", out)
    line = _one_line(err)
    assert code == 2 and ("checkpoint.json" in line or "results.csv" in line), line


def test_resume_refuses_a_truncated_or_padded_csv(tmp_path, interrupted):
    doc = json.loads(interrupted[1])
    csv = interrupted[2]
    for damaged in (csv[:doc["csv_offset"] - 7], csv[:40], b"\0" * len(csv), b""):
        out = _damaged(tmp_path / str(len(damaged)), interrupted, csv=damaged)
        code, _, err = run_cli("run", "--resume", out)
        assert code == 2 and "start the run again without --resume" in _one_line(err), err


def test_resume_refuses_an_edited_system(tmp_path, interrupted):
    out = _damaged(tmp_path, interrupted)
    system = interrupted[3]
    original = system.read_text()
    try:
        system.write_text(original.replace("signals: [", "signals: [wave.E_w, "))
        code, _, err = run_cli("run", "--resume", out)
        assert code == 2 and "have changed since the checkpoint was written" in _one_line(err)
    finally:
        system.write_text(original)


# -- bounded input and one line, always ---------------------------------------------------------------------
def _system_text(**replace):
    text = SYSTEM.read_text().replace("../fmus", str(REPO / "fmus"))
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    return text


@pytest.mark.parametrize("name, text, message", [
    ("alias bomb", "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
        "%s: &%s [%s]\n" % (n, n, ", ".join(["*" + p] * 9)) for p, n in zip("abcdefgh", "bcdefghi")),
     "alias bomb"),
    ("unhashable key", "? [a, b]\n: 1\n", "a key must be a name or a number, not a list"),
    ("400 digits", _system_text(**{"stop_time: 60.0": "stop_time: " + "9" * 400}), "a number of 400 digits"),
    ("nan interval", _system_text(**{"interval: 0.01": "interval: .nan"}), "record.interval: nan is not a finite"),
    ("nesting", "a: " + "[" * 5000 + "]" * 5000 + "\n", "nested too deeply"),
    ("NUL", "name: x\0\n", "NUL character"),
    ("latin-1", "name: caf\xe9\n", "save the file as UTF-8"),
])
def test_bad_files_one_line(tmp_path, name, text, message):
    path = tmp_path / "s.yaml"
    path.write_bytes(text.encode("latin-1") if name == "latin-1" else text.encode())
    code, _, err = run_cli("validate", path)
    assert code == 2 and message in _one_line(err)


def test_numbers_as_users_write_them_and_utf16(fmus, tmp_path):
    text = _system_text(**{"step_size: 0.001": "step_size: 1e-3"}).replace(
        "start: {R_load: 1.317}", "start: {R_load: 1.317, z_max: 2e0}")
    path = tmp_path / "s.yaml"
    path.write_bytes(b"\xff\xfe" + text.encode("utf-16-le"))
    code, out, err = run_cli("validate", path)
    assert code == 0, err
    assert "steps of 0.001 s" in out


def test_special_files_and_large_files_refused(tmp_path):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    for path in (fifo, "/dev/zero", tmp_path):
        code, _, err = run_cli("validate", path)
        assert code == 2 and "not a regular file" in _one_line(err)
    big = tmp_path / "big.yaml"
    with open(big, "wb") as f:
        f.truncate(5 * 1024 * 1024)
    code, _, err = run_cli("validate", big)
    assert code == 2 and "more than the" in _one_line(err)


@pytest.mark.parametrize("option, value, message", [
    ("--stop-time", "inf", "inf is not a finite number"),
    ("--stop-time", "nan", "nan is not a finite number"),
    ("--set", "wave.H=abc", "expected a number"),
    ("--set", "buoy.z_max=1e-300", "outside the range Buoy1DoF.fmu declares for it"),
    ("--set", "buoy.max_substep=1e-300", "outside the range Buoy1DoF.fmu declares for it"),
])
def test_bad_options_one_line(fmus, tmp_path, option, value, message):
    code, _, err = run_cli("run", SYSTEM, option, value, "--out", tmp_path)
    assert code == 2 and message in _one_line(err)


def test_substeps_bounded_inside_the_fmu(fmus, tmp_path):
    """Past validate (max_substep at its minimum), a step that would need more than the bounded number of
    sub-steps is refused by the FMU (fmi2Discard, reason logged), not looped over."""
    path = tmp_path / "s.yaml"
    path.write_text(_system_text(**{"interval: 0.01": "interval: 2.0"}))
    t0 = time.time()
    code, out, err = run_cli("run", path, "--out", tmp_path / "out", "--stop-time", "4", "--step-size", "2",
                             "--set", "buoy.max_substep=1e-6")
    assert time.time() - t0 < 60
    # fmi2Discard with the FMU's reason logged as an error: a failed run at the last completed step (issue 16)
    assert code == 1 and "needs more than 1000000 sub-steps" in _one_line(err)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert not summary["complete"] and "needs more than 1000000 sub-steps" in summary["stopped_by"]["reason"]


def _fmu_without(tmp_path, member_prefix):
    src = REPO / "fmus" / "SineWave.fmu"
    dst = tmp_path / "SineWave.fmu"
    with zipfile.ZipFile(src) as zi, zipfile.ZipFile(dst, "w") as zo:
        for info in zi.infolist():
            if not info.filename.startswith(member_prefix):
                zo.writestr(info, zi.read(info))
    return dst


@pytest.mark.parametrize("make, message", [
    (lambda d: _fmu_without(d, "resources/"), "has no resources/slavemodule.txt"),
    (lambda d: _fmu_without(d, "resources/sine_wave.py"), "its slave resources/sine_wave.py is missing"),
    (lambda d: _fmu_without(d, "modelDescription.xml"), "it has no modelDescription.xml"),
    (lambda d: (d / "SineWave.fmu").write_bytes(b"PK\x03\x04 not really") and d / "SineWave.fmu", "not a zip archive"),
])
def test_fmus_that_would_crash_are_refused_by_validate(fmus, tmp_path, make, message):
    fmu = make(tmp_path)
    path = tmp_path / "s.yaml"
    path.write_text(_system_text().replace(str(REPO / "fmus" / "SineWave.fmu"), str(fmu)))
    code, _, err = run_cli("validate", path)
    assert code == 2 and message in _one_line(err)


def test_archive_member_bombs_are_refused_before_reading(fmus, tmp_path):
    """An SSP whose FMU member declares 3 GiB (a compressible bomb) is refused from the zip's directory, in
    well under a second and without the memory."""
    ssp = tmp_path / "s.ssp"
    assert run_cli("export", SYSTEM, "--format", "ssp", "--out", ssp)[0] == 0
    bomb = tmp_path / "bomb.ssp"
    with zipfile.ZipFile(ssp) as zi, zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as zo:
        for info in zi.infolist():
            if info.filename.endswith("SineWave.fmu"):
                with zo.open(info.filename, "w", force_zip64=True) as f:
                    block = b"\0" * (1 << 20)
                    for _ in range(1100):
                        f.write(block)
            else:
                zo.writestr(info, zi.read(info))
    t0 = time.time()
    code, _, err = run_cli("import", bomb, "--out", tmp_path / "imported.yaml")
    assert code == 2 and "more than the" in _one_line(err)
    assert time.time() - t0 < 30


@pytest.mark.parametrize("member", ["../../evil.txt", "/abs/evil.txt"])
def test_archive_member_names_outside_are_refused(fmus, tmp_path, member):
    ssp = tmp_path / "s.ssp"
    assert run_cli("export", SYSTEM, "--format", "ssp", "--out", ssp)[0] == 0
    with zipfile.ZipFile(ssp, "a") as z:
        z.writestr(member, "x")
    code, _, err = run_cli("import", ssp, "--out", tmp_path / "imported.yaml")
    assert code == 2 and "points outside the archive" in _one_line(err)
    assert not (tmp_path.parent / "evil.txt").exists()


def test_pipes_named_as_data_files_are_refused(tmp_path):
    """A FIFO given as a sweep's cases file, a site's sea states or a checkpoint would block for ever."""
    fifo = tmp_path / "cases.csv"
    os.mkfifo(fifo)
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("system: %s\ncases: cases.csv\n" % SYSTEM)
    code, _, err = run_cli("sweep", sweep, "--out", tmp_path / "out")
    assert code == 2 and "not a regular file" in _one_line(err)
    matrix = tmp_path / "power_matrix.csv"
    matrix.write_text("Hm0_m,Te_s,mean_power_W\n1.0,8.0,100.0\n")
    code, _, err = run_cli("aep", "--power-matrix", matrix, "--sea-states", fifo, "--out", tmp_path / "aep")
    assert code == 2 and "not a regular file" in _one_line(err)
    (tmp_path / "run").mkdir()
    os.mkfifo(tmp_path / "run" / "checkpoint.json")
    code, _, err = run_cli("run", "--resume", tmp_path / "run")
    assert code == 2 and "no checkpoint here" in _one_line(err)   # not a regular file: not taken for one


def test_a_checkpoint_that_is_not_text(tmp_path):
    (tmp_path / "checkpoint.json").write_bytes(b"\xff\xfe\x00garbage")
    code, _, err = run_cli("run", "--resume", tmp_path)
    assert code == 2 and "not valid JSON" in _one_line(err)


def _exported_ssp(tmp_path, edit_ssd=None, replace_member=None):
    """paper_1dof exported as SSP, with its SSD edited (a function of the text) or a member replaced."""
    ssp = tmp_path / "x.ssp"
    assert run_cli("export", SYSTEM, "--format", "ssp", "--out", ssp)[0] == 0
    out = tmp_path / "edited.ssp"
    with zipfile.ZipFile(ssp) as zi, zipfile.ZipFile(out, "w") as zo:
        for info in zi.infolist():
            data = zi.read(info)
            if info.filename == "SystemStructure.ssd" and edit_ssd:
                data = edit_ssd(data.decode()).encode()
            if replace_member and info.filename.endswith(replace_member[0]):
                data = replace_member[1]
            zo.writestr(info, data)
    return out


def test_an_ssp_system_name_cannot_name_a_path(fmus, tmp_path):
    import re
    ssp = _exported_ssp(tmp_path, lambda t: re.sub(r'<ssd:System name="[^"]*"', '<ssd:System name="../../../escaped"', t))
    code, out, err = run_cli("import", ssp, "--out", tmp_path / "imported.yaml")
    assert code == 0, err
    assert "name: escaped" in (tmp_path / "imported.yaml").read_text()
    code, _, err = run_cli("run", tmp_path / "imported.yaml", "--stop-time", "0.1", "--quiet", "--out", tmp_path / "o")
    assert code == 0, err
    assert not (tmp_path.parent.parent / "escaped").exists()


@pytest.mark.parametrize("edit, replace, message", [
    (lambda t: t.replace('ssv:Real value="1.75"', 'ssv:Real value="abc"'), None, "value 'abc' is not a number"),
    (lambda t: t.replace('ssv:Real value="1.75"', 'ssv:Real value="1e999"'), None, "1e999"),
    (None, ("SineWave.fmu", b"not a zip"), "it is not an FMU that can be read"),
])
def test_ssp_values_and_members_that_are_not_what_they_say(fmus, tmp_path, edit, replace, message):
    ssp = _exported_ssp(tmp_path, edit, replace)
    code, _, err = run_cli("import", ssp, "--out", tmp_path / "imported.yaml")
    assert code == 2 and message in _one_line(err)


def test_osp_numbers_that_are_not_numbers(fmus, tmp_path):
    osp = tmp_path / "osp"
    assert run_cli("export", SYSTEM, "--format", "osp", "--out", osp)[0] == 0
    xml = osp / "OspSystemStructure.xml"
    text = xml.read_text()
    assert 'value="1.75"' in text
    xml.write_text(text.replace('value="1.75"', 'value="1,75"', 1))
    code, _, err = run_cli("import", osp, "--out", tmp_path / "imported.yaml")
    assert code == 2 and "1,75" in _one_line(err)
