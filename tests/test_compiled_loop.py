"""The compiled step loop (issue 27, orchestrator/cosim/loop.c) against the Python kernel on the same FMUs: the same
results.csv, byte for byte, for every shipped system and for the kernel's options (Jacobi, zero-order hold, no
feedthrough correction, events split off, FMI 3.0, a run stopped and resumed), and the same failure where a run
fails; what it cannot run goes to the Python kernel, and summary.json says which loop ran."""
import json
import math
import os
import signal
import time
from pathlib import Path

import pytest
from conftest import REPO, run_cli

import orchestrator
from orchestrator.cosim.system import load_system

SYSTEMS = sorted(p.stem for p in (REPO / "systems").glob("*.yaml"))
STOP = 10.0  # s of each shipped system: every FMU past its start, the regular waves past a period


def _both(system, tmp_path, **options):
    """(results.csv bytes, summary) of the Python kernel and of the compiled loop on one loaded system."""
    out = {}
    for kernel in ("python", "compiled"):
        result = orchestrator.simulate(system, out=tmp_path / kernel, progress=False, kernel=kernel, **options)
        out[kernel] = ((tmp_path / kernel / "results.csv").read_bytes(), result.summary)
    return out["python"], out["compiled"]


@pytest.mark.parametrize("name", SYSTEMS)
def test_every_shipped_system_gives_the_same_results_in_both_loops(cfmus, tmp_path, name):
    """10 s of every shipped system on the C FMUs: results.csv identical, byte for byte; the summary's figures too
    (all but the wall times); summary.json says "compiled" and "python"."""
    system = load_system(REPO / "systems" / ("%s.yaml" % name), fmu_dir="c",
                         stop_time=min(STOP, load_system(REPO / "systems" / ("%s.yaml" % name)).stop_time))
    (csv_p, sum_p), (csv_c, sum_c) = _both(system, tmp_path)
    assert sum_c["kernel"] == "compiled" and sum_p["kernel"] == "python"
    assert csv_c == csv_p
    timing = {"wall_time_s", "initialization_s", "steps_per_second", "real_time_factor", "kernel", "kernel_note"}
    assert {k: v for k, v in sum_c.items() if k not in timing} == {k: v for k, v in sum_p.items() if k not in timing}


@pytest.mark.parametrize("name", ["rm3_regular", "paper_2dof"])
def test_the_python_fmus_give_the_same_results_in_both_loops(fmus, tmp_path, name):
    """The loop calls any FMU's function pointers: our Python FMUs (pythonfmu's C layer) too."""
    system = load_system(REPO / "systems" / ("%s.yaml" % name), stop_time=5.0)
    (csv_p, _), (csv_c, sum_c) = _both(system, tmp_path)
    assert sum_c["kernel"] == "compiled" and csv_c == csv_p


@pytest.mark.parametrize("options", [
    {"algorithm": "gauss-seidel"},
    {"algorithm": "jacobi"},
    {"algorithm": "gauss-seidel", "input_approximation": "zoh"},
    {"algorithm": "jacobi", "feedthrough": "none"},
], ids=["gauss-seidel", "jacobi", "zoh", "jacobi-no-feedthrough"])
def test_steps_split_at_stop_contacts_give_the_same_results(cfmus, tmp_path, options):
    """The two-way coupled buoy in a wave that drives it into its stops (H 4.5 m, T 3.5 s): the compiled loop puts
    each step with a contact back and the Python kernel splits it there (both loops: the same split steps, the
    same rows), in either order and with the kernel's options."""
    system = load_system(REPO / "systems" / "coupled_1dof.yaml", {"wave.H": 4.5, "wave.T": 3.5}, fmu_dir="c",
                         stop_time=12.0, **options)
    (csv_p, sum_p), (csv_c, sum_c) = _both(system, tmp_path)
    assert sum_c["kernel"] == "compiled" and sum_c["events"]["steps_split"] >= 4
    assert sum_c["events"] == sum_p["events"] and sum_c["stop_contacts"] == sum_p["stop_contacts"]
    assert csv_c == csv_p


def test_fmi3_fmus_give_the_same_results_in_both_loops(cfmus3, write_system, tmp_path):
    """FMI 3.0 (fmi3SetFloat64, fmi3DoStep, fmi3GetFloat64, fmi3GetInt32 and their FMU states): the C FMUs of
    fmus/c/fmi3 in the stop-contact case."""
    text = (REPO / "systems" / "coupled_1dof.yaml").read_text().replace("../fmus/", "{fmus}/")
    path = write_system(text.replace("{fmus}", str(cfmus3)))
    system = load_system(path, {"wave.H": 4.5, "wave.T": 3.5}, stop_time=8.0)
    (csv_p, _), (csv_c, sum_c) = _both(system, tmp_path)
    assert sum_c["kernel"] == "compiled" and sum_c["events"]["steps_split"] >= 2 and csv_c == csv_p


