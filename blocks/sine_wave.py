"""SineWave FMU: the paper's regular-wave excitation force (eq. 16) and torque."""
from wec_fmi import CheckedSlave, DefaultExperiment, balance_loader_reference
from wecphys import wave

balance_loader_reference(globals(), locals())  # see wec_fmi.balance_loader_reference


class SineWave(CheckedSlave):
    author = "wec-fmu"
    description = ("Regular wave excitation: F = E_w * width * ramp(t) * sin(2 pi t / T + phase), "
                   "E_w = rho g H^2 / 8 (paper eq. 16); tau = lever * F")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=0.001)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.parameter("H", 1.75, "m", "Wave height (crest to trough)", 0.0)
        self.parameter("T", 3.5, "s", "Wave period (a gravity wave: %g s or longer)" % wave.MIN_PERIOD,
                       wave.MIN_PERIOD)
        self.parameter("rho", 1030.0, "kg/m3", "Sea water density", 0.0, exclusive_min=True)
        self.parameter("g", 9.81, "m/s2", "Gravitational acceleration", 0.0, exclusive_min=True)
        self.parameter("width", 1.0, "m", "Crest width turning E_w [J/m2 = N/m] into a force amplitude [N]", 0.0)
        self.parameter("phase", 0.0, "rad", "Phase of the sine at t = 0")
        self.parameter("t_ramp", 0.0, "s", "Cosine start-up ramp duration (0: no ramp, as in the paper)", 0.0)
        self.parameter("lever", 0.5, "m", "Lever arm turning the force into the pitch torque tau = lever * F")
        self.output("F", "N", "Wave excitation force")
        self.output("tau", "N.m", "Wave excitation torque about the pitch axis")
        self.output("eta", "m", "Free-surface elevation at the buoy")
        self.output("E_w", "J/m2", "Wave energy density rho g H^2 / 8")
        self.output("amplitude", "N", "Force amplitude E_w * width")

    def initialize(self):
        warning = wave.breaking_warning(self.H, self.T, self.g)
        if warning:
            self.warn("%s: %s" % (self.instance_name, warning))
        self.E_w = wave.wave_energy_density(self.H, self.rho, self.g)
        self.amplitude = self.E_w * self.width
        self._update(self.start_time)

    def _update(self, t):
        self.F = wave.wave_force(t, self.amplitude, self.T, self.phase, self.t_ramp)
        self.tau = self.lever * self.F
        self.eta = wave.surface_elevation(t, self.H, self.T, self.phase, self.t_ramp)

    def step(self, current_time, step_size):
        self._update(current_time + step_size)
