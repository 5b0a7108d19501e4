"""DeclutchingPTO FMU: the LinearPTO switched off for a fraction of each half-cycle (declutching control)."""
from linear_pto import LinearPTO
from wec_fmi import balance_loader_reference
from wecphys.pto import Declutching

balance_loader_reference(globals(), locals())  # see wec_fmi.balance_loader_reference


class DeclutchingPTO(LinearPTO):
    """F_pto = 0 for `fraction` of each half-cycle after the rate's zero crossing (the half-cycle measured between the
    last two crossings), k x + c v after; within F_max."""
    declutching: Declutching   # made at initialization

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description += "; declutching: off for `fraction` of each half-cycle after a zero crossing of v"
        self.parameter("fraction", 0.3, "1", "Share of each half-cycle the PTO is off, from the rate's zero crossing",
                       0.0, 1.0)
        self.t_now = 0.0

    def initialize(self):
        self.declutching = Declutching(self.fraction)
        self.t_now = self.start_time
        super().initialize()

    def internal_state(self):
        return {**super().internal_state(), "declutching": self.declutching.state(), "t_now": self.t_now}

    def restore_internal_state(self, data):
        self.declutching = Declutching(self.fraction)
        self.declutching.restore(data["declutching"])
        self.t_now = float(data["t_now"])
        super().restore_internal_state(data)

    def force(self):
        return super().force() if self.declutching.update(self.t_now, self.v) else 0.0

    def step(self, current_time, step_size):
        super().step(current_time, step_size)
        self.t_now = current_time + step_size
