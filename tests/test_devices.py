"""Devices (several BEM bodies on a kinematic chain): RM3 against WEC-Sim's own regression output, the time domain
against the frequency-domain response of the same BEM data (b2b on and off), free decay against a direct
convolution of K(t), the energy books, and bad device files."""

import math
import subprocess
import sys

import numpy as np
import pytest
import scipy.io
from conftest import REPO, run_cli

from orchestrator import simulate
from orchestrator.devices.model import device_data, frequency_response
from orchestrator.devices.spec import load_device
from orchestrator.hydro.radiation import impulse_response

DEVICES = REPO / "blocks" / "devices"
SYSTEMS = REPO / "systems"
REGRESSION = DEVICES / "wecsim" / "rm3_regular_regression.mat"


@pytest.fixture(scope="module")
def data(fmus):
    """DeviceData of the shipped devices (their BEM data as the build took it: cached or imported)."""
    return {
        name: device_data(load_device(DEVICES / ("%s.yaml" % name)), log=lambda m: None)[0]
        for name in ("rm3_wamit", "rm3", "oswec")
    }


def _phasor(t, x, w):
    """The complex amplitude X of x(t) = Re(X e^{i w t}) by least squares."""
    c, s = np.linalg.lstsq(np.column_stack([np.cos(w * t), np.sin(w * t)]), x, rcond=None)[0]
    return c - 1j * s


def _wecsim():
    """WEC-Sim's regression case over its last 80 s: float and spar heave, the relative motion (amplitudes, m) and
    the PTO's mean power c <(v_float - v_spar)^2> (W)."""
    out = scipy.io.loadmat(REGRESSION, squeeze_me=True, struct_as_record=False)["output"]
    t = out.bodies[0].time
    z_float = out.bodies[0].position[:, 2] - out.bodies[0].position[0, 2]  # from the centre of gravity's height
    z_spar = out.bodies[1].position[:, 2] - out.bodies[1].position[0, 2]
    last = t >= 120.0
    w = 2 * math.pi / 8.0
    rel = z_float - z_spar
    power = 1.2e6 * np.mean(np.gradient(rel, t)[last] ** 2)
    return {
        "float": abs(_phasor(t[last], z_float[last], w)),
        "spar": abs(_phasor(t[last], z_spar[last], w)),
        "relative": abs(_phasor(t[last], rel[last], w)),
        "power": power,
    }


@pytest.mark.parametrize(
    "system, tolerances",
    [
        ("rm3_wamit_regular", {"float": 0.02, "spar": 0.05, "relative": 0.03, "power": 0.03}),  # WEC-Sim's own data
        # our Capytaine solve of the revolved bodies: the 5 %, 10 %, 5 % (and 5 % on the power); measured
        # +0.5 %, -0.0 %, +1.1 %, +2.4 % (the STLs' own panels gave the spar +11.2 %)
        ("rm3_regular", {"float": 0.05, "spar": 0.10, "relative": 0.05, "power": 0.05}),
    ],
)
def test_rm3_regular_wave_against_wecsim(fmus, system, tolerances, measured):
    """WEC-Sim's RegularWaves/regular case (H 2.5 m, T 8 s, PTO 1.2e6 N.s/m, 100 s ramp, 200 s at dt 0.1 s, b2b off):
    the issue's tolerances on the float's and spar's heave, their relative motion and the PTO's mean power."""
    result = simulate(SYSTEMS / ("%s.yaml" % system))
    t = result.time
    last = t >= 120.0
    w = 2 * math.pi / 8.0
    ours = {
        "float": abs(_phasor(t[last], result["device.float_heave"][last], w)),
        "spar": abs(_phasor(t[last], result["device.spar_heave"][last], w)),
        "relative": abs(_phasor(t[last], result["device.stroke"][last], w)),
        "power": result.summary["mean_power_W"],
    }
    theirs = _wecsim()
    for key, tolerance in tolerances.items():
        unit = "kW" if key == "power" else "m"
        scale = 1e-3 if key == "power" else 1.0
        measured("wecsim-%s-%s" % (system, key), scale * ours[key], unit, digits=4)
        measured("wecsim-%s-%s-deviation" % (system, key), 100 * (ours[key] / theirs[key] - 1), "%", 100 * tolerance)
        measured("wecsim-reference-" + key, scale * theirs[key], unit, digits=4)
        assert ours[key] == pytest.approx(theirs[key], rel=tolerance), (key, ours, theirs)


