"""Output folders: taken by one run at a time, writable, and what a run leaves when it cannot finish.

A run (or a study) holds an advisory lock (fcntl.flock) on DIR/.lock for as long as it writes into
DIR; the file names the holder (process id, host, command, start time). The operating system drops
the lock when the process ends, however it ends, so a killed run never leaves the folder locked.
"""

import errno
import fcntl
import json
import os
import signal
import socket
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..errors import UserError

LOCK = ".lock"
#: what a run says of a symbolic link where it writes one of its files
LINK_REFUSED = (
    "is a symbolic link: a run writes its own files in its folder, never through a link; remove the link "
    "or give another folder"
)


def prepare(out_dir, option="--out"):
    """Create out_dir (and its parents); a folder that cannot be created or written is a UserError."""
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise UserError(out_dir, 0, option, "exists and is not a folder; give a folder") from None
    except OSError as exc:
        raise UserError(
            out_dir, 0, option, "cannot create the folder: %s; give a folder you can write to" % exc.strerror
        ) from None
    if not os.access(out_dir, os.W_OK | os.X_OK):
        raise UserError(out_dir, 0, option, "the folder is not writable; give a folder you can write to")
    return out_dir


@contextmanager
def locked(out_dir, what, option="--out"):
    """Hold DIR's lock while the block runs; a folder another process holds is refused naming it."""
    out_dir = prepare(out_dir, option)
    path = out_dir / LOCK
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise UserError(path, 0, option, LINK_REFUSED) from None
        raise UserError(
            path, 0, option, "cannot create the lock file: %s; give a folder you can write to" % exc.strerror
        ) from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise
            try:
                holder = json.loads(os.pread(fd, 4096, 0).decode() or "{}")
            except ValueError:
                holder = {}
            raise UserError(
                out_dir,
                0,
                option,
                "the folder is in use by another run (process %s on %s: %s, since %s); "
                "wait for it to end or give another folder"
                % (
                    holder.get("pid", "?"),
                    holder.get("host", "?"),
                    holder.get("command", "?"),
                    holder.get("since", "?"),
                ),
            ) from None
        holder = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "command": what,
            "since": time.strftime("%Y-%m-%d %H:%M:%S"),
        }
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(holder).encode(), 0)
        yield out_dir
    finally:
        os.close(fd)  # releases the lock


def command_line():
    return " ".join([Path(sys.argv[0]).name] + sys.argv[1:])[:200]


@contextmanager
def stop_on_signals(flag):
    """While the block runs (in the main thread), SIGINT and SIGTERM set flag['signum'] instead of
    stopping the process, so that the loop stops at a step boundary; a second one stops at once
    (KeyboardInterrupt). SIGXFSZ is ignored, so that a file-size limit is a write error, not a kill.
    Elsewhere (a worker thread) nothing is installed."""
    try:
        previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGXFSZ)}
    except ValueError:
        previous = None

    def handler(signum, frame):
        if flag.get("signum") is not None:
            raise KeyboardInterrupt
        flag["signum"] = signum

    try:
        signal.signal(signal.SIGINT, handler)
        signal.signal(signal.SIGTERM, handler)
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    except ValueError:  # not the main thread
        previous = None
    try:
        yield flag
    finally:
        if previous:
            for sig, old in previous.items():
                signal.signal(sig, old)


@contextmanager
def signals_held():
    """While the block runs (in the main thread), SIGINT and SIGTERM wait: delivered to their own handlers when the
    block ends, so that work an interrupt must not cut half-way (a Dask cluster starting its workers: half-made, it
    ends in a traceback at exit or a hang) ends first, then stops as it would have. SIGINT is blocked, not only
    caught: the processes and threads started in the block keep it blocked, so that a Ctrl-C to the process group
    reaches this process alone (which ends its workers) and not workers still importing (a traceback each).
    Elsewhere (a worker thread), or for a signal that is ignored, nothing changes."""
    held: list[int] = []
    previous = {}
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            old = signal.getsignal(sig)
            if old not in (signal.SIG_IGN, None):
                signal.signal(sig, lambda signum, frame: held.append(signum))
                previous[sig] = old
    except ValueError:  # not the main thread
        pass
    blocked = signal.SIGINT in previous and signal.SIGINT not in signal.pthread_sigmask(
        signal.SIG_BLOCK, [signal.SIGINT]
    )
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        if blocked:  # a SIGINT that came meanwhile is delivered now, to its own handler
            signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGINT])
        if held:  # one that a thread not blocking it took meanwhile
            signal.raise_signal(held[0])


def open_output(path: Any, mode: str = "w", newline: str | None = None, buffering: int = -1) -> Any:
    """A file of a run's or a study's output opened for writing ('w': created or emptied; 'r+': as it is) without
    following a symbolic link there (UserError naming it)."""
    flags = (os.O_WRONLY | os.O_CREAT | os.O_TRUNC) if mode == "w" else os.O_RDWR
    try:
        fd = os.open(path, flags | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise UserError(path, 0, "", LINK_REFUSED) from None
        raise
    return os.fdopen(fd, mode, buffering=buffering, newline=newline)


def write_text(path, text):
    """Write a text output file (see open_output)."""
    with open_output(path) as f:
        f.write(text)


def clear_link(path):
    """Remove a symbolic link where a library (matplotlib, netCDF) is about to write an output file, so that it
    writes a file of its own there rather than through the link."""
    path = Path(path)
    if path.is_symlink():
        path.unlink()
    return path


def write_atomic(path, text):
    """Write a text file whole or not at all: a temporary file, synced, then renamed over path (a link at path is
    replaced, never followed)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        if tmp.is_symlink() or tmp.exists():
            tmp.unlink()
        with os.fdopen(
            os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644), "w"
        ) as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError:
        try:
            tmp.unlink()
        except OSError:
            pass
        raise


def truncate_to_whole_rows(path: Any) -> int:
    """Cut a text file after its last newline (a row torn by a failed write goes); returns its new size."""
    with open(path, "rb+") as f:
        size = f.seek(0, os.SEEK_END)
        block = 1 << 16
        pos = size
        while pos > 0:
            start = max(0, pos - block)
            f.seek(start)
            chunk = f.read(pos - start)
            k = chunk.rfind(b"\n")
            if k >= 0:
                end = start + k + 1
                break
            pos = start
        else:
            end = 0
        if end != size:
            f.truncate(end)
        return end
