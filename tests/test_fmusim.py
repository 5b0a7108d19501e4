"""Our FMUs in the Reference FMUs' C host fmusim (../shared/interop/bin/fmusim), FMI 2.0 and 3.0,
give what the orchestrator gives for the same FMU alone: outputs equal within 1e-9.

fmusim needs Debian's libxml2, libminizip1 and libsundials-cvode6 (tools/system_packages.sh,
run by `make test`), and a pythonfmu binary needs a Python shared library preloaded."""
import csv
import os
import subprocess
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from conftest import INTEROP, run_cli
from helpers import read_csv

FMUSIM = INTEROP / "bin" / "fmusim"
CASES = [  # (FMU, start values, outputs compared)
    ("SineWave.fmu", {"H": 2.0, "T": 3.5, "phase": 0.5}, ["F", "eta", "E_w"]),
    ("Buoy1DoF.fmu", {"z0": 0.5, "v0": -0.2, "c": 300.0}, ["z", "v", "a", "E_mech", "stop_hits"]),
    ("PaperCylinderIrregularWave.fmu", {"Hs": 1.5, "Tp": 7.0, "seed": 3, "n_components": 50},
     ["eta", "F_exc"]),
]


def libpython():
    name = sysconfig.get_config_var("LDLIBRARY") or ""
    path = Path(sysconfig.get_config_var("LIBDIR") or "") / name
    if ".so" not in name or not path.exists():
        pytest.skip("this Python has no shared libpython (built without --enable-shared)")
    return path.resolve()


@pytest.fixture(scope="module")
def fmusim():
    if not FMUSIM.exists():
        pytest.skip("no %s" % FMUSIM)
    ldd = subprocess.run(["ldd", str(FMUSIM)], capture_output=True, text=True).stdout
    if "not found" in ldd:
        pytest.skip("fmusim's libraries are missing (run tools/system_packages.sh): "
                    + "; ".join(line.split()[0] for line in ldd.splitlines() if "not found" in line))
    return FMUSIM


def read_fmusim(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


@pytest.mark.parametrize("fmi", ["2", "3"])
@pytest.mark.parametrize("fmu_name,start,outputs", CASES, ids=[c[0][:-4] for c in CASES])
def test_our_fmu_in_fmusim_equals_the_orchestrator(fmus, fmusim, tmp_path, fmi, fmu_name, start, outputs):
    fmu = (fmus if fmi == "2" else fmus / "fmi3") / fmu_name
    if not fmu.exists():
        pytest.skip("%s is not built for FMI 3.0" % fmu_name)
    stop, h = 20.0, 0.01
    args = [str(fmusim), "--interface-type", "cs", "--stop-time", str(stop), "--output-interval", str(h),
            "--output-file", str(tmp_path / "fmusim.csv")]
    for name, value in start.items():
        args += ["--start-value", name, repr(value)]
    for name in outputs:
        args += ["--output-variable", name]
    env = dict(os.environ, LD_PRELOAD=str(libpython()))
    p = subprocess.run(args + [str(fmu)], capture_output=True, text=True, env=env, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    theirs = read_fmusim(tmp_path / "fmusim.csv")

    system = tmp_path / "alone.yaml"
    system.write_text("name: alone\ncomponents:\n  block:\n    fmu: %s\n    start: {%s}\n"
                      "experiment: {stop_time: %r, step_size: %r}\nrecord: {interval: %r, signals: [%s]}\n"
                      % (fmu, ", ".join("%s: %r" % kv for kv in start.items()), stop, h, h,
                         ", ".join("block." + n for n in outputs)))
    code, out, err = run_cli("run", system, "--out", tmp_path / "ours")
    assert code == 0, err
    ours, _ = read_csv(tmp_path / "ours" / "results.csv")

    # fmusim records t = 0 and every step; the orchestrator the same instants
    assert np.allclose(theirs["time"], ours["time"], rtol=0, atol=1e-9)
    for name in outputs:
        scale = max(1.0, float(np.max(np.abs(ours["block." + name]))))
        diff = np.max(np.abs(theirs[name] - ours["block." + name]))
        assert diff <= 1e-9 * scale, "%s differs by %g" % (name, diff)


def test_fmusim_without_libpython_cannot_load_the_binary(fmus, fmusim, tmp_path):
    """What a C-host user meets when libpython is not preloaded: pythonfmu's binary leaves the Python symbols to
    the host, so it does not load; the guard in front of it (blocks/c/guard) says so through the host's logger,
    naming the missing symbol; the README says what to preload."""
    env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
    env["PATH"] = os.environ.get("PATH", "/usr/bin:/bin")
    p = subprocess.run([str(fmusim), "--interface-type", "cs", "--stop-time", "1", str(fmus / "SineWave.fmu")],
                       capture_output=True, text=True, env=env, timeout=120, cwd=tmp_path)
    assert p.returncode != 0
    assert "the FMU's Python layer did not load" in p.stdout + p.stderr and "undefined symbol: _Py" in p.stdout + p.stderr