def _regular(device, dofs, b2b, T, c, H=1.0, ramp=60.0, periods=6, step=0.1):
    """The device in a regular wave with a PTO damping c on its PTO joint (the device's own joint damping, so that
    no co-simulation coupling error enters), run to steady state; (time, result, joint names)."""
    spec = load_device(DEVICES / ("%s.yaml" % device))
    prefix = "".join(part.title() for part in device.split("_"))
    pto = spec.joints[-1].name
    stop = ramp + 120.0 + periods * T
    system = {
        "name": "fd_check",
        "components": {
            "wave": {
                "fmu": str(REPO / "fmus" / ("%sRegularWave.fmu" % prefix)),
                "start": {"H": H, "T": T, "t_ramp": ramp},
            },
            "device": {"fmu": str(REPO / "fmus" / ("%sDevice.fmu" % prefix)), "start": {"b2b": b2b, pto + "_c": c}},
        },
        "connections": [
            {"from": "wave.F_exc_" + name, "to": "device.F_exc_" + name}
            for name in ("%s_%s" % (d.split("__")[0], d.split("__")[1].lower()) for d in dofs)
        ],
        "experiment": {"stop_time": stop, "step_size": step},
        "record": {"interval": step, "signals": ["device." + j.name for j in spec.joints] + ["device.E_damping"]},
    }
    return simulate(system), [j.name for j in spec.joints], periods


@pytest.mark.parametrize("T, c, b2b", [
    # WEC-Sim's wave period with its damper in `make test`, the other 14 cases in `make validate`
    pytest.param(T, c, b2b, id="%g-%g-%s" % (T, c, "b2b" if b2b else "no-b2b"),
                 marks=() if (T, c) == (8.0, 6e5) else pytest.mark.validate)
    for T in (6.0, 8.0, 10.0, 12.0) for c in (6e5, 2.4e6) for b2b in (True, False)])
def test_rm3_time_domain_against_the_frequency_domain(data, b2b, c, T, measured):
    """RM3 (WEC-Sim's WAMIT data) with a PTO damping c: the joints' steady amplitudes within 1 % of the
    frequency-domain 2-body response of the same BEM data (Z q = J^T X), the PTO's mean power within 1 %."""
    result, joints, periods = _regular("rm3_wamit", data["rm3_wamit"].dofs, b2b, T, c)
    w = 2 * math.pi / T
    q = frequency_response(data["rm3_wamit"], w, b2b, damping={"stroke": c}) * 0.5
    t = result.time
    last = t >= t[-1] - periods * T
    case = "[T=%g,c=%g,b2b=%s]" % (T, c, b2b)
    for k, name in enumerate(joints):
        simulated = _phasor(t[last], result["device." + name][last], w)
        measured("rm3-fd-amplitude-%s%s" % (name, case), 100 * abs(abs(simulated) / abs(q[k]) - 1), "%", 1.0)
        assert abs(simulated) == pytest.approx(abs(q[k]), rel=1e-2), name
    power = np.polyfit(t[last], result["device.E_damping"][last], 1)[0]
    expected = c * w * w * abs(q[1]) ** 2 / 2
    measured("rm3-fd-power" + case, 100 * abs(power / expected - 1), "%", 1.0)
    assert power == pytest.approx(expected, rel=1e-2)


