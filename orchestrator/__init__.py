"""wec-fmu: wave-energy converters as a block diagram of FMUs, and the co-simulation master that runs them.

The Python API (see orchestrator.api): ``load_system``, ``simulate`` -> ``Result``, ``resume``, ``sweep``,
``power_matrix``, ``annual_energy``, ``optimize``. The ``orchestrator`` command is a thin layer over it.
"""

import os as _os
import signal as _signal
import sys as _sys
from importlib.metadata import PackageNotFoundError, version


def _a_worker_of_the_command() -> bool:
    """Whether this process is a worker of the `orchestrator` command's local Dask cluster, importing the command
    again (multiprocessing's spawn runs the parent's main as __mp_main__ first thing)."""
    main = _sys.modules.get("__mp_main__")
    spec = getattr(main, "__spec__", None)
    return main is not None and (
        _os.path.basename(getattr(main, "__file__", None) or "") == "orchestrator"
        or getattr(spec, "name", None) == "orchestrator.cli"
    )


if _a_worker_of_the_command():  # Ctrl-C reaches the command, which ends its workers: not workers still importing
    _signal.signal(_signal.SIGINT, _signal.SIG_IGN)

from .api import (  # noqa: E402 (after the worker check: it must come before the heavy imports)
    Interrupted,
    Result,
    RunError,
    System,
    UserError,
    annual_energy,
    load_system,
    optimize,
    power_matrix,
    resume,
    simulate,
    sweep,
)

try:
    __version__ = version("wec-fmu")
except PackageNotFoundError:  # a source tree that is not installed
    __version__ = "unknown"

__all__ = [
    "Interrupted",
    "Result",
    "RunError",
    "System",
    "UserError",
    "__version__",
    "annual_energy",
    "load_system",
    "optimize",
    "power_matrix",
    "resume",
    "simulate",
    "sweep",
]
