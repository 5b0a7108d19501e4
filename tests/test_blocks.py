"""Each FMU alone, through fmpy, against closed-form solutions."""
import math
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from helpers import simulate
from orchestrator.blocks.wecphys.wave import wave_energy_density

M, K, Z_MAX = 250.0, 10000.0, 2.0
WN = math.sqrt(K / M)
ALL = ["SineWave", "Buoy1DoF", "Buoy2DoF", "Buoy3DoF", "LinearGenerator"]


@pytest.mark.parametrize("name", ALL)
def test_fmu_validates_with_units_and_descriptions(fmus, name):
    path = fmus / ("%s.fmu" % name)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    defined = {u.name for u in md.unitDefinitions}
    for v in md.modelVariables:
        assert v.description, "%s.%s has no description" % (name, v.name)
        if v.type == "Real":
            assert v.unit in defined, "%s.%s has no defined unit" % (name, v.name)
        if v.causality == "output":   # computed at initialization, or a sum since the start (exactly 0)
            assert (v.initial == "calculated" and v.start is None) or (v.initial == "exact" and float(v.start) == 0)
    # every output declares what it depends on directly: no dependencies means no algebraic loop through it
    deps = {u.variable.name: u.dependencies for u in md.outputs}
    assert len(deps) == len([v for v in md.modelVariables if v.causality == "output"])
    assert all(d is not None for d in deps.values())
    feedthrough = {name: sorted(x.name for x in d) for name, d in deps.items() if d}
    inputs = sorted(v.name for v in md.modelVariables if v.causality == "input")
    expected = {"SineWave": {}, "LinearGenerator": {"emf": ["v", "z"], "B": ["z"], "F_pto": ["z"]},
                "Buoy1DoF": {"a": inputs}, "Buoy2DoF": {"a": inputs, "alpha": inputs},
                "Buoy3DoF": {"a": inputs, "alpha": inputs, "alpha_phi": inputs}}[name]
    assert feedthrough == expected


