"""Shared fixtures: the FMUs are built once per session into the repository's fmus/."""
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from orchestrator.cosim import fmi  # noqa: F401  releases pythonfmu's interpreter guards at exit (fmi.release_pythonfmu_state)

REPO = Path(__file__).resolve().parent.parent
FMUS = REPO / "fmus"


@pytest.fixture(scope="session")
def fmus():
    """The built FMU folder (built now, from the current sources)."""
    from orchestrator.build import build
    build(out_dir=FMUS, log=lambda msg: None)
    return FMUS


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
