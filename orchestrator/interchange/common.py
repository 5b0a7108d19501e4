"""What SSP and OSP import share: checked references to FMU variables, and writing the system file."""

import io
import re
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import yaml

from ..errors import UserError


def fail(path, element, message):
    raise UserError(path, 0, element, message)


def number(path, element, text, what="value"):
    """float(text), or a UserError naming the file and the element."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        fail(path, element, "%s %r is not a number%s" % (what, text, "" if text is not None else " (missing)"))
    if value != value or value in (float("inf"), float("-inf")):
        fail(path, element, "%s %r is not a finite number" % (what, text))
    return value


#: the value types of SSP parameter values and OSP initial values (the same names in both)
VALUE_TYPES = ("Real", "Integer", "Boolean", "String")


def typed_value(kind, value):
    """(element name, value attribute) of a start value of a variable of the type family `kind` (Real, Integer,
    Boolean, String, Enumeration, Binary)."""
    if kind == "Boolean":
        return "Boolean", "true" if value else "false"
    if kind == "Integer":
        return "Integer", str(int(value))
    if kind == "Enumeration":
        return "Integer", str(int(value))
    if kind == "String":
        return "String", str(value)
    if kind == "Binary":
        return "Binary", bytes(value).hex()
    return "Real", repr(float(value))


def read_typed(path, element, node, find):
    """The value of a typed value element (<Real value=..>, <Integer ..>, <Boolean ..>, <String ..>) found under
    node by find(tag); a UserError naming the element otherwise."""
    for kind in VALUE_TYPES:
        typed = find(node, kind)
        if typed is None:
            continue
        text = typed.get("value")
        if kind == "String":
            if text is None:
                fail(path, element, "the String value is missing")
            return text
        if kind == "Boolean":
            if str(text).strip().lower() not in ("true", "false", "1", "0"):
                fail(path, element, "Boolean value %r is not true or false" % text)
            return str(text).strip().lower() in ("true", "1")
        value = number(path, element, text)
        if kind == "Integer":
            if value != int(value):
                fail(path, element, "Integer value %r is not a whole number" % text)
            return int(value)
        return value
    fail(path, element, "no value: expected one of %s" % ", ".join("<%s value=...>" % k for k in VALUE_TYPES))


def describe(el):
    attrs = " ".join('%s="%s"' % kv for kv in el.attrib.items())
    return "<%s%s>" % (el.tag.split("}")[-1], " " + attrs if attrs else "")


def _fmu_variables(data):
    """{variable name: causality} of an FMU given as bytes (its modelDescription.xml only)."""
    from ..archives import read_member

    with zipfile.ZipFile(io.BytesIO(data)) as z:
        md = ET.fromstring(read_member(z, "modelDescription.xml", "an FMU of the archive"))
    variables = md.find("ModelVariables")
    return {v.get("name"): v.get("causality", "local") for v in (variables if variables is not None else [])}


def check_variables(path, components, connections, fmus, element="ssd:Connection"):
    """Check every start value's and connection end's variable against its FMU; a connection written from an
    input to an output (as some tools write them) is turned round, by causality. Returns the warnings."""
    known = {name: _fmu_variables(fmus[c["fmu"]]) for name, c in components.items()}
    warnings = []
    for name, c in components.items():
        for var in c["start"]:
            if var not in known[name]:
                fail(
                    path,
                    "%s (component %s)" % ("parameter " + var, name),
                    "unknown variable %r of %s" % (var, c["fmu"]),
                )
    for conn in connections:
        for end in ("from", "to"):
            comp = max((n for n in components if conn[end].startswith(n + ".")), key=len)
            var = conn[end][len(comp) + 1 :]
            if var not in known[comp]:
                fail(
                    path,
                    "%s %s -> %s" % (element, conn["from"], conn["to"]),
                    "unknown variable %r of component %s (%s)" % (var, comp, components[comp]["fmu"]),
                )
            conn["_" + end] = known[comp][var]
        if conn.pop("_from") == "input" and conn.pop("_to") == "output":
            warnings.append(
                "%s: %s %s -> %s runs from an input to an output: taken as %s -> %s (by the variables' causality)"
                % (path, element, conn["from"], conn["to"], conn["to"], conn["from"])
            )
            conn["from"], conn["to"] = conn["to"], conn["from"]
            if "factor" in conn:  # to = factor from + offset, turned round
                conn["factor"], conn["offset"] = 1.0 / conn["factor"], -conn["offset"] / conn["factor"]
        conn.pop("_to", None)
    return warnings


def system_name(text, fallback):
    """A system name (letters, digits, _ and -) made from another tool's name for a system."""
    name = re.sub(r"[^A-Za-z0-9_-]+", "_", str(text or "")).strip("_")
    return name or fallback


def write_imported(path, doc, fmus, out_yaml, warnings=()):
    out_yaml = Path(out_yaml)
    doc["name"] = system_name(doc.get("name"), system_name(out_yaml.stem, "imported"))
    fmu_dir = out_yaml.parent / (out_yaml.stem + "_fmus")
    fmu_dir.mkdir(parents=True, exist_ok=True)
    files, taken = {}, set()
    for arc in sorted(fmus):  # two FMUs of one file name in different folders keep both: folder_name.fmu
        name = Path(arc).name
        if name in taken:
            name = re.sub(r"[^A-Za-z0-9_.-]", "_", str(arc).replace("/", "_"))
        stem, k = name[: -len(".fmu")] if name.endswith(".fmu") else name, 2
        while name in taken:  # a.fmu, b/a.fmu and b_a.fmu: three files, never one for two
            name = "%s_%d.fmu" % (stem, k)
            k += 1
        taken.add(name)
        files[arc] = name
        (fmu_dir / name).write_bytes(fmus[arc])
    for comp in doc["components"].values():
        comp["fmu"] = "%s/%s" % (fmu_dir.name, files[comp["fmu"]])
        if not comp["start"]:
            del comp["start"]
    header = "# Imported from %s by `orchestrator import`; units: SI.\n" % Path(path).name + "".join(
        "# warning: %s\n" % " ".join(w.split()) for w in warnings
    )
    out_yaml.write_text(header + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=110))
    return out_yaml
