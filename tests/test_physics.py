"""The plain-Python physics shared by the FMUs, tests and references."""
import math

import numpy as np
import pytest
from orchestrator.blocks.wecphys.chain import solve_linear
from orchestrator.blocks.wecphys.generator import CoilCircuit, paper_load, paper_load_rule
from orchestrator.blocks.wecphys.wave import breaking_warning, deep_water_wavelength, ramp, steepness


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_solve_linear_against_numpy(n):
    rng = np.random.default_rng(n)
    for _ in range(50):
        A = rng.normal(size=(n, n)) + n * np.eye(n)
        b = rng.normal(size=n)
        assert np.allclose(solve_linear(A.tolist(), b.tolist()), np.linalg.solve(A, b), rtol=1e-12, atol=1e-12)


def test_paper_loads_fit_the_rule():
    """MODEL.md: both loads fit R_load = omega L + 10 R (2.4606 exactly, 1.3117 for 3.5 s)."""
    assert paper_load_rule(1.5, 0.045, 0.48) == pytest.approx(2.4606, abs=5e-5)
    assert paper_load_rule(3.5, 0.045, 0.48) == pytest.approx(1.3117, abs=5e-5)
    assert paper_load(3.5) == 1.317 and paper_load(1.5) == 2.4606


def test_breaking_limit():
    assert deep_water_wavelength(1.5) == pytest.approx(9.81 * 2.25 / (2 * math.pi))
    assert steepness(2.5, 1.5) == pytest.approx(0.712, abs=1e-3)
    assert breaking_warning(2.5, 1.5) is not None
    assert breaking_warning(1.75, 3.5) is None   # H/lambda = 0.0915 < 1/7


def test_ramp_is_smooth_and_bounded():
    t = np.linspace(-1, 6, 701)
    r = np.array([ramp(x, 5.0) for x in t])
    assert r[0] == 0.0 and r[-1] == 1.0 and np.all(np.diff(r) >= 0) and ramp(2.5, 5.0) == pytest.approx(0.5)


def test_coil_exact_step_matches_fine_rk4():
    """The exponential step of the coil equals a fine RK4 solution of L di/dt = emf - R_t i."""
    coil = CoilCircuit(200, 0.4823, 0.045, 0.48, 1.317, 0.75, 0.1875, i0=3.0)
    coil.advance(0.7, 1.3, 0.25)
    emf = 200 * (0.75 - 0.1875 * 0.49) * 0.4823 * 1.3
    i, h = 3.0, 1e-5
    f = lambda i: (emf - 1.362 * i) / 0.48  # noqa: E731
    energy = 0.0
    for _ in range(25000):
        k1 = f(i)
        k2 = f(i + h / 2 * k1)
        k3 = f(i + h / 2 * k2)
        k4 = f(i + h * k3)
        i_new = i + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        energy += 1.317 * h * (i * i + 4 * ((i + i_new) / 2) ** 2 + i_new * i_new) / 6
        i = i_new
    assert coil.i == pytest.approx(i, rel=1e-12)
    assert coil.E_load == pytest.approx(energy, rel=1e-7)


def _train(seed=3, n=200):
    from orchestrator.blocks.wecphys.excitation import ExcitationCoefficients, WaveTrain
    rng = np.random.default_rng(seed)
    omegas = np.linspace(0.2, 3.0, 40)
    coefficients = ExcitationCoefficients(omegas, {"heave": [(float(a), float(b)) for a, b in rng.normal(size=(40, 2)) * 1e5]})
    components = [(float(w), float(a), float(p)) for w, a, p in
                  zip(rng.uniform(0.3, 2.9, n), rng.uniform(0.0, 0.2, n), rng.uniform(0, 2 * math.pi, n))]
    return WaveTrain(components, coefficients, t_ramp=0.0), components, coefficients


def test_wave_train_rotation_against_the_exact_phases():
    """Ten minutes at 10 ms (60 exact resyncs) of 200 components, the phases advanced by rotation: eta and the excitation within 1e-9 of
    their sums of cosines evaluated exactly (numpy), at the same times as a master calls (k * dt)."""
    train, components, coefficients = _train()
    w, a, p = (np.array(x) for x in zip(*components))
    X = np.array([coefficients("heave", float(x)) for x in w])
    worst_eta = worst_force = 0.0
    for k in range(1, 60_001):
        t = k * 0.01
        eta, (force,) = train(t)
        if k % 997 == 0 or k > 59_990:
            theta = w * t + p
            worst_eta = max(worst_eta, abs(eta - np.sum(a * np.cos(theta))))
            worst_force = max(worst_force, abs(force - np.sum((a * X * np.exp(1j * theta)).real)))
    assert worst_eta < 1e-9 * np.sum(a) and worst_force < 1e-9 * np.sum(a * abs(X))


def test_wave_train_restored_from_its_state_continues_identically():
    """A train restored from another's state (an FMU state, a checkpoint) gives bit for bit what the original gives."""
    import json

    from orchestrator.blocks.wec_common import plain_json  # as the FMUs serialize their states
    one, _, _ = _train()
    for k in range(1, 1500):
        one(k * 0.1)
    two, _, _ = _train()
    two.restore(json.loads(json.dumps(one.state(), default=plain_json)))
    assert [one(k * 0.1) for k in range(1500, 3000)] == [two(k * 0.1) for k in range(1500, 3000)]
