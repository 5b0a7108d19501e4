"""The C FMUs (`orchestrator build --target c`): equal to the Python FMUs of the same blocks, self-contained (libc
and libm only), loaded by other hosts (fmusim from a clean environment, fmu-manipulation-toolbox's checker, fmpy's
validation) and rebuilt from their own sources alone to the same outputs."""
import ctypes
import json
import os
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from conftest import INTEROP, REPO, run_cli
from fmu_driver import Driver
from helpers import read_csv
from test_call_order import START

from orchestrator.cosim.runner import run_system
from orchestrator.cosim.system import load_system

STEPS, H = 1500, 0.01
#: (block, start values, input scale): cases that take each block through its laws; the scaled sine inputs
#: of fmu_driver drive the buoys into their stops
CASES = [
    ("SineWave", {"H": 2.0, "T": 3.5, "phase": 0.5, "t_ramp": 3.0}, 1.0),
    ("LinearGenerator", {"R_load": 2.0}, 20.0),
    ("LinearPTO", dict(START["LinearPTO"], F_max=30.0, x_max=0.03, eta=0.8), 1.0),
    ("RotaryPTO", START["RotaryPTO"], 1.0),
    ("LatchingPTO", dict(START["LatchingPTO"], F_release=150.0), 1.0),
    ("DeclutchingPTO", START["DeclutchingPTO"], 1.0),
    ("Buoy1DoF", {"z0": 0.5, "v0": -0.2, "c": 300.0}, 1.0),
    ("Buoy1DoF", {}, 500.0),   # stop contacts
    ("Buoy2DoF", {"z0": 0.4, "omega0": 0.8}, 300.0),
    ("Buoy3DoF", {"z0": 0.4, "omega_phi0": 0.5}, 200.0),
    ("PaperCylinderBuoy", {"z_max": 0.3}, 300.0),   # exact steps, then RK4 sub-steps that locate the stops
    ("PaperCylinderPitchBuoy", {}, 100.0),
    ("Rm3WamitDevice", {"b2b": False}, 5000.0),      # 15 states: exact steps
    ("Rm3WamitDevice", {"b2b": True}, 5000.0),       # 23 states: RK4 with radiation memory
    ("OswecDevice", {}, 100.0),
    ("Rm3MooredDevice", {}, 5000.0),                 # a planar joint, b2b: false
    ("Rm3MooredDevice", {"floating_pitch_0": 0.4, "stroke_0": 1.5, "floating_surge_rate0": 0.3}, 5e4),   # far from q = 0
    ("MooringMatrix", {"k_11": 1e5, "k_15": -2e5, "k_55": 3e7, "c_11": 1e4, "c_33": 2e3, "F0_1": 50.0}, 1.0),
    ("PaperCylinderRegularWave", {"H": 1.5, "T": 6.0, "phase": 0.3, "t_ramp": 5.0}, 1.0),
    ("Rm3WamitRegularWave", {"H": 2.5, "T": 8.0}, 1.0),
    ("Rm3MooredRegularWave", {"H": 2.5, "T": 8.0}, 1.0),   # three DOFs a body: the outputs in their DOF order
    ("PaperCylinderIrregularWave", {"Hs": 1.5, "Tp": 7.0, "seed": 3, "n_components": 50}, 1.0),
    ("PaperCylinderIrregularWave", {"spectrum": "pierson-moskowitz", "seed": 123456, "t_ramp": 5.0}, 1.0),
    ("PaperCylinderIrregularWave", {"spectrum": "measured", "spectrum_time": "2018-01-13 11:40",
                                    "spectrum_file": str(REPO / "data" / "ndbc_spectral_density_2018-01.txt")}, 1.0),
    ("Rm3WamitIrregularWave", {"Hs": 2.5, "Tp": 8.0, "seed": 7, "n_components": 5000}, 1.0),
]


def _drive(fmu, start, scale):
    """Every Real output after each step under the scaled sine inputs, and the Integer outputs at the end."""
    d = Driver(fmu, start)
    rows = []
    try:
        for k in range(STEPS):
            d.set({n: scale * v for n, v in d.input_values(k * H).items()})
            d.step(k * H, H)
            rows.append(d.get())
        counters = [v.valueReference for v in d.md.modelVariables if v.causality == "output"
                    and v.type in ("Integer", "Int32")]
        ints = list((d.fmu.getInt32 if d.fmi3 else d.fmu.getInteger)(counters)) if counters else []
    finally:
        d.close()
    return np.array(rows), ints


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name,start,scale", CASES, ids=["%s-%d" % (c[0], i) for i, c in enumerate(CASES)])
def test_c_fmu_equals_the_python_fmu(request, fmi, name, start, scale):
    """The same start values and inputs, FMI 2.0 and 3.0: the same outputs within 1e-9 of each output's largest
    magnitude (they compute the same operations in the same order: in practice bit for bit)."""
    python, c = (request.getfixturevalue(f) for f in (("fmus", "cfmus") if fmi == 2 else ("fmus3", "cfmus3")))
    ours, ints = _drive(python / ("%s.fmu" % name), start, scale)
    theirs, their_ints = _drive(c / ("%s.fmu" % name), start, scale)
    scale_of = np.maximum(np.max(np.abs(ours), axis=0), 1e-300)
    assert np.max(np.abs(theirs - ours) / scale_of) <= 1e-9
    assert their_ints == ints
    assert np.ptp(ours, axis=0).max() > 0   # the case moves something


