"""SSP 1.0 archives as other tools write them, read into a system file's contents.

What real archives use is supported: nested systems (flattened; a component keeps its path as
`outer.inner.component`), system connectors (connections through them are followed end to end),
linear transformations on connections (composed along the way), parameter bindings at every level,
inline or in `.ssv` files, with parameter mappings (`.ssm`, inline or as files) and SSP's precedence
(a binding higher in the hierarchy wins), parameter values on system connectors (passed on to the
component variables the connector drives), the step size from OMSimulator's, libcosim's or our own
annotation, sources relative to the SSD (`./resources/X.fmu`). Files are checked against the SSP 1.0
XSDs that fmpy ships; an attribute or element the standard does not allow is refused naming the file
and the element (element order and the version string are let pass: tools differ there).
"""

import posixpath
import re
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from .. import archives
from .common import describe, fail, number

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
SSM = "http://ssp-standard.org/SSP1/SystemStructureParameterMapping"
NS = {"ssd": SSD, "ssc": SSC, "ssv": SSV, "ssm": SSM}
FMU_TYPE = "application/x-fmu-sharedlibrary"
SSD_TYPE = "application/x-ssp-definition"
#: our annotation in DefaultExperiment (ssp.py writes it)
OURS = "org.wec-fmu.experiment"
#: the XSD of each file kind, in fmpy's copy of the SSP 1.0 schemas
SCHEMAS = {
    "ssd": "SystemStructureDescription.xsd",
    "ssv": "SystemStructureParameterValues.xsd",
    "ssm": "SystemStructureParameterMapping.xsd",
}
#: XSD complaints that tools commonly trip over and that change no meaning
TOLERATED = (re.compile(r"attribute 'version': \[facet 'pattern'\]"), re.compile(r"This element is not expected"))
VALUE_KINDS = ("Real", "Integer", "Boolean", "String", "Enumeration", "Binary")
UNSUPPORTED_TRANSFORMATIONS = (
    "BooleanMappingTransformation",
    "IntegerMappingTransformation",
    "EnumerationMappingTransformation",
)


class Archive:
    """The members of an .ssp file (a zip) or of an unpacked SSP folder."""

    def __init__(self, path):
        self.path = Path(path)
        if self.path.is_dir():
            self.names = sorted(
                str(p.relative_to(self.path)).replace("\\", "/") for p in self.path.rglob("*") if p.is_file()
            )
            self._zip = None
        else:
            self._zip = archives.open_zip(self.path, "an .ssp file (a zip of SystemStructure.ssd and the FMUs)")
            why = archives.problem(self._zip)
            if why:
                fail(self.path, "", "refused: %s" % why)
            self.names = [n for n in self._zip.namelist() if not n.endswith("/")]

    def read(self, name, limit=archives.MAX_XML):
        """A member's bytes; one whose size exceeds limit is refused before it is read."""
        if self._zip is not None:
            return archives.read_member(self._zip, name, self.path, limit)
        path = self.path / name
        size = path.stat().st_size
        if size > limit:
            fail(self.where(name), "", "%d bytes, more than the %d allowed for this member" % (size, limit))
        return path.read_bytes()

    def where(self, name):
        """How a member is named in messages: ARCHIVE/member."""
        return "%s/%s" % (self.path, name)


def _schema(kind):
    import fmpy
    from lxml import etree

    return etree.XMLSchema(file=str(Path(fmpy.__file__).parent / "ssp" / "schema" / SCHEMAS[kind]))


def parse_member(archive, name, kind):
    """The member parsed (ElementTree), checked against its SSP XSD; one-line errors naming the member."""
    from lxml import etree

    data = archive.read(name)
    try:
        root = ET.fromstring(data)
    except (ET.ParseError, LookupError) as exc:  # LookupError: an encoding Python does not know
        fail(archive.where(name), "", "malformed XML: %s" % exc)
    try:
        schema = _schema(kind)
        schema.validate(etree.fromstring(data))
    except Exception:  # a schema we cannot load: no check
        return root
    for error in schema.error_log:
        if not any(p.search(error.message) for p in TOLERATED):
            element = error.path.rsplit("/", 1)[-1] if error.path else ""
            fail(
                "%s:%d" % (archive.where(name), error.line),
                re.sub(r"\{[^}]*\}", "", element),
                "not valid SSP 1.0: %s" % re.sub(r"\{[^}]*\}", "", error.message),
            )
    return root


