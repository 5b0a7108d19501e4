"""Checkpoints of a run: the FMUs' serialized states and the master's own state, in one file.

`orchestrator run --checkpoint-every S` writes DIR/checkpoint.json every S seconds of simulated
time (atomically: a killed run leaves the previous checkpoint whole); `--resume DIR` continues
from it to the same result as an uninterrupted run.
"""

import base64
import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any

from ..errors import UserError
from .outdir import write_atomic
from .types import from_text

FORMAT = "wec-fmu-checkpoint/2"
FILE = "checkpoint.json"


def fmu_digest(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def system_digest(provenance):
    """SHA-256 of what the run was loaded from (System.provenance): the system file's content or the
    document, the start values, the options and the FMU folder (a run continues only with exactly these)."""
    try:
        content = Path(provenance["system"]).read_bytes() if provenance.get("system") else b""
    except OSError as exc:
        raise UserError(
            provenance["system"], 0, "--resume", "cannot read the run's system file: %s" % exc.strerror
        ) from None
    text = json.dumps({k: provenance.get(k) for k in ("document", "start_values", "options", "fmus")}, sort_keys=True)
    return hashlib.sha256(content + b"\0" + text.encode()).hexdigest()


def _field(path, data, key, kind, check=None, fix="the checkpoint is damaged; start the run again without --resume"):
    value = data.get(key)
    ok = isinstance(value, kind) and not isinstance(value, bool) if kind is not bool else isinstance(value, bool)
    if ok and check is not None:
        try:
            ok = bool(check(value))
        except (TypeError, ValueError, ArithmeticError):
            ok = False
    if not ok:
        raise UserError(
            path,
            0,
            key,
            "%r is not a valid value; %s" % (value if len(repr(value)) < 80 else repr(value)[:77] + "...", fix),
        )
    return value


def check(out_dir, data, system, n_slots, csv_path, header):
    """Range-check every field the master restores, against the loaded system and the CSV on disk; a
    damaged checkpoint, a changed system or a CSV that does not end where the checkpoint says is refused,
    naming the field."""
    path = Path(out_dir) / FILE
    prov = _field(path, data, "provenance", dict)
    if data.get("system_digest") != system_digest(prov):
        raise UserError(
            path,
            0,
            "system_digest",
            "the system file %s, its overrides or options have changed since "
            "the checkpoint was written; a run continues only with the system it started with: "
            "start it again without --resume" % prov.get("system"),
        )
    steps, h, t0 = system.steps, system.step_size, system.start_time
    step = _field(path, data, "step", int, lambda v: 0 < v < steps)
    _field(path, data, "time", float, lambda v: abs(v - (t0 + step * h)) <= 1e-9 * max(1.0, abs(v)))
    _field(path, data, "next_record", int, lambda v: step < v <= step + steps)
    for key in ("cur", "prev"):
        _field(
            path,
            data,
            key,
            list,
            lambda v: (
                len(v) == n_slots
                and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v)
            ),
        )
    _field(path, data, "csv_last_time", float, lambda v: t0 <= v <= t0 + step * h + 1e-9 * max(1.0, abs(v)))
    _field(path, data, "wall_time_s", float, lambda v: 0 <= v < math.inf)
    _field(path, data, "summary", dict)
    _field(path, data, "warnings", list)
    _field(
        path,
        data,
        "iterations",
        dict,
        lambda v: (
            all(
                isinstance(v.get(k), int) and not isinstance(v.get(k), bool) and 0 <= v.get(k)
                for k in ("steps", "total", "max", "not_converged")
            )
            and v["steps"] <= step
            and v["not_converged"] <= v["steps"] <= v["total"]
            and v["max"] <= system.max_iterations + 1
        ),
    )
    _field(path, data, "split_steps", int, lambda v: 0 <= v <= step * 2**6)  # at most SPLIT_DEPTH nested splits a step
    if "h_last" not in data:
        raise UserError(path, 0, "h_last", "missing; the checkpoint is damaged; start the run again without --resume")
    if data["h_last"] is not None:
        _field(path, data, "h_last", float, lambda v: 0 < v <= h * (1 + 1e-9))
    _field(path, data, "held", list, lambda v: all(isinstance(x, list) and len(x) == 3 for x in v))
    _field(path, data, "fmu_digests", dict)
    try:
        size = os.path.getsize(csv_path)
        with open(csv_path, "rb") as f:
            first = f.readline().rstrip(b"\n").decode("utf-8", "replace")
            offset = data.get("csv_offset")
            at_row = False
            if isinstance(offset, int) and not isinstance(offset, bool) and len(first) < offset <= size:
                f.seek(offset - 1)
                at_row = f.read(1) == b"\n"
    except OSError as exc:
        raise UserError(
            csv_path,
            0,
            "--resume",
            "cannot read the run's results: %s; start the run again without --resume" % exc.strerror,
        ) from None
    if first != header:
        raise UserError(
            csv_path, 1, "header", "the columns are not those this system records; start the run again without --resume"
        )
    if not at_row:
        raise UserError(
            path,
            0,
            "csv_offset",
            "%r is not the end of a row within %s (%d bytes): the checkpoint or "
            "the CSV is damaged; start the run again without --resume" % (data.get("csv_offset"), csv_path, size),
        )


