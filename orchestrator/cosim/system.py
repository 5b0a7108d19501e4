"""System files: components (FMUs and start values), connections, experiment, recording.

`load_system` checks everything that can be checked without loading an FMU (it reads
only the FMUs' modelDescription.xml) and raises UserError naming the file and line.
"""

import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..keys import system_keys
from ..yamlio import LineDict, LineList, as_document, check_keys, load_yaml, require_mapping, resolved_file, suggest
from .introspect import (
    check_runnable,
    data_notes,
    energy_books,
    event_output,
    exclusive_minimum,
    read_fmu_variables,
)

ALGORITHMS = ("gauss-seidel", "jacobi")
APPROXIMATIONS = ("midpoint", "zoh")
COUPLINGS = ("explicit", "iterative")
EVENTS = ("split", "ignore")
FEEDTHROUGH = ("correct", "none")
#: The experiment's settings: key -> (default, allowed words or None for a number). Each is also an
#: option of `orchestrator run`, `validate` and `export` (--stop-time for stop_time, ...), which wins.
EXPERIMENT = {
    "start_time": (0.0, None),
    "stop_time": (10.0, None),
    "step_size": (1e-3, None),
    "algorithm": ("gauss-seidel", ALGORITHMS),
    "input_approximation": ("midpoint", APPROXIMATIONS),
    "coupling": ("explicit", COUPLINGS),
    "coupling_tolerance": (1e-9, None),
    "max_iterations": (30, None),
    "events": ("split", EVENTS),
    "feedthrough": ("correct", FEEDTHROUGH),
}
#: what each setting does (the documentation's key table)
EXPERIMENT_MEANINGS = {
    "start_time": "the run's start",
    "stop_time": "the run's end",
    "step_size": "the communication step",
    "algorithm": "the master's order: each FMU gets the outputs of those before it in the step, or all from its start",
    "input_approximation": "the inputs over a step: extrapolated to its middle (2nd order) or held",
    "coupling": "iterative: repeat each step from saved FMU states until the coupled values agree",
    "coupling_tolerance": "relative agreement that ends the iterations",
    "max_iterations": "iterations per step at most",
    "events": "split: roll a step back and split it where an FMU reports a discontinuity",
    "feedthrough": "correct: outputs with direct feedthrough read after the FMU has the end-of-step inputs",
}
#: every key of a system file (orchestrator/keys.py)
SYSTEM_KEYS = system_keys(EXPERIMENT, EXPERIMENT_MEANINGS)
TOP_KEYS = SYSTEM_KEYS.keys("top")
EXPERIMENT_KEYS = SYSTEM_KEYS.keys("experiment")
#: load_system's options: the experiment's settings and the record interval over the file's record.interval
OPTIONS = (*EXPERIMENT, "record_interval")
MIN_STEP = 1e-9  # s: a communication step
MAX_STEPS = 1e10  # macro steps of a run
RECORD_KEYS = SYSTEM_KEYS.keys("record")
CONNECTION_KEYS = SYSTEM_KEYS.keys("connection")
REPORT_KEYS = SYSTEM_KEYS.keys("report")


@dataclass
class Component:
    name: str
    fmu: Path
    start: dict[str, Any]
    model_description: Any
    variables: dict[str, Any]  # name -> Variable
    event_output: str | None = None  # output with the time of the first discontinuity in the last step (annotation)
    energy_books: dict[str, Any] | None = None  # the FMU's energy books (introspect.energy_books), or None
    exclusive_min: frozenset[str] = frozenset()  # variables whose declared min they may not take (introspect)

    @property
    def can_save_state(self) -> bool:
        cs = self.model_description.coSimulation
        return bool(cs and cs.canGetAndSetFMUstate)

    def outputs(self) -> list[Any]:
        """The outputs one value each: scalars and the elements of arrays (not the arrays themselves)."""
        return [v for v in self.variables.values() if v.causality == "output" and not v.shape]

    def feedthrough(self, output: str, inputs: list[str]) -> bool:
        """Whether `output` depends directly on any of `inputs` (names; an element stands for its array), as the
        model structure declares."""
        deps = self.variables[output].depends_on
        names = {self.variables[n].parent or n for n in inputs}
        return bool(inputs) and (deps is None or any(name in deps for name in names))