def test_a_run_that_diverges_fails_the_same_way_in_both_loops(cfmus, tmp_path):
    """RM3 with an unstable PTO spring (k = -1e7 N/m) grows without bound: both loops stop at the same step with the
    same message, and keep the same rows."""
    system = load_system(REPO / "systems" / "rm3_regular.yaml", {"pto.k": -1e7}, fmu_dir="c", stop_time=200.0)
    errors = {}
    for kernel in ("python", "compiled"):
        with pytest.raises(orchestrator.RunError) as stopped:
            orchestrator.simulate(system, out=tmp_path / kernel, progress=False, kernel=kernel)
        errors[kernel] = str(stopped.value)
    assert "diverged" in errors["compiled"] and errors["compiled"] == errors["python"]
    assert (tmp_path / "compiled" / "results.csv").read_bytes() == (tmp_path / "python" / "results.csv").read_bytes()


def test_what_the_compiled_loop_cannot_run_goes_to_the_python_kernel(cfmus, tmp_path):
    """Iterative coupling: "auto" runs the Python kernel and says why; "compiled" refuses in one line."""
    system = load_system(REPO / "systems" / "coupled_1dof.yaml", fmu_dir="c", stop_time=1.0, coupling="iterative")
    result = orchestrator.simulate(system, progress=False)
    assert result.summary["kernel"] == "python" and "iterative coupling" in result.summary["kernel_note"]
    with pytest.raises(orchestrator.UserError, match="the compiled loop cannot run coupled_1dof: iterative"):
        orchestrator.simulate(system, progress=False, kernel="compiled")
    code, _, err = run_cli("run", REPO / "systems" / "paper_1dof.yaml", "--kernel", "fast", "--out", tmp_path / "x")
    assert code == 2 and "--kernel" in err


def test_a_compiled_run_stopped_and_resumed_by_either_loop_gives_the_same_results(cfmus, tmp_path, monkeypatch):
    """A compiled run stopped by SIGINT at a checkpoint, resumed by the Python kernel and by the compiled loop: both
    equal the run never stopped (the checkpoint holds the same master state whichever loop wrote it). The SIGINT
    comes from inside the run, once the loop has passed 60 s of the 200 (a timer raced the run, which now takes a
    fraction of a second)."""
    from orchestrator.cosim import compiled

    system = load_system(REPO / "systems" / "coupled_1dof.yaml", {"wave.H": 4.5, "wave.T": 3.5}, fmu_dir="c",
                         stop_time=200.0)
    whole = orchestrator.simulate(system, out=tmp_path / "whole", progress=False)
    assert whole.summary["kernel"] == "compiled"
    run = compiled.CompiledLoop.run

    def run_then_interrupt(self, until):
        code = run(self, until)
        if self.step * system.step_size > 60.0 and not getattr(self, "interrupted", False):
            self.interrupted = True
            os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C would, between two chunks of the loop
        return code

    monkeypatch.setattr(compiled.CompiledLoop, "run", run_then_interrupt)
    for kernel in ("python", "compiled"):
        folder = tmp_path / kernel
        with pytest.raises(orchestrator.Interrupted):
            orchestrator.simulate(system, out=folder, progress=False, checkpoint_every=5.0, handle_signals=True)
        at = json.loads((folder / "checkpoint.json").read_text())["time"]
        assert 60.0 <= at < 200.0
        with monkeypatch.context() as plain:
            plain.setattr(compiled.CompiledLoop, "run", run)
            resumed = orchestrator.resume(folder, progress=False, kernel=kernel)
        assert resumed.summary["kernel"] == kernel and resumed.summary["resumed_at_s"] == at
        assert (folder / "results.csv").read_bytes() == (tmp_path / "whole" / "results.csv").read_bytes()


def test_studies_take_the_compiled_loop(cfmus, tmp_path):
    """A sweep's cases (Dask workers) run in the compiled loop and say so in their summaries."""
    result = orchestrator.sweep(REPO / "systems" / "rm3_regular.yaml", {"pto.c": [1e6, 2e6]}, out=tmp_path / "s",
                                stop_time=20.0, workers=1, progress=False)
    del result
    summaries = [json.loads(p.read_text()) for p in Path(tmp_path / "s").rglob("summary.json")]
    assert len(summaries) == 2 and {s["kernel"] for s in summaries} == {"compiled"}


