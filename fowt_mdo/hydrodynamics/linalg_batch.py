"""Many small linear systems at once: ``(R + i gamma u u^T) x = b`` with ``R`` real definite.

The Galerkin matrices of :mod:`.analytic_batch` are of this form: ``R = G_out + r u u^T -
G_in`` (outer minus inner Gram plus the propagating mode's real part, symmetric negative
definite), the rank-one imaginary part from the propagating mode. The real systems are
solved (all right-hand sides at once, ``u`` among them) and the imaginary part is added by
the Sherman-Morrison formula
``(R + i g u u^T)^-1 b = R^-1 b - i g z (u . R^-1 b) / (1 + i g u . z)``, ``z = R^-1 u``,
whose denominator has modulus >= 1 for real ``g``, ``u`` and definite ``R``.

:func:`solve_galerkin` does it in one compiled loop over the systems (numba): ``R`` assembled
in the numpy expression's operation order, an LU factorisation with partial pivoting in the
order of OpenBLAS's ``getf2`` (left-looking) and column substitutions as ``getrs``.
``numpy.linalg.solve`` costs ~2 us per 10 x 10 real system (one LAPACK call each, the call
dominating); the loop ~1.4 us with the assembly and the update (300 hulls x 80 frequencies:
0.14 s -> 0.065 s with the assembly formerly in numpy). A Cholesky factorisation of ``-R``
measured ~0.2 ms per hull faster still but moved the forces of these ~1e12-conditioned
systems by up to 2.3e-8 of a band maximum (4 m radius, 2 m draft, 200 m; LAPACK itself is
1.4e-8 from a solve refined with extended-precision residuals); the LU moves them by
<= 3.3e-9. A system with a zero
or non-finite pivot (singular, or NaN input) is handed to :func:`solve_rank_one_update`
(LAPACK, which then raises or returns NaN as before).
"""

from __future__ import annotations

import numpy as np
from numba import njit


def solve_rank_one_update(real, gamma, u, columns):
    """Solve ``(real + i gamma u u^T) x = b`` for real right-hand sides and for ``b = u``
    (numpy/LAPACK; the fallback of :func:`solve_galerkin`).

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


@njit(cache=True)
def _solve_all(outer, inner, coef, gamma, u, columns, x, x_u, failed):
    """The loop of :func:`solve_galerkin` over the (hull, frequency) systems: LU with partial
    pivoting in the order of OpenBLAS's ``getf2`` (left-looking, columns of ``A^T = A``),
    substitutions column by column as ``getrs``."""
    nc, nw, n = u.shape
    nr = columns.shape[3]
    a = np.empty((n, n))                 # a[j] = column j of the matrix (rows contiguous)
    y = np.empty((nr + 1, n))
    piv = np.empty(n, np.int64)
    for c in range(nc):
        for w in range(nw):
            r = coef[c, w]
            for i in range(n):           # R = (G_out + r u u^T) - G_in, stored transposed
                for j in range(n):
                    a[j, i] = (outer[c, w, i, j] + r * u[c, w, i] * u[c, w, j]) - inner[c, i, j]
            ok = True
            for j in range(n):
                b = a[j]
                for i in range(j):       # earlier interchanges on column j
                    t = b[i]
                    b[i] = b[piv[i]]
                    b[piv[i]] = t
                for i in range(1, j):    # U part: b[i] -= L[i, :i] . b[:i]
                    t = 0.0
                    for k in range(i):
                        t += a[k, i] * b[k]
                    b[i] -= t
                for i in range(j, n):    # b[j:] -= L[j:, :j] b[:j]
                    t = 0.0
                    for k in range(j):
                        t += a[k, i] * b[k]
                    b[i] -= t
                jp = j
                for i in range(j + 1, n):
                    if abs(b[i]) > abs(b[jp]):
                        jp = i
                piv[j] = jp
                pivot = b[jp]
                if not (pivot != 0.0 and np.isfinite(pivot)):
                    ok = False
                    break
                if jp != j:              # swap rows j, jp of columns 0..j
                    for k in range(j + 1):
                        t = a[k, j]
                        a[k, j] = a[k, jp]
                        a[k, jp] = t
                inv = 1.0 / pivot
                for i in range(j + 1, n):
                    b[i] *= inv
            if not ok:
                failed[c, w] = True
                continue
            for q in range(nr + 1):
                for i in range(n):
                    y[q, i] = columns[c, w, i, q] if q < nr else u[c, w, i]
                yq = y[q]
                for i in range(n):
                    t = yq[i]
                    yq[i] = yq[piv[i]]
                    yq[piv[i]] = t
                for j in range(n):       # L (unit lower), column by column
                    t = yq[j]
                    for i in range(j + 1, n):
                        yq[i] -= t * a[j, i]
                for j in range(n - 1, -1, -1):   # U, column by column
                    yq[j] /= a[j, j]
                    t = yq[j]
                    for i in range(j):
                        yq[i] -= t * a[j, i]
            ig = 1j * gamma[c, w]
            uz = 0.0
            for i in range(n):
                uz += u[c, w, i] * y[nr, i]
            denom = 1.0 + ig * uz
            f = ig / denom
            for q in range(nr):
                uy = 0.0
                for i in range(n):
                    uy += u[c, w, i] * y[q, i]
                for i in range(n):
                    x[c, w, i, q] = y[q, i] - f * y[nr, i] * uy
            for i in range(n):
                x_u[c, w, i] = y[nr, i] / denom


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
    nc, nw, n = u.shape
    columns = np.broadcast_to(columns, (nc, nw, n, columns.shape[-1]))
    x = np.empty((nc, nw, n, columns.shape[-1]), complex)
    x_u = np.empty((nc, nw, n), complex)
    failed = np.zeros((nc, nw), bool)
    _solve_all(outer, inner, coef, gamma, u, columns, x, x_u, failed)
    if failed.any():
        real = (outer[..., :n, :n] + coef[..., None, None] * u[..., :, None] * u[..., None, :]) \
            - inner[:, None, :n, :n]
        x[failed], x_u[failed] = solve_rank_one_update(real[failed], gamma[failed], u[failed],
                                                       columns[failed])
    return x, x_u
