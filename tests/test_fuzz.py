"""Fuzzing (Hypothesis, fixed seed, bounded budget) of what users and attackers hand the orchestrator:
system files, chain files, SSP archives, OSP configurations and checkpoints.

Properties, for every input: the exit code is 0, 1 (a run that failed) or 2 (bad input, one line); never a
traceback; no call takes more than 60 s; nothing is written outside the output folder; every CSV written
has whole rows only. The CLI runs in this process (argparse and all), so an uncaught exception fails the
test with its traceback. Budgets (examples per test) are set to keep the whole file near a minute.
"""
import contextlib
import io
import json
import math
import os
import shutil
import signal
import zipfile
from pathlib import Path

import pytest
import yaml
from conftest import REPO
from hypothesis import HealthCheck, event, given, seed, settings
from hypothesis import strategies as st

SYSTEM = REPO / "systems" / "paper_1dof.yaml"
CHAIN = REPO / "blocks" / "chains" / "buoy1dof.yaml"
FUZZ = settings(derandomize=True, deadline=None, database=None, print_blob=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                       HealthCheck.data_too_large])
pytestmark = pytest.mark.fuzz


def examples(count):
    """A test's examples: all of them in `make validate` (WEC_FMU_FUZZ_EXAMPLES=all), a quarter in `make test`."""
    return count if os.environ.get("WEC_FMU_FUZZ_EXAMPLES") == "all" else max(count // 4, 25)


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang("a call took more than 60 s")


def cli(*args):
    """orchestrator ARGS in this process: (exit code, stdout, stderr). Exceptions other than the CLI's own
    exit propagate (a traceback is a failure); a call over 60 s raises Hang."""
    from orchestrator.cli import main
    out, err = io.StringIO(), io.StringIO()
    old_term = signal.getsignal(signal.SIGTERM)
    old_alarm = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(60)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as exc:     # argparse's own errors
                code = exc.code
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old_alarm)
        signal.signal(signal.SIGTERM, old_term)
    return code, out.getvalue(), err.getvalue()


def _snapshot(root):
    return {p: p.stat().st_mtime_ns for p in Path(root).rglob("*") if p.is_file()}


def _check(code, err, root, out_dir, rows=True):
    """The properties: exit code, one line for bad input, whole rows in every CSV (rows=False: a refused
    resume leaves the user's damaged CSV as it was)."""
    assert code in (0, 1, 2), (code, err)
    assert "Traceback" not in err
    event("exit code %s" % code)
    if code == 2:
        lines = [line for line in err.splitlines() if line.strip() and not line.startswith("warning:")]
        assert len(lines) == 1, err
    for path in Path(root).rglob("*") if rows else ():
        if path.is_file() and path.suffix == ".csv":
            text = path.read_text(errors="replace")
            rows = [r for r in text.splitlines() if not r.startswith("#")]
            if rows:
                assert text.endswith("\n") and len({len(r.split(",")) for r in rows}) == 1, path


def _outside(before, root, out_dir):
    """Files created or changed under root outside out_dir."""
    after = _snapshot(root)
    return [p for p, m in after.items() if before.get(p) != m and Path(out_dir) not in p.parents]


# -- values that break parsers ------------------------------------------------------------------------------
NASTY_TEXT = st.sampled_from(["", " ", "..", "../../x", "/etc/passwd", "a" * 300, "1e-3", "1e4", ".nan", ".inf",
                              "-.inf", "0x1f", "1_000", "~", "null", "yes", "no", "'q'", "\x00", "\ufeff",
                              "__import__('os').system('touch pwned')", "9**9**9", "sin(", "q+", "lambda: 0",
                              "*alias", "&anchor x", "!!python/object:os.system", "{a: 1}", "[1, 2"])
SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 30, 10 ** 30), st.integers(-3, 3),
                    st.floats(allow_nan=True, allow_infinity=True), st.floats(-1e3, 1e3), NASTY_TEXT,
                    st.text(max_size=12))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                        st.dictionaries(st.text(max_size=6), inner, max_size=3)),
                      max_leaves=6)


