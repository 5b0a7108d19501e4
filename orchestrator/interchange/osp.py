"""Open Simulation Platform configurations: OspSystemStructure.xml beside copies of the FMUs."""

import shutil
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from .common import check_variables, fail, number, read_typed, typed_value

OSP = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"


def _q(ns, tag):
    return "{%s}%s" % (ns, tag)


def _number(x):
    return repr(float(x))


def export_osp(system, out_dir):
    """Write an OSP configuration (OspSystemStructure.xml and the FMUs) into out_dir."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    root = ET.Element("OspSystemStructure", {"xmlns": OSP, "version": "0.1"})
    ET.SubElement(root, "StartTime").text = _number(system.start_time)
    ET.SubElement(root, "BaseStepSize").text = _number(system.step_size)
    ET.SubElement(root, "Algorithm").text = "fixedStep"
    sims = ET.SubElement(root, "Simulators")
    for comp in system.components.values():
        shutil.copy2(comp.fmu, out_dir / comp.fmu.name)
        sim = ET.SubElement(
            sims, "Simulator", {"name": comp.name, "source": comp.fmu.name, "stepSize": _number(system.step_size)}
        )
        if comp.start:
            init = ET.SubElement(sim, "InitialValues")
            for name, value in comp.start.items():
                iv = ET.SubElement(init, "InitialValue", {"variable": name})
                kind, text = typed_value(comp.variables[name].type, value)
                ET.SubElement(iv, kind, {"value": text})
    conns = ET.SubElement(root, "Connections")
    for c in system.connections:
        vc = ET.SubElement(conns, "VariableConnection")
        ET.SubElement(vc, "Variable", {"simulator": c.source[0], "name": c.source[1]})
        ET.SubElement(vc, "Variable", {"simulator": c.target[0], "name": c.target[1]})
    ET.indent(root)
    path = out_dir / "OspSystemStructure.xml"
    ET.ElementTree(root).write(path, encoding="UTF-8", xml_declaration=True)
    return path


def read_osp(path):
    """(system dict, {file name: FMU bytes}) of an OSP configuration (a folder or its XML file)."""
    path = Path(path)
    xml = path / "OspSystemStructure.xml" if path.is_dir() else path
    if not xml.is_file():
        fail(xml, "", "no OspSystemStructure.xml here")
    from ..archives import MAX_XML
    from ..yamlio import read_text

    try:
        root = ET.fromstring(read_text(xml, MAX_XML))
    except ET.ParseError as exc:
        fail(xml, "", "malformed XML: %s" % exc)
    ns = {"o": OSP}
    if root.tag != _q(OSP, "OspSystemStructure"):
        fail(xml, root.tag, "the root element is not OspSystemStructure (namespace %s)" % OSP)
    for tag in ("Functions", "SignalConnection", "VariableGroupConnection", "SignalGroupConnection"):
        el = root.find(".//o:%s" % tag, ns)
        if el is not None:
            fail(xml, "<%s>" % tag, "%s is not supported by this importer" % tag)
    components, fmus = {}, {}
    for sim in root.findall("o:Simulators/o:Simulator", ns):
        source = sim.get("source", "")
        where = '<Simulator name="%s" source="%s">' % (sim.get("name"), source)
        if sim.get("name") in components:
            fail(xml, where, "a second simulator named %r: each simulator needs a name of its own" % sim.get("name"))
        if Path(source).is_absolute() or ".." in Path(source).parts or not source:
            fail(xml, where, "the source must be an FMU file inside the configuration's folder")
        fmu = xml.parent / source
        if not fmu.is_file():
            fail(xml, where, "the FMU %s is missing" % fmu)
        if not zipfile.is_zipfile(fmu):
            fail(xml, where, "%s is not an FMU (an FMU is a zip archive)" % source)
        from .ssp import MAX_FMU

        if fmu.stat().st_size > MAX_FMU:
            fail(
                xml,
                '<Simulator name="%s" source="%s">' % (sim.get("name"), source),
                "the FMU has more than the %d bytes allowed" % MAX_FMU,
            )
        fmus[source] = fmu.read_bytes()
        start = {}
        for iv in sim.findall("o:InitialValues/o:InitialValue", ns):
            if not iv.get("variable"):
                fail(xml, '<Simulator name="%s"> <InitialValue>' % sim.get("name"), "has no variable attribute")
            start[iv.get("variable")] = read_typed(
                xml,
                '<InitialValue variable="%s">' % iv.get("variable"),
                iv,
                lambda node, kind: node.find("o:" + kind, ns),
            )
        components[sim.get("name")] = {"fmu": source, "start": start}
    connections = []
    for vc in root.findall("o:Connections/o:VariableConnection", ns):
        ends = vc.findall("o:Variable", ns)
        if len(ends) != 2:
            fail(xml, "<VariableConnection>", "a variable connection has two <Variable> ends")
        for e in ends:
            if e.get("simulator") not in components:
                fail(
                    xml,
                    '<Variable simulator="%s" name="%s">' % (e.get("simulator"), e.get("name")),
                    "refers to unknown simulator %r" % e.get("simulator"),
                )
        connections.append(
            {
                "from": "%s.%s" % (ends[0].get("simulator"), ends[0].get("name")),
                "to": "%s.%s" % (ends[1].get("simulator"), ends[1].get("name")),
            }
        )
    warnings = check_variables(xml, components, connections, fmus, "<VariableConnection>")
    experiment = {"algorithm": "jacobi", "input_approximation": "zoh"}  # what OSP's fixedStep does
    for key, tag in (("start_time", "StartTime"), ("step_size", "BaseStepSize")):
        el = root.find("o:%s" % tag, ns)
        if el is not None:
            experiment[key] = number(xml, "<%s>" % tag, el.text and el.text.strip(), "%s (seconds)" % tag)
    return (
        {
            "name": xml.parent.name,
            "components": components,
            "connections": connections,
            "experiment": experiment,
        },
        fmus,
        warnings,
    )
