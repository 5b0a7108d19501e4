"""The MoorDyn block (Rm3MoorDyn.fmu, WEC-Sim's RM3 lines file): driven by a prescribed motion it equals MoorDyn
called directly from Python with the same motion (the body frame's pose from scipy's rotations), its load at rest
and its surge stiffness; its FMU state; bad mooring files; and the FMU in a fresh Python with only fmpy and
moordyn."""
import subprocess
import venv

import numpy as np
import pytest
import yaml
from conftest import REPO, run_cli
from fmu_driver import Driver
from scipy.spatial.transform import Rotation

MOORING = REPO / "blocks" / "moorings" / "rm3.yaml"
LINES = REPO / "blocks" / "moorings" / "rm3_lines.txt"
FRAME = np.array([0.0, 0.0, -21.29])   # m: the spar's frame (its centre of gravity) below the point, the origin
LOADS = ["F_surge", "F_sway", "F_heave", "M_roll", "M_pitch", "M_yaw"]
DOFS = ["surge", "sway", "heave", "roll", "pitch", "yaw"]
H = 0.1


def _motion(t):
    """The origin's prescribed displacement and rates at t [s]: surge, heave and pitch oscillating."""
    x = np.array([0.8 * np.sin(0.3 * t), 0.0, -0.21 + 0.4 * np.sin(0.8 * t + 1.0), 0.0, 0.03 * np.sin(0.5 * t), 0.0])
    v = np.array([0.24 * np.cos(0.3 * t), 0.0, 0.32 * np.cos(0.8 * t + 1.0), 0.0, 0.015 * np.cos(0.5 * t), 0.0])
    return x, v


def _frame(x, v):
    """The body frame's pose and velocity, and its offset from the origin (scipy's rotation, numpy's cross)."""
    r = Rotation.from_euler("ZYX", [x[5], x[4], x[3]]).apply(FRAME)
    return np.r_[x[:3] + r, x[3:]], np.r_[v[:3] + np.cross(v[3:], r), v[3:]], r


def _direct(steps, tmp_path):
    """MoorDyn from Python on a copy of the lines file: the load at the origin after each step."""
    import moordyn
    from orchestrator.blocks.wecphys.moordyn_lines import quiet_copy
    system = moordyn.Create(quiet_copy(str(LINES), str(tmp_path)))
    x, v = _motion(0.0)
    pose, rate, r = _frame(x, v)
    moordyn.Init(system, list(pose), list(rate))
    loads = []
    for n in range(steps):
        x, v = _motion(n * H)
        pose, rate, _ = _frame(x, v)
        load = np.array(moordyn.Step(system, list(pose), list(rate), n * H, H))
        r = _frame(x + H * v, v)[2]
        loads.append(np.r_[load[:3], load[3:] + np.cross(r, load[:3])])
    moordyn.Close(system)
    return np.array(loads)


def _inputs(x, v):
    return {**dict(zip(DOFS, x)), **{dof + "_rate": r for dof, r in zip(DOFS, v)}}


def _driven(fmus, steps):
    d = Driver(fmus / "Rm3MoorDyn.fmu", _inputs(*_motion(0.0)))   # set in initialization: MoorDyn's start
    loads = []
    try:
        for n in range(steps):
            x, v = _motion(n * H)
            d.set(_inputs(x, v))
            d.step(n * H, H)
            loads.append(d.get(LOADS))
    finally:
        d.close()
    return np.array(loads)


def test_the_moordyn_block_equals_moordyn_called_directly(fmus, tmp_path):
    """200 steps of 0.1 s (40 000 MoorDyn steps of its 0.5 ms): the load at the origin within 1e-10 of the largest."""
    ours, theirs = _driven(fmus, 200), _direct(200, tmp_path)
    assert np.max(np.abs(ours - theirs)) <= 1e-10 * np.max(np.abs(theirs))
    assert np.ptp(ours[:, 0]) > 1e3   # the surge motion moves the lines' force


@pytest.mark.validate  # (make validate: MoorDyn settling its lines)
def test_the_load_at_rest_and_the_surge_stiffness(fmus):
    """The spar at rest: the lines pull it down (their weight less the buoys') with no surge force; displaced 1 m in
    surge they pull it back: a surge stiffness between 1e3 and 1e5 N/m (the catenaries' geometric stiffness; 2.4e4
    N/m with the lines settled 300 s, `make validate`), from the block's load 100 s on either side."""
    settled = {}
    for offset in (-1.0, 0.0, 1.0):
        d = Driver(fmus / "Rm3MoorDyn.fmu", {})
        try:
            for n in range(1000):
                d.set({"surge": offset})
                d.step(n * H, H)
            settled[offset] = np.array(d.get(LOADS))
        finally:
            d.close()
    rest = settled[0.0]
    assert rest[2] < -1e4 and abs(rest[0]) < 1e-3 * abs(rest[2])
    stiffness = -(settled[1.0][0] - settled[-1.0][0]) / 2.0
    assert 1e3 < stiffness < 1e5, stiffness


