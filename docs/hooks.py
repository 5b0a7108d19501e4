"""MkDocs hooks: the pages' generated parts, each from the one place that defines it: the FMU variable tables from
the built FMUs (tools/fmu_tables.py), the file formats' keys from orchestrator/keys.py and
orchestrator/devices/keys.py, the command's
reference from its argument parser. A page asks for one with an HTML comment (`<!-- fmu-table: SineWave -->`,
`<!-- keys: system -->`, `<!-- device-keys -->`, `<!-- cli-reference -->`); an FMU that is not built stops the
build (run `make build`). (The measured figures are written into the pages themselves: tools/figures.py.)"""

import importlib.util
import re
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
FMUS = REPO / "fmus"


def _tool(name: str):
    spec = importlib.util.spec_from_file_location(name, REPO / "tools" / ("%s.py" % name))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _fmu_table(match: re.Match) -> str:
    fmu = FMUS / ("%s.fmu" % match.group(1))
    if not fmu.is_file():
        raise RuntimeError("%s is not built: run `make build` before the documentation" % fmu)
    return _tool("fmu_tables").variable_table(fmu)


def _cli_reference() -> str:
    """Every subcommand's help, as `orchestrator SUBCOMMAND --help` prints it."""
    import argparse

    from orchestrator.cli import parser

    top = parser()
    parts = ["```text\n%s```" % top.format_help()]
    subcommands = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
    for name, sub in subcommands.choices.items():
        parts.append("## `orchestrator %s`\n\n```text\n%s```" % (name, sub.format_help()))
    return "\n\n".join(parts)


def _key_table(match: re.Match) -> str:
    """A file format's key table (orchestrator/keys.py; a system file's from cosim.system, which builds it)."""
    from orchestrator import keys
    from orchestrator.cosim.system import SYSTEM_KEYS

    tables = {"system": SYSTEM_KEYS, "chain": keys.CHAIN, "body": keys.BODY, "sweep": keys.SWEEP,
              "mooring": keys.MOORING}
    return tables[match.group(1)].markdown()


def on_page_markdown(markdown: str, page, config, files) -> str:
    markdown = re.sub(r"<!-- fmu-table: (\w+) -->", _fmu_table, markdown)
    markdown = re.sub(r"<!-- keys: (\w+) -->", _key_table, markdown)
    if "<!-- device-keys -->" in markdown:
        from orchestrator.devices.keys import key_table

        markdown = markdown.replace("<!-- device-keys -->", key_table())
    if "<!-- cli-reference -->" in markdown:
        markdown = markdown.replace("<!-- cli-reference -->", _cli_reference())
    return markdown
