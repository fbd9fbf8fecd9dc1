"""Layout of a run record (one HDF5 file per run), shared by the recorder and the reader.

Format versions (root attribute ``format_version``):

- **1** (fowt_mdo until 2026-12): every commit rewrote the whole file (copy-on-write and
  ``os.replace``); the file never holds more than its HDF5 image;
- **2**: commits are journaled in place (:mod:`fowt_mdo.recorders.journal`): the file may end
  in a journal of a committed update not yet copied into place, or in the bytes of an update
  killed before its commit. A reader that does not know the journal could read a half-copied
  file, hence the new number. Groups, tables and attributes are those of version 1.

Both are read (:data:`READABLE`). A record of an older version is continued through its
migration (:data:`MIGRATIONS`), applied by the first commit of the resumed run; one without
a migration is refused in one line (:func:`check_resumable`).

::

    /               attrs: format, format_version, problem, specification (JSON), seed,
                           status ('running' | 'complete'), created, updated,
                           last_generation, n_cases; migrated_from (a record continued
                           from an older version: the version it had)
    /metadata       attrs: constants (JSON, every constant of fowt_mdo.constants),
                           versions (JSON), driver (JSON options), variables (JSON: role,
                           OpenMDAO name, units, bounds and column names of every variable)
    /cases          compound (n_cases,), one row per evaluation, in order:
                      case_id       int64    evaluation number, 0-based
                      generation    int32    1 = the initial population
                      <variable>    float64, or (width,) float64: every design variable,
                                    objective and constraint, in model (SI) units
                      acceptable    bool     every constraint holds and no failure flag
                      reason        str      '' when acceptable, else why not
                      error         str      exception of a failed model run, or ''
                      eval_seconds  float64  wall time of the evaluation [s]
                      time          float64  when it was recorded [s since the epoch]
    /generations    compound, one row per completed generation: generation, n_eval,
                    n_feasible (the acceptable evaluations so far: the format's name for
                    them), front_size, elapsed [s], time
    /populations    compound, the population that survived each generation:
                    generation, case_id, rank (-1 if not acceptable), crowding
    /pareto         int64 case ids: acceptable non-dominated designs of the latest
                    population; the final Pareto set once status is 'complete'
    /checkpoint     uint8 bytes: the pickled pymoo algorithm after last_generation

Tables are chunked and resizable: a generation is appended with one write per table.

Steps after the run may add a group of their own at the root (``/explorer``, the Pareto
explorer's card data), written and read through :mod:`fowt_mdo.recorders.extras`; the
recorder and :func:`fowt_mdo.recorders.read_run` ignore such groups.
"""

from __future__ import annotations

import functools
import importlib.metadata
import json
import platform
import sys

import h5py
import numpy as np

#: value of the root attribute ``format``
FORMAT = "fowt_mdo.run-record"
#: bump when the layout or the commit protocol changes incompatibly
FORMAT_VERSION = 2
#: versions whose tables :func:`fowt_mdo.recorders.read_run` reads
READABLE = (1, 2)
#: how a record of an older version becomes one of :data:`FORMAT_VERSION` before a resumed
#: run appends to it: version -> what the first commit of the resumed run does
MIGRATIONS = {1: "nothing to convert (same tables); the first journaled commit raises "
                 "format_version to 2"}
#: vlen UTF-8 strings in HDF5
STR = h5py.string_dtype()
#: fields of a case row other than the recorded variables (which sit after generation)
CASE_HEAD = (("case_id", np.int64), ("generation", np.int32))
CASE_TAIL = (("acceptable", np.bool_), ("reason", STR), ("error", STR),
             ("eval_seconds", np.float64), ("time", np.float64))
CASE_FIELDS = tuple(name for name, _ in CASE_HEAD + CASE_TAIL)
GENERATION_DTYPE = np.dtype([("generation", np.int64), ("n_eval", np.int64),
                             ("n_feasible", np.int64), ("front_size", np.int64),
                             ("elapsed", np.float64), ("time", np.float64)])
POPULATION_DTYPE = np.dtype([("generation", np.int64), ("case_id", np.int64),
                             ("rank", np.int64), ("crowding", np.float64)])
