"""Crash safety on real runs: SIGKILL at random moments and mid-write, full or read-only disks.

Every run here is the real FOWT model through the ``run_problem`` console script in a
subprocess (pop 8, 6 generations, 30 frequencies: the ``e2e_slack`` study of
``real_runs.py``), compared with one uninterrupted run of the same seed. Kill moments are
seeded random fractions of the time the run has left, so that they fall anywhere in the
loop (evaluations, background commits, ask/tell) however fast the machine is; one kill is
made in the middle of an HDF5 write, deterministically, through the recorder's test hook
``FOWT_MDO_TEST_COMMIT_PAUSE`` (a sleep inside a journaled commit, half of its journal
copied over the record: the worst moment, the file itself half overwritten).
"""

from __future__ import annotations

import contextlib
import io
import os
import random
import resource
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest
import real_runs

from fowt_mdo import cli
from fowt_mdo.recorders import journal, read_metadata, read_run
from fowt_mdo.recorders.journal import PAUSE_ENV

RUN_PROBLEM = Path(sys.executable).with_name("run_problem")
GENERATIONS = 6
SCRIPT = real_runs.SCRIPT.replace("generations=3", f"generations={GENERATIONS}")
KILLS = 6           # kills at random moments, one of them inside an HDF5 write
WRITE_KILL = 2      # which of them
SEED = 20261213
assert SCRIPT != real_runs.SCRIPT


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run: (script, its record read back)."""
    folder = tmp_path_factory.mktemp("reference")
    script = folder / "e2e_slack.py"
    script.write_text(SCRIPT)
    assert cli.main([str(script), "--run-dir", str(folder / "run")]) == 0
    run = read_run(folder / "run" / "record.h5")
    assert run.metadata["status"] == "complete" and len(run.pareto) > 0
    assert run.metadata["last_generation"] == GENERATIONS
    return script, run


def _assert_same_run(a, b):
    for x, y in zip(real_runs.comparable(a), real_runs.comparable(b)):
        pd.testing.assert_frame_equal(x, y)


def _assert_prefix_of(record: Path, ref) -> int:
    """The record holds complete generations 1..g, exactly as the reference; return g."""
    run = read_run(record)
    g = int(run.metadata["last_generation"])
    assert list(run.generations["generation"]) == list(range(1, g + 1))
    assert len(run.cases) == run.metadata["n_cases"] == run.generations["n_eval"].iloc[-1]
    assert run.metadata["status"] == ("complete" if g == GENERATIONS else "running")
    drop = ["eval_seconds", "time"]
    pd.testing.assert_frame_equal(run.cases.drop(columns=drop),
                                  ref.cases.drop(columns=drop).loc[run.cases.index])
    pd.testing.assert_frame_equal(run.populations,
                                  ref.populations[ref.populations["generation"] <= g])
    return g


def _continue(run_dir: Path) -> list:
    """``--resume`` if the folder holds a record; none (a fresh start) if the kill came
    before the first generation was recorded (``--resume`` there is a usage error)."""
    return ["--resume"] if (run_dir / "record.h5").exists() else []


def _resume_to_the_end(script: Path, run_dir: Path, ref):
    """Resume (in this process, as ``run_problem --resume``) and compare with the reference."""
    record = run_dir / "record.h5"
    before = read_run(record).cases if record.exists() else None
    with contextlib.redirect_stdout(io.StringIO()):
        assert cli.main([str(script), "--run-dir", str(run_dir), *_continue(run_dir)]) == 0
    resumed = read_run(record)
    assert resumed.metadata["status"] == "complete"
    _assert_same_run(resumed, ref)
    if before is not None:  # what was recorded before the kill was kept, not evaluated again
        pd.testing.assert_series_equal(resumed.cases.loc[before.index, "time"], before["time"])


def _commit_under_way(record: Path) -> bool:
    """A commit was under way: a journal or an unfinished commit's bytes in the record, or
    the copy of a first (copy-on-write) commit beside it."""
    if record.with_name(record.name + ".tmp").exists():
        return True
    try:
        return journal.state(record) != "clean"
    except OSError:  # not there yet
        return False


def _last_generation(record: Path) -> int:
    try:
        return int(read_metadata(record)["last_generation"])
    except Exception:  # noqa: BLE001 -- not there yet, or replaced while we opened it
        return 0


class _KilledRun:
    """``run_problem [--resume]`` on a folder, SIGKILLed ``delay`` s after its loop started,
    or (``in_write``) ``delay`` s into the pause of a journaled commit (half of its journal
    copied over the record)."""

    def __init__(self, script, run_dir, *, delay, in_write=False, pause=0.5):
        env = dict(os.environ)
        env.pop(PAUSE_ENV, None)
        if in_write:
            env[PAUSE_ENV] = str(pause)
        self.record = run_dir / "record.h5"
        self.delay, self.in_write = delay, in_write
        self.proc = subprocess.Popen(
            [str(RUN_PROBLEM), str(script), "--run-dir", str(run_dir), *_continue(run_dir)],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self._thread.start()

    def _watch(self):
        for line in self.proc.stderr:  # wait for the loop to start
            if "NSGA-II:" in line:
                break
        else:
            return  # ended without running the loop
        if self.in_write:
            while not self._journal_pending():
                if self.proc.poll() is not None:
                    return
                time.sleep(0.002)
        time.sleep(self.delay)
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
        for _ in self.proc.stderr:  # drain
            pass

    def _journal_pending(self) -> bool:
        try:
            return journal.state(self.record) == "journal"
        except OSError:  # no record yet
            return False

    def killed(self) -> bool:
        """Wait for the run; True if it died of the SIGKILL."""
        self.proc.wait(timeout=300)
        self._thread.join(timeout=60)
        if self.proc.returncode != -signal.SIGKILL:
            assert self.proc.returncode == 0, f"run_problem exited {self.proc.returncode}"
        return self.proc.returncode == -signal.SIGKILL


def test_sigkill_at_random_moments_and_mid_write_then_resume(tmp_path, reference):
    """Six SIGKILLs of real runs (fresh and resumed ones) at seeded random moments, one
    inside an HDF5 write: each killed folder holds complete generations only, equal to the
    uninterrupted run's, and resuming it ends with the same populations and Pareto set."""
    script, ref = reference
    rng = random.Random(SEED)
    per_generation = ref.generations["elapsed"].iloc[-1] / GENERATIONS
    kills, chain, pending, attempts = [], None, None, 0
    while len(kills) < KILLS:
        attempts += 1
        assert attempts <= 3 * KILLS, f"only {len(kills)} kills landed: {kills}"
        if chain is None or _last_generation(chain / "record.h5") == GENERATIONS:
            chain = tmp_path / f"chain{attempts}"  # a fresh run
        left = GENERATIONS - _last_generation(chain / "record.h5")
        in_write = len(kills) == WRITE_KILL
        delay = rng.uniform(0.0, 0.25) if in_write else rng.uniform(0.0, left * per_generation)
        child = _KilledRun(script, chain, delay=delay, in_write=in_write)
        if pending is not None:  # resume the previous kill's copy while this one runs
            _resume_to_the_end(script, pending, ref)
            pending = None
        if not child.killed():
            continue  # it finished before its moment came: start again
        snapshot = tmp_path / f"kill{len(kills)}"
        shutil.copytree(chain, snapshot)
        assert (snapshot / ".lock").exists()  # stale: must not block the resume
        g = _assert_prefix_of(snapshot / "record.h5", ref) if (
            snapshot / "record.h5").exists() else 0
        # a commit under way when the kill came left its journal or its bytes in the record
        # (a finished commit cuts them off), or the copy of a first commit beside it
        mid_write = _commit_under_way(snapshot / "record.h5")
        kills.append({"delay_s": round(float(delay), 3), "generations_kept": g,
                      "mid_write": mid_write, "chain": chain.name})
        if in_write:  # killed with the record half overwritten by a committed journal
            assert journal.state(snapshot / "record.h5") == "journal" and g >= 2
        pending = snapshot
    _resume_to_the_end(script, pending, ref)
    assert sum(k["mid_write"] for k in kills) >= 1
    print("kills:", kills)


