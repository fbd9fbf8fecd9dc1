"""Pareto sets and hypervolumes of the three figures of merit (all minimised).

A design is *Pareto-optimal* (non-dominated) in a set when no other design of the set is at
least as good in every objective and strictly better in one. The thesis's Pareto counts
(``fowt_mdo/data/README.md``) are non-dominated sets among the *acceptable* designs of one
class; :func:`non_dominated` computes them with pymoo's ``NonDominatedSorting`` (its
first front), which the tests check against the brute-force O(n^2) definition.

Hypervolumes (:func:`hypervolume`) use pymoo's ``HV`` indicator on objectives divided by
stated scales (:data:`HV_SCALES`), against one reference point (:data:`HV_REFERENCE`) in
those scaled units. The scales are the largest displacement and tension an acceptable
design can have (15 000 m^3 of sea water; the breaking load 3050 t over the safety factor
2) and 0.5 g for the acceleration; the reference point 1.1 in each scaled objective lies
beyond every acceptable design, so every acceptable design on a front counts.
"""

from __future__ import annotations

import numpy as np
from pymoo.indicators.hv import HV
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from fowt_mdo.constants import LINE_BREAKING_LOAD, LINE_SAFETY_FACTOR, RHO_WATER, TONNE, VOLUME_MAX, G

#: objective columns of report tables (thesis units), in the order of the objectives
OBJECTIVE_COLUMNS = ("nacelle_rms_acc_g", "displacement_t", "max_tension_t")
#: scale of each objective column for the hypervolume [g, t, t]
HV_SCALES = {"nacelle_rms_acc_g": 0.5,
             "displacement_t": RHO_WATER * VOLUME_MAX / TONNE,
             "max_tension_t": LINE_BREAKING_LOAD / LINE_SAFETY_FACTOR / (TONNE * G)}
#: hypervolume reference point in scaled objectives
HV_REFERENCE = (1.1, 1.1, 1.1)


def non_dominated(objectives, mask=None) -> np.ndarray:
    """Boolean mask of the non-dominated rows of ``objectives`` (minimisation).

    Parameters
    ----------
    objectives : array_like, shape (n, m)
        Objective values; rows with a non-finite value are never non-dominated.
    mask : array_like of bool, shape (n,), optional
        Rows taking part (e.g. the acceptable designs); the others are ``False``.

    Returns
    -------
    numpy.ndarray of bool, shape (n,)
        True for the designs on the first front of the rows taking part. Designs with
        identical objectives do not dominate each other: all of them are kept.
    """
    f = np.atleast_2d(np.asarray(objectives, float))
    take = np.all(np.isfinite(f), axis=1)
    if mask is not None:
        take &= np.asarray(mask, bool)
    out = np.zeros(len(f), bool)
    idx = np.flatnonzero(take)
    if idx.size:
        front = NonDominatedSorting().do(f[idx], only_non_dominated_front=True)
        out[idx[np.asarray(front, int)]] = True
    return out


def scaled(table, scales=None) -> np.ndarray:
    """Objective columns of a report table divided by their scales, shape (n, 3)."""
    scales = HV_SCALES if scales is None else scales
    return np.column_stack([np.asarray(table[c], float) / scales[c] for c in OBJECTIVE_COLUMNS])


def hypervolume(table, *, scales=None, reference=HV_REFERENCE) -> float:
    """Hypervolume of the designs of ``table`` (report units), scaled by ``scales``.

    Parameters
    ----------
    table : pandas.DataFrame
        Rows with the :data:`OBJECTIVE_COLUMNS` (e.g. a Pareto table of
        :func:`fowt_mdo.study.report.report_table`); dominated rows do not change the result.
    scales : dict, optional
        Scale of each objective column (default :data:`HV_SCALES`).
    reference : sequence of float
        Reference point in scaled objectives.

    Returns
    -------
    float
        The hypervolume (0 for an empty table).
    """
    f = scaled(table, scales)
    f = f[np.all(np.isfinite(f), axis=1)]
    if len(f) == 0:
        return 0.0
    return float(HV(ref_point=np.asarray(reference, float))(f))


def dominated_share(a, b) -> float:
    """Fraction of the designs of table ``a`` dominated by some design of table ``b`` (both
    with the :data:`OBJECTIVE_COLUMNS`; NaN if ``a`` is empty)."""
    if a.empty:
        return np.nan
    fa = a[list(OBJECTIVE_COLUMNS)].to_numpy(float)
    fb = b[list(OBJECTIVE_COLUMNS)].to_numpy(float)
    if fb.size == 0:
        return 0.0
    le = np.all(fb[None, :, :] <= fa[:, None, :], axis=2)
    lt = np.any(fb[None, :, :] < fa[:, None, :], axis=2)
    return float(np.mean(np.any(le & lt, axis=1)))


class ParetoArchive:
    """The non-dominated acceptable designs of a stream of batches, kept incrementally.

    The first front of a union is the first front of (first front of one part) union (the
    other part): a design dominated in a part stays dominated in the union, and
    (:func:`non_dominated`) identical objectives do not dominate each other. So a sweep
    keeps only its current front and the batch at hand, its memory bounded by the front and
    the batch whatever the length of the grid, and its work per batch by their sizes (not
    by every design seen so far). ``tests/test_sweep.py`` checks it against
    :func:`non_dominated` of the whole stream.
    """

    def __init__(self, n_objectives: int):
        self.ids = np.zeros(0, np.int64)
        self.objectives = np.zeros((0, int(n_objectives)))
        self.n_seen = 0
        self.n_acceptable = 0

    def add(self, ids, objectives, acceptable) -> None:
        """Take a batch: case ``ids`` (k,), ``objectives`` (k, m), ``acceptable`` (k,)."""
        ids = np.asarray(ids, np.int64).ravel()
        f = np.asarray(objectives, float).reshape(len(ids), -1)
        ok = np.asarray(acceptable, bool).ravel() & np.all(np.isfinite(f), axis=1)
        self.n_seen += len(ids)
        self.n_acceptable += int(ok.sum())
        if not ok.any():
            return
        ids = np.concatenate([self.ids, ids[ok]])
        f = np.concatenate([self.objectives, f[ok]])
        keep = non_dominated(f)
        order = np.argsort(ids[keep], kind="stable")
        self.ids, self.objectives = ids[keep][order], f[keep][order]
