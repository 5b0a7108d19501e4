"""SSP 1.0 archives: export (SystemStructure.ssd, the FMUs under resources/, start values as inline
parameter sets) and import back into a system file's contents.
"""

import json
import posixpath
import re
import zipfile
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from .common import check_variables, describe, fail, number, typed_value

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
NS = {"ssd": SSD, "ssc": SSC, "ssv": SSV}
FMU_TYPE = "application/x-fmu-sharedlibrary"
#: our annotation in DefaultExperiment: the step, the algorithm and what to record (SSP has no place for them)
ANNOTATION = "org.wec-fmu.experiment"
_SI = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
#: the connector types of SSP 1.0 (ssc:GTypeChoice)
CONNECTOR_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration", "Binary")

for prefix, uri in NS.items():
    ET.register_namespace(prefix, uri)


def _q(ns, tag):
    return "{%s}%s" % (ns, tag)


def _number(x):
    return repr(float(x))


def _units(system):
    """{unit name: base-unit exponents} of every unit the system's connectors use."""
    out = {}
    for comp in system.components.values():
        for u in comp.model_description.unitDefinitions:
            if u.baseUnit is not None:
                out[u.name] = {k: getattr(u.baseUnit, k) for k in _SI if getattr(u.baseUnit, k, 0)}
    return out


def _connectors(comp, system):
    """(variable, kind) of the component's connectors: its connected variables and its start values."""
    used = {c.source[1] for c in system.connections if c.source[0] == comp.name}
    used |= {c.target[1] for c in system.connections if c.target[0] == comp.name}
    used |= set(comp.start)
    used |= {v for c, v in system.record_signals if c == comp.name}
    out = []
    for v in comp.variables.values():
        wanted = v.name in used or (v.parent is not None and v.parent in used)
        if wanted and not v.shape and v.causality in ("input", "output", "parameter"):
            out.append(v)  # SSP 1.0 connectors are scalars: an array's elements stand for it
    return out


