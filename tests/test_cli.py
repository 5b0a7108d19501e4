"""The CLI end to end, as a user runs it."""
import csv
import json
import math
import subprocess
import sys

import pytest
from conftest import REPO, run_cli
from helpers import read_csv


@pytest.mark.parametrize("system", sorted(p.name for p in (REPO / "systems").glob("*.yaml")))
def test_shipped_systems_validate(fmus, system):
    code, out, err = run_cli("validate", REPO / "systems" / system)
    assert code == 0, err
    assert "OK" in out


def test_run_prints_summary_and_writes_files(fmus, tmp_path):
    code, out, err = run_cli("run", REPO / "systems" / "paper_1dof.yaml", "--stop-time", "3", "--out", tmp_path,
                             "--set", "wave.H=1.0")
    assert code == 0, err
    assert "complete at t = 3 s" in out and "mean power" in out and "[1.5, 3] s" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["start_values"]["wave"]["H"] == 1.0 and summary["macro_steps"] == 3000
    data, header = read_csv(tmp_path / "results.csv")
    assert len(data["time"]) == 301 and all("[" in h for h in header)


def _independent_mean_power(H, T, R_load, t0, t1, dt=1e-4):
    """Mean load power of the one-way 1-DoF system, without the project's code.

    z(t) from the closed form; the coil current by RK4 on L di/dt = N B(z) l v - (R + R_load) i.
    """
    m, k, N, length, R, L, B0, a = 250.0, 1e4, 200.0, 0.4823, 0.045, 0.48, 0.75, 0.75 / 4
    F0, w, wn = 1030 * 9.81 * H ** 2 / 8, 2 * math.pi / T, math.sqrt(1e4 / 250.0)
    amp = F0 / (k - m * w * w)

    def di(t, i):
        z = amp * (math.sin(w * t) - w / wn * math.sin(wn * t))
        v = amp * (w * math.cos(w * t) - w * math.cos(wn * t))
        return (N * (B0 - a * z * z) * length * v - (R + R_load) * i) / L

    i, t, energy = 0.0, 0.0, 0.0
    while t < t1 - 1e-12:
        k1 = di(t, i)
        k2 = di(t + dt / 2, i + dt / 2 * k1)
        k3 = di(t + dt / 2, i + dt / 2 * k2)
        k4 = di(t + dt, i + dt * k3)
        i_new = i + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if t >= t0 - 1e-12:
            energy += R_load * 0.5 * (i * i + i_new * i_new) * dt
        i, t = i_new, t + dt
    return energy / (t1 - t0)


