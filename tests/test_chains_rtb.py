"""Every chain's generated dynamics against an independent implementation: the Robotics Toolbox for
Python, built from the same DH rows, gives the inertia matrix, C(q, q') q' and the gravity load."""
import numpy as np
import pytest
import roboticstoolbox as rtb
import sympy as sp
from conftest import REPO

from orchestrator.chains.chain import JOINT_VARIABLE, load_chain
from orchestrator.chains.derive import derive, generate_module

CHAINS = sorted((REPO / "blocks" / "chains").glob("*.yaml"))
Q = sp.Symbol(JOINT_VARIABLE, real=True)


def _module(spec, tmp_path):
    """The generated dynamics module of a chain, imported from its source."""
    import importlib.util
    path = tmp_path / ("%s_dynamics.py" % spec.name.lower())
    path.write_text(generate_module(derive(spec)))
    module_spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(module_spec)
    module_spec.loader.exec_module(module)
    return module


def _robot(spec, values, net_mass):
    """The chain as an rtb.DHRobot: one link per joint, its bodies lumped (mass, centre, inertia about the
    centre by the parallel-axis theorem). net_mass: each body's mass less its buoyancy (what gravity pulls)."""
    def num(expr):
        return float(sp.sympify(expr).subs(values))
    links = []
    for index, joint in enumerate(spec.joints):
        bodies = [b for b in spec.bodies if b.link == index]
        masses = [num(b.mass) for b in bodies]
        centres = [np.array([num(x) for x in b.centre]) for b in bodies]
        total = sum(masses)
        centre = sum(m * c for m, c in zip(masses, centres)) / total if total > 0 else np.zeros(3)
        inertia = np.zeros((3, 3))
        for m, c, b in zip(masses, centres, bodies):
            d = c - centre
            inertia += np.array([[num(x) for x in row] for row in b.inertia]) + m * (d @ d * np.eye(3) - np.outer(d, d))
        dh = {k: sp.sympify(v).subs(values) for k, v in joint.dh.items()}
        variable = "theta" if joint.type == "revolute" else "d"
        assert sp.simplify(sp.diff(dh[variable], Q) - 1) == 0, "the toolbox's joint variable enters as + q"
        offset = float(dh[variable].subs(Q, 0))
        common = dict(a=float(dh["a"]), alpha=float(dh["alpha"]), offset=offset, r=centre, I=inertia,
                      m=net_mass(bodies, masses) if net_mass else total)
        if joint.type == "revolute":
            links.append(rtb.RevoluteDH(d=float(dh["d"]), **common))
        else:
            links.append(rtb.PrismaticDH(theta=float(dh["theta"]), qlim=[-10, 10], **common))
    return rtb.DHRobot(links, name=spec.name)


def _values(spec):
    """Parameter values: the start values, with every joint spring made stiff (the paper's pitch has none)."""
    values = {sp.Symbol(n, real=True): p.start for n, p in spec.parameters.items()}
    for j in spec.joints:
        if j.stiffness:
            values[sp.Symbol(j.stiffness, real=True)] = 1500.0 + values[sp.Symbol(j.stiffness, real=True)]
    return values


def _random_states(spec, rng, count=25):
    for _ in range(count):
        q = [rng.uniform(-np.pi, np.pi) if j.type == "revolute" else rng.uniform(-1.9, 1.9) for j in spec.joints]
        yield np.array(q), rng.normal(0.0, 1.0, len(q))


@pytest.mark.parametrize("chain", CHAINS, ids=[c.stem for c in CHAINS])
def test_inertia_and_coriolis_match_the_robotics_toolbox(chain, tmp_path, measured):
    spec = load_chain(chain)
    model = _module(spec, tmp_path)
    values = _values(spec)
    p = tuple(values[sp.Symbol(name, real=True)] for name in model.PARAMETERS)
    robot = _robot(spec, values, None)
    rng = np.random.default_rng(7)
    worst = 0.0
    for q, qd in _random_states(spec, rng):
        D = np.array(model.mass_matrix(list(q), p))
        scale = np.max(np.abs(D))
        C = np.array(model.coriolis_matrix(list(q), list(qd), p))
        D_rtb, Cqd_rtb = robot.inertia(q), robot.coriolis(q, qd) @ qd
        worst = max(worst, np.max(np.abs(D - D_rtb)) / scale, np.max(np.abs(C @ qd - Cqd_rtb)) / scale)
        assert np.allclose(D, D_rtb, rtol=0, atol=1e-10 * scale), (q, D, D_rtb)
        assert np.allclose(C @ qd, Cqd_rtb, rtol=0, atol=1e-10 * scale), (q, qd)
    measured("rtb-inertia-coriolis[%s]" % chain.stem, worst, "", 1e-10)


@pytest.mark.parametrize("chain", CHAINS, ids=[c.stem for c in CHAINS])
def test_potential_gradient_matches_the_robotics_toolbox(chain, tmp_path):
    """dV/dq = springs + the gravity load of what gravity pulls, mass less buoyancy. The shipped chains float
    (buoyancy = mass: no gravity load), so the chain is also derived without buoyancy, where gravity acts."""
    spec = load_chain(chain)
    values = _values(spec)
    gravity = [float(sp.sympify(g).subs(values)) for g in spec.gravity]
    for sinks in (False, True):
        if sinks:
            for body in spec.bodies:
                body.buoyancy = sp.Integer(0)
        model = _module(spec, tmp_path)
        p = tuple(values[sp.Symbol(name, real=True)] for name in model.PARAMETERS)
        robot = _robot(spec, values, lambda bodies, masses: sum(
            m - float(sp.sympify(b.buoyancy).subs(values)) for b, m in zip(bodies, masses)))
        stiffness = [float(values[sp.Symbol(j.stiffness, real=True)]) if j.stiffness else 0.0 for j in spec.joints]
        floating = all(link.m == 0 for link in robot.links)   # the toolbox refuses a robot without masses
        rng = np.random.default_rng(11)
        for q, _ in _random_states(spec, rng):
            ours = np.array(model.potential_gradient(list(q), p))
            load = np.zeros(len(q)) if floating else robot.gravload(q, gravity=gravity)
            theirs = load + np.array(stiffness) * q
            assert np.allclose(ours, theirs, rtol=1e-10, atol=1e-8), (sinks, q, ours, theirs)
        assert floating != sinks
        if sinks:
            assert np.max(np.abs(robot.gravload(q, gravity=gravity))) > 1.0   # gravity is really in play
