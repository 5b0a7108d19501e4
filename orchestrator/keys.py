"""The keys of the YAML files (system, chain, body, sweep and mooring files; the device file's are in
devices/keys.py), each with its unit, its default and what it means: one table a file format, where its checks take
the keys from and the documentation its table (`KeyTable.markdown`, written into the site by docs/hooks.py)."""

from __future__ import annotations

from typing import Any, NamedTuple

REQUIRED = "required"


class Key(NamedTuple):
    section: str  # where in the file: 'top', or a section's name
    name: str
    unit: str  # SI; '' for a name, a word or a switch
    default: Any  # REQUIRED, or the value taken without it (None: none; a sentence for the documentation)
    meaning: str


def _shown(value: Any) -> str:
    """A default as the table shows it: YAML's words for values, sentences as they are."""
    if value == REQUIRED:
        return "**required**"
    if value is None or value == "" or value == {} or value == []:
        return ""
    if isinstance(value, bool):
        return "`%s`" % str(value).lower()
    if isinstance(value, (int, float, list)) or (isinstance(value, str) and " " not in value):
        return "`%s`" % (value,)
    return str(value)


def _cell(text: str) -> str:
    """A table cell's text: '|' escaped, and '<' '>' outside code spans (a <name> is no HTML tag)."""
    parts = text.replace("|", "\\|").split("`")
    return "`".join(p if k % 2 else p.replace("<", "&lt;").replace(">", "&gt;") for k, p in enumerate(parts))


class KeyTable:
    """A file format's keys; titles: how the table names each section (in the order it shows them)."""

    def __init__(self, keys: list[Key], titles: dict[str, str]):
        self.rows = keys
        self.titles = titles

    def keys(self, section: str) -> set[str]:
        """The keys a section may have."""
        return {k.name for k in self.rows if k.section == section}

    def required(self, section: str) -> tuple[str, ...]:
        """The keys a section must have."""
        return tuple(k.name for k in self.rows if k.section == section and k.default == REQUIRED)

    def default(self, section: str, name: str) -> Any:
        """The default of a key (a number, a word or a sentence for the documentation)."""
        return next(k.default for k in self.rows if k.section == section and k.name == name)

    def markdown(self) -> str:
        """The documentation's table of the keys (markdown)."""
        rows = ["| section | key | unit | default | meaning |", "|---|---|---|---|---|"]
        for k in sorted(self.rows, key=lambda k: list(self.titles).index(k.section)):
            cells = (self.titles[k.section], "`%s`" % k.name, k.unit, _shown(k.default), k.meaning)
            rows.append("| %s |" % " | ".join(_cell(cell) for cell in cells))
        return "\n".join(rows)


def _experiment_keys(experiment: dict[str, tuple[Any, Any]], meanings: dict[str, str]) -> list[Key]:
    """The experiment's keys, from the settings' one definition (cosim.system.EXPERIMENT: key -> (default, words))."""
    return [
        Key(
            "experiment",
            name,
            "s" if name.endswith("_time") or name == "step_size" else "",
            default,
            meanings[name] + (": %s" % ", ".join(words) if words else ""),
        )
        for name, (default, words) in experiment.items()
    ]