def _surge_steps(d, first, last):
    """Steps first..last-1 with the point 0.5 m in surge: the loads after each."""
    loads = []
    for n in range(first, last):
        d.set({"surge": 0.5})
        d.step(n * H, H)
        loads.append(d.get(LOADS))
    return loads


def test_the_moordyn_state_continues_bit_for_bit(fmus):
    """Get the FMU state after 50 steps, run 50 more, set it back and run them again: the same loads; a serialized
    state does the same in a new instance."""
    d = Driver(fmus / "Rm3MoorDyn.fmu", {})
    try:
        for n in range(50):
            d.step(n * H, H)
        state = d.fmu.getFMUstate()
        blob = d.fmu.serializeFMUstate(state)
        first = _surge_steps(d, 50, 100)
        d.fmu.setFMUstate(state)
        again = _surge_steps(d, 50, 100)
    finally:
        d.close()
    assert first == again
    other = Driver(fmus / "Rm3MoorDyn.fmu", {})
    try:
        other.fmu.setFMUstate(other.fmu.deSerializeFMUstate(blob))
        restored = _surge_steps(other, 50, 100)
    finally:
        other.close()
    assert restored == first


def _mooring_file(tmp_path, lines_text, bodies=None):
    (tmp_path / "lines.txt").write_text(lines_text)
    doc = yaml.safe_load(MOORING.read_text())
    doc["moordyn"] = "lines.txt"
    if bodies is not None:
        doc["bodies"] = bodies
    path = tmp_path / "mooring.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize("case, message", [
    ("no body 2", "point 1 is attached to Body2, and the file has no body 2 (its bodies: 1)"),
    ("no lines", "no mooring line in the file"),
    ("a line to nowhere", "line 1 ends at point 12, which the file does not have"),
    ("an uncoupled body", "body 2 is not a coupled body of lines.txt (coupled: 1)"),
])
def test_bad_mooring_files_get_one_line(tmp_path, case, message):
    text = LINES.read_text()
    bodies = None
    if case == "no body 2":
        text = text.replace("1         Body1     -3.0", "1         Body2     -3.0")
    elif case == "no lines":
        head, _, rest = text.partition("---------------------- LINES")
        text = head + "---------------------- LINES" + rest.split("\n", 3)[0] + "\n(#) (-)\n(#) (-)\n" + \
            "---------------------------- SOLVER" + rest.partition("---------------------------- SOLVER")[2]
    elif case == "a line to nowhere":
        text = text.replace("1        Chain     2         7 ", "1        Chain     12        7 ")
    else:
        bodies = [{"id": 2, "point": [0, 0, 0], "frame": [0, 0, -21.29]}]
    code, out, err = run_cli("build", _mooring_file(tmp_path, text, bodies), "--out", tmp_path / "out")
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    assert code == 2 and len(errors) == 1 and message in errors[0], err


@pytest.mark.validate  # (make validate: a venv of its own)
def test_the_moordyn_fmu_in_a_python_with_only_fmpy_and_moordyn(fmus, tmp_path):
    """What the FMU needs on the host: a CPython with the `moordyn` package (its wheel carries MoorDyn's library);
    fmpy runs it there for 10 s."""
    venv.create(tmp_path / "env", with_pip=True)
    python = tmp_path / "env" / "bin" / "python"
    p = subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "fmpy",
                        "moordyn>=2.7,<2.8"], capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        pytest.skip("cannot install fmpy and moordyn into a fresh venv (no package index?): %s" % p.stderr[-300:])
    script = ("import sys; from fmpy import simulate_fmu; r = simulate_fmu(sys.argv[1], stop_time=10.0, "
              "step_size=0.1, output=['F_heave']); print(r['F_heave'][-1])")
    run = subprocess.run([str(python), "-c", script, str(fmus / "Rm3MoorDyn.fmu")], capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert float(run.stdout.split()[-1]) < -1e4
    assert "t = " not in run.stdout   # MoorDyn's console output is off
