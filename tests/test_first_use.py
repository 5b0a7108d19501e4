"""Shipped FMUs are built on first use: a run of a system whose FMUs are not built yet builds them where `make build`
would (fmus/, fmus/c/, ...), says so, runs, and builds nothing the next time; runs started together build each FMU
once; a build that fails is the run's one-line error."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

from conftest import REPO


def _orchestrator(*args, env=None, cwd=None):
    p = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", *map(str, args)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, cwd=cwd or REPO, env=env)
    return p


def _result(p):
    out, err = p.communicate(timeout=600)
    return p.returncode, out, err


def _project(tmp_path):
    """A folder laid out as the checkout (systems/ beside fmus/), with no FMU built."""
    (tmp_path / "systems").mkdir()
    shutil.copy(REPO / "systems" / "paper_1dof.yaml", tmp_path / "systems")
    return tmp_path / "systems" / "paper_1dof.yaml"


def test_a_shipped_fmu_is_built_on_first_use_and_only_then(tmp_path, fmus):
    """The run builds SineWave, Buoy1DoF and LinearGenerator into tmp/fmus (said on stderr), and its results equal a
    run of the FMUs `make build` made; the second run builds nothing."""
    system = _project(tmp_path)
    code, out, err = _result(_orchestrator("run", system, "--stop-time", "0.5", "--out", tmp_path / "first"))
    assert code == 0, err
    assert {p.name for p in (tmp_path / "fmus").glob("*.fmu")} == {"SineWave.fmu", "Buoy1DoF.fmu",
                                                                   "LinearGenerator.fmu"}
    assert err.count("is not built yet: building it now") == 3 and "[1/1] built" in err
    code, out, err = _result(_orchestrator("run", REPO / "systems" / "paper_1dof.yaml", "--stop-time", "0.5", "--out",
                                           tmp_path / "built"))
    assert code == 0, err
    assert (tmp_path / "first" / "results.csv").read_bytes() == (tmp_path / "built" / "results.csv").read_bytes()
    code, out, err = _result(_orchestrator("run", system, "--stop-time", "0.5", "--out", tmp_path / "second"))
    assert code == 0 and "building" not in err, err


def test_runs_started_together_build_each_fmu_once(tmp_path):
    system = _project(tmp_path)
    runs = [_orchestrator("run", system, "--stop-time", "0.2", "--out", tmp_path / ("run%d" % k)) for k in range(3)]
    results = [_result(p) for p in runs]
    assert all(code == 0 for code, _, _ in results), [err for _, _, err in results]
    told = "".join(err for _, _, err in results)
    assert told.count("SineWave.fmu is not built yet") == 1 and told.count("Buoy1DoF.fmu is not built yet") == 1


def test_a_failed_first_use_build_is_the_runs_one_line_error(tmp_path):
    """The C FMUs on first use without a C compiler on PATH: exit 2, one line naming the system file's entry, the
    FMU and the build's own error (its fix), nothing written into the run's folder."""
    system = _project(tmp_path)
    env = dict(os.environ, PATH=str(tmp_path / "no-compiler"))
    code, out, err = _result(_orchestrator("run", system, "--fmus", "c", "--stop-time", "0.2", "--out",
                                           tmp_path / "out", env=env))
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    assert code == 2 and len(errors) == 1, err
    assert errors[0].startswith("error: %s:" % system) and ".fmu: SineWave.fmu is built on first use" in errors[0]
    assert "no C compiler on PATH" in errors[0]
    assert not (tmp_path / "out" / "results.csv").exists()


def test_a_mistyped_fmu_path_builds_nothing(tmp_path):
    """A path that ends in fmus/SineWave.fmu but is in no project (no systems/ beside its fmus/; the fuzz found
    ':/…/fmus/SineWave.fmu') is a file not found, and nothing is written beside the system file."""
    import yaml
    doc = yaml.safe_load((REPO / "systems" / "paper_1dof.yaml").read_text())
    for component in doc["components"].values():
        component["fmu"] = str(REPO / "fmus" / Path(component["fmu"]).name)
    doc["components"]["wave"]["fmu"] = ":" + doc["components"]["wave"]["fmu"]
    system = tmp_path / "typo.yaml"
    system.write_text(yaml.safe_dump(doc))
    code, out, err = _result(_orchestrator("validate", system))
    assert code == 2 and "components.wave.fmu: FMU file" in err and "not found" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["typo.yaml"]
