"""LinearGenerator FMU: a coil moving in a parabolic flux density (Faraday's law)."""
from wec_fmi import CheckedSlave, DefaultExperiment, balance_loader_reference
from wecphys.generator import CoilCircuit, default_curvature, flux_density

balance_loader_reference(globals(), locals())  # see wec_fmi.balance_loader_reference


class LinearGenerator(CheckedSlave):
    author = "wec-fmu"
    description = ("Linear generator: emf = N B(z) l v, L di/dt = emf - (R + R_load) i, B(z) = B0 - a z^2; "
                   "P = R_load i^2, reaction force F_pto = N B(z) l i. Integrated exactly over each step "
                   "with z and v held.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=10.0, step_size=0.001)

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
        self.parameter("a", default_curvature(0.75, 2.0), "T/m2", "Curvature of B(z) = B0 - a z^2 (default B0 / z_max^2, z_max = 2 m)",
                       0.0)
        self.parameter("i0", 0.0, "A", "Initial coil current")
        self.input("z", "m", "Buoy heave displacement")
        self.input("v", "m/s", "Buoy heave velocity")
        self.output("emf", "V", "Induced voltage N B(z) l v")
        self.output("i", "A", "Coil current")
        self.output("P", "W", "Electric power in the load R_load i^2")
        self.output("E", "J", "Energy delivered to the load since the start")
        self.output("E_coil", "J", "Energy dissipated in the coil resistance since the start")
        self.output("E_mag", "J", "Magnetic energy stored in the coil L i^2 / 2")
        self.output("E_in", "J", "Work of the induced voltage on the circuit since the start")
        self.output("F_pto", "N", "Reaction force on the buoy N B(z) l i (opposes positive heave)")
        self.output("B", "T", "Flux density at the coil B(z)")
        self.circuit = None

    def exit_initialization_mode(self):
        self.check_parameters()
        if self.R + self.R_load <= 0.0:
            self.refuse("%s: R + R_load = %g Ohm must be > 0 (a superconducting short circuit has no "
                        "finite current response)" % (self.instance_name, self.R + self.R_load))
        self.circuit = CoilCircuit(self.N, self.l, self.R, self.L, self.R_load, self.B0, self.a, self.i0)
        self._publish()

    def internal_state(self):
        return {} if self.circuit is None else self.circuit.state()

    def restore_internal_state(self, data):
        if data:
            if self.circuit is None:
                self.circuit = CoilCircuit(self.N, self.l, self.R, self.L, self.R_load, self.B0, self.a, self.i0)
            self.circuit.restore(data)
            self._publish()

    def _publish(self):
        c = self.circuit
        self.i = c.i
        self.emf = c.emf(self.z, self.v)
        self.B = flux_density(self.z, c.B0, c.a)
        self.F_pto = c.force(self.z)
        self.P = c.R_load * c.i * c.i
        self.E, self.E_coil, self.E_in = c.E_load, c.E_coil, c.E_input
        self.E_mag = c.magnetic_energy()

    def do_step(self, current_time, step_size):
        self.circuit.advance(self.z, self.v, step_size)
        self._publish()
        return True
