"""Where the shipped files are: the blocks' slave scripts and chain files, the physics, the systems.

In a checkout they are the repository's blocks/ and systems/; in a wheel install they are package
data (orchestrator.blocks, its physics orchestrator.blocks.wecphys, orchestrator.systems). Built FMUs, BEM data and results go to the working directory.
"""

import importlib.util
from pathlib import Path


def _package_dir(name):
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("the package %s is not installed: reinstall wec-fmu" % name)
    return Path(list(spec.submodule_search_locations)[0])


BLOCKS = _package_dir("orchestrator.blocks")
CHAINS = BLOCKS / "chains"
BODIES = BLOCKS / "bodies"
DEVICES = BLOCKS / "devices"
MOORINGS = BLOCKS / "moorings"
WECPHYS = BLOCKS / "wecphys"
SYSTEMS = _package_dir("orchestrator.systems")
