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

from ..errors import UserError

LOCK = ".lock"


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
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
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


def write_atomic(path, text):
    """Write a text file whole or not at all: a temporary file, synced, then renamed over path."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "w") as f:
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


def truncate_to_whole_rows(path):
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
