"""Bessel-type functions of the batched cylinder solver, on blocks of many hulls' arguments.

The same quantities as :func:`.edge.cosine_transform`, :func:`.edge.cosh_transform`,
:func:`.eigen.k1_over_k0`, :func:`.eigen.i1_over_i0` and :func:`.eigen.hankel_log_derivative`,
with the same series and the same truncations where a truncation error is visible (the
Hankel expansions, the asymptotic ratio series), evaluated with fewer elementwise passes:

- results in component-first layout ``(P, ...)``, so every operation runs over contiguous data;
- the power series of the edge transforms (``x < 12``) at the two highest orders of each
  family only, the lower orders by the downward recurrence
  ``f_{mu-1} = (2 mu / x) f_mu - f_{mu+1}``, stable for ``J`` (``+ f_{mu+1}`` for ``I``);
- Hankel's expansion (``x >= 12``) as Horner polynomials in ``1/x^2``, the phase of order
  ``lam + 1`` from that of ``lam``, ``cos(x - phi)`` by angle addition from ``sin x, cos x``
  (which the caller shares with the side-wall integrals), and its amplitude
  ``sqrt(2 / (pi x)) x^-lam`` passed in by the caller (who has it without a power);
- ``K_1/K_0`` and ``I_1/I_0`` below ``x = 15`` from piecewise polynomials fitted once to
  ``scipy.special`` (an eighth of an octave of ``x`` per piece, degree 9; within 3e-15),
  above from the Horner form of the reference's ratio series;
- ``I_mu(x) e^-x`` of the propagating mode from its power series (``x < 30``, downward
  recurrence) or its asymptotic series at the two lowest orders of each family (``x >= 30``,
  upward recurrence, which loses at most ``e^(mu^2/x)`` ~ 1e3 ulp there) instead of
  ``scipy.special.ive`` (~0.5 us a value);
- ``H_m^(2)`` and ``J_m`` of integer order from ``scipy.special.j0, j1, y0, y1``.

They agree with the reference functions to ~1e-13 relative (rounding, and the cancellation
of the power series near ``x = 12``); ``tests/test_hydro_analytic.py`` checks them. Arrays
of more than ~16 000 values are best passed in blocks: larger numpy temporaries are
allocated by ``mmap`` and cost several times more per element.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import special

from fowt_mdo.physics.hydrodynamics import edge, eigen, series_kernels

#: power-series terms of the fractional-order I functions below _X_I_SERIES (enough at x = 30)
_X_I_SERIES = 30.0
_N_I_SERIES = 60
#: terms of the asymptotic series of I_mu e^-x (mu < 2) above _X_I_SERIES: < 1e-17 at x = 30
_N_I_ASYMPTOTIC = 24
#: octaves 2^(e-1) <= x < 2^e of the fitted K_1/K_0 and I_1/I_0 (below: scipy), pieces per
#: octave and their polynomial degree (max deviation from scipy 3e-15 measured)
_FIT_OCTAVES = (-12, 4)
_FIT_PIECES = 8
_FIT_DEGREE = 9


def _horner(coefficients, t):
    """``sum_k c_k t^k`` with ``coefficients`` highest power first (a sequence of scalars, or
    of arrays broadcasting with ``t``)."""
    total = coefficients[0] * t
    total += coefficients[1]
    for c in coefficients[2:]:
        total *= t
        total += c
    return total


@lru_cache(maxsize=16)
def _series_table(counts, n_terms):
    """Power-series coefficients ``1 / (k! Gamma(mu + k + 1))`` (rows k = n_terms-1..0, highest
    power first) for the orders ``lam + top`` and ``lam + top + 1`` of every family, ``top``
    its highest even offset: shape (n_terms, 2, families, 1)."""
    mus = np.array([[lam + 2 * (n - 1), lam + 2 * (n - 1) + 1.0]
                    for lam, n in zip(edge.FAMILIES, counts)]).T        # (2, families)
    c = np.empty((n_terms,) + mus.shape)
    c[0] = 1.0 / special.gamma(mus + 1.0)
    for k in range(1, n_terms):
        c[k] = c[k - 1] / (k * (mus + k))
    return c[::-1, :, :, None].copy()


@lru_cache(maxsize=32)
def _hankel_coefficients(mu, n_terms):
    """``c_k = prod_{j<=k} (4 mu^2 - (2j-1)^2) / j``, k = 0..n_terms-1: the terms of Hankel's
    expansion are ``c_k (8x)^-k``."""
    c = np.ones(n_terms)
    for k in range(1, n_terms):
        c[k] = c[k - 1] * (4.0 * mu * mu - (2 * k - 1) ** 2) / k
    return c


# --------------------------------------------------------------------- edge transforms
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
        c = _hankel_coefficients(mu, 10) * np.where(np.arange(10) % 4 < 2, 1.0, -1.0)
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
    (compiled: :func:`.series_kernels.series_transform`; the numpy form is
    :func:`_series_transform_numpy`)."""
    table, lams, n_per, two_pow = _series_constants(counts, edge._N_SERIES)
    out = np.empty((sum(counts), x.size))
    series_kernels.series_transform(np.ascontiguousarray(x, dtype=float), table, lams, n_per,
                                    two_pow, edge._family_constants(counts)[2],
                                    np.ascontiguousarray(scale, dtype=float), out)
    return out


