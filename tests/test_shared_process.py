"""Our FMUs share a process: each after any other, two side by side, in a Python that has only fmpy,
and in the project's own venv with its own bundled code rather than the source tree (issue 15, item 3).

Each FMU's outputs are compared between two orders of the same sequence (every FMU then follows a
different one) and with a run of two FMUs instantiated together: a module one FMU left behind (from a
folder fmpy has deleted since) or the project's copy of it would fail the run or change its numbers.
"""
import json
import subprocess
import sys
import venv

import numpy as np
import pytest
from fmpy import simulate_fmu

SCRIPT = r'''
import json, sys
from fmpy import simulate_fmu, read_model_description, extract
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
import shutil

def run(path):
    r = simulate_fmu(path, stop_time=0.2, step_size=0.01, output_interval=0.01)
    return {name: r[name].tolist() for name in r.dtype.names}

def side_by_side(a, b):
    """Two FMUs instantiated together, stepped in turn; their first Real outputs."""
    out = {}
    units = []
    for path in (a, b):
        md = read_model_description(path)
        folder = extract(path)
        cls = FMU3Slave if md.fmiVersion.startswith("3") else FMU2Slave
        fmu = cls(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="x")
        fmu.instantiate()
        if md.fmiVersion.startswith("3"):
            fmu.enterInitializationMode(startTime=0.0)
        else:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        outputs = [v for v in md.modelVariables if v.causality == "output" and v.type in ("Real", "Float64")]
        units.append((path, fmu, folder, md, outputs))
    for k in range(20):
        for path, fmu, folder, md, outputs in units:
            fmu.doStep(k * 0.01, 0.01)
    for path, fmu, folder, md, outputs in units:
        get = fmu.getFloat64 if md.fmiVersion.startswith("3") else fmu.getReal
        out[path] = dict(zip([v.name for v in outputs], get([v.valueReference for v in outputs])))
        fmu.terminate()
        fmu.freeInstance()
        shutil.rmtree(folder, ignore_errors=True)
    return out

paths = json.loads(sys.argv[1])
forward = {p: run(p) for p in paths}
backward = {p: run(p) for p in reversed(paths)}
pairs = {}
for a, b in zip(paths[::2], paths[1::2]):
    pairs.update(side_by_side(a, b))
print(json.dumps({"forward": forward, "backward": backward, "pairs": pairs}))
'''


@pytest.fixture(scope="module")
def fmpy_only(tmp_path_factory):
    """A fresh venv with fmpy and what fmpy needs, nothing else."""
    folder = tmp_path_factory.mktemp("fmpy-only")
    venv.create(folder, with_pip=True)
    python = folder / "bin" / "python"
    p = subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "fmpy"],
                       capture_output=True, text=True, timeout=600)
    if p.returncode:
        pytest.skip("cannot install fmpy into a fresh venv (no package index?): %s" % p.stderr.strip()[-300:])
    listed = subprocess.run([str(python), "-m", "pip", "list", "--format", "json"], capture_output=True, text=True)
    names = {d["name"].lower() for d in json.loads(listed.stdout)}
    assert not names & {"pythonfmu", "pythonfmu3", "wec-fmu", "numpy-financial"}, names
    return python


def _shipped(fmus, fmus3):
    """Every shipped FMU, FMI 2.0 and 3.0 interleaved (so that each version follows the other); not the MoorDyn
    FMUs, which need the moordyn package on the host (tests/test_moordyn.py runs them in a Python with only fmpy
    and moordyn)."""
    two, three = ([p for p in sorted(folder.glob("*.fmu")) if not p.stem.endswith("MoorDyn")] for folder in (fmus, fmus3))
    assert len(two) == len(three) >= 10
    return [str(p) for pair in zip(two, three[::-1]) for p in pair]