def system_keys(experiment: dict[str, tuple[Any, Any]], meanings: dict[str, str]) -> KeyTable:
    """A system file's keys (cosim.system.load_system), its experiment's from the settings' definition."""
    keys = [
        Key("top", "name", "", "the file's name", "the system's name (results/<name>/ by default)"),
        Key("top", "description", "", "", "one line, into summary.json"),
        Key("top", "components", "", REQUIRED, "name: an FMU and its start values, one entry a component"),
        Key("top", "connections", "", [], "a list: an output into an input"),
        Key("top", "experiment", "", {}, "the master's settings (each also an option of `orchestrator run`)"),
        Key("top", "record", "", {}, "what goes into results.csv"),
        Key("top", "report", "", {}, "what summary.json computes: the mean power, the largest displacement"),
        Key("component", "fmu", "", REQUIRED, "the FMU's path, relative to the system file (or an SSP's)"),
        Key(
            "component", "start", "SI", {}, "{variable: value}: start values over the FMU's (a number, a bool, a text)"
        ),
        Key("connection", "from", "", REQUIRED, "component.variable: an output"),
        Key("connection", "to", "", REQUIRED, "component.variable: an input (an input takes one source)"),
        Key("connection", "unit_check", "", True, "false: connect variables of different units"),
        Key("connection", "factor", "", 1.0, "the input is factor x output + offset"),
        Key("connection", "offset", "the input's", 0.0, "the input is factor x output + offset"),
        *_experiment_keys(experiment, meanings),
        Key("record", "interval", "s", "the step", "time between recorded rows (a multiple of the step)"),
        Key("record", "signals", "", "every output", "component.variable list, the CSV's columns in that order"),
        Key("report", "power", "", None, "component.variable [W] whose mean over the window is mean_power_W"),
        Key("report", "energy", "", None, "component.variable [J]: the mean power from its change over the window"),
        Key("report", "window", "s", "the run's second half", "[start, end] of the averaging"),
        Key("report", "displacement", "", None, "component.variable whose largest magnitude is reported"),
        Key("report", "contacts", "", None, "component.variable counting end-stop contacts"),
    ]
    titles = {
        "top": "top level",
        "component": "components.<name>",
        "connection": "connections[]",
        "experiment": "experiment",
        "record": "record",
        "report": "report",
    }
    return KeyTable(keys, titles)


CHAIN = KeyTable(
    [
        Key("top", "name", "", REQUIRED, "the FMU's name (letters, digits, _)"),
        Key("top", "description", "", "", "one line, into the FMU's description"),
        Key("top", "gravity", "m/s2", [0, 0, -9.81], "[x, y, z] in the base frame"),
        Key("top", "parameters", "", {}, "name: a parameter of the FMU (formulas below may use it)"),
        Key("top", "joints", "", REQUIRED, "the chain's joints, base first: one Denavit-Hartenberg row each"),
        Key("top", "bodies", "", REQUIRED, "the masses the links carry"),
        Key("top", "inputs", "", REQUIRED, "name: a force or torque input and the joint it acts on"),
        Key("parameter", "start", "its unit", REQUIRED, "the start value (a number)"),
        Key("parameter", "unit", "", REQUIRED, "its SI unit (kg, m, N/m, N.s/m, kg.m2 ...)"),
        Key("parameter", "description", "", REQUIRED, "what it is, into the FMU's model description"),
        Key("parameter", "min", "its unit", None, "the smallest value the FMU takes"),
        Key("parameter", "max", "its unit", None, "the largest value the FMU takes"),
        Key("parameter", "exclusive_min", "", False, "true: the minimum itself is refused (a mass > 0)"),
        Key("joint", "name", "", REQUIRED, "the joint variable's name: the FMU's position output"),
        Key("joint", "type", "", REQUIRED, "revolute (q is theta) or prismatic (q is d)"),
        Key(
            "joint",
            "dh",
            "m, rad",
            REQUIRED,
            "{theta, d, a, alpha}: the DH row, q for the joint's variable; "
            "formulas of the parameters, angles in rad or with deg",
        ),
        Key("joint", "rate", "", REQUIRED, "the rate output's name"),
        Key("joint", "acceleration", "", "<name>_ddot", "the acceleration output's name"),
        Key(
            "joint",
            "start",
            "",
            "<name>0, <rate>0",
            "{position, rate}: the names of the start parameters (made parameters of start 0 unless declared)",
        ),
        Key("joint", "stiffness", "", 0, "a parameter's name or a number: a spring on the joint"),
        Key("joint", "damping", "", 0, "a parameter's name or a number: a damper on the joint"),
        Key("joint", "limit", "", None, "a parameter's name: |q| <= limit, an inelastic end stop"),
        Key("joint", "description", "", "joint <name> (<type>)", "what the joint's variable is"),
        Key("body", "name", "", REQUIRED, "the body's name"),
        Key("body", "link", "", REQUIRED, "the joint whose link carries it"),
        Key("body", "mass", "kg", REQUIRED, "a formula of the parameters"),
        Key("body", "buoyancy", "kg", 0, "a mass whose weight the water carries (static buoyancy)"),
        Key("body", "centre", "m", [0, 0, 0], "its centre of mass in the link's frame"),
        Key("body", "inertia", "kg.m2", 0, "its inertia about its centre: a number or a 3 x 3 matrix"),
        Key("input", "joint", "", REQUIRED, "the joint it acts on"),
        Key("input", "gain", "", 1.0, "the generalized force is gain x input (-1: a reaction that opposes q)"),
        Key("input", "unit", "", "N or N.m by the joint", "its SI unit"),
        Key("input", "description", "", REQUIRED, "what it is"),
    ],
    {
        "top": "top level",
        "parameter": "parameters.<name>",
        "joint": "joints[]",
        "body": "bodies[]",
        "input": "inputs.<name>",
    },
)

