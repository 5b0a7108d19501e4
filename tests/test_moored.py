"""Floating, moored devices: a planar joint (WEC-Sim's Floating 3DOF) on RM3 with WEC-Sim's mooring matrix, the time
domain against the frequency domain of the same 4-DOF system (the WAMIT data's coefficients through the chain's J at
q = 0, the mooring stiffness through its point's kinematics), the MooringMatrix block against its closed form, in
C as in Python, and the energy books with the mooring."""

import math

import numpy as np
import pytest
import yaml
from conftest import REPO, run_cli
from test_devices import _phasor

from orchestrator import simulate
from orchestrator.devices.model import device_data, frequency_response, linearization, mooring_impedance
from orchestrator.devices.spec import load_device

MOORED = REPO / "blocks" / "devices" / "rm3_moored.yaml"
SYSTEM = REPO / "systems" / "rm3_mooring_matrix_regular.yaml"
PTO = 1.2e6     # N.s/m: WEC-Sim's PTO damping of the mooring examples
SURGE = 1e5     # N/m: WEC-Sim's mooring matrix, surge only, at the origin


@pytest.fixture(scope="module")
def moored(fmus):
    return device_data(load_device(MOORED), log=lambda m: None)[0]


def test_a_planar_joint_is_surge_heave_and_pitch_about_its_origin(moored):
    """The spar's Jacobian at its centre of gravity (21.29 m below the joint's origin): surge 1, heave 1, pitch -21.29
    m of surge per rad; the float's (0.72 m down) rides the stroke too; the chain's pitch inertia is both bodies'
    I_yy plus m d^2 about the origin (the parallel-axis theorem, a closed form of the file's numbers)."""
    spec = moored.spec
    assert [j.name for j in spec.joints] == ["floating_surge", "floating_heave", "floating_pitch", "stroke"]
    J = dict(zip(moored.dofs, moored.J))
    assert np.allclose(J["spar__Surge"], [1, 0, -21.29, 0]) and np.allclose(J["float__Surge"], [1, 0, -0.72, 0])
    assert np.allclose(J["float__Heave"], [0, 1, 0, 1]) and np.allclose(J["spar__Pitch"], [0, 0, 1, 0])
    float_, spar = spec.body("float"), spec.body("spar")
    pitch = float_.inertia[1][1] + float_.mass * 0.72**2 + spar.inertia[1][1] + spar.mass * 21.29**2
    assert moored.rigid_mass[2, 2] == pytest.approx(pitch, rel=1e-12)
    assert moored.rigid_mass[0, 2] == pytest.approx(-(float_.mass * 0.72 + spar.mass * 21.29), rel=1e-12)


@pytest.mark.parametrize("T", [6.0, 8.0, 10.0, 12.0])
def test_the_mooring_matrix_rm3_against_the_frequency_domain(moored, T):
    """rm3_mooring_matrix_regular at H = 0.25 m, where linear theory holds: the steady amplitudes of the spar's
    surge, heave and pitch at the origin and of the stroke within 1 % of Z q = J^T X with the mooring's J_p^T K J_p
    (from the BEM data, no fit), the PTO's mean power c w^2 |stroke|^2 / 2 within 1 % (all within 0.25 % here). The
    device's chain is evaluated at q: at the system's H = 2.5 m the time domain departs from the linear solution by
    up to 1.3 % (pitch at T = 12 s), by 0.03 % at 0.25 m. The mooring's surge resonance (about 33 s, nearly
    undamped) would ring from the start for many minutes: a 200 s ramp hardly excites it, and the last 30 wave
    periods of 600 s are fitted. dt 0.05 s: at WEC-Sim's 0.1 s the PTO's energy (its power held over each step) is
    1.1 % low at T = 6 s, the amplitudes still within 0.4 %."""
    w = 2 * math.pi / T
    stop, H = 600.0, 0.25
    result = simulate(SYSTEM, start_values={"wave.T": T, "wave.H": H, "wave.t_ramp": 200.0}, stop_time=stop,
                      step_size=0.05, fmu_dir="c", progress=False)  # the C FMUs: equal to the Python ones (test_c_fmus)
    K = np.zeros((6, 6))
    K[0, 0] = SURGE
    impedance = mooring_impedance(moored.spec, "spar", [0.0, 0.0, 0.0], K, np.zeros((6, 6)), w)
    q = frequency_response(moored, w, False, damping={"stroke": PTO}, impedance=impedance) * H / 2
    t = result.time
    last = t >= stop - 30 * T
    for k, joint in enumerate(moored.spec.joints):
        simulated = _phasor(t[last], result["device." + joint.name][last], w)
        assert abs(simulated) == pytest.approx(abs(q[k]), rel=1e-2), joint.name
    power = np.polyfit(t[last], result["pto.E"][last], 1)[0]
    assert power == pytest.approx(PTO * w * w * abs(q[3]) ** 2 / 2, rel=1e-2)


