"""Systems in other co-simulation formats: SSP 1.0 archives and Open Simulation Platform configurations.

`orchestrator export SYSTEM.yaml --format ssp --out FILE.ssp` writes SystemStructure.ssd with the
FMUs under resources/; `--format osp --out DIR` writes OspSystemStructure.xml beside copies of the
FMUs; `orchestrator import FILE.ssp --out SYSTEM.yaml` reads an SSP (or an OSP folder) back into a
system file, its FMUs unpacked beside it.
"""

import logging
from pathlib import Path

from .common import write_imported
from .osp import export_osp, read_osp
from .ssp import export_ssp, read_ssp

LOG = logging.getLogger(__name__)


def import_system(path, out_yaml, warn=LOG.warning):
    """Write a system YAML (and its FMUs, in a folder beside it) from an SSP archive or an OSP configuration;
    what was read otherwise than written (a connection turned round) is warned of and noted in the file."""
    path = Path(path)
    ssp_folder = path.is_dir() and (path / "SystemStructure.ssd").is_file()
    osp = not ssp_folder and (path.is_dir() or path.suffix == ".xml")
    doc, fmus, warnings = read_osp(path) if osp else read_ssp(path)
    for warning in warnings:
        warn(warning)
    return write_imported(path, doc, fmus, out_yaml, warnings)


__all__ = ["export_osp", "export_ssp", "import_system", "read_osp", "read_ssp"]
