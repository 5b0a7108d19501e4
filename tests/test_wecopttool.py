"""Our controllers against WecOptTool (issue 17, item 3): its first tutorial, Sandia's WaveBot in heave in a regular
wave of 0.3 Hz and 0.0625 m with |F_pto| <= 750 N, on the same panels (blocks/bodies/wavebot.gdf).

WecOptTool pins Capytaine 2.3.1 (we use 3.0), so it runs in a venv of its own (tests/wecopttool_wavebot.py), and
the test skips, saying why, when that venv cannot be installed. Checked: the two Capytaine versions give the hull
the same coefficients; WecOptTool's unlimited optimal control is the bound |F|^2 / (8 B); force-limited PI
controllers F = clip(c v + k z, +-750 N) held fixed give the power WecOptTool's pseudo-spectral (frequency-domain)
solution of the same saturated law gives; WecOptTool's optimal control with the limit bounds our best causal
controller from above, and the ratio is close to one.
"""
import json
import math
import subprocess
import venv

import numpy as np
import pytest
from conftest import REPO

from orchestrator import simulate
from orchestrator.hydro.bem import floating_body
from orchestrator.hydro.body import load_body
from orchestrator.studies.optimize import Variable, optimize

pytestmark = pytest.mark.validate  # (make validate: WecOptTool in a venv of its own, its optimizations)

SYSTEM = REPO / "systems" / "wavebot_pto_regular.yaml"
SCRIPT = REPO / "tests" / "wecopttool_wavebot.py"
MESH = REPO / "blocks" / "bodies" / "wavebot.gdf"
OMEGA = 2 * math.pi * 0.3  # rad/s
AMPLITUDE = 0.0625  # m
F_MAX = 750.0  # N
# held controllers (c [N.s/m], k [N/m]): linear (|F| 330 N), at the limit's edge, bang-bang, reactive and clipped
HELD = [(3000.0, 0.0), (10000.0, 0.0), (50000.0, 0.0), (20000.0, -24000.0)]
K_SOFT = -24000.0  # N/m: the softest PTO spring that leaves the WaveBot (C = 24 393 N/m) a restoring stiffness


WECOPTTOOL = "wecopttool==3.3.0"


@pytest.fixture(scope="module")
def wecopttool(tmp_path_factory, fmus):
    """WecOptTool's results on the WaveBot (tests/wecopttool_wavebot.py in a fresh venv with WecOptTool 3.3.0), made
    once for all pytest-xdist workers (under a lock) and kept in build/wecopttool/ under a digest of what they depend
    on (the script, the mesh, the held controllers, the pinned version): a warm build does not install and solve them
    again (about 90 s, while the other worker waits)."""
    import fcntl
    import hashlib

    digest = hashlib.sha256(b"\0".join([SCRIPT.read_bytes(), MESH.read_bytes(), json.dumps(HELD).encode(),
                                        WECOPTTOOL.encode()])).hexdigest()[:16]
    cache = REPO / "build" / "wecopttool"
    cache.mkdir(parents=True, exist_ok=True)
    out = cache / ("%s.json" % digest)
    folder = tmp_path_factory.getbasetemp().parent / "wecopttool"
    folder.mkdir(exist_ok=True)
    skipped = folder / "skipped.txt"
    with open(cache / "lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not out.exists() and not skipped.exists():
            venv.create(folder / "venv", with_pip=True)
            python = folder / "venv" / "bin" / "python"
            p = subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                                WECOPTTOOL], capture_output=True, text=True, timeout=900)
            if p.returncode:
                skipped.write_text("cannot install WecOptTool into a fresh venv (no package index?): %s"
                                   % p.stderr.strip()[-300:])
            else:
                part = cache / ("%s.json.part" % digest)  # beside it: the rename stays on one file system
                p = subprocess.run([str(python), str(SCRIPT), str(MESH), str(part), json.dumps(HELD)],
                                   capture_output=True, text=True, timeout=900, cwd=folder)
                assert p.returncode == 0, p.stderr[-3000:]
                part.replace(out)
    if skipped.exists() and not out.exists():
        pytest.skip(skipped.read_text())
    return json.loads(out.read_text())