def test_paper_cli_on_a_short_grid(fmus, tmp_path, measured):
    out = tmp_path / "paper"
    code, stdout, err = run_cli("paper", "--out", out, "--stop-time", "12", "--heights", "0.25", "1.75", "1.75",
                                "--periods", "1.5", "3.5", "--workers", "2")
    assert code == 0, err
    for name in ("fig8_displacement_H0.25m.png", "fig9_displacement_H1.75m.png", "table4_mean_power.png",
                 "table4_mean_power.csv", "table4_mean_power.md", "report.md"):
        assert (out / name).stat().st_size > 100, name
    report = (out / "report.md").read_text()
    assert "Averaging window of the mean power: [6, 12] s." in report and "## Assumptions" in report
    assert "The wave's phase at t = 0" in report and "Table 4 two-way" in report
    rows = list(csv.DictReader(open(out / "table4_mean_power.csv")))
    # 2 heights (1.75 given twice: one cell) x 2 periods x (1-DoF at 3 phases + 2-DoF, one-way; both two-way;
    # the BEM model two-way)
    assert len(rows) == 2 * 2 * 7
    summaries = json.loads((out / "summary.json").read_text())
    assert len({x["run_dir"] for x in summaries}) == 28   # a folder of its own for every run
    cases = list(csv.DictReader(open(out / "cases.csv")))
    assert len(cases) == 28 and {c["status"] for c in cases} == {"ok"}
    for row in rows:
        s = next(x for x in summaries if x["model"] == row["model"] and x["H"] == float(row["H [m]"])
                 and x["T"] == float(row["T [s]"]) and x["coupling"] == row["coupling"]
                 and abs(x["phase"] - float(row["phase [rad]"])) < 1e-5)
        assert float(row["mean power [W]"]) == pytest.approx(s["mean_power_W"], rel=1e-5)
        if row["coupling"] == "two-way":   # fed back, the load gets no more than the wave gives
            assert float(row["load energy [J]"]) < float(row["wave work on the buoy [J]"])
    # the 1-DoF Table 4 value against an independent implementation
    one = next(x for x in summaries if x["model"] == "1-DoF" and x["H"] == 1.75 and x["T"] == 3.5
               and x["coupling"] == "one-way" and x["phase"] == 0.0)
    assert one["R_load"] == 1.317
    independent = _independent_mean_power(1.75, 3.5, 1.317, 6.0, 12.0)
    measured("table4-independent", abs(one["mean_power_W"] / independent - 1), "", 1e-3)
    assert one["mean_power_W"] == pytest.approx(independent, rel=1e-3)
    # small waves: 2-DoF and 1-DoF agree (the centrifugal term is negligible)
    small = [x["mean_power_W"] for x in summaries if x["H"] == 0.25 and x["T"] == 3.5 and x["phase"] == 0.0
             and x["coupling"] == "one-way"]
    assert len(small) == 2 and small[0] == pytest.approx(small[1], rel=1e-2)
    # the BEM runs against the frequency domain (the report's ladder, last row): in small waves the generator's
    # flux is B0 (B0 - a z^2 within 0.2 %), so the linearized model holds; the free motion has died out by 6 s
    from orchestrator.studies.paper_hydro import Ladder, heave_amplitude
    ladder = Ladder(fmus, REPO / "build" / "hydro" / "paper_cylinder.nc")
    assert "## The paper's model against BEM hydrodynamics" in report and (out / "paper_vs_bem.png").is_file()
    for T in (1.5, 3.5):
        bem = next(x for x in summaries if x["model"] == "BEM" and x["H"] == 0.25 and x["T"] == T)
        assert heave_amplitude(bem) == pytest.approx(ladder.steps(0.25, T, bem["R_load"])[-1][1], rel=2e-2)


def test_fmpy_cli_runs_each_fmu_alone(fmus, tmp_path):
    """The README's fmpy commands work."""
    out = tmp_path / "b.csv"
    fmpy = __import__("pathlib").Path(sys.executable).parent / "fmpy"
    p = subprocess.run([str(fmpy), "simulate", str(fmus / "Buoy1DoF.fmu"), "--start-values", "z0", "0.5",
                        "--stop-time", "2", "--output-interval", "0.01", "--output-file", str(out)],
                       capture_output=True, text=True, cwd=REPO)
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader(open(out)))
    z = float(rows[-1]["z"])
    assert z == pytest.approx(0.5 * math.cos(math.sqrt(40.0) * 2.0), abs=1e-8)


def test_progress_lines_on_a_long_run(fmus, tmp_path):
    """Without --quiet a run longer than 2 s of wall time reports its progress on stderr."""
    import re
    code, out, err = run_cli("run", REPO / "systems" / "paper_2dof.yaml", "--stop-time", "60", "--out", tmp_path)
    assert code == 0, err
    lines = [line for line in err.splitlines() if line.strip().startswith("t = ")]
    assert lines, err
    m = re.match(r"\s*t = ([\d.]+) / 60.00 s \(\s*(\d+)%\), ([\d.]+) s elapsed, about (\d+) s left", lines[0])
    assert m, lines[0]
    t, percent = float(m.group(1)), int(m.group(2))
    assert 0 < t < 60 and percent == round(100 * t / 60) and float(m.group(3)) >= 2.0


def test_record_interval_overrides_the_files(tmp_path):
    """--record-interval S: a step the file's record.interval is no multiple of runs with rows every S; without it the
    refusal names the option."""
    from helpers import read_csv
    system = REPO / "systems" / "paper_1dof.yaml"
    code, _, err = run_cli("run", system, "--step-size", "0.003", "--stop-time", "3", "--out", tmp_path / "a")
    assert code == 2 and "--record-interval" in err
    code, _, err = run_cli("run", system, "--step-size", "0.003", "--record-interval", "0.03", "--stop-time", "3",
                           "--out", tmp_path / "b")
    assert code == 0, err
    data, _ = read_csv(tmp_path / "b" / "results.csv")
    assert len(data["time"]) == 101 and abs(data["time"][1] - 0.03) < 1e-12
    code, _, err = run_cli("run", system, "--record-interval", "0.0005", "--out", tmp_path / "c")
    assert code == 2 and "--record-interval" in err and "shorter than the step" in err