def ssd_tree(system, fmu_paths):
    """The SystemStructure.ssd of a system; fmu_paths: component -> path of its FMU in the archive."""
    root = ET.Element(_q(SSD, "SystemStructureDescription"), {"version": "1.0", "name": system.name})
    sysel = ET.SubElement(root, _q(SSD, "System"), {"name": system.name})
    elements = ET.SubElement(sysel, _q(SSD, "Elements"))
    enumerations: dict[str, dict] = {}
    for comp in system.components.values():
        el = ET.SubElement(
            elements, _q(SSD, "Component"), {"name": comp.name, "source": fmu_paths[comp.name], "type": FMU_TYPE}
        )
        conns = ET.SubElement(el, _q(SSD, "Connectors"))
        for v in _connectors(comp, system):
            c = ET.SubElement(conns, _q(SSD, "Connector"), {"name": v.name, "kind": v.causality})
            if v.type == "Real":
                attrs = {"unit": v.unit} if v.unit and v.unit != "1" else {}
                ET.SubElement(c, _q(SSC, "Real"), attrs)
            elif v.type == "Enumeration":
                ET.SubElement(c, _q(SSC, "Enumeration"), {"name": v.declared_type or "Enumeration"})
                enumerations[v.declared_type or "Enumeration"] = v.items or {}
            else:
                ET.SubElement(c, _q(SSC, v.type if v.type in CONNECTOR_TYPES else "Real"))
        if comp.start:
            bindings = ET.SubElement(el, _q(SSD, "ParameterBindings"))
            binding = ET.SubElement(bindings, _q(SSD, "ParameterBinding"))
            values = ET.SubElement(binding, _q(SSD, "ParameterValues"))
            pset = ET.SubElement(values, _q(SSV, "ParameterSet"), {"version": "1.0", "name": comp.name})
            params = ET.SubElement(pset, _q(SSV, "Parameters"))
            for name, value in comp.start.items():
                var = comp.variables[name]
                if var.shape:  # SSP 1.0 parameter values are scalars: an array goes element by element
                    pairs = [("%s[%d]" % (name, k + 1), x) for k, x in enumerate(value)]
                else:
                    pairs = [(name, value)]
                for item, x in pairs:
                    p = ET.SubElement(params, _q(SSV, "Parameter"), {"name": item})
                    kind, text = typed_value(var.type, x)
                    ET.SubElement(p, _q(SSV, kind), {"value": text})
    if system.connections:  # the SSP 1.0 XSD wants one Connection at least in a Connections element
        connections = ET.SubElement(sysel, _q(SSD, "Connections"))
        for c in system.connections:
            el = ET.SubElement(
                connections,
                _q(SSD, "Connection"),
                {
                    "startElement": c.source[0],
                    "startConnector": c.source[1],
                    "endElement": c.target[0],
                    "endConnector": c.target[1],
                },
            )
            if c.factor != 1.0 or c.offset != 0.0:
                ET.SubElement(el, _q(SSC, "LinearTransformation"), {"factor": repr(c.factor), "offset": repr(c.offset)})
    if enumerations:
        eel = ET.SubElement(root, _q(SSD, "Enumerations"))
        for name, items in enumerations.items():
            e = ET.SubElement(eel, _q(SSC, "Enumeration"), {"name": name})
            for item, value in (items or {"1": 1}).items():
                ET.SubElement(e, _q(SSC, "Item"), {"name": item, "value": str(value)})
    units = _units(system)
    used = {v.unit for comp in system.components.values() for v in _connectors(comp, system) if v.unit != "1"}
    if used:
        uel = ET.SubElement(root, _q(SSD, "Units"))
        for name in sorted(used):
            u = ET.SubElement(uel, _q(SSC, "Unit"), {"name": name})
            ET.SubElement(u, _q(SSC, "BaseUnit"), {k: str(e) for k, e in units.get(name, {}).items()})
    exp = ET.SubElement(
        root,
        _q(SSD, "DefaultExperiment"),
        {"startTime": _number(system.start_time), "stopTime": _number(system.stop_time)},
    )
    notes = ET.SubElement(ET.SubElement(exp, _q(SSD, "Annotations")), _q(SSC, "Annotation"), {"type": ANNOTATION})
    ET.SubElement(
        notes,
        "experiment",
        {
            "step_size": _number(system.step_size),
            "algorithm": system.algorithm,
            "input_approximation": system.input_approximation,
            "record_interval": _number(system.record_interval),
        },
    ).text = json.dumps(
        {
            "record": ["%s.%s" % s for s in system.record_signals],
            "report": {
                k: (list(v) if k == "window" else "%s.%s" % v) for k, v in system.report.items() if k != "periods"
            },
        }
    )
    ET.indent(root)
    return root


def export_ssp(system, out_file):
    """Write an SSP 1.0 archive of the system; returns its path."""
    out_file = Path(out_file)
    out_file.parent.mkdir(parents=True, exist_ok=True)
    sources: dict[Any, str] = {}
    for comp in system.components.values():
        sources.setdefault(comp.fmu, "resources/%s" % comp.fmu.name)
    names: dict[Any, str] = {}
    for fmu, arc in list(sources.items()):  # two different FMUs of one file name get distinct names
        if arc in names.values():
            sources[fmu] = "resources/%s_%d%s" % (fmu.stem, len(names), fmu.suffix)
        names[fmu] = sources[fmu]
    tree = ssd_tree(system, {c.name: sources[c.fmu] for c in system.components.values()})
    with zipfile.ZipFile(out_file, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ET.tostring(tree, encoding="UTF-8", xml_declaration=True))
        for fmu, arc in sources.items():
            z.write(fmu, arc)
    return out_file


def _identifier(name):
    """A component name part as an identifier (letters, digits, _; not starting with a digit)."""
    text = re.sub(r"[^A-Za-z0-9_]", "_", name or "") or "component"
    return "_" + text if text[0].isdigit() else text


#: bytes: the largest FMU an SSP archive may hold (FMUs are read into memory to be checked and written out)
MAX_FMU = 1024 * 1024 * 1024


def _fmu_problem(name, data):
    """Why the master cannot run an FMU given as bytes (check_runnable), or None."""
    import tempfile

    from fmpy import read_model_description

    from ..cosim.introspect import check_archive, check_runnable

    with tempfile.TemporaryDirectory() as d:
        fmu = Path(d) / Path(name).name
        fmu.write_bytes(data)
        try:
            check_archive(fmu)
            md = read_model_description(str(fmu), validate=False)
        except Exception as exc:
            return "it is not an FMU that can be read (%s)" % " ".join(str(exc).split())
        return check_runnable(fmu, md)