def test_the_same_hull_through_both_capytaines(wecopttool, measured):
    """Our Capytaine (3.0) and WecOptTool's (2.3.1) on the same panels and lid at 0.3 Hz: A, B, |X| within 1 %, the
    hydrostatic stiffness and the mass (rho V) within 1e-6."""
    import capytaine as cpt
    import xarray as xr

    spec = load_body(REPO / "blocks" / "bodies" / "wavebot.yaml")
    body = floating_body(spec)
    ds = cpt.BEMSolver().fill_dataset(
        xr.Dataset(coords={"omega": [OMEGA], "wave_direction": [0.0], "radiating_dof": ["Heave"], "rho": [spec.rho],
                           "water_depth": [math.inf], "g": [spec.g]}), body, hydrostatics=False, progress_bar=False,
    ).squeeze()
    ours = {"added_mass_kg": float(ds.added_mass), "damping_N_s_per_m": float(ds.radiation_damping),
            "excitation_N_per_m": abs(complex(ds.excitation_force.values))}
    measured("wecopttool-hull", 100 * max(abs(v / wecopttool[k] - 1) for k, v in ours.items()), "%", 1.0)
    for key, value in ours.items():
        assert value == pytest.approx(wecopttool[key], rel=0.01), key
    assert spec.mass == pytest.approx(wecopttool["mass_kg"], rel=1e-6)
    C = float(body.compute_hydrostatic_stiffness(rho=spec.rho, g=spec.g).sel(influenced_dof="Heave",
                                                                              radiating_dof="Heave"))
    measured("wecopttool-hydrostatics", max(abs(spec.mass / wecopttool["mass_kg"] - 1),
                                            abs(C / wecopttool["stiffness_N_per_m"] - 1)), "", 1e-6)
    assert C == pytest.approx(wecopttool["stiffness_N_per_m"], rel=1e-6)


def test_wecopttools_unlimited_optimum_is_the_bound(wecopttool, measured):
    """Optimal control without a limit absorbs |F_exc|^2 / (8 B) (WecOptTool's own coefficients): within 0.5 %."""
    force = wecopttool["excitation_N_per_m"] * AMPLITUDE
    bound = force**2 / (8 * wecopttool["damping_N_s_per_m"])
    assert wecopttool["success"] == [True, True]
    measured("wecopttool-unlimited-power", wecopttool["power_unlimited_W"], "W", digits=5)
    measured("wecopttool-unlimited-bound", bound, "W", digits=5)
    assert wecopttool["power_unlimited_W"] == pytest.approx(bound, rel=0.005)


def test_force_limited_controllers_absorb_what_the_frequency_domain_says(wecopttool, fmus, measured):
    """Each held PI controller with |F| <= 750 N: our time-domain power (the WaveBot FMU on a LinearPTO) against
    WecOptTool's periodic pseudo-spectral solution of the same clipped law (20 harmonics): within 1 % (measured
    0.1-0.4 %); and the limit costs power as it says (the bang-bang damper absorbs far less than the reactive one)."""
    ours = {}
    for held in wecopttool["held"]:
        assert held["success"], held
        result = simulate(SYSTEM, start_values={"pto.c": held["c"], "pto.k": held["k"]})
        ours[held["c"], held["k"]] = result.summary["mean_power_W"]
        case = "[c=%g,k=%g]" % (held["c"], held["k"])
        measured("wecopttool-held-ours" + case, ours[held["c"], held["k"]], "W", 1.0, digits=4)
        measured("wecopttool-held-theirs" + case, held["power_W"], "W", digits=4)
        assert ours[held["c"], held["k"]] == pytest.approx(held["power_W"], rel=0.01), held
    # the linear one against the closed form 1/2 c |F|^2 / |Z_i + c|^2 (WecOptTool's coefficients): 0.5 %
    w = wecopttool
    reactance = OMEGA * (w["mass_kg"] + w["added_mass_kg"]) - w["stiffness_N_per_m"] / OMEGA
    force = w["excitation_N_per_m"] * AMPLITUDE
    linear = 0.5 * 3000.0 * force**2 / ((w["damping_N_s_per_m"] + 3000.0) ** 2 + reactance**2)
    assert ours[3000.0, 0.0] == pytest.approx(linear, rel=0.005)


def test_optimal_control_bounds_our_best_causal_controller(wecopttool, fmus, tmp_path, measured):
    """WecOptTool's optimal control with |F| <= 750 N (the tutorial's 48.3 W) is an upper bound our best causal
    controller approaches: the force-limited PI (k at the softest stable spring, c tuned; a 2-D search puts the
    optimum on that bound) within 3 % of it and not above it by more than the two BEM solves differ (0.5 %)."""
    doc = optimize(SYSTEM, [Variable("pto.c", 1e3, 5e4)], start_values={"pto.k": K_SOFT}, out=tmp_path / "opt",
                   workers=1)
    ratio = doc["objective"]["value"] / wecopttool["power_limited_W"]
    measured("wecopttool-causal-ratio", ratio, "", digits=3)
    measured("wecopttool-limited-optimum", wecopttool["power_limited_W"], "W", digits=4)
    measured("wecopttool-causal-c", doc["parameters"]["pto.c"], "N.s/m", digits=2)
    assert 0.97 < ratio < 1.005
    assert np.isfinite(doc["parameters"]["pto.c"])
