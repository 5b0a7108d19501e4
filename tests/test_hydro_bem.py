"""The BEM data of the shipped bodies (Capytaine): Haskind, hydrostatics, mesh convergence; the radiation fit."""
import math

import numpy as np
import pytest
from conftest import REPO

from orchestrator.hydro.bem import floating_body, read_dataset, solve
from orchestrator.hydro.body import load_body
from orchestrator.hydro.radiation import StateSpace, fit_state_space

BODIES = REPO / "blocks" / "bodies"
BUILD = REPO / "build" / "hydro"


@pytest.fixture(scope="module")
def datasets(fmus):
    """The datasets `orchestrator build` solved (the fmus fixture builds the bodies)."""
    return {name: read_dataset(BUILD / ("%s.nc" % name)) for name in ("paper_cylinder", "sphere_r5")}


def _heave(ds):
    finite = np.isfinite(ds.omega.values)
    sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
    w = ds.omega.values[finite]
    X = ds.excitation_force.sel(wave_direction=0.0, influenced_dof="Heave").values[finite]
    return (w, ds.added_mass.sel(**sel).values[finite], ds.radiation_damping.sel(**sel).values[finite], X,
            float(ds.added_mass.sel(**sel).values[~finite][0]))


def haskind_deviation(ds, wave_max):
    """Largest relative deviation over the waves' band of the heave damping from the excitation (Haskind, deep
    water, axisymmetric body): B = omega^3 |X|^2 / (2 rho g^3)."""
    w, _, B, X, _ = _heave(ds)
    band = w <= wave_max * (1 + 1e-12)
    rho, g = float(ds.rho), float(ds.g)
    return float(np.max(np.abs(w[band] ** 3 * np.abs(X[band]) ** 2 / (2 * rho * g ** 3) / B[band] - 1)))


@pytest.mark.parametrize("name, tolerance", [("sphere_r5", 0.05), ("paper_cylinder", 0.08)])
def test_haskind_relation(datasets, name, tolerance, measured):
    """Over the band the waves may use (the BEM grid runs further, for the radiation memory)."""
    spec = load_body(BODIES / ("%s.yaml" % name))
    deviation = haskind_deviation(datasets[name], spec.wave_max)
    measured("haskind-" + name, 100 * deviation, "%", 100 * tolerance)
    assert deviation < tolerance


def _wave_band(spec, every=1):
    """The spec solving only the waves' band of its grid (every n-th frequency): for the mesh studies."""
    spec.omegas = [w for w in spec.omegas if w <= spec.wave_max * (1 + 1e-12)][::every]
    return spec


@pytest.mark.validate  # (make validate: minutes of runs)
def test_thin_cylinder_converges_as_the_panels_double(datasets):
    """The thin disk converges slowly: the Haskind deviation falls as the panels double (672, 1360, then the
    shipped 2688)."""
    spec = _wave_band(load_body(BODIES / "paper_cylinder.yaml"))
    deviations = []
    for resolution in [(12, 48, 4), (17, 68, 6)]:
        spec.resolution = resolution
        ds, _ = solve(spec, log=lambda m: None)
        deviations.append(haskind_deviation(ds, spec.wave_max))
    deviations.append(haskind_deviation(datasets["paper_cylinder"], spec.wave_max))
    assert deviations[0] > deviations[1] > deviations[2], deviations


@pytest.mark.parametrize("name", ["paper_cylinder", "sphere_r5"])
def test_heave_hydrostatic_stiffness_is_rho_g_waterplane(datasets, name, measured):
    spec = load_body(BODIES / ("%s.yaml" % name))
    C33 = float(datasets[name].hydrostatic_stiffness.sel(influenced_dof="Heave", radiating_dof="Heave"))
    radius = spec.geometry["radius"]   # both float with the widest section at the waterline
    exact = spec.rho * spec.g * math.pi * radius ** 2
    measured("hydrostatic-stiffness[%s]" % name, 100 * abs(C33 / exact - 1), "%", 0.5)
    assert C33 == pytest.approx(exact, rel=5e-3)


@pytest.mark.validate  # (make validate: minutes of runs)
@pytest.mark.parametrize("name, doubled", [("paper_cylinder", (34, 136, 11)), ("sphere_r5", (68, 136))])
def test_doubling_the_panels_changes_little(datasets, name, doubled, measured):
    """A and B change by less than 3 % (relative L2 over the band) when the panels double."""
    spec = load_body(BODIES / ("%s.yaml" % name))
    panels = floating_body(spec).mesh.nb_faces
    spec.resolution = doubled
    assert 1.8 < floating_body(spec).mesh.nb_faces / panels < 2.3
    fine, _ = solve(_wave_band(spec, every=3), log=lambda m: None)
    w1, A1, B1, _, _ = _heave(datasets[name])
    w2, A2, B2, _, _ = _heave(fine)
    A1, B1 = np.interp(w2, w1, A1), np.interp(w2, w1, B1)
    changes = np.linalg.norm(A2 - A1) / np.linalg.norm(A1), np.linalg.norm(B2 - B1) / np.linalg.norm(B1)
    measured("panels-doubled[%s]" % name, 100 * max(changes), "%", 3.0)
    assert max(changes) < 0.03


