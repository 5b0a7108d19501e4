"""What an FMU declares, read from its archive before it is loaded: variables (types, units, ranges,
dependencies, array elements), the annotations of ours (event-time output, water), whether this
master can run it here."""

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass
class Variable:
    name: str
    vr: int
    type: str  # the family: 'Real', 'Integer', 'Boolean', 'String', 'Enumeration', 'Binary', 'Clock'
    causality: str
    variability: str
    unit: str
    description: str
    start: object
    depends_on: tuple | None = None  # outputs: the inputs it depends on directly; None: every input (undeclared)
    declared_type: str | None = None  # the name of its type definition, if any ('File': a file path)
    fmi_type: str | None = None  # the FMI type itself: Real, Float64, Float32, Int8 ... UInt64, Boolean, ...
    shape: tuple = ()  # an FMI 3.0 array's dimensions; () for a scalar
    items: dict | None = None  # an Enumeration's items, name -> value
    element: int | None = None  # an element of an array (0-based, row-major): 'y[2]' is element 1 of 'y'
    parent: str | None = None  # the array an element belongs to
    unit_declared: bool = True  # False where the FMU declares no unit (then unit is '1')
    minimum: float | None = None  # the declared min and max (Real and Integer variables), if any
    maximum: float | None = None

    @property
    def size(self):
        """The number of values: 1 for a scalar, the product of the dimensions for an array."""
        n = 1
        for d in self.shape:
            n *= d
        return n

    @property
    def fast(self):
        """Whether the master moves it on its fast path: a scalar FMI 2.0 Real or FMI 3.0 Float64."""
        return self.fmi_type in ("Real", "Float64") and not self.shape and self.element is None


_model_descriptions: dict = {}
#: Annotation (FMI 2.0 VendorAnnotations tool, FMI 3.0 Annotation type) by which an FMU names its event-time output
EVENTS_ANNOTATION = "org.wec-fmu"


_annotations: dict = {}


def fmu_annotations(path, tag):
    """The attributes of every element `tag` in an FMU's org.wec-fmu annotation (FMI 2.0 VendorAnnotations, FMI 3.0
    Annotations), in file order: Events (timeOutput), Water (density, gravity, depth), Note (text), ... The
    model description is read once per version of the file (by its modification time)."""
    import zipfile
    from xml.etree import ElementTree as ET

    key = (str(path), Path(path).stat().st_mtime)
    if key not in _annotations:
        with zipfile.ZipFile(path) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        found = root.findall("VendorAnnotations/Tool[@name='%s']//*" % EVENTS_ANNOTATION)
        found += root.findall("Annotations/Annotation[@type='%s']//*" % EVENTS_ANNOTATION)
        _annotations[key] = [(node.tag, dict(node.attrib)) for node in found]
    return [dict(attributes) for name, attributes in _annotations[key] if name == tag]


def fmu_annotation(path, tag):
    """The attributes of the first element `tag` in an FMU's org.wec-fmu annotation (see fmu_annotations), or None."""
    found = fmu_annotations(path, tag)
    return found[0] if found else None


def data_notes(path: Any) -> list[str]:
    """What the checks and fits of an FMU's BEM data said when it was built (org.wec-fmu Note elements)."""
    return [node.get("text", "") for node in fmu_annotations(path, "Note")]


def exclusive_minimum(path) -> frozenset:
    """The variables whose declared min is not a value they may take (org.wec-fmu ExclusiveMinimum: FMI's min is
    inclusive), by name."""
    return frozenset(
        name for node in fmu_annotations(path, "ExclusiveMinimum") for name in node.get("variables", "").split()
    )


