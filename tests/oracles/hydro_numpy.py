"""numpy formulations of the batched cylinder solver's compiled kernels (the tests' oracle).

The same formulas as :mod:`fowt_mdo.physics.hydrodynamics.kernels`,
:mod:`~fowt_mdo.physics.hydrodynamics.series_kernels` and the compiled paths of
:mod:`~fowt_mdo.physics.hydrodynamics.bessel_batch` and
:mod:`~fowt_mdo.physics.hydrodynamics.inner_batch`, in numpy over whole arrays and in the same
operation order, with the product's coefficient tables
(:mod:`~fowt_mdo.physics.hydrodynamics.bessel_tables`):

- the edge transforms of ``k s``: Hankel's expansion (``x >= 12``) as Horner polynomials in
  ``1/x^2`` with the phase of order ``lam + 1`` from that of ``lam`` and ``cos(x - phi)`` by
  angle addition, the upward recurrence; the power series (``x < 12``) at the two highest
  orders of each family and the downward recurrence;
- ``I_mu(x) e^-x`` of the propagating mode: power series below 30, asymptotic series above;
- ``K_1/K_0``, ``I_1/I_0``: the fitted pieces below 15, the asymptotic series' ratio above;
- the Gram sums of a section of the outer series by blocks of points and BLAS products,
  and the inner series' vectors and Gram sums.

``tests/test_hydro_analytic.py`` compares the compiled code with these functions, as they
are and re-executed with every transcendental one ulp off (``tests/ulp_twin.py``: this
module must be importable on its own, and its globals ``edge``, ``np`` are what a twin
replaces). The product does not import this module.
"""

from __future__ import annotations

import numpy as np

from fowt_mdo.physics.hydrodynamics import bessel_tables as bt
from fowt_mdo.physics.hydrodynamics import edge
from fowt_mdo.physics.hydrodynamics.inner_batch import gram_with_remainder

#: points per block of the numpy section sums
BLOCK_POINTS = 12288


def _horner(coefficients, t):
    """``sum_k c_k t^k`` with ``coefficients`` highest power first (a sequence of scalars, or
    of arrays broadcasting with ``t``)."""
    total = coefficients[0] * t
    total += coefficients[1]
    for c in coefficients[2:]:
        total *= t
        total += c
    return total


def hankel_amplitudes(x):
    """``sqrt(2 / (pi x)) x^-lam`` of every family: Hankel's amplitude times the transform's
    ``x^-lam`` (the argument ``amplitudes`` of :func:`cosine_transform`, without a scale)."""
    return [np.sqrt(2.0 / np.pi) * x ** -(lam + 0.5) for lam in edge.FAMILIES]


def _hankel_start(lam, y, yy, y3_near, cos_x, sin_x, amplitude):
    """``J_lam`` and ``J_lam+1`` times ``amplitude / sqrt(2 / (pi x))`` from Hankel's
    expansion: terms k <= 5 everywhere, k = 6..9 weighted by ``y3_near`` (``y^6`` where
    ``x < 60``, else 0; None if no argument is below 60), the truncations of
    :func:`.edge._hankel_asymptotic`. The phase of order ``lam + 1`` is that of ``lam`` - pi/2."""
    pq = []
    for mu in (lam, lam + 1.0):
        c = bt.hankel_coefficients(mu, 10) * np.where(np.arange(10) % 4 < 2, 1.0, -1.0)
        p = _horner((c[4], c[2], c[0]), yy)
        q = _horner((c[5], c[3], c[1]), yy)
        if y3_near is not None:
            p += y3_near * (c[6] + c[8] * yy)
            q += y3_near * (c[7] + c[9] * yy)
        q *= y
        pq.append((p, q))
    phi = (0.5 * lam + 0.25) * np.pi
    cos_chi = cos_x * np.cos(phi) + sin_x * np.sin(phi)
    sin_chi = sin_x * np.cos(phi) - cos_x * np.sin(phi)
    (p0, q0), (p1, q1) = pq
    j0 = p0 * cos_chi - q0 * sin_chi
    j1 = p1 * sin_chi + q1 * cos_chi
    j0 *= amplitude
    j1 *= amplitude
    return j0, j1


