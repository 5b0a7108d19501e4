"""The markdown tables of FMU variables (unit, causality, start, direct dependencies, meaning), read from the built
FMUs: the documentation site's FMU reference is written with them (docs/hooks.py)."""
from fmpy import read_model_description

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
