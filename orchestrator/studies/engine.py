"""Many independent runs on Dask (`dask.distributed`): a local cluster of worker processes, or an
existing cluster by its scheduler address, with no change to the cases.

A case is a system file, start values for some of its variables and run options. Its key digests
everything the run depends on (the system file, the FMUs, the start values, the options), so that a
case already finished in its folder (its `case.json` holds the same key and status ok) is not run
again: a sweep that was killed is resumed by starting it again. A case that fails is recorded with
its message and the others go on; a worker that dies mid-case is replaced by its nanny and the case
is run again elsewhere (the scheduler's allowed failures, `distributed.scheduler.allowed-failures`).
"""

import hashlib
import json
import logging
import os
import re
import shutil
import sys
import tempfile
import time
import zipfile
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..cosim.outdir import signals_held, write_atomic
from ..errors import UserError
from ..progress import case_hook

LOG = logging.getLogger(__name__)

#: seconds to wait for a scheduler given by its address
CONNECT_TIMEOUT = 10.0
CLOSE_TIMEOUT = 3.0  # s to close a local cluster (a study stopped by a signal exits within a few seconds)
#: the record a finished case leaves in its folder
CASE_FILE = "case.json"


@dataclass
class Case:
    """One run: the system file, start values ('component.variable' -> value), run options and its folder."""

    system: str
    parameters: dict
    out: str
    stop_time: float | None = None  # s; None: the system file's
    step_size: float | None = None  # s
    window: tuple | None = None  # s, the averaging window of the mean power; None: the system file's
    fmu_dir: str | None = None
    key: str = ""
    labels: dict = field(default_factory=dict)  # the study's own columns (model, coupling, seed...)


#: digests by (path, size, modification time): of files, of FMUs
_FILE_DIGESTS: dict = {}
_FMU_DIGESTS: dict = {}


def file_digest(path):
    """SHA-256 of a file's bytes (cached by path, size and modification time)."""
    st = os.stat(path)
    token = (str(path), st.st_size, st.st_mtime_ns)
    if token not in _FILE_DIGESTS:
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
        _FILE_DIGESTS[token] = h.hexdigest()
    return _FILE_DIGESTS[token]


_BUILD_STAMP = re.compile(rb'\s(guid|instantiationToken|generationDateAndTime)="[^"]*"')


def fmu_digest(path):
    """SHA-256 of what an FMU is: its members' names and contents, without the zip's timestamps
    and the stamps a build writes into modelDescription.xml (GUID, date), so that rebuilding the
    same FMU keeps its cases' keys. A folder or a file that is not a zip falls back to its bytes."""
    st = os.stat(path)
    token = (str(path), st.st_size, st.st_mtime_ns)
    if token not in _FMU_DIGESTS:
        try:
            with zipfile.ZipFile(path) as z:
                h = hashlib.sha256()
                for info in sorted(z.infolist(), key=lambda i: i.filename):
                    data = z.read(info)
                    if info.filename == "modelDescription.xml":
                        data = _BUILD_STAMP.sub(b"", data)
                    h.update(info.filename.encode() + b"\0" + hashlib.sha256(data).digest())
                _FMU_DIGESTS[token] = h.hexdigest()
        except (zipfile.BadZipFile, IsADirectoryError):
            _FMU_DIGESTS[token] = file_digest(path)
    return _FMU_DIGESTS[token]


def assign_keys(cases):
    """Give every case its key: the digest of the system file, its FMUs, the start values and the options."""
    from ..cosim.system import load_system

    fmus = {}
    for case in cases:
        where = (case.system, case.fmu_dir)
        if where not in fmus:
            system = load_system(case.system, fmu_dir=case.fmu_dir)
            fmus[where] = {name: fmu_digest(c.fmu) for name, c in system.components.items()}
        text = json.dumps(
            {
                "system": file_digest(case.system),
                "fmus": fmus[where],
                "parameters": sorted((k, repr(v)) for k, v in case.parameters.items()),
                "options": [
                    repr(case.stop_time),
                    repr(case.step_size),
                    repr(tuple(case.window) if case.window else None),
                ],
            },
            sort_keys=True,
        )
        case.key = hashlib.sha256(text.encode()).hexdigest()[:16]
    return cases