def write(out_dir, data, fmu_states):
    """Write the checkpoint: `data` (JSON-able master state) and {component: state bytes}."""
    doc = dict(
        data,
        format=FORMAT,
        fmu_states={name: base64.b64encode(blob).decode("ascii") for name, blob in fmu_states.items()},
    )
    path = Path(out_dir) / FILE
    try:
        write_atomic(path, json.dumps(doc))
    except OSError as exc:
        from .results import WriteFailure

        raise WriteFailure(
            "cannot write the checkpoint %s: %s; the previous checkpoint is kept" % (path, exc.strerror)
        ) from None


def read(out_dir: Any) -> tuple[dict[str, Any], dict[str, bytes]]:
    """The checkpoint of a run folder, checked; returns (data, {component: state bytes})."""
    path = Path(out_dir) / FILE
    if not path.is_file():
        raise UserError(
            path,
            0,
            "--resume",
            "no checkpoint here; run with --checkpoint-every S to write one "
            "(a run that finished removes its checkpoint)",
        )
    from ..yamlio import check_regular

    check_regular(path, 1024 * 1024 * 1024, "the checkpoint")
    try:
        doc = json.loads(path.read_bytes().decode("utf-8"), object_pairs_hook=_no_duplicates)
    except ValueError as exc:  # UnicodeDecodeError included
        raise UserError(path, 0, "--resume", "the checkpoint is not valid JSON (%s)" % exc) from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise UserError(path, 0, "--resume", "not a %s file" % FORMAT)
    try:
        states = {name: base64.b64decode(blob, validate=True) for name, blob in doc.pop("fmu_states").items()}
    except (KeyError, ValueError, AttributeError, TypeError) as exc:
        raise UserError(path, 0, "fmu_states", "the FMU states are damaged (%s)" % exc) from None
    prov = _field(path, doc, "provenance", dict)
    if prov.get("document") is None:
        _field(prov, prov, "system", str)
    else:
        _field(prov, prov, "document", dict)
    _field(prov, prov, "start_values", dict, lambda v: all(isinstance(x, str) for x in v))
    _field(prov, prov, "options", dict)
    if prov.get("fmus") is not None:
        _field(prov, prov, "fmus", str)
    if prov.get("checkpoint_every") is not None:
        _field(prov, prov, "checkpoint_every", float, lambda v: v > 0)
    return doc, states


def _no_duplicates(pairs):
    """A JSON object whose keys are all different (a key given twice, e.g. an FMU's state, is refused)."""
    keys = [k for k, _ in pairs]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise ValueError("the key %s is given twice" % ", ".join(map(repr, twice)))
    return dict(pairs)


def system_of(data: dict[str, Any]) -> Any:
    """The System a checkpoint's run was loaded from (its provenance: file or document, start values,
    options, FMU folder)."""
    from .system import OPTIONS, load_system

    prov = data["provenance"]
    options = {k: v for k, v in prov["options"].items() if k in OPTIONS}
    return load_system(prov["system"] or prov["document"], prov["start_values"], fmu_dir=prov["fmus"], **options)


def check_fmus(out_dir, data, system):
    """Refuse to resume with FMUs other than those the checkpoint was made with."""
    for name, comp in system.components.items():
        if data["fmu_digests"].get(name) != fmu_digest(comp.fmu):
            raise UserError(
                Path(out_dir) / FILE,
                0,
                "components.%s" % name,
                "%s has changed since the checkpoint was written; its state cannot be restored "
                "into another build" % comp.fmu,
            )


def check_parameters(out_dir, comp, inst):
    """Refuse a restored FMU state whose parameters are not the system's (a state edited to another damping or wave
    period would resume as another run): each scalar number or Boolean parameter as the FMU now holds it against its
    start value in the system, or else the FMU's declared start."""
    for var in comp.variables.values():
        if var.causality != "parameter" or var.shape or var.type not in ("Real", "Integer", "Boolean", "Enumeration"):
            continue
        expected = comp.start.get(var.name)
        if expected is None and var.start is not None:
            expected = from_text(var.start, var.fmi_type, var.items)
        if expected is None:
            continue
        held = inst.get_values(var.fmi_type, [var.vr], 1)[0]
        same = math.isclose(held, expected, rel_tol=1e-12, abs_tol=0.0) if var.type == "Real" else held == expected
        if not same:
            raise UserError(
                Path(out_dir) / FILE,
                0,
                "fmu_states.%s" % comp.name,
                "the state holds %s = %r, the system %r: the checkpoint is not of this run; start the run again "
                "without --resume" % (var.name, held, expected),
            )


def remove(out_dir):
    path = Path(out_dir) / FILE
    if path.exists():
        path.unlink()
