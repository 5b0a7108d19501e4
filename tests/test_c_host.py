"""A C FMI 2.0 host (compiled here with the system's C compiler) runs Buoy1DoF.fmu like fmpy does."""
import os
import shutil
import subprocess
import sysconfig
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from helpers import simulate

HOST_SOURCE = Path(__file__).parent / "c_host" / "fmi2_host.c"


def libpython():
    """The Python shared library a C host must load before a pythonfmu binary."""
    name = sysconfig.get_config_var("LDLIBRARY")
    path = Path(sysconfig.get_config_var("LIBDIR")) / name
    if not name.endswith(".so") and ".so." not in name or not path.exists():
        pytest.skip("this Python has no shared libpython (built without --enable-shared)")
    return path


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc")
    assert cc, "no C compiler on this machine"
    exe = tmp_path_factory.mktemp("c_host") / "fmi2_host"
    subprocess.run([cc, "-O2", "-Wall", "-Werror", "-o", str(exe), str(HOST_SOURCE), "-ldl"], check=True)
    return exe


def test_c_host_matches_fmpy(fmus, host, tmp_path):
    fmu = fmus / "Buoy1DoF.fmu"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(tmp_path / "fmu")
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    start = {"z0": 0.5, "v0": -0.2, "F_wave": 1500.0, "F_pto": 0.0}
    outputs = ["z", "v", "a", "E_mech", "W_F_wave"]
    # a clean environment: no PYTHONPATH, no virtual environment; the embedded interpreter finds
    # its standard library from libpython's own prefix
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(tmp_path)}
    p = subprocess.run([str(host), str(libpython()), str(tmp_path / "fmu"), md.coSimulation.modelIdentifier,
                        md.guid, "3.0", "0.01", ",".join(str(vr[n]) for n in outputs)]
                       + ["%d=%r" % (vr[k], v) for k, v in start.items()],
                       capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0, p.stderr
    c_rows = np.array([[float(x) for x in line.split(",")] for line in p.stdout.split()])
    assert c_rows.shape == (300, 1 + len(outputs))
    r = simulate(fmu, 3.0, 0.01, {"z0": 0.5, "v0": -0.2}, {"F_wave": 1500.0, "F_pto": 0.0}, outputs=outputs)
    assert np.allclose(c_rows[:, 0], r["time"][1:], rtol=0, atol=1e-12)
    for i, name in enumerate(outputs):
        # fmpy's communication points accumulate rounding differently (t + h versus k h), so the
        # step sizes differ in the last bit: equal to round-off
        scale = np.max(np.abs(r[name]))
        assert np.max(np.abs(c_rows[:, 1 + i] - r[name][1:])) <= 1e-12 * scale, name