#: the summary figures studies collect: a reused record's must be numbers
FIGURES = ("mean_power_W", "max_abs_displacement_m", "stop_contacts")


def run_case(case):
    """Run one case (in a worker) into its folder; returns its record: key, status ('ok' or 'failed'),
    error, the run's summary. The record is also written to the folder's case.json."""
    from ..cosim.runner import run_system
    from ..cosim.system import load_system
    from ..errors import RunError

    out = Path(case.out)
    record = {"key": case.key, "status": "failed", "error": None, "summary": None, "run_dir": str(out)}
    try:
        system = load_system(
            case.system, case.parameters, fmu_dir=case.fmu_dir, stop_time=case.stop_time, step_size=case.step_size
        )
        if case.window:  # the study's own window, as it is
            system.report["window"] = tuple(case.window)
            system.report.pop("periods", None)
        summary = run_system(system, out, warn=lambda message: None)
        record.update(status="ok", summary=summary)
    except (UserError, RunError) as exc:
        record["error"] = " ".join(str(exc).split())
        summary_file = out / "summary.json"
        if summary_file.is_file():
            record["summary"] = json.loads(summary_file.read_text())
    except Exception as exc:  # an FMU that failed in a way the master does not know: recorded, not raised
        record["error"] = "%s: %s" % (type(exc).__name__, " ".join(str(exc).split()))
    out.mkdir(parents=True, exist_ok=True)
    write_atomic(out / CASE_FILE, json.dumps(record, indent=1) + "\n")
    return record


def finished_record(case):
    """The record of a case that already finished ok in its folder with the same key, else None (the case runs
    again): a record that is not one (a list, null, a string), or whose summary is not the run's own summary.json
    (edited, or its run gone), or whose figures are not numbers (true for a power), is not trusted. Its run_dir
    is the folder it is in now (a study folder may have moved)."""
    folder = Path(case.out)
    try:
        record = json.loads((folder / CASE_FILE).read_text())
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if not (isinstance(record, dict) and record.get("key") == case.key and record.get("status") == "ok"):
        return None
    same = json.dumps(record.get("summary"), sort_keys=True) == json.dumps(summary, sort_keys=True)  # NaN == NaN
    if not (isinstance(summary, dict) and same and summary.get("complete") is True):
        return None
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) for k, v in summary.items() if k in FIGURES):
        return None
    return {**record, "run_dir": str(folder)}


#: the Dask configuration key that asks for Dask's own log lines of a local cluster (they are kept out by default):
#: dask.config.set({"wec-fmu.dask-logs": True}), or DASK_WEC_FMU__DASK_LOGS=True in the environment
DASK_LOGS = "wec-fmu.dask-logs"


def _dask_logs_asked() -> bool:
    import dask

    return bool(dask.config.get(DASK_LOGS, False))


def scheduler_address(text: str) -> str:
    """A Dask scheduler's address as `--scheduler` takes it, tcp://HOST:PORT (or HOST:PORT), checked: the port a whole
    number from 1 to 65535; TLS (certificates), UCX and the rest are refused in one line."""
    scheme, _, rest = text.rpartition("://") if "://" in text else ("tcp", "", text)
    host, _, port = rest.rpartition(":")
    if (
        scheme != "tcp"
        or not host
        or "/" in rest
        or not (port.isdigit() and len(port) <= 5 and 1 <= int(port) <= 65535)
    ):
        raise UserError(
            "--scheduler",
            0,
            text,
            "expected a Dask scheduler's address tcp://HOST:PORT (a port from 1 to 65535); TLS, UCX and other "
            "protocols are not supported",
        )
    return "tcp://%s:%d" % (host, int(port))


