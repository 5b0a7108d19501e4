"""A linear power take-off on a joint: a spring and a damper, F = k x + c v, a stroke guard, a force limit, and the
efficiency of its conversion."""


def pto_force(x, v, c, k, force_limit=0.0, x_max=0.0, k_guard=0.0):
    """The PTO's reaction on its joint, F = k x + c v [N or N.m] (opposing a positive x, v), plus the stroke guard
    k_guard (|x| - x_max) beyond |x| = x_max when x_max > 0, clipped to |F| <= force_limit when force_limit > 0."""
    force = k * x + c * v
    if x_max > 0.0 and abs(x) > x_max:
        force += k_guard * (x - x_max if x > 0.0 else x + x_max)
    if force_limit > 0.0:
        return max(-force_limit, min(force_limit, force))
    return force


def electric_power(mechanical, eta):
    """The power delivered [W] for a mechanical power absorbed [W]: eta P when absorbing, P / eta when driving (a
    reactive PTO draws more than it gives the body)."""
    return eta * mechanical if mechanical >= 0.0 else mechanical / eta


class Latching:
    """When the joint's rate crosses zero the PTO holds it (a damping c_latch) for t_latch [s], or until the holding
    force exceeds force_release [N] (0: never); then it lets go (WEC-Sim's latching, as a PTO block)."""

    def __init__(self, t_latch, force_release=0.0):
        self.t_latch, self.force_release = t_latch, force_release
        self.until = None  # s: the time the current latch ends, None when free
        self.v_last = 0.0
        self.count = 0

    def state(self):
        return {"until": self.until, "v_last": self.v_last, "count": self.count}

    def restore(self, data):
        self.until = None if data["until"] is None else float(data["until"])
        self.v_last, self.count = float(data["v_last"]), int(data["count"])

    def update(self, t, v, holding_force):
        """Latch or release for the rate v at time t [s]; returns whether the joint is held."""
        if self.until is not None and (t >= self.until or (0.0 < self.force_release < abs(holding_force))):
            self.until = None
        elif self.until is None and self.v_last * v < 0.0:
            self.until = t + self.t_latch
            self.count += 1
        self.v_last = v
        return self.until is not None


class Declutching:
    """After each zero crossing of the joint's rate the PTO is off for `fraction` of the half-cycle (the time
    between the last two crossings), then on."""

    def __init__(self, fraction):
        self.fraction = fraction
        self.crossings = []  # the times of the last two zero crossings [s]
        self.v_last = 0.0

    def state(self):
        return {"crossings": list(self.crossings), "v_last": self.v_last}

    def restore(self, data):
        self.crossings = [float(t) for t in data["crossings"]]
        self.v_last = float(data["v_last"])

    def update(self, t, v):
        """Whether the PTO acts at time t [s] for the rate v."""
        if self.v_last * v < 0.0:
            self.crossings = (self.crossings + [t])[-2:]
        self.v_last = v
        if len(self.crossings) < 2:
            return True
        half = self.crossings[1] - self.crossings[0]
        return t - self.crossings[1] >= self.fraction * half