@pytest.mark.parametrize("T", [8.0, 12.0])
def test_about_a_mean_offset_the_frequency_domain_is_linearised_there(moored, T, measured):
    """A heave pretension F0 = -86 kN on the spar (about MoorDyn's lines' weight on it) pulls the spar down by
    z = F0 / C_33 of the spar alone (the float rides the stroke s = -z; the mooring matrix has no heave stiffness).
    About that mean, closed forms of the file's numbers: the float surges by (s - 0.72 m) per rad of pitch, and
    the hydrostatic force the offset carries turns with the pitch: a pitch stiffness C_33 z 21.29 m beyond still
    water's. The time domain at H = 0.25 m runs about the mean (its fitted constants within 0.5 % of |z|: the
    chain's second-order terms move it by 0.2 % at T = 12 s), its amplitudes within 1 % of the frequency domain
    about the mean; about still water the pitch is several % off."""
    spar_heave = moored.dofs.index("spar__Heave")
    C33, F0 = moored.stiffness[spar_heave, spar_heave], -8.6e4
    z = F0 / C33
    mean = np.array([0.0, z, 0.0, -z])
    about = {"mean": linearization(moored, mean), "still": linearization(moored)}
    pitch = [j.name for j in moored.spec.joints].index("floating_pitch")
    assert about["mean"].J[moored.dofs.index("float__Surge"), pitch] == pytest.approx(-z - 0.72, rel=1e-12)
    geometric = about["mean"].restoring[pitch, pitch] - about["still"].restoring[pitch, pitch]
    assert geometric == pytest.approx(C33 * z * 21.29, rel=1e-9)
    w, stop, H = 2 * math.pi / T, 600.0, 0.25
    result = simulate(SYSTEM, start_values={"wave.T": T, "wave.H": H, "wave.t_ramp": 200.0, "mooring.F0_3": F0,
                                            "device.floating_heave_0": z, "device.stroke_0": -z},
                      stop_time=stop, step_size=0.05, fmu_dir="c", progress=False)
    K = np.zeros((6, 6))
    K[0, 0] = SURGE
    impedance = mooring_impedance(moored.spec, "spar", [0.0, 0.0, 0.0], K, np.zeros((6, 6)), w)
    t = result.time
    last = t >= stop - 30 * T
    basis = np.column_stack([np.ones_like(t[last]), np.cos(w * t[last]), np.sin(w * t[last])])
    fits = [np.linalg.lstsq(basis, result["device." + j.name][last], rcond=None)[0] for j in moored.spec.joints]
    simulated = np.array([abs(complex(c, -s)) for _, c, s in fits])
    for label, linear in about.items():
        q = frequency_response(moored, w, False, damping={"stroke": PTO}, impedance=impedance, about=linear) * H / 2
        measured("offset-td-vs-fd-%s[T=%g]" % (label, T), 100 * np.max(np.abs(simulated / np.abs(q) - 1)), "%",
                 1.0 if label == "mean" else None)
        if label == "mean":
            assert simulated == pytest.approx(np.abs(q), rel=1e-2)
    assert [c0 for c0, _, _ in fits] == pytest.approx(mean, abs=5e-3 * abs(z))


def _matrices(seed=3):
    """A stiffness with an antisymmetric part, a damping and a pretension (six DOFs), as start values."""
    rng = np.random.default_rng(seed)
    K, C, F0 = rng.normal(size=(6, 6)) * 1e4, rng.normal(size=(6, 6)) * 1e3, rng.normal(size=6) * 1e3
    start = {"k_%d%d" % (i + 1, j + 1): K[i, j] for i in range(6) for j in range(6)}
    start.update({"c_%d%d" % (i + 1, j + 1): C[i, j] for i in range(6) for j in range(6)})
    start.update({"F0_%d" % (i + 1): F0[i] for i in range(6)})
    return K, C, F0, start


@pytest.mark.parametrize("folder", ["fmus", "cfmus"])
def test_the_mooring_matrix_block_against_its_closed_form(request, folder):
    """A point moving at a constant velocity v from x0, set before each step: F = F0 - K x - C v after each set;
    E_stored = x.K_s.x / 2 - F0.x; E_dissipated the sum of (v.C.v + x_n.K_a.v) h and W_in that of -F_n.v h over the
    steps (numpy's matrices, not the block's loops), in the Python FMU and in the C FMU."""
    from fmu_driver import Driver
    from orchestrator.blocks.wecphys.mooring import DOFS
    K, C, F0, start = _matrices()
    x0, v = np.array([0.3, -0.2, 0.1, 0.02, -0.03, 0.01]), np.array([0.05, 0.02, -0.04, 0.003, 0.002, -0.001])
    d = Driver(request.getfixturevalue(folder) / "MooringMatrix.fmu", start)
    forces = ["F_surge", "F_sway", "F_heave", "M_roll", "M_pitch", "M_yaw"]
    h, work, dissipated = 0.1, 0.0, 0.0
    Ka = 0.5 * (K - K.T)
    try:
        for n in range(50):
            x = x0 + v * n * h
            d.set({**dict(zip(DOFS, x)), **{dof + "_rate": r for dof, r in zip(DOFS, v)}})
            F = np.array(d.get(forces))
            assert np.allclose(F, F0 - K @ x - C @ v, rtol=1e-12, atol=1e-9)
            assert d.get(["E_stored"])[0] == pytest.approx(0.5 * x @ (0.5 * (K + K.T)) @ x - F0 @ x, rel=1e-12)
            d.step(n * h, h)
            work -= F @ v * h
            dissipated += (v @ C @ v + x @ Ka @ v) * h
            assert d.get(["W_in", "E_dissipated"]) == pytest.approx([work, dissipated], rel=1e-12)
    finally:
        d.close()


