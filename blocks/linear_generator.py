"""LinearGenerator FMU: a coil moving in a parabolic flux density (Faraday's law)."""
from wec_fmi import CheckedSlave, DefaultExperiment, balance_loader_reference
from wecphys.generator import CoilCircuit, default_curvature, flux_density

balance_loader_reference(globals(), locals())  # see wec_fmi.balance_loader_reference


class LinearGenerator(CheckedSlave):
    circuit: CoilCircuit   # made at initialization
    author = "wec-fmu"
    description = ("Linear generator: emf = N B(z) l v, L di/dt = emf - (R + R_load) i, B(z) = B0 - a z^2 over the "
                   "travel |z| <= z_max; P = R_load i^2, reaction force F_pto = N B(z) l i. Integrated exactly over "
                   "each step with z and v held.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=10.0, step_size=0.001)
    step_publishes_outputs = True   # step() takes the inputs as they are and publishes every output

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.parameter("N", 200.0, "1", "Number of coil turns", 0.0, exclusive_min=True)
        self.parameter("l", 0.4823, "m", "Length of conductor per turn in the field (coil length)", 0.0,
                       exclusive_min=True)
        self.parameter("R", 0.045, "Ohm", "Coil resistance", 0.0)
        self.parameter("L", 0.48, "H", "Coil inductance", 0.0, exclusive_min=True)
        self.parameter("R_load", 1.317, "Ohm", "Load resistance (paper: 1.317 for T = 3.5 s, 2.4606 for T = 1.5 s)",
                       0.0)
        self.parameter("B0", 0.75, "T", "Flux density at z = 0 (parabola offset)", 0.0)
        self.parameter("z_max", 2.0, "m", "Travel the generator is built for, |z| <= z_max (give it the buoy's "
                       "travel limit)", 0.0, exclusive_min=True)
        self.parameter("a", default_curvature(0.75, 2.0), "T/m2", "Curvature of B(z) = B0 - a z^2; unless set, "
                       "B0 / z_max^2 (B falls to zero at the end of the travel; the start value is that of the "
                       "default B0 and z_max)", 0.0)
        self.parameter("i0", 0.0, "A", "Initial coil current")
        self.input("z", "m", "Buoy heave displacement")
        self.input("v", "m/s", "Buoy heave velocity")
        self.output("emf", "V", "Induced voltage N B(z) l v", depends_on=("z", "v"))
        self.output("i", "A", "Coil current")
        self.output("P", "W", "Electric power in the load R_load i^2")
        self.output("E", "J", "Energy delivered to the load since the start", accumulated=True)
        self.output("E_coil", "J", "Energy dissipated in the coil resistance since the start", accumulated=True)
        self.output("E_mag", "J", "Magnetic energy stored in the coil L i^2 / 2")
        self.output("E_in", "J", "Work of the induced voltage on the circuit since the start", accumulated=True)
        self.energy_books = {"work": ["E_in:v"], "stored": ["E_mag"], "dissipated": ["E", "E_coil"]}
        self.output("F_pto", "N", "Reaction force on the buoy N B(z) l i (opposes positive heave)", depends_on=("z",))
        self.output("B", "T", "Flux density at the coil B(z)", depends_on=("z",))
        self._sign_warned = False

    def initialize(self):
        if self.R + self.R_load <= 0.0:
            self.refuse("%s: R + R_load = %g Ohm must be > 0 (a superconducting short circuit has no "
                        "finite current response)" % (self.instance_name, self.R + self.R_load))
        if "a" not in self.explicitly_set:
            self.a = default_curvature(self.B0, self.z_max)
        elif self.a * self.z_max ** 2 > self.B0:
            self.refuse("%s: B(z) = B0 - a z^2 changes sign at |z| = %.4g m, inside the travel z_max = %g m "
                        "(B0 = %g T, a = %g T/m2): lower a to at most B0 / z_max^2 = %g T/m2, or leave it unset"
                        % (self.instance_name, (self.B0 / self.a) ** 0.5, self.z_max, self.B0, self.a,
                           default_curvature(self.B0, self.z_max)))
        self.circuit = CoilCircuit(self.N, self.l, self.R, self.L, self.R_load, self.B0, self.a, self.i0)
        self._publish()

    def internal_state(self):
        return {"circuit": self.circuit.state(), "sign_warned": self._sign_warned}

    def restore_internal_state(self, data):
        self.circuit = CoilCircuit(self.N, self.l, self.R, self.L, self.R_load, self.B0, self.a, self.i0)
        self.circuit.restore(data["circuit"])
        self._sign_warned = bool(data["sign_warned"])
        self._publish()

    def inputs_changed(self):
        self.emf = self.circuit.emf(self.z, self.v)
        self.B = flux_density(self.z, self.circuit.B0, self.circuit.a)
        self.F_pto = self.circuit.force(self.z)

    def _publish(self):
        c = self.circuit
        self.i = c.i
        self.inputs_changed()
        self.P = c.R_load * c.i * c.i
        self.E, self.E_coil, self.E_in = c.E_load, c.E_coil, c.E_input
        self.E_mag = c.magnetic_energy()

    def step(self, current_time, step_size):
        if not self._sign_warned and flux_density(self.z, self.circuit.B0, self.circuit.a) < 0.0:
            self._sign_warned = True
            self.warn("%s: B(z) = %.4g T < 0 at z = %.4g m (t = %g s), beyond the generator's travel z_max = %g m: "
                      "the flux density changed sign; give the generator the buoy's travel (its z_max)"
                      % (self.instance_name, flux_density(self.z, self.circuit.B0, self.circuit.a), self.z,
                         current_time, self.z_max))
        self.circuit.advance(self.z, self.v, step_size)
        self._publish()
