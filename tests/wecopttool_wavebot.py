"""WecOptTool's first tutorial (WaveBot in heave, optimal control for mechanical power), run on our WaveBot mesh.

Run in a Python with WecOptTool (its own venv: WecOptTool pins Capytaine 2.3.1), by tests/test_wecopttool.py:

    python tests/wecopttool_wavebot.py blocks/bodies/wavebot.gdf OUT.json '[[c, k], ...]'

The case is the tutorial's part 1: a regular wave of 0.3 Hz and 0.0625 m amplitude, the BEM at 10 harmonics of
0.3 Hz, an unstructured (pseudo-spectral) PTO force, |F| <= 750 N checked at 4 sub-steps; solved with the force
limit and without. Then the periodic response of given force-limited PI controllers F = clip(c v + k z, +-750 N)
(WecOptTool's pid_controller with its gains held by the bounds, 20 harmonics): the frequency domain of a saturated
PTO. Writes the optimal mean mechanical power of each [W, absorbed > 0] and the BEM coefficients
at the wave's frequency (rho 1025 kg/m3, infinite depth: WecOptTool's defaults).
"""

import json
import sys

import capytaine as cpy
import jax.numpy as jnp
import numpy as np
import wecopttool as wot
from scipy.optimize import Bounds

WAVE_FREQUENCY = 0.3  # Hz
AMPLITUDE = 0.0625  # m
HARMONICS = 10  # the tutorial's
HELD_HARMONICS = 20  # for the held controllers: a clipped force has harmonics (bang-bang: 10 give 4 % less power)
F_MAX = 750.0  # N
SUBSTEPS = 4


def main(mesh_file, out, gains):
    mesh = cpy.load_mesh(mesh_file)
    body = cpy.FloatingBody(mesh=mesh, lid_mesh=mesh.generate_lid(-2e-2), name="WaveBot")
    body.add_translation_dof(name="Heave")
    freq = wot.frequency(WAVE_FREQUENCY, HARMONICS, False)
    bem = wot.run_bem(body, freq)
    waves = wot.waves.regular_wave(WAVE_FREQUENCY, HARMONICS, WAVE_FREQUENCY, AMPLITUDE, 30, 0)
    pto = wot.pto.PTO(1, np.eye(1), wot.controllers.unstructured_controller(), None, None, ["PTO_Heave"])

    def force_limit(wec, x_wec, x_opt, wave):
        return F_MAX - jnp.abs(pto.force(wec, x_wec, x_opt, wave, SUBSTEPS).flatten())

    powers = {}
    for label, constraints in (("limited", [{"type": "ineq", "fun": force_limit}]), ("unlimited", [])):
        wec = wot.WEC.from_bem(bem, constraints=constraints, friction=None, f_add={"PTO": pto.force_on_wec})
        result = wec.solve(waves, pto.mechanical_average_power, 2 * HARMONICS, optim_options={"maxiter": 200},
                           scale_x_wec=1e1, scale_x_opt=1e-3, scale_obj=1e-2)
        powers[label] = -float(result[0].fun)  # WecOptTool's power is negative when absorbed
        powers[label + "_success"] = bool(result[0].success)

    held = []
    freq = wot.frequency(WAVE_FREQUENCY, HELD_HARMONICS, False)
    bem_held = wot.run_bem(body, freq)
    waves_held = wot.waves.regular_wave(WAVE_FREQUENCY, HELD_HARMONICS, WAVE_FREQUENCY, AMPLITUDE, 30, 0)
    for c, k in gains:  # a held controller: the solve only meets the dynamics (its objective cannot move)
        pid = wot.pto.PTO(1, np.eye(1), wot.controllers.pid_controller(1, True, True, False, saturation=[F_MAX]),
                          None, None, ["PTO_Heave"])
        wec = wot.WEC.from_bem(bem_held, friction=None, f_add={"PTO": pid.force_on_wec})
        gains = np.array([-c, -k])  # WecOptTool's PTO force acts on the body; ours is the reaction F = c v + k z
        result = wec.solve(waves_held, pid.mechanical_average_power, 2, x_opt_0=gains, bounds_opt=Bounds(gains, gains), optim_options={"maxiter": 200}, scale_x_wec=1e1,
                           scale_x_opt=1e-3, scale_obj=1e-2)
        held.append({"c": c, "k": k, "power_W": -float(result[0].fun), "success": bool(result[0].success)})

    at = bem.sel(omega=2 * np.pi * WAVE_FREQUENCY).squeeze()
    excitation = complex((at["Froude_Krylov_force"] + at["diffraction_force"]).values)
    json.dump({
        "power_limited_W": powers["limited"],
        "power_unlimited_W": powers["unlimited"],
        "held": held,
        "success": [powers["limited_success"], powers["unlimited_success"]],
        "added_mass_kg": float(at["added_mass"]),
        "damping_N_s_per_m": float(at["radiation_damping"]),
        "excitation_N_per_m": abs(excitation),
        "stiffness_N_per_m": float(bem["hydrostatic_stiffness"].squeeze()),
        "mass_kg": float(bem["inertia_matrix"].squeeze()),
        "wecopttool": wot.__version__ if hasattr(wot, "__version__") else "",
        "capytaine": cpy.__version__,
    }, open(out, "w"))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], json.loads(sys.argv[3]) if len(sys.argv) > 3 else [])
