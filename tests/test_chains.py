"""The robotic approach: equations of motion derived from chain files (issue: kinematic chains)."""
import random

import numpy as np
import pytest
import sympy as sp
from conftest import REPO, run_cli
from helpers import simulate

from orchestrator.chains.chain import load_chain
from orchestrator.chains.derive import derive, generated_module
from orchestrator.errors import UserError

CHAINS = sorted((REPO / "blocks" / "chains").glob("*.yaml"))
S = {n: sp.Symbol(n, real=True) for n in
     "m k I c k_theta c_theta z v a theta omega alpha F_wave F_pto tau_wave".split()}


@pytest.fixture(scope="module")
def derived():
    return {p.stem: derive(load_chain(p)) for p in CHAINS}


def _residuals(der):
    return [sp.expand(lhs - rhs) for lhs, rhs in der.equations()]


def test_1dof_equals_eq10(derived):
    (res,) = _residuals(derived["buoy1dof"])
    m, k, c, z, v, a, F, Fp = (S[n] for n in "m k c z v a F_wave F_pto".split())
    assert sp.simplify(res - (m * a + c * v + k * z - (F - Fp))) == 0
    der = derived["buoy1dof"]
    assert der.D == sp.Matrix([[m]]) and der.C == sp.zeros(1, 1) and sp.simplify(der.V - k * z ** 2 / 2) == 0


def test_2dof_equals_eqs14_15(derived):
    der = derived["buoy2dof"]
    m, k, inertia, z, v, a, th, om, al = (S[n] for n in "m k I z v a theta omega alpha".split())
    F, Fp, tau, c, kt, ct = (S[n] for n in "F_wave F_pto tau_wave c k_theta c_theta".split())
    assert sp.simplify(der.D - sp.Matrix([[inertia + m * z ** 2, 0], [0, m]])) == sp.zeros(2, 2)
    assert sp.simplify(der.C - sp.Matrix([[m * z * v, m * z * om], [-m * z * om, 0]])) == sp.zeros(2, 2)
    torque, force = _residuals(der)
    # eq. (15) (with the optional pitch stiffness and damping, zero in the paper)
    assert sp.simplify(torque - ((inertia + m * z ** 2) * al + 2 * m * z * v * om + kt * th + ct * om - tau)) == 0
    # eq. (14)
    assert sp.simplify(force - (m * a - m * z * om ** 2 + k * z + c * v - (F - Fp))) == 0
    # the Jacobian of the mass centre, as in MODEL.md
    Jv, Jw = der.jacobians["buoy"]
    assert sp.simplify(Jv - sp.Matrix([[z * sp.cos(th), sp.sin(th)], [z * sp.sin(th), -sp.cos(th)], [0, 0]])) == sp.zeros(3, 2)
    assert Jw == sp.Matrix([[0, 0], [0, 0], [1, 0]])


def test_2dof_equals_newton_balances(derived):
    """The paper's claim: Euler-Lagrange from the chain = Newton's force and torque balances (1)-(3).

    Newton side, derived independently: a point mass m at r (sin th, -cos th) on a spring rod of
    stiffness k, a pitch inertia I about the pivot. Radial: m a.e_r = F_r - k r. Torque: dL/dt = tau
    with the angular momentum L = I th' + m (p x p')_z.
    """
    t = sp.Symbol("t", real=True)
    r, th = sp.Function("r", real=True)(t), sp.Function("th", real=True)(t)
    m, k, inertia, F, tau = (S[n] for n in "m k I F_wave tau_wave".split())
    p = sp.Matrix([r * sp.sin(th), -r * sp.cos(th)])
    acc = p.diff(t, 2)
    e_r = sp.Matrix([sp.sin(th), -sp.cos(th)])
    radial = sp.simplify(m * (acc.T * e_r)[0] - (F - k * r))
    vel = p.diff(t)
    L = inertia * th.diff(t) + m * (p[0] * vel[1] - p[1] * vel[0])
    torque = sp.simplify(L.diff(t) - tau)
    to_symbols = {r.diff(t, 2): S["a"], th.diff(t, 2): S["alpha"], r.diff(t): S["v"], th.diff(t): S["omega"],
                  r: S["z"], th: S["theta"]}
    newton = [sp.expand(torque.subs(to_symbols)), sp.expand(radial.subs(to_symbols))]
    paper = {S[n]: 0 for n in ("c", "k_theta", "c_theta", "F_pto")}
    lagrange = [res.subs(paper) for res in _residuals(derived["buoy2dof"])]
    assert [sp.simplify(a - b) for a, b in zip(lagrange, newton)] == [0, 0]