@pytest.mark.parametrize("T", [5.0, 8.0, 11.0, 14.0])
def test_oswec_time_domain_against_the_frequency_domain(data, T, measured):
    """OSWEC's flap pitch with a rotary PTO of 1e6 N.m.s/rad within 1 % of the frequency-domain response."""
    c = 1e6
    result, joints, periods = _regular("oswec", data["oswec"].dofs, True, T, c)
    w = 2 * math.pi / T
    q = frequency_response(data["oswec"], w, True, damping={"hinge": c}) * 0.5
    t = result.time
    last = t >= t[-1] - periods * T
    simulated = abs(_phasor(t[last], result["device.hinge"][last], w))
    measured("oswec-fd-pitch[T=%g]" % T, 100 * abs(simulated / abs(q[0]) - 1), "%", 1.0)
    assert simulated == pytest.approx(abs(q[0]), rel=1e-2)


def _free_decay(d, b2b, q0, t_end, dt=0.01):
    """(D + J^T A_inf J) q'' + J^T int_0^t K(t - s) J q'(s) ds + J^T C J q = 0 from q0 at rest, the convolution done
    directly with K(t) = 2/pi int B(w) cos(w t) dw of every BEM entry (no state space); Heun's method."""
    n = int(round(t_end / dt))
    t = np.arange(n + 1) * dt
    mask = d.interaction(b2b)
    m = len(d.dofs)
    K = np.zeros((n + 1, m, m))
    for i in range(m):
        for j in range(m):
            if mask[i, j]:
                K[:, i, j] = impulse_response(d.omegas, d.damping[:, j, i], t)
    J = d.J
    mass = d.rigid_mass + J.T @ (d.added_mass_inf.T * mask) @ J
    stiffness = J.T @ d.stiffness @ J
    q, v = np.zeros((n + 1, len(q0))), np.zeros((n + 1, len(q0)))
    q[0] = q0
    body_v = np.zeros((n + 1, m))

    def accel(i):
        if i == 0:
            memory = np.zeros(m)
        else:
            k = K[i::-1]
            memory = dt * (np.einsum("kij,kj->i", k, body_v[: i + 1]) - 0.5 * (k[0] @ body_v[0] + k[-1] @ body_v[i]))
        return np.linalg.solve(mass, -J.T @ memory - stiffness @ q[i])

    a = accel(0)
    for i in range(n):
        v[i + 1], q[i + 1] = v[i] + dt * a, q[i] + dt * v[i]
        body_v[i + 1] = J @ v[i + 1]
        a_new = accel(i + 1)
        v[i + 1] = v[i] + 0.5 * dt * (a + a_new)
        q[i + 1] = q[i] + 0.5 * dt * (v[i] + v[i + 1])
        body_v[i + 1] = J @ v[i + 1]
        a = accel(i + 1)
    return t, q


@pytest.mark.parametrize("device, b2b, q0, t_end, tolerance", [
    ("rm3_wamit", True, (0.0, 0.5), 40.0, 0.01),
    ("rm3_wamit", False, (0.0, 0.5), 40.0, 0.01),
    # OSWEC's data ends (6 rad/s) with the flap's damping at a few % of its peak: the direct convolution's cut there
    # rings in K(t), the fit rolls off; a release excites every frequency
    ("oswec", True, (0.1,), 30.0, 0.04),
])
def test_free_decay_against_a_direct_convolution(data, device, b2b, q0, t_end, tolerance, measured):
    """Released from q0 in still water: the device (radiation as one state space) follows the Cummins equation
    solved with the convolution of every K_ij(t) itself, within `tolerance` of the largest q0."""
    spec = load_device(DEVICES / ("%s.yaml" % device))
    prefix = "".join(part.title() for part in device.split("_"))
    start = {"b2b": b2b, **{j.name + "_0": x for j, x in zip(spec.joints, q0)}}
    result = simulate(
        {
            "name": "decay",
            "components": {"device": {"fmu": str(REPO / "fmus" / ("%sDevice.fmu" % prefix)), "start": start}},
            "connections": [],
            "experiment": {"stop_time": t_end, "step_size": 0.01},
            "record": {"interval": 0.01, "signals": ["device." + j.name for j in spec.joints]},
        }
    )
    t, q = _free_decay(data[device], b2b, np.array(q0, dtype=float), t_end)
    errors = [np.max(np.abs(result["device." + joint.name] - np.interp(result.time, t, q[:, k])))
              for k, joint in enumerate(spec.joints)]
    measured("device-free-decay-%s-%s" % (device, "b2b" if b2b else "no-b2b"), 100 * max(errors) / max(map(abs, q0)),
             "%", 100 * tolerance)
    for joint, error in zip(spec.joints, errors):
        assert error < tolerance * max(map(abs, q0)), (joint.name, error)


