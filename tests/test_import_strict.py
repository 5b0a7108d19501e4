"""BEM imports read strictly (issue 29, items 3 and 8): a field that is not a number, a block missing, a period that
makes no sense, a file cut anywhere, or data without physical sense is one line naming the line, never data read
wrongly without a word; a valid file cut after a whole block is exactly the data that is there."""

import math
import random
import types

import numpy as np
import pytest
import xarray as xr
from conftest import REPO

from orchestrator.errors import UserError
from orchestrator.hydro.wamit import read_wamit_out

RM3 = REPO / "blocks" / "devices" / "wecsim" / "rm3.out"


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """rm3.out's header, its two limit blocks and its first four frequencies: (lines, path, dataset)."""
    lines = RM3.read_text().splitlines()
    periods = [n for n, line in enumerate(lines) if line.strip().startswith("Wave period (sec) =")]
    kept = lines[: periods[4]]
    path = tmp_path_factory.mktemp("wamit") / "small.out"
    path.write_text("\n".join(kept) + "\n")
    return kept, path, read_wamit_out(path, 1000.0)


def _write(tmp_path, lines):
    path = tmp_path / "bad.out"
    path.write_text("\n".join(lines) + "\n")
    return path


def _first(lines, start_text, after=0):
    return next(n for n in range(after, len(lines)) if lines[n].strip().startswith(start_text))


def _data_rows(lines):
    """(line, kind) of every AB and X row of the finite-frequency blocks."""
    rows, section, finite = [], None, False
    for n, line in enumerate(lines):
        text = line.strip()
        if text.startswith("Wave period"):
            finite, section = text.startswith("Wave period (sec)"), None
        elif text.startswith("ADDED-MASS"):
            section = "AB"
        elif text.startswith("DIFFRACTION EXCITING"):
            section = "X"
        elif text.startswith(("HASKIND", "RESPONSE", "FROUDE", "SCATTERING")):
            section = None
        elif finite and section and text[:1].isdigit():
            rows.append((n, section))
    return rows


def test_the_small_file_is_rm3s_data(small):
    """The cut file holds rm3.out's first four frequencies exactly (the reader itself against the whole file)."""
    _, _, ds = small
    whole = read_wamit_out(RM3, 1000.0)
    assert len(ds.omega) == 4
    for name in ("added_mass", "radiation_damping", "excitation_force"):
        assert np.array_equal(ds[name].values, whole[name].sel(omega=ds.omega).values)
    assert np.array_equal(ds.added_mass_inf.values, whole.added_mass_inf.values)


@pytest.mark.parametrize("bad", ["NaN", "-nan", "Infinity", "inf", "****", "1.2.3", "x"])
@pytest.mark.parametrize("kind", ["AB", "X"])
def test_a_field_that_is_no_number_names_its_line(small, tmp_path, bad, kind):
    """NaN, -nan, Infinity or Fortran's **** in a field shifted the columns (A took B's value) or became 0: now the
    line is named, in an added-mass row and in an excitation row alike."""
    lines, _, _ = small
    n = next(row for row, k in _data_rows(lines) if k == kind)
    fields = lines[n].split()
    fields[2 if kind == "AB" else 1] = bad
    with pytest.raises(UserError, match=r":%d: " % (n + 1)):
        read_wamit_out(_write(tmp_path, lines[:n] + ["  ".join(fields)] + lines[n + 1:]), 1000.0)


def test_random_fields_replaced_name_their_line(small, tmp_path):
    """A fuzz (seeded): 30 random numeric fields of the finite blocks replaced by garbage, one at a time: each is an
    error naming exactly that line."""
    lines, _, _ = small
    rows = _data_rows(lines)
    rng = random.Random(29)
    for _ in range(30):
        n, _ = rng.choice(rows)
        fields = lines[n].split()
        k = rng.randrange(len(fields))
        fields[k] = rng.choice(["NaN", "-nan", "****", "1e999", "1,5", "--1", "e3", ""]) or "x"
        with pytest.raises(UserError, match=r":%d: " % (n + 1)):
            read_wamit_out(_write(tmp_path, lines[:n] + ["  ".join(fields)] + lines[n + 1:]), 1000.0)


