"""Nothing silent about bad BEM data: a device whose radiation fit misses its tolerance badly is refused by the
build in one line (unless it says accept_fit: true), and what the checks and fits warn of is in the FMU's annotation
and in every run's warnings."""
import dataclasses

import numpy as np
import pytest
from conftest import REPO

from orchestrator.cosim.introspect import data_notes
from orchestrator.cosim.runner import run_system
from orchestrator.cosim.system import load_system
from orchestrator.devices.model import _fit, device_data
from orchestrator.devices.spec import load_device
from orchestrator.errors import UserError


@pytest.fixture(scope="module")
def resonant():
    """RM3 on WEC-Sim's WAMIT data with a narrow resonance added to the float's heave damping at 1 rad/s (as a gap
    between bodies gives one), its added mass left as it was: no state space of the fit's order follows it."""
    spec = load_device(REPO / "blocks" / "devices" / "rm3_wamit.yaml")
    data, _ = device_data(spec, log=lambda m: None)
    w = data.omegas
    damping = data.damping.copy()
    damping[:, 0, 0] += 2.0 * np.max(damping[:, 0, 0]) * np.exp(-((w - 1.0) / 0.03) ** 2)
    return dataclasses.replace(data, damping=damping, notes=[], warnings=[], radiation={})


def test_a_fit_far_off_its_tolerance_is_refused_in_one_line(resonant):
    with pytest.raises(UserError) as refused:
        _fit(dataclasses.replace(resonant, notes=[], warnings=[]), False, log=lambda m: None)
    text = str(refused.value)
    assert "\n" not in text and str(resonant.spec.path) in text
    assert "float__Heave <- float__Heave" in text and "misses the 2 % tolerance by more than 5 times" in text
    assert "fit: {max: ...}" in text and "accept_fit: true" in text


def test_an_accepted_bad_fit_is_built_and_warned_of(resonant):
    data = dataclasses.replace(resonant, spec=dataclasses.replace(resonant.spec, accept_fit=True), notes=[],
                               warnings=[])
    fit = _fit(data, False, log=lambda m: None)
    assert fit["fits"]["float__Heave <- float__Heave"][1] > 0.1   # the damping error the refusal names
    assert any("float__Heave <- float__Heave" in w and "misses the 2 % tolerance" in w for w in data.warnings)


def test_the_shipped_devices_fits_are_within_what_the_build_accepts(fmus):
    """Every shipped device builds (none needs accept_fit), and OSWEC's FMU carries its data's warnings (coarse
    panels at its top frequency, frequencies dropped where the damping is not positive semi-definite)."""
    notes = data_notes(fmus / "OswecDevice.fmu")
    assert any("panels per wavelength" in n for n in notes) and any("dropped" in n for n in notes)
    assert data_notes(fmus / "PaperCylinderBuoy.fmu") == []   # a clean fit says nothing


def test_a_run_repeats_its_fmus_data_warnings(fmus):
    """oswec_regular: the summary's warnings (and the Result's) hold the OSWEC device FMU's notes."""
    system = load_system(REPO / "systems" / "oswec_regular.yaml", stop_time=2.0)
    summary = run_system(system, None, warn=lambda m: None)
    device = [w for w in summary["warnings"] if "(OswecDevice.fmu):" in w]
    assert device and any("panels per wavelength" in w for w in device)