def _local(el):
    return el.tag.split("}")[-1]


class Flattened:
    """The archive's systems flattened: components, connector-to-connector edges, bound parameter values."""

    def __init__(self, archive):
        self.archive = archive
        self.components = {}  # flat name -> archive member of its FMU
        self.sources = {}  # flat name -> the source attribute as written
        self.edges = []  # (from node, to node, factor, offset, element text); nodes: ("c"|"s", path, connector)
        self.bindings = []  # (depth, node, value, element text)
        self.kinds = {}  # system connector node -> kind
        self.system_paths = set()

    # -- structure -------------------------------------------------------------------------
    def system(self, el, prefix, depth, ssd_dir):
        self.system_paths.add(prefix)
        for c in el.findall("ssd:Connectors/ssd:Connector", NS):
            self.kinds[("s", prefix, c.get("name"))] = c.get("kind")
        elements = el.find("ssd:Elements", NS)
        children = {}
        for child in elements if elements is not None else []:
            kind, name = _local(child), child.get("name")
            if kind == "Component":
                ctype = child.get("type", FMU_TYPE)
                if ctype == SSD_TYPE:
                    fail(
                        self.archive.where("SystemStructure.ssd"),
                        describe(child),
                        "a component that is itself an SSD file is not supported; nest it as an <ssd:System>",
                    )
                if ctype != FMU_TYPE:
                    fail(
                        self.archive.where("SystemStructure.ssd"),
                        describe(child),
                        "component type %s is not supported (FMUs only)" % ctype,
                    )
                flat = prefix + name
                self.components[flat] = self._member(child.get("source", ""), ssd_dir)
                self.sources[flat] = child.get("source", "")
                children[name] = ("c", flat)
                self._bindings(child, ("c", flat), depth + 1, ssd_dir)
            elif kind == "System":
                children[name] = ("s", prefix + name + ".")
                self.system(child, prefix + name + ".", depth + 1, ssd_dir)
            elif kind == "SignalDictionaryReference":
                fail(
                    self.archive.where("SystemStructure.ssd"),
                    describe(child),
                    "signal dictionaries are not supported by this importer",
                )
        self._bindings(el, ("s", prefix), depth, ssd_dir)
        for c in el.findall("ssd:Connections/ssd:Connection", NS):
            text = describe(c)
            ends = []
            for element, connector in (
                (c.get("startElement"), c.get("startConnector")),
                (c.get("endElement"), c.get("endConnector")),
            ):
                if not element:
                    ends.append(("s", prefix, connector))
                elif element in children:
                    kind, flat = children[element]
                    ends.append((kind, flat, connector))
                else:
                    fail(self.archive.where("SystemStructure.ssd"), text, "refers to unknown element %r" % element)
            factor, offset = 1.0, 0.0
            for t in c:
                if _local(t) == "LinearTransformation":
                    factor = number(self.archive.where("SystemStructure.ssd"), text, t.get("factor", "1"), "factor")
                    offset = number(self.archive.where("SystemStructure.ssd"), text, t.get("offset", "0"), "offset")
                elif _local(t) in UNSUPPORTED_TRANSFORMATIONS:
                    fail(self.archive.where("SystemStructure.ssd"), text, "%s is not supported" % _local(t))
            self.edges.append((ends[0], ends[1], factor, offset, text))

    def _member(self, source, ssd_dir):
        """The archive member a component's source names: relative to the SSD (./ allowed); else the one member
        of that file name; '' when the archive does not hold it."""
        if "://" in source:
            inner = re.search(r"file=([^&]+)", source)
            source = inner.group(1) if inner else source
        candidate = posixpath.normpath(posixpath.join(ssd_dir, source)) if source else ""
        if candidate in self.archive.names:
            return candidate
        base = posixpath.basename(source)
        same = [n for n in self.archive.names if posixpath.basename(n) == base]
        return same[0] if len(same) == 1 else ""

    # -- parameters --------------------------------------------------------------------------
    def _bindings(self, el, owner, depth, ssd_dir):
        where = self.archive.where("SystemStructure.ssd")
        for binding in el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            text = describe(binding)
            if binding.get("source"):
                member = posixpath.normpath(posixpath.join(ssd_dir, binding.get("source")))
                if member not in self.archive.names:
                    fail(where, text, "its parameter file %r is not in the archive" % binding.get("source"))
                pset = parse_member(self.archive, member, "ssv")
                origin = member
            else:
                pset = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
                origin = "SystemStructure.ssd"
                if pset is None:
                    continue
            values = {}
            for p in pset.findall("ssv:Parameters/ssv:Parameter", NS):
                values[p.get("name")] = _typed(self.archive.where(origin), describe(p), p)
            mapping = self._mapping(binding, ssd_dir)
            prefix = binding.get("prefix", "")
            assigned = {}
            for name, value in values.items():
                if prefix:
                    if not name.startswith(prefix):
                        continue
                    name = name[len(prefix) :]
                for target, factor, offset in mapping.get(name, [(name, 1.0, 0.0)]):
                    if isinstance(value, float):
                        value = factor * value + offset
                    assigned[target] = value
            for target, value in assigned.items():
                self.bindings.append((depth, owner, target, value, text))

    def _mapping(self, binding, ssd_dir):
        """{parameter name: [(target connector, factor, offset)]} of a binding's parameter mapping."""
        node = binding.find("ssd:ParameterMapping", NS)
        if node is None:
            return {}
        if node.get("source"):
            member = posixpath.normpath(posixpath.join(ssd_dir, node.get("source")))
            if member not in self.archive.names:
                fail(
                    self.archive.where("SystemStructure.ssd"),
                    describe(node),
                    "its parameter mapping %r is not in the archive" % node.get("source"),
                )
            root = parse_member(self.archive, member, "ssm")
            origin = member
        else:
            root = node.find("ssm:ParameterMapping", NS)
            origin = "SystemStructure.ssd"
            if root is None:
                return {}
        out: dict[str, Any] = {}
        for entry in root.findall("ssm:MappingEntry", NS):
            if entry.get("source") is None or entry.get("target") is None:
                fail(self.archive.where(origin), describe(entry), "a mapping entry needs a source and a target")
            factor, offset = 1.0, 0.0
            for t in entry:
                if _local(t) == "LinearTransformation":
                    factor = number(self.archive.where(origin), describe(entry), t.get("factor", "1"), "factor")
                    offset = number(self.archive.where(origin), describe(entry), t.get("offset", "0"), "offset")
                elif _local(t) in UNSUPPORTED_TRANSFORMATIONS:
                    fail(self.archive.where(origin), describe(entry), "%s is not supported" % _local(t))
            out.setdefault(entry.get("source"), []).append((entry.get("target"), factor, offset))
        return out

    def resolve(self, owner, name):
        """The node a parameter name bound at `owner` sets: a component's variable, or a system's connector
        (names relative to the owner: 'k' of a component; 'Input', 'comp.k', 'sub.comp.k' of a system)."""
        kind, path = owner
        if kind == "c":
            return ("c", path, name)
        best = None
        for flat in self.components:
            if flat.startswith(path) and name.startswith(flat[len(path) :] + "."):
                if best is None or len(flat) > len(best[1]):
                    best = ("c", flat, name[len(flat) - len(path) + 1 :])
        for sub in self.system_paths:
            if sub != path and sub.startswith(path) and name.startswith(sub[len(path) :]):
                rest = name[len(sub) - len(path) :]
                if "." not in rest and (best is None or len(sub) > len(best[1])):
                    best = ("s", sub, rest)
        return best or ("s", path, name)


