"""The regular-wave FMU of a floating body: its free-surface elevation and the wave excitation on it.

`orchestrator build` writes, per body file, a short script that subclasses RegularWave with the
body's excitation data module (X(omega) from its BEM solve); nothing here is specific to one body.
"""
import math
from typing import Any

from wec_fmi import CheckedSlave, DefaultExperiment
from wecphys import wave
from wecphys.excitation import EXCITATION, ExcitationCoefficients, WaveTrain, regular_components


class WaveBlock(CheckedSlave):
    """What the regular and the irregular wave share: the body's coefficients, eta and the excitation outputs."""
    train: WaveTrain   # made at initialization
    author = "wec-fmu"
    data: Any = None   # the body's excitation module, set by the per-body subclass
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=100.0, step_size=0.01)

    def _declare_outputs(self):
        #: the water, and the bodies the wave drives (a device's several): a master bounds the power absorbed
        self.water = {"density": self.data.RHO, "gravity": self.data.G, "depth": self.data.WATER_DEPTH,
                      "bodies": len({d.split("__")[0] for d in self.data.DOFS if "__" in d}) or 1}
        self.coefficients = ExcitationCoefficients(self.data.OMEGAS, self.data.X, self.data.DOFS)
        self.output("eta", "m", "Free-surface elevation of the incident wave at the body")
        #: per dof (name, unit, description) of its excitation output: a device's data module names its own
        self.excitation_outputs = [getattr(self.data, "OUTPUTS", EXCITATION)[dof] for dof in self.data.DOFS]
        for name, unit, text in self.excitation_outputs:
            self.output(name, unit, text)

    def band_text(self):
        lo, hi = self.coefficients.band
        return "[%.4g, %.4g] rad/s (periods %.4g to %.4g s)" % (lo, hi, 2 * math.pi / hi, 2 * math.pi / lo)

    def _update(self, t):
        eta, forces = self.train(t)
        self.eta = eta
        for (name, _, _), f in zip(self.excitation_outputs, forces):
            setattr(self, name, f)

    def step(self, current_time, step_size):
        self._update(current_time + step_size)

    def internal_state(self):
        return {"clock": self.train.state()}

    def restore_internal_state(self, data):
        self.train.restore(data["clock"])


class RegularWave(WaveBlock):
    """eta = H/2 ramp(t) cos(2 pi t / T + phase); the excitation Re(X(2 pi / T) eta) from the body's BEM data."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description = ("Regular wave at floating body %s: eta = H/2 ramp(t) cos(2 pi t / T + phase) and the wave "
                            "excitation from the body's BEM excitation coefficients" % self.data.BODY)
        self.parameter("H", 1.75, "m", "Wave height (crest to trough)", 0.0)
        omegas = [float(w) for w in self.data.OMEGAS]
        self.parameter("T", getattr(self.data, "DEFAULT_PERIOD", 3.5), "s", "Wave period (inside the body's BEM band: "
                       "its range)", 2 * math.pi / max(omegas), 2 * math.pi / min(omegas))
        self.parameter("phase", 0.0, "rad", "Phase of the wave at t = 0")
        self.parameter("t_ramp", 0.0, "s", "Cosine start-up ramp duration (0: none)", 0.0)
        self._declare_outputs()

    def initialize(self):
        omega = 2 * math.pi / self.T
        lo, hi = self.coefficients.band
        if not lo <= omega <= hi:
            self.refuse("%s: the period T = %g s (omega = %.4g rad/s) is outside the BEM band of body %s, %s: give "
                        "a period inside it, or solve the body over a wider band"
                        % (self.instance_name, self.T, omega, self.data.BODY, self.band_text()))
        warning = wave.breaking_warning(self.H, self.T)
        if warning:
            self.warn("%s: %s" % (self.instance_name, warning))
        self.train = WaveTrain(regular_components(self.H, self.T, self.phase), self.coefficients, self.t_ramp)
        self._update(self.start_time)