@st.composite
def mutated(draw, doc, mutations=3):
    """A copy of the YAML document (plain dicts and lists) with a few random edits: a value replaced, a key
    removed, a key added, a list item dropped."""
    doc = json.loads(json.dumps(doc))
    for _ in range(draw(st.integers(1, mutations))):
        paths = []

        def walk(node, path, paths):
            paths.append(path)
            if isinstance(node, dict):
                for k, v in node.items():
                    walk(v, path + [k], paths)
            elif isinstance(node, list):
                for i, v in enumerate(node):
                    walk(v, path + [i], paths)
        walk(doc, [], paths)
        path = draw(st.sampled_from(paths))
        parent = doc
        for key in path[:-1]:
            parent = parent[key]
        action = draw(st.sampled_from(["replace", "remove", "add"]))
        if not path:
            if action == "add" and isinstance(doc, dict):
                doc[draw(st.text(max_size=8))] = draw(VALUES)
            continue
        key = path[-1]
        if action == "replace":
            parent[key] = draw(VALUES)
        elif action == "remove":
            del parent[key]
        elif isinstance(parent[key], dict):
            parent[key][draw(st.text(max_size=8))] = draw(VALUES)
        elif isinstance(parent[key], list):
            parent[key].append(draw(VALUES))
    return doc


def _dump(doc):
    try:
        return yaml.safe_dump(doc, allow_unicode=True)
    except (yaml.YAMLError, ValueError):
        return json.dumps(doc, default=str)


@st.composite
def raw_edit(draw, text):
    """The text with a few characters inserted, deleted or replaced (YAML syntax, encodings)."""
    data = bytearray(text.encode())
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(data)))
        what = draw(st.sampled_from(["insert", "delete", "replace"]))
        piece = draw(st.sampled_from([b":", b"-", b"[", b"{", b"&a", b"*a", b"\t", b"\n", b"'", b'"', b"\xff", b"\x00",
                                      b"#", b"!!python/name:os.system", b"? ", b"<<: *a"]))
        if what == "insert":
            data[i:i] = piece
        elif what == "delete":
            del data[i:i + draw(st.integers(1, 20))]
        else:
            data[i:i + len(piece)] = piece
    return bytes(data)


# -- system files -------------------------------------------------------------------------------------------
BASE_SYSTEM = yaml.safe_load(SYSTEM.read_text().replace("../fmus", str(REPO / "fmus")))


@seed(20261214)
@settings(FUZZ, max_examples=examples(1000))
@given(st.one_of(mutated(BASE_SYSTEM).map(_dump).map(str.encode), raw_edit(yaml.safe_dump(BASE_SYSTEM))))
def test_fuzz_system_files_validate(fmus, tmp_path_factory, data):
    root = tmp_path_factory.mktemp("fuzz_system")
    path = root / "system.yaml"
    path.write_bytes(data)
    before = _snapshot(root)
    code, _, err = cli("validate", path)
    _check(code, err, root, root / "out")
    assert _outside(before, root, root / "out") == []


@seed(20261215)
@settings(FUZZ, max_examples=examples(200))
@given(mutated(dict(BASE_SYSTEM, experiment=dict(BASE_SYSTEM["experiment"], stop_time=0.2)), mutations=2))
def test_fuzz_system_files_run(fmus, tmp_path_factory, doc):
    """Mutants that pass validation run (0.2 s); a failing run is exit 1 with whole rows."""
    root = tmp_path_factory.mktemp("fuzz_run")
    path = root / "system.yaml"
    path.write_text(_dump(doc))
    before = _snapshot(root)
    code, _, err = cli("run", path, "--out", root / "out", "--quiet", "--stop-time", "0.2")
    _check(code, err, root, root / "out")
    assert _outside(before, root, root / "out") == []
    assert not list(root.glob("pwned")) and not (REPO / "pwned").exists()


# -- chain files --------------------------------------------------------------------------------------------
BASE_CHAIN = yaml.safe_load(CHAIN.read_text())
FORMULA = st.lists(st.sampled_from(["q", "m", "k", "z_max", "2", "0.5", "1e3", "+", "-", "*", "/", "**", "(", ")",
                                    "sin", "sqrt", "pi", "deg", "__import__", ".", "'os'", "[0]", "lambda",
                                    "9**9**9", "x", ",", " "]), min_size=1, max_size=12).map("".join)


@st.composite
def chain_mutant(draw):
    doc = draw(mutated(BASE_CHAIN, mutations=2))
    if draw(st.booleans()):   # a formula where the chain takes one
        spots = [("parameters", "m", "start"), ("joints",)]
        where = draw(st.sampled_from(spots))
        formula = draw(FORMULA)
        if where[0] == "parameters" and isinstance(doc.get("parameters"), dict) \
                and isinstance(doc["parameters"].get("m"), dict):
            doc["parameters"]["m"]["start"] = formula
        elif isinstance(doc.get("joints"), list) and doc["joints"] and isinstance(doc["joints"][0], dict):
            key = draw(st.sampled_from(sorted(doc["joints"][0]) or ["theta"]))
            doc["joints"][0][key] = formula
    return doc


