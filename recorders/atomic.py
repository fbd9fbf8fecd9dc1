"""Crash-safe rewrites of a whole HDF5 file: copy-on-write, one ``os.replace`` per update.

Used where a file is made or rewritten whole: the first commit of a record (which creates
it) and the extra groups written once a run is over (:mod:`fowt_mdo.recorders.extras`).
The recorder's later commits are journaled in place instead
(:mod:`fowt_mdo.recorders.journal`), so that their cost does not grow with the record.
:func:`update`:

1. the file is read into memory and HDF5 applies the update there (h5py on a ``BytesIO``:
   HDF5 itself never writes to disk, so a full disk or a read-only folder cannot break the
   library; HDF5 writing to a full disk fails in its close and crashes the process at exit),
2. the new image is written to ``<file>.tmp`` with plain writes and ``fsync``-ed,
3. ``os.replace`` renames it over the file (atomic on POSIX), and the folder is fsynced.

At any instant the file is therefore complete and closed, as of the last update that
returned. A kill mid-update leaves the previous file plus a stale ``.tmp`` that the next
update overwrites. An update that fails (full disk, a folder that is no longer writable)
deletes its copy and raises: the file keeps its previous state. Free-space tracking is
persistent (``fs_persist``), so replacing a dataset at every update does not grow the file.
``tests/test_crash_safety.py`` SIGKILLs real runs at random moments, and in the middle of
writes, through the test hook :data:`PAUSE_ENV`.
"""

from __future__ import annotations

import contextlib
import io
import os
import time

import h5py

#: test hook: seconds to sleep in the middle of every update, half of the new file written
#: to ``<file>.tmp`` (and in the middle of every journaled commit's copy into place,
#: :mod:`fowt_mdo.recorders.journal`), so that a test can SIGKILL a real run during a
#: write (``tests/test_crash_safety.py``); unset, or 0, in normal runs
PAUSE_ENV = "FOWT_MDO_TEST_COMMIT_PAUSE"


def update(path, write, *, create=None, fsync=True) -> None:
    """Apply ``write(f)`` to the HDF5 file at ``path`` atomically.

    Parameters
    ----------
    path : pathlib.Path
        The file; its folder is made if need be.
    write : callable
        ``write(f)`` on the open ``h5py.File``.
    create : callable, optional
        Start a new file instead of continuing ``path``: ``create(f)`` on the empty file,
        before ``write(f)``.
    fsync : bool
        ``fsync`` the new file and its folder (power-loss safety; kill safety needs none).
    """
    image = _updated_image(path, write, create)
    tmp = path.with_name(path.name + ".tmp")
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        _write_new_file(tmp, image, fsync=fsync)
    except BaseException:
        with contextlib.suppress(OSError):  # give a full disk its space back
            tmp.unlink(missing_ok=True)
        raise
    os.replace(tmp, path)
    if fsync:
        _fsync(path.parent)


def _updated_image(path, write, create) -> memoryview:
    """The file's bytes with ``write(f)`` applied, HDF5 working in memory only."""
    if create is None:
        buffer = io.BytesIO(path.read_bytes())
        with h5py.File(buffer, "r+") as f:
            write(f)
    else:
        buffer = io.BytesIO()
        with h5py.File(buffer, "w", libver=("v110", "latest"), fs_strategy="fsm",
                       fs_persist=True) as f:
            create(f)
            write(f)
    return buffer.getbuffer()


def _fsync(path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _write_new_file(path, data, *, fsync) -> None:
    """Write ``data`` to a new file at ``path`` with plain writes, and fsync it."""
    half = len(data) // 2
    with open(path, "wb") as out:
        out.write(data[:half])
        _pause_for_tests(out)
        out.write(data[half:])
        out.flush()
        if fsync:
            os.fsync(out.fileno())


def _pause_for_tests(out) -> None:
    """Sleep ``$FOWT_MDO_TEST_COMMIT_PAUSE`` seconds with the copy half written (tests)."""
    pause = float(os.environ.get(PAUSE_ENV) or 0.0)
    if pause > 0.0:
        out.flush()
        time.sleep(pause)
