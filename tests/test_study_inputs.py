"""Study settings that meant something else, and study records that were trusted (issue 29, items 4, 5 and 10):
each is refused in one line (exit 2, UserError in the API) or, for a record, the case runs again."""

import json
import math
import shutil

import pytest
from conftest import REPO, run_cli

from orchestrator import UserError, optimize, sweep
from orchestrator.studies.optimize import Constraint, Variable, check_problem
from orchestrator.studies.power_matrix import summarize

CYLINDER = REPO / "systems" / "cylinder_pto_regular.yaml"


def _sweep(out):
    return sweep(CYLINDER, {"pto.c": [2e4]}, out=out, workers=1, stop_time=25.0, progress=False, log=lambda m: None)


def _case_file(out):
    (path,) = list((out / "runs").glob("*/case.json"))
    return path


@pytest.mark.parametrize("damage", ["[]", pytest.param("null", marks=pytest.mark.validate), '"text"',
                                    pytest.param('{"key": 3}', marks=pytest.mark.validate)])  # a study each
def test_a_damaged_study_record_runs_its_case_again(fmus, tmp_path, damage):
    """A case.json holding [], null, a string or a record of another shape raised AttributeError when the study
    started again: now that case runs again and its figure is the run's."""
    out = tmp_path / "sweep"
    first = float(_sweep(out)["mean_power_W"].values[0])
    _case_file(out).write_text(damage)
    again = _sweep(out)
    assert float(again["mean_power_W"].values[0]) == first
    assert json.loads(_case_file(out).read_text())["status"] == "ok"


@pytest.mark.parametrize("forged", [1e12, pytest.param(True, marks=pytest.mark.validate)])
def test_a_forged_figure_is_not_reused(fmus, tmp_path, forged):
    """A case.json whose mean power was edited (1e12 W, or true) no longer matches its run's summary.json: the
    case runs again and the study reports the run's own figure."""
    out = tmp_path / "sweep"
    first = float(_sweep(out)["mean_power_W"].values[0])
    path = _case_file(out)
    record = json.loads(path.read_text())
    record["summary"]["mean_power_W"] = forged
    path.write_text(json.dumps(record))
    assert float(_sweep(out)["mean_power_W"].values[0]) == first


def test_a_moved_study_names_its_own_folders(fmus, tmp_path):
    """After the study folder moved, the reused records' run_dir is where they are now."""
    out = tmp_path / "sweep"
    _sweep(out)
    moved = tmp_path / "moved"
    shutil.move(str(out), str(moved))
    from orchestrator.studies.engine import Case, assign_keys, finished_record
    (path,) = list((moved / "runs").glob("*/case.json"))
    record = json.loads(path.read_text())
    case = Case(str(CYLINDER), {"pto.c": 2e4}, "", stop_time=25.0)
    assign_keys([case])
    case.key = record["key"]
    case.out = str(path.parent)
    assert finished_record(case)["run_dir"] == str(path.parent)


def _system():
    from orchestrator.cosim.system import load_system
    return load_system(CYLINDER)


@pytest.mark.parametrize("variables, constraints, words", [
    ([Variable("pto.c", 1e5, 1e3)], [], "low < high"),
    ([Variable("pto.c", math.nan, 1e3)], [], "finite"),
    ([Variable("pto.c", 1e3, 1e3)], [], "low < high"),
    ([Variable("pto.c", 1e3, 1e4), Variable("pto.c", 1e3, 1e5)], [], "twice"),
    ([Variable("pto.x", -1.0, 1.0)], [], "overwritten every step"),
    ([("pto.c", 1e3, 1e4)], [], "Variable objects"),
    ([Variable("pto.c", 1e3, 1e4)], [Constraint("max_abs_z_m", "<", 1e-9)], "not one of <= and >="),
    ([Variable("pto.c", 1e3, 1e4)], [Constraint("max_abs_z_m", "<=", math.inf)], "finite number"),
])
def test_optimization_problems_that_mean_something_else_are_refused(fmus, variables, constraints, words):
    """Reversed, NaN and empty bounds, a variable twice, an input its connection overwrites, a tuple for a
    Variable, a strict inequality (it was taken as >=, feasible at 0.29 m for < 1e-9) and an infinite limit."""
    with pytest.raises(UserError, match=words):
        check_problem(_system(), variables, "mean_power_W", constraints)


