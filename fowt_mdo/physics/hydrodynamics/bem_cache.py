"""The HDF5 cache of the BEM results: one group per key, written whole, then marked complete.

A key (:func:`fowt_mdo.physics.hydrodynamics.bem.cache_key`) holds everything a result depends on;
its group is named by the SHA-256 of the key's canonical JSON and carries the key as
attributes, checked on every read, so a changed mesh preset, grid or Capytaine version
misses instead of returning a stale result. An interrupted write leaves a group without the
``complete`` mark, which reads as a miss. An unreadable file is reported and ignored.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
from pathlib import Path

import numpy as np

LOG = logging.getLogger(__name__)

#: environment variable naming the cache file
CACHE_ENV_VAR = "FOWT_MDO_BEM_CACHE"


def default_cache_path() -> Path:
    """``$FOWT_MDO_BEM_CACHE`` if set, else ``~/.cache/fowt_mdo/bem_cache.h5``."""
    env = os.environ.get(CACHE_ENV_VAR)
    if env:
        return Path(env).expanduser()
    return Path.home() / ".cache" / "fowt_mdo" / "bem_cache.h5"


def cache_group_name(key: dict) -> str:
    """SHA-256 (hex) of the canonical JSON of a cache key: the HDF5 group name."""
    text = json.dumps(key, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _key_matches(group, key) -> bool:
    """True when the group is complete and its attributes equal the key."""
    if not bool(group.attrs.get("complete", False)):
        return False
    stored = np.asarray(group["omega"][()], dtype=float)
    if stored.shape != (len(key["omega"]),) or not np.array_equal(stored, key["omega"]):
        return False
    return all(name in group.attrs and group.attrs[name] == value
               for name, value in key.items() if name != "omega")


def read_cache(path, key):
    """Cached (A, B, X) for a key, or None (missing, incomplete or unreadable file)."""
    import h5py

    path = Path(path)
    if not path.exists():
        return None
    name = cache_group_name(key)
    try:
        with h5py.File(path, "r") as f:
            if name not in f or not _key_matches(f[name], key):
                return None
            grp = f[name]
            return (np.array(grp["added_mass"]), np.array(grp["radiation_damping"]),
                    np.array(grp["excitation_force"]))
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as err:
        LOG.warning("BEM cache %s is unreadable (%s: %s); ignoring it and recomputing. "
                    "Delete the file to rebuild the cache.", path, type(err).__name__, err)
        return None


def write_cache(path, key, a, b, x) -> bool:
    """Store one result: append mode, whole group written, then marked complete and flushed.

    Returns False (after a logging warning) when the file cannot be written.
    """
    import h5py

    path = Path(path)
    name = cache_group_name(key)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with h5py.File(path, "a") as f:
            if name in f:
                del f[name]
            grp = f.create_group(name)
            grp.create_dataset("omega", data=np.asarray(key["omega"], dtype=float))
            grp.create_dataset("added_mass", data=a)
            grp.create_dataset("radiation_damping", data=b)
            grp.create_dataset("excitation_force", data=x)
            for attr, value in key.items():
                if attr != "omega":
                    grp.attrs[attr] = value
            grp.attrs["created"] = time.strftime("%Y-%m-%dT%H:%M:%S")
            f.flush()
            grp.attrs["complete"] = True
            f.flush()
        return True
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as err:
        LOG.warning("BEM cache %s could not be written (%s: %s); result not cached.",
                    path, type(err).__name__, err)
        return False
