"""WAMIT output (WEC-Sim's RM3, blocks/devices/wecsim/rm3.out) read by orchestrator.hydro.wamit into Capytaine's shape, against
an independent solve of the same two bodies by another solver: WEC-Sim's own Capytaine run (rm3_capytaine.nc).
On the float the two BEM codes (two meshes) agree to 1-3 %; a reader that got a scale, a unit or the phase
convention wrong would be off by factors (rho, omega, L^k) or have the excitation's phase reversed. (On the spar
with its heave plate the two solves differ by far more, up to a factor 3 in heave damping, while its
hydrostatics agree: a question for the BEM checks of issue 18, not of this reader.)"""
import numpy as np
import pytest
import xarray as xr
from conftest import REPO

from orchestrator.errors import UserError
from orchestrator.hydro.wamit import read_wamit_out

WAMIT = REPO / "blocks" / "devices" / "wecsim" / "rm3.out"
CAPYTAINE = REPO / "blocks" / "devices" / "wecsim" / "rm3_capytaine.nc"


@pytest.fixture(scope="module")
def both():
    from capytaine.io.xarray import merge_complex_values
    ours = read_wamit_out(WAMIT, 1000.0, ["rm3_float", "rm3_spar"])
    with xr.open_dataset(CAPYTAINE) as ds:
        theirs = merge_complex_values(ds.load())
    return ours, theirs


def test_the_grid_and_the_water(both):
    ours, theirs = both
    assert ours.omega.size == 260 and ours.omega[0] == pytest.approx(0.02, rel=1e-5)
    assert ours.omega[-1] == pytest.approx(5.2, rel=1e-5) and float(ours.g) == 9.81
    assert np.isinf(float(ours.water_depth)) and list(ours.radiating_dof.values) == list(theirs.radiating_dof.values)


@pytest.mark.parametrize("dof, excitation", [("rm3_float__Heave", True), ("rm3_float__Pitch", True),
                                             ("rm3_float__Surge", False)])
def test_radiation_and_excitation_against_capytaine(both, dof, excitation):
    """Over 0.3-2.5 rad/s (periods 2.5-21 s): within 4 % of the largest value (measured 0.6-3 %); the excitation
    compared as complex numbers, so its phase convention too (the float's surge excitation differs by up to
    12 % between the two solves and is left out)."""
    ours, theirs = both
    band = dict(omega=slice(0.3, 2.5))
    for name in ("added_mass", "radiation_damping"):
        a = ours[name].sel(radiating_dof=dof, influenced_dof=dof).sel(**band).values
        b = theirs[name].sel(radiating_dof=dof, influenced_dof=dof).interp(omega=ours.omega.sel(**band)).values
        assert np.max(np.abs(a - b)) <= 0.04 * np.max(np.abs(b)), (name, dof)
    if excitation:
        x = ours.excitation_force.sel(influenced_dof=dof, wave_direction=0.0).sel(**band).values
        y = theirs.excitation_force.sel(influenced_dof=dof, wave_direction=0.0).interp(
            omega=ours.omega.sel(**band)).values
        assert np.max(np.abs(x - y)) <= 0.04 * np.max(np.abs(y)), dof


def test_hydrostatics_against_capytaine_and_the_waterplane(both):
    ours, theirs = both
    for dof in ("rm3_float__Heave", "rm3_spar__Heave"):
        c = float(ours.hydrostatic_stiffness.sel(radiating_dof=dof, influenced_dof=dof))
        assert c == pytest.approx(float(theirs.hydrostatic_stiffness.sel(radiating_dof=dof, influenced_dof=dof)),
                                  rel=1e-3)
    # the float's waterplane: an annulus of 20 m outer and 6 m inner diameter (WEC-Sim's RM3)
    float_c33 = float(ours.hydrostatic_stiffness.sel(radiating_dof="rm3_float__Heave", influenced_dof="rm3_float__Heave"))
    assert float_c33 == pytest.approx(1000.0 * 9.81 * np.pi * (10.0**2 - 3.0**2), rel=0.01)


def test_a_wamit_file_cut_short_or_not_wamits(tmp_path):
    lines = WAMIT.read_text().splitlines()
    cut = tmp_path / "cut.out"
    at = next(n for n, line in enumerate(lines) if line.strip().startswith("Wave period (sec)"))
    cut.write_text("\n".join(lines[:at + 8]) + "\n")
    with pytest.raises(UserError, match=r"cut\.out:%d: the block of omega = 0\.02 rad/s is cut short" % (at + 1)):
        read_wamit_out(cut, 1000.0)
    other = tmp_path / "other.out"
    other.write_text("hello\n")
    with pytest.raises(UserError, match="not a WAMIT output file"):
        read_wamit_out(other, 1000.0)