def test_a_file_cut_anywhere_is_an_error_or_exactly_its_data(small, tmp_path):
    """Cut at 40 random lines (seeded): either one line saying what is missing, or a dataset whose frequencies are
    some of the file's with exactly their values (a cut inside an excitation table read 23 of 44 frequencies)."""
    lines, _, whole = small
    rng = random.Random(8)
    for cut in sorted(rng.sample(range(1, len(lines)), 40)) + [len(lines) - 1]:
        try:
            ds = read_wamit_out(_write(tmp_path, lines[:cut]), 1000.0)
        except UserError:
            continue
        assert set(ds.omega.values) <= set(whole.omega.values)
        for name in ("added_mass", "radiation_damping", "excitation_force"):
            assert np.array_equal(ds[name].values, whole[name].sel(omega=ds.omega).values), (cut, name)


def _replace(lines, start_text, old, new, after=0):
    n = _first(lines, start_text, after)
    return lines[:n] + [lines[n].replace(old, new, 1)] + lines[n + 1:], n


@pytest.mark.parametrize("start, old, new, words", [
    ("Gravity:", "9.81000", "0.0", "gravity = 0"),
    ("Gravity:", "1.00000", "0.0", "the length scale = 0"),
    ("Gravity:", "9.81000", "NaN", "not a number"),
    ("Gravity:", "1.00000", "", "expected 1 numbers"),
    ("Water depth:", "infinite", "deep", "not a number"),
    ("Volumes (VOLX,VOLY,VOLZ):", "725.834", "-725.834", "VOLZ = -725.834"),
    ("Volumes (VOLX,VOLY,VOLZ):", "725.834", "0.0", "VOLZ = 0"),
    ("Volumes (VOLX,VOLY,VOLZ):", "725.834", "", "expected 3 numbers"),
    ("C(3,3),C(3,4),C(3,5):", "285.52", "NaN", "not a number"),
    ("C(3,3),C(3,4),C(3,5):", "285.52", "-285.52", "unstable in heave"),
    ("Wave period (sec) =", "3.141593E+02", "-3.141593E+02", "wave period = -314"),
    ("Wave period (sec) =", "3.141593E+02", "0.0", "wave period = 0"),
    ("Wave period (sec) =", "3.141593E+02", "", "not a number"),
])
def test_a_header_or_period_without_sense_names_its_line(small, tmp_path, start, old, new, words):
    """Gravity or length scale 0 or NaN, one number on the Gravity line, `Water depth: deep`, a volume negative, zero
    or missing, NaN or a negative C(3,3), a period negative, zero or blank: each its line (they gave masses of
    -7.26e5 kg, C33 = -3.1, a dropped block or a ZeroDivisionError)."""
    lines, _, _ = small
    changed, n = _replace(lines, start, old, new)
    with pytest.raises(UserError, match=r":%d: .*%s" % (n + 1, words.replace("(", r"\(").replace(")", r"\)"))):
        read_wamit_out(_write(tmp_path, changed), 1000.0)


def test_blocks_missing_or_twice_are_refused(small, tmp_path):
    """A fractional mode number (the row was dropped), a block given twice (it overwrote the first), a block that
    lacks an entry the others have, no infinite-frequency block (KeyError 'added_mass_inf'), the wrong count of body
    names (ValueError): one line each."""
    lines, _, _ = small
    n = next(row for row, k in _data_rows(lines) if k == "AB")
    fields = lines[n].split()
    with pytest.raises(UserError, match="whole numbers"):
        read_wamit_out(_write(tmp_path, lines[:n] + ["1.5 " + " ".join(fields[1:])] + lines[n + 1:]), 1000.0)
    periods = [k for k, line in enumerate(lines) if line.strip().startswith("Wave period (sec) =")]
    twice = lines + lines[periods[0]:periods[1]]
    with pytest.raises(UserError, match="a second block of omega"):
        read_wamit_out(_write(tmp_path, twice), 1000.0)
    with pytest.raises(UserError, match="no added mass and damping of modes"):
        read_wamit_out(_write(tmp_path, lines[:n] + lines[n + 1:]), 1000.0)
    zero = _first(lines, "Wave period = zero")
    first = _first(lines, "Wave period (sec) =")
    with pytest.raises(UserError, match="no infinite-frequency block"):
        read_wamit_out(_write(tmp_path, lines[:zero] + lines[first:]), 1000.0)
    with pytest.raises(UserError, match="3 body names for the 2 bodies"):
        read_wamit_out(_write(tmp_path, lines), 1000.0, ["a", "b", "c"])
    with pytest.raises(UserError, match="density"):
        read_wamit_out(_write(tmp_path, lines), 0.0)


