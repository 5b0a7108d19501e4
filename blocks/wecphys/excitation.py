"""Wave excitation of a floating body from its BEM excitation coefficients (standard library only).

Convention: a wave eta(t) = Re(a e^{i (omega t + phase)}) at the body exerts the force
F(t) = Re(X(omega) a e^{i (omega t + phase)}) on each degree of freedom, X in N/m (or N.m/m).
This is the e^{+i omega t} convention; Capytaine's is e^{-i omega t}, whose X is the conjugate
(orchestrator.hydro converts when it writes the body's data module).
"""
import math

from .wave import ramp


class ExcitationCoefficients:
    """X(omega) per degree of freedom on the BEM frequency grid, interpolated linearly in omega."""

    def __init__(self, omegas, coefficients):
        """omegas: increasing [rad/s]; coefficients: {dof: [(re, im), ...]} on that grid."""
        self.omegas = list(omegas)
        self.dofs = list(coefficients)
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


class WaveTrain:
    """A sea of regular components at the body: eta(t) and the excitation of every dof.

    components: [(omega [rad/s], amplitude [m], phase [rad])], all inside the BEM band.
    """

    def __init__(self, components, coefficients, t_ramp=0.0):
        self.coefficients = coefficients
        self.t_ramp = t_ramp
        self.omega = [w for w, _, _ in components]
        self.phase = [p for _, _, p in components]
        self.amplitude = [a for _, a, _ in components]
        # a Re(X) and a Im(X) per dof: a |X| cos(theta + arg X) = a Re(X) cos(theta) - a Im(X) sin(theta)
        self._terms = []
        for dof in coefficients.dofs:
            xs = [coefficients(dof, w) * a for w, a, _ in components]
            self._terms.append(([x.real for x in xs], [x.imag for x in xs]))

    def __call__(self, t):
        """(eta [m], [excitation of each dof]) at time t [s]."""
        cos, sin = math.cos, math.sin
        thetas = [w * t + p for w, p in zip(self.omega, self.phase)]
        c = [cos(x) for x in thetas]
        eta = sum(a * ci for a, ci in zip(self.amplitude, c))
        forces = []
        if self._terms:
            s = [sin(x) for x in thetas]
            for re, im in self._terms:
                forces.append(sum(r * ci - i * si for r, ci, i, si in zip(re, c, im, s)))
        k = ramp(t, self.t_ramp)
        return k * eta, [k * f for f in forces]


def regular_components(H, T, phase=0.0):
    """The one component of a regular wave of height H [m] and period T [s]."""
    return [(2.0 * math.pi / T, H / 2.0, phase)]

