"""The step guard: a PTO that will diverge with the explicit coupling at the chosen step is warned of before the run,
with the largest step that does not. Against the closed forms of a damper on a mass, and against RM3's own runs on
either side of the step it names."""
import re

import numpy as np
import pytest
from conftest import REPO

from orchestrator.api import simulate
from orchestrator.cosim.stepguard import continuous_growth, largest_stable_step, loop_matrix, spectral_radius
from orchestrator.cosim.system import load_system

MASS = 1000.0  # kg
DAMPER = dict(mass=[[MASS]], stiffness=[[0.0]], damping=[[0.0]], gains=[-1.0], position=0, rate=0)


@pytest.mark.parametrize("lags, limit", [
    ([1.0, 0.0], 2.0),          # the force held (zoh): v_{n+1} = (1 - c dt / m) v_n, stable while c dt / m <= 2
    ([1.5, -0.5], 1.0),         # extrapolated to the midpoint: lambda = -1 at c dt / m = 1
    ([1.25, -0.25], 4.0 / 3.0),  # the PTO stepped first (Gauss-Seidel, midpoint): 2 - 1.5 c dt / m = 0
], ids=["zoh", "midpoint", "pto-first"])
def test_a_damper_on_a_mass_diverges_where_its_closed_form_says(lags, limit):
    c = 1e4  # N.s/m
    assert largest_stable_step(DAMPER, c, 0.0, 1.0, lags) == pytest.approx(limit * MASS / c, rel=0.01)


def test_one_step_of_the_loop_is_the_held_force_map():
    """zoh on a free mass against the exact map of a force held over a step, s_{n+1} = [[1, dt], [0, 1]] s_n +
    [dt^2 / 2m, dt / m] F_n with F_n = -c v_n."""
    c, dt = 2e3, 0.1
    T = loop_matrix(**DAMPER, c=c, k=0.0, dt=dt, lags=[1.0])
    exact = np.array([[1.0, dt - c * dt**2 / (2 * MASS)], [0.0, 1.0 - c * dt / MASS]])
    assert np.allclose(T, exact, rtol=1e-12, atol=1e-12)
    assert spectral_radius(T) == pytest.approx(1.0)  # the position's own eigenvalue: a free mass drifts


def test_a_negative_stiffness_beyond_the_joints_own_is_unstable_at_any_step():
    spring = dict(DAMPER, stiffness=[[1e5]])
    assert continuous_growth(spring, 0.0, -2e5) == pytest.approx(np.sqrt(1e5 / MASS))  # e^{t sqrt(k / m)}
    assert continuous_growth(spring, 0.0, -5e4) <= 1e-12 and largest_stable_step(spring, 0.0, -2e5, 0.1, [1.0]) == 0


def _rm3(c, step):
    """RM3 regular with the PTO's c [N.s/m] at the step [s], 1600-1700 steps: (largest |stroke| [m], warnings, and
    why the run failed: a diverged run fails, its rows kept)."""
    from orchestrator import RunError
    steps = 1700 if step < 0.092 else 1600
    try:
        r = simulate(REPO / "systems" / "rm3_regular.yaml", {"pto.c": c}, step_size=step, record_interval=step,
                     stop_time=round(steps * step, 9))
        error = None
    except RunError as exc:
        r, error = exc.result, str(exc)
    return float(np.max(np.abs(r["device.stroke"]))), r.summary["warnings"] + ([error] if error else [])


def test_rm3_diverges_beyond_the_step_the_guard_names_and_not_below(fmus):
    """c = 1.8e7 N.s/m: WEC-Sim's 0.1 s step diverges (issue 25); the guard's largest step lies between 0.09 s, where
    the stroke stays within 0.2 m over 153 s, and 0.095 s, where it exceeds 1e3 m."""
    warned = load_system(REPO / "systems" / "rm3_regular.yaml", {"pto.c": 1.8e7}).warnings
    line = next(w for w in warned if w.startswith("pto on device.F_pto_stroke:"))
    safe = float(re.search(r"the largest step that does not is about ([0-9.e+-]+) s", line).group(1))
    assert 0.09 < safe < 0.095, line
    stroke, warnings = _rm3(1.8e7, 0.09)
    assert stroke < 0.2 and not any("diverge" in w for w in warnings)
    stroke, warnings = _rm3(1.8e7, 0.095)
    assert stroke > 1e3 and any("diverge" in w for w in warnings)
    assert "the run diverged" in warnings[-1]  # and the run failed


@pytest.mark.parametrize("name", sorted(p.stem for p in (REPO / "systems").glob("*.yaml")))
def test_the_shipped_systems_steps_are_safe(fmus, name):
    assert not any("diverge" in w or "unstable at any step" in w
                   for w in load_system(REPO / "systems" / ("%s.yaml" % name)).warnings)
