"""Many small linear systems at once: ``(R + i gamma u u^T) x = b`` with ``R`` real definite.

The Galerkin matrices of :mod:`.analytic_batch` are of this form: ``R = G_out + r u u^T -
G_in`` (outer minus inner Gram plus the propagating mode's real part, symmetric negative
definite), the rank-one imaginary part from the propagating mode. The real systems are
solved (all right-hand sides at once, ``u`` among them) by LAPACK through
``numpy.linalg.solve`` and the imaginary part is added by the Sherman-Morrison formula
``(R + i g u u^T)^-1 b = R^-1 b - i g z (u . R^-1 b) / (1 + i g u . z)``, ``z = R^-1 u``,
whose denominator has modulus >= 1 for real ``g``, ``u`` and definite ``R``. A singular
system or one with NaN entries raises or returns NaN as LAPACK does.
"""

from __future__ import annotations

import numpy as np


def solve_rank_one_update(real, gamma, u, columns):
    """Solve ``(real + i gamma u u^T) x = b`` for real right-hand sides and for ``b = u``
    (numpy/LAPACK).

    Parameters
    ----------
    real : ndarray (..., n, n)
        real symmetric definite part.
    gamma : ndarray (...)
        coefficient of the rank-one imaginary part.
    u : ndarray (..., n)
    columns : ndarray (..., n, r)
        real right-hand sides (broadcast against ``u``).

    Returns
    -------
    x : ndarray (..., n, r) complex
        solutions for ``columns``.
    x_u : ndarray (..., n) complex
        solution for ``b = u``.
    """
    columns = np.broadcast_to(columns, u.shape + columns.shape[-1:])
    y = np.linalg.solve(real, np.concatenate([columns, u[..., None]], axis=-1))
    z = y[..., -1]
    ig = 1j * gamma
    denom = 1.0 + ig * np.sum(u * z, axis=-1)
    uy = np.einsum("...n,...nr->...r", u, y[..., :-1])
    x = y[..., :-1] - (ig / denom)[..., None, None] * z[..., :, None] * uy[..., None, :]
    return x, z / denom[..., None]


def solve_galerkin(outer, inner, coef, gamma, u, columns):
    """Solve ``(R + i gamma u u^T) x = b``, ``R = (outer + coef u u^T) - inner`` (the leading
    n x n blocks), for real right-hand sides and for ``b = u``.

    Parameters
    ----------
    outer : ndarray (nc, n_w, K, K), K >= n
    inner : ndarray (nc, K', K'), K' >= n
    coef, gamma : ndarray (nc, n_w)
        real and imaginary coefficient of ``u u^T``.
    u : ndarray (nc, n_w, n)
    columns : ndarray broadcasting to (nc, n_w, n, r)

    Returns
    -------
    x : ndarray (nc, n_w, n, r) complex
    x_u : ndarray (nc, n_w, n) complex
    """
    n = u.shape[-1]
    real = (outer[..., :n, :n] + coef[..., None, None] * u[..., :, None] * u[..., None, :]) \
        - inner[:, None, :n, :n]
    return solve_rank_one_update(real, gamma, u, columns)
