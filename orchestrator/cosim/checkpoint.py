"""Checkpoints of a run: the FMUs' serialized states and the master's own state, in one file.

`orchestrator run --checkpoint-every S` writes DIR/checkpoint.json every S seconds of simulated
time (atomically: a killed run leaves the previous checkpoint whole); `--resume DIR` continues
from it to the same result as an uninterrupted run.
"""
import base64
import hashlib
import json
import os
from pathlib import Path

from ..errors import UserError

FORMAT = "wec-fmu-checkpoint/1"
FILE = "checkpoint.json"


def fmu_digest(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def write(out_dir, data, fmu_states):
    """Write the checkpoint: `data` (JSON-able master state) and {component: state bytes}."""
    doc = dict(data, format=FORMAT,
               fmu_states={name: base64.b64encode(blob).decode("ascii") for name, blob in fmu_states.items()})
    path = Path(out_dir) / FILE
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w") as f:
        json.dump(doc, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read(out_dir):
    """The checkpoint of a run folder, checked; returns (data, {component: state bytes})."""
    path = Path(out_dir) / FILE
    if not path.is_file():
        raise UserError(path, 0, "--resume", "no checkpoint here; run with --checkpoint-every S to write one "
                        "(a run that finished removes its checkpoint)")
    try:
        doc = json.loads(path.read_text())
    except ValueError as exc:
        raise UserError(path, 0, "--resume", "the checkpoint is not valid JSON (%s)" % exc) from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise UserError(path, 0, "--resume", "not a %s file" % FORMAT)
    try:
        states = {name: base64.b64decode(blob, validate=True) for name, blob in doc.pop("fmu_states").items()}
    except (KeyError, ValueError, AttributeError) as exc:
        raise UserError(path, 0, "fmu_states", "the FMU states are damaged (%s)" % exc) from None
    return doc, states


def check_fmus(out_dir, data, system):
    """Refuse to resume with FMUs other than those the checkpoint was made with."""
    for name, comp in system.components.items():
        if data["fmu_digests"].get(name) != fmu_digest(comp.fmu):
            raise UserError(Path(out_dir) / FILE, 0, "components.%s" % name,
                            "%s has changed since the checkpoint was written; its state cannot be restored "
                            "into another build" % comp.fmu)


def remove(out_dir):
    path = Path(out_dir) / FILE
    if path.exists():
        path.unlink()