BODY = KeyTable(
    [
        Key("top", "name", "", REQUIRED, "the body's name: its FMUs are <Name>Buoy, <Name>RegularWave ..."),
        Key("top", "description", "", "", "one line, into the FMUs' description"),
        Key(
            "top",
            "geometry",
            "m",
            REQUIRED,
            "{type: cylinder, radius, height, draft}, {type: sphere, radius, draft} or {type: mesh, file}",
        ),
        Key("top", "water_depth", "m", "infinite", "the water's depth, or infinite"),
        Key("top", "rho", "kg/m3", 1030.0, "water density"),
        Key("top", "g", "m/s2", 9.81, "gravity"),
        Key("top", "dofs", "", ["heave"], "heave, or heave and pitch"),
        Key("top", "mass", "kg", "equilibrium", "a number, or equilibrium: rho times the displaced volume"),
        Key("top", "center_of_mass", "m", "the solid's centroid", "[x, y, z] in the still-water frame"),
        Key("top", "inertia", "kg.m2", "the uniform solid's", "about the centre of mass and y (pitch)"),
        Key("top", "travel", "m", 2.0, "the heave travel |z| <= travel (an end stop)"),
        Key("top", "frequencies", "rad/s", REQUIRED, "{min, max, count}: the BEM solve's grid (count >= 10)"),
        Key("top", "waves", "rad/s", "the grid's end", "{max}: the wave FMUs take waves up to this frequency"),
        Key("top", "mesh", "", REQUIRED, "{resolution: [...] of a primitive, lid: z < 0 (irregular frequencies)}"),
    ],
    {"top": "top level"},
)

SWEEP = KeyTable(
    [
        Key("top", "system", "", REQUIRED, "the system file, relative to the sweep file"),
        Key("top", "parameters", "SI", None, "{component.variable: [values]}: a grid, every combination a case"),
        Key("top", "cases", "", None, "a CSV file, one column a component.variable, one row a case (or parameters)"),
        Key("top", "stop_time", "s", "the system's", "of every run"),
        Key("top", "step_size", "s", "the system's", "of every run"),
        Key("top", "collect", "", "mean_power_W, max_abs_displacement_m, stop_contacts", "the summary keys gathered"),
    ],
    {"top": "top level"},
)

MOORING = KeyTable(
    [
        Key("top", "name", "", REQUIRED, "the mooring's name: its FMU is <Name>MoorDyn"),
        Key("top", "description", "", "", "one line, into the FMU's description"),
        Key("top", "moordyn", "", REQUIRED, "MoorDyn's input file, relative to this file (carried in the FMU)"),
        Key("top", "bodies", "", REQUIRED, "the coupled bodies of the lines file, each moved through a point"),
        Key("body", "id", "", REQUIRED, "the body's number in MoorDyn's BODIES section"),
        Key("body", "point", "m", REQUIRED, "[x, y, z]: the point whose motion the FMU takes, at rest"),
        Key("body", "frame", "m", REQUIRED, "[x, y, z]: the body frame's origin at rest (MoorDyn's)"),
    ],
    {"top": "top level", "body": "bodies[]"},
)