def _typed(where, element, node):
    for kind in VALUE_KINDS:
        typed = node.find("ssv:" + kind, NS)
        if typed is None:
            continue
        text = typed.get("value")
        if kind in ("String",):
            return text if text is not None else ""
        if kind == "Binary":
            return text or ""
        if kind == "Enumeration":
            return text
        if kind == "Boolean":
            if str(text).strip().lower() not in ("true", "false", "1", "0"):
                fail(where, element, "Boolean value %r is not true or false" % text)
            return str(text).strip().lower() in ("true", "1")
        value = number(where, element, text)
        if kind == "Integer":
            if value != int(value):
                fail(where, element, "Integer value %r is not a whole number" % text)
            return int(value)
        return value
    fail(where, element, "no value: expected one of %s" % ", ".join("<ssv:%s value=...>" % k for k in VALUE_KINDS))


def _step_size(root, where):
    """The communication step from our annotation, libcosim's (DefaultExperiment) or OMSimulator's (the root
    system's FixedStepMaster), or None."""
    exp = root.find("ssd:DefaultExperiment", NS)
    for annotation in exp.findall("ssd:Annotations/ssc:Annotation", NS) if exp is not None else []:
        for el in annotation.iter():
            if _local(el) == "experiment" and annotation.get("type") == OURS and el.get("step_size"):
                return number(where, describe(el), el.get("step_size"), "step_size")
            if _local(el) == "FixedStepAlgorithm" and el.get("baseStepSize"):
                return number(where, describe(el), el.get("baseStepSize"), "baseStepSize")
    system = root.find("ssd:System", NS)
    for annotation in system.findall("ssd:Annotations/ssc:Annotation", NS):
        for el in annotation.iter():
            if _local(el) == "FixedStepMaster" and el.get("stepSize"):
                return number(where, describe(el), el.get("stepSize"), "stepSize")
    return None