def test_the_energy_books_with_the_mooring(fmus):
    """rm3_mooring_matrix_regular with a damped, pretensioned mooring (k_11 1e5 N/m, k_55 2e7 N.m/rad, c_11 2e4
    N.s/m, F0_1 1e4 N) at dt 0.05 s: each FMU's own books close within 1e-4 of its work (the mooring's, its inputs
    held over each step, 5e-5); across each connection the two sides' books agree within 2e-3 of the work (the
    explicit coupling's truncation, second order in the step: the PTO's 1.1e-3 at 0.05 s is 2.7e-4 at 0.025 s),
    and the wave's work equals every stored and dissipated energy within 1e-3 of it."""
    start = {"mooring.k_55": 2e7, "mooring.c_11": 2e4, "mooring.F0_1": 1e4}
    result = simulate(SYSTEM, start_values=start, stop_time=200.0, step_size=0.05, progress=False)
    books = result.summary["energy_books"]
    for name, own in books["components"].items():
        assert abs(own["residual_J"]) <= 1e-4 * abs(own["work_J"]), (name, own)
    assert books["components"]["mooring"]["dissipated_J"] > 0
    pairs = {tuple(c["between"]): c for c in books["connections"]}
    assert set(pairs) == {("device", "mooring"), ("device", "pto")}
    assert all(abs(c["relative_mismatch"]) < 2e-3 for c in pairs.values()), pairs
    assert books["relative_residual"] is not None and abs(books["relative_residual"]) < 1e-3, books
    assert not [w for w in result.summary["warnings"] if w.startswith("energy books")]


def test_bad_moored_device_files_get_one_line(tmp_path):
    """A planar joint with an axis, on a body that already has a joint, and an unknown joint type: exit 2, one line
    naming the file, the place and the fix."""
    doc = yaml.safe_load(MOORED.read_text())
    cases = {
        "axis": ({"name": "floating", "type": "planar", "parent": "world", "child": "spar", "axis": [1, 0, 0]},
                 "joints.floating.axis: a planar joint takes no axis"),
        "twice": ({"name": "floating", "type": "planar", "parent": "world", "child": "float"},
                  "body float is the child of two joints (floating and stroke)"),
        "type": ({"name": "floating", "type": "planer", "parent": "world", "child": "spar"},
                 "unknown joint type 'planer' (did you mean 'planar'?)"),
    }
    for key, (joint, message) in cases.items():
        bad = dict(doc, joints=[joint, doc["joints"][1]])
        bad["bodies"] = [dict(b, mesh=str(MOORED.parent / b["mesh"])) for b in doc["bodies"]]
        bad["bem"] = {"file": str(MOORED.parent / doc["bem"]["file"])}
        path = tmp_path / ("%s.yaml" % key)
        path.write_text(yaml.safe_dump(bad))
        code, out, err = run_cli("build", path, "--out", tmp_path / "out")
        errors = [line for line in err.splitlines() if line.startswith("error:")]
        assert code == 2 and len(errors) == 1 and message in errors[0], (key, err)


@pytest.mark.validate  # (make validate: minutes of runs)
def test_a_power_matrix_of_the_moored_device(tmp_path):
    """rm3_mooring_matrix_irregular over Hm0 0.05 and 0.1 m at Te 7 s (300 s runs, the same seed): in seas this small
    the device (its chain evaluated at q), its mooring and PTO are linear, so the mean power scales as Hm0^2: the
    0.1 m bin has 4 times the 0.05 m bin's, within 1e-5 (6e-7 here; 2e-4 between 1 and 2 m, the chain's
    nonlinearity)."""
    from orchestrator import power_matrix
    matrix = power_matrix(REPO / "systems" / "rm3_mooring_matrix_irregular.yaml", [0.05, 0.1], [7.0], te_step=1.0,
                          duration=300.0, out=tmp_path / "pm", workers=1, progress=False, log=lambda m: None)
    power = matrix["mean_power_W"].sel(Te=7.0).values
    assert power[0] > 0 and power[1] / power[0] == pytest.approx(4.0, rel=1e-5)
