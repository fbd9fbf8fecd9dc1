"""Read a run record back into pandas: :func:`read_run`.

>>> run = read_run("runs/slack_10m/record.h5")      # doctest: +SKIP
>>> run.cases.query("acceptable").describe()         # doctest: +SKIP
>>> run.pareto[["radius", "draft", "nacelle_rms_acc"]] # doctest: +SKIP

Values are in the model's SI units under the model's names (``radius`` [m],
``line_tension`` [N], ``displacement`` [kg], ``nacelle_rms_acc`` [m/s**2], ...):
``run.units`` maps each column to its unit. ``pareto.csv`` and the printed tables are
:func:`fowt_mdo.study.report.report_table` of these, in the thesis's g and tonnes with the unit
in the name (``displacement_t``, ...). ``run.metadata`` is a plain dict.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from fowt_mdo.recorders import journal
from fowt_mdo.recorders.schema import FORMAT, READABLE, RecordError


@dataclass
class RunRecord:
    """Contents of one run record.

    Attributes
    ----------
    path : pathlib.Path
        The file read.
    metadata : dict
        A plain dict (not pandas): root attributes (problem, specification, seed, status,
        last_generation, n_cases, ...) and the ``/metadata`` group (constants, versions,
        driver, variables), JSON decoded.
    cases : pandas.DataFrame
        One row per evaluation, indexed by ``case_id``.
    pareto : pandas.DataFrame
        The rows of ``cases`` in the (final, once complete) Pareto set.
    generations : pandas.DataFrame
        One row per completed generation: evaluations ``n_eval`` and acceptable ones
        ``n_feasible`` so far, ``front_size``, ``elapsed`` [s], ``time``.
    populations : pandas.DataFrame
        The surviving population of every generation (generation, case_id, rank, crowding).
    """

    path: Path
    metadata: dict
    cases: pd.DataFrame
    pareto: pd.DataFrame
    generations: pd.DataFrame
    populations: pd.DataFrame
    _checkpoint: bytes = field(default=b"", repr=False)

    @property
    def checkpoint(self) -> bytes:
        """Pickled pymoo algorithm after the last complete generation (b'' if none)."""
        return self._checkpoint

    @property
    def units(self) -> dict:
        """Unit of each column of ``cases`` that has one, as OpenMDAO spells it (``"m"``,
        ``"N"``, ``"kg"``, ``"m/s**2"``; ``eval_seconds``: ``"s"``). Margins and flags are
        dimensionless and absent; :data:`fowt_mdo.study.report.REPORT_UNITS` converts to the
        report's units."""
        out = {}
        for var in self.metadata["variables"].values():
            if var.get("units"):
                out.update(dict.fromkeys(var["columns"], var["units"]))
        if "eval_seconds" in self.cases:
            out["eval_seconds"] = "s"
        return out

    @property
    def columns(self) -> dict:
        """Column names of the cases table by role: design_var, objective, constraint."""
        out = {"design_var": [], "objective": [], "constraint": []}
        for var in self.metadata["variables"].values():
            out[var["role"]].extend(var["columns"])
        return out


def read_metadata(path) -> dict:
    """The metadata of a record, checking that it is one; raise :class:`RecordError` if not.

    Parameters
    ----------
    path : str or pathlib.Path
        Record file.

    Returns
    -------
    dict
        As :attr:`RunRecord.metadata`.
    """
    with open_record(path) as f:
        return _metadata(f, path)