@pytest.mark.parametrize("vary, constraints", [
    ([("pto.c", 1e3, 1e4)], None),
    ({"pto.c": "1e3..1e4"}, None),
    ({"pto.c": (1e3, 1e4)}, [("max_abs_z_m", "<=", 2.0)]),
    ({"pto.c": (1e3, 1e4)}, {"max_abs_z_m": 2.0}),
])
def test_the_api_takes_its_mappings_or_says_so(fmus, tmp_path, vary, constraints):
    with pytest.raises(UserError):
        optimize(CYLINDER, vary, constraints=constraints, out=tmp_path / "opt", workers=1, progress=False,
                 log=lambda m: None)


def test_the_cli_refuses_a_variable_twice_and_a_power_matrix_tuning_its_sea(fmus, tmp_path):
    code, _, err = run_cli("optimize", CYLINDER, "--vary", "pto.c:1e3:1e4", "--vary", "pto.c:1e3:1e5", "--out",
                           tmp_path / "opt")
    assert code == 2 and "twice" in err and len(err.strip().splitlines()) == 1, err
    code, _, err = run_cli("power-matrix", REPO / "systems" / "rm3_irregular.yaml", "--hm0", "1:1:1", "--te", "8:8:1",
                           "--optimize", "wave.Hs:0.5:3", "--out", tmp_path / "pm")
    assert code == 2 and "the bin's sea" in err, err


def test_a_nan_power_is_no_finished_seed():
    """A seed whose record says ok with a NaN mean power (a damaged record) counted as seeds_ok 1: now 0, and the
    bin's power is NaN."""
    from orchestrator.studies.engine import Case
    case = Case(str(CYLINDER), {}, "", labels={"Hm0": 1.0, "Te": 8.0})
    records = [{"status": "ok", "summary": {"mean_power_W": math.nan}}]
    water = {"density": 1025.0, "gravity": 9.81, "depth": math.inf}
    (row,) = summarize([case], records, [1.0], [8.0], "jonswap", 3.3, 0.9, water)
    assert row["seeds_ok"] == 0 and row["seeds_failed"] == 1 and math.isnan(row["mean_power_W"])


@pytest.mark.parametrize("constraint", ["stop_contacts<=1e", "stop_contacts<=.", "stop_contacts<=e"])
def test_a_constraint_that_is_no_number_is_one_line(fmus, tmp_path, constraint):
    code, _, err = run_cli("optimize", CYLINDER, "--vary", "pto.c:1e3:1e4", "--constraint", constraint, "--out",
                           tmp_path / "opt")
    assert code == 2 and "Traceback" not in err and "KEY<=LIMIT" in err, err


def test_optimize_writes_only_into_its_own_folder(fmus, tmp_path):
    """--out naming a file, a history.csv that is a folder, a symlinked evaluations/ folder: one line each, before
    any evaluation; a planted optimum.png link is replaced, the file it pointed to untouched."""
    a_file = tmp_path / "file.txt"
    a_file.write_text("keep\n")
    code, _, err = run_cli("optimize", CYLINDER, "--vary", "pto.c:1e3:1e4", "--out", a_file)
    assert code == 2 and "not a folder" in err, err
    out = tmp_path / "opt"
    (out / "history.csv").mkdir(parents=True)
    code, _, err = run_cli("optimize", CYLINDER, "--vary", "pto.c:1e3:1e4", "--out", out)
    assert code == 2 and "history.csv" in err, err
    (out / "history.csv").rmdir()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (out / "evaluations").symlink_to(elsewhere)
    code, _, err = run_cli("optimize", CYLINDER, "--vary", "pto.c:1e3:1e4", "--out", out)
    assert code == 2 and "evaluations" in err and not list(elsewhere.iterdir()), err
    (out / "evaluations").unlink()
    (out / "optimum.png").symlink_to(a_file)
    doc = optimize(CYLINDER, {"pto.c": (1e3, 1e4)}, out=out, workers=1, stop_time=25.0, max_evaluations=2,
                   progress=False, log=lambda m: None)
    assert doc["evaluations"] == 2 and a_file.read_text() == "keep\n"
    assert (out / "optimum.png").is_file() and not (out / "optimum.png").is_symlink()


