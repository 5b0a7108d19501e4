"""Radiation memory: the impulse response K(t) from B(omega), and a state-space model of it.

Cummins: F_rad(t) = A_inf q''(t) + integral_0^t K(t - s) q'(s) ds, with K(t) = (2/pi) integral_0^inf
B(omega) cos(omega t) d omega, whose Fourier transform is K(i omega) = B(omega) + i omega (A(omega) - A_inf).
The state-space model x' = A x + B q', F = C x is fitted to that transform over the BEM band by
vector fitting (Gustavsen and Semlyen, 1999: poles relocated by least squares, unstable ones
flipped, residues fitted last), its order the smallest that reproduces both B(omega) and
A(omega) - A_inf within the tolerance (relative L2 over the band). The fits of a body's or a device's entries
make one state space (`fit_radiation`), checked for passivity: the Hermitian part of K(i omega) must have no
negative eigenvalue (within PASSIVITY_TOLERANCE) from 0 to the top of the BEM band, or the radiation could give the
bodies energy. Below the first BEM frequency a fit is free, and that is where fits go wrong (RM3's refined STL:
-30 % at 0.16 rad/s, its grid starting at 0.2): a fit that fails is made again with the data extended towards zero
frequency (B falling as omega^2, A held: the radiation of a body vanishes there), and the better one is kept, said.
What is left (a few tenths of a percent, mostly near zero frequency) is lifted by a low-pass term on each DOF,
delta s_i a / (s + a) with a the first BEM frequency, or the highest of a dip (`passivating_lift`): the state space
is then passive over the band, and the lift falls as a^2 / (omega^2 + a^2) above a.
Written here: the Python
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


def fit_errors(response, omegas, added_mass, damping, added_mass_inf):
    """(error of B, error of A - A_inf): relative L2 over `omegas` of a model's K(i omega) = `response`."""
    omegas, memory = np.asarray(omegas), np.asarray(added_mass) - added_mass_inf
    scale_b, scale_a = np.linalg.norm(damping), np.linalg.norm(memory)
    return (
        float(np.linalg.norm(response.real - damping) / scale_b) if scale_b else 0.0,
        float(np.linalg.norm(response.imag / omegas - memory) / scale_a) if scale_a else 0.0,
    )


#: frequencies the low-frequency extension adds below the first BEM frequency w0 (from w0 / ANCHOR_POINTS up)
ANCHOR_POINTS = 12


def extended_to_zero(omegas, added_mass, damping):
    """The data extended below its first frequency w0 towards zero: B(w) = B(w0) (w / w0)^2, A(w) = A(w0)."""
    w0 = omegas[0]
    low = np.linspace(w0 / ANCHOR_POINTS, w0, ANCHOR_POINTS)[:-1]
    return (
        np.concatenate([low, omegas]),
        np.concatenate([np.full(len(low), added_mass[0]), added_mass]),
        np.concatenate([damping[0] * (low / w0) ** 2, damping]),
    )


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


def fit_state_space(
    omegas, added_mass, damping, added_mass_inf, tolerance=TOLERANCE, max_pairs=MAX_PAIRS, to_zero=False
):
    """The lowest-order StateSpace that reproduces B(omega) and A(omega) - A_inf within `tolerance`, or the
    best one found (its errors say how good) if none up to max_pairs pole pairs does. to_zero: fitted to the data
    `extended_to_zero` (the errors still those over `omegas`)."""
    omegas = np.asarray(omegas, dtype=float)
    added_mass, damping = np.asarray(added_mass, dtype=float), np.asarray(damping, dtype=float)
    fitted = extended_to_zero(omegas, added_mass, damping) if to_zero else (omegas, added_mass, damping)
    f = transfer(fitted[0], fitted[1], fitted[2], added_mass_inf)
    s = 1j * fitted[0]
    # both halves of the frequency axis, so that the fit is that of a real system
    s2, f2 = np.concatenate([s, -s]), np.concatenate([f, f.conj()])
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
        errors = fit_errors(model.response(omegas), omegas, added_mass, damping, added_mass_inf)
        model.error_damping, model.error_added_mass = errors
        worst = max(model.error_damping, model.error_added_mass)
        if best is None or worst < max(best.error_damping, best.error_added_mass):
            best = model
        if worst <= tolerance:
            return model
    return best


#: a state space is passive when the Hermitian part of K(i omega) has no eigenvalue below -PASSIVITY_TOLERANCE times
#: its largest, on PASSIVITY_GRID frequencies from 0 to the top of the BEM band
PASSIVITY_TOLERANCE = 1e-2
PASSIVITY_GRID = 400


