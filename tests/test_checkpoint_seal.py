"""A resume trusts data it sealed, not code from a file: checkpoints are pickles, so only one
sealed with this machine's key is unpickled without ``--trust-record``."""

import os
import pickle

import h5py
import numpy as np
import pytest
import real_runs

from fowt_mdo import cli
from fowt_mdo.optimise import checkpoint_seal as seal
from fowt_mdo.recorders import load_checkpoint, read_metadata
from fowt_mdo.recorders.schema import replace_rows


class _Planted:
    """What a crafted record could hold: unpickling it creates a file."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (os.mknod, (self.path,))


def _write_checkpoint(record, blob: bytes) -> None:
    with h5py.File(record, "a") as f:
        replace_rows(f["checkpoint"], np.frombuffer(blob, dtype=np.uint8))


def test_seal_verifies_only_under_its_own_key(tmp_path, monkeypatch):
    payload = pickle.dumps({"generation": 3})
    sealed = seal.seal(payload)
    assert sealed.startswith(seal.MAGIC) and seal.is_sealed_here(sealed)
    assert seal.unseal(sealed) == payload
    tampered = bytearray(sealed)
    tampered[-1] ^= 1
    for bad in (bytes(tampered), payload, seal.MAGIC + b"\0" * 32 + payload):
        assert not seal.is_sealed_here(bad)
        with pytest.raises(seal.UntrustedCheckpoint, match="--trust-record"):
            seal.unseal(bad)
    monkeypatch.setenv(seal.KEY_ENV, str(tmp_path / "other.key"))  # another machine
    assert not seal.is_sealed_here(sealed)
    assert not (tmp_path / "other.key").exists()  # checking never creates a key
    assert seal.unseal(sealed, trusted=True) == payload
    assert seal.unseal(payload, trusted=True) == payload  # an older, unsealed checkpoint
    assert seal.is_sealed_here(seal.seal(payload))  # the new key, created 0600
    assert (tmp_path / "other.key").stat().st_mode & 0o777 == 0o600


@pytest.fixture
def recorded_run(tmp_path):
    """A real 3-generation NSGA-II record (and its script)."""
    script = real_runs.write_script(tmp_path)
    run_dir = tmp_path / "run"
    assert cli.main([str(script), "--run-dir", str(run_dir)]) == 0
    return script, run_dir


def test_a_planted_pickle_is_refused_and_never_runs(recorded_run, capsys):
    script, run_dir = recorded_run
    record = run_dir / "record.h5"
    sentinel = run_dir.parent / "sentinel"
    planted = pickle.dumps(_Planted(sentinel))
    for blob in (planted, seal.MAGIC + b"\x01" * seal.TAG_BYTES + planted):
        _write_checkpoint(record, blob)
        capsys.readouterr()
        code = cli.main([str(script), "--resume", "--generations", "4", "--run-dir", str(run_dir)])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and "--trust-record" in err[0], err
        assert not sentinel.exists()
        assert read_metadata(record)["last_generation"] == 3  # the record is untouched


def test_trust_record_resumes_an_unsealed_checkpoint(recorded_run, capsys):
    """A checkpoint of an older version (the bare pickle) resumes only when trusted."""
    script, run_dir = recorded_run
    record = run_dir / "record.h5"
    _write_checkpoint(record, seal.unseal(load_checkpoint(record)))
    args = [str(script), "--resume", "--generations", "4", "--run-dir", str(run_dir)]
    assert cli.main(args) == 2
    assert cli.main(args + ["--trust-record"]) == 0
    assert read_metadata(record)["last_generation"] == 4
    assert seal.is_sealed_here(load_checkpoint(record))  # sealed from now on
    assert cli.main([str(script), "--trust-record", "--run-dir", str(run_dir)]) == 2
    assert "--trust-record goes with --resume" in capsys.readouterr().err