@seed(20261216)
@settings(FUZZ, max_examples=examples(500))
@given(chain_mutant())
def test_fuzz_chain_files(tmp_path_factory, doc):
    root = tmp_path_factory.mktemp("fuzz_chain")
    path = root / "buoy1dof.yaml"
    path.write_text(_dump(doc))
    before = _snapshot(root)
    cwd = os.getcwd()
    os.chdir(root)
    try:
        code, _, err = cli("derive", path)
    finally:
        os.chdir(cwd)
    _check(code, err, root, root / "build")
    assert not (root / "pwned").exists() and not (REPO / "pwned").exists()
    assert [p for p in _outside(before, root, root / "build")] == []


# -- SSP archives -------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def exported_ssp(tmp_path_factory, fmus):
    path = tmp_path_factory.mktemp("ssp") / "paper_1dof.ssp"
    code, _, err = cli("export", SYSTEM, "--format", "ssp", "--out", path)
    assert code == 0, err
    with zipfile.ZipFile(path) as z:
        return {info.filename: z.read(info) for info in z.infolist()}


def _xml_edit(draw, text, kind):
    """XML text with one attribute value replaced by a nasty one (escaped: the XML stays well formed), or a
    run of up to 200 characters deleted."""
    import re
    if kind == "attribute":
        m = draw(st.sampled_from(list(re.finditer(r'(\w+)="([^"]*)"', text))))
        value = draw(NASTY_TEXT | st.text(alphabet="abc.0123456789-e/", max_size=10))
        value = value.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")
        return text[:m.start(2)] + value + text[m.end(2):]
    i = draw(st.integers(0, len(text)))
    return text[:i] + text[i + draw(st.integers(1, 200)):]


@st.composite
def ssp_mutant(draw, members):
    members = dict(members)
    ssd = members["SystemStructure.ssd"].decode()
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["attribute", "delete", "member", "xml"]))
        if kind in ("attribute", "delete"):
            ssd = _xml_edit(draw, ssd, kind)
        elif kind == "member":
            name = draw(st.sampled_from(["../../evil.txt", "/abs.txt", "resources/x.ssv", "resources/SineWave.fmu",
                                         "resources/%s" % ("a" * 50)]))
            members[name] = draw(st.sampled_from([b"", b"not a zip", b"<x/>", members["SystemStructure.ssd"]]))
        else:
            ssd = ssd.replace("<ssd:Connections>", draw(st.sampled_from([
                "<ssd:Connections>", "<!DOCTYPE x [<!ENTITY e SYSTEM 'file:///etc/passwd'>]><ssd:Connections>",
                "<ssd:Connections><ssd:Connection/>"])), 1)
    members["SystemStructure.ssd"] = ssd.encode()
    return members


@seed(20261217)
@settings(FUZZ, max_examples=examples(400))
@given(st.data())
def test_fuzz_ssp_archives(exported_ssp, tmp_path_factory, data):
    members = data.draw(ssp_mutant(exported_ssp))
    root = tmp_path_factory.mktemp("fuzz_ssp")
    archive = root / "in" / "system.ssp"
    archive.parent.mkdir()
    with zipfile.ZipFile(archive, "w") as z:
        for name, blob in members.items():
            z.writestr(name, blob)
    before = _snapshot(root)
    code, _, err = cli("import", archive, "--out", root / "out" / "system.yaml")
    _check(code, err, root, root / "out")
    assert _outside(before, root, root / "out") == []
    assert not (root.parent / "evil.txt").exists() and not Path("/abs.txt").exists()
    if code == 0:
        code, _, err = cli("validate", root / "out" / "system.yaml")
        _check(code, err, root, root / "out")


