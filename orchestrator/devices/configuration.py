"""A device's chain evaluated at its configuration q: each body's pose, its Jacobian J_b(q), the rigid-body inertia
D(q) and its velocity terms, and the bodies' displacement from the still-water pose, derived with sympy as the
paper's chains are (orchestrator.chains.derive).

Joint axes and origins are given in the still-water frame and move with their parent: a prismatic joint
translates its child along its axis, a revolute joint turns it about its axis through its origin. A body's pose
T_b(q) maps its still-water points to where they are now; its reference point's velocity and its angular
velocity are J_b(q) q' (the rows of the BEM's moved DOFs: the hydrodynamic Jacobian J_h(q)).

The hydrodynamics stay linear about the mean position, as WEC-Sim's linear model: the excitation, radiation and
added-mass forces act on the body DOFs and reach the joints through J_h(q)^T; the hydrostatic stiffness (gravity
included, as the BEM data give it) acts on the displacement X(q): the reference point's travel and, per revolute
joint between the body and the world, its angle about its still-water axis (exact for rotations about parallel
axes, as in the planar joint; Euler angles in the free joint's roll-pitch-yaw order). Weight and buoyancy of a
floating body cancel as in WEC-Sim; a body's weight beyond its buoyancy is held by its joints.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..chains.derive import christoffel
from .spec import RIGID_DOFS, WORLD, DeviceSpec

#: J_h(q) and D(q) equal to theirs at q = 0 within this (relative) at sampled configurations: the device is linear
CONSTANT_TOLERANCE = 1e-12


def _exact(x: float) -> sp.Rational:
    return sp.Rational(repr(float(x)))


def _vector(values) -> sp.Matrix:
    return sp.Matrix([_exact(v) for v in values])


def _skew(a: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def _rotation(axis: sp.Matrix, angle: sp.Symbol) -> sp.Matrix:
    """Rodrigues' rotation about a unit axis."""
    K = _skew(axis)
    return sp.eye(3) + sp.sin(angle) * K + (1 - sp.cos(angle)) * K * K


def _simplify(expr):
    return sp.trigsimp(sp.expand(expr))


@dataclass
class Configuration:
    """The device's kinematics at q (sympy, in the joint positions q and rates qd)."""

    q: list  # joint positions (symbols named after the joints)
    qd: list  # joint rates
    dofs: list  # the moved body DOFs '<body>__<Dof>' (rows of the matrices below)
    jacobian: sp.Matrix  # J_h(q), dofs x joints: reference points' velocities and angular velocities per joint rate
    jacobian_rate: sp.Matrix  # dJ_h/dt q', dofs: the body DOFs' accelerations at q'' = 0
    displacement: sp.Matrix  # X(q), dofs: from the still-water pose [m, rad]
    displacement_jacobian: sp.Matrix  # dX/dq, dofs x joints
    rigid_mass: sp.Matrix  # D(q), joints x joints [kg, kg.m, kg.m2]
    rigid_bias: sp.Matrix  # C(q, q') q', joints [N, N.m]
    uncovered: list  # body DOFs the joints move away from q = 0 that the BEM data do not cover

    def values(self, q, qd=None) -> dict[str, np.ndarray]:
        """The matrices at numbers q, qd (for tests and checks)."""
        subs = dict(zip(self.q, q)) | dict(zip(self.qd, qd if qd is not None else [0.0] * len(self.q)))
        names = ("jacobian", "jacobian_rate", "displacement", "displacement_jacobian", "rigid_mass", "rigid_bias")
        return {k: np.array(getattr(self, k).subs(subs).evalf(), dtype=float) for k in names}

    def restoring_stiffness(self, stiffness, q) -> np.ndarray:
        """d/dq [(dX/dq)^T C_hs X(q)] at numbers q, joints x joints [N/m, N, N.m/rad]: the hydrostatics' stiffness
        about q (C_hs, dofs x dofs, the BEM data's): (dX/dq)^T C_hs dX/dq and the turn, with the chain, of the force
        C_hs X(q) the offset already carries (a geometric stiffness, zero at q = 0)."""
        force = self.displacement_jacobian.T * sp.Matrix(np.asarray(stiffness, dtype=float)) * self.displacement
        return np.array(force.jacobian(self.q).subs(dict(zip(self.q, q))).evalf(), dtype=float)

    def varies(self, samples: int = 8, seed: int = 2) -> bool:
        """Whether J_h(q) or D(q) depend on q (checked at sampled configurations): else the device is linear."""
        fn = sp.lambdify(self.q, [self.jacobian, self.rigid_mass], "numpy")
        J0, D0 = (np.array(m, dtype=float) for m in fn(*[0.0] * len(self.q)))
        rng = random.Random(seed)
        for _ in range(samples):
            J, D = (np.array(m, dtype=float) for m in fn(*[rng.uniform(-1.5, 1.5) for _ in self.q]))
            scale_j, scale_d = max(1.0, float(np.abs(J0).max())), max(1.0, float(np.abs(D0).max()))
            if (
                np.abs(J - J0).max() > CONSTANT_TOLERANCE * scale_j
                or np.abs(D - D0).max() > CONSTANT_TOLERANCE * scale_d
            ):
                return True
        return False


