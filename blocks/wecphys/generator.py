"""Linear generator: coil in a parabolic flux density, driven by the buoy's heave."""
import math


def flux_density(z, B0, a):
    """B(z) = B0 - a z^2 [T]: a negative parabola with offset B0 (paper)."""
    return B0 - a * z * z


def default_curvature(B0, z_max):
    """Our choice a = B0 / z_max^2 [T/m2]: B falls to zero at the end of the travel."""
    return B0 / (z_max * z_max)


def paper_load_rule(T, R, L):
    """Load resistance R_load = omega L + 10 R [ohm]; fits both of the paper's loads."""
    return 2.0 * math.pi / T * L + 10.0 * R


#: The paper's load resistances [ohm] by wave period [s].
PAPER_LOADS = {1.5: 2.4606, 3.5: 1.317}


def paper_load(T):
    """The paper's R_load for period T [s]; the load rule for periods it does not list."""
    for period, load in PAPER_LOADS.items():
        if abs(period - T) < 1e-9:
            return load
    return paper_load_rule(T, 0.045, 0.48)


class CoilCircuit:
    """The coil and load: L di/dt = emf - (R + R_load) i, emf = N B(z) l v (l: `length`, the coil's active
    length [m]).

    Over one step the inputs z and v are held, so the ODE is linear with constant
    coefficients and is integrated exactly (and so are the energies).
    """

    def __init__(self, N, length, R, L, R_load, B0, a, i0=0.0):
        self.N, self.length, self.R, self.L = N, length, R, L
        self.R_load, self.B0, self.a = R_load, B0, a
        self.i = i0
        self.E_load = 0.0   # J, energy delivered to the load
        self.E_coil = 0.0   # J, energy dissipated in the coil resistance
        self.E_input = 0.0  # J, work of the emf on the circuit, integral of emf i dt

    def state(self):
        """The circuit's state as plain data (for FMU states)."""
        return {"i": self.i, "E_load": self.E_load, "E_coil": self.E_coil, "E_input": self.E_input}

    def restore(self, data):
        self.i, self.E_load = float(data["i"]), float(data["E_load"])
        self.E_coil, self.E_input = float(data["E_coil"]), float(data["E_input"])

    def force_factor(self, z):
        """N B(z) l [N/A = V s/m]: emf per unit speed and force per unit current."""
        return self.N * flux_density(z, self.B0, self.a) * self.length

    def emf(self, z, v):
        """Induced voltage [V]."""
        return self.force_factor(z) * v

    def force(self, z):
        """Reaction force on the buoy, F_pto = N B(z) l i [N]."""
        return self.force_factor(z) * self.i

    def magnetic_energy(self):
        """Energy stored in the coil, L i^2 / 2 [J]."""
        return 0.5 * self.L * self.i * self.i

    def advance(self, z, v, dt):
        """Integrate the current exactly over dt [s] with z [m] and v [m/s] held."""
        r_total = self.R + self.R_load
        e = self.emf(z, v)
        i_inf = e / r_total
        tau = self.L / r_total
        x = dt / tau
        decay = math.exp(-x)
        c = self.i - i_inf
        # integrals over the step of i and of i^2, with i(s) = i_inf + c exp(-s / tau)
        one_minus = -math.expm1(-x)
        one_minus_2 = -math.expm1(-2.0 * x)
        int_i = i_inf * dt + c * tau * one_minus
        int_i2 = i_inf * i_inf * dt + 2.0 * i_inf * c * tau * one_minus + c * c * 0.5 * tau * one_minus_2
        self.E_load += self.R_load * int_i2
        self.E_coil += self.R * int_i2
        self.E_input += e * int_i
        self.i = i_inf + c * decay