# -- checkpoints --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory, fmus):
    """A run stopped part-way with a checkpoint (the recorded signal became NaN at 1.2 s is not available in the
    shipped FMUs, so: a run interrupted by a SIGINT to this process at its first checkpoint)."""
    root = tmp_path_factory.mktemp("checkpointed")
    system = root / "system.yaml"
    system.write_text(SYSTEM.read_text().replace("../fmus", str(REPO / "fmus")))
    out = root / "out"
    from orchestrator.cosim import checkpoint as cp
    original = cp.write

    def write_then_interrupt(out_dir, data, states):
        original(out_dir, data, states)
        if data["time"] >= 0.5:
            os.kill(os.getpid(), signal.SIGINT)
    cp.write = write_then_interrupt
    try:
        code, _, err = cli("run", system, "--out", out, "--stop-time", "1.5", "--checkpoint-every", "0.25", "--quiet")
    finally:
        cp.write = original
    assert code == 130, err
    return out, json.loads((out / "checkpoint.json").read_text()), (out / "results.csv").read_bytes()


@st.composite
def checkpoint_mutant(draw, doc):
    doc = json.loads(json.dumps(doc))
    keys = sorted(doc)
    for _ in range(draw(st.integers(1, 2))):
        key = draw(st.sampled_from(keys))
        action = draw(st.sampled_from(["replace", "remove", "nudge"]))
        if action == "remove":
            doc.pop(key, None)
        elif action == "nudge" and isinstance(doc.get(key), (int, float)) and not isinstance(doc.get(key), bool):
            doc[key] = doc[key] + draw(st.sampled_from([-1, 1, 0.5, 1e-12, 10 ** 6]))
        elif action == "nudge" and isinstance(doc.get(key), list) and doc[key]:
            doc[key] = doc[key][:-1]
        else:
            doc[key] = draw(VALUES.filter(lambda v: not (isinstance(v, float) and v != v)))
    return doc


@seed(20261218)
@settings(FUZZ, max_examples=examples(200))
@given(st.data())
def test_fuzz_checkpoints(checkpointed, tmp_path_factory, data):
    out0, doc, csv = checkpointed
    root = tmp_path_factory.mktemp("fuzz_checkpoint")
    out = root / "out"
    shutil.copytree(out0, out)
    if data.draw(st.booleans()):
        (out / "checkpoint.json").write_text(json.dumps(data.draw(checkpoint_mutant(doc)), default=str))
    else:
        cut = data.draw(st.integers(0, len(csv) + 10))
        tail = data.draw(st.sampled_from([b"", b"\0" * 64, b"1.0,2.0\n", b"garbage"]))
        (out / "results.csv").write_bytes(csv[:cut] + tail)
    code, _, err = cli("run", "--resume", out, "--quiet")
    _check(code, err, root, out, rows=code != 2)
    if code == 0:   # resumed: the CSV continues the original's rows exactly
        assert (out / "results.csv").read_bytes()[:doc["csv_offset"]] == csv[:doc["csv_offset"]]


# -- OSP configurations -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def exported_osp(tmp_path_factory, fmus):
    folder = tmp_path_factory.mktemp("osp") / "paper_1dof"
    code, _, err = cli("export", SYSTEM, "--format", "osp", "--out", folder)
    assert code == 0, err
    return folder


@st.composite
def osp_mutant(draw, text):
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["attribute", "delete", "xml"]))
        if kind in ("attribute", "delete"):
            text = _xml_edit(draw, text, kind)
        else:
            text = text.replace("<Connections>", draw(st.sampled_from([
                "<Connections><SignalConnection/>", "<Connections><VariableConnection/>",
                "<Connections><VariableConnection><Variable/></VariableConnection>"])), 1)
    return text


@seed(20261219)
@settings(FUZZ, max_examples=examples(300))
@given(st.data())
def test_fuzz_osp_configurations(exported_osp, tmp_path_factory, data):
    root = tmp_path_factory.mktemp("fuzz_osp")
    folder = root / "in"
    shutil.copytree(exported_osp, folder)
    xml = folder / "OspSystemStructure.xml"
    xml.write_text(data.draw(osp_mutant(xml.read_text())))
    before = _snapshot(root)
    code, _, err = cli("import", folder, "--out", root / "out" / "system.yaml")
    _check(code, err, root, root / "out")
    assert _outside(before, root, root / "out") == []


# -- body files, sweep files, power-matrix ranges, sea-state files (issue 16) ----------------------------------
def _library_call(function, *args):
    """function(*args) under the 60 s alarm: (result, UserError message or None); any other exception fails."""
    from orchestrator.errors import UserError
    old_alarm = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(60)
    try:
        return function(*args), None
    except UserError as exc:
        text = exc.text()
        assert "\n" not in text, text
        event("refused")
        return None, text
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old_alarm)


BASE_BODY = yaml.safe_load((REPO / "blocks" / "bodies" / "paper_cylinder.yaml").read_text())


