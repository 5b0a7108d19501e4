"""An FMU's results do not depend on whether the host reads an output between setting its inputs and doStep.

libcosim, fmpy's SSP runner and our `--feedthrough none` call set -> doStep -> get; our default master calls
set -> get -> doStep -> get. A block that brought its outputs (and the energy integrated from them) up to its
inputs only when read gave F_pto = 0 in the first order (a PTO's force, power and energy)."""
import numpy as np
import pytest
from conftest import REPO
from fmu_driver import Driver

from orchestrator.cosim.runner import run_system
from orchestrator.cosim.system import load_system
from orchestrator.interchange import export_ssp
from orchestrator.interchange.peers import run_libcosim

#: start values that give a block's feedthrough something to do (a PTO's defaults c = k = 0 give no force)
START = {"LinearPTO": {"c": 2e3, "k": 300.0}, "RotaryPTO": {"c": 2e3, "k": 300.0},
         "LatchingPTO": {"c": 2e3, "t_latch": 0.3, "c_latch": 1e4}, "DeclutchingPTO": {"c": 2e3, "fraction": 0.3}}
STEPS, H = 300, 0.01


def _outputs(fmu, read_before_step):
    """Every Real output after each of STEPS steps with the sine inputs of fmu_driver, the host reading the
    outputs between set and doStep or not."""
    d = Driver(fmu, START.get(fmu.stem), instance="order")
    rows = []
    try:
        for k in range(STEPS):
            d.set(d.input_values(k * H))
            if read_before_step:
                d.get()
            d.step(k * H, H)
            rows.append(d.get())
    finally:
        d.close()
    return np.array(rows)


def _shipped(folder):
    fmus = sorted(folder.glob("*.fmu"))
    assert len(fmus) >= 9, "the shipped FMUs are missing from %s" % folder
    return fmus


@pytest.mark.parametrize("version", ["2", "3", "c", "c3"])
def test_outputs_do_not_depend_on_reads_between_set_and_do_step(request, version):
    folder = request.getfixturevalue({"2": "fmus", "3": "fmus3", "c": "cfmus", "c3": "cfmus3"}[version])
    differ = []
    for fmu in _shipped(folder):
        plain, read = _outputs(fmu, False), _outputs(fmu, True)
        if not np.array_equal(plain, read, equal_nan=True):
            differ.append(fmu.stem)
        if fmu.stem in START:   # the test has something to catch: the PTO works
            energy = Driver(fmu, START[fmu.stem]).outputs.index("E")
            assert abs(plain[-1, energy]) > 1e-3, fmu.stem
    assert not differ, "outputs depend on a read between set and doStep: %s" % differ


PLAIN = dict(algorithm="jacobi", input_approximation="zoh", feedthrough="none")


def _mean_power(**experiment):
    system = load_system(REPO / "systems" / "rm3_wamit_regular.yaml", **experiment)
    system.record_interval = 0.1
    summary = run_system(system, None, warn=lambda m: None)
    return summary["mean_power_W"], system


def test_rm3_pto_power_in_a_plain_master_is_the_default_masters(fmus):
    """RM3 (WEC-Sim's WAMIT data and PTO): --feedthrough none (set -> doStep -> get, Jacobi, held inputs) gave 0 W
    against 277 kW. It now differs from the default master by its coupling scheme alone, a one-step lag of first
    order: the gap halves with the step (5.3 % at WEC-Sim's 0.1 s) and is within 1 % at 0.01 s."""
    gaps = []
    for h in (0.02, 0.01):
        default, _ = _mean_power(step_size=h)
        plain, _ = _mean_power(step_size=h, **PLAIN)
        assert default > 1e5
        gaps.append((default - plain) / default)
    assert 0 < gaps[1] <= 0.01, gaps
    assert 1.6 < gaps[0] / gaps[1] < 2.4, gaps   # first order in the step


@pytest.mark.validate  # (make validate: libcosim on RM3; test_interchange runs libcosim in make test)
def test_rm3_pto_power_in_libcosim_is_the_plain_masters(fmus, tmp_path):
    """The same RM3 exported as SSP and run in libcosim at 0.01 s: the PTO's mean power over the report window equals
    our --feedthrough none run's (the same coupling scheme) within 0.01 % and the default master's within 1 %."""
    default, _ = _mean_power(step_size=0.01)
    plain, system = _mean_power(step_size=0.01, **PLAIN)
    ssp = export_ssp(system, tmp_path / "rm3.ssp")
    h = system.step_size
    values, _ = run_libcosim(ssp, system.stop_time, h, ["pto.P"], every_step=True)
    power = np.array(values["pto.P"])
    t = h * np.arange(1, len(power) + 1)
    lo, hi = system.report["window"]
    mean = float(np.mean(power[(t > lo + 1e-9) & (t <= hi + 1e-9)]))
    assert abs(mean - plain) <= 1e-4 * plain, (mean, plain)
    assert abs(mean - default) <= 0.01 * default, (mean, default)
