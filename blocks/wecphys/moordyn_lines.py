"""MoorDyn (v2: the `moordyn` package, its C library and Python binding) as a mooring block's physics: a lines file's
coupled bodies moved through a point of each, MoorDyn sub-stepping at its own dtM within each macro step, and the
rigid-body kinematics between that point and the body frame the file's attachments are given in.

MoorDyn takes each coupled body's pose [x, y, z, roll, pitch, yaw] (m, rad; right-handed rotations about x, y, z,
taken in the order yaw, pitch, roll) and velocity [m/s, rad/s] at the start of a step, moves it on over the step
from them (its own extrapolation) and returns the lines' force and moment on the body frame at its end. A block's
inputs are a point's displacement from still water (a device's planar or free joint at its origin), its outputs the
load at that point: the transform is exact for any rotation about one axis (a planar joint's pitch)."""

import base64
import math
import os
import shutil
import tempfile
import weakref

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def rotation(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll), rows of a 3 x 3 matrix."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw),
                              math.sin(yaw))
    return ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
            (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
            (-sp, cp * sr, cp * cr))


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def frame_offset(point, reference, angles):
    """R (reference - point) [m]: the body frame's origin from the point, the body turned by angles (roll, pitch,
    yaw [rad]); point and reference their still-water positions [m]."""
    R = rotation(*angles)
    r0 = [b - a for a, b in zip(point, reference)]
    return [sum(R[i][j] * r0[j] for j in range(3)) for i in range(3)]


def frame_motion(point, reference, x, v):
    """(pose, velocity, frame_offset) of the body frame whose still-water origin is `reference` [m], for the point at
    `point` [m] in still water displaced by x (surge, sway, heave [m], roll, pitch, yaw [rad]) at the rates v: the
    frame turns with the point, its origin at point + x + r, moving at v + w x r, r = R (reference - point)."""
    r = frame_offset(point, reference, x[3:6])
    w = v[3:6]
    swing = _cross(w, r)
    pose = [point[i] + x[i] + r[i] for i in range(3)] + list(x[3:6])
    return pose, [v[i] + swing[i] for i in range(3)] + list(w), r


def load_at_point(load, r):
    """The force and moment on the body at the point, from those at the body frame's origin, r from the point to it
    [m]: the same force, the moment M + r x F."""
    moment = _cross(r, load[:3])
    return list(load[:3]) + [load[3 + i] + moment[i] for i in range(3)]


def quiet_copy(lines_file, folder, text=None):
    """A copy of a lines file (or of its `text`) in `folder` that writes nothing (disableOutput, disableOutTime,
    writeLog 0 in its options), its physics as given; the copy's path."""
    if text is None:
        text = open(lines_file, encoding="utf-8", errors="replace").read()
    text = text.splitlines()
    out, added = [], False
    for line in text:
        words = line.split()
        if len(words) >= 2 and words[1].lower() in ("writelog", "disableoutput", "disableouttime"):
            continue
        out.append(line)
        if not added and "---" in line and "OPTIONS" in line.upper():
            out += ["1 disableOutput", "1 disableOutTime", "0 writeLog"]
            added = True
    path = os.path.join(folder, os.path.basename(lines_file))
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")
    return path


def _quietly(call, folder):
    """call() with the process's standard output (file descriptor 1, where MoorDyn's C++ writes) sent to a file;
    (its result, what it wrote)."""
    import sys
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.path.join(folder, "moordyn.txt"), "w+") as said:
        os.dup2(said.fileno(), 1)
        try:
            result = call()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        said.seek(0)
        return result, said.read()


class MooringLines:
    """A MoorDyn system of a lines file, in a temporary folder of its own."""

    def __init__(self, lines_file, text=None):
        """lines_file: the MoorDyn input file (its name, and its text unless `text` gives it)."""
        import moordyn
        self.md = moordyn
        self.folder = tempfile.mkdtemp(prefix="wec_moordyn_")
        self._cleanup = weakref.finalize(self, shutil.rmtree, self.folder, True)   # also when never closed
        self.path = quiet_copy(lines_file, self.folder, text)
        self.system, self.messages = _quietly(lambda: moordyn.Create(self.path), self.folder)
        self.n_dof = moordyn.NCoupledDOF(self.system)
        self.lines = [moordyn.GetLine(self.system, k + 1) for k in range(moordyn.GetNumberLines(self.system))]

    def initialize(self, x, v):
        """MoorDyn's initial equilibrium with the coupled bodies at x, v: the lines' load on them [N, N.m]."""
        status, said = _quietly(lambda: self.md.Init(self.system, list(x), list(v)), self.folder)
        self.messages += said
        if status != 0:
            raise RuntimeError("MoorDyn's initialization failed (status %d): %s" % (status, said.strip()[-300:]))
        return list(self.md.Step(self.system, list(x), list(v), 0.0, 0.0))

    def step(self, x, v, t, dt):
        """Advance the lines by dt [s] from t with the bodies at x, v at t: their load at t + dt [N, N.m]."""
        return list(self.md.Step(self.system, list(x), list(v), t, dt))

    def line_ends(self):
        """[(tension at end A [N], at end B [N], end A (x, y, z) [m], end B (x, y, z) [m])] a line."""
        ends = []
        for line in self.lines:
            last = self.md.GetLineN(line)
            tension = [math.sqrt(sum(c * c for c in self.md.GetLineNodeTen(line, k))) for k in (0, last)]
            ends.append((tension[0], tension[1], self.md.GetLineNodePos(line, 0), self.md.GetLineNodePos(line, last)))
        return ends

    def state(self):
        """MoorDyn's own serialization of its state, as text."""
        return base64.b64encode(bytes(self.md.Serialize(self.system))).decode("ascii")

    def restore(self, text):
        status = self.md.Deserialize(self.system, base64.b64decode(text.encode("ascii")))
        if status not in (0, None):
            raise ValueError("MoorDyn refused the state (status %s)" % status)

    def close(self):
        if self.system is not None:
            self.md.Close(self.system)
            self.system = None
        self._cleanup()
