"""A device's chain evaluated at q (devices.configuration): RM3 on its planar joint, the float on the stroke along the
spar's turning axis. Small motions give the release's linear model; large rotations give what an independent
multibody integration of the same bodies gives (sympy.physics.mechanics' Kane's method, scipy's solve_ivp), without
water and with the hydrostatic springs."""

import dataclasses
import importlib.util

import numpy as np
import pytest
import sympy as sp
from conftest import REPO
from orchestrator.blocks.wecphys.chain import ChainDynamics
from scipy.integrate import solve_ivp
from sympy.physics import mechanics as me

from orchestrator.devices.configuration import configuration
from orchestrator.devices.model import device_data, generate_device_module
from orchestrator.devices.spec import load_device

MOORED = REPO / "blocks" / "devices" / "rm3_moored.yaml"


@pytest.fixture(scope="module")
def moored(fmus):
    return device_data(load_device(MOORED), log=lambda m: None)[0]


def _module(source, tmp_path, name):
    path = tmp_path / (name + ".py")
    path.write_text(source)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _dynamics(module, start, substep):
    params = {p["name"]: p["start"] for p in module.CHAIN["parameters"]}
    params.update(start)
    return ChainDynamics(module, params, substep)


def test_the_devices_that_turn_are_evaluated_at_q(moored):
    """RM3 (prismatic joints) and OSWEC (one hinge about the flap's reference point) have J_h and D independent of q
    (they keep the exact linear step); the moored RM3's float slides along the pitching spar: J_h(q) of the float's
    surge per stroke is sin(pitch), its D(q) changes with the stroke."""
    for name, turns in (("rm3", False), ("oswec", False), ("rm3_moored", True)):
        spec = load_device(REPO / "blocks" / "devices" / (name + ".yaml"))
        from orchestrator.devices.kinematics import moved_dofs
        dofs, J, _ = moved_dofs(spec)
        conf = configuration(spec, dofs)
        assert conf.varies() is turns, name
        assert np.allclose(conf.values([0.0] * len(spec.joints))["jacobian"], J, atol=1e-14), name
    conf = configuration(moored.spec, moored.dofs)
    at = conf.values([0.3, -0.2, 0.4, 1.5])
    row = moored.dofs.index("float__Surge")
    assert at["jacobian"][row, 3] == pytest.approx(np.sin(0.4), rel=1e-14)
    assert at["jacobian"][row, 2] == pytest.approx((1.5 - 0.72) * np.cos(0.4), rel=1e-14)


@pytest.mark.parametrize("release", [1e-8])
def test_small_motions_are_the_release_linear_model(moored, tmp_path, release):
    """The moored RM3 released from 1e-8 (stroke m, pitch rad, surge m) with its water (A_inf, radiation memory,
    hydrostatics, the PTO's joint free): over 40 s its four coordinates follow the linear model's (the chain at q =
    0) within 1e-6 of the release, both by RK4 sub-steps of 0.02 s (its radiation states are too many for the exact
    step). The difference is the chain's second-order terms: 2.6e-7 of the release here, 2.6e-6 at 1e-7, 2.6e-4 at
    1e-5 (round-off alone is 7e-16 m)."""
    at_q = _module(generate_device_module(moored, log=lambda m: None), tmp_path, "at_q")
    linear = _module(generate_device_module(moored, log=lambda m: None, linearized=True), tmp_path, "linear")
    assert hasattr(at_q, "hydro_jacobian") and not at_q.linear(()) and linear.linear(tuple([0.0] * 20))
    linear.linear = lambda p: False  # RK4 for both
    start = {"floating_pitch_0": release, "stroke_0": release, "floating_surge_0": release}
    a, b = _dynamics(at_q, start, 0.02), _dynamics(linear, start, 0.02)
    inputs = [0.0] * len(at_q.CHAIN["inputs"])
    worst = 0.0
    for _ in range(400):
        a.advance(inputs, 0.1)
        b.advance(inputs, 0.1)
        worst = max(worst, float(np.abs(np.array(a.q) - np.array(b.q)).max()))
    assert worst < 1e-6 * release


def _dry(moored, stiffness):
    """The moored RM3 without water (no added mass, no radiation) and with the hydrostatic stiffness `stiffness`."""
    m = len(moored.dofs)
    radiation = {False: {"A": np.zeros((0, 0)), "B": np.zeros((0, m)), "C": np.zeros((m, 0)), "fits": {}}}
    return dataclasses.replace(moored, added_mass_inf=np.zeros((m, m)), stiffness=stiffness, radiation=radiation)