def flatten(archive):
    """(root element, Flattened) of the archive's SystemStructure.ssd."""
    if "SystemStructure.ssd" not in archive.names:
        fail(archive.path, "SystemStructure.ssd", "the archive has no SystemStructure.ssd at its root")
    root = parse_member(archive, "SystemStructure.ssd", "ssd")
    if root.tag != "{%s}SystemStructureDescription" % SSD:
        fail(
            archive.where("SystemStructure.ssd"),
            "",
            "the root element is %s, not ssd:SystemStructureDescription" % root.tag,
        )
    system = root.find("ssd:System", NS)
    if system is None:
        fail(archive.where("SystemStructure.ssd"), "", "no <ssd:System>")
    flat = Flattened(archive)
    flat.system(system, "", 0, "")
    return root, flat


def connections_and_starts(flat):
    """Component-to-component connections (through system connectors, transformations composed) and the start
    values of component variables (bound directly, or through the system connectors that drive them; a binding
    higher in the hierarchy wins)."""
    out_edges: dict[str, Any] = {}
    for a, b, factor, offset, text in flat.edges:
        out_edges.setdefault(a, []).append((b, factor, offset, text))

    def follow(node, factor, offset, seen):
        """The component variables a node drives: [(node, factor, offset)]."""
        found = []
        for b, f, o, _ in out_edges.get(node, []):
            if b in seen:
                continue
            composed = (f * factor, f * offset + o)
            if b[0] == "c":
                found.append((b, *composed))
            else:
                found += follow(b, *composed, seen | {b})
        return found

    connections = []
    for a in sorted({e[0] for e in flat.edges if e[0][0] == "c"}):
        for b, factor, offset in follow(a, 1.0, 0.0, {a}):
            connections.append((a, b, factor, offset))
    # a binding higher in the hierarchy wins (applied last); at one level a value passed on through a connection
    # from a system connector wins over a value bound to the variable itself (the connection drives it)
    assignments = []
    for depth, owner, name, value, _text in flat.bindings:
        node = flat.resolve(owner, name)
        if node[0] == "c":
            assignments.append((-depth, 0, node, value))
        else:
            for target, factor, offset in follow(node, 1.0, 0.0, {node}):
                assignments.append((-depth, 1, target, factor * value + offset if isinstance(value, float) else value))
    starts = {}
    for _, _, target, value in sorted(assignments, key=lambda a: a[:2]):
        starts[target] = value
    return connections, starts
