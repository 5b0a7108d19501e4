"""The exact step of a linear time-invariant buoy over a step with its inputs held (zero-order hold).

A floating body or a device without drag is linear about its equilibrium: with the state s = (q, q', x) (x the
radiation states) and the inputs u held over a step, s' = F s + G u, so s(t + h) = e^{M h} (s, u) with
M = [[F, G], [0, 0]]: one matrix product a step, exact, where RK4 takes four evaluations of the derivative.
The energy books of the step are exact too: an input's work is u_i times its joints' travel (u is held), and
the damping loss and the radiated energy, integrals of quadratic forms z^T Q z of z = (s, u), are z^T W z with
W = int_0^h e^{M^T t} Q e^{M t} dt (Van Loan, IEEE Trans. Autom. Control 23, 1978).

The matrix exponential is written here, not taken from scipy: the FMUs carry the standard library only.
"""
import math
from operator import mul
from typing import Any

#: an exact step is used while the state is this small: its dense product costs n^2 where RK4's sparse
#: stages cost in proportion to the states, and its set-up (a matrix exponential of twice the size) n^3
MAX_EXACT_STATES = 16
#: the step lengths kept per model and parameters (a split step's odd lengths are taken by RK4 beyond them)
MAX_STEP_LENGTHS = 4
_TAYLOR_TERMS = 18   # after scaling ||M h|| <= 1/2: the series' remainder < 2^-18 / 18! ~ 6e-22


def solve_linear(A, b):
    """Solve A x = b for a small dense system (lists), Gaussian elimination with pivoting."""
    n = len(b)
    if n == 1:
        return [b[0] / A[0][0]]
    if n == 2:
        a00, a01 = A[0]
        a10, a11 = A[1]
        det = a00 * a11 - a01 * a10
        return [(b[0] * a11 - a01 * b[1]) / det, (a00 * b[1] - a10 * b[0]) / det]
    if n == 3:
        (a, b_, c), (d, e, f), (g, h, i) = A
        ei_fh, fg_di, dh_eg = e * i - f * h, f * g - d * i, d * h - e * g
        det = a * ei_fh + b_ * fg_di + c * dh_eg
        r0, r1, r2 = b
        return [(r0 * ei_fh + b_ * (f * r2 - r1 * i) + c * (r1 * h - e * r2)) / det,
                (a * (r1 * i - f * r2) + r0 * fg_di + c * (d * r2 - r1 * g)) / det,
                (a * (e * r2 - r1 * h) + b_ * (r1 * g - d * r2) + r0 * dh_eg) / det]
    M = [list(row) + [b[i]] for i, row in enumerate(A)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(M[r][c]))
        M[c], M[p] = M[p], M[c]
        pivot = M[c][c]
        for r in range(c + 1, n):
            f = M[r][c] / pivot
            if f:
                row_r, row_c = M[r], M[c]
                for k in range(c, n + 1):
                    row_r[k] -= f * row_c[k]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        s = M[r][n] - sum(M[r][k] * x[k] for k in range(r + 1, n))
        x[r] = s / M[r][r]
    return x


def _matmul(a, b):
    columns = list(zip(*b))
    return [[sum(map(mul, row, col)) for col in columns] for row in a]


def expm(m):
    """e^m of a small square matrix m (rows of floats): scaling and squaring of the Taylor series."""
    n = len(m)
    norm = max((sum(abs(m[r][c]) for r in range(n)) for c in range(n)), default=0.0)
    squarings = max(0, math.frexp(norm)[1] + 1) if norm > 0.5 else 0
    scale = 2.0 ** -squarings
    a = [[x * scale for x in row] for row in m]
    result = [[1.0 if r == c else 0.0 for c in range(n)] for r in range(n)]
    term = [row[:] for row in result]
    for k in range(1, _TAYLOR_TERMS + 1):
        term = [[x / k for x in row] for row in _matmul(term, a)]
        result = [[x + y for x, y in zip(rr, tr)] for rr, tr in zip(result, term)]
    for _ in range(squarings):
        result = _matmul(result, result)
    return result


class LinearStep:
    """The exact step of s' = F s + G u over h [s], with the quadratic books int z^T Q_k z dt.

    F: n x n, G: n x m (rows of floats); quadratic: [Q_k], each (n + m) x (n + m) symmetric (None: zero).
    """

    def __init__(self, F, G, quadratic, h):
        n, m = len(F), len(G[0]) if G else 0
        size = n + m
        M = [list(F[r]) + list(G[r]) for r in range(n)] + [[0.0] * size for _ in range(m)]
        Mh = [[x * h for x in row] for row in M]
        #: rows of [e^{Mh}]_{s rows}: s(t + h) = row . (s, u)
        self.transition = [tuple(row) for row in expm(Mh)[:n]]
        self.books: list[list[tuple[Any, ...]] | None] = []
        for Q in quadratic:
            if Q is None:
                self.books.append(None)
                continue
            # Van Loan: e^{[[-M^T, Q], [0, M]] h} = [[., E12], [0, e^{Mh}]], W = e^{Mh}^T E12
            block = [[-Mh[c][r] for c in range(size)] + [x * h for x in Q[r]] for r in range(size)]
            block += [[0.0] * size + Mh[r] for r in range(size)]
            E = expm(block)
            E12 = [row[size:] for row in E[:size]]
            E22 = [row[size:] for row in E[size:]]
            W = _matmul([list(col) for col in zip(*E22)], E12)
            self.books.append([tuple(0.5 * (W[r][c] + W[c][r]) for c in range(size)) for r in range(size)])

    def step(self, z):
        """(s(t + h), [int z^T Q_k z dt]) from z = s(t) + u (a list) [the state's units; J]."""
        s = [sum(map(mul, row, z)) for row in self.transition]
        books = [0.0 if W is None else sum(map(mul, z, [sum(map(mul, row, z)) for row in W])) for W in self.books]
        return s, books


