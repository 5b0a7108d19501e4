"""LatchingPTO FMU: the LinearPTO that holds its joint when the rate crosses zero (latching control)."""
from linear_pto import LinearPTO
from wec_fmi import balance_loader_reference
from wecphys.pto import Latching

balance_loader_reference(globals(), locals())  # see wec_fmi.balance_loader_reference


class LatchingPTO(LinearPTO):
    """Between latches F_pto = k x + c v; latched (from a zero crossing of v, for t_latch or until the holding force
    exceeds F_release) F_pto = c_latch v, which holds the joint; within F_max either way."""
    latching: Latching   # made at initialization
    guard_damping = ("c", "c_latch")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        joint, pos, rate, force, stiff, damp = self.UNITS
        self.description += "; latching: held by c_latch v for t_latch after each zero crossing of v"
        self.parameter("t_latch", 1.0, "s", "How long the joint is held after its rate crosses zero", 0.0)
        self.parameter("c_latch", 1e6, damp, "Holding damping while latched: the co-simulation step holds it, so keep "
                       "c_latch dt below about (M + A_inf) / 3 of the body (the paper's cylinder at 10 ms: 1e6)", 0.0,
                       exclusive_min=True)
        self.parameter("F_release", 0.0, force, "Release when the holding force exceeds this (0: after t_latch only)",
                       0.0)
        self.counter("latches", "Number of latches since the start")
        self.output("P_brake", "W", "Power the latch dissipates holding the joint (not in P: no generator output)",
                    depends_on=("x", "v"))
        self.output("E_brake", "J", "Energy the latch dissipated since the start", accumulated=True)
        self.held = False
        self.energy_brake = 0.0
        self.t_now = 0.0
        self.energy_books = {"work": ["E:v", "E_brake:v"], "stored": [], "dissipated": ["E", "E_brake"]}

    def initialize(self):
        self.latching = Latching(self.t_latch, self.F_release)
        self.t_now = self.start_time
        self.energy_brake = self.E_brake = 0.0
        super().initialize()

    def internal_state(self):
        return {**super().internal_state(), "latching": self.latching.state(), "t_now": self.t_now,
                "energy_brake": self.energy_brake}

    def restore_internal_state(self, data):
        self.latching = Latching(self.t_latch, self.F_release)
        self.latching.restore(data["latching"])
        self.t_now = float(data["t_now"])
        self.energy_brake = self.E_brake = float(data["energy_brake"])
        super().restore_internal_state(data)

    def force(self):
        self.held = self.latching.update(self.t_now, self.v, self.c_latch * self.v)
        self.latches = self.latching.count
        if self.held:
            return max(-self.F_max, min(self.F_max, self.c_latch * self.v)) if self.F_max > 0 else self.c_latch * self.v
        return super().force()

    def inputs_changed(self):
        super().inputs_changed()
        self.P_brake = self.P if self.held else 0.0
        if self.held:
            self.P = self.P_elec = 0.0

    def step(self, current_time, step_size):
        self.energy_brake += self.P_brake * step_size
        self.E_brake = self.energy_brake
        super().step(current_time, step_size)
        self.t_now = current_time + step_size