#: packages whose versions are stored with every record
PACKAGES = ("fowt_mdo", "numpy", "scipy", "openmdao", "pymoo", "h5py", "pandas", "moorpy",
            "capytaine", "matplotlib")


class RecordError(ValueError):
    """A run record that cannot be read, or does not belong to the problem at hand."""


def check_resumable(path, version: int) -> None:
    """Raise :class:`RecordError` (one line, why) unless a run may append to a record of
    ``version``: the current one, or an older one with a migration."""
    if version != FORMAT_VERSION and version not in MIGRATIONS:
        raise RecordError(f"record {path} has format version {version}: this fowt_mdo reads "
                          f"its tables but cannot continue it (no migration from version "
                          f"{version} to {FORMAT_VERSION}); start a new run")


def case_dtype(variables) -> np.dtype:
    """Row type of ``/cases`` for ``variables``: (key, width) pairs in recording order."""
    middle = [(key, np.float64) if width == 1 else (key, np.float64, (width,))
              for key, width in variables]
    return np.dtype(list(CASE_HEAD) + middle + list(CASE_TAIL))


@functools.cache
def package_versions() -> dict:
    """Versions of Python and of the packages the results depend on (cached)."""
    versions = {"python": platform.python_version()}
    for name in PACKAGES:
        module = sys.modules.get(name)
        version = getattr(module, "__version__", None)
        if not isinstance(version, str):
            try:
                version = importlib.metadata.version(name)
            except importlib.metadata.PackageNotFoundError:
                version = "not installed"
        versions[name] = version
    return dict(versions)


def model_constants() -> dict:
    """Every upper-case number, string or tuple of ``fowt_mdo.constants``."""
    from fowt_mdo import constants

    out = {}
    for name in dir(constants):
        value = getattr(constants, name)
        if name.isupper() and isinstance(value, (int, float, str, tuple, np.floating)):
            out[name] = value.tolist() if isinstance(value, np.generic) else value
    return out


def to_json(value) -> str:
    """JSON text of ``value`` (numpy scalars and arrays become lists)."""
    def default(obj):
        if isinstance(obj, (np.ndarray, np.generic)):
            return obj.tolist()
        return str(obj)

    return json.dumps(value, default=default, sort_keys=True)


def bounds_violated(values, bounds) -> np.ndarray:
    """Where constraint values break their declared bounds (the default ``acceptable``).

    Parameters
    ----------
    values : numpy.ndarray, shape (n, width)
        One constraint's values of ``n`` designs.
    bounds : dict
        ``lower``, ``upper`` and ``equals`` as OpenMDAO declares them (absent or None: no
        such bound), broadcastable to ``values``.

    Returns
    -------
    numpy.ndarray of bool, shape (n, width)
        True where a value is not finite, below ``lower``, above ``upper`` or not
        ``numpy.isclose`` to ``equals``.
    """
    bad = ~np.isfinite(values)
    if bounds.get("lower") is not None:
        bad |= values < bounds["lower"]
    if bounds.get("upper") is not None:
        bad |= values > bounds["upper"]
    if bounds.get("equals") is not None:
        bad |= ~np.isclose(values, bounds["equals"])
    return bad


def new_table(f, key, dtype) -> None:
    """An empty, resizable, chunked table ``key`` of rows of ``dtype`` in the open file ``f``."""
    rows = max(16, 4096 // np.dtype(dtype).itemsize)  # about 4 KB per chunk
    f.create_dataset(key, shape=(0,), maxshape=(None,), dtype=dtype, chunks=(rows,))


def append_rows(dataset, rows) -> None:
    """Append ``rows`` to a table made by :func:`new_table` (one resize, one write)."""
    if len(rows) == 0:
        return
    n = dataset.shape[0]
    dataset.resize(n + len(rows), axis=0)
    dataset[n:] = rows


def replace_rows(dataset, values) -> None:
    """Make ``values`` the whole content of a resizable dataset."""
    dataset.resize(len(values), axis=0)
    if len(values):
        dataset[:] = values
