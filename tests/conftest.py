"""Shared fixtures: the FMUs are built once per session into the repository's fmus/."""
import importlib.util
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from orchestrator.cosim import fmi  # noqa: F401  releases pythonfmu's interpreter guards at exit (fmi.release_pythonfmu_state)

REPO = Path(__file__).resolve().parent.parent
#: scripts the tests run in other Pythons (not test modules, and not importable here)
collect_ignore = ["wecopttool_wavebot.py"]
FMUS = REPO / "fmus"
#: other people's FMUs, SSP archives and the C host fmusim: beside the clone in CI, maybe not elsewhere
INTEROP = REPO.parent / "shared" / "interop"
needs_interop = pytest.mark.skipif(not INTEROP.is_dir(), reason="%s (other people's FMUs and SSP archives) is not "
                                   "beside this clone; CI has it" % INTEROP)


def script(path):
    """The module of a Python file outside the packages (tools/, docs/hooks.py)."""
    spec = importlib.util.spec_from_file_location(Path(path).stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def tool(name):
    """The module of tools/<name>.py."""
    return script(REPO / "tools" / ("%s.py" % name))


figures = tool("figures")


def pytest_sessionstart(session):
    if not hasattr(session.config, "workerinput"):  # the controller (or a run without xdist), before any worker
        figures.clear()


def pytest_sessionfinish(session):
    if not hasattr(session.config, "workerinput"):  # after every worker: the measured figures into the pages
        try:
            figures.update()
        except OSError as exc:  # a checkout that cannot be written: the figures stay in build/validation
            print("the measured figures were not written into the pages: %s" % exc, file=sys.stderr)


@pytest.fixture
def measured(request):
    """`measured(key, value, unit, tolerance=None, digits=2)`: records a figure this test measured, and the
    tolerance it asserts, for the documentation (tools/figures.py: the session's end writes them into
    docs/validation/figures.json and the pages that show them)."""
    return lambda key, value, unit, tolerance=None, digits=2: figures.record(key, value, unit, request.node.nodeid,
                                                                            tolerance, digits)


def _built(out_dir, fmi_version, target="python"):
    """out_dir's FMUs, built from the current sources unless they are already (by `make build`, or by another
    pytest-xdist worker: the build holds a lock)."""
    import fcntl

    from orchestrator.build import build, up_to_date
    out_dir.mkdir(parents=True, exist_ok=True)
    with open(REPO / "build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not up_to_date(out_dir, fmi_version, target):
            if target == "c":   # in a process of its own: pythonfmu's builder in a process that ran FMUs finds
                # their bundled pythonfmu in sys.modules, and no slave class of its own
                subprocess.run([sys.executable, "-m", "orchestrator.cli", "build", "--target", "c", "--fmi", str(fmi_version),
                                "--out", str(out_dir)], cwd=REPO, check=True, capture_output=True, timeout=1200)
            else:
                build(out_dir=out_dir, fmi=fmi_version, log=lambda msg: None)
    return out_dir


@pytest.fixture(scope="session")
def fmus():
    """The built FMU folder (fmus/), from the current sources."""
    return _built(FMUS, 2)


@pytest.fixture(scope="session")
def fmus3(fmus):
    """The FMI 3.0 builds of the same blocks (fmus/fmi3)."""
    return _built(FMUS / "fmi3", 3)


@pytest.fixture(scope="session")
def cfmus(fmus):
    """The C FMUs of the same blocks (fmus/c, `orchestrator build --target c`)."""
    return _built(FMUS / "c", 2, "c")


@pytest.fixture(scope="session")
def cfmus3(fmus3):
    """The FMI 3.0 C FMUs (fmus/c/fmi3, `orchestrator build --target c --fmi 3`)."""
    return _built(FMUS / "c" / "fmi3", 3, "c")


@pytest.fixture
def write_system(tmp_path, fmus):
    """Write a system YAML into tmp_path; '{fmus}' in the text is the FMU folder."""
    def write(text, name="system.yaml"):
        path = tmp_path / name
        path.write_text(textwrap.dedent(text).replace("{fmus}", str(fmus)))
        return path
    return write


def run_cli(*args):
    """Run `orchestrator ARGS` in a fresh process: (returncode, stdout, stderr)."""
    p = subprocess.run([sys.executable, "-m", "orchestrator.cli", *map(str, args)], capture_output=True,
                       text=True, cwd=REPO, timeout=600)
    return p.returncode, p.stdout, p.stderr


FAULTY = '''
from wec_fmi import CheckedSlave, balance_loader_reference

balance_loader_reference(globals(), locals())


class FaultyBlock(CheckedSlave):
    """Test block: outputs 1 N, then fails at t >= fail_at: mode 0 raises in doStep, 1 outputs NaN,
    2 raises in getReal, 3 raises in setReal (of its input u)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.parameter("fail_at", 0.5, "s", "time of the failure")
        self.parameter("mode", 0.0, "1", "0 raise in doStep, 1 NaN, 2 raise in getReal, 3 raise in setReal")
        self.input("u", "m", "an input")
        self.output("F", "N", "a force")
        self.t = 0.0

    def initialize(self):
        self.F = 1.0

    def do_step(self, t, h):
        self.t = t + h
        if self.t > self.fail_at + 1e-12:
            if self.mode == 0.0:
                raise RuntimeError("faulty block broke on purpose at t = %g s" % t)
            if self.mode == 1.0:
                self.F = float("nan")
        return True

    def get_real(self, vrs):
        if self.mode == 2.0 and self.t > self.fail_at + 1e-12:
            raise RuntimeError("faulty block refused getReal on purpose")
        return super().get_real(vrs)

    def set_real(self, vrs, values):
        if self.mode == 3.0 and self.t > self.fail_at + 1e-12:
            raise RuntimeError("faulty block refused setReal on purpose")
        return super().set_real(vrs, values)
'''


@pytest.fixture(scope="session")
def faulty_fmu(tmp_path_factory):
    """A test block that fails on purpose (built without FMU-state support). Built in a process of its own: in a
    worker that has run Python FMUs, `pythonfmu` in sys.modules may be an FMU's bundled copy, whose builder finds no
    binaries to put in."""
    from orchestrator.build import BLOCKS
    d = tmp_path_factory.mktemp("faulty")
    script = d / "faulty_block_for_tests.py"
    script.write_text(FAULTY)
    code = ("import sys; sys.path.insert(0, %r); from pythonfmu import FmuBuilder; "
            "print(FmuBuilder.build_FMU(%r, dest=%r, project_files=[%r, %r]))"
            % (str(BLOCKS), str(script), str(d), str(BLOCKS / "wec_common.py"), str(BLOCKS / "wec_fmi.py")))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300)
    return Path(done.stdout.strip().splitlines()[-1])