def _kane(moored, stiffness):
    """q' = f(q, u), u' = g(q, u) of the same two bodies by Kane's method, from the device file's numbers: the joint's
    origin moved by (x, z), the spar frame turned by the pitch about y, the float sliding along the spar frame's z;
    the hydrostatic springs as forces at the reference points and torques on the frames, F = -C_hs X with X the
    reference points' travel and the pitch (from the frames, not from our chain)."""
    x, z, th, s = me.dynamicsymbols("x z th s")
    ux, uz, uth, us = me.dynamicsymbols("ux uz uth us")
    N = me.ReferenceFrame("N")
    S = N.orientnew("S", "Axis", (th, N.y))
    ground = me.Point("O")
    ground.set_vel(N, 0)
    joint = ground.locatenew("P", x * N.x + z * N.z)
    joint.set_vel(N, ux * N.x + uz * N.z)
    S.set_ang_vel(N, uth * N.y)
    spec = moored.spec
    origin = np.array(spec.joints[0].origin)
    bodies, loads, X, points = [], [], {}, {}
    for b in spec.moving:
        com = np.array(b.center_of_mass) - origin
        ref = np.array(b.reference_point) - origin
        slide = s * S.z if b.name == "float" else 0
        c = joint.locatenew(b.name + "_c", com[0] * S.x + com[1] * S.y + com[2] * S.z + slide)
        r = joint.locatenew(b.name + "_r", ref[0] * S.x + ref[1] * S.y + ref[2] * S.z + slide)
        c.set_vel(N, c.pos_from(ground).dt(N))
        r.set_vel(N, r.pos_from(ground).dt(N))
        inertia = me.inertia(S, *[b.inertia[i][i] for i in range(3)])
        bodies.append(me.RigidBody(b.name, c, S, b.mass, (inertia, c)))
        start = np.array(b.reference_point)
        d = r.pos_from(ground) - (start[0] * N.x + start[1] * N.y + start[2] * N.z)
        X[b.name] = {"Surge": d.dot(N.x), "Heave": d.dot(N.z), "Pitch": th}
        points[b.name] = r
    disp = sp.Matrix([X[dof.split("__")[0]][dof.split("__")[1]] for dof in moored.dofs])
    F = -sp.Matrix(stiffness) * disp
    for k, dof in enumerate(moored.dofs):
        body, name = dof.split("__")
        if name == "Pitch":
            frame = next(rb for rb in bodies if rb.name == body).frame
            loads.append((frame, F[k] * N.y))
        else:
            loads.append((points[body], F[k] * (N.x if name == "Surge" else N.z)))
    q, u = [x, z, th, s], [ux, uz, uth, us]
    kane = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=[a.diff() - b for a, b in zip(q, u)])
    kane.kanes_equations(bodies, loads)
    mass = sp.lambdify(q + u, kane.mass_matrix_full, "numpy")
    forcing = sp.lambdify(q + u, kane.forcing_full, "numpy")
    return lambda t, y: np.linalg.solve(np.array(mass(*y), dtype=float), np.array(forcing(*y), dtype=float).ravel())


@pytest.mark.parametrize("water", ["none", "hydrostatic springs"])
def test_large_rotations_against_kanes_method(moored, tmp_path, water):
    """The moored RM3 released at 0.5 rad of pitch, 1.5 m of stroke and moving (0.2 m/s surge, 0.1 rad/s pitch,
    0.3 m/s stroke): our chain at q (its generated D(q), C(q, q') q' and the springs through dX/dq, RK4 at 1 ms)
    against Kane's method integrated by DOP853 (rtol 1e-12), without water and with WEC-Sim's linear hydrostatics,
    over 10 s: the four coordinates within 1e-6 of the motion's range."""
    m = len(moored.dofs)
    stiffness = moored.stiffness if water != "none" else np.zeros((m, m))
    dry = _module(generate_device_module(_dry(moored, stiffness), log=lambda msg: None), tmp_path, "dry_%d" % len(water))
    q0, u0 = [0.0, 0.0, 0.5, 1.5], [0.2, 0.0, 0.1, 0.3]
    start = {j.name + "_0": v for j, v in zip(moored.spec.joints, q0)}
    start.update({j.name + "_rate0": v for j, v in zip(moored.spec.joints, u0)})
    ours = _dynamics(dry, start, 1e-3)
    times = np.arange(1, 101) * 0.1
    path = []
    for _ in times:
        ours.advance([0.0] * len(dry.CHAIN["inputs"]), 0.1)
        path.append(list(ours.q))
    reference = solve_ivp(_kane(moored, stiffness), (0.0, times[-1]), q0 + u0, method="DOP853", rtol=1e-12,
                          atol=1e-12, t_eval=times).y[:4].T
    span = np.ptp(reference, axis=0).max()
    assert span > 0.5  # the motion is large: metres and tenths of a radian
    assert np.abs(np.array(path) - reference).max() < 1e-6 * span
