"""wec-fmu: wave-energy converters as a block diagram of FMUs, and the co-simulation master that runs them.

The Python API (see orchestrator.api): ``load_system``, ``simulate`` -> ``Result``, ``resume``, ``sweep``,
``power_matrix``, ``annual_energy``, ``optimize``. The ``orchestrator`` command is a thin layer over it.
"""

from importlib.metadata import PackageNotFoundError, version

from .api import (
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
