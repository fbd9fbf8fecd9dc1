"""Coupled natural frequencies of the head-sea modes (surge, heave, pitch), compiled.

Each mode's frequency is a fixed point ``w_j = sqrt(lambda_j(C, M + A(w_j)))``: the
eigenvalues of ``(M + A(w))^-1 C`` with the added mass at the mode's own frequency (cubic
spline of the base grid), the mode labelled by the rank of its uncoupled estimate (the
k-th lowest coupled frequency belongs to the mode whose uncoupled one is the k-th lowest).

The 3 x 3 eigenproblem per mode and iteration is solved in closed form inside one compiled
loop over the rows (numpy's batched ``solve`` and ``eig`` on (n, 3, 3, 3) arrays, one call
per iteration, were ~5 % of a best-estimate evaluation; this is ~50 times faster):
the characteristic cubic ``det(K - lambda I)`` by the trigonometric form when its three
roots are real and Cardano's otherwise (then the complex pair's real part, as numpy's
``eig(...).real`` gives), each real root refined by two Newton steps on the cubic (the
roots span four decades on a TLP: surge ~1e-3, heave ~10 (rad/s)^2), and the eigenvector
as the largest cross product of two rows of ``K - lambda I``. Tested against
``numpy.linalg.eig`` on random matrices and, through the frequencies, against roots of
``det(C - w^2 (M + A_solved(w)))`` found by Brent's method (``tests/test_coupled_modes.py``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: fixed-point iterations of the coupled natural frequencies
MODE_ITER = 50
MODE_TOL = 1e-10


@numba.njit(cache=True, nogil=True)
def _cubic_roots(k, out):
    """Real parts of the eigenvalues of the 3 x 3 real ``k`` into ``out`` (3,), ascending."""
    tr = k[0, 0] + k[1, 1] + k[2, 2]
    minors = (k[0, 0] * k[1, 1] - k[0, 1] * k[1, 0] + k[0, 0] * k[2, 2] - k[0, 2] * k[2, 0]
              + k[1, 1] * k[2, 2] - k[1, 2] * k[2, 1])
    det = (k[0, 0] * (k[1, 1] * k[2, 2] - k[1, 2] * k[2, 1])
           - k[0, 1] * (k[1, 0] * k[2, 2] - k[1, 2] * k[2, 0])
           + k[0, 2] * (k[1, 0] * k[2, 1] - k[1, 1] * k[2, 0]))
    c2, c1, c0 = -tr, minors, -det                       # lambda^3 + c2 l^2 + c1 l + c0
    shift = -c2 / 3.0
    p = c1 - c2 * c2 / 3.0
    q = 2.0 * c2 ** 3 / 27.0 - c2 * c1 / 3.0 + c0
    disc = 0.25 * q * q + p ** 3 / 27.0
    real = 3
    if p == 0.0 and q == 0.0:
        out[0] = out[1] = out[2] = shift
    elif disc <= 0.0:
        rad = 2.0 * math.sqrt(-p / 3.0)
        arg = min(1.0, max(-1.0, 3.0 * q / (p * rad)))
        theta = math.acos(arg) / 3.0
        for i in range(3):
            out[i] = shift + rad * math.cos(theta - 2.0 * math.pi * i / 3.0)
    else:                                                # one real root and a complex pair
        root = math.sqrt(disc)
        u = -0.5 * q + root
        v = -0.5 * q - root
        x = math.copysign(abs(u) ** (1.0 / 3.0), u) + math.copysign(abs(v) ** (1.0 / 3.0), v)
        out[0] = shift + x
        out[1] = out[2] = shift - 0.5 * x
        real = 1
    for i in range(real):                                # Newton on the cubic
        lam = out[i]
        for _ in range(2):
            f = ((lam + c2) * lam + c1) * lam + c0
            df = (3.0 * lam + 2.0 * c2) * lam + c1
            if df != 0.0:
                lam -= f / df
        out[i] = lam
    out.sort()


@numba.njit(cache=True, nogil=True)
def _eigenvector(k, lam, out):
    """A unit vector (3,) of the null space of ``k - lam I``: the largest cross product of
    two of its rows (the first unit vector where all vanish)."""
    b = k.copy()
    for i in range(3):
        b[i, i] -= lam
    best = -1.0
    for i, j in ((0, 1), (0, 2), (1, 2)):
        c0 = b[i, 1] * b[j, 2] - b[i, 2] * b[j, 1]
        c1 = b[i, 2] * b[j, 0] - b[i, 0] * b[j, 2]
        c2 = b[i, 0] * b[j, 1] - b[i, 1] * b[j, 0]
        size = c0 * c0 + c1 * c1 + c2 * c2
        if size > best:
            best = size
            out[0], out[1], out[2] = c0, c1, c2
    if best > 0.0:
        out /= math.sqrt(best)
    else:
        out[0], out[1], out[2] = 1.0, 0.0, 0.0


@numba.njit(cache=True, nogil=True)
def _inverse_times(m, c, out):
    """``m^-1 c`` of 3 x 3 real matrices (adjugate over determinant) into ``out``."""
    inv = np.empty((3, 3))
    inv[0, 0] = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    inv[0, 1] = m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]
    inv[0, 2] = m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]
    inv[1, 0] = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    inv[1, 1] = m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]
    inv[1, 2] = m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]
    inv[2, 0] = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    inv[2, 1] = m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]
    inv[2, 2] = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
    det = m[0, 0] * inv[0, 0] + m[0, 1] * inv[1, 0] + m[0, 2] * inv[2, 0]
    for i in range(3):
        for j in range(3):
            out[i, j] = (inv[i, 0] * c[0, j] + inv[i, 1] * c[1, j] + inv[i, 2] * c[2, j]) / det


@numba.njit(cache=True, nogil=True)
def _coupled_kernel(base, coef, mass, stiffness, rank, start, tol, max_iter, lam, vec):
    """Fixed point of every row's three mode frequencies (module docstring); ``coef``
    (4, nb - 1, n, 9) the added mass's spline coefficients (:class:`.spectral_grid.RowSpline`)."""
    n, nb = mass.shape[0], base.size
    w, new, roots, v = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    mp, k = np.empty((3, 3)), np.empty((3, 3))
    for r in range(n):
        for j in range(3):
            w[j] = min(max(start[r, j], base[0]), base[-1])
        for _ in range(max_iter):
            moving = False
            for j in range(3):
                seg = min(max(np.searchsorted(base, w[j]) - 1, 0), nb - 2)
                t = w[j] - base[seg]
                for e in range(9):
                    a = ((coef[0, seg, r, e] * t + coef[1, seg, r, e]) * t
                         + coef[2, seg, r, e]) * t + coef[3, seg, r, e]
                    mp[e // 3, e % 3] = mass[r, e // 3, e % 3] + a
                _inverse_times(mp, stiffness[r], k)
                _cubic_roots(k, roots)
                val = roots[rank[r, j]]
                lam[r, j] = val
                _eigenvector(k, val, v)
                vec[r, 0, j], vec[r, 1, j], vec[r, 2, j] = v[0], v[1], v[2]
                new[j] = min(max(math.sqrt(max(val, 0.0)), base[0]), base[-1])
                if abs(new[j] - w[j]) > tol * max(new[j], 1.0):
                    moving = True
            w[:] = new
            if not moving:
                break


def coupled_frequencies(spline, *, mass, stiffness, start):
    """Coupled natural frequencies (n, 3) [rad/s] and mode shapes (n, 3, 3) (columns).

    ``spline``: the added mass (n, n_base, 3, 3) as a :class:`.spectral_grid.RowSpline` on
    the base grid, whose ends bound the iterates; ``mass``, ``stiffness`` (n, 3, 3);
    ``start`` (n, 3) the uncoupled estimates, which also label the modes. A mode without a
    positive eigenvalue has frequency 0 (as the uncoupled estimate). On designs without
    heave restoring (unacceptable anyway) the labels of the other two modes can alternate
    from one iteration to the next; the iterate after :data:`MODE_ITER` steps is kept for
    them (only the grid's clustering uses it there).
    """
    start = np.asarray(start, float)
    n = start.shape[0]
    rank = np.argsort(np.argsort(start, axis=1, kind="stable"), axis=1).astype(np.int64)
    coef = np.ascontiguousarray(spline.coef.real, dtype=float)
    lam, vec = np.zeros((n, 3)), np.zeros((n, 3, 3))
    _coupled_kernel(np.ascontiguousarray(spline.base, float), coef,
                    np.ascontiguousarray(mass, float), np.ascontiguousarray(stiffness, float),
                    rank, np.ascontiguousarray(start), MODE_TOL, MODE_ITER, lam, vec)
    return np.sqrt(np.maximum(lam, 0.0)), vec