def _nc_spec():
    return types.SimpleNamespace(path=REPO / "d.yaml", lines={"bem": 3}, bem_file=REPO / "x.nc")


@pytest.fixture(scope="module")
def capytaine_data():
    from capytaine.io.xarray import merge_complex_values
    with xr.open_dataset(REPO / "blocks" / "devices" / "wecsim" / "rm3_capytaine.nc") as raw:
        return merge_complex_values(raw.load())


def _with_omegas(ds, omegas):
    return ds.assign_coords(omega=np.asarray(omegas, dtype=float))


@pytest.mark.parametrize("change, words", [
    (lambda w: np.where(np.arange(len(w)) == 3, np.nan, w), "is NaN"),
    (lambda w: np.where(np.arange(len(w)) == 3, -w, w), "must be > 0"),
    (lambda w: np.where(np.arange(len(w)) < 2, np.inf, w), "2 infinite frequencies"),
    (lambda w: np.where(np.arange(len(w)) == 3, w[4], w), "given twice"),
], ids=["nan", "negative", "two-infinite", "duplicate"])
def test_a_capytaine_dataset_with_frequencies_that_make_no_sense(capytaine_data, change, words):
    """One NaN frequency was taken (its added mass became A_inf: 2.12e6 kg for 1.24e6), two infinite ones, a
    duplicate and a negative one broke the fit or ran long: one line each."""
    from orchestrator.devices.bem import _checked_frequencies
    with pytest.raises(UserError, match=words):
        _checked_frequencies(_nc_spec(), _with_omegas(capytaine_data, change(capytaine_data.omega.values)))


def test_a_capytaine_dataset_in_descending_order_is_the_same_data(capytaine_data):
    """Descending frequencies (a LinAlgError in the fit before) are sorted: the same dataset; one frequency alone is
    refused, and NaN coefficients too."""
    from orchestrator.devices.bem import _checked_frequencies
    reverse = capytaine_data.isel(omega=slice(None, None, -1))
    ours = _checked_frequencies(_nc_spec(), reverse)
    assert np.array_equal(ours.omega.values, np.sort(capytaine_data.omega.values))
    assert np.array_equal(ours.added_mass.values, capytaine_data.sortby("omega").added_mass.values)
    finite = np.nonzero(np.isfinite(capytaine_data.omega.values))[0]
    with pytest.raises(UserError, match="at least 3"):
        _checked_frequencies(_nc_spec(), capytaine_data.isel(omega=finite[:1]))
    damaged = capytaine_data.copy(deep=True)
    damaged["radiation_damping"][{"omega": int(finite[2])}] = math.nan
    with pytest.raises(UserError, match="radiation_damping holds NaN"):
        _checked_frequencies(_nc_spec(), damaged)


def test_a_capytaine_dataset_of_beam_seas_alone_is_refused(capytaine_data):
    """Excitation in beam seas only (wave_direction pi/2) was taken as head seas (the nearest direction) and ran
    five times longer: one line naming the directions. Head seas among others, or written as 2 pi, are taken."""
    from orchestrator.devices.bem import _checked_frequencies
    beam = capytaine_data.assign_coords(wave_direction=[math.pi / 2])
    with pytest.raises(UserError, match="no head seas in it"):
        _checked_frequencies(_nc_spec(), beam)
    assert _checked_frequencies(_nc_spec(), capytaine_data.assign_coords(wave_direction=[2 * math.pi])) is not None
    both = xr.concat([capytaine_data, beam], dim="wave_direction")
    assert _checked_frequencies(_nc_spec(), both) is not None