@dataclass
class Connection:
    source: tuple[str, str]  # (component, variable)
    target: tuple[str, str]
    line: int = 0
    factor: float = 1.0  # target = factor * source + offset (a Real target; SSP's linear transformation)
    offset: float = 0.0


@dataclass
class System:
    path: Path
    name: str
    description: str
    components: dict[str, Component]  # name -> Component, in file order
    connections: list[Connection]
    start_time: float
    stop_time: float
    step_size: float
    algorithm: str
    input_approximation: str
    record_interval: float
    record_signals: list[tuple[str, str]]  # [(component, variable)]
    report: dict[str, Any] = field(default_factory=dict)
    coupling: str = "explicit"  # or 'iterative': steps repeated until the coupled values agree
    coupling_tolerance: float = 1e-9  # relative, for 'iterative'
    max_iterations: int = 30  # per step, for 'iterative'
    events: str = "split"  # or 'ignore': steps split at the discontinuities FMUs report
    feedthrough: str = "correct"  # or 'none': outputs read right after doStep, as plain masters do
    warnings: list[str] = field(default_factory=list)  # what validate and run tell before running (units, ...)
    provenance: dict[str, Any] = field(default_factory=dict)  # what it was loaded from: system (file) or document,
    #                                                start_values, fmus, options (load_system's arguments)

    def experiment(self) -> dict[str, Any]:
        """The experiment's settings by key (as in the file's experiment section)."""
        return {key: getattr(self, key) for key in EXPERIMENT}

    @property
    def steps(self) -> int:
        return int(round((self.stop_time - self.start_time) / self.step_size))


def regular_wave_period(components: dict[str, Any]) -> tuple[str, float] | None:
    """(component, period [s]) of the system's one regular wave (an FMU with parameters H and T [s], and no
    spectrum), or None when there is none or more than one."""
    found = []
    for name, comp in components.items():
        v = comp.variables
        if {"H", "T"} <= set(v) and v["T"].causality == "parameter" and v["T"].unit == "s" and "Tp" not in v:
            value = comp.start.get("T", v["T"].start)
            try:
                found.append((name, float(value)))
            except (TypeError, ValueError):
                return None
    return found[0] if len(found) == 1 and math.isfinite(found[0][1]) and found[0][1] > 0 else None


def whole_periods(components: dict[str, Any], report: dict[str, Any], start_time: float, step: float) -> None:
    """In a regular wave, shorten the averaging window at its start to a whole number of wave periods (a mean
    over a fraction of a period is biased by that fraction's share of the oscillating power), the start on a
    step; report["periods"] says so. A window shorter than one period stays as it is."""
    wave = regular_wave_period(components)
    if wave is None:
        return
    name, period = wave
    w0, w1 = report["window"]
    count = math.floor((w1 - w0) / period + 1e-9)
    if count < 1:
        return
    start = w1 - count * period
    start = start_time + math.ceil((start - start_time) / step - 1e-9) * step
    report["window"] = (start, w1)
    report["periods"] = {"component": name, "period_s": period, "count": count}


