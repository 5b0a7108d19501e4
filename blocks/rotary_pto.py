"""RotaryPTO FMU: the LinearPTO on a revolute joint (N.m, rad)."""
from linear_pto import LinearPTO
from wec_fmi import balance_loader_reference

balance_loader_reference(globals(), locals())  # see wec_fmi.balance_loader_reference


class RotaryPTO(LinearPTO):
    """F_pto = k x + c v [N.m] on a hinge (x in rad, v in rad/s)."""
    UNITS = ("revolute", "rad", "rad/s", "N.m", "N.m/rad", "N.m.s/rad")
