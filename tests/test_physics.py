"""The plain-Python physics shared by the FMUs, tests and references."""
import math

import numpy as np
import pytest
from wecphys.chain import solve_linear
from wecphys.generator import CoilCircuit, paper_load, paper_load_rule
from wecphys.wave import breaking_warning, deep_water_wavelength, ramp, steepness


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
