"""A linear mooring (WEC-Sim's mooring matrix): a 6 x 6 stiffness and damping and a pretension about a point of a
body, F = F0 - K x - C v, x and v the point's displacement from its still-water position and its velocity (surge,
sway, heave [m, m/s]; roll, pitch, yaw [rad, rad/s], small angles), F the force [N] and moment [N.m] on the body.

Its energy books: the body's work on the mooring, -F.v, is the change of the stored x.K_s.x / 2 - F0.x (K_s the
symmetric part of K) plus the dissipated v.C.v + x.K_a.v (K_a the antisymmetric part: a circulatory stiffness
stores nothing)."""

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def mooring_force(stiffness, damping, pretension, x, v):
    """F = F0 - K x - C v: the six force and moment components on the body [N, N.m]; stiffness and damping are
    6 x 6 (rows the force, columns the motion), pretension six, x and v six."""
    return [f0 - sum(k * a for k, a in zip(krow, x)) - sum(c * b for c, b in zip(crow, v))
            for f0, krow, crow in zip(pretension, stiffness, damping)]


def stored_energy(stiffness, pretension, x):
    """x.K_s.x / 2 - F0.x [J]: the energy the mooring stores at the displacement x."""
    elastic = sum(0.5 * x[i] * stiffness[i][j] * x[j] for i in range(6) for j in range(6))
    return elastic - sum(f0 * a for f0, a in zip(pretension, x))


def dissipated_power(stiffness, damping, x, v):
    """v.C.v + x.K_a.v [W]: the power the mooring takes that it does not store."""
    circulatory = sum(x[i] * 0.5 * (stiffness[i][j] - stiffness[j][i]) * v[j] for i in range(6) for j in range(6))
    return sum(v[i] * damping[i][j] * v[j] for i in range(6) for j in range(6)) + circulatory