def cosine_transform(x, counts, trig, inv_x, amplitudes, scale, out, series=None):
    """``scale int_0^1 q(t) cos(x t) dt`` of every basis function, written to ``out``.

    Parameters
    ----------
    x : ndarray
        positive arguments (``k s``), any shape.
    counts : tuple of int
        functions per family (:data:`.edge.FAMILIES`).
    trig : (ndarray, ndarray)
        ``sin x`` and ``cos x``.
    inv_x : ndarray
        ``1 / x``.
    amplitudes : list of ndarray
        ``scale sqrt(2 / (pi x)) x^-lam`` per family (:func:`hankel_amplitudes`).
    scale : ndarray
        factor of every value (``c_n s``).
    out : ndarray (P,) + x.shape
        receives :func:`.edge.cosine_transform` (basis axis first) times ``scale``.
    series : (ndarray, ndarray), optional
        flat indices of the arguments below 12 and their values (:func:`series_transform`),
        if computed beforehand for a larger set (fewer numpy calls); else computed here.
    """
    _, _, pref = edge._family_constants(counts)
    sin_x, cos_x = trig
    small = x < edge._X_SERIES
    any_small = bool(small.any())
    if any_small:                     # Hankel's values below x = 12 are overwritten below
        inv_x = np.minimum(inv_x, 1.0 / edge._X_SERIES)
    y = 0.125 * inv_x
    yy = y * y
    y3_near = yy * yy * yy * (x < edge._X_FEW_TERMS) if x.min() < edge._X_FEW_TERMS else None
    col = 0
    for lam, n_p, amp in zip(edge.FAMILIES, counts, amplitudes):
        j_prev, j_cur = _hankel_start(lam, y, yy, y3_near, cos_x, sin_x, amp)
        np.multiply(j_prev, pref[col], out=out[col])
        mu = lam + 1.0
        for p_idx in range(1, n_p):
            for _ in range(2):       # J_{mu+1} = 2 mu / x J_mu - J_{mu-1}
                nxt = (2.0 * mu) * inv_x
                nxt *= j_cur
                nxt -= j_prev
                j_prev, j_cur = j_cur, nxt
                mu += 1.0
            np.multiply(j_prev, pref[col + p_idx], out=out[col + p_idx])
        col += n_p
    if series is None and any_small:
        index = np.flatnonzero(small)
        series = index, series_transform(x.ravel()[index], counts, scale.ravel()[index])
    if series is not None and series[0].size:
        out.reshape(out.shape[0], -1)[:, series[0]] = series[1]
    return out


def series_transform(x, counts, scale):
    """``scale int_0^1 q(t) cos(x t) dt`` (P, N) for 1-D ``0 < x < 12`` from the power series
    (:func:`fowt_mdo.physics.hydrodynamics.series_kernels.series_transform`)."""
    _, _, pref = edge._family_constants(counts)
    return _families_by_series(x, counts, -1.0, edge._N_SERIES) * (pref[:, None] * scale)


