"""Crash-safe in-place updates of an HDF5 file: a redo journal at the file's own end.

HDF5 updates its metadata (object headers, chunk indices, heaps, the superblock) in place,
so a process killed in the middle of an in-place write can leave a file that no longer
opens. :func:`update` therefore never lets HDF5 touch the file: HDF5 works on a
:class:`_Overlay` (h5py's ``fileobj`` driver), which reads the file and keeps every write
in memory, in 4 KiB pages. Once ``write(f)`` has run and the file is closed (HDF5 has
written a complete, closed image into the overlay), the overlay is committed:

1. the pages wholly past the committed end (the new chunks, heaps and headers: what the
   update adds) are written there; nothing committed refers to them yet;
2. a journal is appended after them: the pages that overwrite committed bytes (a few
   metadata pages per update), the new file size, a BLAKE2b digest of step 1's bytes,
   then a fixed-size trailer (``MAGIC``, offset, length, digest of the journal);
   one ``fsync``. **The update is committed once this trailer is on disk**;
3. under an exclusive lock, the journal's pages are copied over the committed bytes,
   ``fsync``, and the file is cut to its new size (journal gone).

A commit writes what it adds once, the metadata pages it changes twice, and never reads
or rewrites the rest of the file: its cost does not grow with the file.

What a kill leaves, and what the next open makes of it (:func:`recover`, by the writer;
:func:`open_read` by a reader, which changes nothing):

- killed in steps 1-2: bytes past the end of the committed file that no complete trailer
  covers; the superblock still gives the committed end (HDF5's end-of-address), the file
  is the previous update, and the debris is cut off;
- killed in step 3 (the file half overwritten): the complete journal is at the end; it is
  replayed (copying the same pages again is harmless), giving the new update;
- killed after step 3: the new update, plain.

Readers take a shared lock for the length of their read and the writer's step 3 an
exclusive one (open file description locks, ``F_OFD_SETLKW``; ``flock`` where those do
not exist), so a reader never sees a half-copied journal; between updates, and whenever no
run is writing, ``record.h5`` is a plain, closed HDF5 file that any HDF5 tool opens.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import logging
import os
import struct
import time

import h5py

# test hook, shared with .atomic: seconds to sleep in the middle of step 3 (half of the
# journal copied over the committed file) so that a test can SIGKILL a run there
from fowt_mdo.recorders.atomic import PAUSE_ENV

logger = logging.getLogger(__name__)

PAGE = 4096
MAGIC = b"FOWTJNL1"
#: magic, journal offset, journal length, digest of the journal
TRAILER = struct.Struct("<8sQQ16s")
#: committed size before, size after, start of the added region, digest of that region
HEADER = struct.Struct("<QQQ16sQ")
ENTRY = struct.Struct("<QQ")
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def _digest(data) -> bytes:
    return hashlib.blake2b(data, digest_size=16).digest()


class _Overlay:
    """A file-like view of ``fd`` (size ``size``) that keeps every write in memory pages.

    h5py's ``fileobj`` driver calls ``seek``, ``tell``, ``readinto``, ``write``,
    ``truncate`` and ``flush``. ``pages`` maps a page number to its new content.
    """

    def __init__(self, fd: int, size: int, pages=None):
        self.fd, self.size, self.pos = fd, size, 0
        self.disk = size  # bytes of fd that belong to the view
        self.pages = dict(pages or {})

    def seek(self, pos, whence=0):
        self.pos = pos if whence == 0 else (self.pos + pos if whence == 1 else self.size + pos)
        return self.pos

    def tell(self):
        return self.pos

    def _page(self, n: int) -> bytearray:
        page = self.pages.get(n)
        if page is None:
            start = n * PAGE
            data = os.pread(self.fd, PAGE, start) if start < self.disk else b""
            page = bytearray(data[: max(0, self.disk - start)].ljust(PAGE, b"\0"))
            self.pages[n] = page
        return page

    def readinto(self, buf):
        view = memoryview(buf).cast("B")
        n = max(0, min(len(view), self.size - self.pos))
        done, pos = 0, self.pos
        while done < n:
            page_no, off = divmod(pos, PAGE)
            take = min(PAGE - off, n - done)
            page = self.pages.get(page_no)
            if page is not None:
                view[done:done + take] = page[off:off + take]
            else:  # a run of untouched pages straight from the file
                run = take
                while done + run < n and (pos + run) // PAGE not in self.pages:
                    run = min(n - done, run + PAGE)
                data = os.pread(self.fd, run, pos) if pos < self.disk else b""
                data = data[: max(0, self.disk - pos)].ljust(run, b"\0")
                view[done:done + run] = data
                take = run
            done += take
            pos += take
        self.pos = pos
        return n

    def read(self, n=-1):
        n = self.size - self.pos if n is None or n < 0 else n
        buf = bytearray(n)
        return bytes(buf[: self.readinto(buf)])

    def write(self, data):
        view = memoryview(data).cast("B")
        done, pos = 0, self.pos
        while done < len(view):
            page_no, off = divmod(pos, PAGE)
            take = min(PAGE - off, len(view) - done)
            self._page(page_no)[off:off + take] = view[done:done + take]
            done += take
            pos += take
        self.pos = pos
        self.size = max(self.size, pos)
        return len(view)

    def truncate(self, size=None):
        size = self.pos if size is None else size
        for n in [n for n in self.pages if n * PAGE >= size]:
            del self.pages[n]
        if size < self.disk:
            self.disk = size
        self.size = size
        return size

    def flush(self):
        """Nothing: the writes stay in memory until the commit."""


# ---------------------------------------------------------------------- locks
def _lock(fd: int, exclusive: bool) -> None:
    """Block until this open file holds the record's lock (shared or exclusive)."""
    kind = fcntl.F_WRLCK if exclusive else fcntl.F_RDLCK
    try:
        if hasattr(fcntl, "F_OFD_SETLKW"):
            fcntl.fcntl(fd, fcntl.F_OFD_SETLKW, struct.pack("hhqqi4x", kind, 0, 0, 0, 0))
        else:  # pragma: no cover -- platforms without open file description locks
            fcntl.flock(fd, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
    except OSError as err:  # a file system without locks (some network mounts)
        if err.errno not in (errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL):
            raise
        logger.debug("no lock on this file system (%s): readers are not excluded", err)


def _unlock(fd: int) -> None:
    with contextlib.suppress(OSError):
        if hasattr(fcntl, "F_OFD_SETLK"):
            fcntl.fcntl(fd, fcntl.F_OFD_SETLK, struct.pack("hhqqi4x", fcntl.F_UNLCK, 0, 0, 0, 0))
        else:  # pragma: no cover
            fcntl.flock(fd, fcntl.LOCK_UN)


# ---------------------------------------------------------------------- journal on disk
def committed_end(fd: int) -> int:
    """HDF5's end-of-address in the superblock (version 2 or 3) of the file ``fd``."""
    head = os.pread(fd, 48, 0)
    if len(head) < 48 or head[:8] != _HDF5_SIGNATURE:
        raise OSError(errno.EINVAL, "not an HDF5 file")
    if head[8] not in (2, 3) or head[9] != 8:
        raise OSError(errno.EINVAL, f"HDF5 superblock version {head[8]} is not supported")
    return struct.unpack_from("<Q", head, 28)[0]


def _pending(fd: int):
    """The complete, verified journal at the end of ``fd`` as (new size, [(offset, bytes)]
    of the pages to copy over the committed file), or None."""
    size = os.fstat(fd).st_size
    if size < TRAILER.size + HEADER.size:
        return None
    magic, offset, length, digest = TRAILER.unpack(os.pread(fd, TRAILER.size,
                                                            size - TRAILER.size))
    if magic != MAGIC or offset + length + TRAILER.size != size:
        return None
    body = os.pread(fd, length, offset)
    if len(body) != length or _digest(body) != digest:
        return None
    _old, new_size, added_start, added_digest, count = HEADER.unpack_from(body, 0)
    added = os.pread(fd, max(0, new_size - added_start), added_start) if (
        new_size > added_start) else b""
    if _digest(added) != added_digest:  # power lost before step 1's bytes reached the disk
        return None
    entries, pos = [], HEADER.size
    for _ in range(count):
        start, n = ENTRY.unpack_from(body, pos)
        pos += ENTRY.size
        entries.append((start, body[pos:pos + n]))
        pos += n
    return new_size, entries


def state(path) -> str:
    """``'clean'``, ``'journal'`` (a committed update not yet copied into place) or
    ``'debris'`` (bytes of an update killed before its commit) of the file at ``path``;
    OSError if it is missing or not an HDF5 file."""
    fd = os.open(path, os.O_RDONLY)
    try:
        if _pending(fd) is not None:
            return "journal"
        return "debris" if os.fstat(fd).st_size > committed_end(fd) else "clean"
    finally:
        os.close(fd)


def recover(fd: int, *, fsync: bool = True) -> int:
    """Replay a complete journal, or cut off an unfinished update's bytes; return the size.

    The writer calls it (holding the run folder's lock) before every update.
    """
    pending = _pending(fd)
    if pending is not None:
        _lock(fd, exclusive=True)
        try:
            _apply(fd, *pending, fsync=fsync)
        finally:
            _unlock(fd)
        logger.info("replayed the journal of a committed update (the writer was killed "
                    "while copying it into place)")
        return pending[0]
    end, size = committed_end(fd), os.fstat(fd).st_size
    if size > end:
        os.ftruncate(fd, end)
        logger.info("dropped %d bytes of an update killed before its commit", size - end)
    return end


def _write_all(fd: int, data, offset: int) -> None:
    """``os.pwrite`` of all of ``data`` at ``offset``: a short write (a file-size limit or a
    full disk reached in the middle) is written on from where it stopped, and a write that
    makes no progress is an OSError, never a silently torn page or trailer."""
    view = memoryview(data)
    while len(view):
        n = os.pwrite(fd, view, offset)
        if n <= 0:
            raise OSError(errno.EIO, f"write made no progress at offset {offset}")
        view, offset = view[n:], offset + n


def _apply(fd: int, new_size: int, entries, *, fsync: bool, pause: float = 0.0) -> None:
    """Step 3: copy the journal's pages over the committed file, then cut the journal off."""
    for i, (start, data) in enumerate(entries):
        if pause and i == len(entries) // 2:
            time.sleep(pause)  # test hook: the file is half overwritten
        _write_all(fd, data, start)
    if fsync:
        os.fsync(fd)
    os.ftruncate(fd, new_size)


def _commit(fd: int, overlay: _Overlay, committed: int, *, fsync: bool) -> None:
    """Steps 1-3 for the pages of ``overlay`` over a file whose committed size is ``committed``."""
    new_size = overlay.size
    first_added = -(-committed // PAGE)  # pages from here on hold no committed byte
    added_start = first_added * PAGE
    added = bytearray(max(0, new_size - added_start))
    entries = []  # runs of pages holding committed bytes (the one straddling the end too)
    for n in sorted(overlay.pages):
        start = n * PAGE
        if start >= new_size:
            continue
        page = overlay.pages[n][: new_size - start]
        if n >= first_added:
            added[start - added_start:start - added_start + len(page)] = page
        elif entries and entries[-1][0] + len(entries[-1][1]) == start:
            entries[-1][1].extend(page)  # adjacent: one run, one write
        else:
            entries.append((start, bytearray(page)))
    journal_at = max(new_size, committed, added_start)
    parts = [HEADER.pack(committed, new_size, added_start, _digest(added), len(entries))]
    for start, data in entries:
        parts += [ENTRY.pack(start, len(data)), data]
    body = b"".join(parts)
    trailer = TRAILER.pack(MAGIC, journal_at, len(body), _digest(body))
    try:
        if added:
            _write_all(fd, added, added_start)                  # step 1
        _write_all(fd, body + trailer, journal_at)             # step 2
        if fsync:
            os.fsync(fd)
    except BaseException:
        with contextlib.suppress(OSError):  # uncommitted: give the space back
            os.ftruncate(fd, committed)
        raise
    _lock(fd, exclusive=True)                                  # step 3
    try:
        _apply(fd, new_size, entries, fsync=fsync,
               pause=float(os.environ.get(PAUSE_ENV) or 0.0))
    finally:
        _unlock(fd)


def settle(path, *, fsync: bool = True) -> None:
    """Make the file at ``path`` a plain HDF5 file as of its last commit (:func:`recover`);
    for a writer that rewrites the file whole (:func:`fowt_mdo.recorders.atomic.update`)."""
    fd = os.open(path, os.O_RDWR)
    try:
        recover(fd, fsync=fsync)
    finally:
        os.close(fd)


def update(path, write, *, fsync: bool = True) -> None:
    """Apply ``write(f)`` (on the open ``h5py.File``) to the HDF5 file at ``path`` atomically.

    Raises what ``write`` or the file system raise; the file then keeps its previous update.
    """
    fd = os.open(path, os.O_RDWR)
    try:
        committed = recover(fd, fsync=fsync)
        overlay = _Overlay(fd, committed)
        with h5py.File(overlay, "r+") as f:
            write(f)
        _commit(fd, overlay, committed, fsync=fsync)
    finally:
        os.close(fd)


@contextlib.contextmanager
def open_read(path):
    """The HDF5 file at ``path`` open read-only as of its last committed update.

    Holds a shared lock while open (a writer copying a journal waits), reads a committed
    journal through an overlay, and ignores an unfinished update's bytes.
    """
    fd = os.open(path, os.O_RDONLY)
    try:
        _lock(fd, exclusive=False)
        pending = _pending(fd)
        if pending is None:
            with h5py.File(path, "r", locking=False) as f:
                yield f
        else:
            new_size, entries = pending
            overlay = _Overlay(fd, new_size)
            for start, data in entries:
                overlay.seek(start)
                overlay.write(data)
            with h5py.File(overlay, "r") as f:
                yield f
    finally:
        _unlock(fd)
        os.close(fd)
