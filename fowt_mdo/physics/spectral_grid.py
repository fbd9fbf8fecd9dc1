"""Frequency grids that resolve each design's resonances, and coefficients interpolated onto them.

A lightly damped resonance inside the wave spectrum is a peak of half-width
``gamma = zeta w_n`` (half-power), often narrower than the 0.05 rad/s spacing of the
uniform grid: the trapezoidal rule on that grid then misses or overshoots most of the
peak's variance (18 % of the heave RMS of a slack design at Hs 6 m; the 95th percentile of
the error over random designs 55 %, issue 13). The resolved grid places a fixed number of
points per design (array shapes do not change from one evaluation to the next) by
equidistributing the monitor density

    m(w) = alpha / (w_hi - w_lo) + sum_j beta_j [ c gamma_j / (pi ((w - w_j)^2 + gamma_j^2))
                                               + (1 - c) / (L_j sqrt((w - w_j)^2 + gamma_j^2)) ]

(``alpha`` :data:`UNIFORM_SHARE`, ``beta_j = (1 - alpha) / 3``, ``c`` :data:`CORE_SHARE`,
``L_j`` normalising the logarithmic part over the band)

on ``[w_lo, w_hi]``: a uniform part, and per coupled natural frequency ``w_j`` with the
half-width ``gamma_j`` of its peak a Cauchy (Lorentzian) core and a logarithmic part
``1 / sqrt((w - w_j)^2 + gamma_j^2)`` for its tails (a resonance's ``1 / (w - w_j)^2`` flanks
carry ~20 % of its variance at ``zeta = 1 %`` and must be resolved at every distance from
the peak: nodes spaced in proportion to that distance). Node ``i`` solves
``F(w_i) = i / (N - 1)`` with ``F`` the normalised integral of the density, in closed form
(arctangents and inverse hyperbolic sines). The integrals over the grid are the
trapezoidal rule in the node index, ``integral f dw = integral f (dw/ds) ds`` with the
exact ``dw/ds = 1 / m``: weights ``ds / m(w_i)``. Near a peak the core's nodes follow
``w = w_j + gamma_j tan(theta)`` with ``theta`` uniform, the change of variable that makes a
Lorentzian constant; a pure Lorentzian is integrated to ~1e-5 on 160 nodes for every
``zeta`` from 1e-5 to 3e-2 (the trapezoidal rule in w on the same nodes: 1-9 %; on the
uniform 80 points: up to 200 %). The nodes and weights are smooth functions of ``w_j``
and ``gamma_j`` (no branch; Newton converged to ~1 ulp), so finite differences of the RMS
values stay smooth.

The hydrodynamic coefficients are solved on the uniform base grid (one batched solve
shared by all designs) and interpolated onto each design's nodes with a cubic spline per
coefficient (``scipy.interpolate.CubicSpline``, not-a-knot): A, B, X vary on scales of
several tenths of rad/s, where the spline's error (fourth order in the 0.05 rad/s spacing)
is ~1e-5 relative; quantities whose phase turns with ``k a`` (the wave at the hull's wall)
are demodulated before and remodulated after (:func:`interpolate_rows`). Tested against
coefficients solved at the nodes themselves (``tests/test_spectral_grid.py``).
"""

from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np

#: share of the nodes spread uniformly over the band (the rest is split among the peaks)
UNIFORM_SHARE = 0.4
#: share of a peak's nodes in its Cauchy core (the rest spread logarithmically in its tails)
CORE_SHARE = 0.5
#: at most this many safeguarded Newton steps per node (~3-6 are taken: tested)
NODE_ITERATIONS = 100
#: half-widths are kept within [MIN_WIDTH, MAX_WIDTH] x w_j (a zero-damping peak is a
#: Dirac the reference grids could not resolve either; a very wide one is no peak)
MIN_WIDTH = 1e-5
MAX_WIDTH = 0.5


@numba.njit(cache=True, nogil=True)
def _density(w, lo, span, c, g, wc, wl, base_c, base_l):
    """Unnormalised integral from ``lo`` of the monitor density, and the density, at ``w``."""
    f = UNIFORM_SHARE * (w - lo) / span
    m = UNIFORM_SHARE / span
    for q in range(c.size):
        x = (w - c[q]) / g[q]
        root = np.sqrt(1.0 + x * x)
        f += wc[q] / np.pi * (np.arctan(x) - base_c[q]) + wl[q] * (np.arcsinh(x) - base_l[q])
        m += wc[q] / np.pi / (g[q] * root * root) + wl[q] / (g[q] * root)
    return f, m


