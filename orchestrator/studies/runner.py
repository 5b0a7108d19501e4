"""Running many independent cases: in this process (1 worker) or in worker processes."""
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor, as_completed


def _worker_context():
    """Workers forked from a clean server process that has loaded no FMU (forkserver; elsewhere spawn)."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(["orchestrator.cosim.master", "orchestrator.cosim.system"])
        return context
    return multiprocessing.get_context("spawn")


def run_cases(function, cases, workers, done=None):
    """function(case) for every case; returns (results in case order, wall time [s]).

    done(k, total, result) is called as each case finishes (k counts the finished ones)."""
    results = [None] * len(cases)
    t0 = time.perf_counter()
    if workers <= 1:
        for i, case in enumerate(cases):
            results[i] = function(case)
            if done:
                done(i + 1, len(cases), results[i])
    else:
        with ProcessPoolExecutor(max_workers=workers, mp_context=_worker_context()) as pool:
            futures = {pool.submit(function, case): i for i, case in enumerate(cases)}
            for k, future in enumerate(as_completed(futures), 1):
                i = futures[future]
                results[i] = future.result()
                if done:
                    done(k, len(cases), results[i])
    return results, time.perf_counter() - t0
