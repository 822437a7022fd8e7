"""Writing output files: atomically, as JSON-safe data, and only where a file belongs.

Every file catapult_opt writes goes through `write_atomic`: a temporary file
in the same directory, flushed to the disk, then a rename, so that a reader
(or an interrupted run) never sees a half-written file and a full disk is
seen before anything is replaced.  The target must be a regular file or a
new one (never a device, a pipe or a directory), a new file gets the
permissions the umask gives (an existing one keeps its own), and every
failure is an `OutputError` naming the path.  `FileLock` keeps a second
process from writing the same file at once.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import stat
import tempfile
from pathlib import Path

from .errors import OutputError

try:
    import fcntl
except ImportError:  # not on Windows: there the lock is a no-op
    fcntl = None


def json_safe(value):
    """JSON-safe data: NaN and inf become null, numpy scalars plain numbers."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def not_a_file(path: str | Path) -> str | None:
    """Why ``path`` cannot be an output file (None if it is a regular file or a new one)."""
    path = Path(path)
    if str(path) == "" or path.name in ("", ".", ".."):
        return "not a file name"
    try:
        mode = path.stat().st_mode  # follows a symbolic link to what it names
    except FileNotFoundError:
        return None
    except NotADirectoryError:
        return "cannot be written: a part of its directory path is a file"
    except OSError as err:
        return f"cannot be examined: {err.strerror}"
    if stat.S_ISDIR(mode):
        return "is a directory; expected a file name"
    if not stat.S_ISREG(mode):
        return ("is not a regular file (a device, a pipe or a socket); outputs are written "
                "only to regular files")
    return None


def write_atomic(path: str | Path, text: str) -> None:
    """Write a file through a temporary file and a rename, so it is never half-written.

    Raises
    ------
    OutputError
        When ``path`` is not a regular file (or a new one) or cannot be written
        (no such directory, no permission, no space left, ...), naming it.
    """
    path = Path(path)
    reason = not_a_file(path)
    if reason:
        raise OutputError(path, reason)
    target = Path(os.path.realpath(path))  # write through a symbolic link, not over it
    try:
        mode = stat.S_IMODE(target.stat().st_mode)
    except FileNotFoundError:
        mode = 0o666 & ~_umask()
    except OSError as err:
        raise OutputError(path, f"cannot write it: {err.strerror}") from None
    tmp = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())  # a full disk fails here, before the old file is replaced
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except OSError as err:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise OutputError(path, f"cannot write it: {err.strerror or err}") from None
    except BaseException:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: str | Path, data: dict) -> None:
    """Write ``data`` as indented JSON, atomically."""
    write_atomic(path, json.dumps(json_safe(data), indent=2) + "\n")


class FileLock:
    """An exclusive lock on a file that other catapult_opt processes respect.

    The lock is ``.NAME.lock`` beside the file, held with ``flock`` for as long
    as the lock is open and removed when it is released; the file itself is
    replaced at every atomic write, so it cannot carry the lock.

    Parameters
    ----------
    path : path
        The file to lock.
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.lock_path = self.path.parent / f".{self.path.name}.lock"
        self._fd: int | None = None

    def acquire(self) -> None:
        """Take the lock; `OutputError` naming the file if another process holds it."""
        if fcntl is None:
            return
        while True:
            try:
                self.lock_path.parent.mkdir(parents=True, exist_ok=True)
                fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o666)
            except OSError as err:
                raise OutputError(self.path, f"cannot lock it ({self.lock_path}): "
                                  f"{err.strerror}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = os.read(fd, 32).decode("ascii", "replace").strip() or "?"
                os.close(fd)
                raise OutputError(self.path, f"another process (pid {holder}) is writing it; "
                                  "wait for it to finish, or choose another file") from None
            try:  # the holder before us may have removed the lock file as we opened it
                same = os.fstat(fd).st_ino == os.stat(self.lock_path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd

    def release(self) -> None:
        """Remove the lock file and let go of the lock."""
        if self._fd is None:
            return
        with contextlib.suppress(OSError):  # its directory may have gone or been replaced
            self.lock_path.unlink(missing_ok=True)
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> FileLock:
        self.acquire()
        return self

    def __exit__(self, *exc) -> None:
        self.release()
