"""Mooring files (`blocks/moorings/*.yaml`): a MoorDyn v2 lines file and where the FMU's inputs move each of its
coupled bodies; checked here before MoorDyn reads the lines file (MoorDyn accepts a file with nothing in it, and a
point on a body the file does not have crashes it), then by MoorDyn itself in a process of its own, which computes
the initial equilibrium the build reports.

    name: rm3
    moordyn: rm3_lines.txt                  # beside this file
    bodies:
      - {id: 1, point: [0, 0, 0], frame: [0, 0, -21.29]}   # m: still-water positions

`point`: where the inputs' motion is (a device's planar joint's origin), `frame`: the body frame the lines file's
attachments are given in (WEC-Sim: the body's centre of gravity).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from .devices.spec import vector
from .errors import UserError
from .keys import MOORING
from .yamlio import check_keys, load_yaml, require_mapping

TOP_KEYS, BODY_KEYS = MOORING.keys("top"), MOORING.keys("body")
#: the words of a MoorDyn section header, by what it lists
SECTIONS = {
    "bodies": ("BODIES", "BODY LIST", "BODY PROPERTIES"),
    "points": ("POINTS", "POINT LIST", "POINT PROPERTIES", "CONNECTION", "NODE"),
    "lines": ("LINES", "LINE LIST", "LINE PROPERTIES"),
}
#: a point's attachments that are no body of the file
OTHER_ATTACHMENTS = ("FIXED", "FIX", "ANCHOR", "FREE", "CONNECT", "COUPLED", "VESSEL", "VES", "CPLD")
#: MoorDyn's check of a lines file and its initial equilibrium may take this long [s]
MOORDYN_TIMEOUT = 300


@dataclass
class MooringSpec:
    path: Path
    name: str
    description: str
    lines_file: Path
    bodies: list  # [(MoorDyn's coupled body id, the point's still-water position [m], the frame's [m])]
    lines: int  # the number of lines


def _section(header: str) -> str | None:
    words = header.strip("- ").upper()
    for name, titles in SECTIONS.items():
        if any(words.startswith(t) for t in titles):
            return name
    return None


def read_lines_file(path: Path) -> dict:
    """{'bodies': [(id, attachment, line)], 'points': [...], 'lines': [(id, attach A, attach B, line)]} of a MoorDyn
    v2 input file (each section's rows after its two heading rows); UserError for a row it cannot read."""
    rows: dict = {"bodies": [], "points": [], "lines": []}
    current, skip = None, 0
    try:
        text = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise UserError(path, 0, "", "cannot read the MoorDyn file: %s" % exc.strerror) from None
    for number, line in enumerate(text, 1):
        if "---" in line:
            current, skip = _section(line), 2
            continue
        if current is None or not line.strip():
            continue
        if skip:
            skip -= 1
            continue
        words = line.split()
        if current == "lines":
            if len(words) < 4:
                raise UserError(path, number, "LINES", "a line needs ID, LineType, AttachA, AttachB: got %r" % line)
            rows["lines"].append((words[0], words[2], words[3], number))
        else:
            if len(words) < 2:
                raise UserError(path, number, current.upper(), "a row needs ID and Attachment: got %r" % line)
            rows[current].append((words[0], words[1], number))
    return rows


def load_mooring(path) -> MooringSpec:
    """Read and check a mooring file and its MoorDyn lines file (not yet by MoorDyn: moordyn_equilibrium)."""
    path = Path(path)
    doc = load_yaml(path)
    require_mapping(path, doc, "top level")
    check_keys(path, doc, "top level", TOP_KEYS, required=MOORING.required("top"))
    name = doc["name"]
    if not isinstance(name, str) or not name.isidentifier():
        raise UserError(path, doc.line_of("name"), "name", "%r is not a name (letters, digits, _)" % (name,))
    lines_file = path.parent / str(doc["moordyn"])
    if not lines_file.is_file():
        raise UserError(path, doc.line_of("moordyn"), "moordyn", "no MoorDyn file %s" % lines_file)
    rows = read_lines_file(lines_file)
    body_ids = {row[0]: row for row in rows["bodies"]}
    coupled = {i for i, (_, attachment, _) in body_ids.items() if attachment.upper() in ("COUPLED", "VESSEL", "CPLD")}
    for point, attachment, line in rows["points"]:
        word = attachment.upper()
        if word.startswith("BODY") and word[4:] not in body_ids:
            raise UserError(
                lines_file,
                line,
                "POINTS",
                "point %s is attached to %s, and the file has no body %s "
                "(its bodies: %s)" % (point, attachment, word[4:], ", ".join(body_ids) or "none"),
            )
        if not word.startswith(("BODY", "TURBINE")) and word not in OTHER_ATTACHMENTS:
            raise UserError(
                lines_file,
                line,
                "POINTS",
                "point %s: unknown attachment %r (Fixed, Free, Coupled or BodyN)" % (point, attachment),
            )
    points = {row[0] for row in rows["points"]}
    for line_id, a, b, line in rows["lines"]:
        for end in (a, b):
            if end not in points:
                raise UserError(
                    lines_file,
                    line,
                    "LINES",
                    "line %s ends at point %s, which the file does not have "
                    "(its points: %s)" % (line_id, end, ", ".join(sorted(points, key=str)) or "none"),
                )
    if not rows["lines"]:
        raise UserError(
            lines_file,
            0,
            "LINES",
            "no mooring line in the file (a LINES section of ID, LineType, AttachA, AttachB rows)",
        )
    nodes = doc["bodies"]
    if not isinstance(nodes, list) or not nodes:
        raise UserError(path, doc.line_of("bodies"), "bodies", "expected a list of the lines file's coupled bodies")
    bodies = []
    for k, node in enumerate(nodes):
        where = "bodies[%d]" % k
        require_mapping(path, node, where)
        check_keys(path, node, where, BODY_KEYS, required=MOORING.required("body"))
        body = str(node["id"])
        if body not in coupled:
            raise UserError(
                path,
                node.line_of("id"),
                where + ".id",
                "body %s is not a coupled body of %s (coupled: "
                "%s)" % (body, lines_file.name, ", ".join(sorted(coupled)) or "none"),
            )
        point, frame = (vector(path, node, key, where + "." + key) for key in ("point", "frame"))
        bodies.append((int(body), point, frame))
    missing = coupled - {str(b[0]) for b in bodies}
    if missing:
        raise UserError(
            path,
            doc.line_of("bodies"),
            "bodies",
            "%s couples body %s: give it here (id, point, frame)" % (lines_file.name, sorted(missing)[0]),
        )
    return MooringSpec(path, name, str(doc.get("description", "")), lines_file, bodies, len(rows["lines"]))


_CHECK = """
import json, sys
sys.path.insert(0, sys.argv[1])
from orchestrator.blocks.wecphys.moordyn_lines import MooringLines
lines = MooringLines(sys.argv[2])
x = json.loads(sys.argv[3])
try:
    load = lines.initialize(x, [0.0] * len(x))
finally:
    said = lines.messages
    lines.close()
print(json.dumps({"load": load, "dof": lines.n_dof, "said": said[-2000:]}))
"""


def moordyn_equilibrium(spec: MooringSpec) -> list:
    """MoorDyn's initial equilibrium with the bodies' frames at rest: the load on them [N, N.m], six a body, computed
    in a process of its own (a lines file MoorDyn cannot take is a UserError naming it, with MoorDyn's words)."""
    from .resources import BLOCKS

    x = [c for _, _, frame in spec.bodies for c in (*frame, 0.0, 0.0, 0.0)]
    try:
        done = subprocess.run(
            [sys.executable, "-c", _CHECK, str(BLOCKS), str(spec.lines_file), json.dumps(x)],
            capture_output=True,
            text=True,
            timeout=MOORDYN_TIMEOUT,
        )
    except subprocess.TimeoutExpired:
        raise UserError(
            spec.lines_file, 0, "", "MoorDyn found no initial equilibrium within %d s" % MOORDYN_TIMEOUT
        ) from None
    lines = done.stdout.strip().splitlines()
    answer = json.loads(lines[-1]) if done.returncode == 0 and lines and lines[-1].startswith("{") else None
    if answer is None:
        said = [line for line in (done.stdout + done.stderr).splitlines() if "ERR" in line or "rror" in line]
        raise UserError(
            spec.lines_file,
            0,
            "",
            "MoorDyn cannot take the file: %s" % (said[-1].strip() if said else "it exited with %d" % done.returncode),
        )
    if answer["dof"] != len(x) or not all(math.isfinite(f) for f in answer["load"]):
        raise UserError(
            spec.lines_file,
            0,
            "",
            "MoorDyn's initial equilibrium is not finite (%s): check the lines' "
            "properties and lengths" % answer["load"],
        )
    return answer["load"]


def generate_mooring_module(spec: MooringSpec, load: list) -> str:
    """Source of the mooring's data module (blocks/moordyn_mooring.py reads it)."""
    return "\n".join(
        [
            '"""The mooring %s, generated by orchestrator.moorings from %s: do not edit."""'
            % (spec.name, spec.path.name),
            "",
            "NAME = %r" % spec.name,
            "#: the MoorDyn file, beside this module",
            "LINES_FILE = %r" % spec.lines_file.name,
            "#: its text (the FMU runs MoorDyn on a copy of it)",
            "LINES_TEXT = %r" % spec.lines_file.read_text(encoding="utf-8", errors="replace"),
            "#: (MoorDyn's coupled body id, the still-water position of the point the inputs move [m], the body frame's)",
            "BODIES = %r" % (tuple(spec.bodies),),
            "LINES = %d" % spec.lines,
            "#: MoorDyn's initial equilibrium at the build: the load on the body frames at rest [N, N.m]",
            "EQUILIBRIUM = %r" % (tuple(load),),
            "",
        ]
    )
