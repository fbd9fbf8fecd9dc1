"""Inner series of the batched cylinder solver (the region under the hull) and its Gram sums.

Under the hull (gap ``s``) the vertical modes are ``Y_l = cos(l pi u / s) / M_l``
(``M_0 = sqrt(s)``, ``M_l = sqrt(s/2)``, eigenvalues ``lam_l = l pi / s``) and the radial
functions ``I_m(lam_l r)/I_m(lam_l a)``. The vector of mode ``l`` is
``e_l = [W_p, Y_l(s) bottom_l, Qh_l, Qp_l]``: ``W_pl = int q_p Y_l`` (the edge basis,
:func:`.edge.inner_table`), ``bottom_l = int_0^a I_m(lam r)/I_m(lam a) r^(m+1) dr``
(``a^2/2``, ``a^3/4`` for l = 0; ``a^(m+1) I_{m+1}/I_m / lam`` else), and ``Qh, Qp`` the
projections of the heave and pitch particular solutions' radial velocity on ``Y_l``; the
Gram sum is ``sum_l e_l e_l^T / rho_l'``, ``rho_l' = lam I_m'(lam a)/I_m(lam a)``, with the
remainder estimate of :func:`.series.remainder_window`. The constant mode of m = 0
(``rho_0' = 0``) is left out (its coefficient is an unknown of the heave system); for
m = 1 it adds ``a e_0 e_0^T``.

The vectors and weights come from the compiled :func:`.kernels.inner_vectors`; the Gram
products are BLAS calls in the layout ``e`` (nc, L, P+3), one product per hull: the sums of
the bottom row cancel to ~1e-7 of their terms, so another summation order would move the
results by ~1e-8.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from fowt_mdo.physics.hydrodynamics import bessel_batch, bessel_tables, edge, kernels

_NO_RATIOS = np.empty((0, 0))


def gram(vectors, weight):
    """``sum_n w_n v_n v_n^T``: vectors (..., n, K), weight (..., n) -> (..., K, K)."""
    return np.swapaxes(vectors * weight[..., None], -1, -2) @ vectors


def gram_with_remainder(vectors, weight, window, zeta):
    """:func:`gram` plus the remainder estimate, with the window and zeta factors of
    :func:`.series.remainder_window`, for vectors (..., n, K)."""
    start, n_pow, n_win = window
    scaled = vectors[..., start:, :] * n_pow.T
    coef = gram(scaled, weight[..., start:] * n_win) / n_win.size
    return gram(vectors, weight) + coef * zeta


@lru_cache(maxsize=4)
def _inner_constants(n_series):
    """``l pi`` and ``(-1)^l``, l < n_series."""
    l_idx = np.arange(n_series)
    return l_idx * np.pi, 1.0 - 2.0 * (l_idx % 2)


def inner_grams(tab, a, s):
    """Inner Gram (nc, P+3, P+3) and ``e_0`` (nc, P+3) for m = 0 and 1 of the hulls (radius
    ``a``, gap ``s``) at the depth of the tables ``tab`` (:func:`.series.depth_tables`).

    ``I_1/I_0`` of arguments below the fitted octaves (``pi a / s < 2^-13``, radii below
    ~4e-5 of the gap) comes from :func:`.bessel_batch.i1_over_i0` (scipy's values there).
    """
    n_series, counts = tab.opts["n_series"], tab.opts["n_edge"]
    n_p = sum(counts)
    l_pi, sign = _inner_constants(n_series)
    given = _NO_RATIOS
    if bessel_tables.below_fitted_octaves(l_pi[1] / s.max() * a.min()):
        given = bessel_batch.i1_over_i0(l_pi[1:] / s[:, None] * a[:, None])
    e = [np.empty((a.size, n_series, n_p + 3)) for _ in (0, 1)]
    weights = [np.empty((a.size, n_series - 1)) for _ in (0, 1)]
    kernels.inner_vectors(a, s, l_pi, sign, edge.inner_table(n_series, counts),
                          *bessel_tables.compiled_ratio_constants("i", -1.0), given, *e,
                          *weights)
    out = []
    for m in (0, 1):
        g = gram_with_remainder(e[m][:, 1:], weights[m], tab.inner_window, tab.inner_zeta)
        e0 = e[m][:, 0].copy()
        if m == 1:
            g = g + e0[:, :, None] * e0[:, None, :] * a[:, None, None]
        out.append((g, e0))
    return out