@seed(20261220)
@settings(FUZZ, max_examples=examples(400))
@given(st.one_of(mutated(BASE_BODY).map(_dump).map(str.encode), raw_edit(yaml.safe_dump(BASE_BODY))))
def test_fuzz_body_files(tmp_path_factory, data):
    """A body file is checked whole before any BEM solve: a BodySpec whose numbers lie in their ranges, or one
    line naming the place."""
    from orchestrator.hydro.body import MAX_FREQUENCIES, MAX_PANELS, load_body
    root = tmp_path_factory.mktemp("fuzz_body")
    path = root / "body.yaml"
    path.write_bytes(data)
    spec, _ = _library_call(load_body, path)
    if spec is not None:
        assert len(spec.omegas) <= MAX_FREQUENCIES and spec.mass > 0 and 0 < spec.rho < 1e4
        assert spec.geometry["type"] == "mesh" or math.prod(spec.resolution) <= 4 * MAX_PANELS


BASE_SWEEP = {"system": str(SYSTEM), "parameters": {"wave.H": [0.5, 1.0], "wave.T": [2.5, 3.5]}, "stop_time": 1.0}


@seed(20261221)
@settings(FUZZ, max_examples=examples(200))
@given(mutated(BASE_SWEEP).map(_dump))
def test_fuzz_sweep_files(fmus, tmp_path_factory, text):
    from orchestrator.studies.sweep import load_sweep
    root = tmp_path_factory.mktemp("fuzz_sweep")
    path = root / "sweep.yaml"
    path.write_text(text)
    sweep, _ = _library_call(load_sweep, path)
    if sweep is not None:
        assert sweep.rows and all(len(values) == len(sweep.columns) for _, values in sweep.rows)


RANGE_PART = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.sampled_from(
    ["1", "0", "-1", "1e-320", "1e308", "5e-324", "1_0", "\u0661", "", " ", "nan", "inf", "0x10", "1e", "2.5"]))


@seed(20261222)
@settings(FUZZ, max_examples=examples(500))
@given(st.lists(RANGE_PART, min_size=1, max_size=4).map(":".join), st.sampled_from(["--hm0", "--te"]))
def test_fuzz_power_matrix_ranges(text, option):
    """START:STOP:STEP of the command line: bins inside a sea state's range, at most 200 a side, or one line."""
    from orchestrator.studies.power_matrix import BIN_RANGES, MAX_BINS, parse_range
    result, _ = _library_call(parse_range, text, option)
    if result is not None:
        centres, width = result
        lo, hi, _ = BIN_RANGES[option.lstrip("-")]
        assert 1 <= len(centres) <= MAX_BINS and all(lo <= c <= hi for c in centres) and width > 0


SEA_STATES = "time_index,significant_wave_height_0,peak_period_0\n" + "".join(
    "1995-01-01 %02d:00:00,%g,%g\n" % (h, 1.0 + 0.1 * h, 8.0 + 0.2 * h) for h in range(12))


@seed(20261223)
@settings(FUZZ, max_examples=examples(200))
@given(raw_edit(SEA_STATES))
def test_fuzz_sea_state_files(tmp_path_factory, data):
    """A sea-state record (CSV) damaged anywhere: read to finite Hm0 and periods with their times, or one line."""
    import numpy as np

    from orchestrator.studies.aep import read_sea_states
    root = tmp_path_factory.mktemp("fuzz_sea")
    path = root / "sea.csv"
    path.write_bytes(data)
    result, _ = _library_call(read_sea_states, path)
    if result is not None:
        times, hm0, period, _, _ = result
        assert len(times) == len(hm0) == len(period) > 0
        assert np.isfinite(hm0).all() and np.isfinite(period).all()


def test_an_osp_initial_value_without_its_variable_is_one_line(exported_osp, tmp_path):
    """Found by the OSP fuzz: an <InitialValue> without its variable attribute raised TypeError; now one line."""
    import shutil
    folder = tmp_path / "in"
    shutil.copytree(exported_osp, folder)
    xml = folder / "OspSystemStructure.xml"
    text = xml.read_text()
    assert 'InitialValue variable="' in text
    xml.write_text(text.replace('InitialValue variable="', 'InitialValue other="', 1))
    code, _, err = cli("import", xml, "--out", tmp_path / "out.yaml")
    assert code == 2 and "has no variable attribute" in err and "Traceback" not in err, err