@numba.njit(cache=True, nogil=True)
def _nodes_kernel(lo, hi, centres, widths, shares, n_points, out, weights):
    """Nodes and weights of every row: node i solves ``F(w) = i / (N - 1)`` by Newton's method
    from node i - 1, safeguarded by bisection inside its bracket, to ~1 ulp of F; its weight
    is ``ds / m(w_i)`` (the trapezoidal rule in the node index), halved at the ends."""
    n, p = centres.shape
    span = hi - lo
    for r in range(n):
        c, g = centres[r], widths[r]
        base_c, base_l = np.empty(p), np.empty(p)
        wc, wl = np.empty(p), np.empty(p)
        for q in range(p):
            base_c[q] = np.arctan((lo - c[q]) / g[q])
            base_l[q] = np.arcsinh((lo - c[q]) / g[q])
            wc[q] = shares[r, q] * CORE_SHARE
            wl[q] = shares[r, q] * (1.0 - CORE_SHARE) / (np.arcsinh((hi - c[q]) / g[q]) - base_l[q])
        total = _density(hi, lo, span, c, g, wc, wl, base_c, base_l)[0]
        ds = total / (n_points - 1)
        w = lo
        for i in range(n_points):
            if i == n_points - 1:
                w = hi
            elif i > 0:
                target = total * i / (n_points - 1)
                a, b = w, hi
                for _ in range(NODE_ITERATIONS):
                    f, m = _density(w, lo, span, c, g, wc, wl, base_c, base_l)
                    gap = f - target
                    if gap < 0.0:
                        a = w
                    else:
                        b = w
                    if abs(gap) <= 4e-16 * total:
                        break
                    step = w - gap / m
                    w = step if a < step < b else 0.5 * (a + b)
            out[r, i] = w
            weights[r, i] = ds / _density(w, lo, span, c, g, wc, wl, base_c, base_l)[1]
        weights[r, 0] *= 0.5
        weights[r, n_points - 1] *= 0.5


def resolved_grid(n_points: int, lo: float, hi: float, centres, widths):
    """Nodes (n, n_points), ascending from ``lo`` to ``hi``, clustered at each design's peaks,
    and their quadrature weights (n, n_points): ``integral f dw ~ sum_i weights_i f(w_i)``.

    Parameters
    ----------
    n_points : int
        nodes per design (>= 8).
    lo, hi : float
        band [rad/s].
    centres, widths : array_like (n, p)
        natural frequencies [rad/s] and half-widths [rad/s] of the peaks; a centre outside
        the band still attracts nodes to the band's end nearest to it, smoothly.
    """
    c = np.ascontiguousarray(centres, dtype=float)
    g = np.clip(np.asarray(widths, float), MIN_WIDTH * np.maximum(c, lo),
                MAX_WIDTH * np.maximum(c, lo))
    shares = np.full(c.shape, (1.0 - UNIFORM_SHARE) / c.shape[1])
    out = np.empty((c.shape[0], int(n_points)))
    weights = np.empty_like(out)
    _nodes_kernel(float(lo), float(hi), c, np.ascontiguousarray(g), shares, int(n_points), out,
                  weights)
    return out, weights


@lru_cache(maxsize=8)
def _spline_system(base_bytes: bytes):
    """The not-a-knot spline's tridiagonal system for the slopes on the grid (as
    ``scipy.interpolate.CubicSpline`` builds it), factored once (Thomas's algorithm): the
    grid, its steps, the sub-diagonal, the eliminated super-diagonal and the pivots' inverses."""
    x = np.frombuffer(base_bytes).copy()
    if x.size < 4 or np.any(np.diff(x) <= 0):
        raise ValueError("a row spline needs at least 4 ascending grid points")
    dx = np.diff(x)
    n = x.size
    sub, diag, sup = np.zeros(n), np.zeros(n), np.zeros(n)
    diag[0], sup[0] = dx[1], x[2] - x[0]
    sub[1:-1], diag[1:-1], sup[1:-1] = dx[1:], 2.0 * (dx[:-1] + dx[1:]), dx[:-1]
    sub[-1], diag[-1] = x[-1] - x[-3], dx[-2]
    elim, inv = np.zeros(n), np.zeros(n)
    inv[0] = 1.0 / diag[0]
    elim[0] = sup[0] * inv[0]
    for k in range(1, n):
        inv[k] = 1.0 / (diag[k] - sub[k] * elim[k - 1])
        elim[k] = sup[k] * inv[k]
    return x, dx, sub, elim, inv