def test_stop_contacts_are_exercised(fmus, cfmus):
    """The buoy case at 500 N hits its stops: the located-impact path of the C port is compared above."""
    _, ints = _drive(cfmus / "Buoy1DoF.fmu", {}, 500.0)
    assert ints[0] >= 3


def _shipped_systems():
    return sorted((REPO / "systems").glob("*.yaml"))


@pytest.mark.parametrize("system", _shipped_systems(), ids=lambda p: p.stem)
def test_every_shipped_system_runs_alike_with_c_fmus(fmus, cfmus, tmp_path, system):
    """`--fmus c` (the C FMU of each component that has one) against the Python FMUs: results.csv within 1e-9 of
    each column's largest magnitude, the summary's figures within 1e-8; summary.json names the FMUs it ran."""
    stop = min(20.0, load_system(system).stop_time)
    out = {}
    for kind in ("python", "c"):
        folder = tmp_path / kind
        run_system(load_system(system, fmu_dir=kind, stop_time=stop), folder, warn=lambda m: None)
        out[kind] = read_csv(folder / "results.csv")[0], json.loads((folder / "summary.json").read_text())
    (py, py_summary), (c, c_summary) = out["python"], out["c"]
    assert list(py) == list(c)
    for column in py:
        scale = max(np.max(np.abs(py[column])), 1e-300)
        assert np.max(np.abs(c[column] - py[column])) <= 1e-9 * scale, column
    for key in ("mean_power_W", "max_abs_displacement_m"):
        if key in py_summary:
            assert c_summary[key] == pytest.approx(py_summary[key], rel=1e-8, abs=1e-12)
    kinds = {comp: v["kind"] for comp, v in c_summary["fmus"].items()}
    assert set(py_summary["fmus"][comp]["kind"] for comp in kinds) == {"python"}
    built = {p.stem for p in cfmus.glob("*.fmu")}
    for comp, v in c_summary["fmus"].items():
        assert v["kind"] == ("c" if os.path.basename(v["path"])[:-4] in built else "python"), comp


def test_c_fmus_need_libc_and_libm_only(cfmus, cfmus3, tmp_path):
    for fmu in sorted(cfmus.glob("*.fmu")) + sorted(cfmus3.glob("*.fmu")):
        with zipfile.ZipFile(fmu) as z:
            binary = [n for n in z.namelist() if n.startswith(("binaries/linux64/", "binaries/x86_64-linux/"))
                      and n.endswith(".so")]
            assert len(binary) == 1, fmu
            z.extract(binary[0], tmp_path / fmu.stem)
        ldd = subprocess.run(["ldd", str(tmp_path / fmu.stem / binary[0])], capture_output=True, text=True).stdout
        assert "=>" in ldd, ldd
        needed = {line.split()[0] for line in ldd.splitlines() if "=>" in line}
        assert needed <= {"libc.so.6", "libm.so.6"}, (fmu.name, needed)


#: one C FMU of each model file (the checker takes 1.6 s an FMU; all 60 pass, checked when the C target changed)
CHECKED = ["SineWave", "LinearGenerator", "LinearPTO", "LatchingPTO", "Buoy3DoF", "Rm3WamitDevice",
           "Rm3WamitRegularWave", "PaperCylinderIrregularWave"]


@pytest.mark.parametrize("version", ["2", "3"])
def test_c_fmus_pass_fmu_manipulation_toolbox_checker(request, version):
    fmutool = shutil.which("fmutool") or str(REPO / ".venv" / "bin" / "fmutool")
    folder = request.getfixturevalue("cfmus" if version == "2" else "cfmus3")
    for fmu in [folder / ("%s.fmu" % name) for name in CHECKED]:
        done = subprocess.run([fmutool, "-input", str(fmu), "-check"], capture_output=True, text=True, timeout=120)
        text = done.stdout + done.stderr
        assert done.returncode == 0 and "seems to be compliant with FMI-%s.0" % version in text, text
        assert "No semantic error against the FMI-%s standard" % version in text, text