def configuration(spec: DeviceSpec, dofs: list[str]) -> Configuration:
    """The chain of `spec` at q, with the hydrodynamic rows of the moved body DOFs `dofs` ('<body>__<Dof>')."""
    q = [sp.Symbol(j.name, real=True) for j in spec.joints]
    qd = [sp.Symbol(j.name + "_rate", real=True) for j in spec.joints]
    n = len(q)
    poses: dict[str, tuple[sp.Matrix, sp.Matrix]] = {WORLD: (sp.eye(3), sp.zeros(3, 1))}
    poses.update({b.name: (sp.eye(3), sp.zeros(3, 1)) for b in spec.bodies if b.fixed})
    turns: dict[str, list[tuple[int, sp.Matrix, sp.Matrix]]] = {WORLD: []}  # frame -> [(joint, axis now, axis at 0)]
    turns.update({b.name: [] for b in spec.bodies if b.fixed})
    for k, joint in enumerate(spec.joints):  # ordered from the world outward: a parent is placed before its child
        R_p, t_p = poses[joint.parent]
        axis = _vector(joint.axis)
        if joint.type == "prismatic":
            R_j, t_j = sp.eye(3), axis * q[k]
            turns[joint.child] = turns[joint.parent]
        else:
            origin = _vector(joint.origin)
            R_j = _rotation(axis, q[k])
            t_j = origin - R_j * origin
            turns[joint.child] = turns[joint.parent] + [(k, R_p * axis, axis)]
        poses[joint.child] = ((R_p * R_j).applyfunc(_simplify), (R_p * t_j + t_p).applyfunc(_simplify))
    rows: dict[str, tuple[sp.Matrix, sp.Matrix, sp.Matrix]] = {}  # body: (J 6 x n, X 6, dX/dq 6 x n)
    D = sp.zeros(n, n)
    for b in spec.moving:
        R, t = poses[b.name]
        J_w, X_w, G_w = sp.zeros(3, n), sp.zeros(3, 1), sp.zeros(3, n)
        for k, now, still in turns[b.name]:
            J_w[:, k] = now
            X_w += still * q[k]
            G_w[:, k] = still
        reference = R * _vector(b.reference_point) + t
        centre = R * _vector(b.center_of_mass) + t
        J_r = reference.jacobian(q).applyfunc(_simplify)
        J_c = centre.jacobian(q)
        inertia = sp.Matrix(3, 3, [_exact(x) for row in b.inertia for x in row])
        D += _exact(b.mass) * J_c.T * J_c + J_w.T * R * inertia * R.T * J_w
        displacement = (reference - _vector(b.reference_point)).applyfunc(_simplify)
        rows[b.name] = (sp.Matrix.vstack(J_r, J_w), sp.Matrix.vstack(displacement, X_w), sp.Matrix.vstack(J_r, G_w))
    D = D.applyfunc(_simplify)
    kept = [(name.split("__")[0], RIGID_DOFS.index(name.split("__")[1])) for name in dofs]
    J = sp.Matrix([list(rows[b][0][i, :]) for b, i in kept]) if kept else sp.zeros(0, n)
    X = sp.Matrix([rows[b][1][i] for b, i in kept]) if kept else sp.zeros(0, 1)
    G = sp.Matrix([list(rows[b][2][i, :]) for b, i in kept]) if kept else sp.zeros(0, n)
    velocity = J * sp.Matrix(qd)
    J_rate = velocity.jacobian(q) * sp.Matrix(qd) if kept else sp.zeros(0, 1)
    uncovered = [
        "%s__%s" % (b.name, RIGID_DOFS[i])
        for b in spec.moving
        for i in range(6)
        if "%s__%s" % (b.name, RIGID_DOFS[i]) not in dofs and any(e != 0 for e in rows[b.name][0][i, :])
    ]
    return Configuration(
        q, qd, list(dofs), J, J_rate.applyfunc(_simplify), X, G, D, christoffel(D, q, qd) * sp.Matrix(qd), uncovered
    )
