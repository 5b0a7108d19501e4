"""Zip archives from users (FMUs, SSP files), read within bounds.

Sizes are checked from the archive's directory before anything is read, and members are extracted by
streaming with the declared size as a hard limit (zipfile stops a member at its declared size and checks
its CRC), so a 5 GiB member of zeros costs nothing but a refusal. Member names that would land outside
the target (absolute, `..`, drive letters), symbolic links and duplicate names are refused.
"""

import os
import re
import shutil
import stat
import tempfile
import zipfile
from pathlib import Path, PurePosixPath

from .errors import UserError

MAX_XML = 64 * 1024 * 1024  # bytes: a modelDescription.xml, an SSD, SSV or SSM read into memory
MAX_MEMBER = 2 * 1024 * 1024 * 1024  # bytes: one extracted member
MAX_TOTAL = 4 * 1024 * 1024 * 1024  # bytes: everything extracted from one archive
MAX_MEMBERS = 100_000


def open_zip(path, what="an FMU"):
    """The ZipFile of a user's archive; a file that is not one is a UserError saying what it should be."""
    path = Path(path)
    try:
        st = os.stat(path)
    except OSError as exc:
        raise UserError(path, 0, "", "cannot read it: %s" % exc.strerror) from None
    if not stat.S_ISREG(st.st_mode):
        raise UserError(path, 0, "", "not a regular file (a folder, a device or a pipe); give %s (a zip file)" % what)
    try:
        z = zipfile.ZipFile(path)
    except zipfile.BadZipFile:
        raise UserError(path, 0, "", "not a zip archive; %s is a zip file" % what) from None
    except OSError as exc:
        raise UserError(path, 0, "", "cannot read it: %s" % (exc.strerror or exc)) from None
    infos = z.infolist()
    if len(infos) > MAX_MEMBERS:
        z.close()
        raise UserError(path, 0, "", "the archive has %d members, more than the %d allowed" % (len(infos), MAX_MEMBERS))
    return z


def problem(z):
    """Why the archive's members must not be read or extracted (an unsafe name, a link or special file, a
    member too large, a name twice), or None."""
    seen = set()
    for info in z.infolist():
        why = _member_problem(info)
        if why is None and info.filename in seen:
            why = "%r appears twice" % info.filename
        if why:
            return why
        seen.add(info.filename)
    return None


def _member_problem(info):
    """Why one member must not be extracted (unsafe name, link, special file, too large), or None."""
    name = info.filename
    parts = PurePosixPath(name.replace("\\", "/")).parts
    if name.startswith(("/", "\\")) or ".." in parts or (parts and ":" in parts[0]):
        return "its name %r points outside the archive's folder" % name
    kind = stat.S_IFMT(info.external_attr >> 16)  # 0: no Unix type recorded (a plain file)
    if kind and kind not in (stat.S_IFREG, stat.S_IFDIR):
        return "%r is a symbolic link or a special file, not a plain file" % name
    if info.file_size > MAX_MEMBER:
        return "%r unpacks to %d bytes, more than the %d allowed" % (name, info.file_size, MAX_MEMBER)
    return None


def read_member(z, name, where, limit=MAX_XML):
    """A member's bytes, refused before reading when its declared size exceeds limit."""
    try:
        info = z.getinfo(name)
    except KeyError:
        raise UserError(where, 0, "", "the archive has no %s" % name) from None
    if info.file_size > limit:
        raise UserError(
            where, 0, name, "unpacks to %d bytes, more than the %d allowed for this member" % (info.file_size, limit)
        )
    try:
        with z.open(info) as f:
            return f.read()  # zipfile stops at the declared size, checked above
    except (zipfile.BadZipFile, OSError, NotImplementedError, EOFError, RuntimeError) as exc:
        raise UserError(where, 0, name, "cannot unpack it: %s" % exc) from None


#: an FMU this master unpacked: fmu_<pid>_<random> in the temporary folder (its process's pid)
_UNPACKED = re.compile(r"fmu_(\d+)_.+")
_swept = False


def remove_stale_unpacked():
    """Once a process: remove the unpacked FMUs that processes no longer alive left in the temporary folder (a run
    killed by SIGKILL cannot remove its own); a live process's, another user's and anything else are left alone."""
    global _swept
    if _swept:
        return
    _swept = True
    for entry in Path(tempfile.gettempdir()).glob("fmu_*_*"):
        m = _UNPACKED.fullmatch(entry.name)
        try:
            if not m or int(m.group(1)) == os.getpid() or entry.lstat().st_uid != os.getuid() or not entry.is_dir():
                continue
            os.kill(int(m.group(1)), 0)  # alive (or not ours to signal): kept
        except ProcessLookupError:
            shutil.rmtree(entry, ignore_errors=True)
        except (OSError, OverflowError, ValueError):
            continue


def extract(path, what="an FMU"):
    """Unpack an archive into a new temporary folder (streamed, bounded); returns the folder. On any
    failure the folder is removed and a UserError names the member."""
    with open_zip(path, what) as z:
        infos = z.infolist()
        total = sum(i.file_size for i in infos)
        if total > MAX_TOTAL:
            raise UserError(path, 0, "", "unpacks to %d bytes, more than the %d allowed" % (total, MAX_TOTAL))
        why = problem(z)
        if why:
            raise UserError(path, 0, "", "refused: %s" % why)
        remove_stale_unpacked()
        target = Path(tempfile.mkdtemp(prefix="fmu_%d_" % os.getpid()))
        try:
            for info in infos:
                dest = target.joinpath(*PurePosixPath(info.filename.replace("\\", "/")).parts)
                if info.is_dir():
                    dest.mkdir(parents=True, exist_ok=True)
                    continue
                dest.parent.mkdir(parents=True, exist_ok=True)
                with z.open(info) as src, open(dest, "wb") as out:
                    shutil.copyfileobj(src, out, 1 << 20)
        except (zipfile.BadZipFile, NotImplementedError, EOFError, RuntimeError) as exc:
            shutil.rmtree(target, ignore_errors=True)
            raise UserError(path, 0, info.filename, "cannot unpack it: %s" % exc) from None
        except OSError as exc:
            shutil.rmtree(target, ignore_errors=True)
            raise UserError(
                path,
                0,
                "",
                "cannot unpack it into %s: %s; free some space there (or set TMPDIR)"
                % (tempfile.gettempdir(), exc.strerror or exc),
            ) from None
        except BaseException:
            shutil.rmtree(target, ignore_errors=True)
            raise
    return str(target)
