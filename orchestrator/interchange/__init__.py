"""Systems in other co-simulation formats: SSP 1.0 archives and Open Simulation Platform configurations.

`orchestrator export SYSTEM.yaml --format ssp --out FILE.ssp` writes SystemStructure.ssd with the
FMUs under resources/; `--format osp --out DIR` writes OspSystemStructure.xml beside copies of the
FMUs; `orchestrator import FILE.ssp --out SYSTEM.yaml` reads an SSP (or an OSP folder) back into a
system file, its FMUs unpacked beside it.
"""
from .common import import_system
from .osp import export_osp, read_osp
from .ssp import export_ssp, read_ssp

__all__ = ["export_osp", "export_ssp", "import_system", "read_osp", "read_ssp"]