def test_device_energy_books_with_its_pto(fmus, measured):
    """RM3 on WEC-Sim's case: the wave's work on the device = its stored energy's change + radiated + what it gave
    the PTO, within 1e-4 of the wave's work (the device's declared books, checked by the master); the PTO's own
    energy count matches the work the device did on it within 1 % (held inputs over a 0.1 s step)."""
    result = simulate(SYSTEMS / "rm3_wamit_regular.yaml")
    books = result.summary["energy_books"]["components"]["device"]
    measured("rm3-energy-books", abs(books["residual_J"]) / abs(books["work_J"]), "", 1e-4)
    assert abs(books["residual_J"]) < 1e-4 * abs(books["work_J"]), books
    final = result.to_pandas().iloc[-1]
    assert final["pto.E"] == pytest.approx(result.summary["energy_totals_J"]["pto.E"])
    work_on_pto = -result.summary["energy_totals_J"]["device.W_F_pto_stroke"]
    measured("rm3-pto-count", 100 * (final["pto.E"] / work_on_pto - 1), "%", 1.0)
    assert final["pto.E"] == pytest.approx(work_on_pto, rel=1e-2)


# -- bad device files ------------------------------------------------------------------------------------------

RM3 = (DEVICES / "rm3_wamit.yaml").read_text().replace("wecsim/", str(DEVICES / "wecsim") + "/")

BAD_DEVICES = [
    (
        "joint naming no body",
        RM3.replace("child: float", "child: flaot"),
        "no body named 'flaot' (did you mean 'float'?)",
    ),
    ("loop", RM3.replace("parent: world, child: spar", "parent: float, child: spar"), "the joints form a loop"),
    (
        "body without a joint",
        RM3.replace("  - {name: stroke, type: prismatic, parent: spar, child: float, axis: [0, 0, 1]}", ""),
        "body float has no joint and is not fixed",
    ),
    (
        "BEM data without the body",
        RM3.replace("bem_name: body2", "bem_name: body3"),
        "has no DOF body3__Surge: its bodies are body1, body2",
    ),
    (
        "revolute axis missing a held body's hinge",
        (DEVICES / "oswec.yaml")
        .read_text()
        .replace("wecsim/", str(DEVICES / "wecsim") + "/")
        .replace("    reference_point: [0.0, 0.0, -8.9]    # the hinge\n", ""),
        "put its reference_point on the joint's axis",
    ),
]


@pytest.mark.parametrize("name, text, message", BAD_DEVICES, ids=[b[0] for b in BAD_DEVICES])
def test_bad_device_file(tmp_path, name, text, message):
    """One line naming the file, its line and the fix; exit code 2; nothing written."""
    path = tmp_path / "device.yaml"
    path.write_text(text)
    code, out, err = run_cli("hydro", path, "--out", tmp_path / "x.nc")
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith("  ")]
    assert code == 2 and len(lines) == 1, err
    assert lines[0].startswith("error: %s:" % path) and message in lines[0], lines[0]


def test_device_mesh_that_is_not_closed(tmp_path):
    """A body mesh with a hole is refused, naming the device file's line and the mesh."""
    stl = (DEVICES / "wecsim" / "oswec_base.stl").read_text()
    facets = stl.split("facet normal")
    (tmp_path / "open.stl").write_text("facet normal".join(facets[:-1]) + "endsolid\n")
    path = tmp_path / "device.yaml"
    path.write_text(RM3.replace(str(DEVICES / "wecsim" / "rm3_float.stl"), str(tmp_path / "open.stl")))
    code, out, err = run_cli("hydro", path)
    assert code == 2 and "is not a closed hull" in err and str(path) in err, err


