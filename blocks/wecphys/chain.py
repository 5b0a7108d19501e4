"""Time integration of a buoy: D(q) q'' + C(q, q') q' + dV/dq + F_rad = Q.

D, C and V come from a generated model module: a kinematic chain's (`orchestrator.chains.derive`)
or a floating body's (`orchestrator.hydro.model`); this module only integrates. A body's module
adds radiation memory as a state-space model, RADIATION = {"A", "B", "C"}: x' = A x + B q',
F_rad = C x (the Cummins equation's convolution), integrated with the body's state. Travel limits
on joints are inelastic hard stops located inside the step, like Simulink's limited integrator:
at contact the joint rate is zeroed, and the joint is held while the forces push it outward.
A linear time-invariant model (a body; a device without drag: its module's linear(p)) takes exact steps
(wecphys.linear) while no joint is held; a sub-step that would reach a stop is taken by RK4, which locates it.
A device evaluated at its configuration q (a module with hydro_jacobian(q, p): devices.configuration) has its
excitation inputs and its radiation memory on the body DOFs, which reach the joints through J_h(q)^T; its body
DOFs move at J_h(q) q'.
"""
import math
from collections.abc import Callable
from operator import mul
from typing import Any

from .linear import linear_stepper, solve_linear

_LOCATE_TOL = 1e-13  # fraction of a sub-step to which a stop contact is located
#: contacts in one sub-step at most (each one shortens what is left of it): beyond, doStep fails, never loops
MAX_CONTACTS_PER_SUBSTEP = 64
MIN_TRAVEL = 1e-3            # m or rad: the smallest travel limit (a smaller one is no travel to integrate)
MIN_SUBSTEP = 1e-6           # s: the shortest max_substep
MAX_SUBSTEPS_PER_STEP = 1_000_000   # a communication step needing more RK4 sub-steps is refused
_LOCATE_MAX_ITER = 80


def _sparse(matrix):
    """A dense matrix (rows of numbers) as rows of (columns, values) of its non-zero entries: a radiation state
    space is block diagonal, so its products cost in proportion to its states, not their square."""
    rows = []
    for row in matrix:
        kept = [(k, float(a)) for k, a in enumerate(row) if a != 0.0]
        rows.append((tuple(k for k, _ in kept), tuple(a for _, a in kept)))
    return rows


def _dot(row, x):
    """The product of a sparse row (columns, values) with the list x."""
    return sum(map(mul, row[1], map(x.__getitem__, row[0])), 0.0)


