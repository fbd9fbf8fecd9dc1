"""Compiled (numba) kernels of the batched cylinder solver: the outer Gram sums of one
section, the inner series' vectors and the radial ratio ``K_1/K_0`` or ``I_1/I_0``.

:func:`section_grams` forms, per mode over blocks of :data:`LANES` (hull, row) lanes, the
mode vectors ``b_n = [V_p, wall0, wall1]`` of the evanescent modes, the weights ``1/R_n'``
and the Gram sums ``sum_n (b_n w_n) b_n^T`` (see :mod:`.analytic_batch`):

- the edge transforms of ``k_n s`` (:mod:`.edge`) by Hankel's expansion (``x >= 12``: terms
  k <= 5 everywhere, k = 6..9 below ``x = 60``) and the upward recurrence
  ``J_{mu+1} = (2 mu / x) J_mu - J_{mu-1}``; the power-series values (``x < 12``, a few
  modes per row) written over them, formed inside :func:`section_grams_hulls` by
  :func:`.series_kernels.series_transform`;
- ``sin x, cos x`` from the C library; the side-wall integrals of :mod:`.analytic_batch`;
- ``K_1/K_0`` from the fitted pieces of :mod:`.bessel_tables` below 15 (``frexp`` from the
  bits) and the ratio of the asymptotic series above; below the fitted octaves
  (``k_n a < 2^-13``) the caller passes the values (``ratio_given``);
- the Gram sums accumulated in mode order, :data:`MC` modes per load and store of an
  accumulator, only the upper triangle, mirrored (symmetric in exact arithmetic); the
  far-tail remainder (a Kummer-type estimate, :func:`.series.remainder_window`) in the
  same pass.

No fast-math (no contraction to FMA, no reassociation). Every lane is computed alone, so
the results do not depend on the chunking or order of the hulls. The numpy formulation of
these sums (blocks of points, BLAS products) is the tests' oracle
(``tests/oracles/hydro_numpy.py``): the Gram matrices agree to ~2e-16 of their largest
entry, the far tail's 592-mode sums to ~1.6e-15. ``cache=True`` stores the compiled code
in ``__pycache__``: the first call in a new environment compiles it, later processes load
it (``benchmarks/history_physics.md``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fowt_mdo.physics.hydrodynamics import bessel_tables as bt
from fowt_mdo.physics.hydrodynamics import edge, series_kernels

_OCT_LO, _OCT_HI = bt.FIT_OCTAVES
_PIECES = bt.FIT_PIECES
_MANTISSA = np.int64(0x000FFFFFFFFFFFFF)
_HALF_EXPONENT = np.int64(1022 << 52)
_X_SERIES = edge._X_SERIES
#: (hull, row) lanes processed together: the loops over lanes are what the compiler
#: vectorises, and the Gram accumulators of a block (~70 kB with the remainder) stay in L2
LANES = 32


@njit(cache=True, inline="always")
def _horner(c, t):
    """``sum_k c_k t^k`` for a 1-D array of coefficients, highest power first."""
    total = c[0] * t
    total += c[1]
    for i in range(2, c.size):
        total *= t
        total += c[i]
    return total


@njit(cache=True)
def _points(m, l0, n, lane_a, lane_s, lane_gap, lane_pow, lane_base, k, inv_k, c, sin_h, cos_h,
            amplitude, counts, lams, pref, hankel, phase, ratio_table, ratio_num, ratio_den,
            ratio_given, modes, work, bits, v, w):
    """Mode vectors ``v`` (P+2, lanes) and weights ``1/R'`` ``w`` (2, lanes) of mode ``m`` of
    the ``n`` lanes from ``l0``: Hankel's values everywhere (the caller writes the power-series
    ones); ``work`` (6, lanes) and ``bits`` (2, lanes, int64) scratch."""
    n_p = pref.size
    xa, sin_x, cos_x, inv_x, j_prev, j_cur = work[0], work[1], work[2], work[3], work[4], work[5]
    for j in range(n):
        lane = l0 + j
        pt = lane_base[lane] + m
        x = lane_s[lane] * k[pt]
        xa[j] = lane_a[lane] * k[pt]
        sin_x[j], cos_x[j] = math.sin(x), math.cos(x)
        inv_x[j] = min(inv_k[pt] / lane_s[lane], 1.0 / 12.0)
    col = 0
    for f in range(2):
        h0, h1 = hankel[f, 0], hankel[f, 1]
        cp, sp = phase[f, 0], phase[f, 1]
        for j in range(n):
            lane = l0 + j
            pt = lane_base[lane] + m
            y = 0.125 * inv_x[j]
            yy = y * y
            y3 = yy * yy * yy if lane_s[lane] * k[pt] < 60.0 else 0.0
            p0 = (h0[4] * yy + h0[2]) * yy + h0[0] + y3 * (h0[6] + h0[8] * yy)
            q0 = ((h0[5] * yy + h0[3]) * yy + h0[1] + y3 * (h0[7] + h0[9] * yy)) * y
            p1 = (h1[4] * yy + h1[2]) * yy + h1[0] + y3 * (h1[6] + h1[8] * yy)
            q1 = ((h1[5] * yy + h1[3]) * yy + h1[1] + y3 * (h1[7] + h1[9] * yy)) * y
            cos_chi = cos_x[j] * cp + sin_x[j] * sp
            sin_chi = sin_x[j] * cp - cos_x[j] * sp
            amp = amplitude[f, pt] * lane_pow[f, lane]
            j_prev[j] = (p0 * cos_chi - q0 * sin_chi) * amp
            j_cur[j] = (p1 * sin_chi + q1 * cos_chi) * amp
            v[col, j] = j_prev[j] * pref[col]
        mu = lams[f] + 1.0
        for p in range(1, counts[f]):
            for _ in range(2):               # J_{mu+1} = 2 mu / x J_mu - J_{mu-1}
                two_mu = 2.0 * mu
                for j in range(n):
                    nxt = two_mu * inv_x[j] * j_cur[j] - j_prev[j]
                    j_prev[j] = j_cur[j]
                    j_cur[j] = nxt
                mu += 1.0
            pf = pref[col + p]
            for j in range(n):
                v[col + p, j] = j_prev[j] * pf
        col += counts[f]
    for j in range(n):                       # side-wall integrals
        lane = l0 + j
        pt = lane_base[lane] + m
        cc, ik = c[pt], inv_k[pt]
        v[n_p, j] = cc * (sin_h[pt] - sin_x[j]) * ik
        v[n_p + 1, j] = cc * ((lane_gap[lane] * sin_x[j] + (cos_h[pt] - cos_x[j]) * ik) * ik)
    x_bits = xa.view(np.int64)               # K_1/K_0 of k a, frexp from the bits
    m_bits = bits[0]
    for j in range(n):
        m_bits[j] = (x_bits[j] & _MANTISSA) | _HALF_EXPONENT
    mantissa = m_bits.view(np.float64)
    for j in range(n):
        exponent = ((x_bits[j] >> 52) & 0x7FF) - 1022
        u = (mantissa[j] - 0.5) * (2 * _PIECES)
        iu = np.int64(u)
        piece = min(max(exponent - _OCT_LO, 0), _OCT_HI - _OCT_LO) * _PIECES + iu
        ratio = _horner(ratio_table[piece], 2.0 * (u - iu) - 1.0)
        x = xa[j]
        if x >= 15.0:
            inv = 1.0 / x
            ratio = _horner(ratio_num, inv) / _horner(ratio_den, inv)
        w[0, j] = ratio
    if ratio_given.size:                     # arguments below the fitted octaves
        for j in range(n):
            w[0, j] = ratio_given[(l0 + j) * modes + m]
    for j in range(n):
        lane = l0 + j
        ratio = w[0, j]
        w[0, j] = lane_a[lane] / (-xa[j] * ratio)
        w[1, j] = lane_a[lane] / (-xa[j] / ratio - 1.0)


#: modes whose Gram terms are added to the accumulators in one pass (each entry loaded and
#: stored once per MC modes, the terms still added in mode order)
MC = 4


@njit(cache=True)
def _accumulate4(acc, ltb, vb, n_p, n_k, n):
    """``acc[fam, p, q] += sum_i ltb[i, off + p] vb[i, q]`` over the MC slots, in slot order."""
    for fam, off, size in ((0, 0, n_p), (1, n_p, n_k)):
        for p in range(size):
            l0r, l1r, l2r, l3r = ltb[0, off + p], ltb[1, off + p], ltb[2, off + p], ltb[3, off + p]
            for q in range(p, size):
                a = acc[fam, p, q]
                v0, v1, v2, v3 = vb[0, q], vb[1, q], vb[2, q], vb[3, q]
                for j in range(n):
                    t = a[j]
                    t += l0r[j] * v0[j]
                    t += l1r[j] * v1[j]
                    t += l2r[j] * v2[j]
                    t += l3r[j] * v3[j]
                    a[j] = t


@njit(cache=True)
def _accumulate(acc, ltb, vb, n_p, n_k, n, cnt):
    """:func:`_accumulate4` for the first ``cnt`` slots (the section's last modes)."""
    for i in range(cnt):
        for fam, off, size in ((0, 0, n_p), (1, n_p, n_k)):
            for p in range(size):
                for q in range(p, size):
                    for j in range(n):
                        acc[fam, p, q, j] += ltb[i, off + p, j] * vb[i, q, j]


@njit(cache=True)
def section_grams(lane_a, lane_s, lane_gap, lane_pow, lane_base, k, inv_k, c, sin_h, cos_h,
                  amplitude, modes, counts, lams, pref, hankel, phase, series_index,
                  series_values, lane_series, ratio_table, ratio_num, ratio_den, ratio_given,
                  tail_start, tail_pow, tail_pow_win, tail_zeta, g0, g1):
    """Gram sums of one section, written to ``g0`` (lanes, P, P) and ``g1`` (lanes, P+2, P+2);
    see :func:`.analytic_batch.section_grams`.

    A lane is a (hull, row) pair, ``lane = hull * rows + row``: ``lane_a, lane_s, lane_gap``
    its radius, gap and ``h - s``, ``lane_pow`` (2, lanes) ``s^(1/2 - lam)``, ``lane_base`` the
    row's first point in the section tables ``k, inv_k, c, sin_h, cos_h`` (rows * modes,) and
    ``amplitude`` (2, rows * modes); ``counts``, ``lams`` functions per family and their
    ``lam``, ``pref`` (P,) transform prefactors; ``hankel`` (2, 2, 10) signed Hankel
    coefficients of orders ``lam, lam + 1``, ``phase`` (2, 2) ``cos, sin`` of their phase;
    ``series_index`` (sorted flat point indices ``lane * modes + mode``), ``series_values``
    (P, n) the power-series transforms and ``lane_series`` each lane's first entry in them;
    ``ratio_*`` the ``K_1/K_0`` tables, ``ratio_given`` (lanes * modes,) its values if the
    section has arguments below the fitted octaves, else empty; ``tail_start < 0`` for no
    remainder, else the window's first mode, ``tail_pow`` (P+2, n_win) ``n^decay``,
    ``tail_pow_win`` the same times ``n``, ``tail_zeta`` (P+2, P+2).
    """
    n_lanes = lane_a.size
    n_p = pref.size
    n_k = n_p + 2
    n_win = tail_pow.shape[1]
    rt = np.empty((n_k, LANES))
    work = np.empty((6, LANES))
    bits = np.empty((2, LANES), np.int64)
    acc = np.empty((2, n_k, n_k, LANES))
    rem = np.empty((2, n_k, n_k, LANES))
    ptr = lane_series.copy()
    vb = np.empty((MC, n_k, LANES))          # v, w and lt of the last MC modes
    wb = np.empty((MC, 2, LANES))
    ltb = np.empty((MC, n_k + n_p, LANES))   # v w_0 (P rows), v w_1 (P+2 rows)
    for l0 in range(0, n_lanes, LANES):
        n = min(LANES, n_lanes - l0)
        acc[:] = 0.0
        rem[:] = 0.0
        for m in range(modes):
            slot = m % MC
            v = vb[slot]
            w = wb[slot]
            lt = ltb[slot]
            _points(m, l0, n, lane_a, lane_s, lane_gap, lane_pow, lane_base, k, inv_k, c,
                    sin_h, cos_h, amplitude, counts, lams, pref, hankel, phase, ratio_table,
                    ratio_num, ratio_den, ratio_given, modes, work, bits, v, w)
            for j in range(n):               # power-series values (k s < 12)
                lane = l0 + j
                if ptr[lane] < series_index.size and series_index[ptr[lane]] == lane * modes + m:
                    for p in range(n_p):
                        v[p, j] = series_values[p, ptr[lane]]
                    ptr[lane] += 1
            for p in range(n_k):
                for j in range(n):
                    lt[n_p + p, j] = v[p, j] * w[1, j]
                if p < n_p:
                    for j in range(n):
                        lt[p, j] = v[p, j] * w[0, j]
            if slot == MC - 1:
                _accumulate4(acc, ltb, vb, n_p, n_k, n)
            elif m == modes - 1:
                _accumulate(acc, ltb, vb, n_p, n_k, n, slot + 1)
            t = m - tail_start
            if tail_start >= 0 and t >= 0:   # remainder window
                for p in range(n_k):
                    tp = tail_pow[p, t]
                    for j in range(n):
                        rt[p, j] = v[p, j] * tp
                for fam, off, size in ((0, 0, n_p), (1, n_p, n_k)):
                    for p in range(size):
                        tw = tail_pow_win[p, t]
                        for q in range(p, size):
                            for j in range(n):
                                rem[fam, p, q, j] += lt[off + p, j] * tw * rt[q, j]
        for fam, size, g in ((0, n_p, g0), (1, n_k, g1)):
            for p in range(size):
                for q in range(p, size):
                    for j in range(n):
                        total = acc[fam, p, q, j]
                        if tail_start >= 0:
                            total += rem[fam, p, q, j] / n_win * tail_zeta[p, q]
                        g[l0 + j, p, q] = total
                        g[l0 + j, q, p] = total


@njit(cache=True)
def section_grams_hulls(a, s, depth, s_pow, rows, k, inv_k, c, sin_h, cos_h, amplitude, modes,
                        counts, lams, pref, hankel, phase, series_table, two_pow, ratio_table,
                        ratio_num, ratio_den, ratio_given, tail_start, tail_pow, tail_pow_win,
                        tail_zeta, g0, g1):
    """:func:`section_grams` for the hulls ``a, s`` (``s_pow`` (nc, 2) ``s^(1/2 - lam)``):
    the lane tables and the power-series values of the points ``k s < 12``
    (:func:`.series_kernels.series_transform`, scale ``c_n s``) formed here."""
    nc = a.size
    n_pts = rows * modes
    n_lanes = nc * rows
    n_small = 0
    for i in range(nc):
        for pt in range(n_pts):
            if s[i] * k[pt] < _X_SERIES:
                n_small += 1
    index = np.empty(n_small, np.int64)
    x_small = np.empty(n_small)
    scale = np.empty(n_small)
    j = 0
    for i in range(nc):
        for pt in range(n_pts):
            x = s[i] * k[pt]
            if x < _X_SERIES:
                index[j] = i * n_pts + pt
                x_small[j] = x
                scale[j] = c[pt] * s[i]
                j += 1
    values = np.empty((pref.size, n_small))
    series_kernels.series_transform(x_small, series_table, lams, counts, two_pow, pref, scale,
                                    values)
    lane_a = np.empty(n_lanes)
    lane_s = np.empty(n_lanes)
    lane_gap = np.empty(n_lanes)
    lane_pow = np.empty((2, n_lanes))
    lane_base = np.empty(n_lanes, np.int64)
    lane_series = np.empty(n_lanes, np.int64)
    for lane in range(n_lanes):
        i = lane // rows
        lane_a[lane] = a[i]
        lane_s[lane] = s[i]
        lane_gap[lane] = depth - s[i]
        lane_pow[0, lane] = s_pow[i, 0]
        lane_pow[1, lane] = s_pow[i, 1]
        lane_base[lane] = (lane % rows) * modes
    lane_series[:] = np.searchsorted(index, np.arange(n_lanes) * modes)
    section_grams(lane_a, lane_s, lane_gap, lane_pow, lane_base, k, inv_k, c, sin_h, cos_h,
                  amplitude, modes, counts, lams, pref, hankel, phase, index, values,
                  lane_series, ratio_table, ratio_num, ratio_den, ratio_given, tail_start,
                  tail_pow, tail_pow_win, tail_zeta, g0, g1)


@njit(cache=True, inline="always")
def _ratio_value(xi, table, num, den):
    """``K_1/K_0`` or ``I_1/I_0`` (by the tables) of one ``x`` above the fitted octaves."""
    if xi < 15.0:
        mantissa, exponent = math.frexp(xi)
        u = (mantissa - 0.5) * (2 * _PIECES)
        iu = np.int64(u)
        piece = min(max(exponent - _OCT_LO, 0), _OCT_HI - _OCT_LO) * _PIECES + iu
        return _horner(table[piece], 2.0 * (u - iu) - 1.0)
    inv = 1.0 / xi
    return _horner(num, inv) / _horner(den, inv)


@njit(cache=True)
def bessel_ratio(x, table, num, den, out):
    """``K_1/K_0`` or ``I_1/I_0`` of positive ``x`` (any shape, C order) into ``out``: the
    fitted pieces ``table`` (pieces, degree + 1) below 15, ``num / den`` (Horner, in ``1/x``)
    above (:func:`.bessel_tables.compiled_ratio_constants`); the caller handles arguments
    below the fitted octaves (:func:`.bessel_batch.k1_over_k0`)."""
    xf = x.ravel()
    of = out.ravel()
    for i in range(xf.size):
        of[i] = _ratio_value(xf[i], table, num, den)


@njit(cache=True)
def inner_vectors(a, s, l_pi, sign, table, r_table, r_num, r_den, r_given, e0, e1, w0, w1):
    """Vectors ``e_l`` (nc, L, P+3) of the inner series for m = 0 and 1 (``e0, e1``) and the
    weights ``a / (x I_m'/I_m)`` (nc, L-1) (:func:`.inner_batch.inner_grams`).

    ``l_pi = l pi``, ``sign = (-1)^l``, ``table`` (L, P) :func:`.edge.inner_table`;
    ``I_1/I_0`` of ``x = l pi a / s`` by the ``r_*`` tables, or from ``r_given`` (nc, L-1)
    where it is not empty (arguments below the fitted octaves).
    """
    n_l, n_p = table.shape
    for c in range(a.size):
        sc, ac = s[c], a[c]
        for l in range(n_l):
            lam = l_pi[l] / sc
            if l == 0:
                m_norm = np.sqrt(sc)
                mean = sc / m_norm
                moment2 = sc ** 3.0 / 3.0 / m_norm
                bottom0 = ac * ac / 2.0
                bottom1 = ac ** 3.0 / 4.0
            else:
                m_norm = np.sqrt(sc / 2.0)
                mean = 0.0
                moment2 = 2.0 * sc * sign[l] / (lam * lam) / m_norm
                x = lam * ac
                if r_given.size:
                    r = r_given[c, l - 1]
                else:
                    r = _ratio_value(x, r_table, r_num, r_den)
                bottom0 = ac * r / lam
                bottom1 = (ac * ac) * (1.0 / r - 2.0 / x) / lam
                w0[c, l - 1] = ac / (x * r)
                w1[c, l - 1] = ac / (x / r - 1.0)
            for p in range(n_p):
                v = sc * table[l, p] / m_norm
                e0[c, l, p] = v
                e1[c, l, p] = v
            wall = -ac / (2.0 * sc) * mean
            e0[c, l, n_p + 1] = wall
            e1[c, l, n_p + 1] = wall
            q = -(moment2 - 0.75 * ac * ac * mean) / (2.0 * sc)
            e0[c, l, n_p + 2] = q
            e1[c, l, n_p + 2] = q
            f = sign[l] / m_norm
            e0[c, l, n_p] = f * bottom0
            e1[c, l, n_p] = f * bottom1