def _series_transform_numpy(x, counts, scale):
    """:func:`series_transform` in numpy (the tested reference of the compiled one)."""
    _, _, pref = edge._family_constants(counts)
    return _families_by_series(x, counts, -1.0, edge._N_SERIES) * (pref[:, None] * scale)


@lru_cache(maxsize=16)
def _series_constants(counts, n_terms):
    """Arguments of :func:`.series_kernels.families_by_series`: the table of
    :func:`_series_table` as (n_terms, 2, families), ``lam``, counts and ``2^-lam``."""
    return (_series_table(counts, n_terms)[..., 0].copy(), np.array(edge.FAMILIES),
            np.array(counts, dtype=np.int64), np.array([2.0**-lam for lam in edge.FAMILIES]))


@lru_cache(maxsize=8)
def _ive_constants():
    """Alternating Hankel coefficients of orders ``lam``, ``lam + 1`` (families, terms), as
    :func:`_ive_large` forms them."""
    alternate = (-1.0) ** np.arange(_N_I_ASYMPTOTIC)
    return tuple(np.array([_hankel_coefficients(lam + j, _N_I_ASYMPTOTIC) * alternate
                           for lam in edge.FAMILIES]) for j in (0.0, 1.0))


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
    sums = _horner(_series_table(counts, n_terms), sign * half * half)   # (2, families, N)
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
    alternate = (-1.0) ** np.arange(_N_I_ASYMPTOTIC)
    out = np.empty((sum(counts), x.size))
    col = 0
    for lam, n_p in zip(edge.FAMILIES, counts):
        c0 = _hankel_coefficients(lam, _N_I_ASYMPTOTIC) * alternate
        c1 = _hankel_coefficients(lam + 1.0, _N_I_ASYMPTOTIC) * alternate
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


def cosh_transform(x, x_ref, counts, compiled=True):
    """``int_0^1 q(t) cosh(x t) dt / cosh(x_ref)`` (``0 < x <= x_ref``, 1-D), shape ``(P, N)``.

    As :func:`.edge.cosh_transform` (transposed), with ``I_mu(x) e^-x`` computed here:
    compiled (:mod:`.series_kernels`) or, ``compiled=False``, in numpy (the reference).
    """
    lam, p, pref = edge._family_constants(counts)
    ive = np.empty((lam.size, x.size))
    small = x < _X_I_SERIES
    n_small = np.count_nonzero(small)
    if compiled:                  # C-contiguous outputs: one compiled specialisation
        table, lams, n_per, two_pow = _series_constants(counts, _N_I_SERIES)
        if n_small:
            xs = x[small] if n_small < x.size else np.ascontiguousarray(x, dtype=float)
            part = np.empty((lam.size, n_small))
            series_kernels.families_by_series(xs, table, lams, n_per, two_pow, 1.0, part)
            ive[:, small] = part * np.exp(-xs)
        if n_small < x.size:
            part = np.empty((lam.size, x.size - n_small))
            series_kernels.ive_large(np.ascontiguousarray(x[~small]), *_ive_constants(), lams,
                                     n_per, part)
            ive[:, ~small] = part
    else:
        if n_small:
            xs = x[small]
            ive[:, small] = _families_by_series(xs, counts, 1.0, _N_I_SERIES) * np.exp(-xs)
        if n_small < x.size:
            ive[:, ~small] = _ive_large(x[~small], counts)
    scale = 2.0 * np.exp(x - x_ref) / (1.0 + np.exp(-2.0 * x_ref))
    return (pref * (-1.0) ** p)[:, None] * ive * scale


# -------------------------------------------------------------------- radial ratios
@lru_cache(maxsize=8)
def _ratio_coefficients(nu, sign):
    """Horner coefficients (highest first) of ``sum_k sign^k a_k(nu) x^-k``, as
    :func:`.eigen._asymptotic_sum`."""
    c = np.ones(eigen._N_TERMS)
    for k in range(1, eigen._N_TERMS):
        c[k] = c[k - 1] * sign * (4.0 * nu * nu - (2 * k - 1) ** 2) / (k * 8.0)
    return tuple(c[::-1])


#: the two ratios below x = 15: scipy's exponentially scaled numerator and denominator
_SMALL_RATIOS = {"k": (special.k1e, special.k0e), "i": (special.i1e, special.i0e)}