def _hermitian_parts(A, B, C, omegas):
    """(K + K^H) / 2 at each frequency [rad/s], K(i omega) = C (i omega - A)^-1 B (an array: omega x m x m)."""
    eye = np.eye(A.shape[0])
    parts = np.empty((len(omegas), B.shape[1], B.shape[1]))
    for k, w in enumerate(omegas):
        K = C @ np.linalg.solve(1j * w * eye - A, B)
        parts[k] = (0.5 * (K + K.conj().T)).real
    return parts


def passivity_margin(A, B, C, top):
    """The smallest eigenvalue of (K + K^H) / 2 over the largest in magnitude, K(i omega) = C (i omega - A)^-1 B, on
    PASSIVITY_GRID frequencies from 0 to `top` [rad/s] (>= 0: passive)."""
    if not A.size:
        return 0.0
    eig = np.linalg.eigvalsh(_hermitian_parts(A, B, C, np.linspace(1e-3, top, PASSIVITY_GRID)))
    largest = float(np.abs(eig).max())
    return float(eig[:, 0].min() / largest) if largest > 0 else 0.0


#: the lift is sized on LIFT_GRID frequencies over the band, LIFT_SAFETY times what closes the deepest dip
LIFT_GRID = 2000
LIFT_SAFETY = 1.05


def coupled_groups(B, C) -> list[list[int]]:
    """The groups of DOFs the state space couples (a state between them: a fitted entry), each a sorted list of DOF
    indices; K(i omega) is block diagonal over them (without body-to-body interaction, each body's at most)."""
    m = B.shape[1]
    link = (np.abs(C) @ np.abs(B)) > 0
    link = link | link.T | np.eye(m, dtype=bool)
    groups, seen = [], set()
    for start in range(m):
        if start in seen:
            continue
        stack, group = [start], []
        while stack:
            k = stack.pop()
            if k not in seen:
                seen.add(k)
                group.append(k)
                stack.extend(int(j) for j in np.nonzero(link[k])[0])
        groups.append(sorted(group))
    return groups


def passivating_lift(A, B, C, top, corner):
    """The low-pass terms that make K(i omega) passive from 0 to `top` [rad/s]: K_ii(s) += delta s_i a / (s + a), one
    state a DOF of each coupled group (coupled_groups) that is not passive, s_i the largest Re K_ii of DOF i (heave
    and pitch weighed alike), a the larger of `corner` (the first BEM frequency, below which a fit is free and where
    its dips are) and the highest frequency of the group's dips, delta the least (times LIFT_SAFETY) that lifts the
    smallest eigenvalue of the group's Hermitian part scaled by the s_i to zero (the lift adds delta a^2 / (omega^2 +
    a^2) to each). The groups that are passive are left as they are. Returns ((A_l, B_l, C_l), the largest delta,
    its a, the DOFs lifted), or (None, 0, 0, []) when the fit is passive."""
    if not A.size:
        return None, 0.0, 0.0, []
    omegas = np.linspace(1e-3, top, LIFT_GRID)
    parts = _hermitian_parts(A, B, C, omegas)
    diagonal = np.einsum("kii->ki", parts)
    peaks = np.maximum(diagonal.max(axis=0), 1e-12 * max(float(diagonal.max()), 1e-300))
    lifted, deltas, corners = [], [], []
    for group in coupled_groups(B, C):
        sub = parts[:, group][:, :, group] / np.sqrt(np.outer(peaks[group], peaks[group]))
        smallest = np.linalg.eigvalsh(sub)[:, 0]
        dips = smallest < 0
        if not dips.any():
            continue
        a = max(float(corner), float(omegas[dips].max()))
        share = a * a / (omegas[dips] ** 2 + a * a)
        delta = LIFT_SAFETY * float(np.max(-smallest[dips] / share))
        lifted += group
        deltas += [delta] * len(group)
        corners += [a] * len(group)
    if not lifted:
        return None, 0.0, 0.0, []
    m, n = B.shape[1], len(lifted)
    B_l, C_l = np.zeros((n, m)), np.zeros((m, n))
    for k, (dof, delta, a) in enumerate(zip(lifted, deltas, corners)):
        B_l[k, dof] = 1.0
        C_l[dof, k] = delta * peaks[dof] * a
    worst = int(np.argmax(deltas))
    return (-np.diag(corners), B_l, C_l), deltas[worst], corners[worst], sorted(lifted)