@contextmanager
def dask_client(workers=None, scheduler=None):
    """A Dask client: on a new local cluster of `workers` processes (default: the cores), one thread each, or
    on the cluster whose scheduler is at `scheduler` (tcp://HOST:PORT)."""
    from dask.distributed import Client

    if scheduler:
        scheduler = scheduler_address(scheduler)
        try:
            client: Any = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as exc:
            raise UserError(
                "--scheduler",
                0,
                scheduler,
                "cannot reach a Dask scheduler there within %g s (%s): "
                "start one (`dask scheduler`, and workers with `dask worker ADDRESS`) or leave out "
                "--scheduler to run on a local cluster"
                % (CONNECT_TIMEOUT, " ".join(str(exc).split()) or type(exc).__name__),
            ) from None
        try:
            yield client
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise UserError("--workers", 0, "", "%d workers: give 1 or more" % n)
    scratch = tempfile.mkdtemp(prefix="wec-fmu-workers-")  # the workers' temporary folder (their unpacked FMUs)
    dask_log = logging.getLogger("distributed")
    level = dask_log.level
    quiet = not _dask_logs_asked()
    if quiet:  # Dask's own lines (workers starting, connections) kept out of the user's log: warnings only
        dask_log.setLevel(logging.WARNING)
    cluster: Any = None
    client = None
    try:
        with signals_held():  # an interrupt while the workers start would leave the cluster half-made
            cluster = local_cluster(n, scratch)
            client = Client(cluster)
        yield client
    except (KeyboardInterrupt, SystemExit):  # stopped by a signal: end the workers now, mid-case or not
        dask_log.setLevel(logging.CRITICAL)  # (Dask's complaints about the cases it loses are no news then)
        _end_worker_processes()
        raise
    finally:
        try:
            for part in (client, cluster):
                if part is not None:
                    part.close(timeout=CLOSE_TIMEOUT)
        except (TimeoutError, OSError) as exc:  # the workers are ended with this process all the same
            LOG.warning("the local Dask cluster did not close within %g s: %s", CLOSE_TIMEOUT, exc)
        shutil.rmtree(scratch, ignore_errors=True)  # what a worker stopped mid-case left behind goes too
        if quiet:
            dask_log.setLevel(level)


def _end_worker_processes(grace=1.0):
    """Terminate this process's children (the local cluster's nannies and workers), killing those still there
    after `grace` seconds: a worker inside an FMU's doStep would not stop sooner."""
    import psutil

    def ours(child):  # multiprocessing's resource tracker ends by itself, and complains when ended
        try:
            return "resource_tracker" not in " ".join(child.cmdline())
        except psutil.Error:
            return False

    children = [child for child in psutil.Process().children(recursive=True) if ours(child)]
    for child in children:
        try:
            child.terminate()
        except psutil.Error:
            pass
    _, alive = psutil.wait_procs(children, timeout=grace)
    for child in alive:
        try:
            child.kill()
        except psutil.Error:
            pass


#: Dask settings of a local cluster's workers: Dask's statistical profiler (every 10 ms) and the event loop's 20 ms
#: tick take the GIL from the running case, which made a case 10 % slower in a worker than alone
#: (`make bench` (c)); for a cluster of your own (--scheduler) set them in its workers' Dask configuration.
WORKER_SETTINGS = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1000ms",
    "distributed.admin.system-monitor.interval": "2000ms",
}


#: why a study started from a script without a main guard cannot start its workers, and the fix
MAIN_GUARD = (
    "the study's worker processes import this script again and would start the study again: put the call under "
    '`if __name__ == "__main__":` (as multiprocessing asks of any script that starts processes)'
)