@pytest.mark.parametrize("chain", [p.stem for p in CHAINS])
def test_D_positive_definite_and_skew_property(derived, chain):
    der = derived[chain]
    spec = der.spec
    values = {sp.Symbol(n, real=True): p.start for n, p in spec.parameters.items()}
    n = len(der.q)
    Ddot = sp.zeros(n, n)
    for qi, qdi in zip(der.q, der.qd):
        Ddot += der.D.diff(qi) * qdi
    N = (Ddot - 2 * der.C).subs(values)
    D = der.D.subs(values)
    f_D = sp.lambdify(der.q, D, "numpy")
    f_N = sp.lambdify(der.q + der.qd, N, "numpy")
    rng = random.Random(7)
    for _ in range(50):
        q = [rng.uniform(-3, 3) for _ in range(n)]
        qd = [rng.uniform(-3, 3) for _ in range(n)]
        Dn = np.array(f_D(*q), dtype=float)
        Nn = np.array(f_N(*q, *qd), dtype=float)
        assert np.allclose(Dn, Dn.T, atol=0)
        assert np.linalg.eigvalsh(Dn).min() > 0
        assert np.max(np.abs(Nn + Nn.T)) < 1e-9 * max(1.0, np.max(np.abs(Nn)))


FREE_MOTION = {
    "Buoy1DoF": {"z0": 0.3, "v0": 0.8},
    "Buoy2DoF": {"z0": 0.3, "v0": 0.8, "theta0": 0.2, "omega0": 0.6},
    "Buoy3DoF": {"z0": 0.3, "v0": 0.8, "theta0": 0.2, "omega0": 0.6, "phi0": -0.1, "omega_phi0": 0.3},
}


@pytest.mark.parametrize("name", sorted(FREE_MOTION))
def test_free_motion_conserves_energy(fmus, name, measured):
    """No input, no damping, non-zero initial rates: relative drift of E_mech <= 1e-8 over 100 s."""
    r = simulate(fmus / ("%s.fmu" % name), 100.0, 0.01, FREE_MOTION[name], outputs=["E_mech", "z", "stop_hits"])
    assert r["stop_hits"][-1] == 0 and np.max(np.abs(r["z"])) > 0.1
    drift = np.max(np.abs(r["E_mech"] / r["E_mech"][0] - 1))
    measured("free-motion-drift[%s]" % name, drift, "", 1e-8)
    assert drift <= 1e-8


def test_3dof_reproduces_2dof_when_roll_is_at_rest(fmus, measured):
    inputs = {"F_wave": 2500.0, "tau_wave": 300.0, "F_pto": 0.0}
    two = simulate(fmus / "Buoy2DoF.fmu", 20.0, 0.01, {"z0": 0.2}, inputs)
    three = simulate(fmus / "Buoy3DoF.fmu", 20.0, 0.01, {"z0": 0.2}, dict(inputs, tau_roll=0.0))
    assert np.max(np.abs(three["phi"])) == 0.0
    differences = {var: np.max(np.abs(two[var] - three[var])) / max(1.0, np.max(np.abs(two[var])))
                   for var in ("z", "v", "theta", "omega", "E_mech")}
    measured("3dof-vs-2dof", max(differences.values()), "", 1e-9)
    for var, difference in differences.items():
        assert difference <= 1e-9, var


def test_generated_code_is_plain_python(tmp_path):
    spec, path, _ = generated_module(CHAINS[1], tmp_path)
    source = path.read_text()
    assert "sympy" not in source and "import math" in source
    from orchestrator.chains.derive import load_generated
    mod = load_generated(path)
    p = tuple(spec.parameters[n].start for n in mod.PARAMETERS)
    D, h = mod.dynamics_terms((0.3, 1.2), (0.5, -0.7), p)
    m, k, inertia = 250.0, 10000.0, 395.8333333333333
    assert np.array(D) == pytest.approx(np.array([[inertia + m * 1.2 ** 2, 0], [0, m]]), rel=1e-15)
    assert h == pytest.approx((2 * m * 1.2 * -0.7 * 0.5, 1.2 * (k - m * 0.25)), rel=1e-15)


def test_derivation_is_cached(tmp_path):
    chain = tmp_path / "c.yaml"
    chain.write_text((REPO / "blocks" / "chains" / "buoy2dof.yaml").read_text())
    first = generated_module(chain, tmp_path / "cache")
    second = generated_module(chain, tmp_path / "cache")
    assert first[2] is True and second[2] is False and first[1] == second[1]
    chain.write_text(chain.read_text().replace("start: 250.0", "start: 300.0"))
    third = generated_module(chain, tmp_path / "cache")
    assert third[2] is True and third[1] != first[1]


def test_derive_cli_text_and_latex():
    code, out, err = run_cli("derive", REPO / "blocks" / "chains" / "buoy2dof.yaml")
    assert code == 0, err
    for part in ("A_1", "H_2", "Jv(buoy)", "== inertia matrix D(q)", "Christoffel", "dV/dq", "Euler-Lagrange"):
        assert part in out
    assert "z:  a*m + k*z - m*omega**2*z" in out
    code, out, err = run_cli("derive", REPO / "blocks" / "chains" / "buoy2dof.yaml", "--latex")
    assert code == 0 and r"\left[\begin{matrix}" in out and r"\dot{\theta}" in out