def test_a_signal_stops_the_compiled_loop_within_its_chunk(cfmus, tmp_path):
    """SIGINT while the compiled loop runs: the run stops at a step boundary soon after (the loop looks between
    chunks of about 0.05 s), its rows whole and its summary saying where."""
    system = load_system(REPO / "systems" / "hydro_irregular.yaml", fmu_dir="c", stop_time=36000.0)  # ~5 s of wall
    previous = signal.signal(signal.SIGALRM, lambda *_: os.kill(os.getpid(), signal.SIGINT))
    outside = signal.signal(signal.SIGINT, lambda *_: None)  # a SIGINT after the run: no KeyboardInterrupt here
    signal.setitimer(signal.ITIMER_REAL, 0.5)
    t0 = time.perf_counter()
    try:
        with pytest.raises(orchestrator.Interrupted) as stopped:
            orchestrator.simulate(system, out=tmp_path / "run", progress=False, handle_signals=True)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        signal.signal(signal.SIGINT, outside)
    assert time.perf_counter() - t0 < 3.0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["kernel"] == "compiled" and summary["signal"] == "SIGINT" and not summary["complete"]
    assert float(stopped.value.result.time[-1]) < system.stop_time


def test_the_summary_takes_blocks_of_any_length_to_the_same_bits(cfmus):
    """The summary takes its samples and rows in blocks (numpy, summed sequentially from the running totals): over
    blocks of 1, 7 and 1000 steps it gives the bits of the streaming sums written out a step at a time (the
    trapezoid of the power, the harmonic fit's sums), on random values."""
    import math

    import numpy as np

    from orchestrator.cosim.results import SummaryBuilder
    system = load_system(REPO / "systems" / "cylinder_pto_regular.yaml", fmu_dir="c")
    rng = np.random.default_rng(7)
    n = 3000
    times = system.start_time + system.step_size * np.arange(1, n + 1)
    slots = {sig: k for k, sig in enumerate([system.report["power"], system.report["displacement"]])}
    values = rng.normal(size=(n, 2)) * [1e4, 1.0]
    rows = rng.normal(size=(n, len(system.record_signals)))
    lo, hi = system.report["window"]
    integral, last, basis, sums = 0.0, None, [0.0] * 6, [[0.0] * 3 for _ in system.record_signals]
    w = 2 * math.pi / system.components["wave"].start["T"]
    for t, (p, _), row in zip(times.tolist(), values.tolist(), rows.tolist()):  # a step at a time
        if lo <= t <= hi:
            if last is not None:
                integral += 0.5 * (p + last[1]) * (t - last[0])
            last = (t, p)
            c, s = math.cos(w * t), math.sin(w * t)
            basis = [b + x for b, x in zip(basis, (1.0, c, s, c * c, s * s, c * s))]
            sums = [[a + y, b + y * c, d + y * s] for (a, b, d), y in zip(sums, row)]
    for size in (1, 7, 1000):
        summary = SummaryBuilder(system, slots)
        for k in range(0, n, size):
            summary.sample_block(times[k : k + size], values[k : k + size])
            summary.fit_block(times[k : k + size], rows[k : k + size])
        assert summary._integral == integral and summary.fit["basis"] == basis and summary.fit["signals"] == sums
        assert summary.max_abs_z == float(np.max(np.abs(values[:, 1])))


def test_the_csv_text_is_pythons_repr_on_a_million_doubles():
    """With double-conversion (libdouble-conversion-dev) the loop writes the CSV's numbers itself (shortest.cc): each
    must be Python's repr, byte for byte, for doubles of every exponent and sign (random bit patterns), the edges of
    the positional and exponent layouts, subnormals, zeros, infinities and NaN. Without it the loop calls repr's own
    C function and this test has nothing to check."""
    import ctypes

    import numpy as np

    from orchestrator.cosim import compiled
    lib = compiled.library()
    assert not isinstance(lib, str), lib
    if not lib.wec_fast_repr():
        pytest.skip("the compiled loop was built without double-conversion (libdouble-conversion-dev)")
    repr_of = lib.wec_repr
    repr_of.argtypes, repr_of.restype = [ctypes.c_double, ctypes.c_char_p], ctypes.c_int
    bits = np.random.default_rng(27).integers(0, 2**64, size=1_000_000, dtype=np.uint64, endpoint=False)
    values = bits.view(np.float64).tolist()
    edges = [0.0, -0.0, 1e16, 1e15, 9999999999999998.0, 1e17, 1e-4, 1e-5, 0.00012, 5e-324, -5e-324, 2.2250738585072014e-308,
             1.7976931348623157e308, 0.1, 1 / 3, 2.0 ** 53, 123.456, -1.5e-7, 1e22, 1e23, 1e100, 1e-100, math.inf,
             -math.inf, math.nan, 100.0, 1.0, 12345678901234567890.0]
    out = ctypes.create_string_buffer(40)
    for x in edges + values + [float(k) * 10.0 ** e for k in range(1, 200) for e in range(-30, 30)]:
        n = repr_of(x, out)
        assert out.raw[:n].decode() == repr(x), (x, out.raw[:n])
