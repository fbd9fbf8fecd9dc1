"""Extra groups of a run record: data computed once a run is over (the explorer's cards).

The core of a record (``/metadata``, ``/cases``, ``/generations``, ``/populations``,
``/pareto``, ``/checkpoint``, :mod:`fowt_mdo.recorders.schema`) is written by the recorder,
generation by generation. A later step adds a group of its own at the root (``/explorer``:
:mod:`fowt_mdo.study.explorer_data`) and never touches the core:

- :func:`write_group` replaces one whole group in one crash-safe update, journaled in
  place like the recorder's commits (:func:`fowt_mdo.recorders.journal.update`): a kill
  before its commit point leaves the record as it was, a kill after it leaves a journal
  that the next reader reads through and the next writer replays, so a reader sees the
  old group or the new one, never a part; the recorder of a resumed run, which appends to
  the core, leaves the group untouched. Its cost is what it writes (the group and a few
  metadata pages), not the record's size, so a step may call it once per item (the
  ``--polish`` of a front, design by design: :mod:`fowt_mdo.study.polish`). HDF5 does not
  reuse the space of a replaced group: a group rewritten k times leaves k - 1 old copies
  in the file (small: the explorer's cards are ~100 kB, a polish row a few hundred bytes);
- :func:`read_group` gives it back, or None for a record without it (written before the
  group existed, or whose step never ran), so a reader can say what is missing.

Attributes are stored as JSON text (any JSON-able value); arrays as datasets, strings as
UTF-8 strings.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from fowt_mdo.recorders import journal, schema
from fowt_mdo.recorders.reader import open_record, read_metadata

#: the groups and datasets of the core layout: an extra group may not take their names
CORE = ("metadata", "cases", "generations", "populations", "pareto", "checkpoint")


def write_group(path, name: str, arrays: dict, attrs: dict | None = None, *,
                fsync: bool = True) -> None:
    """Make ``/<name>`` of the record at ``path`` hold exactly ``arrays`` and ``attrs``.

    Parameters
    ----------
    path : str or pathlib.Path
        An existing run record (checked: :func:`fowt_mdo.recorders.read_metadata`).
    name : str
        The group, at the root; not one of :data:`CORE`.
    arrays : dict
        Dataset name -> array (numbers, bools, or strings: lists of str become UTF-8).
    attrs : dict, optional
        Attribute name -> JSON-able value.
    fsync : bool
        As :func:`fowt_mdo.recorders.journal.update`.

    Raises
    ------
    ValueError
        ``name`` is a core name or not a plain name.
    RecordError
        ``path`` is not a readable run record.
    """
    if name in CORE or not name or "/" in name:
        raise ValueError(f"extra group name {name!r} is not allowed (core: {', '.join(CORE)})")
    path = Path(path)
    read_metadata(path)  # a run record, or RecordError
    data = {key: _storable(value) for key, value in arrays.items()}

    def write(f):
        if name in f:
            del f[name]
        group = f.create_group(name)
        for key, value in data.items():
            group.create_dataset(key, data=value)
        for key, value in (attrs or {}).items():
            group.attrs[key] = schema.to_json(value)

    journal.update(path, write, fsync=fsync)


def read_group(path, name: str) -> dict | None:
    """``{"attrs": dict, "arrays": dict}`` of ``/<name>`` in the record, or None without it.

    Raises
    ------
    RecordError
        ``path`` is not a readable run record.
    """
    read_metadata(path)
    with open_record(path) as f:
        if name not in f or not isinstance(f[name], h5py.Group):
            return None
        group = f[name]
        attrs = {key: json.loads(value) for key, value in group.attrs.items()}
        arrays = {key: _loaded(group[key]) for key in group}
    return {"attrs": attrs, "arrays": arrays}


def _storable(value):
    array = np.asarray(value)
    if array.dtype.kind in "UO":
        return np.array([str(v) for v in array.ravel()], dtype=schema.STR).reshape(array.shape)
    return array


def _loaded(dataset):
    if dataset.dtype.kind == "O" or h5py.check_string_dtype(dataset.dtype) is not None:
        return np.array(dataset.asstr()[()], dtype=object)
    return dataset[()]
