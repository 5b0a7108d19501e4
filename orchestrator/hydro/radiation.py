"""Radiation memory: the impulse response K(t) from B(omega), and a state-space model of it.

Cummins: F_rad(t) = A_inf q''(t) + integral_0^t K(t - s) q'(s) ds, with K(t) = (2/pi) integral_0^inf
B(omega) cos(omega t) d omega, whose Fourier transform is K(i omega) = B(omega) + i omega (A(omega) - A_inf).
The state-space model x' = A x + B q', F = C x is fitted to that transform over the BEM band by
vector fitting (Gustavsen and Semlyen, 1999: poles relocated by least squares, unstable ones
flipped, residues fitted last), its order the smallest that reproduces both B(omega) and
A(omega) - A_inf within the tolerance (relative L2 over the band). Written here: the Python
libraries at hand (scipy, Capytaine, MHKiT) have no rational fit of a frequency response; WEC-Sim's
(MATLAB) realizes K(t) by Hankel singular values instead.
"""

from dataclasses import dataclass

import numpy as np

TOLERANCE = 0.02  # relative L2 error of B and of A - A_inf over the band
MAX_PAIRS = 12  # complex pole pairs at most (order 24)
ITERATIONS = 20  # pole relocations per order


def impulse_response(omegas, damping, times):
    """K(t) = (2/pi) integral B(omega) cos(omega t) d omega over the computed band (trapezoid) [N/m/s]."""
    omegas, damping = np.asarray(omegas), np.asarray(damping)
    return np.array([2.0 / np.pi * np.trapezoid(damping * np.cos(omegas * t), omegas) for t in np.atleast_1d(times)])


def transfer(omegas, added_mass, damping, added_mass_inf):
    """K(i omega) = B(omega) + i omega (A(omega) - A_inf) on the BEM grid."""
    omegas = np.asarray(omegas)
    return np.asarray(damping) + 1j * omegas * (np.asarray(added_mass) - added_mass_inf)


@dataclass
class StateSpace:
    """x' = A x + B u, y = C x (u: a velocity, y: a force); and how well it fits."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    error_damping: float  # relative L2 error of B(omega) over the band
    error_added_mass: float  # relative L2 error of A(omega) - A_inf over the band

    @property
    def order(self):
        return self.A.shape[0]

    def response(self, omegas):
        """The model's K(i omega)."""
        eye = np.eye(self.order)
        return np.array([(self.C @ np.linalg.solve(1j * w * eye - self.A, self.B)).item() for w in omegas])


def _relocate(s, f, poles):
    """One vector-fitting pole relocation: the zeros of sigma(s), sigma f ~ sum c/(s - a), sigma = 1 + sum c~/(s - a)."""
    basis = 1.0 / (s[:, None] - poles[None, :])
    lhs = np.hstack([basis, -f[:, None] * basis])
    c_tilde = np.linalg.lstsq(lhs, f, rcond=None)[0][len(poles) :]
    zeros = np.linalg.eigvals(np.diag(poles) - np.ones((len(poles), 1)) @ c_tilde[None, :])
    return np.where(zeros.real > 0, -zeros.conj(), zeros)  # unstable poles flipped into the left half plane


def _pair_up(poles):
    """Poles as conjugate pairs (one of each, positive imaginary part) and real ones."""
    pairs = sorted((p for p in poles if p.imag > 1e-9 * abs(p)), key=lambda p: p.imag)
    reals = [p.real for p in poles if abs(p.imag) <= 1e-9 * abs(p)]
    return pairs, reals


def _realize(s, f, pairs, reals):
    """Residues of fixed poles by real least squares, and the real state space they make."""
    columns = []
    for a in pairs:  # r/(s-a) + conj(r)/(s-conj a) = Re r (1/(s-a) + 1/(s-a*)) + Im r (i/(s-a) - i/(s-a*))
        columns += [1 / (s - a) + 1 / (s - a.conjugate()), 1j / (s - a) - 1j / (s - a.conjugate())]
    columns += [1 / (s - a) for a in reals]
    M = np.array(columns).T
    x = np.linalg.lstsq(np.vstack([M.real, M.imag]), np.concatenate([f.real, f.imag]), rcond=None)[0]
    n = 2 * len(pairs) + len(reals)
    A, B, C = np.zeros((n, n)), np.zeros((n, 1)), np.zeros((1, n))
    for k, a in enumerate(pairs):
        i = 2 * k
        A[i : i + 2, i : i + 2] = [[a.real, a.imag], [-a.imag, a.real]]
        B[i, 0] = 2.0
        C[0, i : i + 2] = [x[i], x[i + 1]]
    for k, a in enumerate(reals):
        i = 2 * len(pairs) + k
        A[i, i], B[i, 0], C[0, i] = a, 1.0, x[2 * len(pairs) + k]
    return A, B, C


def fit_state_space(omegas, added_mass, damping, added_mass_inf, tolerance=TOLERANCE, max_pairs=MAX_PAIRS):
    """The lowest-order StateSpace that reproduces B(omega) and A(omega) - A_inf within `tolerance`, or the
    best one found (its errors say how good) if none up to max_pairs pole pairs does."""
    omegas = np.asarray(omegas, dtype=float)
    f = transfer(omegas, added_mass, damping, added_mass_inf)
    s = 1j * omegas
    # both halves of the frequency axis, so that the fit is that of a real system
    s2, f2 = np.concatenate([s, -s]), np.concatenate([f, f.conj()])
    scale_b = np.linalg.norm(damping)
    scale_a = np.linalg.norm(np.asarray(added_mass) - added_mass_inf)
    best = None
    for n_pairs in range(1, max_pairs + 1):
        beta = np.linspace(omegas[0], omegas[-1], n_pairs)
        poles = np.concatenate([-beta / 100 + 1j * beta, -beta / 100 - 1j * beta])
        for _ in range(ITERATIONS):
            poles = _relocate(s2, f2, poles)
        pairs, reals = _pair_up(poles)
        A, B, C = _realize(s2, f2, pairs, reals)
        if np.any(np.linalg.eigvals(A).real >= 0):
            continue
        model = StateSpace(A, B, C, 0.0, 0.0)
        fit = model.response(omegas)
        model.error_damping = float(np.linalg.norm(fit.real - damping) / scale_b) if scale_b else 0.0
        model.error_added_mass = (
            float(np.linalg.norm(fit.imag / omegas - (np.asarray(added_mass) - added_mass_inf)) / scale_a)
            if scale_a
            else 0.0
        )
        worst = max(model.error_damping, model.error_added_mass)
        if best is None or worst < max(best.error_damping, best.error_added_mass):
            best = model
        if worst <= tolerance:
            return model
    return best