def test_every_fmu_after_any_other_in_a_python_with_only_fmpy(fmus, fmus3, fmpy_only):
    paths = _shipped(fmus, fmus3)
    p = subprocess.run([str(fmpy_only), "-c", SCRIPT, json.dumps(paths)], capture_output=True, text=True,
                       timeout=600, cwd="/")
    assert p.returncode == 0, p.stderr[-3000:]
    runs = json.loads(p.stdout.splitlines()[-1])
    for path in paths:
        forward, backward = runs["forward"][path], runs["backward"][path]
        assert forward.keys() == backward.keys()
        for name in forward:
            assert np.array_equal(forward[name], backward[name]), (path, name)
    assert len(runs["pairs"]) == len(paths) // 2 * 2
    for path, outputs in runs["pairs"].items():   # side by side: the values at t = 0.2 s of the runs alone
        alone = runs["forward"][path]
        for name, value in outputs.items():
            assert value == alone[name][-1], (path, name)


def test_an_fmu_in_the_projects_venv_uses_its_own_bundled_code(fmus, monkeypatch):
    """A process whose `wecphys` and `wec_common` are not the FMU's (here: modules that break when used):
    the FMU runs on its own copies and leaves the process's modules in place."""
    import types
    broken = {}
    for name in ("wecphys", "wecphys.chain", "wec_common", "wec_fmi", "chain_buoy", "pythonfmu", "pythonfmu.fmi2slave"):
        module = types.ModuleType(name)
        module.__getattr__ = lambda attr, name=name: (_ for _ in ()).throw(ImportError("%s is not the FMU's" % name))
        broken[name] = module
        monkeypatch.setitem(sys.modules, name, module)
    result = simulate_fmu(str(fmus / "Buoy2DoF.fmu"), stop_time=0.1, step_size=0.01, output_interval=0.01)
    assert len(result) == 11 and np.isfinite(result["theta"]).all()
    for name, module in broken.items():
        assert sys.modules[name] is module


MISUSE = r'''
import ctypes, sys, shutil
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
path, case = sys.argv[1], sys.argv[2]
md = read_model_description(path)
folder = extract(path)
three = md.fmiVersion.startswith("3")
fmu = (FMU3Slave if three else FMU2Slave)(guid=md.guid, unzipDirectory=folder,
                                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
fmu.instantiate()
if three:
    fmu.enterInitializationMode(startTime=0.0)
else:
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
fmu.exitInitializationMode()
if case == "doStep twice from t = 0":
    for _ in range(2):
        try:
            fmu.doStep(0.0, 0.01)
        except Exception as exc:   # the second does not start where the first ended: an error status
            print("refused:", exc)
elif case == "a state freed twice":
    state = fmu.getFMUState() if three else fmu.getFMUstate()
    kept = ctypes.c_void_p(state.value)   # the pointer as a host that kept a copy holds it (free sets state to NULL)
    for pointer in (state, kept):
        try:
            (fmu.freeFMUState if three else fmu.freeFMUstate)(pointer)
        except Exception as exc:   # an error status is what a host's misuse may get
            print("refused:", exc)
if case != "no terminate, no free":
    fmu.terminate()
    fmu.freeInstance()
shutil.rmtree(folder, ignore_errors=True)
print("alive")
'''


@pytest.mark.parametrize("case, fmi", [("doStep twice from t = 0", ""), ("doStep twice from t = 0", "fmi3"),
                                       ("a state freed twice", ""), ("a state freed twice", "fmi3"),
                                       ("no terminate, no free", "")])
def test_our_fmus_survive_a_hosts_misuse(fmus, fmus3, fmpy_only, case, fmi):
    """The red team's misuse from fmpy (issue 16): the process lives on, and exits cleanly."""
    path = (fmus3 if fmi else fmus) / "Buoy1DoF.fmu"
    p = subprocess.run([str(fmpy_only), "-c", MISUSE, str(path), case], capture_output=True, text=True, timeout=120,
                       cwd="/")
    assert p.returncode == 0 and "alive" in p.stdout, (p.returncode, p.stdout, p.stderr[-2000:])
    if case != "no terminate, no free":   # the second call is refused, not taken
        assert p.stdout.count("refused:") == 1, p.stdout
