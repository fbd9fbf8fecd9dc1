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
from scipy.interpolate import CubicSpline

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
def _spline_operator(base_bytes: bytes) -> np.ndarray:
    """Coefficients (4, n_base - 1, n_base) of the not-a-knot cubic spline as a linear map
    of the values on the grid (the spline of each unit vector)."""
    base = np.frombuffer(base_bytes)
    return CubicSpline(base, np.eye(base.size), axis=0).c


class RowSpline:
    """Not-a-knot cubic splines of values (n, n_base, ...) on the common grid ``base``, one per
    row and trailing component, evaluated at each row's own nodes (:meth:`at`).

    With ``phase`` (a callable ``phase(w) -> (n, len(w))`` or ``(n, k)`` array of the phase
    [rad] to remove), complex values are interpolated as ``values exp(-i phase)`` and
    remodulated at the nodes, so that a fast-turning phase (``exp(i k a)``) is not
    interpolated.
    """

    def __init__(self, base, values, *, phase=None):
        self.base = np.asarray(base, float)
        v = np.asarray(values)
        self.phase, self.tail = phase, v.shape[2:]
        if phase is not None:
            v = v * np.exp(-1j * phase(self.base[None, :])).reshape(
                v.shape[:2] + (1,) * (v.ndim - 2))
        op = _spline_operator(np.ascontiguousarray(self.base).tobytes())   # (4, nb-1, nb)
        n, nb = v.shape[0], self.base.size
        flat = v.reshape(n, nb, -1)
        if np.iscomplexobj(flat):   # real matrix products (BLAS) of the two parts
            coef = (op.reshape(-1, nb) @ flat.real) + 1j * (op.reshape(-1, nb) @ flat.imag)
        else:
            coef = op.reshape(-1, nb) @ flat
        self.coef = coef.reshape(n, 4, nb - 1, -1)                         # (n, 4, nb-1, c)

    def at(self, nodes, rows=None):
        """Values (m, k, ...) at ``nodes`` (m, k) of the rows ``rows`` (default all)."""
        base = self.base
        rows = np.arange(self.coef.shape[0]) if rows is None else np.asarray(rows)
        j = np.clip(np.searchsorted(base, nodes) - 1, 0, base.size - 2)   # (m, k)
        t = nodes - base[j]
        r = rows[:, None]
        out = self.coef[r, 0, j]
        for order in (1, 2, 3):
            out = out * t[..., None] + self.coef[r, order, j]
        out = out.reshape(nodes.shape + self.tail)
        if self.phase is not None:
            out = out * np.exp(1j * self.phase(nodes)).reshape(
                out.shape[:2] + (1,) * (out.ndim - 2))
        return out


def interpolate_rows(base, values, nodes, *, phase=None):
    """Values (n, n_base, ...) given on the common grid ``base`` at each row's ``nodes`` (n, k)
    (:class:`RowSpline`)."""
    return RowSpline(base, values, phase=phase).at(nodes)
