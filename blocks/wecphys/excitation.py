"""Wave excitation of a floating body from its BEM excitation coefficients (standard library only).

Convention: a wave eta(t) = Re(a e^{i (omega t + phase)}) at the body exerts the force
F(t) = Re(X(omega) a e^{i (omega t + phase)}) on each degree of freedom, X in N/m (or N.m/m).
This is the e^{+i omega t} convention; Capytaine's is e^{-i omega t}, whose X is the conjugate
(orchestrator.hydro converts when it writes the body's data module).
"""
import math
from operator import mul

from .wave import ramp

#: a body's outputs of the excitation of each degree of freedom: (name, unit, description); a device's data module
#: names its own (OUTPUTS)
EXCITATION = {"heave": ("F_exc", "N", "Wave excitation force on the body (heave)"),
              "pitch": ("M_exc", "N.m", "Wave excitation moment on the body (pitch)")}


class ExcitationCoefficients:
    """X(omega) per degree of freedom on the BEM frequency grid, interpolated linearly in omega."""

    def __init__(self, omegas, coefficients, dofs=None):
        """omegas: increasing [rad/s]; coefficients: {dof: [(re, im), ...]} on that grid; dofs: their order (the
        outputs'), by default the mapping's."""
        self.omegas = list(omegas)
        self.dofs = list(coefficients if dofs is None else dofs)
        self._re = {d: [c[0] for c in coefficients[d]] for d in self.dofs}
        self._im = {d: [c[1] for c in coefficients[d]] for d in self.dofs}

    @property
    def band(self):
        return self.omegas[0], self.omegas[-1]

    def __call__(self, dof, omega):
        """X of `dof` at omega [rad/s] (ValueError outside the computed band)."""
        ws = self.omegas
        if not ws[0] <= omega <= ws[-1]:
            raise ValueError("omega = %g rad/s is outside the BEM band [%g, %g] rad/s" % (omega, ws[0], ws[-1]))
        lo, hi = 0, len(ws) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if ws[mid] <= omega:
                lo = mid
            else:
                hi = mid
        t = (omega - ws[lo]) / (ws[hi] - ws[lo])
        re, im = self._re[dof], self._im[dof]
        return complex(re[lo] + t * (re[hi] - re[lo]), im[lo] + t * (im[hi] - im[lo]))


#: a wave train evaluates its phases exactly at least every RESYNC calls (between, it rotates them)
RESYNC = 1000
#: a time step within this fraction of the last one reuses its rotation
SAME_STEP = 1e-9


class WaveTrain:
    """A sea of regular components at the body: eta(t) and the excitation of every dof.

    components: [(omega [rad/s], amplitude [m], phase [rad])], all inside the BEM band. Each output (eta, then
    each dof's excitation) is the real part of a sum of phasors c_k e^{i theta_k(t)}, c_k its coefficient of
    component k. Between exact evaluations (every RESYNC calls, and whenever the time step changes) each phasor is
    advanced by a rotation e^{i omega dt}: a complex product a component and output instead of a cosine and a sine.
    """

    def __init__(self, components, coefficients, t_ramp=0.0):
        self.coefficients = coefficients
        self.t_ramp = t_ramp
        self.omega = [w for w, _, _ in components]
        self.phase = [p for _, _, p in components]
        self.amplitude = [a for _, a, _ in components]
        # per output its coefficients: eta = Re sum a e^{i theta}, F = Re sum a X e^{i theta}
        self._coefficients = [[complex(a) for a in self.amplitude]] + [
            [coefficients(dof, w) * a for w, a, _ in components] for dof in coefficients.dofs]
        self.clock = None   # (t, [each output's phasors], the step dt of the rotation or None, calls since exact)
        self._rotation = []

    def _exact(self, t):
        u = [complex(math.cos(w * t + p), math.sin(w * t + p)) for w, p in zip(self.omega, self.phase)]
        return [list(map(mul, c, u)) for c in self._coefficients]

    def _phasors(self, t):
        clock = self.clock
        if clock is None or clock[3] >= RESYNC or t <= clock[0]:
            self.clock = (t, self._exact(t), None, 0)
            return self.clock[1]
        last, phasors, step, calls = clock
        dt = t - last
        if step is None or abs(dt - step) > SAME_STEP * step:
            step = dt
            self._rotation = [complex(math.cos(w * dt), math.sin(w * dt)) for w in self.omega]
        elif not self._rotation:
            self._rotation = [complex(math.cos(w * step), math.sin(w * step)) for w in self.omega]
        rotation = self._rotation
        phasors = [list(map(mul, v, rotation)) for v in phasors]
        self.clock = (t, phasors, step, calls + 1)
        return phasors

    def __call__(self, t):
        """(eta [m], [excitation of each dof]) at time t [s] (called at increasing times, as a step's end)."""
        eta, *forces = self._phasors(t)
        k = ramp(t, self.t_ramp)
        return k * sum(eta).real, [k * sum(v).real for v in forces]

    def state(self):
        """The clock (FMU states): a restored train continues as the original would. The phasors stay complex
        (no list of them is changed in place, so none is copied); serialized they are [real, imaginary] pairs."""
        if self.clock is None:
            return None
        t, phasors, step, calls = self.clock
        return [t, phasors, step, calls]

    def restore(self, data):
        self._rotation = []
        if data is None:
            self.clock = None
            return
        t, phasors, step, calls = data
        if len(phasors) != len(self._coefficients):
            raise ValueError("the wave's state holds %d outputs, this wave has %d" % (len(phasors),
                                                                                   len(self._coefficients)))
        self.clock = (float(t), [[u if isinstance(u, complex) else complex(float(u[0]), float(u[1])) for u in v]
                                 for v in phasors], None if step is None else float(step), int(calls))


def regular_components(H, T, phase=0.0):
    """The one component of a regular wave of height H [m] and period T [s]."""
    return [(2.0 * math.pi / T, H / 2.0, phase)]