@lru_cache(maxsize=2)
def _ratio_table(kind):
    """Monomial coefficients (highest power first) of ``K_1/K_0`` (kind "k") or ``I_1/I_0``
    ("i") on every piece: octave ``x = m 2^e`` (``frexp``) split into :data:`_FIT_PIECES`
    equal parts of ``m``, in the local variable ``t`` in [-1, 1]; least-squares fits at 48
    Chebyshev points to ``scipy.special`` (max deviation 3e-15). Shape (degree + 1, pieces)."""
    num, den = _SMALL_RATIOS[kind]
    cheb = np.polynomial.chebyshev
    nodes = np.cos(np.pi * (np.arange(48) + 0.5) / 48)
    rows = []
    for e in range(_FIT_OCTAVES[0], _FIT_OCTAVES[1] + 1):
        for j in range(_FIT_PIECES):
            x = 2.0**e * (0.5 + 0.5 * (j + 0.5 * (nodes + 1.0)) / _FIT_PIECES)
            coef = cheb.cheb2poly(cheb.chebfit(nodes, num(x) / den(x), _FIT_DEGREE))
            rows.append(np.pad(coef, (0, _FIT_DEGREE + 1 - coef.size))[::-1])
    return np.array(rows).T.copy()


def _fitted_ratio(kind, x):
    """The fitted ratio for ``0 < x < 15``; scipy below the fitted octaves."""
    mantissa, exponent = np.frexp(x)
    u = (mantissa - 0.5) * (2 * _FIT_PIECES)           # in [0, pieces)
    j = u.astype(np.int64)
    piece = np.clip(exponent - _FIT_OCTAVES[0], 0, _FIT_OCTAVES[1] - _FIT_OCTAVES[0]) * _FIT_PIECES + j
    out = _horner(np.take(_ratio_table(kind), piece, axis=1), 2.0 * (u - j) - 1.0)
    tiny = exponent < _FIT_OCTAVES[0]
    if tiny.any():
        num, den = _SMALL_RATIOS[kind]
        out[tiny] = num(x[tiny]) / den(x[tiny])
    return out


def _ratio(x, kind, nu_num, nu_den, sign):
    """The fitted ratio (:func:`_fitted_ratio`) below ``x = 15``, the ratio of the asymptotic
    series above (both evaluated everywhere when the arguments straddle 15: cheaper than
    gathering)."""
    small = x < eigen._X_ASYMPTOTIC
    n_small = np.count_nonzero(small)
    if n_small == x.size:
        return _fitted_ratio(kind, x)
    inv = 1.0 / np.maximum(x, eigen._X_ASYMPTOTIC)
    out = _horner(_ratio_coefficients(nu_num, sign), inv)
    out /= _horner(_ratio_coefficients(nu_den, sign), inv)
    if n_small:
        out = np.where(small, _fitted_ratio(kind, np.minimum(x, eigen._X_ASYMPTOTIC)), out)
    return out


def k1_over_k0(x):
    """``K_1(x) / K_0(x)`` for ``x > 0`` (any shape)."""
    return _ratio(x, "k", 1.0, 0.0, 1.0)


def i1_over_i0(x):
    """``I_1(x) / I_0(x)`` for ``x > 0`` (any shape)."""
    return _ratio(x, "i", 1.0, 0.0, -1.0)


@lru_cache(maxsize=2)
def _compiled_ratio_constants(kind, sign):
    return (_ratio_table(kind).T.copy(), np.array(_ratio_coefficients(1.0, sign)),
            np.array(_ratio_coefficients(0.0, sign)))


def i1_over_i0_compiled(x):
    """:func:`i1_over_i0` by :func:`.kernels.bessel_ratio` (the same operations in the
    same order; numpy below the fitted octaves)."""
    from fowt_mdo.physics.hydrodynamics import kernels  # kernels imports this module
    x = np.ascontiguousarray(x, dtype=float)
    if x.size and x.min() < 2.0 ** (_FIT_OCTAVES[0] - 1):
        return i1_over_i0(x)
    out = np.empty_like(x)
    kernels.bessel_ratio(x, *_compiled_ratio_constants("i", -1.0), out)
    return out


def outgoing_wave_functions(x):
    """``J_0, J_1`` and the log-derivatives ``x H_m^(2)'(x) / H_m^(2)(x)``, m = 0, 1.

    ``H_m^(2) = J_m - i Y_m``; ``x H_0'/H_0 = -x H_1/H_0`` and ``x H_1'/H_1 = x H_0/H_1 - 1``.
    """
    j0, j1 = special.j0(x), special.j1(x)
    h0, h1 = j0 - 1j * special.y0(x), j1 - 1j * special.y1(x)
    return j0, j1, (-x * h1 / h0, x * h0 / h1 - 1.0)
