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
