"""A linear power take-off on a joint: a spring and a damper, F = k x + c v, within a force limit."""


def pto_force(x, v, c, k, force_limit=0.0):
    """The PTO's reaction on its joint, F = k x + c v [N or N.m] (opposing a positive x, v), clipped to
    |F| <= force_limit when force_limit > 0."""
    force = k * x + c * v
    if force_limit > 0.0:
        return max(-force_limit, min(force_limit, force))
    return force