@pytest.mark.parametrize("name", ALL)
def test_fmu_needs_only_the_standard_library(fmus, name, tmp_path):
    """The slave runs in an isolated interpreter without site-packages (-I -S)."""
    import subprocess
    import sys
    with zipfile.ZipFile(fmus / ("%s.fmu" % name)) as z:
        z.extractall(tmp_path)
    resources = tmp_path / "resources"
    module = (resources / "slavemodule.txt").read_text().strip()
    code = ("import sys; sys.path.insert(0, %r); import %s as mod; cls = getattr(mod, %r); "
            "s = cls(instance_name='x', resources=%r); s.setup_experiment(0.0, None, None); s.enter_initialization_mode(); "
            "s.exit_initialization_mode(); print(all(s.do_step(i * 0.01, 0.01) for i in range(10)), "
            "sorted(m for m in sys.modules if m.split('.')[0] in ('numpy', 'sympy', 'yaml', 'fmpy')))"
            % (str(resources), module, name, str(resources)))
    out = subprocess.run([sys.executable, "-I", "-S", "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "True []"


def test_sine_wave_amplitude_and_phase(fmus):
    H, T, phase, lever = 1.75, 3.5, 0.7, 0.5
    r = simulate(fmus / "SineWave.fmu", 7.0, 0.01, {"H": H, "T": T, "phase": phase, "lever": lever})
    E_w = 1030.0 * 9.81 * H ** 2 / 8
    expected = E_w * np.sin(2 * np.pi * r["time"] / T + phase)
    assert r["E_w"][-1] == pytest.approx(E_w, rel=1e-15)
    assert np.max(np.abs(r["F"] - expected)) < 1e-9 * E_w
    assert np.max(np.abs(r["tau"] - lever * expected)) < 1e-9 * E_w
    assert np.max(np.abs(r["eta"] - H / 2 * np.sin(2 * np.pi * r["time"] / T + phase))) < 1e-12


def test_sine_wave_ramp_starts_from_zero(fmus):
    r = simulate(fmus / "SineWave.fmu", 10.0, 0.01, {"t_ramp": 5.0, "phase": 1.0})
    assert r["F"][0] == 0.0
    late = r["time"] >= 5.0
    E_w = wave_energy_density(1.75, 1030.0)
    assert np.allclose(r["F"][late], E_w * np.sin(2 * np.pi * r["time"][late] / 3.5 + 1.0), atol=1e-9)


def test_buoy1dof_free_oscillation(fmus):
    """From z0 at rest with no force: z = z0 cos(wn t), energy k z0^2 / 2."""
    r = simulate(fmus / "Buoy1DoF.fmu", 10.0, 0.01, {"z0": 0.5})
    assert np.max(np.abs(r["z"] - 0.5 * np.cos(WN * r["time"]))) < 1e-9
    assert np.max(np.abs(r["E_mech"] / (0.5 * K * 0.25) - 1)) < 1e-10


def test_buoy1dof_step_force(fmus):
    """A constant force F from rest: z = F/k (1 - cos wn t); the work of F equals F z."""
    F = 5000.0
    r = simulate(fmus / "Buoy1DoF.fmu", 10.0, 0.01, inputs={"F_wave": F})
    assert np.max(np.abs(r["z"] - F / K * (1 - np.cos(WN * r["time"])))) < 1e-9
    assert np.max(np.abs(r["a"] - F / M * np.cos(WN * r["time"]))) < 1e-6
    assert np.allclose(r["W_F_wave"], F * r["z"], atol=1e-6)


def test_buoy1dof_damped(fmus):
    """With damping c: the underdamped closed form, and the work of damping equals the energy lost."""
    c, z0 = 200.0, 0.4
    zeta = c / (2 * math.sqrt(K * M))
    wd = WN * math.sqrt(1 - zeta ** 2)
    r = simulate(fmus / "Buoy1DoF.fmu", 8.0, 0.01, {"z0": z0, "c": c})
    t = r["time"]
    z = z0 * np.exp(-zeta * WN * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    assert np.max(np.abs(r["z"] - z)) < 1e-9
    assert np.allclose(r["E_mech"] + r["E_damping"], 0.5 * K * z0 ** 2, rtol=1e-9)


def test_buoy2dof_without_torque_equals_buoy1dof(fmus, measured):
    start = {"z0": 0.3, "v0": -0.2}
    one = simulate(fmus / "Buoy1DoF.fmu", 10.0, 0.01, start, {"F_wave": 1500.0, "F_pto": 300.0})
    two = simulate(fmus / "Buoy2DoF.fmu", 10.0, 0.01, start, {"F_wave": 1500.0, "F_pto": 300.0, "tau_wave": 0.0})
    measured("2dof-no-torque-vs-1dof", np.max(np.abs(one["z"] - two["z"])), "m", 1e-12)
    assert np.array_equal(one["z"], two["z"]) or np.max(np.abs(one["z"] - two["z"])) < 1e-12
    assert np.max(np.abs(two["theta"])) == 0.0


def test_buoy_stop_located_inside_the_step(fmus, measured):
    """F = 1.5 k z_max from rest reaches z_max at t* = arccos(1/3)/wn and is held there.

    The kinetic energy lost at the stop is m v*^2 / 2 with v* the closed-form speed at t*:
    it is right only if the contact is located inside the (long) communication step.
    """
    F = 1.5 * K * Z_MAX
    r = simulate(fmus / "Buoy1DoF.fmu", 3.0, 0.1, {"max_substep": 0.01}, {"F_wave": F, "F_pto": 0.0})
    t_star = math.acos(1 - K * Z_MAX / F) / WN
    v_star = F / K * WN * math.sin(WN * t_star)
    assert np.max(r["z"]) == Z_MAX
    assert np.all(r["z"] <= Z_MAX)
    after = r["time"] > t_star
    assert np.all(r["z"][after] == Z_MAX) and np.all(r["v"][after] == 0.0)
    assert r["stop_hits"][-1] == 1
    measured("stop-inside-step", abs(r["E_stop"][-1] / (0.5 * M * v_star ** 2) - 1), "", 1e-6)
    assert r["E_stop"][-1] == pytest.approx(0.5 * M * v_star ** 2, rel=1e-6)
    # energy books: work of F = mechanical energy + stop loss, to the RK4 error at 0.01 s sub-steps
    assert r["W_F_wave"][-1] == pytest.approx(r["E_mech"][-1] + r["E_stop"][-1], rel=1e-7)


def _stop_reference(force, h, m=M, k=K, z_max=Z_MAX):
    """The 1-DoF buoy at its stops under a force held over each step, solved exactly step by step (no
    project code): free motion z(s) = F/k + (z0 - F/k) cos(wn s) + v0/wn sin(wn s), an inelastic impact
    where |z| reaches z_max (the rate zeroed), held there while the net force pushes outward."""
    from scipy.optimize import brentq
    z, v, held, hits, rows = 0.0, 0.0, 0, 0, []

    def free(z0, v0, F, s):
        zf = F / k
        return (zf + (z0 - zf) * math.cos(WN * s) + v0 / WN * math.sin(WN * s),
                -(z0 - zf) * WN * math.sin(WN * s) + v0 * math.cos(WN * s))
    for F in force:
        left = h
        while left > 0.0:
            if held and (F - k * held * z_max) * held <= 0.0:   # the net force points back inside: released
                held = 0
            if held:
                break
            samples = np.linspace(0.0, left, 65)
            excess = [abs(free(z, v, F, s)[0]) - z_max for s in samples]
            cross = next((i for i, e in enumerate(excess) if e > 0.0), None)
            if cross is None:
                z, v = free(z, v, F, left)
                break
            s_hit = brentq(lambda s, z=z, v=v, F=F: abs(free(z, v, F, s)[0]) - z_max, samples[cross - 1], samples[cross], xtol=1e-15)
            held = 1 if free(z, v, F, s_hit)[0] > 0 else -1
            z, v, hits, left = held * z_max, 0.0, hits + 1, left - s_hit
        rows.append((z, hits))
    return np.array(rows)


def test_buoy_stop_release_and_count(fmus, measured):
    """A force that pushes past the stop and back, held over each 1 ms step: the FMU's heave and its count
    of contacts equal those of the exact step-by-step solution."""
    from fmpy import simulate_fmu
    h, T = 1e-3, 20.0
    t = np.arange(0.0, T + h / 2, h)
    force = 30000.0 * np.sin(2 * np.pi * t / 3.5)
    signal = np.array(list(zip(t, force, np.zeros_like(t))),
                      dtype=[("time", np.float64), ("F_wave", np.float64), ("F_pto", np.float64)])
    r = simulate_fmu(str(fmus / "Buoy1DoF.fmu"), stop_time=T, step_size=h, output_interval=h, input=signal)
    reference = _stop_reference(force[:len(r) - 1], h)
    assert r["stop_hits"][-1] == reference[-1, 1] >= 10
    assert np.array_equal(r["stop_hits"][1:], reference[:, 1])
    measured("stops-exact-contacts", reference[-1, 1], "", digits=3)
    measured("stops-exact-heave", np.max(np.abs(r["z"][1:] - reference[:, 0])), "m", 1e-8)
    assert np.max(np.abs(r["z"][1:] - reference[:, 0])) < 1e-8
    assert np.max(np.abs(r["z"])) == Z_MAX


def test_generator_rl_step_response(fmus, measured):
    """Constant speed at z = 0: i = emf / R_t (1 - exp(-t R_t / L)), emf = N B0 l v."""
    N, length, R, L, R_load, B0 = 200.0, 0.4823, 0.045, 0.48, 1.317, 0.75
    v = 0.8
    r = simulate(fmus / "LinearGenerator.fmu", 2.0, 0.01, inputs={"z": 0.0, "v": v})
    emf = N * B0 * length * v
    Rt = R + R_load
    i = emf / Rt * (1 - np.exp(-r["time"] * Rt / L))
    assert r["emf"][-1] == pytest.approx(emf, rel=1e-14)
    measured("generator-step", np.max(np.abs(r["i"] - i)) / (emf / Rt), "", 1e-10)
    assert np.max(np.abs(r["i"] - i)) < 1e-10 * emf / Rt
    assert np.allclose(r["P"], R_load * r["i"] ** 2, rtol=1e-12)
    assert np.allclose(r["F_pto"], N * B0 * length * r["i"], rtol=1e-12)
    # energy: work of the emf = magnetic energy + coil loss + load energy
    assert r["E_in"][-1] == pytest.approx(r["E_mag"][-1] + r["E_coil"][-1] + r["E"][-1], rel=1e-10)


def test_generator_flux_parabola(fmus):
    z = 1.2
    r = simulate(fmus / "LinearGenerator.fmu", 0.1, 0.01, inputs={"z": z, "v": 1.0})
    assert r["B"][-1] == pytest.approx(0.75 - 0.75 / 4 * z ** 2, rel=1e-14)


def test_generator_steady_amplitude(fmus, measured):
    """Under v = V sin(w t) at z = 0 the current amplitude is |emf| / |R + R_load + j w L|."""
    from fmpy import simulate_fmu
    T, V = 3.5, 1.0
    w = 2 * np.pi / T
    t = np.linspace(0, 16, 80001)
    signal = np.array(list(zip(t, np.zeros_like(t), V * np.sin(w * t))),
                      dtype=[("time", np.float64), ("z", np.float64), ("v", np.float64)])
    r = simulate_fmu(str(fmus / "LinearGenerator.fmu"), stop_time=16.0, output_interval=2e-4, input=signal)
    steady = r["time"] > 8.0  # the time constant L / (R + R_load) is 0.35 s
    amplitude = np.max(np.abs(r["i"][steady]))
    expected = 200 * 0.75 * 0.4823 * V / abs(0.045 + 1.317 + 1j * w * 0.48)
    measured("generator-steady-amplitude", abs(amplitude / expected - 1), "", 2e-4)
    assert amplitude == pytest.approx(expected, rel=2e-4)


@pytest.mark.parametrize("fmu, name, value, text", [
    ("Buoy1DoF", "m", -1.0, "m = -1 kg must be > 0"),
    ("Buoy1DoF", "k", -5.0, "k = -5 N/m must be >= 0"),
    ("Buoy1DoF", "z_max", 0.0, "z_max = 0 m must be >= 0.001"),
    ("Buoy1DoF", "z0", 3.0, "exceeds the travel limit"),
    ("Buoy2DoF", "I", 0.0, "I = 0 kg.m2 must be > 0"),
    ("LinearGenerator", "L", 0.0, "L = 0 H must be > 0"),
    ("LinearGenerator", "N", -200.0, "N = -200 1 must be > 0"),
    ("SineWave", "T", 0.0, "T = 0 s must be >= 0.1"),   # a gravity wave's period (wecphys.wave.MIN_PERIOD)
])
def test_parameter_out_of_range_is_refused(fmus, name, value, text, fmu):
    from orchestrator.cosim.fmi import FmuFailure, Instance
    from orchestrator.cosim.introspect import read_fmu_variables
    from orchestrator.cosim.system import Component
    path = fmus / ("%s.fmu" % fmu)
    md, variables = read_fmu_variables(path)
    inst = Instance(Component("blk", path, {}, md, variables), 0.0, 1.0)
    try:
        inst.set_start_values({name: value})
        inst.enter_initialization()
        with pytest.raises(FmuFailure) as err:
            inst.exit_initialization()
        assert text in str(err.value)
    finally:
        inst.close()


def test_breaking_wave_is_warned_not_refused(fmus):
    from orchestrator.cosim.fmi import Instance
    from orchestrator.cosim.introspect import read_fmu_variables
    from orchestrator.cosim.system import Component
    path = fmus / "SineWave.fmu"
    md, variables = read_fmu_variables(path)
    inst = Instance(Component("wave", path, {}, md, variables), 0.0, 1.0)
    try:
        inst.set_start_values({"H": 2.5, "T": 1.5})
        inst.enter_initialization()
        inst.exit_initialization()
        assert any("breaking limit" in w for w in inst.warnings())
    finally:
        inst.close()



def test_sine_wave_width_scales_the_force(fmus):
    """F = E_w width sin(...): E_w [J/m2 = N/m] times a crest width [m] is a force [N]."""
    one = simulate(fmus / "SineWave.fmu", 2.0, 0.01, {"width": 1.0})
    three = simulate(fmus / "SineWave.fmu", 2.0, 0.01, {"width": 3.0})
    assert np.allclose(three["F"], 3.0 * one["F"], rtol=1e-14, atol=0)
    assert three["amplitude"][-1] == pytest.approx(3.0 * wave_energy_density(1.75, 1030.0), rel=1e-15)


def test_generator_flux_follows_its_travel(fmus):
    """Unless a is set, B(z) = B0 (1 - (z / z_max)^2): zero at the end of the generator's travel."""
    r = simulate(fmus / "LinearGenerator.fmu", 0.02, 0.01, {"z_max": 3.0}, inputs={"z": 1.5, "v": 0.0})
    assert r["B"][-1] == pytest.approx(0.75 * (1 - 0.25), rel=1e-14)
    r = simulate(fmus / "LinearGenerator.fmu", 0.02, 0.01, {"z_max": 3.0}, inputs={"z": 3.0, "v": 0.0})
    assert abs(r["B"][-1]) < 1e-15


def _generator(fmus, start, inputs=None):
    from orchestrator.cosim.fmi import Instance
    from orchestrator.cosim.introspect import read_fmu_variables
    from orchestrator.cosim.system import Component
    path = fmus / "LinearGenerator.fmu"
    md, variables = read_fmu_variables(path)
    inst = Instance(Component("generator", path, {}, md, variables), 0.0, 1.0)
    inst.set_start_values({**start, **(inputs or {})})
    inst.enter_initialization()
    return inst


def test_generator_refuses_a_field_that_changes_sign_inside_its_travel(fmus):
    from orchestrator.cosim.fmi import FmuFailure
    inst = _generator(fmus, {"a": 0.5})          # B0 - a z_max^2 = 0.75 - 2 < 0
    try:
        with pytest.raises(FmuFailure) as err:
            inst.exit_initialization()
        assert "changes sign at |z| = 1.225 m, inside the travel z_max = 2 m" in str(err.value)
    finally:
        inst.close()


def test_generator_warns_once_where_the_field_changed_sign(fmus):
    """Driven beyond its travel (a buoy whose limit is larger than the generator's z_max), B < 0: a warning."""
    inst = _generator(fmus, {}, {"z": 2.5, "v": 0.1})
    try:
        inst.exit_initialization()
        for k in range(3):
            inst.do_step(k * 0.01, 0.01)
        warnings = [w for w in inst.warnings() if "changed sign" in w]
        assert len(warnings) == 1 and warnings[0].startswith("[warning]") and "z_max = 2 m" in warnings[0]
    finally:
        inst.close()


def test_nonfinite_input_is_refused_with_an_error_in_the_log(fmus):
    from orchestrator.cosim.fmi import FmuFailure
    inst = _generator(fmus, {})
    try:
        inst.exit_initialization()
        vrs, values = inst.real_buffers(["z", "v"])
        values[0], values[1] = 0.0, float("nan")
        inst.set_reals(vrs, values)
        with pytest.raises(FmuFailure) as err:
            inst.do_step(0.0, 0.01)
        assert any(w.startswith("[error]") and "non-finite input at t = 0 s" in w for w in inst.warnings())
        assert "discard" in str(err.value)   # pythonfmu 0.7's do_step can only report fmi2Discard
    finally:
        inst.close()