class ChainDynamics:
    """State and integrator of one chain; `model` is a generated dynamics module.

    params: dict of parameter values by name (SI). Inputs are given to `advance` as a
    list in the order of model.CHAIN['inputs'].
    """

    def __init__(self, model, params, max_substep=1e-3):
        chain = model.CHAIN
        self.model = model
        self.n = len(chain["joints"])
        self.p = tuple(float(params[name]) for name in model.PARAMETERS)
        joints = chain["joints"]
        self.damping = [float(params[j["damping"]]) if j.get("damping") else 0.0 for j in joints]
        self.limits = [(i, float(params[j["limit"]])) for i, j in enumerate(joints) if j.get("limit")]
        #: per input, the joints it acts on: [(joint, gain)] (a body's excitation acts on every joint that moves it)
        self.input_map = [[(int(j), float(g)) for j, g in inp["gains"]] if "gains" in inp
                          else [(inp["joint"], float(inp["gain"]))] for inp in chain["inputs"]]
        #: a device at q: J_h(q) of its body DOFs, and (input, body DOF) of the inputs on them (else None, [])
        self._hydro_jacobian: Callable[..., Any] | None = getattr(model, "hydro_jacobian", None)
        self._dof_inputs = ([(k, int(inp["dof"])) for k, inp in enumerate(chain["inputs"]) if "dof" in inp]
                            if self._hydro_jacobian else [])
        for k, _ in self._dof_inputs:
            self.input_map[k] = []
        self.max_substep = float(max_substep)
        self.q = [float(params[j["start_position"]]) for j in joints]
        self.qd = [float(params[j["start_rate"]]) for j in joints]
        self.qdd = [0.0] * self.n
        self.held: dict[int, int] = {}  # joint index -> side (+1 upper stop, -1 lower stop)
        self.stop_hits = 0
        self.stop_loss = 0.0      # J, kinetic energy lost in stop impacts
        self.work = [0.0] * len(self.input_map)  # J, work of each input
        self.damping_loss = 0.0   # J, energy dissipated by joint damping
        radiation = model.radiation(self.p) if hasattr(model, "radiation") else getattr(model, "RADIATION", None)
        self.rad_A: list[Any]
        self.rad_B: list[Any]
        self.rad_C: list[Any]
        self.rad_A, self.rad_B, self.rad_C = ((_sparse(radiation["A"]), _sparse(radiation["B"]), _sparse(radiation["C"]))
                                              if radiation else ([], [], [((), ()) for _ in joints]))
        self.x = [0.0] * len(self.rad_A)   # radiation states
        #: a model's own dissipation (a device's quadratic drag) [W], counted in damping_loss; None without
        self._dissipation = getattr(model, "dissipation", None) if getattr(model, "DRAG", None) else None
        self.radiated = 0.0       # J, work of the body against the radiation force
        #: exact steps of a linear model (wecphys.linear), taken while no joint is held, else None
        self._linear: Any = (linear_stepper(model, self.p, self.damping, radiation, self.input_map)
                        if self._dissipation is None else None)
        for i, lim in self.limits:
            if abs(self.q[i]) >= lim:
                self.q[i] = math.copysign(lim, self.q[i])
                self.qd[i] = 0.0
                self.held[i] = 1 if self.q[i] > 0 else -1

    # -- state as plain data (FMU states) ---------------------------------------------
    def linearization(self):
        """(D, K, damping) at the start state, each n x n: the inertia D(q0) [kg, kg.m2], the stiffness of the
        potential d2V/dq2 at q0 (central differences of dV/dq) and the joints' own damping, diagonal."""
        D = [list(map(float, row)) for row in self.model.mass_matrix(self.q, self.p)]
        K = [[0.0] * self.n for _ in range(self.n)]
        for j in range(self.n):
            h = 1e-6 * max(1.0, abs(self.q[j]))
            up, down = list(self.q), list(self.q)
            up[j] += h
            down[j] -= h
            gu, gd = self.model.potential_gradient(up, self.p), self.model.potential_gradient(down, self.p)
            for i in range(self.n):
                K[i][j] = (float(gu[i]) - float(gd[i])) / (2 * h)
        C = [[self.damping[i] if i == j else 0.0 for j in range(self.n)] for i in range(self.n)]
        return D, K, C

    def state(self):
        return {"q": list(self.q), "qd": list(self.qd), "qdd": list(self.qdd),
                "held": sorted([j, s] for j, s in self.held.items()), "stop_hits": self.stop_hits,
                "stop_loss": self.stop_loss, "work": list(self.work), "damping_loss": self.damping_loss,
                "x": list(self.x), "radiated": self.radiated}

    def restore(self, data):
        """Put back a state() (ValueError if it is not one of this chain: another number of joints or of
        radiation states, a held joint it does not have, a value that is not finite)."""
        fresh = self.state()
        for key in ("q", "qd", "qdd", "work", "x"):
            if not isinstance(data[key], list) or len(data[key]) != len(fresh[key]):
                raise ValueError("its %s has %s values, this chain's %d" % (
                    key, len(data[key]) if isinstance(data[key], list) else "no", len(fresh[key])))
            if not all(math.isfinite(float(x)) for x in data[key]):
                raise ValueError("its %s holds a value that is not finite" % key)
        if any(not 0 <= int(j) < self.n for j, _ in data["held"]):
            raise ValueError("it holds a joint this chain does not have")
        self.q = [float(x) for x in data["q"]]
        self.qd = [float(x) for x in data["qd"]]
        self.qdd = [float(x) for x in data["qdd"]]
        self.held = {int(j): int(s) for j, s in data["held"]}
        self.stop_hits = int(data["stop_hits"])
        self.stop_loss = float(data["stop_loss"])
        self.work = [float(x) for x in data["work"]]
        self.damping_loss = float(data["damping_loss"])
        self.x = [float(x) for x in data["x"]]
        self.radiated = float(data["radiated"])

    # -- energies --------------------------------------------------------------
    def kinetic_energy(self, q=None, qd=None):
        """T = q'^T D(q) q' / 2 [J]."""
        q = self.q if q is None else q
        qd = self.qd if qd is None else qd
        D = self.model.mass_matrix(q, self.p)
        return 0.5 * sum(qd[r] * sum(D[r][c] * qd[c] for c in range(self.n)) for r in range(self.n))

    def potential_energy(self):
        """V(q) [J]: springs, gravity and buoyancy."""
        return self.model.potential(self.q, self.p)

    def mechanical_energy(self):
        """T + V [J]."""
        if self._linear is not None:
            return self._linear.mechanical_energy(self.q + self.qd)
        return self.kinetic_energy() + self.potential_energy()

    # -- dynamics --------------------------------------------------------------
    def generalized_forces(self, u, J=None):
        """Q from the inputs u (list, order of the chain's inputs) [N or N m per joint]; a device at q takes its body
        DOFs' inputs through J_h (rows, at the current q when not given)."""
        Q = [0.0] * self.n
        for pairs, value in zip(self.input_map, u):
            for j, gain in pairs:
                Q[j] += gain * value
        if self._dof_inputs:
            assert self._hydro_jacobian is not None   # a device's DOF inputs come with its J_h
            J = self._hydro_jacobian(self.q, self.p) if J is None else J
            for k, dof in self._dof_inputs:
                for j, g in enumerate(J[dof]):
                    Q[j] += g * u[k]
        return Q

    def radiation_force(self, x=None, J=None):
        """F_rad = C x per joint [N or N.m] (zero without radiation); a device at q: J_h^T C x (J_h rows, at the
        current q when not given)."""
        x = self.x if x is None else x
        forces = [_dot(row, x) for row in self.rad_C]
        if self._hydro_jacobian is None:
            return forces
        J = self._hydro_jacobian(self.q, self.p) if J is None else J
        return [sum(f * row[j] for f, row in zip(forces, J)) for j in range(self.n)]

    def accelerations(self, q, qd, Q, held, x=None, J=None):
        """q'' with the joints in `held` locked (their q'' = 0); J: a device's J_h at q (rows), when at q."""
        D, h = self.model.dynamics_terms(q, qd, self.p)
        if self.rad_A:
            f_rad = self.radiation_force(x, J if J is not None or self._hydro_jacobian is None
                                         else self._hydro_jacobian(q, self.p))
            rhs = [Q[i] - h[i] - self.damping[i] * qd[i] - f_rad[i] for i in range(self.n)]
        else:
            rhs = [Q[i] - h[i] - self.damping[i] * qd[i] for i in range(self.n)]
        if not held:
            return solve_linear(D, rhs)
        free = [i for i in range(self.n) if i not in held]
        qdd = [0.0] * self.n
        if free:
            sol = solve_linear([[D[r][c] for c in free] for r in free], [rhs[r] for r in free])
            for i, a in zip(free, sol):
                qdd[i] = a
        return qdd

    def _derivative(self, y, Q, held):
        """y = q, q', the inputs' works, the damping loss (and the radiation states x, the radiated energy)."""
        n = self.n
        q, qd = y[:n], y[n:2 * n]
        powers = [sum(gain * value * qd[j] for j, gain in pairs) for pairs, value in zip(self.input_map, self._u)]
        J = v = None
        if self._hydro_jacobian is not None:   # at q: the body DOFs' forces and velocities through J_h(q)
            J = self._hydro_jacobian(q, self.p)
            Q = self.generalized_forces(self._u, J)
            v = [sum(map(mul, row, qd)) for row in J]
            for k, dof in self._dof_inputs:
                powers[k] = self._u[k] * v[dof]
        dissipated = sum(c * w * w for c, w in zip(self.damping, qd))
        if self._dissipation is not None:
            dissipated += self._dissipation(q, qd, self.p)
        if not self.rad_A:
            return qd + self.accelerations(q, qd, Q, held, None, J) + powers + [dissipated]
        start = 2 * n + len(self.input_map) + 1
        x = y[start:start + len(self.rad_A)]
        qdd = self.accelerations(q, qd, Q, held, x, J)
        rates = qd if v is None else v
        xd = [_dot(row_a, x) + _dot(row_b, rates) for row_a, row_b in zip(self.rad_A, self.rad_B)]
        radiated = sum(f * w for f, w in zip(self.radiation_force(x, J), qd))
        return qd + qdd + powers + [dissipated] + xd + [radiated]

    def _rk4(self, y, Q, h, held):
        d = self._derivative
        k1 = d(y, Q, held)
        y2 = [a + 0.5 * h * b for a, b in zip(y, k1)]
        k2 = d(y2, Q, held)
        y3 = [a + 0.5 * h * b for a, b in zip(y, k2)]
        k3 = d(y3, Q, held)
        y4 = [a + h * b for a, b in zip(y, k3)]
        k4 = d(y4, Q, held)
        h6 = h / 6.0
        return [a + h6 * (b1 + 2.0 * (b2 + b3) + b4) for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)]

    def _first_contact(self, y, y_new):
        """(joint, limit) of a free limited joint that y_new carries past its stop, or None."""
        for i, lim in self.limits:
            if i not in self.held and abs(y_new[i]) > lim:
                return i, lim
        return None

    def _locate(self, y, Q, h, joint, lim):
        """Fraction s of the sub-step at which |q_joint| reaches lim (Illinois method)."""
        def excess(s):
            return abs(self._rk4(y, Q, s * h, self.held)[joint]) - lim
        tol = _LOCATE_TOL * max(1.0, lim)
        s_lo, f_lo = 0.0, abs(y[joint]) - lim
        s_hi, f_hi = 1.0, excess(1.0)
        side = 0
        for _ in range(_LOCATE_MAX_ITER):
            s = (s_lo * f_hi - s_hi * f_lo) / (f_hi - f_lo)
            f = excess(s)
            if abs(f) <= tol:
                return s
            if f > 0.0:
                s_hi, f_hi = s, f
                if side == -1:
                    f_lo *= 0.5
                side = -1
            else:
                s_lo, f_lo = s, f
                if side == 1:
                    f_hi *= 0.5
                side = 1
            if s_hi - s_lo < _LOCATE_TOL:
                break
        return s_hi

    def _release_check(self, Q, keep=()):
        """Free each held joint (but those in keep) whose unconstrained acceleration points back inside."""
        for i in list(self.held):
            if i in keep:
                continue
            others = {j: s for j, s in self.held.items() if j != i}
            qdd = self.accelerations(self.q, self.qd, Q, others)
            if qdd[i] * self.held[i] < 0.0:
                del self.held[i]

    def _impact(self, joint, lim):
        """Inelastic stop: clamp the joint, zero its rate, count the hit and the energy lost."""
        side = 1 if self.q[joint] > 0 else -1
        self.q[joint] = side * lim
        before = self.kinetic_energy()
        self.qd[joint] = 0.0
        self.stop_loss += before - self.kinetic_energy()
        self.stop_hits += 1
        self.held[joint] = side

    def advance(self, u, dt):
        """Integrate over dt [s] with the inputs u held (list, chain input order).

        Returns the time into the step [s] of the first stop impact (a jump of the rate), or None.
        """
        self._u = list(u)
        Q = None   # the generalized forces, for RK4 sub-steps (an exact step takes the inputs as they are)
        n_sub = max(1, int(math.ceil(dt / self.max_substep - 1e-9)))
        h_sub = dt / n_sub
        first_impact = None
        exact = self._linear.get(h_sub) if self._linear is not None else None
        for k in range(n_sub):
            if exact is not None and not self.held and self._exact_substep(exact):
                continue
            remaining = h_sub
            Q = self.generalized_forces(u) if Q is None or self._hydro_jacobian is not None else Q
            pinned: set[int] = set()   # joints that left their stop and came back within this sub-step: held to its end
            for _ in range(MAX_CONTACTS_PER_SUBSTEP):
                if remaining <= 0.0:
                    break
                if self.held:
                    self._release_check(Q, keep=pinned)
                y = self.q + self.qd + self.work + [self.damping_loss] + self.x + ([self.radiated] if self.x else [])
                y_new = self._rk4(y, Q, remaining, self.held)
                hit = self._first_contact(y, y_new)
                if hit is None:
                    self._unpack(y_new)
                    remaining = 0.0
                    continue
                joint, lim = hit
                side = 1 if y[joint] > 0 else -1
                if abs(y[joint]) >= lim - _LOCATE_TOL * max(1.0, lim) and side * y[self.n + joint] <= 0.0:
                    # released at rest at the stop, and back at it within the sub-step: no new contact (no rate
                    # to lose), it stays held to the end of the sub-step
                    self.held[joint] = side
                    pinned.add(joint)
                    continue
                s = self._locate(y, Q, remaining, *hit)
                self._unpack(self._rk4(y, Q, s * remaining, self.held))
                self._impact(*hit)
                if first_impact is None:
                    first_impact = (k + 1) * h_sub - remaining * (1.0 - s)
                remaining *= (1.0 - s)
                if remaining < 1e-15:
                    break
            else:
                raise ValueError("more than %d stop contacts in one sub-step of %g s: the motion at the travel "
                                 "limit does not settle (a smaller max_substep may help)"
                                 % (MAX_CONTACTS_PER_SUBSTEP, h_sub))
        if exact is not None and not self.held:
            self.qdd = self._linear.accelerations(self.q + self.qd + self.x + self._u)
        else:
            Q = self.generalized_forces(u) if Q is None or self._hydro_jacobian is not None else Q
            self.qdd = self.accelerations(self.q, self.qd, Q, self.held)
        return first_impact

    def _exact_substep(self, step):
        """Take a sub-step by the exact linear step with the inputs self._u; False (nothing changed) when it would
        carry a limited joint past its stop, which the RK4 sub-step then locates."""
        n, u = self.n, self._u
        s, (loss, radiated) = step.step(self.q + self.qd + self.x + u)
        for i, lim in self.limits:
            if abs(s[i]) > lim:
                return False
        travel = [a - b for a, b in zip(s[:n], self.q)]
        self.work = [w + value * sum(gain * travel[j] for j, gain in pairs)
                     for w, pairs, value in zip(self.work, self.input_map, u)]
        self.q, self.qd, self.x = s[:n], s[n:2 * n], s[2 * n:]
        self.damping_loss += loss
        self.radiated += radiated
        return True

    def settle_accelerations(self, u):
        """Set q'' for the current state and inputs u (used at initialization)."""
        self._u = list(u)
        self.qdd = self.accelerations(self.q, self.qd, self.generalized_forces(u), self.held)

    def _unpack(self, y):
        n, m = self.n, len(self.input_map)
        self.q = y[:n]
        self.qd = y[n:2 * n]
        self.work = y[2 * n:2 * n + m]
        self.damping_loss = y[2 * n + m]
        if self.x:
            self.x = y[2 * n + m + 1:-1]
            self.radiated = y[-1]
        for i in self.held:
            self.qd[i] = 0.0