GOOD_CHAIN = (REPO / "blocks" / "chains" / "buoy1dof.yaml").read_text()
BAD_CHAINS = [
    ("unknown joint type", GOOD_CHAIN.replace("type: prismatic", "type: prismatc"), "unknown joint type 'prismatc' (did you mean 'prismatic'?)"),
    ("missing dh entry", GOOD_CHAIN.replace("dh: {theta: 0, d: q, a: 0, alpha: 0}", "dh: {theta: 0, d: q, a: 0}"), "missing required key 'alpha'"),
    ("negative mass", GOOD_CHAIN.replace("    mass: m\n", "    mass: -5\n"), "negative mass -5 kg"),
    ("non-symmetric inertia", GOOD_CHAIN.replace("    inertia: 0\n", "    inertia: [[1, 2, 0], [0, 1, 0], [0, 0, 1]]\n"), "not symmetric"),
    ("non-positive inertia", GOOD_CHAIN.replace("    inertia: 0\n", "    inertia: [[1, 0, 0], [0, -1, 0], [0, 0, 1]]\n"), "not positive"),
    ("body on a missing link", GOOD_CHAIN.replace("    link: z\n", "    link: y\n"), "link 'y' does not exist"),
    ("input on no joint", GOOD_CHAIN.replace("F_pto:  {joint: z,", "F_pto:  {joint: w,"), "input is mapped to no joint ('w')"),
    ("singular D", GOOD_CHAIN.replace("    mass: m\n", "    mass: 0\n"), "inertia matrix D is singular"),
    ("unknown name", GOOD_CHAIN.replace("    mass: m\n", "    mass: mass_b\n"), "unknown name 'mass_b'"),
]


@pytest.mark.parametrize("name, text, message", BAD_CHAINS, ids=[c[0] for c in BAD_CHAINS])
def test_bad_chain_file(tmp_path, name, text, message):
    chain = tmp_path / "bad.yaml"
    chain.write_text(text)
    with pytest.raises(UserError) as err:
        generated_module(chain, tmp_path / "cache")
    assert str(chain) in err.value.text() and message in err.value.text()
    code, out, err_text = run_cli("build", chain, "--out", tmp_path / "fmus")
    assert code == 2 and message in err_text and len(err_text.strip().splitlines()) == 1
    assert not list((tmp_path / "fmus").glob("*.fmu")) if (tmp_path / "fmus").exists() else True


def test_user_chain_builds_an_fmu(tmp_path):
    """A user writes a table, not code: a 2-link chain becomes an FMU named after it."""
    text = (REPO / "blocks" / "chains" / "buoy2dof.yaml").read_text().replace("name: Buoy2DoF", "name: MyBuoy")
    chain = tmp_path / "mybuoy.yaml"
    chain.write_text(text.replace("z_max:   {start: 2.0", "z_max:   {start: 1.5"))
    code, out, err = run_cli("build", chain, "--out", tmp_path / "fmus")
    assert code == 0, err
    assert (tmp_path / "fmus" / "MyBuoy.fmu").exists()
    r = simulate(tmp_path / "fmus" / "MyBuoy.fmu", 2.0, 0.01, inputs={"F_wave": 30000.0, "tau_wave": 0.0, "F_pto": 0.0})
    assert np.max(r["z"]) == 1.5


@pytest.mark.parametrize("payload, message", [
    ("__import__('os').system('touch pwned') + m", "calling __import__('os').system(...) is not allowed"),
    ("m.__class__", "'m.__class__' is not allowed"),
    ("(lambda: 1)() + m", "is not allowed"),
    ("9**9**9", "an exponent must be a number"),
    ("m**99", "the exponent 99 is larger than 16"),
    ("'abc'", "only numbers are allowed"),
    ("m" + " + m" * 150, "longer than 400 characters"),
    ("open('x')", "calling open(...) is not allowed"),
])
def test_formulas_are_read_by_a_whitelist(tmp_path, payload, message):
    """A chain formula is parsed, never run: code in it is refused in one line naming the entry, and runs nothing."""
    text = (REPO / "blocks" / "chains" / "buoy1dof.yaml").read_text().replace("    mass: m\n", '    mass: "%s"\n' % payload)
    path = tmp_path / "chain.yaml"
    path.write_text(text)
    code, out, err = run_cli("derive", path)
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1, err
    assert "bodies[0] (buoy).mass" in lines[0] and message in lines[0], lines[0]
    assert not (REPO / "pwned").exists() and not (tmp_path / "pwned").exists()
