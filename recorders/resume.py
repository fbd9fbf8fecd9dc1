"""Resume support: the run-folder lock and the checks before continuing a record.

One writer per run folder: :class:`RunLock` takes an exclusive ``flock`` on
``<run folder>/.lock``. The kernel drops the lock when its process dies, however it dies,
so a stale lock file left by a killed run never blocks a resume; a live run holding it makes
a second run refuse at once, naming the holder's pid.
"""

from __future__ import annotations

import errno
import fcntl
import os
from pathlib import Path

from fowt_mdo.recorders.reader import open_record, read_metadata
from fowt_mdo.recorders.schema import RecordError, check_resumable

#: specification fields a resumed run may change (a longer run continues the same search)
RESUMABLE_CHANGES = ("generations",)


class RunLockedError(RecordError):
    """Another live process holds the run folder."""


class RunLock:
    """Exclusive lock on a run folder, held for the life of the run.

    Parameters
    ----------
    folder : str or pathlib.Path
        The run folder (must exist).
    """

    def __init__(self, folder):
        self.path = Path(folder) / ".lock"
        self._fd = None

    def acquire(self) -> RunLock:
        """Take the lock or raise :class:`RunLockedError`; return self."""
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            holder = os.read(fd, 32).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise RunLockedError(f"run folder {self.path.parent} is in use by another run "
                                     f"(pid {holder})") from None
            raise
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def release(self) -> None:
        """Drop the lock (the file stays; it means nothing without a live holder)."""
        if self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()


def check_same_problem(path, name: str, specification: dict, *,
                       ignore=RESUMABLE_CHANGES, normalise=None) -> dict:
    """Metadata of the record at ``path`` if it can continue problem ``name``.

    Parameters
    ----------
    path : str or pathlib.Path
        Existing record.
    name : str
        Problem name of the run about to resume.
    specification : dict
        Its specification (``Study.to_dict()``).
    ignore : sequence of str
        Specification fields that may differ (default: ``generations``).
    normalise : callable, optional
        Maps the record's specification to the current form (fields added since it was
        written, with the values its run had) before the comparison.

    Returns
    -------
    dict
        The record's metadata.

    Raises
    ------
    RecordError
        Unreadable record, another problem, another specification, no checkpoint, or a
        format version that cannot be continued (:func:`~fowt_mdo.recorders.schema.check_resumable`).
    """
    meta = read_metadata(path)
    check_resumable(path, int(meta["format_version"]))
    if meta["problem"] != name:
        raise RecordError(f"record {path} belongs to problem '{meta['problem']}', "
                          f"not '{name}'")
    old = meta["specification"]
    if normalise is not None:
        old = normalise(old)
    changed = sorted(k for k in set(old) | set(specification)
                     if k not in ignore and _jsonish(old.get(k))
                     != _jsonish(specification.get(k)))
    if changed:
        raise RecordError(f"record {path} was made with another specification of "
                          f"'{name}' (differs in: {', '.join(changed)})")
    if int(meta.get("last_generation", 0)) < 1:
        raise RecordError(f"record {path} holds no complete generation")
    return meta


def load_checkpoint(path) -> bytes:
    """The pickled algorithm stored in the record (raise :class:`RecordError` if none)."""
    try:
        with open_record(path) as f:
            data = f["checkpoint"][:].tobytes()
    except (OSError, KeyError) as err:
        raise RecordError(f"record {path} has no readable checkpoint ({err})") from None
    if not data:
        raise RecordError(f"record {path} has no checkpoint")
    return data


def remove_stale_temp(path) -> None:
    """Delete ``<record>.tmp`` left by a killed first commit, or by a commit of a format 1
    record (copy-on-write); hold the lock first. (The bytes a killed journaled commit
    leaves are inside the record: :func:`fowt_mdo.recorders.journal.recover`.)"""
    tmp = Path(path).with_name(Path(path).name + ".tmp")
    tmp.unlink(missing_ok=True)


def _jsonish(value):
    """Compare specifications as JSON does (tuples equal lists, ints equal floats)."""
    if isinstance(value, (list, tuple)):
        return [_jsonish(v) for v in value]
    if isinstance(value, dict):
        return {k: _jsonish(v) for k, v in value.items()}
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    try:
        return float(value)
    except (TypeError, ValueError):
        return value