def test_fmi3_c_fmu_carries_a_build_description_and_the_ranges(cfmus3):
    """FMI 3.0: the sources' buildDescription.xml lists what compiles the FMU, and the Float64 parameters keep their
    min and max (pythonfmu3 writes none; our FMI 3.0 side adds them, and the C FMU takes them over)."""
    from fmpy import read_model_description
    md = read_model_description(str(cfmus3 / "LinearPTO.fmu"))
    assert md.buildConfigurations and "wec_fmi3.c" in md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    eta = next(v for v in md.modelVariables if v.name == "eta")
    assert (float(eta.min), float(eta.max)) == (0.0, 1.0)
    assert md.defaultExperiment is not None and md.coSimulation.canGetAndSetFMUstate


@pytest.mark.parametrize("fmi", [2, 3])
def test_c_fmu_rebuilt_from_its_sources_alone_gives_identical_outputs(request, tmp_path, fmi):
    """A fresh folder, the FMU and a C compiler only: the sources/ its model description (FMI 2.0) or its
    buildDescription.xml (FMI 3.0) lists compile into a binary that gives the shipped binary's outputs bit for bit."""
    fmu = request.getfixturevalue("cfmus" if fmi == 2 else "cfmus3") / "Buoy2DoF.fmu"
    unzipped = tmp_path / "fmu"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unzipped)
    from fmpy import read_model_description
    files = read_model_description(str(fmu)).buildConfigurations[0].sourceFileSets[0].sourceFiles
    binary = unzipped / "binaries" / ("linux64" if fmi == 2 else "x86_64-linux") / "Buoy2DoF.so"
    binary.unlink()
    cc = shutil.which("cc") or shutil.which("gcc")
    subprocess.run([cc, "-shared", "-fPIC", "-O2", "-ffp-contract=off", "-I", "sources", *["sources/" + f for f in files],
                    "-o", str(binary), "-lm"], cwd=unzipped, check=True, capture_output=True)
    rebuilt = tmp_path / "Buoy2DoF.fmu"
    with zipfile.ZipFile(rebuilt, "w") as z:
        for path in unzipped.rglob("*"):
            if path.is_file():
                z.write(path, path.relative_to(unzipped).as_posix())
    start = {"z0": 0.4, "omega0": 0.8}
    assert np.array_equal(_drive(rebuilt, start, 300.0)[0], _drive(fmu, start, 300.0)[0])


FMUSIM = INTEROP / "bin" / "fmusim"


@pytest.mark.skipif(not FMUSIM.exists(), reason="no %s (the Reference FMUs' C host, beside the clone in CI)" % FMUSIM)
@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name,start", [("Buoy1DoF", {"z0": 0.5, "v0": -0.2, "c": 300.0}),
                                        ("SineWave", {"H": 2.0, "phase": 0.5}),
                                        ("LinearGenerator", {"R_load": 2.0}),
                                        ("PaperCylinderIrregularWave", {"Hs": 1.5, "Tp": 7.0, "seed": 3})])
