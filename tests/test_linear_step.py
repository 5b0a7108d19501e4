"""The exact step of a linear buoy (wecphys.linear) against scipy: the matrix exponential, the step, its books."""
import math
import types

import numpy as np
import pytest
from orchestrator.blocks.wecphys.chain import ChainDynamics
from orchestrator.blocks.wecphys.linear import LinearStep, expm
from scipy.integrate import quad_vec, solve_ivp
from scipy.linalg import expm as scipy_expm


@pytest.mark.parametrize("scale", [1e-3, 0.4, 3.0, 40.0])
def test_expm_against_scipy(scale):
    """Random 9 x 9 matrices, norms from below the Taylor series' 1/2 to 40 times it (scaling and squaring)."""
    rng = np.random.default_rng(7)
    m = scale * rng.standard_normal((9, 9)) / 3.0
    ours = np.array(expm(m.tolist()))
    theirs = scipy_expm(m)
    assert np.abs(ours - theirs).max() <= 1e-12 * max(1.0, np.abs(theirs).max())


def test_step_and_books_against_scipy():
    """s(h) = e^{Mh} (s, u) against scipy's expm, and int z^T Q z dt against a quadrature of the trajectory."""
    rng = np.random.default_rng(3)
    n, m, h = 5, 2, 0.37
    F = rng.standard_normal((n, n)) - 2.0 * np.eye(n)
    G = rng.standard_normal((n, m))
    Q = rng.standard_normal((n + m, n + m))
    Q = Q + Q.T
    step = LinearStep(F.tolist(), G.tolist(), [Q.tolist(), None], h)
    z = rng.standard_normal(n + m)
    s, (book, none) = step.step(z.tolist())
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = F, G
    assert np.abs(np.array(s) - (scipy_expm(M * h) @ z)[:n]).max() <= 1e-12 * np.abs(z).max()

    def integrand(t):
        zt = scipy_expm(M * t) @ z
        return zt @ Q @ zt
    expected = quad_vec(integrand, 0.0, h, epsabs=1e-14, epsrel=1e-13)[0]
    assert book == pytest.approx(expected, rel=1e-10) and none == 0.0


def _heaving_body(linear):
    """A body's dynamics module as orchestrator.hydro.model writes it: mass 3e4 kg, stiffness 2e5 N/m, two radiation
    poles; linear() only when asked (without, the integrator takes RK4 steps)."""
    K, D = 2.0e5, 3.0e4
    module = types.SimpleNamespace(
        __name__="heaving_body_%s" % linear,
        CHAIN={"joints": [{"damping": "c", "limit": None, "start_position": "z0", "start_rate": "v0"}],
               "inputs": [{"joint": 0, "gain": 1.0}, {"joint": 0, "gain": -1.0}]},
        PARAMETERS=("c", "z0", "v0"),
        RADIATION={"A": [[-1.0, 0.5, 0.0], [-0.5, -1.0, 0.0], [0.0, 0.0, -3.0]], "B": [[2.0], [0.0], [2.0]],
                   "C": [[-3.0e4, -4.0e3, 6.0e4]]},
        mass_matrix=lambda q, p: ((D,),),
        potential=lambda q, p: 0.5 * K * q[0] ** 2,
        dynamics_terms=lambda q, qd, p: (((D,),), (K * q[0],)))
    if linear:
        module.linear = lambda p: True
    return module


def test_exact_steps_against_rk4_and_scipy():
    """The exact path (a linear module) and the RK4 path (the same module without linear()) through ChainDynamics,
    forced by two sines with a generator-like second input, against scipy's solve_ivp of the same ODE; the exact
    path's energy books close to round-off."""
    params = {"c": 4.0e4, "z0": 0.1, "v0": 0.0}
    h, steps = 0.01, 400
    runs = {}
    for linear in (True, False):
        d = ChainDynamics(_heaving_body(linear), params, 0.01)
        assert (d._linear is not None) == linear
        for k in range(steps):
            t = k * h
            d.advance([3.0e4 * math.sin(0.8 * t) + 2.0e4 * math.sin(1.3 * t), 500.0 * math.cos(0.5 * t)], h)
        runs[linear] = d
    exact, rk4 = runs[True], runs[False]
    A, B, C = (np.array(_heaving_body(False).RADIATION[k]) for k in "ABC")

    def rhs(t, y):
        k = math.floor(t / h + 1e-9) * h   # the inputs held over each step
        f = 3.0e4 * math.sin(0.8 * k) + 2.0e4 * math.sin(1.3 * k) - 500.0 * math.cos(0.5 * k)
        z, v, x = y[0], y[1], y[2:]
        return np.concatenate([[v, (f - 2.0e5 * z - 4.0e4 * v - C[0] @ x) / 3.0e4], A @ x + B[:, 0] * v])
    y = np.concatenate([[0.1, 0.0], np.zeros(3)])
    for k in range(steps):
        y = solve_ivp(rhs, (k * h, (k + 1) * h), y, rtol=1e-12, atol=1e-14, method="DOP853").y[:, -1]
    scale = np.abs(y[:2]).max()
    assert abs(exact.q[0] - y[0]) <= 1e-9 * scale and abs(exact.qd[0] - y[1]) <= 1e-8 * scale
    assert abs(rk4.q[0] - exact.q[0]) <= 1e-7 * scale
    for run in (exact, rk4):
        balance = sum(run.work) - (run.mechanical_energy() - 0.5 * 2.0e5 * 0.1 ** 2) - run.damping_loss - run.radiated
        assert abs(balance) <= (1e-12 if run is exact else 1e-6) * max(abs(w) for w in run.work)
    assert exact.damping_loss == pytest.approx(rk4.damping_loss, rel=1e-7)
    assert exact.radiated == pytest.approx(rk4.radiated, rel=1e-7)
    # q'' at the end: the ODE's right-hand side at the exact path's state, with the last step's inputs
    assert exact.qdd[0] == pytest.approx(rhs((steps - 1) * h, np.array(exact.q + exact.qd + exact.x))[1], rel=1e-12)
