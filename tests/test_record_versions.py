"""Format versions of records: older ones are read, and resumed only through a migration.

The fixtures in ``tests/data`` are records of format version 1 (every commit rewrote the
file copy-on-write), written by fowt_mdo at commit 002c9a9 before version 2 (journaled
commits) existed (``tests/data/record_v1_README.md``): ``record_v1_toy.h5`` (the toy
problem of ``toy_problem.py``, 3 generations) and ``record_v1_e2e_slack.h5`` (the real model,
``real_runs.SCRIPT``, 3 generations, with its ``/explorer`` group). Their checkpoints were
sealed with a key that no longer exists: they resume as records from elsewhere do, trusted.
"""

import contextlib
import hashlib
import io
import shutil
from pathlib import Path

import h5py
import pandas as pd
import pytest
import real_runs
from toy_problem import run_toy

from fowt_mdo import cli
from fowt_mdo.recorders import RecordError, read_group, read_metadata, read_run, schema

DATA = Path(__file__).parent / "data"
TOY_V1 = DATA / "record_v1_toy.h5"
E2E_V1 = DATA / "record_v1_e2e_slack.h5"


def _digest(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _same(a, b):
    for x, y in zip(real_runs.comparable(a), real_runs.comparable(b)):
        pd.testing.assert_frame_equal(x, y)


@pytest.mark.integration
def test_a_version_1_record_is_read_for_its_tables(tmp_path):
    old = read_run(TOY_V1, checkpoint=True)
    assert old.metadata["format_version"] == 1 and old.metadata["last_generation"] == 3
    assert len(old.cases) == old.metadata["n_cases"] == 36 and len(old.checkpoint) > 0
    assert list(old.generations["generation"]) == [1, 2, 3] and len(old.pareto) > 0
    run_toy(tmp_path / "now.h5", generations=3)  # this version's record of the same run
    now = read_run(tmp_path / "now.h5")
    assert now.metadata["format_version"] == schema.FORMAT_VERSION == 2
    _same(old, now)
    e2e = read_run(E2E_V1)
    assert len(e2e.cases) == real_runs.N_CASES and e2e.metadata["status"] == "complete"
    assert read_group(E2E_V1, "explorer") is not None  # and its extra group


@pytest.mark.integration
def test_a_version_1_record_resumes_through_its_migration(tmp_path):
    """Migrated at the first commit of the resumed run, it ends as the uninterrupted run."""
    path = tmp_path / "record.h5"
    shutil.copy(TOY_V1, path)
    run_toy(path, resume=True, trusted=True, generations=6)
    run_toy(tmp_path / "reference.h5", generations=6)
    resumed = read_run(path)
    assert resumed.metadata["format_version"] == 2 and resumed.metadata["migrated_from"] == 1
    _same(resumed, read_run(tmp_path / "reference.h5"))
    old = read_run(TOY_V1).cases  # kept as they were, not evaluated again
    pd.testing.assert_frame_equal(resumed.cases.loc[old.index], old)


def _resume(script, run_dir, capsys, *extra) -> tuple:
    capsys.readouterr()
    with contextlib.redirect_stdout(io.StringIO()):
        code = cli.main([str(script), "--resume", "--generations", "4", "--run-dir",
                         str(run_dir), *extra])
    return code, capsys.readouterr().err.strip().splitlines()


@pytest.fixture
def e2e_v1(tmp_path):
    """The real model's version 1 record in a run folder, and the script that made it."""
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    shutil.copy(E2E_V1, run_dir / "record.h5")
    return real_runs.write_script(tmp_path), run_dir


@pytest.mark.end_to_end
def test_run_problem_resumes_a_version_1_record(e2e_v1, capsys):
    script, run_dir = e2e_v1
    record = run_dir / "record.h5"
    code, err = _resume(script, run_dir, capsys)  # sealed elsewhere: refused until trusted
    assert code == 2 and len(err) == 1 and "--trust-record" in err[0], err
    assert _digest(record) == _digest(E2E_V1)
    code, err = _resume(script, run_dir, capsys, "--trust-record")
    assert code == 0, err
    run = read_run(record)
    assert run.metadata["format_version"] == 2 and run.metadata["migrated_from"] == 1
    assert run.metadata["last_generation"] == 4 and run.metadata["status"] == "complete"
    old = read_run(E2E_V1).cases
    pd.testing.assert_frame_equal(run.cases.loc[old.index], old)
    assert len(run.cases) == real_runs.N_CASES + 8


@pytest.mark.end_to_end
def test_a_version_without_migration_is_refused_in_one_line(e2e_v1, capsys, monkeypatch):
    script, run_dir = e2e_v1
    monkeypatch.setattr(schema, "MIGRATIONS", {})
    code, err = _resume(script, run_dir, capsys, "--trust-record")
    assert code == 2 and len(err) == 1, err
    assert "format version 1" in err[0] and "no migration from version 1 to 2" in err[0], err
    assert "Traceback" not in "\n".join(err)
    assert _digest(run_dir / "record.h5") == _digest(E2E_V1)
    assert len(read_run(run_dir / "record.h5").cases) == real_runs.N_CASES  # still read


@pytest.mark.end_to_end
def test_a_newer_version_is_refused_in_one_line(e2e_v1, capsys):
    script, run_dir = e2e_v1
    record = run_dir / "record.h5"
    with h5py.File(record, "r+") as f:
        f.attrs["format_version"] = 3
    before = _digest(record)
    with pytest.raises(RecordError, match="format version 3, this fowt_mdo reads versions "
                                          "1, 2; a newer fowt_mdo wrote it"):
        read_metadata(record)
    code, err = _resume(script, run_dir, capsys, "--trust-record")
    assert code == 2 and len(err) == 1 and "format version 3" in err[0], err
    assert _digest(record) == before
