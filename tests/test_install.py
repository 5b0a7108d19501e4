"""The package works as a wheel install, not only as the editable one of a checkout: `pip install .`,
then `orchestrator build` and `orchestrator paper` from any folder."""
import json
import subprocess
import sys

import pytest
from conftest import REPO

SHIPPED = ("orchestrator/blocks/chains/buoy2dof.yaml", "orchestrator/blocks/sine_wave.py",
           "orchestrator/systems/paper_1dof.yaml", "orchestrator/blocks/wecphys/chain.py",
           "orchestrator/blocks/c/guard/state_guard.c", "orchestrator/cosim/kernel.py",
           "orchestrator/cosim/loop.c", "orchestrator/cosim/shortest.cc")

RUN = """
import sys
# leave the checkout's editable install out: only the installed copy may be found
sys.meta_path = [f for f in sys.meta_path if "editable" not in type(f).__module__.lower()]
sys.path.insert(0, %r)
import orchestrator
assert orchestrator.__file__.startswith(%r), orchestrator.__file__
from orchestrator.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """The wheel `pip wheel` builds from a copy of the tracked files (the checkout's build/ holds our build outputs,
    which setuptools would take for its own staging folder)."""
    import shutil
    tmp_path = tmp_path_factory.mktemp("wheel")
    source = tmp_path / "source"
    files = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout.split(b"\0")
    for name in filter(None, (f.decode() for f in files)):
        if (REPO / name).is_file():
            (source / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, source / name)
    wheels = tmp_path / "wheels"
    pip = subprocess.run([sys.executable, "-m", "pip", "wheel", "--verbose", "--no-deps", "--wheel-dir", str(wheels),
                          str(source)], capture_output=True, text=True, timeout=600)
    assert pip.returncode == 0, pip.stderr[-2000:]
    assert "BuildBackendWarning" in pip.stdout + pip.stderr or "build_py" in pip.stdout + pip.stderr  # verbose
    assert "absent from the `packages` configuration" not in pip.stdout + pip.stderr  # each data folder listed
    (built,) = wheels.glob("wec_fmu-*.whl")
    return built


def test_the_wheel_installs_one_namespace_with_every_source(wheel):
    """Nothing but orchestrator (and the wheel's metadata) at the top; the blocks, systems, physics and C sources
    that a build from the wheel needs inside it."""
    import zipfile
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    top = {name.split("/")[0] for name in names}
    assert {name for name in top if not name.endswith(".dist-info")} == {"orchestrator"}, top
    for shipped in SHIPPED:
        assert shipped in names, shipped


@pytest.mark.validate  # (make validate: every FMU built from the installed copy)
def test_wheel_install_builds_the_fmus_and_runs_the_paper(wheel, tmp_path):
    site = tmp_path / "site"
    pip = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--target", str(site), str(wheel)],
                         capture_output=True, text=True, timeout=600)
    assert pip.returncode == 0, pip.stderr[-2000:]
    for shipped in SHIPPED:
        assert (site / shipped).is_file(), shipped
    work = tmp_path / "work"
    work.mkdir()
    code = RUN % (str(site), str(site))

    import os
    # the BEM solves the checkout's build made (their keys hold the sources, which the wheel carries unchanged)
    env = dict(os.environ, WEC_FMU_BEM_CACHE=str(REPO / "build" / "hydro"))

    def orchestrator(*args):
        return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=work,
                              timeout=900, env=env)
    build = orchestrator("build")
    assert build.returncode == 0, build.stderr[-2000:]
    assert {p.name for p in (work / "fmus").glob("*.fmu")} >= {"SineWave.fmu", "Buoy1DoF.fmu", "LinearGenerator.fmu"}
    paper = orchestrator("paper", "--out", "paper", "--stop-time", "2", "--heights", "0.25", "--periods", "3.5",
                         "--workers", "1")
    assert paper.returncode == 0, paper.stderr[-2000:]
    assert (work / "paper" / "report.md").is_file() and (work / "paper" / "table4_mean_power.csv").is_file()
    summaries = [json.loads(p.read_text()) for p in (work / "paper").rglob("summary.json")]
    kernels = {s.get("kernel") for s in summaries if isinstance(s, dict)}
    assert kernels == {"compiled"}, kernels  # the compiled loop's source travels with the wheel