# ------------------------------------------------------------------ full disk, read-only
def _mount(*args) -> str:
    """Run ``mount``; '' if it worked, else why not."""
    mount = shutil.which("mount")
    if mount is None:
        return "no mount command"
    proc = subprocess.run([mount, *args], capture_output=True, text=True, check=False)
    return "" if proc.returncode == 0 else (proc.stderr.strip() or f"exit {proc.returncode}")


def _umount(path: Path) -> None:
    subprocess.run([shutil.which("umount") or "umount", "-l", str(path)],
                   capture_output=True, check=False)


def _fill(folder: Path) -> Path:
    """Fill the file system of ``folder`` to the last byte; return the filler file."""
    filler = folder / "filler"
    with open(filler, "wb", buffering=0) as f:
        block = b"\0" * 65536
        with contextlib.suppress(OSError):
            while True:
                f.write(block)
        with contextlib.suppress(OSError):
            while True:
                f.write(b"\0")
    return filler


@contextlib.contextmanager
def _medium(how: str, folder: Path):
    """A folder for the run and ``spoil(pid)``, which makes it unwritable mid-run:
    ``file_size_limit`` (RLIMIT_FSIZE of the run set to 1 byte: every write fails with
    EFBIG, as on a full quota; works anywhere), ``disk_full`` (a 2 MB tmpfs filled up:
    ENOSPC) or ``read_only`` (the run folder bind-mounted read-only over itself: EROFS)."""
    run_dir = folder / "run"
    folder.mkdir()
    undo = []
    if how == "disk_full":
        why = _mount("-t", "tmpfs", "-o", "size=2m", "tmpfs", str(folder))
        if why:
            pytest.skip(f"cannot mount a tmpfs here ({why}; needs CAP_SYS_ADMIN): "
                        "file_size_limit covers the full disk")
        undo.append(lambda: _umount(folder))
    run_dir.mkdir()

    def spoil(pid):
        if how == "file_size_limit":
            resource.prlimit(pid, resource.RLIMIT_FSIZE,
                             (1, resource.getrlimit(resource.RLIMIT_FSIZE)[1]))
        elif how == "disk_full":
            undo.insert(0, _fill(folder).unlink)
        else:
            os.kill(pid, signal.SIGSTOP)  # the run opens nothing between the two mounts
            try:
                why = _mount("--bind", str(run_dir), str(run_dir)) or _mount(
                    "-o", "remount,bind,ro", str(run_dir))
            finally:
                os.kill(pid, signal.SIGCONT)
            if why:
                _umount(run_dir)
                pytest.skip(f"cannot bind-mount here ({why}; needs CAP_SYS_ADMIN): "
                            "file_size_limit covers the unwritable folder")
            undo.insert(0, lambda: _umount(run_dir))

    try:
        yield run_dir, spoil, undo
    finally:
        for step in undo:
            with contextlib.suppress(OSError):
                step()


