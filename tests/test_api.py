"""The Python API (issue 15): simulate() against the CLI's results.csv, Result's views, systems from a dict,
sweeps and power matrices as xarray, the README's Python example, and a clone with nothing beside it."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, run_cli
from helpers import read_csv

import orchestrator

SYSTEMS = sorted(p.stem for p in (REPO / "systems").glob("*.yaml"))
STOP = {"hydro_irregular": 30.0, "hydro_measured": 30.0, "hydro_regular": 10.0}


#: the systems whose runs take longest here (1.5-4.5 s each): `make validate` compares them, `make test` the others
LONG = {"buoy3dof", "coupled_1dof", "coupled_2dof", "cylinder_pto_irregular", "rm3_moordyn", "rm3_moordyn_regular",
        "rm3_mooring_matrix", "rm3_mooring_matrix_irregular", "rm3_mooring_matrix_regular", "rm3_regular"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.validate) if n in LONG else n for n in SYSTEMS])
def test_simulate_equals_the_clis_results_csv_bit_for_bit(fmus, tmp_path, name, capsys):
    """Every shipped system: the in-memory Result and orchestrator run's results.csv hold the same doubles (the CSV
    writes repr, which reads back exactly), in the same columns, and the same summary figures. The library prints
    nothing (its warnings go to logging)."""
    stop = STOP.get(name, 3.0)
    code, _, err = run_cli("run", REPO / "systems" / ("%s.yaml" % name), "--stop-time", stop, "--out", tmp_path / "cli",
                           "--quiet")
    assert code == 0, err
    r = orchestrator.simulate(REPO / "systems" / ("%s.yaml" % name), stop_time=stop)
    assert capsys.readouterr() == ("", "")
    data, header = read_csv(tmp_path / "cli" / "results.csv")
    assert ["time"] + r.keys() == [h.split(" [")[0] for h in header]
    assert [r.units[k] for k in r.keys()] == [h.split(" [")[1].rstrip("]") for h in header[1:]]
    assert np.array_equal(r.time, data["time"])
    for key in r.keys():
        assert np.array_equal(r[key].astype(float), data[key]), key
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
    for key in ("mean_power_W", "max_abs_displacement_m", "energy_totals_J", "macro_steps", "complete"):
        assert r.summary.get(key) == cli.get(key), key


def test_result_views_carry_the_units(fmus):
    r = orchestrator.simulate(REPO / "systems" / "paper_1dof.yaml", stop_time=1.0)
    ds = r.to_xarray()
    assert ds["buoy.z"].attrs["units"] == "m" and ds["time"].attrs["units"] == "s"
    assert np.array_equal(ds["buoy.z"].values, r["buoy.z"]) and np.array_equal(ds["time"].values, r.time)
    df = r.to_pandas()
    assert df.attrs["units"]["generator.P"] == "W" and np.array_equal(df["generator.P"].to_numpy(), r["generator.P"])
    with pytest.raises(KeyError, match="was not recorded"):
        r["buoy.nothing"]


def test_a_system_given_as_a_dict_runs_as_its_file(fmus, tmp_path):
    import yaml
    path = REPO / "systems" / "coupled_1dof.yaml"
    doc = yaml.safe_load(path.read_text())
    for comp in doc["components"].values():
        comp["fmu"] = str((path.parent / comp["fmu"]).resolve())
    a = orchestrator.simulate(path, {"wave.H": 1.5}, stop_time=2.0)
    b = orchestrator.simulate(doc, {"wave.H": 1.5}, stop_time=2.0)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a.keys())
    system = orchestrator.load_system(doc, {"wave.H": 1.5})
    c = orchestrator.simulate(system, stop_time=2.0)   # a System with changes is loaded again with them
    assert np.array_equal(c["buoy.z"], a["buoy.z"])


def test_bad_input_is_a_user_error_naming_the_place(fmus):
    with pytest.raises(orchestrator.UserError, match=r"start_values: wave\.HH: unknown variable 'HH'"):
        orchestrator.load_system(REPO / "systems" / "paper_1dof.yaml", {"wave.HH": 2.0})
    with pytest.raises(orchestrator.UserError, match=r"wave\.H: .*-1\.0 m is outside the range"):
        orchestrator.load_system(REPO / "systems" / "paper_1dof.yaml", {"wave.H": -1.0})
    with pytest.raises(orchestrator.UserError, match=r"<dict>: components\.wave\.fmu: FMU file 'nowhere\.fmu'"):
        orchestrator.load_system({"components": {"wave": {"fmu": "nowhere.fmu"}}})
    with pytest.raises(TypeError, match="unknown experiment settings: stoptime"):
        orchestrator.load_system(REPO / "systems" / "paper_1dof.yaml", stoptime=3.0)


def test_a_failed_run_raises_with_what_was_recorded(fmus, faulty_fmu, tmp_path):
    doc = {"components": {"faulty": {"fmu": str(faulty_fmu), "start": {"fail_at": 0.5, "mode": 1.0}},
                          "buoy": {"fmu": str(fmus / "Buoy1DoF.fmu")}},
           "connections": [{"from": "faulty.F", "to": "buoy.F_wave"}],
           "experiment": {"stop_time": 1.0, "step_size": 0.01}}
    with pytest.raises(orchestrator.RunError, match="became nan") as info:
        orchestrator.simulate(doc, out=tmp_path / "run")
    r = info.value.result
    assert 0.5 <= r.time[-1] < 0.6 and np.isnan(r["faulty.F"][-1]) and np.isfinite(r["faulty.F"][:-1]).all()
    assert (tmp_path / "run" / "results.csv").read_text().splitlines()[-1].startswith("# INCOMPLETE")


def test_sweep_of_a_table_equals_the_runs_alone(fmus, tmp_path):
    """A table of cases (a DataFrame) run on a Dask worker: each collected figure equals the same run made in this
    process, and the study folder keeps cases.csv and sweep.nc."""
    import pandas as pd
    import xarray as xr
    cases = pd.DataFrame({"wave.H [m]": [0.5, 1.0, 1.5], "wave.T": [1.5, 2.5, 3.5]})
    ds = orchestrator.sweep(REPO / "systems" / "paper_1dof.yaml", cases=cases, stop_time=2.0, workers=1,
                            out=tmp_path / "sweep")
    assert ds["mean_power_W"].dims == ("case",) and ds["mean_power_W"].attrs["units"] == "W"
    assert ds["wave.H"].values.tolist() == [0.5, 1.0, 1.5] and ds["wave.T"].attrs["units"] == "s"
    for k, (H, T) in enumerate(zip(cases["wave.H [m]"], cases["wave.T"])):
        alone = orchestrator.simulate(REPO / "systems" / "paper_1dof.yaml", {"wave.H": H, "wave.T": T}, stop_time=2.0)
        assert float(ds["mean_power_W"][k]) == alone.summary["mean_power_W"]
        assert str(ds["status"].values[k]) == "ok"
    saved = xr.load_dataset(tmp_path / "sweep" / "sweep.nc")
    assert np.array_equal(saved["mean_power_W"].values, ds["mean_power_W"].values)
    assert (tmp_path / "sweep" / "cases.csv").is_file()


def test_power_matrix_dataset_netcdf_and_annual_energy(fmus, tmp_path):
    """The power matrix as xarray (Hm0 x Te) and as power_matrix.nc equals its power_matrix.csv; the AEP from the
    Dataset, from the .nc and from the CSV is one figure."""
    import csv

    import xarray as xr
    pm = orchestrator.power_matrix(REPO / "systems" / "hydro_irregular.yaml", [1.5, 2.5], [7.0, 9.0], duration=80.0,
                                   out=tmp_path / "pm", workers=1)
    assert pm["mean_power_W"].dims == ("Hm0", "Te") and pm["capture_length_m"].attrs["units"] == "m"
    with open(tmp_path / "pm" / "power_matrix.csv") as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        assert float(pm["mean_power_W"].sel(Hm0=float(row["Hm0_m"]), Te=float(row["Te_s"]))) == float(
            row["mean_power_W"])
    nc = xr.load_dataset(tmp_path / "pm" / "power_matrix.nc")
    assert np.array_equal(nc["mean_power_W"].values, pm["mean_power_W"].values)
    sea = REPO / "data" / "pacwave_1995_hindcast.csv"
    figures = [orchestrator.annual_energy(source, sea)["aep_MWh"]
               for source in (pm, tmp_path / "pm" / "power_matrix.nc", tmp_path / "pm" / "power_matrix.csv")]
    assert figures[0] > 0 and figures == [figures[0]] * 3


def _readme_python():
    text = (REPO / "README.md").read_text()
    block = text.split("<!-- the README's Python example: tests/test_api.py runs it -->", 1)[1]
    return block.split("```python\n", 1)[1].split("```", 1)[0]


def test_the_readmes_python_example_runs_and_plots(fmus, tmp_path):
    code = _readme_python()
    assert len(code.strip().splitlines()) <= 5 and "hydro_regular.yaml" in code and '"wave.H": 2.0' in code
    script = tmp_path / "example.py"
    script.write_text(code.replace('"buoy_z.png"', repr(str(tmp_path / "buoy_z.png"))))
    p = subprocess.run([sys.executable, str(script)], cwd=REPO, capture_output=True, text=True,
                       env=dict(os.environ, MPLBACKEND="Agg"), timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert (tmp_path / "buoy_z.png").stat().st_size > 10_000


def test_a_clone_with_nothing_beside_it_validates_every_system_and_runs_the_site_example(fmus, tmp_path):
    """A fresh clone in an empty folder (no ../shared): every shipped system validates and the README's PacWave
    example (power matrix, then AEP over data/pacwave_1995_hindcast.csv) runs on a short duration. The built FMUs
    are copied in (a build output, not data)."""
    clone = tmp_path / "alone" / "wec-fmu"
    p = subprocess.run(["git", "clone", "--quiet", "--no-hardlinks", str(REPO), str(clone)], capture_output=True,
                       text=True)
    if p.returncode:
        pytest.skip("cannot clone the repository: %s" % p.stderr.strip())
    assert sorted(os.listdir(tmp_path / "alone")) == ["wec-fmu"]
    shutil.copytree(fmus, clone / "fmus")
    code = ("import sys; sys.meta_path = [f for f in sys.meta_path if 'editable' not in type(f).__module__.lower()]; "
            "sys.path.insert(0, %r); import orchestrator; assert orchestrator.__file__.startswith(%r); "
            "from orchestrator.cli import main; sys.exit(main(sys.argv[1:]))" % (str(clone), str(clone)))

    def orchestrator_cli(*args):
        return subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True, cwd=clone,
                              timeout=600)
    for system in sorted((clone / "systems").glob("*.yaml")):
        p = orchestrator_cli("validate", system.relative_to(clone))
        assert p.returncode == 0, p.stderr
    readme = (clone / "README.md").read_text()
    assert "../shared/data" not in readme and "data/pacwave_1995_hindcast.csv" in readme
    p = orchestrator_cli("power-matrix", "systems/hydro_irregular.yaml", "--hm0", "1.5:2.5:1", "--te", "8:10:2",
                         "--duration", "70", "--workers", "1", "--out", "results/pacwave_matrix")
    assert p.returncode == 0, p.stderr[-2000:]
    p = orchestrator_cli("aep", "--power-matrix", "results/pacwave_matrix/power_matrix.csv", "--sea-states",
                         "data/pacwave_1995_hindcast.csv", "--out", "results/pacwave_aep")
    assert p.returncode == 0, p.stderr[-2000:]
    assert json.loads((clone / "results" / "pacwave_aep" / "aep.json").read_text())["aep_MWh"] > 0
    assert Path(clone / "data" / "README.md").read_text().count("BSD-3") >= 3


def test_results_columns_follow_record_signals(fmus, tmp_path):
    """record.signals interleaving components: the CSV and the Result keep that order (not grouped by FMU)."""
    doc = {"components": {"wave": {"fmu": str(fmus / "SineWave.fmu")}, "buoy": {"fmu": str(fmus / "Buoy1DoF.fmu")}},
           "connections": [{"from": "wave.F", "to": "buoy.F_wave"}],
           "experiment": {"stop_time": 0.1, "step_size": 0.01},
           "record": {"signals": ["buoy.z", "wave.F", "buoy.v", "wave.eta"]}}
    r = orchestrator.simulate(doc, out=tmp_path / "run")
    assert r.keys() == ["buoy.z", "wave.F", "buoy.v", "wave.eta"]
    header = (tmp_path / "run" / "results.csv").read_text().splitlines()[0]
    assert header == "time [s],buoy.z [m],wave.F [N],buoy.v [m/s],wave.eta [m]"
