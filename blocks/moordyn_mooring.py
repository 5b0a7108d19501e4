"""MoorDyn FMU: the mooring lines of a MoorDyn v2 input file (carried in the FMU's resources) as a block: each coupled
body moved through a point of it (its displacement and rates in), the lines' load at that point out, the line ends'
tensions and positions, MoorDyn sub-stepping inside each macro step (wecphys.moordyn_lines). Needs the `moordyn`
package in the Python that runs the FMU."""
from typing import Any

from wec_fmi import CheckedSlave, DefaultExperiment, balance_loader_reference
from wecphys.moordyn_lines import DOFS, MooringLines, frame_motion, frame_offset, load_at_point

balance_loader_reference(globals(), locals())  # see wec_fmi.balance_loader_reference

LOADS = ("F_surge", "F_sway", "F_heave", "M_roll", "M_pitch", "M_yaw")
UNITS = ("m", "m", "m", "rad", "rad", "rad")


class MoorDynMooring(CheckedSlave):
    """lines: the data module of the lines file (LINES_FILE beside it, BODIES [(MoorDyn's body id, the point's
    still-water position, the body frame's)], LINES, NAME), set by the per-file subclass."""
    author = "wec-fmu"
    lines: Any = None
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=100.0, step_size=0.01)
    step_publishes_outputs = True   # the load is MoorDyn's at the step's end: no direct feedthrough

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        data = self.lines
        self.description = ("MoorDyn mooring lines of %s (MoorDyn v2, the moordyn package): inputs each coupled "
                            "body's point displacement from still water and its rates, outputs the lines' force and "
                            "moment at that point, the tension and position of each line's ends; MoorDyn's own time "
                            "step (dtM) sub-cycled inside each step, its initial equilibrium computed at "
                            "initialization" % data.LINES_FILE)
        self.names = []   # per coupled body: (input names, rate names, load names)
        for body, point, reference in data.BODIES:
            prefix = "" if len(data.BODIES) == 1 else "body%d_" % body
            inputs = [prefix + d for d in DOFS]
            for name, dof, unit in zip(inputs, DOFS, UNITS):
                self.input(name, unit, "Body %d's point at %s m: its %s from still water (MoorDyn's body frame at "
                           "%s m)" % (body, list(point), dof, list(reference)))
                self.input(name + "_rate", unit + "/s", "Body %d's point: its %s rate" % (body, dof))
            loads = [prefix + f for f in LOADS]
            for name in loads:
                self.output(name, "N" if name[len(prefix)] == "F" else "N.m", "%s of the lines on body %d at its "
                            "point (to the device's input of that DOF)" % (
                                "Force" if name[len(prefix)] == "F" else "Moment", body))
            self.names.append((inputs, [n + "_rate" for n in inputs], loads))
        for k in range(1, data.LINES + 1):
            for end in "AB":
                self.output("T_%s_%d" % (end, k), "N", "Tension of line %d at its end %s" % (k, end))
                for axis in "xyz":
                    self.output("%s_%s_%d" % (axis, end, k), "m", "Position of line %d's end %s: %s" % (k, end, axis))
        self.output("W_in", "J", "Work of the bodies on the lines since the start, the integral of -F.v at the "
                    "points (the load at each step's end, the rates at its start)", accumulated=True)
        self.system: MooringLines | None = None
        self.work = 0.0

    def _motions(self, ahead=0.0):
        """MoorDyn's coupled state (the body frames' poses and velocities) and each frame's offset from its point,
        the offset where the point will be `ahead` [s] on at its rates (the load at a step's end is taken there)."""
        x, v, offsets = [], [], []
        for (_, point, reference), (inputs, rates, _) in zip(self.lines.BODIES, self.names):
            u, w = [getattr(self, n) for n in inputs], [getattr(self, n) for n in rates]
            pose, velocity, r = frame_motion(point, reference, u, w)
            x += pose
            v += velocity
            offsets.append(frame_offset(point, reference, [a + ahead * b for a, b in zip(u[3:], w[3:])]) if ahead
                           else r)
        return x, v, offsets

    @staticmethod
    def _at_points(load, offsets):
        """MoorDyn's load on the body frames (six a body) moved to the bodies' points."""
        return [f for k, r in enumerate(offsets) for f in load_at_point(load[6 * k:6 * k + 6], r)]

    def _publish(self, loads):
        """Publish the loads at the points (_at_points), the line ends and the work."""
        for k, (_, _, names) in enumerate(self.names):
            for name, value in zip(names, loads[6 * k:6 * k + 6]):
                setattr(self, name, value)
        for k, (t_a, t_b, a, b) in enumerate(self._running().line_ends(), 1):
            setattr(self, "T_A_%d" % k, t_a)
            setattr(self, "T_B_%d" % k, t_b)
            for axis, pa, pb in zip("xyz", a, b):
                setattr(self, "%s_A_%d" % (axis, k), pa)
                setattr(self, "%s_B_%d" % (axis, k), pb)
        self.W_in = self.work

    def initialize(self):
        data = self.lines
        self.release()
        try:
            self.system = system = MooringLines(data.LINES_FILE, data.LINES_TEXT)
        except (OSError, RuntimeError) as exc:
            self.refuse("%s: MoorDyn could not start on %s: %r" % (self.instance_name, data.LINES_FILE, exc))
        if system.n_dof != 6 * len(data.BODIES):
            self.refuse("%s: %s couples %d DOFs, the FMU's bodies %d" % (self.instance_name, data.LINES_FILE,
                                                                       system.n_dof, 6 * len(data.BODIES)))
        x, v, offsets = self._motions()
        self.work = 0.0
        load = system.initialize(x, v)
        for line in system.messages.splitlines():
            if line.strip():
                self.log("MoorDyn: " + line.strip())
        self._publish(self._at_points(load, offsets))
        self.log("%s: MoorDyn's initial equilibrium of %s: load on the bodies %s N, N.m" % (
            self.instance_name, data.LINES_FILE, ["%.6g" % f for f in load]))

    def step(self, current_time, step_size):
        x, v, offsets = self._motions(step_size)
        loads = self._at_points(self._running().step(x, v, current_time, step_size), offsets)
        rates = [getattr(self, n) for _, names, _ in self.names for n in names]
        self.work -= sum(f * r for f, r in zip(loads, rates)) * step_size
        self._publish(loads)

    def internal_state(self):
        return {"work": self.work, "moordyn": self.system.state() if self.system else None}

    def restore_internal_state(self, data):
        if self.system is None:
            self.initialize()
        self._running().restore(data["moordyn"])
        self.work = float(data["work"])
        x, v, offsets = self._motions()
        self._publish(self._at_points(self._running().step(x, v, 0.0, 0.0), offsets))

    def _running(self) -> MooringLines:
        """MoorDyn's lines, started by initialize()."""
        assert self.system is not None, "MoorDyn was not started"
        return self.system

    def release(self):
        if self.system is not None:
            self.system.close()
            self.system = None

    def terminate(self):
        super().terminate()
        self.release()