@numba.njit(cache=True, nogil=True)
def _spline_coefficients(x, dx, sub, elim, inv, values, out):
    """Not-a-knot cubic spline coefficients ``out`` (4, nb - 1, n, c) of ``values`` (n, nb, c)
    (real or complex): the slopes by the factored tridiagonal system of
    :func:`_spline_system`, then each interval's cubic in ``t = w - x_k`` (scipy's layout:
    ``c[0] t^3 + c[1] t^2 + c[2] t + c[3]``)."""
    n, nb, nc = values.shape
    slope = np.empty(nb - 1, values.dtype)
    d = np.empty(nb, values.dtype)
    for r in range(n):
        for c in range(nc):
            for k in range(nb - 1):
                slope[k] = (values[r, k + 1, c] - values[r, k, c]) / dx[k]
            span0, span1 = x[2] - x[0], x[-1] - x[-3]
            rhs = ((dx[0] + 2.0 * span0) * dx[1] * slope[0] + dx[0] ** 2 * slope[1]) / span0
            d[0] = rhs * inv[0]
            for k in range(1, nb - 1):
                rhs = 3.0 * (dx[k] * slope[k - 1] + dx[k - 1] * slope[k])
                d[k] = (rhs - sub[k] * d[k - 1]) * inv[k]
            rhs = (dx[-1] ** 2 * slope[-2] + (2.0 * span1 + dx[-1]) * dx[-2] * slope[-1]) / span1
            d[nb - 1] = (rhs - sub[nb - 1] * d[nb - 2]) * inv[nb - 1]
            for k in range(nb - 2, -1, -1):
                d[k] -= elim[k] * d[k + 1]
            for k in range(nb - 1):
                t = (d[k] + d[k + 1] - 2.0 * slope[k]) / dx[k]
                out[0, k, r, c] = t / dx[k]
                out[1, k, r, c] = (slope[k] - d[k]) / dx[k] - t
                out[2, k, r, c] = d[k]
                out[3, k, r, c] = values[r, k, c]


@numba.njit(cache=True, nogil=True)
def _spline_kernel(base, coef, rows, nodes, out):
    """``out[i, k] = spline of row rows[i] at nodes[i, k]`` (every component), Horner's rule
    on the interval's coefficients ``coef`` (4, nb - 1, n, c); the interval as
    ``searchsorted(base, w) - 1`` clipped to the ends (extrapolation by the end cubics)."""
    nb = base.size
    for i in range(rows.size):
        r = rows[i]
        for k in range(nodes.shape[1]):
            w = nodes[i, k]
            seg = min(max(np.searchsorted(base, w) - 1, 0), nb - 2)
            t = w - base[seg]
            for c in range(coef.shape[3]):
                out[i, k, c] = ((coef[0, seg, r, c] * t + coef[1, seg, r, c]) * t
                                + coef[2, seg, r, c]) * t + coef[3, seg, r, c]


class RowSpline:
    """Not-a-knot cubic splines of values (n, n_base, ...) on the common grid ``base``, one per
    row and trailing component, evaluated at each row's own nodes (:meth:`at`).

    The coefficients of all rows and components (:func:`_spline_coefficients`, the slopes'
    tridiagonal system factored once per grid) are stored as ``coef`` (4, n_base - 1, n, c)
    (power of the local variable, interval, row, component); :meth:`at` evaluates them in
    a compiled loop (:func:`_spline_kernel`). Equal to ``scipy.interpolate.CubicSpline``
    (not-a-knot) to rounding (``tests/test_spectral_grid.py``).

    With ``phase`` (a callable ``phase(w) -> (n, len(w))`` or ``(n, k)`` array of the phase
    [rad] to remove), complex values are interpolated as ``values exp(-i phase)`` and
    remodulated at the nodes, so that a fast-turning phase (``exp(i k a)``) is not
    interpolated.
    """

    def __init__(self, base, values, *, phase=None):
        self.base = np.ascontiguousarray(base, dtype=float)
        v = np.asarray(values)
        self.phase, self.tail = phase, v.shape[2:]
        if phase is not None:
            v = v * np.exp(-1j * phase(self.base[None, :])).reshape(
                v.shape[:2] + (1,) * (v.ndim - 2))
        n, nb = v.shape[0], self.base.size
        flat = np.ascontiguousarray(v.reshape(n, nb, -1))
        flat = flat.astype(complex if np.iscomplexobj(flat) else float, copy=False)
        self.coef = np.empty((4, nb - 1, n, flat.shape[2]), flat.dtype)    # (4, nb-1, n, c)
        _spline_coefficients(*_spline_system(self.base.tobytes()), flat, self.coef)

    def at(self, nodes, rows=None):
        """Values (m, k, ...) at ``nodes`` (m, k) of the rows ``rows`` (default all)."""
        nodes = np.ascontiguousarray(nodes, dtype=float)
        n = self.coef.shape[2]
        rows = np.arange(n) if rows is None else np.asarray(rows)
        out = np.empty(nodes.shape + (self.coef.shape[3],), self.coef.dtype)
        _spline_kernel(self.base, self.coef, rows.astype(np.int64), nodes, out)
        out = out.reshape(nodes.shape + self.tail)
        if self.phase is not None:
            out = out * np.exp(1j * self.phase(nodes)).reshape(
                out.shape[:2] + (1,) * (out.ndim - 2))
        return out


def interpolate_rows(base, values, nodes, *, phase=None):
    """Values (n, n_base, ...) given on the common grid ``base`` at each row's ``nodes`` (n, k)
    (:class:`RowSpline`)."""
    return RowSpline(base, values, phase=phase).at(nodes)