@pytest.mark.parametrize("name", ["paper_cylinder", "sphere_r5"])
def test_radiation_fit_within_two_percent(datasets, name, measured):
    w, A, B, _, A_inf = _heave(datasets[name])
    ss = fit_state_space(w, A, B, A_inf)
    measured("fit-damping-" + name, 100 * ss.error_damping, "%", 2.0)
    measured("fit-added-mass-" + name, 100 * ss.error_added_mass, "%", 2.0)
    assert ss.error_damping <= 0.02 and ss.error_added_mass <= 0.02
    assert np.all(np.linalg.eigvals(ss.A).real < 0)      # a stable realization
    fit = ss.response(w)
    assert np.linalg.norm(fit.real - B) / np.linalg.norm(B) == pytest.approx(ss.error_damping, rel=1e-9)


def test_vector_fitting_recovers_a_known_system():
    """A 4th-order system's frequency response is fitted back to it (to round-off), at order 4."""
    w = np.linspace(0.1, 5.0, 50)
    A = np.array([[-0.5, 1.5, 0, 0], [-1.5, -0.5, 0, 0], [0, 0, -1.0, 3.0], [0, 0, -3.0, -1.0]])
    true = StateSpace(A, np.array([[2.0], [0], [2.0], [0]]), np.array([[3000.0, 1000.0, 2000.0, -500.0]]), 0, 0)
    K = true.response(w)
    ss = fit_state_space(w, K.imag / w + 1000.0, K.real, 1000.0)
    assert ss.order == 4 and ss.error_damping < 1e-9 and ss.error_added_mass < 1e-9
    assert np.allclose(np.sort_complex(np.linalg.eigvals(ss.A)), np.sort_complex(np.linalg.eigvals(A)), atol=1e-8)


def _box_stl(path, length, width, height, n):
    """An ASCII STL of a closed box centred at the origin, n x n triangle pairs a face, normals outwards."""
    half = np.array([length, width, height]) / 2
    facets = []
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        for sign in (-1.0, 1.0):
            for i in range(n):
                for j in range(n):
                    corners = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        p = np.zeros(3)
                        p[axis] = sign * half[axis]
                        p[u] = -half[u] + 2 * half[u] * (i + di) / n
                        p[v] = -half[v] + 2 * half[v] * (j + dj) / n
                        corners.append(p)
                    for tri in ((0, 1, 2), (0, 2, 3)):
                        a, b, c = (corners[k] for k in tri)
                        if np.dot(np.cross(b - a, c - a), np.eye(3)[axis] * sign) < 0:
                            b, c = c, b
                        facets.append((a, b, c))
    lines = ["solid box"]
    for a, b, c in facets:
        normal = np.cross(b - a, c - a)
        normal /= np.linalg.norm(normal)
        lines += ["facet normal %g %g %g" % tuple(normal), " outer loop"]
        lines += ["  vertex %.9g %.9g %.9g" % tuple(p) for p in (a, b, c)]
        lines += [" endloop", "endfacet"]
    path.write_text("\n".join(lines + ["endsolid box"]) + "\n")


def test_a_mesh_file_body_floats_by_archimedes(tmp_path, measured):
    """A hull read from an STL file (a 2 m x 2 m x 1 m box, waterline at mid-height): the mass from equilibrium
    is rho times the 2 m3 below the water, the heave stiffness rho g times the 4 m2 waterplane, and the BEM
    damping of the heave is positive and obeys Haskind within the tolerance of this coarse mesh."""
    _box_stl(tmp_path / "box.stl", 2.0, 2.0, 1.0, 8)
    (tmp_path / "box.yaml").write_text("""
name: box
geometry: {type: mesh, file: box.stl}
water_depth: infinite
rho: 1025.0
g: 9.81
dofs: [heave]
mass: equilibrium
travel: 0.4
frequencies: {min: 0.5, max: 2.0, count: 10}
waves: {max: 2.0}
mesh: {}
""")
    spec = load_body(tmp_path / "box.yaml")
    measured("archimedes-mass", abs(spec.mass / (1025.0 * 2.0) - 1), "", 1e-9)
    assert spec.mass == pytest.approx(1025.0 * 2.0, rel=1e-9)
    ds, _ = solve(spec, log=lambda m: None)
    stiffness = float(ds.hydrostatic_stiffness.sel(influenced_dof="Heave", radiating_dof="Heave"))
    measured("archimedes-stiffness", abs(stiffness / (1025.0 * 9.81 * 4.0) - 1), "", 1e-6)
    assert stiffness == pytest.approx(1025.0 * 9.81 * 4.0, rel=1e-6)
    assert haskind_deviation(ds, 2.0) < 0.05
