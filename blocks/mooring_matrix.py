"""MooringMatrix FMU: WEC-Sim's mooring matrix as a block: a 6 x 6 stiffness and damping and a pretension about a
point of a body (wecphys.mooring), the point's motion in, the force and moment on the body out."""
from wec_fmi import CheckedSlave, DefaultExperiment, balance_loader_reference
from wecphys.mooring import DOFS, dissipated_power, mooring_force, stored_energy

balance_loader_reference(globals(), locals())  # see wec_fmi.balance_loader_reference

#: (motion, rate, force, stiffness, damping) units of a DOF's row or column: translations, then rotations
TRANSLATION = ("m", "m/s", "N", "/m", ".s/m")
ROTATION = ("rad", "rad/s", "N.m", "/rad", ".s/rad")


def _units(dof):
    return TRANSLATION if DOFS.index(dof) < 3 else ROTATION


def _force_name(dof):
    return ("F_" if DOFS.index(dof) < 3 else "M_") + dof


class MooringMatrix(CheckedSlave):
    """F = F0 - K x - C v about the point (x, v: its displacement from still water and its velocity, six DOFs);
    E_stored, E_dissipated and the body's work W_in on it, with the inputs held over each step."""
    author = "wec-fmu"
    description = ("Linear mooring (WEC-Sim's mooring matrix) about a point of a body: F = F0 - K x - C v, K and C "
                   "6 x 6 (k_ij, c_ij: row i the force, column j the motion; DOFs 1-6 surge, sway, heave, roll, "
                   "pitch, yaw), F0 the pretension; x, v the point's displacement from still water and velocity "
                   "(small angles); out the force and moment on the body at the point")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=100.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for i, row in enumerate(DOFS, 1):
            for j, col in enumerate(DOFS, 1):
                force, motion = _units(row)[2], _units(col)
                self.parameter("k_%d%d" % (i, j), 0.0, force + motion[3], "Stiffness: %s per %s" % (
                    _force_name(row), col))
        for i, row in enumerate(DOFS, 1):
            for j, col in enumerate(DOFS, 1):
                force, motion = _units(row)[2], _units(col)
                self.parameter("c_%d%d" % (i, j), 0.0, force + motion[4], "Damping: %s per %s_rate" % (
                    _force_name(row), col))
        for i, dof in enumerate(DOFS, 1):
            self.parameter("F0_%d" % i, 0.0, _units(dof)[2], "Pretension: %s at rest" % _force_name(dof))
        for dof in DOFS:
            unit = _units(dof)
            self.input(dof, unit[0], "The point's %s from its still-water position (the body's or its joint's "
                       "output)" % dof)
            self.input(dof + "_rate", unit[1], "The point's %s rate" % dof)
        inputs = tuple(DOFS) + tuple(d + "_rate" for d in DOFS)
        for dof in DOFS:
            self.output(_force_name(dof), _units(dof)[2], "%s on the body at the point (to the device's input "
                        "of that DOF)" % ("Force" if DOFS.index(dof) < 3 else "Moment"), depends_on=inputs)
        self.output("E_stored", "J", "Energy the mooring stores, x.K_s.x / 2 - F0.x (K_s: K's symmetric part)",
                    depends_on=tuple(DOFS))
        self.output("E_dissipated", "J", "Energy dissipated since the start, the integral of v.C.v + x.K_a.v",
                    accumulated=True)
        self.output("W_in", "J", "Work of the body on the mooring since the start, the integral of -F.v",
                    accumulated=True)
        self.energy_books = {"work": ["W_in:surge_rate"], "stored": ["E_stored"], "dissipated": ["E_dissipated"]}
        self.work = self.dissipated = 0.0
        self.matrices = self._matrices()

    def _matrices(self):
        K = [[getattr(self, "k_%d%d" % (i, j)) for j in range(1, 7)] for i in range(1, 7)]
        C = [[getattr(self, "c_%d%d" % (i, j)) for j in range(1, 7)] for i in range(1, 7)]
        return K, C, [getattr(self, "F0_%d" % i) for i in range(1, 7)]

    def _motion(self):
        return [getattr(self, d) for d in DOFS], [getattr(self, d + "_rate") for d in DOFS]

    def initialize(self):
        self.matrices = self._matrices()
        self.work = self.dissipated = 0.0
        self.inputs_changed()
        self.W_in = self.E_dissipated = 0.0

    def internal_state(self):
        return {"work": self.work, "dissipated": self.dissipated}

    def restore_internal_state(self, data):
        self.matrices = self._matrices()
        self.work, self.dissipated = float(data["work"]), float(data["dissipated"])
        self.W_in, self.E_dissipated = self.work, self.dissipated
        self.inputs_changed()

    def inputs_changed(self):
        K, C, F0 = self.matrices
        x, v = self._motion()
        self.forces = mooring_force(K, C, F0, x, v)
        for dof, f in zip(DOFS, self.forces):
            setattr(self, _force_name(dof), f)
        self.E_stored = stored_energy(K, F0, x)

    def step(self, current_time, step_size):
        K, C, _ = self.matrices
        x, v = self._motion()
        self.work -= sum(f * b for f, b in zip(self.forces, v)) * step_size
        self.dissipated += dissipated_power(K, C, x, v) * step_size
        self.W_in, self.E_dissipated = self.work, self.dissipated
