"""Write the README's tables of FMU variables from the built FMUs (run after `make build`).

    .venv/bin/python tools/readme_tables.py        # rewrites the tables in README.md in place

Each table sits under a heading "#### `NAME.fmu`"; tests/test_readme.py checks that they match.
"""
import re
import sys
from pathlib import Path

from fmpy import read_model_description

REPO = Path(__file__).resolve().parent.parent
HEADER = "| variable | unit | causality | start | depends directly on | meaning |\n|---|---|---|---|---|---|"


def _start(v):
    if v.initial == "calculated" or (v.causality == "output" and v.start is None):
        return "calculated"
    value = v.start
    try:
        return "%g" % float(value)
    except (TypeError, ValueError):
        return str(value)


def variable_table(fmu):
    """The markdown table of an FMU's variables: unit, causality, start, direct dependencies, description."""
    md = read_model_description(str(fmu))
    deps = {u.variable.name: u.dependencies for u in md.outputs}
    rows = [HEADER]
    for v in md.modelVariables:
        if v.causality == "output":
            d = deps.get(v.name)
            depends = "every input" if d is None else (", ".join("`%s`" % x.name for x in d) or "-")
        else:
            depends = ""
        text = (v.description or "").replace("|", "\\|")
        rows.append("| `%s` | %s | %s | %s | %s | %s |" % (v.name, v.unit or "-", v.causality, _start(v), depends, text))
    return "\n".join(rows)


#: the README's table of a device file's keys: after this heading's paragraph, up to the next blank line and bold line
KEYS_HEADING = "#### Device file keys\n"


def rewrite_keys(text):
    """The README's text with its device-key table written from orchestrator/devices/keys.py."""
    from orchestrator.devices.keys import key_table

    pattern = re.compile(r"(%s\n[^\n]*\n[^\n]*\n\n)(.*?)(?=\n\n\*\*)" % re.escape(KEYS_HEADING), re.S)
    text, n = pattern.subn(lambda m: m.group(1) + key_table(), text)
    if not n:
        print("README has no device-key table", file=sys.stderr)
    return text


def rewrite(readme, fmu_dir):
    text = rewrite_keys(readme.read_text())
    for fmu in sorted(Path(fmu_dir).glob("*.fmu")):
        pattern = re.compile(r"(#### `%s\.fmu`\n\n)(\|.*?\n)(?=\n|\Z)" % re.escape(fmu.stem), re.S)
        text, n = pattern.subn(lambda m, fmu=fmu: m.group(1) + variable_table(fmu) + "\n", text)
        if not n:
            print("README has no table for %s" % fmu.name, file=sys.stderr)
    readme.write_text(text)


if __name__ == "__main__":
    rewrite(REPO / "README.md", REPO / "fmus")