def assemble(blocks, m):
    """One block-diagonal state space of m inputs and outputs from SISO fits [(input j, output i, StateSpace)]:
    (A, B, C) of x' = A x + B q', F_rad = C x."""
    n = sum(ss.order for _, _, ss in blocks)
    A, B, C = np.zeros((n, n)), np.zeros((n, m)), np.zeros((m, n))
    k = 0
    for j, i, ss in blocks:
        A[k : k + ss.order, k : k + ss.order] = ss.A
        B[k : k + ss.order, j] = ss.B[:, 0]
        C[i, k : k + ss.order] = ss.C[0]
        k += ss.order
    return A, B, C


def fit_radiation(entries, m, top):
    """The radiation memory of m DOFs as one state space: entries [(radiating j, influenced i, omegas [rad/s],
    A(omega), B(omega), A_inf)], each fitted (fit_state_space), assembled, its passivity checked from 0 to `top`
    [rad/s]; when it is not passive, fitted again `to_zero` and the more passive one kept; what it leaves below zero
    lifted (passivating_lift, its states after the fits'). Returns {A, B, C, blocks [(j, i, StateSpace)], passivity
    (the margin, with the lift), passivity_of_the_fit, lift (delta), notes [what was done]}."""
    blocks = [(j, i, fit_state_space(w, a, b, a_inf)) for j, i, w, a, b, a_inf in entries]
    A, B, C = assemble(blocks, m)
    margin, notes = passivity_margin(A, B, C, top), []
    if margin < -PASSIVITY_TOLERANCE:
        again = [(j, i, fit_state_space(w, a, b, a_inf, to_zero=True)) for j, i, w, a, b, a_inf in entries]
        A2, B2, C2 = assemble(again, m)
        margin2 = passivity_margin(A2, B2, C2, top)
        notes.append(
            "the radiation fit was not passive (the Hermitian part of K(i omega) down to %.2g of its largest over "
            "0-%.3g rad/s: it could give the bodies energy); fitted again with the data extended to zero frequency "
            "(B ~ omega^2, A held below %.3g rad/s): %.2g%s"
            % (margin, top, entries[0][2][0], margin2, ", kept" if margin2 > margin else ", not better: the first kept")
        )
        if margin2 > margin:
            A, B, C, blocks, margin = A2, B2, C2, again, margin2
    if margin < -PASSIVITY_TOLERANCE:
        notes.append(
            "the fitted radiation state space alone is not passive within %g: the Hermitian part of K(i omega) has "
            "an eigenvalue down to %.2g of its largest over 0-%.3g rad/s, so the lift that makes it passive (next) "
            "changes the radiation at low frequency by about that much" % (PASSIVITY_TOLERANCE, margin, top)
        )
    lift, delta, corner, lifted = passivating_lift(A, B, C, top, min(entry[2][0] for entry in entries))
    if lift is not None:
        A_l, B_l, C_l = lift
        n = A_l.shape[0]
        A = np.block([[A, np.zeros((A.shape[0], n))], [np.zeros((n, A.shape[0])), A_l]])
        B, C = np.vstack([B, B_l]), np.hstack([C, C_l])
        notes.append(
            "made passive from 0 to %.3g rad/s (the fit alone down to %.2g of its largest eigenvalue) by a low-pass "
            "lift on %s: up to %.2g times its largest radiation damping at zero frequency, falling above %.3g rad/s "
            "(one radiation state a DOF lifted)"
            % (top, margin, "each DOF" if len(lifted) == m else "%d of the %d DOFs" % (len(lifted), m), delta, corner)
        )
    return {
        "A": A,
        "B": B,
        "C": C,
        "blocks": blocks,
        "passivity": passivity_margin(A, B, C, top),
        "passivity_of_the_fit": margin,
        "lift": delta,
        "notes": notes,
    }


#: a passivity lift above this fraction of the largest damping is said in every run of the FMUs
WARN_LIFT = 0.01


def tolerance_notes(fits: dict, where: str = "") -> list:
    """The notes of the fits (entry -> (order, error of B, error of A - A_inf, ...)) that miss TOLERANCE."""
    return [
        "radiation fit of %s%s misses the %g %% tolerance: order %d, errors %.2g %% (damping) and %.2g %% (added mass)"
        % (key, where, 100 * TOLERANCE, fit[0], 100 * fit[1], 100 * fit[2])
        for key, fit in fits.items()
        if max(fit[1], fit[2]) > TOLERANCE
    ]


def data_warnings(missed: list, lift: float, prefix: str = "") -> list:
    """What every run of a body's or a device's FMUs repeats in its warnings: the tolerance_notes of its fits, and the
    passivity lift when above WARN_LIFT of the largest damping (a smaller one changes the data by less than the fit's
    own errors)."""
    if lift > WARN_LIFT:
        return [
            *missed,
            "%sthe radiation state space is lifted by %.3g of its largest damping to be passive" % (prefix, lift),
        ]
    return list(missed)
