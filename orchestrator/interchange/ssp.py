"""SSP 1.0 archives: export (SystemStructure.ssd, the FMUs under resources/, start values as inline
parameter sets) and import back into a system file's contents.
"""
import json
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from .common import VALUE_TYPES, check_variables, describe, fail, number, read_typed, typed_value

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
NS = {"ssd": SSD, "ssc": SSC, "ssv": SSV}
FMU_TYPE = "application/x-fmu-sharedlibrary"
#: our annotation in DefaultExperiment: the step, the algorithm and what to record (SSP has no place for them)
ANNOTATION = "org.wec-fmu.experiment"
_SI = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")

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
        if v.name in used and v.causality in ("input", "output", "parameter"):
            out.append(v)
    return out


def ssd_tree(system, fmu_paths):
    """The SystemStructure.ssd of a system; fmu_paths: component -> path of its FMU in the archive."""
    root = ET.Element(_q(SSD, "SystemStructureDescription"), {"version": "1.0", "name": system.name})
    sysel = ET.SubElement(root, _q(SSD, "System"), {"name": system.name})
    elements = ET.SubElement(sysel, _q(SSD, "Elements"))
    for comp in system.components.values():
        el = ET.SubElement(elements, _q(SSD, "Component"), {"name": comp.name, "source": fmu_paths[comp.name],
                                                              "type": FMU_TYPE})
        conns = ET.SubElement(el, _q(SSD, "Connectors"))
        for v in _connectors(comp, system):
            c = ET.SubElement(conns, _q(SSD, "Connector"), {"name": v.name, "kind": v.causality})
            if v.type == "Real":
                attrs = {"unit": v.unit} if v.unit and v.unit != "1" else {}
                ET.SubElement(c, _q(SSC, "Real"), attrs)
            else:
                ET.SubElement(c, _q(SSC, v.type if v.type in VALUE_TYPES else "Real"))
        if comp.start:
            bindings = ET.SubElement(el, _q(SSD, "ParameterBindings"))
            binding = ET.SubElement(bindings, _q(SSD, "ParameterBinding"))
            values = ET.SubElement(binding, _q(SSD, "ParameterValues"))
            pset = ET.SubElement(values, _q(SSV, "ParameterSet"), {"version": "1.0", "name": comp.name})
            params = ET.SubElement(pset, _q(SSV, "Parameters"))
            for name, value in comp.start.items():
                p = ET.SubElement(params, _q(SSV, "Parameter"), {"name": name})
                kind, text = typed_value(comp.variables[name].type, value)
                ET.SubElement(p, _q(SSV, kind), {"value": text})
    connections = ET.SubElement(sysel, _q(SSD, "Connections"))
    for c in system.connections:
        ET.SubElement(connections, _q(SSD, "Connection"), {"startElement": c.source[0], "startConnector": c.source[1],
                                                           "endElement": c.target[0], "endConnector": c.target[1]})
    units = _units(system)
    used = {v.unit for comp in system.components.values() for v in _connectors(comp, system) if v.unit != "1"}
    if used:
        uel = ET.SubElement(root, _q(SSD, "Units"))
        for name in sorted(used):
            u = ET.SubElement(uel, _q(SSC, "Unit"), {"name": name})
            ET.SubElement(u, _q(SSC, "BaseUnit"), {k: str(e) for k, e in units.get(name, {}).items()})
    exp = ET.SubElement(root, _q(SSD, "DefaultExperiment"), {"startTime": _number(system.start_time),
                                                              "stopTime": _number(system.stop_time)})
    notes = ET.SubElement(ET.SubElement(exp, _q(SSD, "Annotations")), _q(SSC, "Annotation"), {"type": ANNOTATION})
    ET.SubElement(notes, "experiment", {"step_size": _number(system.step_size), "algorithm": system.algorithm,
                                         "input_approximation": system.input_approximation,
                                         "record_interval": _number(system.record_interval)}).text = json.dumps(
        {"record": ["%s.%s" % s for s in system.record_signals],
         "report": {k: (list(v) if k == "window" else "%s.%s" % v) for k, v in system.report.items()}})
    ET.indent(root)
    return root


def export_ssp(system, out_file):
    """Write an SSP 1.0 archive of the system; returns its path."""
    out_file = Path(out_file)
    out_file.parent.mkdir(parents=True, exist_ok=True)
    sources = {}
    for comp in system.components.values():
        sources.setdefault(comp.fmu, "resources/%s" % comp.fmu.name)
    names = {}
    for fmu, arc in list(sources.items()):   # two different FMUs of one file name get distinct names
        if arc in names.values():
            sources[fmu] = "resources/%s_%d%s" % (fmu.stem, len(names), fmu.suffix)
        names[fmu] = sources[fmu]
    tree = ssd_tree(system, {c.name: sources[c.fmu] for c in system.components.values()})
    with zipfile.ZipFile(out_file, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ET.tostring(tree, encoding="UTF-8", xml_declaration=True))
        for fmu, arc in sources.items():
            z.write(fmu, arc)
    return out_file