def energy_books(path: Any, variables: Any) -> dict[str, Any] | None:
    """The energy books an FMU declares (org.wec-fmu EnergyBooks: work "output:input ...", stored, dissipated),
    as {"work": [(output, input)], "stored": [...], "dissipated": [...]}, or None (none declared, or naming a
    variable that is not an output in J)."""
    node = fmu_annotation(path, "EnergyBooks")
    if not node:
        return None
    books = {
        "work": [tuple(item.split(":", 1)) for item in node.get("work", "").split() if ":" in item],
        "stored": node.get("stored", "").split(),
        "dissipated": node.get("dissipated", "").split(),
    }
    outputs = [w for w, _ in books["work"]] + books["stored"] + books["dissipated"]
    ok = all(
        name in variables and variables[name].causality == "output" and variables[name].unit == "J" for name in outputs
    ) and all(i in variables and variables[i].causality == "input" for _, i in books["work"])
    return books if ok and outputs else None


def _event_output(path):
    """The output an FMU declares as the time of the first discontinuity in its last step, or None."""
    return (fmu_annotation(path, "Events") or {}).get("timeOutput") or None


def platform_folders(fmi_version):
    """The binaries/ folder names this machine's FMUs use: FMI 2.0's and FMI 3.0's platform names."""
    import platform
    import sys

    machine = platform.machine().lower()
    bits64 = sys.maxsize > 2**32
    system = {"linux": "linux", "darwin": "darwin", "win32": "win"}.get(sys.platform, sys.platform)
    if str(fmi_version).startswith("3"):
        arch = {"amd64": "x86_64", "x86_64": "x86_64", "arm64": "aarch64", "aarch64": "aarch64"}.get(machine, machine)
        return ["%s-%s" % (arch, {"win": "windows"}.get(system, system))]
    return ["%s%s" % (system, "64" if bits64 else "32")]


def fmu_kind(md: Any) -> str:
    """What made an FMU, by its model description's generationTool: "python" (pythonfmu, pythonfmu3: our Python
    FMUs or anyone's), "c" (our C target, orchestrator.ctarget), else "other"."""
    tool = str(md.generationTool or "").lower()
    if tool.startswith("pythonfmu"):
        return "python"
    return "c" if tool.startswith("wec-fmu c target") else "other"


def check_runnable(fmu: Any, md: Any) -> str | None:
    """Why this master cannot run the FMU here (one sentence naming what it has), or None."""
    import zipfile

    version = str(md.fmiVersion)
    if not version.startswith(("2", "3")):
        return "it is an FMI %s FMU; the master runs FMI 2.0 and 3.0" % version
    if md.coSimulation is None:
        kinds = [
            k
            for k, v in (
                ("model exchange", md.modelExchange),
                ("scheduled execution", getattr(md, "scheduledExecution", None)),
            )
            if v is not None
        ]
        if not (version.startswith("2") and md.modelExchange is not None):
            return "it offers %s only; the master runs co-simulation FMUs and FMI 2.0 model exchange" % (
                " and ".join(kinds) or "no interface"
            )
    identifier = (md.coSimulation or md.modelExchange).modelIdentifier
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        if str(md.generationTool or "").lower().startswith("pythonfmu"):
            # pythonfmu's binary loads the slave named by resources/slavemodule.txt, and crashes without it
            if "resources/slavemodule.txt" not in names:
                return (
                    "it was made by pythonfmu but has no resources/slavemodule.txt (its binary would crash "
                    "loading the slave); rebuild it"
                )
            module = z.read("resources/slavemodule.txt")[:200].decode("utf-8", "replace").strip()
            if "resources/%s.py" % module not in names:
                return (
                    "it was made by pythonfmu but its slave resources/%s.py is missing (its binary would crash); "
                    "rebuild it" % module
                )
    platforms = sorted(
        {
            n.split("/")[1]
            for n in names
            if n.startswith("binaries/") and n.count("/") >= 2 and n.split("/")[1] and not n.endswith("/")
        }
    )
    wanted = platform_folders(version)
    suffix = {"linux": ".so", "darwin": ".dylib", "win": ".dll", "windows": ".dll"}
    for folder in wanted:
        ext = next((e for k, e in suffix.items() if folder.endswith(k) or folder.startswith(k)), ".so")
        if "binaries/%s/%s%s" % (folder, identifier, ext) in names:
            return None
    if not platforms:
        return "it has no binaries at all (a source-code FMU: compile it for %s first)" % wanted[0]
    return "it has no binary for this platform, %s (it has: %s)" % (wanted[0], ", ".join(platforms))


