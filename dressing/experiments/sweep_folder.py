"""A sweep's output folder: one sweep at a time (:func:`folder_lock`), its tables replaced together.

The lock is ``fcntl.flock`` on ``OUT/.lock``, exclusive and not waiting,
held while the sweep runs. The operating system releases it when the
process ends, however it ends (``kill -9`` too), so a lock is never stale:
the file stays, and the next sweep takes it. While held, the file holds the
holder's pid, host and start time, for the message that refuses a second
sweep; a sweep that ends empties it, so a finished folder holds no date
(the same run writes the same bytes).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import socket
import tempfile
import time
from pathlib import Path

from dressing.experiments.sweep_engines import SweepError

LOCK = ".lock"
"""The lock file's name in a sweep's output folder."""


_HELD: set[Path] = set()
"""The folders whose lock this process holds."""


@contextlib.contextmanager
def folder_lock(out: str | Path):
    """Create ``out`` if needed and hold its lock for the block.

    A block inside another of the same process and folder (``dressing
    reproduce`` holding its folder around its V-D sweep) holds it already.

    Raises
    ------
    SweepError
        If another process holds it (that run's files are left as they are).
    OSError
        If the folder or its lock file cannot be made.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    held = out.resolve()
    if held in _HELD:
        yield
        return
    descriptor = os.open(out / LOCK, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(descriptor, 512, 0).decode(errors="replace").strip() or "another process"
            raise SweepError(
                f"{out} is in use by another sweep ({holder}): wait for it to end, or give another --out"
            ) from None
        stamp = time.strftime("%Y-%m-%d %H:%M:%S")
        os.ftruncate(descriptor, 0)
        os.pwrite(descriptor, f"pid {os.getpid()} on {socket.gethostname()}, since {stamp}\n".encode(), 0)
        _HELD.add(held)
        try:
            yield
        finally:
            _HELD.discard(held)
            os.ftruncate(descriptor, 0)
    finally:
        os.close(descriptor)


def replace_together(contents: dict[Path, bytes]) -> None:
    """Write every file of ``contents`` to a temporary beside it, then rename them all over their paths.

    A reader sees the old files or the new ones: each is complete on disk
    (flushed and synced) before the first rename. If a write fails, the
    temporaries are removed and no path is touched.

    Raises
    ------
    OSError
        Naming the path that could not be written.
    """
    temporaries = {}
    try:
        for path, data in contents.items():
            try:
                descriptor, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
                temporaries[path] = temporary
                with os.fdopen(descriptor, "wb") as stream:
                    stream.write(data)
                    stream.flush()
                    os.fsync(stream.fileno())
                os.chmod(temporary, 0o666 & ~_umask())
            except OSError as err:
                raise type(err)(err.errno, err.strerror, str(path)) from err
        for path, temporary in temporaries.items():
            os.replace(temporary, path)
    finally:
        for temporary in temporaries.values():
            with contextlib.suppress(FileNotFoundError):
                os.unlink(temporary)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