def local_cluster(n, scratch=None):
    """A local Dask cluster of n worker processes of one thread each, with WORKER_SETTINGS (the nannies hand
    this process's Dask configuration to the workers); no dashboard (the scheduler's HTTP endpoints on a
    free port rather than a warning that 8787 is taken); the workers' temporary folder and Dask's scratch space (its
    workers' folders and locks) in scratch if given."""
    import dask
    from dask.distributed import LocalCluster

    main = sys.modules.get("__main__")
    script = getattr(main, "__file__", None)
    if getattr(main, "__name__", "") == "__mp_main__":  # a worker process importing the user's script again
        raise UserError(script or "<script>", 0, "", MAIN_GUARD)
    settings = dict(WORKER_SETTINGS)
    if scratch:
        settings["temporary-directory"] = str(scratch)
    if not _dask_logs_asked():  # the workers' own lines kept out too (their logging set at start)
        settings["distributed.worker.preload"] = ["orchestrator.studies.dask_quiet"]
    with dask.config.set(settings):
        try:
            return LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                scheduler_kwargs={"dashboard_address": ":0"},
                silence_logs=logging.ERROR,
                **({"env": {"TMPDIR": str(scratch)}} if scratch else {}),
            )
        except RuntimeError as exc:
            if script and "failed to start" in str(exc):  # most likely the workers ran into the study again
                raise UserError(script, 0, "", MAIN_GUARD) from None
            raise


def describe(client):
    """'N workers (local cluster)' or 'N workers at ADDRESS'."""
    info = client.scheduler_info()
    n = len(info.get("workers", {}))
    return "%d worker%s at %s" % (n, "s" if n != 1 else "", info.get("address", "?"))


def run_cases(cases, function=run_case, workers=None, scheduler=None, done=None, log=LOG.info):
    """Run the cases on Dask; returns (records in case order, facts: wall time [s], cases run, reused).

    Cases that finished before (same key, status ok) are not run again. done(record, case) is called in this
    process as each case finishes (and for each reused case first), so that the caller can write its table as
    it goes; a KeyboardInterrupt cancels what is left and propagates."""
    from dask.distributed import as_completed

    records: list[Any] = [None] * len(cases)
    pending = []
    for i, case in enumerate(cases):
        previous = finished_record(case)
        if previous is not None:
            records[i] = previous
            if done:
                done(previous, case)
        else:
            pending.append(i)
    reused = len(cases) - len(pending)
    hook = case_hook.get()  # the API's progress bar, if any
    if hook:
        hook(reused, len(cases))
    if reused:
        log("  %d of %d cases already finished in their folders: not run again" % (reused, len(cases)))
    t0 = time.perf_counter()
    if pending:
        with dask_client(workers, scheduler) as client:
            log("  %d cases on %s" % (len(pending), describe(client)))
            futures = {
                client.submit(function, cases[i], pure=False, key="wec-case-%s-%d" % (cases[i].key, i)): i
                for i in pending
            }
            try:
                for k, future in enumerate(as_completed(futures), 1):
                    i = futures[future]
                    try:
                        records[i] = future.result()
                    except Exception as exc:  # the worker died too often, or the task could not run at all
                        records[i] = {
                            "key": cases[i].key,
                            "status": "failed",
                            "summary": None,
                            "run_dir": cases[i].out,
                            "error": "%s: %s" % (type(exc).__name__, " ".join(str(exc).split())),
                        }
                    if done:
                        done(records[i], cases[i])
                    if hook:
                        hook(k + reused, len(cases))
                    elapsed = time.perf_counter() - t0
                    log(
                        "  [%d/%d] %s %s (%.1f s elapsed, about %.0f s left)"
                        % (
                            k + reused,
                            len(cases),
                            _label(cases[i]),
                            records[i]["status"] if records[i]["status"] != "ok" else "done",
                            elapsed,
                            elapsed / k * (len(pending) - k),
                        )
                    )
            except BaseException:
                client.cancel(list(futures))
                raise
    return records, {"wall_time_s": time.perf_counter() - t0, "cases_run": len(pending), "cases_reused": reused}


def _label(case):
    """The case in a progress line: its study's labels, or else its start values."""
    return ", ".join(
        "%s = %s" % (k, "%.6g" % v if isinstance(v, float) else v) for k, v in (case.labels or case.parameters).items()
    )