def _shape(md_variable, starts):
    """The dimensions of an FMI 3.0 array variable (each a number, or the start of a structural parameter)."""
    shape = []
    for d in md_variable.dimensions or ():
        if d.start is not None:
            shape.append(int(d.start))
        else:
            shape.append(int(float(starts.get(d.valueReference, 0) or 0)))
    return tuple(shape)


def _items(md_variable):
    declared = md_variable.declaredType
    if declared is None or not getattr(declared, "items", None):
        return None
    return {item.name: int(item.value) for item in declared.items}


def _bound(text):
    """A declared min or max as a number (None where absent or not a finite number)."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def read_fmu_variables(path: Any) -> Any:
    """(model description, {name: Variable}) of an FMU, read from its modelDescription.xml. An FMI 3.0 array
    'y' of n values also gives its elements 'y[1]' ... 'y[n]' (1-based, row-major)."""
    from fmpy import read_model_description

    from .types import family

    key = (str(path), Path(path).stat().st_mtime)
    if key not in _model_descriptions:
        check_archive(path)
        md = read_model_description(str(path), validate=False)
        starts = {v.valueReference: v.start for v in md.modelVariables if v.causality == "structuralParameter"}
        variables = {}
        for v in md.modelVariables:
            unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
            var = Variable(
                v.name,
                v.valueReference,
                family(v.type),
                v.causality,
                v.variability,
                unit or "1",
                v.description or "",
                v.start,
                None,
                v.declaredType.name if v.declaredType else None,
                v.type,
                _shape(v, starts),
                _items(v),
                unit_declared=bool(unit),
                minimum=_bound(v.min),
                maximum=_bound(v.max),
            )
            variables[v.name] = var
            if var.shape:
                for k in range(var.size):
                    name = "%s[%d]" % (v.name, k + 1)
                    variables[name] = Variable(
                        name,
                        var.vr,
                        var.type,
                        var.causality,
                        var.variability,
                        var.unit,
                        var.description,
                        None,
                        None,
                        var.declared_type,
                        var.fmi_type,
                        (),
                        var.items,
                        k,
                        v.name,
                        var.unit_declared,
                    )
        for unknown in md.outputs:
            if unknown.dependencies is not None and unknown.variable.name in variables:
                deps = tuple(d.name for d in unknown.dependencies)
                variables[unknown.variable.name].depends_on = deps
                for other in variables.values():
                    if other.parent == unknown.variable.name:
                        other.depends_on = deps
        event = _event_output(path)
        if event is not None and (event not in variables or variables[event].causality != "output"):
            event = None
        _model_descriptions[key] = (md, variables, event)
    return _model_descriptions[key][:2]


def check_archive(path):
    """Refuse, before fmpy reads it, an FMU whose zip is unsafe or unbounded (ValueError saying why)."""
    import zipfile

    from .. import archives

    try:
        z = zipfile.ZipFile(path)
    except zipfile.BadZipFile:
        raise ValueError(
            "not a zip archive (an FMU is a zip of modelDescription.xml, binaries/ and resources/)"
        ) from None
    with z:
        why = archives.problem(z)
        if why:
            raise ValueError("refused: %s" % why)
        try:
            size = z.getinfo("modelDescription.xml").file_size
        except KeyError:
            raise ValueError("it has no modelDescription.xml") from None
        if size > archives.MAX_XML:
            raise ValueError(
                "its modelDescription.xml unpacks to %d bytes, more than the %d allowed" % (size, archives.MAX_XML)
            )


def event_output(path: Any) -> str | None:
    """The event-time output an FMU declares (see EVENTS_ANNOTATION), or None."""
    read_fmu_variables(path)
    return _model_descriptions[(str(path), Path(path).stat().st_mtime)][2]
