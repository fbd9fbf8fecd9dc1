"""Sealed checkpoints: an NSGA-II checkpoint is resumed only if this machine wrote it.

A checkpoint is a pickle, and unpickling runs whatever code the bytes name: a crafted
``record.h5`` copied from elsewhere could run anything on the machine of whoever resumes
it. So every checkpoint is sealed with an HMAC-SHA256 tag under a key kept outside the
run folder, and a checkpoint is unpickled only when its tag verifies under this machine's
key, or when the user says the record is trusted (``run_problem ... --resume
--trust-record``: records written before sealing, or on another machine).

The key: 32 random bytes in the file named by ``FOWT_MDO_KEY``, by default
``~/.config/fowt_mdo/checkpoint.key``, created (mode 0600) at the first seal. Layout of a
sealed checkpoint: :data:`MAGIC`, the 32-byte tag of the pickle, the pickle.
"""

from __future__ import annotations

import hashlib
import hmac
import os
import secrets
from pathlib import Path

MAGIC = b"fowt_mdo sealed checkpoint v1\n"
KEY_ENV = "FOWT_MDO_KEY"
TAG_BYTES = 32


class UntrustedCheckpoint(Exception):
    """A checkpoint that this machine's key did not seal, not declared trusted."""


def key_path() -> Path:
    default = Path.home() / ".config" / "fowt_mdo" / "checkpoint.key"
    return Path(os.environ.get(KEY_ENV) or default).expanduser()


def _key(create: bool) -> bytes | None:
    path = key_path()
    if not path.exists():
        if not create:
            return None
        path.parent.mkdir(parents=True, exist_ok=True)
        try:  # O_EXCL: of two processes creating it at once, one writes, both read it
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:
            pass
        else:
            with os.fdopen(fd, "wb") as fh:
                fh.write(secrets.token_bytes(TAG_BYTES))
    key = path.read_bytes()
    return key if len(key) == TAG_BYTES else None


def _tag(key: bytes, payload: bytes) -> bytes:
    return hmac.new(key, payload, hashlib.sha256).digest()


def seal(payload: bytes) -> bytes:
    """The checkpoint ``payload`` (a pickle) with this machine's tag."""
    key = _key(create=True)
    if key is None:
        raise OSError(f"checkpoint key {key_path()} is not {TAG_BYTES} bytes")
    return MAGIC + _tag(key, payload) + payload


def is_sealed_here(checkpoint: bytes) -> bool:
    """Whether ``checkpoint`` carries a tag that verifies under this machine's key."""
    if not checkpoint.startswith(MAGIC):
        return False
    key = _key(create=False)
    start = len(MAGIC) + TAG_BYTES
    return key is not None and hmac.compare_digest(
        checkpoint[len(MAGIC):start], _tag(key, checkpoint[start:]))


def unseal(checkpoint: bytes, *, trusted: bool = False) -> bytes:
    """The pickle inside ``checkpoint``; raise :class:`UntrustedCheckpoint` unless it was
    sealed here or ``trusted`` (then an unsealed, older checkpoint is taken as it is)."""
    if is_sealed_here(checkpoint):
        return checkpoint[len(MAGIC) + TAG_BYTES:]
    if not trusted:
        raise UntrustedCheckpoint(
            "its checkpoint was not sealed with this machine's key (" + str(key_path())
            + "): written elsewhere, before sealing, or altered; resuming runs code from it, "
            "so add --trust-record only if you trust where the record comes from")
    return checkpoint[len(MAGIC) + TAG_BYTES:] if checkpoint.startswith(MAGIC) else checkpoint
