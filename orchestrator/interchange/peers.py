"""Our exported systems run in other co-simulation masters: libcosim (OSP) and fmpy's SSP runner.

Used by the tests (same results as `orchestrator run --algorithm jacobi --input-approximation zoh`)
and by benchmarks/run_benchmarks.py (wall times).
"""

import time
from pathlib import Path

NANOSECONDS = 1_000_000_000


def run_libcosim(source, stop_time, step_size, signals=(), every_step=False):
    """Run an SSP archive or an OSP folder in libcosim's fixed-step master.

    Returns ({'comp.var': [values after each step]} if every_step else final values, wall time [s]).
    """
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    step_ns = int(round(step_size * NANOSECONDS))
    source = Path(source)
    t0 = time.perf_counter()
    if source.is_dir():
        ex = CosimExecution.from_osp_config_file(str(source))
    else:
        ex = CosimExecution.from_ssp_file(str(source), step_size=step_ns)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    reads = []
    for sig in signals:
        comp, var = sig.split(".", 1)
        index = ex.slave_index_from_instance_name(comp)
        refs = {v.name.decode(): v.reference for v in ex.slave_variables(index)}
        reads.append((sig, index, refs[var]))
    n = int(round(stop_time / step_size))
    out: dict[str, list[float]] = {sig: [] for sig in signals}
    if every_step:
        for _ in range(n):
            ex.step()
            for sig, index, ref in reads:
                out[sig].append(observer.last_real_values(index, [ref])[0])
    else:
        ex.simulate_until(n * step_ns)
        out = {sig: observer.last_real_values(index, [ref])[0] for sig, index, ref in reads}
    wall = time.perf_counter() - t0
    return out, wall


def ssp_parameters(ssp):
    """The SSP's component parameter bindings as one fmpy ParameterSet ('comp.var' names)."""
    from fmpy.ssp.ssd import ParameterSet, read_ssd

    ssd = read_ssd(str(ssp))
    merged = ParameterSet(name="bindings")
    for comp in ssd.system.elements:
        for binding in comp.parameterBindings:
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    p.name = "%s.%s" % (comp.name, p.name)
                    merged.parameters.append(p)
    return merged


def run_fmpy_ssp(ssp, stop_time, step_size):
    """Run an SSP archive in fmpy.ssp.simulate_ssp; returns (structured array, wall time [s]).

    fmpy's rows carry the time at the start of each step and the values after it.
    """
    from fmpy.ssp.simulation import simulate_ssp

    t0 = time.perf_counter()
    result = simulate_ssp(str(ssp), stop_time=stop_time, step_size=step_size, parameter_set=ssp_parameters(ssp))
    return result, time.perf_counter() - t0
