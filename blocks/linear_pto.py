"""LinearPTO FMU: a linear power take-off on a prismatic joint: passive (a damper) or reactive (a spring, negative
too, and a damper), within a force limit and a stroke guard, with an efficiency on the power in each direction."""
from wec_fmi import CheckedSlave, DefaultExperiment, balance_loader_reference
from wecphys.pto import electric_power, pto_force

balance_loader_reference(globals(), locals())  # see wec_fmi.balance_loader_reference


class LinearPTO(CheckedSlave):
    """F_pto = k x + c v (+ the stroke guard beyond x_max), clipped to F_max; P = F_pto v the mechanical power it
    absorbs, P_elec after the efficiency, E and E_elec their integrals."""
    author = "wec-fmu"
    #: (joint, position, rate, force, stiffness, damping) units
    UNITS = ("prismatic", "m", "m/s", "N", "N/m", "N.s/m")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=100.0, step_size=0.01)
    #: the parameters whose largest is the damping a master's step guard takes (LatchingPTO adds its latch's)
    guard_damping: tuple[str, ...] = ("c",)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        joint, pos, rate, force, stiff, damp = self.UNITS
        self.description = ("Linear power take-off on a %s joint: F_pto = k x + c v (k < 0 for reactive control), "
                            "plus k_guard (|x| - x_max) beyond the stroke x_max, clipped to |F_pto| <= F_max (0: no "
                            "limit); P = F_pto v is the mechanical power it absorbs (negative when it drives the "
                            "body), P_elec = eta P when absorbing and P / eta when driving; E, E_elec their "
                            "integrals with the inputs held over each step" % joint)
        self.parameter("c", 0.0, damp, "PTO damping", 0.0)
        self.parameter("k", 0.0, stiff, "PTO stiffness (negative: a reactive PTO that cancels part of the "
                       "hydrostatic stiffness)")
        self.parameter("F_max", 0.0, force, "Force limit |F_pto| <= F_max (0: no limit)", 0.0)
        self.parameter("eta", 1.0, "1", "Efficiency of the conversion, applied to the power in each direction", 0.0,
                       1.0, exclusive_min=True)
        self.parameter("x_max", 0.0, pos, "Stroke guard: beyond |x| = x_max a spring k_guard pushes back (0: none)",
                       0.0)
        self.parameter("k_guard", 1e6, stiff, "Stiffness of the stroke guard", 0.0)
        self.input("x", pos, "Joint position (the device's joint output)")
        self.input("v", rate, "Joint rate (the device's joint rate output)")
        self.output("F_pto", force, "Reaction on the joint (opposes a positive x, v): to the device's F_pto input",
                    depends_on=("x", "v"))
        self.output("P", "W", "Mechanical power absorbed F_pto v (negative when the PTO drives the body)",
                    depends_on=("x", "v"))
        self.output("P_elec", "W", "Electrical power delivered: eta P when absorbing, P / eta when driving",
                    depends_on=("x", "v"))
        self.output("E", "J", "Mechanical energy absorbed since the start", accumulated=True)
        self.output("E_elec", "J", "Electrical energy delivered since the start", accumulated=True)
        self.energy = self.energy_elec = 0.0
        #: the work the joint does on it through its rate is what it absorbs (a master compares it with the work
        #: the device's books count through its force: both sides of the connection)
        self.energy_books = {"work": ["E:v"], "stored": [], "dissipated": ["E"]}

    def annotation_elements(self):
        """Declares F_pto = k x + c v (Impedance: the names of force, position, rate, stiffness and damping) for a
        master's step guard."""
        return super().annotation_elements() + [("Impedance", {
            "force": "F_pto", "position": "x", "velocity": "v", "stiffness": "k",
            "damping": " ".join(self.guard_damping)})]

    def initialize(self):
        self.energy = self.energy_elec = 0.0
        self.inputs_changed()
        self.E = self.E_elec = 0.0

    def internal_state(self):
        return {"energy": self.energy, "energy_elec": self.energy_elec}

    def restore_internal_state(self, data):
        self.energy, self.energy_elec = float(data["energy"]), float(data["energy_elec"])
        self.E, self.E_elec = self.energy, self.energy_elec
        self.inputs_changed()

    def force(self):
        """The PTO's force for the current inputs (subclasses: a controller's)."""
        return pto_force(self.x, self.v, self.c, self.k, self.F_max, self.x_max, self.k_guard)

    def inputs_changed(self):
        self.F_pto = self.force()
        self.P = self.F_pto * self.v
        self.P_elec = electric_power(self.P, self.eta)

    def step(self, current_time, step_size):
        self.energy += self.P * step_size
        self.energy_elec += self.P_elec * step_size
        self.E, self.E_elec = self.energy, self.energy_elec
