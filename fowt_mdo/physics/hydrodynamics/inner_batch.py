"""Inner series of the batched cylinder solver (the region under the hull), and the Gram sums.

Split from :mod:`.analytic_batch` (which re-exports :func:`_inner_grams`): the numpy
reference :func:`_inner_grams_numpy` and the compiled path :func:`_inner_grams`, whose
vectors and weights come from :func:`.kernels.inner_vectors` (the same operations in the same order;
~45 numpy calls on (nc, 800) arrays, with ``I_1/I_0``, replaced by one call: 0.57 -> 0.25 ms
for one hull, measured on a 2-core AMD EPYC). The Gram products stay BLAS calls in the
reference's memory layout: their bottom-row sums cancel to ~1e-7 of their terms, so another
summation order would move the results by ~1e-8.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from fowt_mdo.physics.hydrodynamics import bessel_batch, edge, kernels


def _gram(vectors, weight):
    """``sum_n w_n v_n v_n^T`` as :func:`.analytic._gram`: vectors (..., n, K), weight (..., n)."""
    return np.swapaxes(vectors * weight[..., None], -1, -2) @ vectors


def _gram_with_remainder(vectors, weight, window, zeta):
    """:func:`.analytic._gram_with_remainder` for vectors (..., n, K), with the window and
    zeta factors of :func:`_remainder_window`."""
    start, n_pow, n_win = window
    scaled = vectors[..., start:, :] * n_pow.T
    coef = _gram(scaled, weight[..., start:] * n_win) / n_win.size
    return _gram(vectors, weight) + coef * zeta


def _inner_grams(tab, a, s):
    """:func:`_inner_grams_numpy` with its vectors and weights from the compiled
    :func:`.kernels.inner_vectors` (the same operations in the same order; the Gram products stay
    BLAS calls in the same layout): 0.57 -> 0.2 ms for a single hull. Radii below ~4e-5 of
    the gap (``K_1/K_0`` arguments below the fitted octaves) take the numpy path."""
    n_series, counts = tab.opts["n_series"], tab.opts["n_edge"]
    if np.pi * a.min() / s.max() < 2.0 ** (bessel_batch._FIT_OCTAVES[0]):
        return _inner_grams_numpy(tab, a, s)
    n_p = sum(counts)
    l_pi, sign = _inner_constants(n_series)
    e = [np.empty((a.size, n_series, n_p + 3)) for _ in (0, 1)]
    weights = [np.empty((a.size, n_series - 1)) for _ in (0, 1)]
    kernels.inner_vectors(a, s, l_pi, sign, edge.inner_table(n_series, counts),
                          *bessel_batch._compiled_ratio_constants("i", -1.0), *e, *weights)
    out = []
    for m in (0, 1):
        gram = _gram_with_remainder(e[m][:, 1:], weights[m], tab.inner_window, tab.inner_zeta)
        e0 = e[m][:, 0].copy()
        if m == 1:
            gram = gram + e0[:, :, None] * e0[:, None, :] * a[:, None, None]
        out.append((gram, e0))
    return out


@lru_cache(maxsize=4)
def _inner_constants(n_series):
    """``l pi`` and ``(-1)^l``, l < n_series, as :func:`_inner_grams_numpy` forms them."""
    l_idx = np.arange(n_series)
    return l_idx * np.pi, 1.0 - 2.0 * (l_idx % 2)


def _inner_grams_numpy(tab, a, s):
    """Inner Gram and ``e_0`` for m = 0 and 1 as :func:`.analytic._inner_grams`, batched:
    (nc, P+3, P+3) and (nc, P+3).

    The same operations in the same order and memory layout (``e`` as (nc, L, P+3), one
    product per hull): the sums of its bottom row cancel to ~1e-7 of their terms, so any
    other summation order moves the results by ~1e-8 (measured with a reformulation as
    products with hull-independent profiles, 0.2 ms per hull faster).
    """
    n_series, counts = tab.opts["n_series"], tab.opts["n_edge"]
    n_p = sum(counts)
    l_idx = np.arange(n_series)
    sign = 1.0 - 2.0 * (l_idx % 2)
    sc, ac = s[:, None], a[:, None]
    lam = l_idx * np.pi / sc
    m_norm = np.where(l_idx == 0, np.sqrt(sc), np.sqrt(sc / 2.0))
    mean = np.where(l_idx == 0, sc / m_norm, 0.0)
    lam_safe = np.where(l_idx == 0, 1.0, lam)
    moment2 = np.where(l_idx == 0, sc**3 / 3.0, 2.0 * sc * sign / lam_safe**2) / m_norm
    x = lam[:, 1:] * ac
    r = bessel_batch.i1_over_i0(x)
    next_ratio, dlog = (r, 1.0 / r - 2.0 / x), (x * r, x / r - 1.0)
    e = np.empty((a.size, n_series, n_p + 3))
    e[:, :, :n_p] = s[:, None, None] * edge.inner_table(n_series, counts) / m_norm[:, :, None]
    e[:, :, n_p + 1] = -ac / (2.0 * sc) * mean
    e[:, :, n_p + 2] = -(moment2 - 0.75 * ac * ac * mean) / (2.0 * sc)
    out = []
    for m in (0, 1):
        bottom = np.empty_like(lam)
        bottom[:, 0] = a**2 / 2.0 if m == 0 else a**3 / 4.0
        bottom[:, 1:] = ac ** (m + 1) * next_ratio[m] / lam[:, 1:]
        e[:, :, n_p] = sign / m_norm * bottom
        gram = _gram_with_remainder(e[:, 1:], ac / dlog[m], tab.inner_window, tab.inner_zeta)
        e0 = e[:, 0].copy()
        if m == 1:
            gram = gram + e0[:, :, None] * e0[:, None, :] * a[:, None, None]
        out.append((gram, e0))
    return out