class LinearStepper:
    """Exact steps of one linear chain (F, G and the books' Q), built once per step length and kept."""

    def __init__(self, F, G, quadratic, n, energy):
        self.F, self.G, self.quadratic = F, G, quadratic
        #: rows of [F G] of the joints' accelerations (the state's rows n to 2n)
        self.acceleration_rows = [tuple(F[r]) + tuple(G[r]) for r in range(n, 2 * n)]
        #: T + V = (q, q') . E (q, q'): E = [[K, 0], [0, D]] / 2
        self.energy_rows = [tuple(row) for row in energy]
        self._steps = {}

    def mechanical_energy(self, y):
        """T + V [J] at y = q + q' (a list)."""
        return sum(map(mul, y, [sum(map(mul, row, y)) for row in self.energy_rows]))

    def accelerations(self, z):
        """q'' at z = s + u (a list) [m/s2, rad/s2]."""
        return [sum(map(mul, row, z)) for row in self.acceleration_rows]

    def get(self, h):
        """The LinearStep of length h [s], or None when MAX_STEP_LENGTHS others are kept (take RK4)."""
        step = self._steps.get(h)
        if step is None and len(self._steps) < MAX_STEP_LENGTHS:
            step = self._steps[h] = LinearStep(self.F, self.G, self.quadratic, h)
        return step


#: exact steppers of linear chains by (model, parameters): kept across the dynamics a restored FMU state makes
_STEPPERS: dict[Any, Any] = {}
_MAX_STEPPERS = 32


def linear_stepper(model, p, damping, radiation, input_map):
    """The LinearStepper of a linear time-invariant model (its module's linear(p) says so) with parameters p,
    joint damping, radiation {"A", "B", "C"} (or None) and inputs [(joint, gain)] per input; None when the model
    is not linear there or its state is too large for dense exact steps."""
    if not (hasattr(model, "linear") and model.linear(p)):
        return None
    key = (model.__name__, p)
    if key not in _STEPPERS:
        if len(_STEPPERS) >= _MAX_STEPPERS:
            _STEPPERS.clear()
        _STEPPERS[key] = _stepper(model, p, damping, radiation, input_map)
    return _STEPPERS[key]


def _stepper(model, p, damping, radiation, input_map):
    """linear_stepper's LinearStepper: s' = F s + G u read off the model (D q'' = Q - K q - c q' - C x), or None."""
    n = len(damping)
    m = len(radiation["A"]) if radiation else 0
    size = 2 * n + m
    zero = [0.0] * n
    unit = [[1.0 if r == c else 0.0 for c in range(n)] for r in range(n)]
    D, h0 = model.dynamics_terms(zero, zero, p)
    if size > MAX_EXACT_STATES or any(h0) or any(any(model.dynamics_terms(zero, e, p)[1]) for e in unit):
        return None   # too large, or not h = K q
    inverse = list(zip(*[solve_linear(D, e) for e in unit]))   # D^-1, rows
    stiffness = [list(row) for row in zip(*[model.dynamics_terms(e, zero, p)[1] for e in unit])]   # rows of K
    C = [list(row) for row in radiation["C"]] if m else [[] for _ in range(n)]

    def accelerated(matrix):   # D^-1 matrix: what the joints' accelerations take of it
        return [[sum(inverse[r][k] * matrix[k][c] for k in range(n)) for c in range(len(matrix[0]))]
                for r in range(n)]
    joint_damping = [[damping[r] if r == c else 0.0 for c in range(n)] for r in range(n)]
    F = [[0.0] * size for _ in range(size)]
    for r, (k, c, x) in enumerate(zip(accelerated(stiffness), accelerated(joint_damping), accelerated(C))):
        F[r][n + r] = 1.0                                   # q' = q'
        F[n + r] = [-v for v in list(k) + list(c) + list(x)]   # q'' = D^-1 (Q - K q - c q' - C x)
    for r in range(m):                                      # x' = A x + B q'
        F[2 * n + r][n:2 * n] = [float(b) for b in radiation["B"][r]]
        F[2 * n + r][2 * n:] = [float(a) for a in radiation["A"][r]]
    forcing = accelerated([[sum(g for j, g in pairs if j == r) for pairs in input_map] for r in range(n)])
    G = [[0.0] * len(input_map) for _ in range(n)] + forcing + [[0.0] * len(input_map) for _ in range(m)]
    total = size + len(input_map)
    loss = [[0.0] * total for _ in range(total)]   # sum c q'^2
    for j, c in enumerate(damping):
        loss[n + j][n + j] = c
    radiated = [[0.0] * total for _ in range(total)]   # (C x) . q'
    for j in range(n):
        for k in range(m):
            radiated[n + j][2 * n + k] = radiated[2 * n + k][n + j] = 0.5 * float(C[j][k])
    energy = ([[0.5 * x for x in stiffness[r]] + [0.0] * n for r in range(n)]
              + [[0.0] * n + [0.5 * x for x in D[r]] for r in range(n)])
    return LinearStepper(F, G, [loss if any(damping) else None, radiated if m else None], n, energy)