def test_c_fmu_runs_in_fmusim_from_a_clean_environment(request, tmp_path, fmi, name, start):
    """`env -i fmusim`, FMI 2.0 and 3.0: no LD_PRELOAD, no virtual environment, no Python; the outputs equal the
    orchestrator's run of the Python FMU (FMI 2.0) alone within 1e-9."""
    python = request.getfixturevalue("fmus")
    fmu = request.getfixturevalue("cfmus" if fmi == 2 else "cfmus3") / ("%s.fmu" % name)
    stop, h = 10.0, 0.01
    args = ["env", "-i", str(FMUSIM), "--interface-type", "cs", "--stop-time", str(stop), "--output-interval", str(h),
            "--output-file", str(tmp_path / "fmusim.csv")]
    for key, value in start.items():
        args += ["--start-value", key, repr(value)]
    p = subprocess.run(args + [str(fmu)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    with open(tmp_path / "fmusim.csv") as f:
        header = [c.strip('"') for c in f.readline().strip().split(",")]
        theirs = np.loadtxt(f, delimiter=",", ndmin=2)
    system = tmp_path / "alone.yaml"
    system.write_text("name: alone\ncomponents:\n  block:\n    fmu: %s\n    start: {%s}\n"
                      "experiment: {stop_time: %r, step_size: %r}\nrecord: {interval: %r}\n"
                      % (python / fmu.name, ", ".join("%s: %r" % kv for kv in start.items()), stop, h, h))
    code, out, err = run_cli("run", system, "--out", tmp_path / "ours")
    assert code == 0, err
    ours, _ = read_csv(tmp_path / "ours" / "results.csv")
    assert np.allclose(theirs[:, 0], ours["time"], rtol=0, atol=1e-9)
    compared = [n for n in header[1:] if "block." + n in ours]
    assert len(compared) >= 3
    for k, n in enumerate(header[1:], start=1):
        if "block." + n in ours:
            scale = max(1.0, np.max(np.abs(ours["block." + n])))
            assert np.max(np.abs(theirs[:, k] - ours["block." + n])) <= 1e-9 * scale, n


def test_c_fmu_states_restore_and_refuse_what_is_not_theirs(cfmus):
    """Get/set and serialize/deserialize continue bit for bit; a garbage state, a freed state and a double free are
    refused with an error status, not a crash."""
    from fmpy.fmi1 import FMICallException
    d = Driver(cfmus / "Buoy1DoF.fmu", {"z0": 0.5})
    try:
        for k in range(100):
            d.set(d.input_values(k * H))
            d.step(k * H, H)
        state = d.fmu.getFMUstate()
        blob = d.fmu.serializeFMUstate(state)

        def run_on():
            rows = []
            for k in range(100, 300):
                d.set(d.input_values(k * H))
                d.step(k * H, H)
                rows.append(d.get())
            return np.array(rows)
        reference = run_on()
        d.fmu.setFMUstate(state)
        assert np.array_equal(run_on(), reference)
        d.fmu.setFMUstate(d.fmu.deSerializeFMUstate(blob))
        assert np.array_equal(run_on(), reference)
        with pytest.raises(FMICallException):
            d.fmu.deSerializeFMUstate(b"\x00garbage" * 40)
        stale = ctypes.c_void_p(state.value)   # the pointer as a host that kept it holds it
        d.fmu.freeFMUstate(state)
        assert not state   # freeFMUstate sets the host's pointer to NULL
        with pytest.raises(FMICallException):
            d.fmu.setFMUstate(stale)
        with pytest.raises(FMICallException):
            d.fmu.freeFMUstate(stale)
    finally:
        d.close()


def test_c_block_refuses_a_parameter_out_of_range_naming_it(cfmus):
    """T = 0 s: the exclusive minimum the Python block declares (its annotation) holds in the C FMU too."""
    from fmpy.fmi1 import FMICallException
    with pytest.raises(FMICallException):
        Driver(cfmus / "SineWave.fmu", {"T": 0.0})


def test_c_irregular_wave_refuses_a_malformed_ndbc_file_naming_its_line(cfmus, tmp_path, capfd):
    """A row with a value missing: the C FMU fails its initialization with the Python FMU's reason, file and line."""
    from fmpy.fmi1 import FMICallException
    source = (REPO / "data" / "ndbc_spectral_density_2018-01.txt").read_text().splitlines()
    bad = tmp_path / "bad.txt"
    bad.write_text("\n".join(source[:2] + [source[2].rsplit(None, 1)[0]] + source[3:]) + "\n")
    with pytest.raises(FMICallException):
        Driver(cfmus / "PaperCylinderIrregularWave.fmu", {"spectrum": "measured", "spectrum_file": str(bad),
                                                           "spectrum_time": "2018-01-13 11:40"})
    assert "%s:3: the row has" % bad in capfd.readouterr().out


def test_build_target_c_from_the_command_line(tmp_path):
    """`orchestrator build --target c CHAIN.yaml --out DIR` builds a user's chain file into a C FMU."""
    chain = REPO / "blocks" / "chains" / "buoy1dof.yaml"
    code, out, err = run_cli("build", "--target", "c", chain, "--out", tmp_path)
    assert code == 0, err
    assert (tmp_path / "Buoy1DoF.fmu").is_file()


def test_c_fmus_in_libcosim_equal_our_plain_master(cfmus, tmp_path):
    """The two-way coupled_1dof with C FMUs, exported as SSP and run in libcosim (set -> doStep -> get, Jacobi, held
    inputs), equals `--fmus c --feedthrough none --algorithm jacobi --input-approximation zoh` within 1e-9 at every
    step."""
    from orchestrator.interchange import export_ssp
    from orchestrator.interchange.peers import run_libcosim
    signals = ["buoy.z", "buoy.v", "generator.i", "generator.F_pto"]
    system = load_system(REPO / "systems" / "coupled_1dof.yaml", fmu_dir="c", stop_time=2.0, algorithm="jacobi",
                         input_approximation="zoh", feedthrough="none")
    system.record_interval = system.step_size
    summary = run_system(system, tmp_path / "ours", warn=lambda m: None)
    assert {v["kind"] for v in summary["fmus"].values()} == {"c"}
    ours, _ = read_csv(tmp_path / "ours" / "results.csv")
    values, _ = run_libcosim(export_ssp(system, tmp_path / "c.ssp"), 2.0, system.step_size, signals, every_step=True)
    for sig in signals:
        theirs = np.array(values[sig])
        assert len(theirs) == 2000
        assert np.max(np.abs(theirs - ours[sig][1:])) <= 1e-9 * max(1.0, np.max(np.abs(ours[sig]))), sig
