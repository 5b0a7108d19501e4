"""A device's kinematic chain as data, and what linear hydrodynamics needs of it: each body's Jacobian and its
rigid-body inertia, the paper's way (generalized coordinates q are the joint variables; a body's motion is
J_b q'; its inertia enters the Euler-Lagrange mass matrix as J_b^T M_b J_b).

Linear hydrodynamics holds for small motions about the still-water equilibrium, so the chain is taken at
q = 0: a prismatic joint's twist is its axis, a revolute joint's the rotation about its axis through its
origin. For chains of prismatic joints and of one revolute joint about a fixed axis (RM3, OSWEC) this is
exact for the rigid-body part too: their mass matrix does not depend on q.
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from .spec import RIGID_DOFS, DeviceSpec


def path_to_world(spec: DeviceSpec, body: str) -> list[int]:
    """Indices (in spec.joints) of the joints between the world and the body, from the body inward."""
    by_child = {j.child: k for k, j in enumerate(spec.joints)}
    chain, name = [], body
    while name in by_child:
        k = by_child[name]
        chain.append(k)
        name = spec.joints[k].parent
    return chain


def jacobian(spec: DeviceSpec, body: str, point=None) -> np.ndarray:
    """J_b (6 x n): the body's velocity (translation of its reference point, or of `point` [m] of it, and rotation)
    per unit joint rate."""
    b = spec.body(body)
    at = np.array(b.reference_point if point is None else point, dtype=float)
    J = np.zeros((6, len(spec.joints)))
    for k in path_to_world(spec, body):
        joint = spec.joints[k]
        axis = np.array(joint.axis)
        if joint.type == "prismatic":
            J[:3, k] = axis
        else:
            J[:3, k] = np.cross(axis, at - np.array(joint.origin))
            J[3:, k] = axis
    return J


def moved_dofs(spec: DeviceSpec) -> tuple[list[str], np.ndarray, list[np.ndarray]]:
    """(the rigid-body DOFs the joints move, `<body>__<Dof>` in file order; J, those DOFs x joints; each moving
    body's J_b, 6 x joints). A DOF is moved when a joint's twist has a component in it: the BEM solve covers these
    (the span of J's columns lies in them), and a joint added later that moves another DOF needs a new solve."""
    blocks = [jacobian(spec, b.name) for b in spec.moving]
    stacked = np.vstack(blocks) if blocks else np.zeros((0, len(spec.joints)))
    names = ["%s__%s" % (b.name, d) for b in spec.moving for d in RIGID_DOFS]
    moved = [k for k in range(len(names)) if np.any(np.abs(stacked[k]) > 1e-12)]
    return [names[k] for k in moved], stacked[moved], blocks


def rigid_inertia(mass: float, center_of_mass, inertia, reference_point) -> np.ndarray:
    """The 6 x 6 inertia of a rigid body for velocities at reference_point [kg, kg.m, kg.m2]:
    [[m I, -m [c]x], [m [c]x, I_c - m [c]x [c]x]], c the centre of mass from the reference point."""
    c = np.array(center_of_mass) - np.array(reference_point)
    cx = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
    M = np.zeros((6, 6))
    M[:3, :3] = mass * np.eye(3)
    M[:3, 3:] = -mass * cx
    M[3:, :3] = mass * cx
    M[3:, 3:] = np.array(inertia) - mass * cx @ cx
    return M


def check_hydrostatics(spec: DeviceSpec, displaced_mass: dict[str, float]) -> None:
    """Refuse a revolute joint whose axis misses the reference point of a body it turns that is not freely
    floating (its weight is not its buoyancy): the hydrostatic stiffness about the reference point would miss
    the moment of the joint's reaction. Put the body's reference point on the axis (OSWEC: the hinge)."""
    for b in spec.moving:
        if abs(b.mass - displaced_mass[b.name]) <= 1e-3 * displaced_mass[b.name]:
            continue
        if np.any(np.abs(jacobian(spec, b.name)[2]) > 1e-12):
            raise UserError(
                spec.path,
                b.line,
                "bodies.%s.mass" % b.name,
                "body %s weighs %.6g kg and displaces %.6g kg, and its joints let it heave: it would %s off the "
                "still-water position the linear hydrodynamics take it at rest in; give `mass: equilibrium` (or "
                "hold it with a joint that does not move it in heave)"
                % (b.name, b.mass, displaced_mass[b.name], "sink" if b.mass > displaced_mass[b.name] else "rise"),
            )
        for k in path_to_world(spec, b.name):
            joint = spec.joints[k]
            if joint.type != "revolute":
                continue
            r = np.array(b.reference_point) - np.array(joint.origin)
            if np.linalg.norm(np.cross(np.array(joint.axis), r)) > 1e-6 * max(1.0, float(np.linalg.norm(r))):
                raise UserError(
                    spec.path,
                    b.line,
                    "bodies.%s.reference_point" % b.name,
                    "body %s is held by the joints (mass %.6g kg, buoyancy %.6g kg) and turns about joint %s: put its "
                    "reference_point on the joint's axis (through %s), where its hydrostatics are taken"
                    % (b.name, b.mass, displaced_mass[b.name], joint.name, list(joint.origin)),
                )