def _number(path: Any, line: int, where: str, value: Any) -> float:
    """A finite number of a system file, as a float."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UserError(path, line, where, "expected a number, got %r" % (value,))
    try:
        number = float(value)
    except OverflowError:
        raise UserError(path, line, where, "the number is out of range") from None
    if not math.isfinite(number):
        raise UserError(path, line, where, "%r is not a finite number" % number)
    return number


#: A system name: it names the default output folder, results/<name>.
SYSTEM_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]*")  # matched whole (fullmatch: no trailing newline)
#: A component name: identifiers joined by dots (a system nested in an SSP keeps its path: outer.inner.motor).
COMPONENT_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


def split_signal(text: str, components: dict[str, Any]) -> tuple[str, Any]:
    """'component.variable' -> (component, variable): the longest component name the text starts with
    (component names may hold dots, and so may FMI variable names); component None if none does."""
    best = None
    for name in components:
        if text.startswith(name + ".") and (best is None or len(name) > len(best)):
            best = name
    if best is None:
        return (text.split(".", 1)[0] if "." in text else text), None
    return best, text[len(best) + 1 :]


def _check_component_names(path: Any, comps_node: Any) -> None:
    names = list(comps_node)
    for name in names:
        if not isinstance(name, str) or not COMPONENT_NAME.fullmatch(name):
            raise UserError(
                path,
                comps_node.line_of(name),
                "components.%s" % (name,),
                "component name %r is not a name: letters, digits and _ (not starting with a digit), "
                "parts joined by '.'; rename the component" % (name,),
            )
    for name in names:
        for other in names:
            if other != name and other.startswith(name + "."):
                raise UserError(
                    path,
                    comps_node.line_of(other),
                    "components.%s" % other,
                    "'%s' starts with the name of component '%s' and a dot: 'x.y' could not be told "
                    "apart; rename one of them" % (other, name),
                )


def _signal(
    path: Any, line: int, where: str, text: Any, components: dict[str, Any], causalities: Any = None
) -> tuple[str, str]:
    """'component.variable' -> (component, variable), checked against the FMUs."""
    if not isinstance(text, str) or "." not in text:
        raise UserError(path, line, where, "expected 'component.variable', got %r" % (text,))
    comp, var = split_signal(text, components)
    if var is None:
        raise UserError(
            path,
            line,
            where,
            "unknown component '%s'%s; components: %s" % (comp, suggest(comp, components), ", ".join(components)),
        )
    variables = components[comp].variables
    if var not in variables:
        raise UserError(
            path,
            line,
            where,
            "unknown variable '%s' of component '%s' (%s)%s"
            % (var, comp, components[comp].fmu.name, suggest(var, variables)),
        )
    if causalities and variables[var].causality not in causalities:
        raise UserError(
            path,
            line,
            where,
            "'%s' is an %s of %s; expected %s"
            % (text, variables[var].causality, components[comp].fmu.name, " or ".join(causalities)),
        )
    return comp, var


def _check_connection(path: Any, line: int, where: str, node: Any, svar: Any, dvar: Any) -> tuple[float, float, Any]:
    """(factor, offset, warning or None) of a connection: the types must connect (types.can_connect); a unitless
    variable may drive or be driven by any unit, with a warning unless unit_check is false; two different
    declared units need a factor and an offset (target = factor * source + offset, SSP's linear transformation)."""
    from .types import can_connect, family

    if not can_connect(svar.fmi_type, dvar.fmi_type):
        raise UserError(
            path,
            line,
            where,
            "%s is %s, %s is %s: an output of that type cannot drive that input (a "
            "Real takes Real, Integer and Boolean; an Integer takes Integer and Enumeration; the others "
            "their own type)" % (node["from"], svar.fmi_type, node["to"], dvar.fmi_type),
        )
    if (
        svar.type == dvar.type == "Enumeration"
        and svar.declared_type
        and dvar.declared_type
        and (svar.declared_type != dvar.declared_type)
    ):
        raise UserError(
            path,
            line,
            where,
            "%s is an enumeration %s, %s one of %s: connect enumerations of one type"
            % (node["from"], svar.declared_type, node["to"], dvar.declared_type),
        )
    unit_check = node.get("unit_check", True)
    if not isinstance(unit_check, bool):
        raise UserError(path, node.line_of("unit_check"), where + ".unit_check", "expected true or false")
    transformed = "factor" in node or "offset" in node
    factor = _number(path, node.line_of("factor"), where + ".factor", node.get("factor", 1.0))
    offset = _number(path, node.line_of("offset"), where + ".offset", node.get("offset", 0.0))
    if transformed and family(dvar.fmi_type) != "Real":
        raise UserError(
            path, line, where, "factor and offset apply to a Real input; %s is %s" % (node["to"], dvar.fmi_type)
        )
    if not (math.isfinite(factor) and math.isfinite(offset)):
        raise UserError(path, line, where, "factor and offset must be finite numbers")
    warning = None
    if svar.unit != dvar.unit and not transformed:
        if svar.unit_declared and dvar.unit_declared:
            raise UserError(
                path,
                line,
                where,
                "units differ: %s is in %s, %s is in %s; connect variables of one "
                "unit, or give factor and offset (%s = factor x %s + offset)"
                % (node["from"], svar.unit, node["to"], dvar.unit, node["to"], node["from"]),
            )
        if unit_check:
            warning = (
                "%s: %s (%s) drives %s (%s): one declares no unit; taken as is (unit_check: false says "
                "you know)"
                % (
                    where,
                    node["from"],
                    svar.unit if svar.unit_declared else "no unit",
                    node["to"],
                    dvar.unit if dvar.unit_declared else "no unit",
                )
            )
    return factor, offset, warning


def check_start(
    path: Any, line: int, where: str, comp: Any, var: str, value: Any, base: Any = None, from_text: bool = False
) -> Any:
    """The start value `value` of comp.var, checked against the variable's FMI type (types.check_value): a Real
    takes a finite number, an Integer a whole one in its range, a Boolean true or false, an Enumeration a value
    or an item name, a String a text (a file path, where the FMU declares the type File, resolved against base:
    the system file's folder, or the working directory for --set), a Binary hexadecimal bytes, an array a list
    of its size. from_text: the value is text to read by the variable's type (--set, a CSV cell)."""
    from .types import check_value
    from .types import from_text as read_text

    if var not in comp.variables:
        raise UserError(
            path,
            line,
            where,
            "unknown variable '%s' of component '%s' (%s)%s"
            % (var, comp.name, comp.fmu.name, suggest(var, comp.variables)),
        )
    v = comp.variables[var]
    if v.causality not in ("parameter", "input"):
        raise UserError(
            path,
            line,
            where,
            "'%s' is %s %s of %s; only parameters and inputs take start values"
            % (var, "a" if v.causality.startswith(("p", "l", "c")) else "an", v.causality, comp.fmu.name),
        )
    if v.element is not None:
        raise UserError(
            path,
            line,
            where,
            "'%s' is an element of the array %s: give the whole array, a list of %d "
            "values" % (var, v.parent, comp.variables[v.parent].size),
        )
    try:
        if v.shape:
            if from_text and isinstance(value, str):
                value = value.replace(",", " ").replace("[", " ").replace("]", " ").split()
            if not isinstance(value, list) or len(value) != v.size:
                raise ValueError(
                    "%s is an array of %d values %s: give a list of %d"
                    % (var, v.size, "x".join(map(str, v.shape)), v.size)
                )
            return [
                check_value(
                    read_text(x, v.fmi_type, v.items) if isinstance(x, str) and v.type != "String" else x,
                    v.fmi_type,
                    v.items,
                )
                for x in value
            ]
        if from_text and isinstance(value, str) and v.type not in ("String",):
            value = read_text(value, v.fmi_type, v.items)
        value = check_value(value, v.fmi_type, v.items)
    except ValueError as exc:
        raise UserError(path, line, where, "%s: %s" % (var, exc)) from None
    exclusive = var in comp.exclusive_min
    for x in value if isinstance(value, list) else [value]:
        if v.type in ("Real", "Integer") and not isinstance(x, bool):
            if v.minimum is not None and x < v.minimum or v.maximum is not None and x > v.maximum:
                raise UserError(
                    path,
                    line,
                    where,
                    "%s = %r %s is outside the range %s declares for it: [%s, %s]"
                    % (
                        var,
                        x,
                        v.unit,
                        comp.fmu.name,
                        "%g" % v.minimum if v.minimum is not None else "-inf",
                        "%g" % v.maximum if v.maximum is not None else "inf",
                    ),
                )
            if exclusive and v.minimum is not None and x <= v.minimum:
                raise UserError(
                    path,
                    line,
                    where,
                    "%s = %r %s must be above %g (%s declares that it may not be %g)"
                    % (var, x, v.unit, v.minimum, comp.fmu.name, v.minimum),
                )
    if v.type == "String" and v.declared_type == "File" and value:
        file = resolved_file(base or ".", value)
        if file is None:
            raise UserError(path, line, where, "cannot use the path %r (a loop of symbolic links?)" % (value,))
        return str(file)
    return value


def _experiment(path: Any, exp: Any, options: dict[str, Any]) -> tuple[dict[str, Any], dict[str, tuple[Any, int]]]:
    """The experiment settings of the file's section, each overridden by options[key] when not None."""
    values: dict[str, Any] = {}
    places: dict[str, tuple[Any, int]] = {}
    for key, (default, words) in EXPERIMENT.items():
        option = options.pop(key, None)
        if option is not None:
            value, place = option, ("--" + key.replace("_", "-"), 0)
        else:
            value, place = exp.get(key, default), (path, exp.line_of(key) if key in exp else 0)
        where = "experiment." + key
        if words is None:
            value = _number(place[0], place[1], where, value)
            if not math.isfinite(value):
                raise UserError(place[0], place[1], where, "%r is not a finite number" % value)
        elif value not in words:
            raise UserError(
                place[0],
                place[1],
                where,
                "unknown %s '%s'%s; use %s" % (key.replace("_", " "), value, suggest(value, words), " or ".join(words)),
            )
        values[key], places[key] = value, place
    if options:
        raise TypeError("unknown experiment options: %s" % ", ".join(options))
    start, stop, step = values["start_time"], values["stop_time"], values["step_size"]
    if not step > 0:
        raise UserError(*places["step_size"], "experiment.step_size", "step size %g s must be > 0" % step)
    if not stop > start:
        raise UserError(
            *places["stop_time"],
            "experiment.stop_time",
            "stop time %g s must be after the start time %g s" % (stop, start),
        )
    n_steps = (stop - start) / step
    if not (math.isfinite(n_steps) and n_steps <= MAX_STEPS and step >= MIN_STEP):
        raise UserError(
            *places["step_size"],
            "experiment.step_size",
            "%g s from %g s to %g s: give a step of at least %g s and at most %g steps"
            % (step, start, stop, MIN_STEP, MAX_STEPS),
        )
    if abs(n_steps - round(n_steps)) > 1e-6 * max(1.0, n_steps):
        raise UserError(
            *places["step_size"],
            "experiment.step_size",
            "the interval %g s is not a whole number of steps of %g s" % (stop - start, step),
        )
    if not values["coupling_tolerance"] > 0:
        raise UserError(*places["coupling_tolerance"], "experiment.coupling_tolerance", "must be > 0")
    if values["max_iterations"] < 1 or values["max_iterations"] != int(values["max_iterations"]):
        raise UserError(*places["max_iterations"], "experiment.max_iterations", "must be a whole number >= 1")
    values["max_iterations"] = int(values["max_iterations"])
    return values, places


#: the values of load_system's fmu_dir that choose a kind of FMU rather than a folder
FMU_KINDS = ("python", "c")


def c_twin(fmu: Any) -> tuple[Path, Path | None]:
    """(the C FMU built beside a Python FMU, <dir>/c/X.fmu for <dir>/X.fmu and <dir>/c/fmi3/X.fmu for
    <dir>/fmi3/X.fmu, and None; or, when there is none, the FMU itself and the path looked for)."""
    fmu = Path(fmu)
    if fmu.parent.name == "c" or (fmu.parent.name == "fmi3" and fmu.parent.parent.name == "c"):
        return fmu, None  # a C FMU already
    fmi3 = fmu.parent.name == "fmi3"
    twin = fmu.parent.parent / "c" / "fmi3" / fmu.name if fmi3 else fmu.parent / "c" / fmu.name
    return (twin, None) if twin.is_file() else (fmu, twin)


def _first_use(path: Any, node: Any, where: str, fmu: Any, named: bool = False) -> bool:
    """build.build_on_first_use of a component's FMU: whether it is there now; a failed build is the system's
    UserError at the component's fmu entry."""
    from ..build import FirstUseError, build_on_first_use

    try:
        return build_on_first_use(fmu, named=named)
    except FirstUseError as exc:
        raise UserError(
            path,
            node.line_of("fmu"),
            where + ".fmu",
            "%s is built on first use, and its build failed: %s" % (fmu.name, exc),
        ) from None


def load_system(
    source: Any, start_values: Any = None, fmu_dir: Any = None, origin: str = "start_values", **options: Any
) -> "System":
    """Read and check a system: a YAML file, or the same document as a mapping (relative paths in it are
    then taken from the working directory). start_values: {'component.variable': value} over the file's
    start values; a value given as text for a variable that is not a String is read by the variable's
    type (as --set and a cases CSV give them). origin: how errors in start_values name them ('--set').
    options: the experiment settings (EXPERIMENT: stop_time, step_size, algorithm, ...), each overriding
    the file's value when not None. fmu_dir: where to look for an FMU (by its file name) that is not
    where the file says (the shipped systems of a wheel install, whose FMUs `orchestrator build` wrote
    elsewhere), or a kind of FMU (FMU_KINDS): "c" runs each component's C FMU where one is built beside its
    Python FMU (c_twin; where not, the Python FMU, said in the system's warnings), "python" (the default) the FMUs
    the file names."""
    from .types import to_json

    if isinstance(source, Mapping):
        path, doc, base = Path("<dict>"), as_document(source), Path.cwd()
    else:
        path = Path(source)
        doc = load_yaml(path)
        base = path.parent
    provenance = {
        "system": None if isinstance(source, Mapping) else str(path.resolve()),
        "document": json.loads(json.dumps(source, default=str)) if isinstance(source, Mapping) else None,
        "start_values": {k: to_json(v) for k, v in (start_values or {}).items()},
        "fmus": None if fmu_dir is None else str(fmu_dir),
        "options": {k: v for k, v in options.items() if v is not None},
    }
    require_mapping(path, doc, "top level")
    check_keys(path, doc, "top level", TOP_KEYS, required=SYSTEM_KEYS.required("top"))

    comps_node = doc["components"]
    require_mapping(path, comps_node, "components", doc, "components")
    if not comps_node:
        raise UserError(path, doc.line_of("components"), "components", "no components")
    _check_component_names(path, comps_node)
    components, warnings = {}, []
    for name, node in comps_node.items():
        where = "components.%s" % name
        require_mapping(path, node, where, comps_node, name)
        check_keys(path, node, where, SYSTEM_KEYS.keys("component"), required=SYSTEM_KEYS.required("component"))
        try:
            fmu = (base / str(node["fmu"])).resolve()
        except (OSError, ValueError, RuntimeError) as exc:  # a NUL character, a loop of symbolic links
            raise UserError(
                path, node.line_of("fmu"), where + ".fmu", "cannot use the path %r: %s" % (node["fmu"], exc)
            ) from None
        if fmu_dir == "c":
            fmu, missing = c_twin(fmu)
            if missing and _first_use(path, node, where, missing):
                fmu = missing
            elif missing:
                warnings.append(
                    "%s: no C FMU %s (`orchestrator build --target c` builds them): runs the Python FMU"
                    % (name, missing)
                )
        elif fmu_dir not in (None, *FMU_KINDS) and not fmu.is_file():  # (a wheel install's FMUs: in fmu_dir)
            elsewhere = Path(fmu_dir) / fmu.name
            if elsewhere.is_file() or _first_use(path, node, where, elsewhere, named=True):
                fmu = elsewhere.resolve()
        if not fmu.is_file() and fmu_dir in (None, *FMU_KINDS):  # a shipped FMU not built yet: built where it belongs
            _first_use(path, node, where, fmu)
        if not fmu.is_file():
            raise UserError(
                path,
                node.line_of("fmu"),
                where + ".fmu",
                "FMU file '%s' not found (looked for %s%s); run `orchestrator build` or fix the path"
                % (node["fmu"], fmu, " and in %s" % Path(fmu_dir).resolve() if fmu_dir else ""),
            )
        try:
            md, variables = read_fmu_variables(fmu)
        except Exception as exc:  # a zip that is not an FMU
            raise UserError(
                path, node.line_of("fmu"), where + ".fmu", "cannot read FMU '%s': %s" % (fmu, exc)
            ) from None
        problem = check_runnable(fmu, md)
        if problem:
            raise UserError(path, node.line_of("fmu"), where + ".fmu", "cannot run %s: %s" % (fmu.name, problem))
        components[name] = Component(
            name, fmu, {}, md, variables, event_output(fmu), energy_books(fmu, variables), exclusive_minimum(fmu)
        )
        warnings += ["%s (%s): %s" % (name, fmu.name, note) for note in data_notes(fmu)]  # its BEM data's notes
        if md.coSimulation is None:
            from .model_exchange import RELATIVE_TOLERANCE

            warnings.append(
                "%s (%s) offers model exchange only: the master wraps it as co-simulation (CVODE, "
                "relative tolerance %g, events located)" % (name, fmu.name, RELATIVE_TOLERANCE)
            )
        start = node.get("start") or LineDict()
        require_mapping(path, start, where + ".start", node, "start")
        for var, value in start.items():
            components[name].start[var] = check_start(
                path, start.line_of(var), "%s.start.%s" % (where, var), components[name], var, value, base
            )
    for name, value in (start_values or {}).items():
        comp, var = split_signal(str(name), components)
        if var is None:
            raise UserError(origin, 0, name, "unknown component '%s'%s" % (comp, suggest(comp, components)))
        components[comp].start[var] = check_start(
            origin, 0, name, components[comp], var, value, from_text=isinstance(value, str)
        )

    connections: list[Any] = []
    driven: dict[tuple[str, str], tuple[int, int]] = {}
    conn_node = doc.get("connections") or LineList()
    if not isinstance(conn_node, LineList):
        raise UserError(path, doc.line_of("connections"), "connections", "expected a list of {from: a.x, to: b.y}")
    for i, node in enumerate(conn_node):
        where = "connections[%d]" % i
        line = conn_node.line_of(i)
        require_mapping(path, node, where)
        check_keys(path, node, where, CONNECTION_KEYS, required=SYSTEM_KEYS.required("connection"))
        src = _signal(path, node.line_of("from"), where + ".from", node["from"], components, ("output",))
        dst = _signal(path, node.line_of("to"), where + ".to", node["to"], components)
        dvar = components[dst[0]].variables[dst[1]]
        if dvar.causality != "input":
            raise UserError(
                path,
                node.line_of("to"),
                where + ".to",
                "'%s' is an %s, not an input: an output can only drive inputs" % (node["to"], dvar.causality),
            )
        svar = components[src[0]].variables[src[1]]
        if src[0] == dst[0]:
            raise UserError(path, line, where, "a component cannot feed itself")
        factor, offset, warning = _check_connection(path, line, where, node, svar, dvar)
        if warning:
            warnings.append(warning)
        if svar.shape or dvar.shape:
            if svar.size != dvar.size or not (svar.shape and dvar.shape):
                raise UserError(
                    path,
                    line,
                    where,
                    "%s has %d values, %s has %d: connect arrays of one size, or "
                    "element to element (%s[1], ...)" % (node["from"], svar.size, node["to"], dvar.size, node["from"]),
                )
            pairs = [
                ((src[0], "%s[%d]" % (src[1], k + 1)), (dst[0], "%s[%d]" % (dst[1], k + 1))) for k in range(svar.size)
            ]
        else:
            pairs = [(src, dst)]
        for a, b in pairs:
            if (
                b in driven
                or (dvar.shape and (b[0], dvar.name) in driven)
                or (dvar.element is not None and (b[0], dvar.parent) in driven)
            ):
                raise UserError(
                    path,
                    node.line_of("to"),
                    where + ".to",
                    "input '%s' is already driven by "
                    "connections[%d] (line %d); an input takes one source"
                    % (node["to"], *driven.get(b, driven.get((b[0], dvar.parent or dvar.name), (0, 0)))),
                )
            driven[b] = (i, line)
            connections.append(Connection(a, b, line, factor, offset))

    exp = doc.get("experiment") or LineDict()
    require_mapping(path, exp, "experiment", doc, "experiment")
    check_keys(path, exp, "experiment", EXPERIMENT_KEYS)
    record_interval = options.get("record_interval")  # over the file's record.interval
    experiment, places = _experiment(path, exp, {k: v for k, v in options.items() if k != "record_interval"})
    start_time, stop, step = experiment["start_time"], experiment["stop_time"], experiment["step_size"]
    if experiment["coupling"] == "iterative":
        unable = [c.name for c in components.values() if not c.can_save_state]
        if unable:
            raise UserError(
                *places["coupling"],
                "experiment.coupling",
                "iterative coupling repeats steps from saved FMU states, and %s cannot save its state "
                "(its model description has no canGetAndSetFMUstate); use coupling explicit"
                % ", ".join("'%s' (%s)" % (n, components[n].fmu.name) for n in unable),
            )

    rec = doc.get("record") or LineDict()
    require_mapping(path, rec, "record", doc, "record")
    check_keys(path, rec, "record", RECORD_KEYS)
    if record_interval is not None:
        place: tuple[Any, int, str] = ("--record-interval", 0, "record_interval")
    else:
        place = (path, rec.line_of("interval"), "record.interval")
    interval = _number(*place, rec.get("interval", step) if record_interval is None else record_interval)
    if interval < step * (1 - 1e-9):
        raise UserError(*place, "interval %g s is shorter than the step %g s" % (interval, step))
    if abs(interval / step - round(interval / step)) > 1e-6 * max(1.0, interval / step):
        raise UserError(
            *place,
            "interval %g s is not a whole number of steps of %g s (rows fall on steps); give a multiple of the step"
            "%s"
            % (
                interval,
                step,
                "" if record_interval is not None else " (or --record-interval S, API record_interval=S)",
            ),
        )
    if "signals" in rec:
        sig_node = rec["signals"]
        if not isinstance(sig_node, LineList):
            raise UserError(path, rec.line_of("signals"), "record.signals", "expected a list of component.variable")
        signals: list[tuple[str, str]] = []
        for i, text in enumerate(sig_node):
            comp, var = _signal(path, sig_node.line_of(i), "record.signals[%d]" % i, text, components)
            v = components[comp].variables[var]
            if v.type == "Clock":
                raise UserError(
                    path,
                    sig_node.line_of(i),
                    "record.signals[%d]" % i,
                    "%s is a Clock: a clock has no value to record" % text,
                )
            signals += [(comp, "%s[%d]" % (var, k + 1)) for k in range(v.size)] if v.shape else [(comp, var)]
    else:
        signals = [(c.name, v.name) for c in components.values() for v in c.outputs() if v.type != "Clock"]

    rep = doc.get("report") or LineDict()
    require_mapping(path, rep, "report", doc, "report")
    check_keys(path, rep, "report", REPORT_KEYS)
    report: dict[str, Any] = {}
    for key in ("power", "energy", "displacement", "contacts"):
        if key in rep:
            report[key] = _signal(path, rep.line_of(key), "report." + key, rep[key], components)
            if key != "contacts" and not components[report[key][0]].variables[report[key][1]].fast:
                raise UserError(
                    path,
                    rep.line_of(key),
                    "report." + key,
                    "%s is %s: the report reads a scalar Real "
                    "(Float64) output" % (rep[key], components[report[key][0]].variables[report[key][1]].fmi_type),
                )
    if "window" in rep:
        w = rep["window"]
        if not isinstance(w, list) or len(w) != 2:
            raise UserError(path, rep.line_of("window"), "report.window", "expected [t_start, t_end] in s")
        w0, w1 = (_number(path, rep.line_of("window"), "report.window", x) for x in w)
        if not w0 < w1:
            raise UserError(
                path,
                rep.line_of("window"),
                "report.window",
                "window [%g, %g] s: give [t_start, t_end], t_start < t_end" % (w0, w1),
            )
        if "power" not in report and "energy" not in report:
            raise UserError(
                path,
                rep.line_of("window"),
                "report.window",
                "a window averages a power: give report.power (or report.energy) too",
            )
        if options.get("stop_time") is not None and w1 != stop:  # --stop-time moves the window: say so
            moved = (w0, stop) if w0 < stop else (start_time + 0.5 * (stop - start_time), stop)
            warnings.append(
                "report.window [%g, %g] s moved to [%g, %g] s by --stop-time %g s (%s)"
                % (
                    w0,
                    w1,
                    moved[0],
                    moved[1],
                    stop,
                    "its start to the new end" if w0 < stop else "the run's second half",
                )
            )
            w0, w1 = moved
        if not (start_time <= w0 < w1):
            raise UserError(
                path,
                rep.line_of("window"),
                "report.window",
                "window [%g, %g] s must lie inside the run [%g, %g] s" % (w0, w1, start_time, stop),
            )
        report["window"] = (w0, w1)
    elif "power" in report:
        report["window"] = (start_time + 0.5 * (stop - start_time), stop)
    if "window" in report:
        whole_periods(components, report, start_time, step)

    name = doc.get("name", "system" if isinstance(source, Mapping) else path.stem)
    if not isinstance(name, str) or not SYSTEM_NAME.fullmatch(name):
        raise UserError(
            path,
            doc.line_of("name") if "name" in doc else 0,
            "name",
            "system name %r is not a name (letters, digits, _ and -): it names the output folder "
            "results/<name>; rename the system" % (name,),
        )
    system = System(
        path,
        name,
        str(doc.get("description", "")),
        components,
        connections,
        start_time,
        stop,
        step,
        experiment["algorithm"],
        experiment["input_approximation"],
        interval,
        signals,
        report,
        experiment["coupling"],
        experiment["coupling_tolerance"],
        experiment["max_iterations"],
        experiment["events"],
        experiment["feedthrough"],
        warnings,
        provenance,
    )
    from .stepguard import step_warnings

    system.warnings += step_warnings(system)  # a PTO that will diverge at this step: the largest step that will not
    return system