def read_ssp(path):
    """(system dict for a YAML file, {archive path: FMU bytes}) of an SSP archive, checked."""
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
            if "SystemStructure.ssd" not in names:
                fail(path, "SystemStructure.ssd", "the archive has no SystemStructure.ssd")
            root = ET.fromstring(z.read("SystemStructure.ssd"))
            fmus = {n: z.read(n) for n in names if n.lower().endswith(".fmu")}
    except zipfile.BadZipFile:
        fail(path, "", "not a zip archive (an .ssp file is a zip of SystemStructure.ssd and the FMUs)")
    except ET.ParseError as exc:
        fail(path, "SystemStructure.ssd", "malformed XML: %s" % exc)
    if root.tag != _q(SSD, "SystemStructureDescription"):
        fail(path, "SystemStructure.ssd", "the root element is %s, not ssd:SystemStructureDescription" % root.tag)
    system = root.find("ssd:System", NS)
    if system is None:
        fail(path, "SystemStructure.ssd", "no <ssd:System>")
    for el in system.iter():
        tag = el.tag.split("}")[-1]
        if tag in ("SignalDictionaries", "SignalDictionary", "LinearTransformation", "BooleanMappingTransformation",
                   "IntegerMappingTransformation", "EnumerationMappingTransformation", "ParameterMapping"):
            fail(path, describe(el), "%s is not supported by this importer" % tag)
    components = {}
    elements = system.find("ssd:Elements", NS)
    for el in (elements if elements is not None else []):
        if el.tag != _q(SSD, "Component"):
            fail(path, describe(el), "only FMU components are supported (no nested systems or signal dictionaries)")
        if el.get("type", FMU_TYPE) != FMU_TYPE:
            fail(path, describe(el), "component type %s is not supported" % el.get("type"))
        source = el.get("source", "")
        if source not in fmus:
            fail(path, describe(el), "its FMU %r is not in the archive" % source)
        start = {}
        for binding in el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            if binding.get("source"):
                fail(path, describe(binding), "parameter files (source=...) are not supported; inline the values")
            for p in binding.findall("ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
                start[p.get("name")] = read_typed(path, describe(p), p, lambda node, kind: node.find("ssv:" + kind, NS))
        components[el.get("name")] = {"fmu": source, "start": start}
    connections = []
    for c in system.findall("ssd:Connections/ssd:Connection", NS):
        if c.find("ssc:LinearTransformation", NS) is not None or c.find("ssd:LinearTransformation", NS) is not None:
            fail(path, describe(c), "connections with transformations are not supported")
        a, b = c.get("startElement"), c.get("endElement")
        if a is None or b is None:
            fail(path, describe(c), "connections to the system's own connectors are not supported")
        for name in (a, b):
            if name not in components:
                fail(path, describe(c), "refers to unknown component %r" % name)
        connections.append({"from": "%s.%s" % (a, c.get("startConnector")), "to": "%s.%s" % (b, c.get("endConnector"))})
    check_variables(path, components, connections, fmus)
    doc = {"name": system.get("name") or root.get("name") or path.stem, "components": components,
           "connections": connections}
    exp = root.find("ssd:DefaultExperiment", NS)
    experiment = {}
    if exp is not None:
        for key, attr in (("start_time", "startTime"), ("stop_time", "stopTime")):
            if exp.get(attr) is not None:
                experiment[key] = number(path, describe(exp), exp.get(attr), attr)
        ours = exp.find("ssd:Annotations/ssc:Annotation[@type='%s']/experiment" % ANNOTATION, NS)
        if ours is not None:
            experiment["step_size"] = number(path, describe(ours), ours.get("step_size"), "step_size")
            experiment["algorithm"] = ours.get("algorithm")
            experiment["input_approximation"] = ours.get("input_approximation")
            try:
                extra = json.loads(ours.text or "{}")
            except ValueError as exc:
                fail(path, describe(ours), "the recording and report settings are not JSON (%s)" % exc)
            if not isinstance(extra, dict):
                fail(path, describe(ours), "the recording and report settings are not a JSON object")
            doc["record"] = {"interval": number(path, describe(ours), ours.get("record_interval"), "record_interval"),
                             "signals": extra.get("record", [])}
            if extra.get("report"):
                doc["report"] = extra["report"]
    doc["experiment"] = experiment
    return doc, fmus