def read_ssp(path):
    """(system dict for a YAML file, {archive member: FMU bytes}) of an SSP archive or unpacked SSP folder, checked
    (see ssp_import for what is supported)."""
    from .ssp_import import Archive, _step_size, connections_and_starts, flatten

    archive = Archive(path)
    root, flat = flatten(archive)
    where = archive.where("SystemStructure.ssd")
    fmu_members = [n for n in archive.names if n.lower().endswith(".fmu")]
    missing = {name: flat.sources[name] for name, member in flat.components.items() if not member}
    if missing and not fmu_members:
        fail(
            archive.path,
            "",
            "the archive holds no FMU at all; its SSD refers to %s (some tools' test archives keep "
            "the FMUs apart): put them into the archive" % ", ".join(sorted(set(missing.values()))),
        )
    if not flat.components:
        fail(
            archive.path,
            "",
            "the archive holds no FMU at all, and its systems have no FMU components (only %s): "
            "there is nothing to run"
            % (
                "nested systems, connectors and parameter bindings"
                if len(flat.system_paths) > 1
                else "connectors and parameter bindings"
            ),
        )
    for name, source in missing.items():
        fail(
            where,
            '<Component name="%s">' % name.rsplit(".", 1)[-1],
            "its FMU %r is not in the archive (it holds %s)" % (source, ", ".join(fmu_members)),
        )
    fmus = {member: archive.read(member, MAX_FMU) for member in set(flat.components.values())}
    for name, member in flat.components.items():
        problem = _fmu_problem(member, fmus[member])
        if problem:
            fail(
                where,
                '<Component name="%s" source="%s">' % (name.rsplit(".", 1)[-1], flat.sources[name]),
                "cannot run %s: %s" % (posixpath.basename(member), problem),
            )
    names = {flat_name: ".".join(_identifier(part) for part in flat_name.split(".")) for flat_name in flat.components}
    connections, starts = connections_and_starts(flat)
    components = {names[n]: {"fmu": member, "start": {}} for n, member in flat.components.items()}
    for (_kind, comp, var), value in starts.items():
        components[names[comp]]["start"][var] = value
    conn_list = []
    for (_, a, av), (_, b, bv), factor, offset in connections:
        entry = {"from": "%s.%s" % (names[a], av), "to": "%s.%s" % (names[b], bv)}
        if factor != 1.0 or offset != 0.0:
            entry.update(factor=factor, offset=offset)
        conn_list.append(entry)
    warnings = check_variables(where, components, conn_list, fmus)
    system = root.find("ssd:System", NS)
    doc = {
        "name": system.get("name") or root.get("name") or Path(path).stem,
        "components": components,
        "connections": conn_list,
    }
    exp = root.find("ssd:DefaultExperiment", NS)
    experiment = {}
    if exp is not None:
        for key, attr in (("start_time", "startTime"), ("stop_time", "stopTime")):
            if exp.get(attr) is not None:
                experiment[key] = number(where, describe(exp), exp.get(attr), attr)
    step = _step_size(root, where)
    if step is not None:
        experiment["step_size"] = step
    if "start_time" in experiment and "stop_time" not in experiment:
        experiment["stop_time"] = experiment["start_time"] + 10.0
    ours = (
        exp.find("ssd:Annotations/ssc:Annotation[@type='%s']/experiment" % ANNOTATION, NS) if exp is not None else None
    )
    if ours is not None:
        experiment["algorithm"] = ours.get("algorithm")
        experiment["input_approximation"] = ours.get("input_approximation")
        try:
            extra = json.loads(ours.text or "{}")
        except ValueError as exc:
            fail(where, describe(ours), "the recording and report settings are not JSON (%s)" % exc)
        if not isinstance(extra, dict):
            fail(where, describe(ours), "the recording and report settings are not a JSON object")
        doc["record"] = {
            "interval": number(where, describe(ours), ours.get("record_interval"), "record_interval"),
            "signals": extra.get("record", []),
        }
        if extra.get("report"):
            doc["report"] = extra["report"]
    doc["experiment"] = experiment
    return doc, fmus, warnings