def read_run(path, *, checkpoint: bool = False, cases: bool = True) -> RunRecord:
    """Read a run record.

    Parameters
    ----------
    path : str or pathlib.Path
        Record file written by :class:`~fowt_mdo.recorders.HDF5Recorder`.
    checkpoint : bool
        Also load the pickled algorithm (``RunRecord.checkpoint``).
    cases : bool
        Load every case (``RunRecord.cases``); with False only the Pareto set's rows are
        kept (read slice by slice, :data:`CHUNK` cases at a time) and ``cases`` is empty:
        for records too large to hold whole (a 10^6-design sweep), with
        :func:`iter_cases` for the rest.

    Returns
    -------
    RunRecord

    Raises
    ------
    RecordError
        The file is missing, not HDF5, truncated, or not a fowt_mdo run record.
    """
    path = Path(path)
    with open_record(path) as f:
        try:
            meta = _metadata(f, path)
            pareto_ids = f["pareto"][:]
            if cases:
                table = _cases(f, meta["variables"])
            else:
                table = pd.concat([part.loc[part.index.intersection(pareto_ids)]
                                   for part in _slices(f, meta["variables"], CHUNK)])
            generations = pd.DataFrame(f["generations"][:])
            populations = pd.DataFrame(f["populations"][:])
            ckpt = f["checkpoint"][:].tobytes() if checkpoint else b""
        except (KeyError, OSError, ValueError) as err:
            raise RecordError(f"record {path} is damaged: {err}") from None
    pareto = table.loc[table.index.intersection(pareto_ids)]
    objectives = [c for v in meta["variables"].values() if v["role"] == "objective"
                  for c in v["columns"]]
    pareto = pareto.sort_values(objectives[:1]) if objectives else pareto
    return RunRecord(path, meta, table if cases else table.iloc[:0], pareto, generations,
                     populations, ckpt)


def iter_cases(path, *, chunk: int | None = None):
    """The record's cases (as :attr:`RunRecord.cases`) in slices of ``chunk`` rows
    (default :data:`CHUNK`), in case order: a record too large to hold whole read with
    the memory of one slice. The record stays open (a shared lock, as every reader holds)
    until the iteration ends.

    Raises
    ------
    RecordError
        As :func:`read_run`.
    """
    path = Path(path)
    with open_record(path) as f:
        try:
            meta = _metadata(f, path)
            yield from _slices(f, meta["variables"], int(chunk or CHUNK))
        except (KeyError, OSError, ValueError) as err:
            raise RecordError(f"record {path} is damaged: {err}") from None


def _slices(f, variables, chunk: int):
    n = f["cases"].shape[0]
    for start in range(0, max(n, 1), chunk):
        yield _cases(f, variables, slice(start, min(start + chunk, n)))


#: cases per slice of :func:`iter_cases` (~40 MB of a real model's outputs)
CHUNK = 100_000


@contextlib.contextmanager
def open_record(path):
    """The record at ``path`` open read-only (``h5py.File``) as of its last commit.

    Through :func:`fowt_mdo.recorders.journal.open_read`: a commit being copied into place
    is waited for, a committed journal is read, an unfinished commit's bytes are ignored.
    Raises :class:`RecordError` for a missing or unreadable file.
    """
    path = Path(path)
    if not path.is_file():
        raise RecordError(f"record {path} does not exist")
    with contextlib.ExitStack() as stack:
        try:
            f = stack.enter_context(journal.open_read(path))
        except OSError as err:
            reason = str(err).split("(")[0].strip().rstrip(",") or "unreadable"
            raise RecordError(f"record {path} is not a readable HDF5 file ({reason})") \
                from None
        yield f



def _metadata(f, path) -> dict:
    if f.attrs.get("format") != FORMAT:
        raise RecordError(f"{path} is not a fowt_mdo run record")
    version = int(f.attrs.get("format_version", -1))
    if version not in READABLE:
        newer = "; a newer fowt_mdo wrote it" if version > max(READABLE) else ""
        raise RecordError(f"record {path} has format version {version}, this fowt_mdo reads "
                          f"versions {', '.join(map(str, READABLE))}{newer}")
    meta = {k: _plain(v) for k, v in f.attrs.items()}
    meta["specification"] = json.loads(meta["specification"])
    for k, v in f["metadata"].attrs.items():
        meta[k] = json.loads(v)
    return meta


def _plain(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _cases(f, variables, rows=slice(None)) -> pd.DataFrame:
    rows = f["cases"][rows]
    data = {}
    for name in rows.dtype.names:
        values = rows[name]
        if name in variables:
            for j, col in enumerate(variables[name]["columns"]):
                data[col] = values[:, j] if values.ndim == 2 else values
        elif values.dtype.kind == "O":
            data[name] = [v.decode() if isinstance(v, bytes) else v for v in values]
        else:
            data[name] = values
    data["acceptable"] = np.asarray(data["acceptable"], bool)
    return pd.DataFrame(data).set_index("case_id")