def _recur_down(f_top, f_above, lam, top, inv_x, sign, n_p):
    """Orders ``lam + 2p``, p = n_p-1..0, from ``f_top = f_{lam+top}``, ``f_above``, by
    ``f_{mu-1} = (2 mu / x) f_mu - sign f_{mu+1}`` (sign +1: J, -1: I); rows p = 0..n_p-1."""
    out = np.empty((n_p,) + f_top.shape)
    out[n_p - 1] = f_top
    cur, above = f_top, f_above
    for j in range(top, 0, -1):
        below = (2.0 * (lam + j)) * inv_x * cur
        below -= sign * above
        cur, above = below, cur
        if (j - 1) % 2 == 0:
            out[(j - 1) // 2] = cur
    return out


def _families_by_series(x, counts, sign, n_terms):
    """``J_{lam+2p}(x)/x^lam`` (sign -1) or ``I_{lam+2p}(x)/x^lam`` (+1) of 1-D ``x``: the power
    series ``(x/2)^j 2^-lam sum_k (sign x^2/4)^k / (k! Gamma(mu+k+1))`` (``mu = lam + j``) at the
    two highest orders of every family (evaluated together), then the downward recurrence."""
    half = 0.5 * x
    sums = _horner(bt.series_table(counts, n_terms), sign * half * half)   # (2, families, N)
    inv_x = 1.0 / x
    rows = []
    for f, (lam, n_p) in enumerate(zip(edge.FAMILIES, counts)):
        top = 2 * (n_p - 1)
        base = half**top * 2.0**-lam
        f_top, f_above = base * sums[0, f], base * half * sums[1, f]
        rows.append(_recur_down(f_top, f_above, lam, top, inv_x, -sign, n_p))
    return np.concatenate(rows)


def _ive_large(x, counts):
    """``I_{lam+2p}(x) e^-x / x^lam`` from the asymptotic series (DLMF 10.40.1) at ``lam`` and
    ``lam + 1`` and the upward recurrence ``I_{mu+1} = I_{mu-1} - (2 mu / x) I_mu``."""
    y = 0.125 / x
    amp = 1.0 / np.sqrt(2.0 * np.pi * x)
    inv_x = 1.0 / x
    alternate = (-1.0) ** np.arange(bt.N_I_ASYMPTOTIC)
    out = np.empty((sum(counts), x.size))
    col = 0
    for lam, n_p in zip(edge.FAMILIES, counts):
        c0 = bt.hankel_coefficients(lam, bt.N_I_ASYMPTOTIC) * alternate
        c1 = bt.hankel_coefficients(lam + 1.0, bt.N_I_ASYMPTOTIC) * alternate
        i_prev, i_cur = amp * _horner(c0[::-1], y), amp * _horner(c1[::-1], y)
        out[col] = i_prev
        mu = lam + 1.0
        for p_idx in range(1, n_p):
            for _ in range(2):
                i_prev, i_cur = i_cur, i_prev - (2.0 * mu) * inv_x * i_cur
                mu += 1.0
            out[col + p_idx] = i_prev
        out[col:col + n_p] *= x ** -lam
        col += n_p
    return out


def cosh_transform(x, x_ref, counts):
    """``int_0^1 q(t) cosh(x t) dt / cosh(x_ref)`` (``0 < x <= x_ref``, 1-D), shape ``(P, N)``
    (:func:`fowt_mdo.physics.hydrodynamics.bessel_batch.cosh_transform`)."""
    lam, p, pref = edge._family_constants(counts)
    ive = np.empty((lam.size, x.size))
    small = x < bt.X_I_SERIES
    n_small = np.count_nonzero(small)
    if n_small:
        xs = x[small]
        ive[:, small] = _families_by_series(xs, counts, 1.0, bt.N_I_SERIES) * np.exp(-xs)
    if n_small < x.size:
        ive[:, ~small] = _ive_large(x[~small], counts)
    scale = 2.0 * np.exp(x - x_ref) / (1.0 + np.exp(-2.0 * x_ref))
    return (pref * (-1.0) ** p)[:, None] * ive * scale


def _fitted_ratio(kind, x):
    """The fitted ratio for ``0 < x < 15``; scipy below the fitted octaves."""
    mantissa, exponent = np.frexp(x)
    u = (mantissa - 0.5) * (2 * bt.FIT_PIECES)           # in [0, pieces)
    j = u.astype(np.int64)
    piece = np.clip(exponent - bt.FIT_OCTAVES[0], 0, bt.FIT_OCTAVES[1] - bt.FIT_OCTAVES[0]) * bt.FIT_PIECES + j
    out = _horner(np.take(bt.ratio_table(kind), piece, axis=1), 2.0 * (u - j) - 1.0)
    tiny = exponent < bt.FIT_OCTAVES[0]
    if tiny.any():
        num, den = bt.SMALL_RATIOS[kind]
        out[tiny] = num(x[tiny]) / den(x[tiny])
    return out


def _ratio(x, kind, nu_num, nu_den, sign):
    """The fitted ratio (:func:`_fitted_ratio`) below ``x = 15``, the ratio of the asymptotic
    series above (both evaluated everywhere when the arguments straddle 15: cheaper than
    gathering)."""
    small = x < bt.X_RATIO_ASYMPTOTIC
    n_small = np.count_nonzero(small)
    if n_small == x.size:
        return _fitted_ratio(kind, x)
    inv = 1.0 / np.maximum(x, bt.X_RATIO_ASYMPTOTIC)
    out = _horner(bt.ratio_coefficients(nu_num, sign), inv)
    out /= _horner(bt.ratio_coefficients(nu_den, sign), inv)
    if n_small:
        out = np.where(small, _fitted_ratio(kind, np.minimum(x, bt.X_RATIO_ASYMPTOTIC)), out)
    return out


def k1_over_k0(x):
    """``K_1(x) / K_0(x)`` for ``x > 0`` (any shape)."""
    return _ratio(x, "k", 1.0, 0.0, 1.0)


def i1_over_i0(x):
    """``I_1(x) / I_0(x)`` for ``x > 0`` (any shape)."""
    return _ratio(x, "i", 1.0, 0.0, -1.0)


# ------------------------------------------------------------------ inner series
def inner_grams(tab, a, s):
    """Inner Gram and ``e_0`` for m = 0 and 1, (nc, P+3, P+3) and (nc, P+3)
    (:func:`fowt_mdo.physics.hydrodynamics.inner_batch.inner_grams`).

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
    r = i1_over_i0(x)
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
        gram = gram_with_remainder(e[:, 1:], ac / dlog[m], tab.inner_window, tab.inner_zeta)
        e0 = e[:, 0].copy()
        if m == 1:
            gram = gram + e0[:, :, None] * e0[:, None, :] * a[:, None, None]
        out.append((gram, e0))
    return out


# ------------------------------------------------------------------ outer sections
def _blocks(n_hulls, rows, modes, size):
    """(hull slice, row slice) pairs covering (n_hulls, rows) in blocks of ~size points, each
    contiguous in C order: whole rows of several hulls, or some rows of one hull."""
    if rows * modes <= size:
        step = max(1, size // (rows * modes))
        return [(slice(h, min(h + step, n_hulls)), slice(0, rows)) for h in range(0, n_hulls, step)]
    step = max(1, size // modes)
    return [(slice(h, h + 1), slice(r, min(r + step, rows))) for h in range(n_hulls)
            for r in range(0, rows, step)]


def _block_points(sec, rs, a, s, h, counts, work, series):
    """Mode vectors ``b_n = [V_p, wall0, wall1]`` and the same weighted by ``1/R_n'``,
    ``[b_n[:P] / R_n'(m=0), b_n / R_n'(m=1)]``, of the rows ``rs`` of a section for the hulls
    (a, s), written to the work arrays; returned as views (nc, rows, P+2, modes) and
    (nc, rows, 2P+2, modes)."""
    n_p = sum(counts)
    shape = (a.size, sec.rows, sec.modes)
    k, c, inv_k = (arr.reshape(shape[1:])[rs] for arr in (sec.k, sec.c, sec.inv_k))
    sb, ab = s[:, None, None], a[:, None, None]
    x = sb * k
    v, weighted = (w[:, :x.shape[0], :x.shape[1]] for w in work)
    trig = np.sin(x), np.cos(x)
    amps = [amp.reshape(shape[1:])[rs] * s[:, None, None] ** (0.5 - lam)   # c s (k s)^-(lam+1/2)
            for amp, lam in zip(sec.amplitude, edge.FAMILIES)]
    cosine_transform(x, counts, trig, inv_k / sb, amps, c * sb, v[:n_p], series)
    sin_x, cos_x = trig
    sin_h, cos_h = sec.sin_h.reshape(shape[1:])[rs], sec.cos_h.reshape(shape[1:])[rs]
    np.multiply(c * (sin_h - sin_x), inv_k, out=v[n_p])
    np.multiply(c, ((h - sb) * sin_x + (cos_h - cos_x) * inv_k) * inv_k, out=v[n_p + 1])
    xa = ab * k
    r = k1_over_k0(xa)
    np.multiply(v[:n_p], ab / (-xa * r), out=weighted[:n_p])
    np.multiply(v, ab / (-xa / r - 1.0), out=weighted[n_p:])
    return np.moveaxis(v, 0, 2), np.moveaxis(weighted, 0, 2)


def section_grams(tab, sec, a, s, tail):
    """Gram sums of one section in numpy: blocks of points, BLAS products
    (:func:`fowt_mdo.physics.hydrodynamics.analytic_batch.section_grams`)."""
    counts = tab.opts["n_edge"]
    n_p = sum(counts)
    grams = [np.empty((a.size, sec.rows, n, n)) for n in (n_p, n_p + 2)]
    blocks = _blocks(a.size, sec.rows, sec.modes, BLOCK_POINTS)
    hs, rs = blocks[0]
    block = (hs.stop - hs.start, rs.stop - rs.start, sec.modes)
    work = (np.empty((n_p + 2,) + block), np.empty((2 * n_p + 2,) + block))
    index, values = _section_series(sec, a, s, counts)
    for hs, rs in blocks:
        first = (hs.start * sec.rows + rs.start) * sec.modes       # block's points, C order
        last = ((hs.stop - 1) * sec.rows + rs.stop) * sec.modes
        i0, i1 = np.searchsorted(index, [first, last])
        vs, ws = _block_points(sec, rs, a[hs], s[hs], tab.depth, counts, work,
                               (index[i0:i1] - first, values[:, i0:i1]))
        for g, lo, hi in ((grams[0], 0, n_p), (grams[1], n_p, None)):
            left, right = ws[:, :, lo:hi], vs[:, :, :g.shape[-1]]
            if tail:
                g[hs, rs] = _tail_gram(left, right, tab.far_window, tab.far_zeta)
            else:
                np.matmul(left, np.swapaxes(right, -1, -2), out=g[hs, rs])
    return grams


def _section_series(sec, a, s, counts):
    """Flat indices (C order over (nc, points)) of the arguments ``k s < 12`` of a section and
    their edge transforms by the power series, computed for the whole chunk at once."""
    x = s[:, None] * sec.k
    index = np.flatnonzero(x < edge._X_SERIES)
    scale = (sec.c * s[:, None]).ravel()[index]
    return index, series_transform(x.ravel()[index], counts, scale)


def _tail_gram(weighted, vectors, window, zeta):
    """Gram sum of the far tail plus the remainder estimate of
    :mod:`fowt_mdo.physics.hydrodynamics.series`, from the weighted and plain vectors (..., K, n)."""
    start, n_pow, n_win = window
    n_k = vectors.shape[-2]
    right = vectors[..., start:] * n_pow[:n_k]
    coef = ((weighted[..., start:] * (n_pow[:n_k] * n_win)) @ np.swapaxes(right, -1, -2)) / n_win.size
    return weighted @ np.swapaxes(vectors, -1, -2) + coef * zeta[:n_k, :n_k]
