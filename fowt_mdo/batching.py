"""Rows of a batch that are the same design: solve once, copy to the others.

A batch often holds one design several times: the sea states of a design in
:func:`fowt_mdo.evaluate.evaluate_designs` (statics, mooring stiffness and RAOs do not
depend on the wave height), or a hull under several pretensions (the hydrodynamics depends
on the hull alone). The blocks find such rows with :func:`unique_rows` and solve the first
of each; the copies are exact, so a batch gives the same numbers as its rows one by one.
"""

from __future__ import annotations

import numpy as np


def unique_rows(*columns):
    """``(first, inverse)`` of the rows of ``columns`` (arrays with the batch axis first,
    any trailing shape): ``first`` the index of each distinct row's first occurrence, in row
    order, and ``inverse`` such that row ``i`` equals row ``first[inverse[i]]`` exactly."""
    n = len(columns[0])
    table = np.concatenate([np.asarray(c, float).reshape(n, -1) for c in columns], axis=1)
    _, first, inverse = np.unique(table, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    return first[order], rank[np.ravel(inverse)]
