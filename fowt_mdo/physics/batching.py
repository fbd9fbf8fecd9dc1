"""Rows of a batch that are the same design: solve once, copy to the others.

A batch often holds one design several times in a row: the sea states of a design in
:func:`fowt_mdo.study.evaluate.evaluate_designs`, which orders its batches design-major (statics,
mooring stiffness and RAOs do not depend on the wave height), or a hull under several
pretensions in a sweep. The blocks find runs of such rows with :func:`repeated_rows` and
solve the first of each; the copies are exact, so a batch gives the same numbers as its
rows one by one.

Only consecutive rows are compared: an elementwise comparison with the previous row costs
one pass over the inputs, where sorting rows as ``np.unique(axis=0)`` costs more than the
RAOs it saves on the (n, n_w, 6, 6) hydrodynamic arrays (``benchmarks/history_physics.md``).
Rows with a NaN never match, so they are always solved.
"""

from __future__ import annotations

import numpy as np


def repeated_rows(*columns):
    """``(first, inverse)`` of runs of equal consecutive rows of ``columns`` (arrays with the
    batch axis first, any trailing shape): ``first`` the index of the first row of each run,
    ``inverse`` the run of every row, so that row ``i`` equals row ``first[inverse[i]]``."""
    n = len(columns[0])
    same = np.ones(max(n - 1, 0), bool)
    for col in columns:
        col = np.asarray(col).reshape(n, -1)
        same &= (col[1:] == col[:-1]).all(axis=1)
    new = np.concatenate([[True], ~same])[:n]
    return np.flatnonzero(new), np.cumsum(new) - 1
