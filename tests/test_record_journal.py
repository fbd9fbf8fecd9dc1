"""Journaled commits of a record (recorders/journal.py): every state a kill can leave.

A kill is simulated at each step of a commit by making the step raise where the process
would have died: the file is then left exactly as a SIGKILL there leaves it (no cleanup
runs on a kill, and none runs here for a simulated one, see ``_dies_in``). Each state must
read as one of the two commits (never a mix), and the next writer's recovery must give a
file byte for byte equal to the one the uninterrupted commit gives.
"""

import hashlib
import shutil
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from toy_problem import run_toy

from fowt_mdo.recorders import journal, read_run, schema
from fowt_mdo.recorders.journal import TRAILER

pytestmark = pytest.mark.integration


@pytest.fixture(scope="module")
def base(tmp_path_factory) -> Path:
    """A 3-generation toy record (format 2: its later commits were journaled)."""
    path = tmp_path_factory.mktemp("journal") / "base.h5"
    run_toy(path, generations=3)
    assert journal.state(path) == "clean"
    return path


def _grow(f):
    """A commit as the recorder's: rows appended, attributes and a replaced dataset."""
    cases = f["cases"]
    rows = cases[-12:].copy()
    rows["case_id"] += 12
    rows["reason"] = ["grown"] * 12
    schema.append_rows(cases, rows)
    schema.replace_rows(f["pareto"], rows["case_id"][:3])
    schema.replace_rows(f["checkpoint"], np.arange(5000, dtype=np.uint8))
    f.attrs["n_cases"] = int(f.attrs["n_cases"]) + 12


def _digest(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class _Died(BaseException):
    """Where a simulated kill stops the commit (BaseException: no handler catches it)."""


def _dies_in(monkeypatch, step: str, copied: float = 0.5):
    """Make the commit stop in ``step`` ('added': steps 1-2, the journal half written;
    'copy': step 3, a fraction ``copied`` of the journal copied over the file), leaving
    no cleanup behind, as a kill does."""
    if step == "added":
        real = journal.os.pwrite

        def pwrite(fd, data, offset):
            if bytes(data[-TRAILER.size:])[:8] == journal.MAGIC:  # the journal
                real(fd, bytes(data)[: len(data) // 2], offset)
                raise _Died
            return real(fd, data, offset)

        monkeypatch.setattr(journal.os, "pwrite", pwrite)
        # a kill runs no cleanup: the commit's own "give the space back" must not either
        monkeypatch.setattr(journal.os, "ftruncate", lambda fd, n: None)
    else:
        def apply(fd, new_size, entries, *, fsync, pause=0.0):
            for start, data in entries[: int(len(entries) * copied)]:
                journal.os.pwrite(fd, data, start)
            raise _Died

        monkeypatch.setattr(journal, "_apply", apply)


@pytest.mark.parametrize("step", ["added", "copy"])
def test_a_commit_killed_at_each_step_reads_whole_and_recovers_bit_for_bit(
        tmp_path, base, monkeypatch, step):
    done, killed = tmp_path / "done.h5", tmp_path / "killed.h5"
    shutil.copy(base, done)
    shutil.copy(base, killed)
    journal.update(done, _grow)  # the uninterrupted commit
    before = read_run(base)
    with monkeypatch.context() as mp:
        _dies_in(mp, step)
        with pytest.raises(_Died):
            journal.update(killed, _grow)
    assert journal.state(killed) == ("debris" if step == "added" else "journal")
    # a reader sees the previous commit whole (steps 1-2) or the new one whole (step 3)
    seen = read_run(killed)
    expected = before if step == "added" else read_run(done)
    assert seen.metadata["n_cases"] == expected.metadata["n_cases"]
    assert seen.cases.equals(expected.cases)
    np.testing.assert_array_equal(seen.pareto.index, expected.pareto.index)
    # the next writer's recovery gives exactly the bytes of one of the two commits
    journal.settle(killed)
    assert journal.state(killed) == "clean"
    assert _digest(killed) == _digest(done if step == "copy" else base)
    if step == "added":  # and the commit made again gives the uninterrupted file
        journal.update(killed, _grow)
        assert _digest(killed) == _digest(done)


def test_a_torn_journal_is_not_replayed(tmp_path, base, monkeypatch):
    """A journal whose bytes did not all reach the disk (power loss before its fsync
    returned, after a reordered write-back) fails its digest: the file is the previous
    commit (nothing was copied over it: the copy starts only once the journal is synced)."""
    path = tmp_path / "torn.h5"
    shutil.copy(base, path)
    with monkeypatch.context() as mp:
        _dies_in(mp, "copy", copied=0.0)
        with pytest.raises(_Died):
            journal.update(path, _grow)
    assert journal.state(path) == "journal"
    size = path.stat().st_size
    with open(path, "r+b") as fh:  # one byte of the journal's body lost
        fh.seek(size - TRAILER.size - 7)
        byte = fh.read(1)
        fh.seek(-1, 1)
        fh.write(bytes([byte[0] ^ 0xFF]))
    assert journal.state(path) == "debris"
    assert read_run(path).cases.equals(read_run(base).cases)
    journal.settle(path)
    assert _digest(path) == _digest(base)


def test_a_failed_commit_gives_its_space_back(tmp_path, base, monkeypatch):
    path = tmp_path / "full.h5"
    shutil.copy(base, path)
    real, committed = journal.os.pwrite, base.stat().st_size

    def full(fd, data, offset):
        if offset >= committed:  # the disk is full: nothing past the file's end
            raise OSError(28, "No space left on device")
        return real(fd, data, offset)

    monkeypatch.setattr(journal.os, "pwrite", full)
    with pytest.raises(OSError, match="No space"):
        journal.update(path, _grow)
    assert journal.state(path) == "clean" and _digest(path) == _digest(base)


def test_a_reader_holds_the_copy_into_place_back(tmp_path, base):
    """While a reader has the record open, a commit waits before overwriting a byte."""
    path = tmp_path / "shared.h5"
    shutil.copy(base, path)
    writer = threading.Thread(target=journal.update, args=(path, _grow))
    with journal.open_read(path) as f:
        n = f["cases"].shape[0]
        writer.start()
        time.sleep(0.5)
        assert writer.is_alive()  # waiting for the lock, journal written
        assert journal.state(path) == "journal"
        assert f["cases"].shape[0] == n and f["cases"][-1]["case_id"] == n - 1
    writer.join(timeout=30)
    assert not writer.is_alive() and journal.state(path) == "clean"
    assert read_run(path).metadata["n_cases"] == n + 12
