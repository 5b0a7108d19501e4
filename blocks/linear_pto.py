"""LinearPTO FMU: a linear power take-off on a prismatic joint (a spring and a damper within a force limit)."""
from wec_fmi import CheckedSlave, DefaultExperiment, balance_loader_reference
from wecphys.pto import pto_force

balance_loader_reference(globals(), locals())  # see wec_fmi.balance_loader_reference


class LinearPTO(CheckedSlave):
    """F_pto = k x + c v (clipped to F_max), P = F_pto v the mechanical power it absorbs, E its integral."""
    author = "wec-fmu"
    #: (joint, position, rate, force, stiffness, damping, power per rate) units
    UNITS = ("prismatic", "m", "m/s", "N", "N/m", "N.s/m")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=100.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        joint, pos, rate, force, stiff, damp = self.UNITS
        self.description = ("Linear power take-off on a %s joint: F_pto = k x + c v, clipped to |F_pto| <= F_max "
                            "(0: no limit); P = F_pto v is the mechanical power it absorbs (signed: a stiffness "
                            "gives power back), E its integral with the inputs held over each step" % joint)
        self.parameter("c", 0.0, damp, "PTO damping", 0.0)
        self.parameter("k", 0.0, stiff, "PTO stiffness (a spring on the joint)", 0.0)
        self.parameter("F_max", 0.0, force, "Force limit |F_pto| <= F_max (0: no limit)", 0.0)
        self.input("x", pos, "Joint position (the device's joint output)")
        self.input("v", rate, "Joint rate (the device's joint rate output)")
        self.output("F_pto", force, "Reaction on the joint (opposes a positive x, v): to the device's F_pto input",
                    depends_on=("x", "v"))
        self.output("P", "W", "Mechanical power absorbed F_pto v", depends_on=("x", "v"))
        self.output("E", "J", "Energy absorbed since the start", accumulated=True)
        self.energy = 0.0

    def initialize(self):
        self.energy = 0.0
        self.inputs_changed()
        self.E = 0.0

    def internal_state(self):
        return {"energy": self.energy}

    def restore_internal_state(self, data):
        self.energy = float(data["energy"])
        self.E = self.energy
        self.inputs_changed()

    def inputs_changed(self):
        self.F_pto = pto_force(self.x, self.v, self.c, self.k, self.F_max)
        self.P = self.F_pto * self.v

    def step(self, current_time, step_size):
        self.energy += self.P * step_size
        self.E = self.energy