REASONS = {"file_size_limit": "File too large", "disk_full": "No space left on device",
           "read_only": "Read-only file system"}


@pytest.mark.parametrize("how", sorted(REASONS))
def test_unwritable_folder_mid_run_stops_in_one_line_and_resumes(tmp_path, reference, how):
    """The folder becomes unwritable after generation 2: the run stops with exit 2 and one
    clear line, the record is readable up to its last complete generation, and once there is
    room again it resumes to the uninterrupted run's Pareto set."""
    script, ref = reference
    with _medium(how, tmp_path / "disk") as (run_dir, spoil, undo):
        record = run_dir / "record.h5"
        env = {**os.environ, PAUSE_ENV: "0.2"}  # slow commits: the spoiling lands mid-run
        proc = subprocess.Popen([str(RUN_PROBLEM), str(script), "--run-dir", str(run_dir)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                env=env)
        try:
            start = time.monotonic()
            while _last_generation(record) < 2:
                assert proc.poll() is None, proc.stderr.read()
                assert time.monotonic() - start < 200, "the run did not reach generation 2"
                time.sleep(0.01)
            spoil(proc.pid)
            _, err = proc.communicate(timeout=300)
        finally:
            if proc.poll() is None:
                proc.kill()
        assert proc.returncode == 2, err
        last = err.strip().splitlines()[-1]
        assert last.startswith(f"run_problem: error: cannot write the record {record} "
                               f"({REASONS[how]}); it stays readable up to generation "), err
        assert last.endswith("make room and continue with --resume")
        for noise in ("Traceback", "Logging error", "HDF5-DIAG"):
            assert noise not in err, err
        g = _assert_prefix_of(record, ref)
        assert 2 <= g < GENERATIONS and f"up to generation {g}:" in last
        if how != "read_only":  # a failed commit gives its space back (a read-only folder
            assert not record.with_name("record.h5.tmp").exists()  # keeps it: the resume
            assert journal.state(record) != "debris"  # removes it; a journal left is committed)
        for step in list(undo[:-1] if how == "disk_full" else undo):  # make room again
            step()
            undo.remove(step)
        _resume_to_the_end(script, run_dir, ref)