def test_lesser_settings_are_refused_before_any_run(fmus, tmp_path):
    """Item 17: a stop time that makes no run (-5 s, 1e12 s) in optimize, --constraint or --max-evaluations without
    --optimize in a power matrix (silently ignored), `1_0` as a bound (float() takes it), a checkpoint interval <= 0
    or without `out` in the API, a table with a column twice: one line each, before a cluster starts."""
    import pandas as pd

    from orchestrator import simulate
    for stop in ("-5", "1e12"):
        code, _, err = run_cli("optimize", CYLINDER, "--vary", "pto.c:1e3:1e4", "--stop-time", stop, "--out",
                               tmp_path / "opt")
        assert code == 2 and ("stop" in err or "1e+12 s" in err), err
    rm3 = REPO / "systems" / "rm3_irregular.yaml"
    for extra in (["--constraint", "max_abs_z_m<=2"], ["--max-evaluations", "5"]):
        code, _, err = run_cli("power-matrix", rm3, "--hm0", "1:1:1", "--te", "8:8:1", *extra, "--out", tmp_path / "pm")
        assert code == 2 and "only with --optimize" in err, err
    code, _, err = run_cli("optimize", CYLINDER, "--vary", "pto.c:1_0:2_0", "--out", tmp_path / "opt")
    assert code == 2 and "LOW:HIGH" in err, err
    for every, out in ((-1.0, tmp_path / "run"), (0.0, tmp_path / "run"), (1.0, None)):
        with pytest.raises(UserError, match="checkpoint interval"):
            simulate(CYLINDER, stop_time=5.0, checkpoint_every=every, out=out, progress=False)
    table = pd.DataFrame([[1e4, 2e4]], columns=["pto.c", "pto.c"])
    with pytest.raises(UserError, match="pto.c is a column twice"):
        sweep(CYLINDER, cases=table, out=tmp_path / "sweep", workers=1, progress=False, log=lambda m: None)


@pytest.mark.parametrize("damage, words", [
    ({"attr": "{not json"}, "not JSON"),
    ({"attr": "[]"}, "not a mapping"),
    ({"attr": '{"hm0_bins_m": {"step": "one"}}'}, "step 'one' is not a number"),
    ({"attr": '{"gamma": "high"}'}, "gamma 'high' is not a number"),
    ({"no_te": True}, "mean_power_W along Hm0 x Te"),
], ids=["json", "list", "step-text", "gamma-text", "no-Te"])
def test_a_damaged_power_matrix_is_one_line_for_aep(tmp_path, damage, words):
    """Item 11: `aep` on a power_matrix.nc whose description is not JSON, is a list, has a bin step as text, or that
    has no Te coordinate raised JSONDecodeError, AttributeError or TypeError: now one line naming the file."""
    import numpy as np
    import xarray as xr

    from orchestrator.studies.aep import matrix_bins
    power = xr.DataArray(np.ones((2, 2)), dims=("Hm0", "Te"), coords={"Hm0": [1.0, 2.0], "Te": [6.0, 8.0]})
    if damage.get("no_te"):
        power = xr.DataArray(np.ones((2, 2)), dims=("Hm0", "x"), coords={"Hm0": [1.0, 2.0]})
    ds = xr.Dataset({"mean_power_W": power}, attrs={"wec_fmu_power_matrix": damage.get("attr", "{}")})
    path = tmp_path / "power_matrix.nc"
    ds.to_netcdf(path)
    with pytest.raises(UserError, match=words):
        matrix_bins(path)
    assert matrix_bins(ds.assign_attrs(wec_fmu_power_matrix="{}"))[0] if not damage.get("no_te") else True