def test_wamit_file_cut_short(tmp_path):
    """A WAMIT output cut in the middle of a frequency block: one line naming the WAMIT file's line."""
    lines = (DEVICES / "wecsim" / "rm3.out").read_text().splitlines()
    (tmp_path / "rm3.out").write_text("\n".join(lines[: len(lines) // 2]) + "\n")
    path = tmp_path / "device.yaml"
    path.write_text(RM3.replace(str(DEVICES / "wecsim" / "rm3.out"), str(tmp_path / "rm3.out")))
    code, out, err = run_cli("hydro", path)
    assert code == 2 and "error: %s:" % (tmp_path / "rm3.out") in err, err


def test_wamit_rm3_satisfies_haskind():
    """Haskind's relation, B = w^3 |X|^2 / (2 rho g^3) for heave of an axisymmetric device in deep water, an
    independent law between two separately scaled WAMIT outputs (damping / (rho w), excitation / (rho g)): within
    2 % for float and spar wherever they radiate (5 % of their peak damping)."""
    from orchestrator.devices.bem import axisymmetric, device_dataset, haskind_ratio
    spec = load_device(DEVICES / "rm3_wamit.yaml")
    assert axisymmetric(spec) and not axisymmetric(load_device(DEVICES / "oswec.yaml"))
    ds, _ = device_dataset(spec)
    for dof in ("float__Heave", "spar__Heave"):
        B = ds.radiation_damping.sel(radiating_dof=dof, influenced_dof=dof).values
        ratio = haskind_ratio(ds, dof, spec.rho, spec.g, spec.water_depth)
        radiating = B >= 0.05 * B.max()
        assert np.max(np.abs(ratio[radiating] - 1)) < 0.02, dof


def test_a_spoiled_frequency_is_dropped():
    """One frequency's float damping spoiled by half again (as an irregular frequency spoils it): Haskind finds it
    among neighbours that pass, it is dropped and said; negative damping at another is dropped too."""
    from orchestrator.devices.bem import check_dataset, device_dataset, haskind_ratio
    spec = load_device(DEVICES / "rm3_wamit.yaml")
    ds, _ = device_dataset(spec)
    dofs = ["float__Heave", "spar__Heave"]
    k, m = 40, 60   # 0.82 and 1.22 rad/s
    B = ds.radiation_damping.values.copy()
    f = list(ds.radiating_dof.values).index("float__Heave")
    B[k, f, f] *= 1.5
    B[m, f, f] *= -1.0
    ds["radiation_damping"] = (ds.radiation_damping.dims, B)
    check = check_dataset(ds, dofs, haskind={d: haskind_ratio(ds, d, spec.rho, spec.g, spec.water_depth)
                                             for d in dofs})
    assert not check.kept[k] and not check.kept[m] and check.kept.sum() == len(ds.omega) - 2 - 5
    text = " ".join(check.notes)
    assert "fails Haskind at 1 frequencies (%.3g rad/s)" % ds.omega.values[k] in text and "not positive semi" in text


def test_passivity_of_a_state_space():
    """A damper-like K(s) = c / (s + a) is passive (Re K >= 0); its negative is not."""
    from orchestrator.hydro.radiation import passivity_margin
    A, B = np.array([[-2.0]]), np.array([[1.0]])
    assert passivity_margin(A, B, np.array([[3.0]]), 10.0) >= 0.0
    assert passivity_margin(A, B, np.array([[-3.0]]), 10.0) < -0.5


def _scipy_margin(radiation, omegas):
    """The passivity margin of a state space from scipy.signal.freqresp of each input-output pair (an independent
    evaluation of K(i omega))."""
    from scipy.signal import StateSpace, freqresp
    A, B, C = radiation["A"], radiation["B"], radiation["C"]
    m = B.shape[1]
    K = np.zeros((len(omegas), m, m), complex)
    for i in range(m):
        for j in range(m):
            K[:, i, j] = freqresp(StateSpace(A, B[:, j : j + 1], C[i : i + 1], np.zeros((1, 1))), omegas)[1]
    eig = np.linalg.eigvalsh(0.5 * (K + np.conj(np.swapaxes(K, 1, 2))))
    return eig.min() / np.abs(eig).max()


@pytest.mark.parametrize("device", ["rm3", "rm3_wamit", "oswec"])
def test_a_device_radiation_is_passive_and_fits(device):
    """Each shipped device's radiation (its fit and the low-pass lift of what the fit leaves below zero, at most 1 %
    of each DOF's largest damping; measured 0.31-0.65 %): passive over the band its fits cover by scipy's freqresp
    of C (s - A)^-1 B (4 000 frequencies, an independent evaluation), the fit alone within 1 %, its entries within
    3 % of the BEM data."""
    data, _ = device_data(load_device(DEVICES / ("%s.yaml" % device)), log=lambda m: None)
    for b2b in (True, False):
        radiation = data.radiation[b2b]
        top = max(v[3] for v in radiation["fits"].values())
        assert _scipy_margin(radiation, np.linspace(1e-3, top, 4000)) >= -1e-9
        assert radiation["passivity_of_the_fit"] > -1e-2 and 0 <= radiation["lift"] < 1e-2
        for _order, e_b, e_a, _ in radiation["fits"].values():
            assert max(e_b, e_a) < 0.03


def test_a_fit_that_is_not_passive_is_made_again(fmus, caplog):
    """The paper cylinder's Capytaine solve: its first fit goes negative at zero frequency (-1.02 % of the largest
    eigenvalue, below its first BEM frequency). Fitted again on the data extended to zero frequency (-0.27 %), then
    lifted, its state space is passive from 0 to the top of the band (scipy's freqresp) and still fits within 2 %;
    both said."""
    import logging

    from orchestrator.hydro.body import load_body
    from orchestrator.hydro.model import body_data

    with caplog.at_level(logging.WARNING, logger="orchestrator.hydro.model"):
        data = body_data(load_body(REPO / "blocks" / "bodies" / "paper_cylinder.yaml"),
                         REPO / "build" / "hydro" / "paper_cylinder.nc")
    said = [r.getMessage() for r in caplog.records]
    assert any("fitted again with the data extended to zero frequency" in m and "kept" in m for m in said), said
    assert any("made passive" in m for m in said), said
    radiation = {k: np.array(v) for k, v in data.radiation.items()}
    assert _scipy_margin(radiation, np.linspace(1e-3, data.omegas[-1], 2000)) >= -1e-9
    for _, e_b, e_a in data.fits.values():
        assert max(e_b, e_a) < 0.02


def test_the_lift_that_makes_a_fit_passive():
    """Heave K1(s) = 3/(s+2) - 0.1/(s+0.05): Re K1 = 6/(w^2+4) - 0.005/(w^2+0.0025), -0.5 at zero frequency,
    negative below 0.029 rad/s; pitch K2 = 3e6/(s+2), passive, its largest Re K 1.5e6. The lift (corner 0.1 rad/s)
    adds delta a^2/(w^2+a^2) times the DOF's largest damping: delta = 1.05 x 0.5 / 1.414 (the heave's dip scaled by
    its largest damping); the pitch, which no state couples to the heave and is passive, is left as it is; the lifted
    K is passive by scipy's freqresp, and at 1 rad/s the heave's damping moves by under 1 % of its value."""
    from scipy.signal import StateSpace, freqresp

    from orchestrator.hydro.radiation import passivating_lift, passivity_margin

    A = np.diag([-2.0, -0.05, -2.0])
    B = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    C = np.array([[3.0, -0.1, 0.0], [0.0, 0.0, 3e6]])
    assert passivity_margin(A, B, C, 4.0) < 0
    (A_l, B_l, C_l), delta, a, lifted_dofs = passivating_lift(A, B, C, 4.0, 0.1)
    omegas = np.linspace(1e-4, 4.0, 4000)
    peak = freqresp(StateSpace(A, B[:, :1], C[:1], [[0.0]]), omegas)[1].real.max()   # 1.414 near 0.3 rad/s
    assert a == 0.1 and delta == pytest.approx(1.05 * 0.5 / peak, rel=1e-2)
    assert lifted_dofs == [0] and np.allclose(B_l, [[1.0, 0.0]])
    assert np.allclose(C_l, [[delta * peak * a], [0.0]], rtol=1e-2)
    A2 = np.block([[A, np.zeros((3, 1))], [np.zeros((1, 3)), A_l]])
    B2, C2 = np.vstack([B, B_l]), np.hstack([C, C_l])
    lifted = freqresp(StateSpace(A2, B2[:, :1], C2[:1], [[0.0]]), omegas)[1].real
    assert lifted.min() >= 0.0 and passivity_margin(A2, B2, C2, 4.0) >= 0.0
    before = freqresp(StateSpace(A, B[:, :1], C[:1], [[0.0]]), [1.0])[1].real[0]
    after = freqresp(StateSpace(A2, B2[:, :1], C2[:1], [[0.0]]), [1.0])[1].real[0]
    assert abs(after - before) < 0.01 * before


def test_quadratic_drag_against_scipy(tmp_path):
    """RM3 (WAMIT data) with WEC-Sim's quadratic drag on the float's heave (Cd 1, the float's 314 m2 disc), released
    from a 0.5 m stroke: the device FMU against scipy's solve_ivp of the same equations (its mass, stiffness,
    fitted radiation and drag) within 0.5 % of the release; the drag takes energy (the decay is faster than without)
    and the books with it hold within 1e-4; `quad_drag: false` gives the run without drag."""
    from scipy.integrate import solve_ivp

    from orchestrator.devices.model import _q_space, drag_terms
    text = RM3.replace("name: rm3_wamit", "name: rm3_drag").replace(
        "    bem_name: body1      # WAMIT numbers its bodies", "    bem_name: body1\n    drag: {heave: {Cd: 1.0, area: 314.16}}")
    path = tmp_path / "rm3_drag.yaml"
    path.write_text(text)
    # built in a fresh process (pythonfmu's builder imports each script by its name: a process that ran FMUs may
    # hold other modules under those names), its staging in tmp_path (the working directory's build/)
    built = subprocess.run([sys.executable, "-m", "orchestrator.cli", "build", str(path), "--out", str(tmp_path / "fmus")],
                           capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert built.returncode == 0, built.stderr[-2000:]
    fmu = tmp_path / "fmus" / "Rm3DragDevice.fmu"

    def decay(drag):
        return simulate({"name": "decay", "components": {"device": {"fmu": str(fmu), "start": {
            "stroke_0": 0.5, "quad_drag": drag}}}, "connections": [],
            "experiment": {"stop_time": 30.0, "step_size": 0.01},
            "record": {"interval": 0.01, "signals": ["device.stroke", "device.spar_z"]}})
    with_drag, without = decay(True), decay(False)
    d = device_data(load_device(path), log=lambda m: None)[0]
    mass, r = _q_space(d, True)
    A, B, C = (np.array(r[k]) for k in ("A", "B", "C"))
    K = d.J.T @ d.stiffness @ d.J
    terms = drag_terms(d)
    n, m = len(d.spec.joints), A.shape[0]

    def rhs(t, y):
        q, v, x = y[:n], y[n:2 * n], y[2 * n:]
        drag = sum((np.array(row) * k * abs(np.dot(row, v)) * np.dot(row, v) for row, k in terms), np.zeros(n))
        return np.concatenate([v, np.linalg.solve(mass, -K @ q - C @ x - drag), A @ x + B @ v])

    y0 = np.zeros(2 * n + m)
    y0[1] = 0.5
    ref = solve_ivp(rhs, (0.0, 30.0), y0, t_eval=with_drag.time, rtol=1e-10, atol=1e-12, method="DOP853")
    assert np.max(np.abs(with_drag["device.stroke"] - ref.y[1])) < 0.005 * 0.5
    assert np.max(np.abs(with_drag["device.stroke"][with_drag.time > 10])) < np.max(np.abs(without["device.stroke"][without.time > 10]))
    books = with_drag.summary["energy_books"]["components"]["device"]
    assert abs(books["residual_J"]) < 1e-4 * abs(books["stored_change_J"])
