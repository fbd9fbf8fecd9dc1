"""Eigenfunctions of finite-depth water waves: dispersion roots, vertical modes, radial ratios.

Building blocks of the matched eigenfunction solution in
:mod:`fowt_mdo.physics.hydrodynamics.analytic`. The vertical coordinate used throughout is the
height above the seabed, ``u = z + h`` (``0 <= u <= h``).

Outer region (full depth ``h``), normalised so that ``int_0^h Z_n^2 du = 1``:

- ``Z_0(u) = c_0 cosh(k_0 u) / cosh(k_0 h)`` with ``k_0 tanh(k_0 h) = nu = omega^2 / g``;
- ``Z_n(u) = c_n cos(k_n u)`` with ``k_n tan(k_n h) = -nu``, ``(n - 1/2) pi < k_n h < n pi``.

Inner region (gap ``s`` under the hull), ``Y_l(u) = cos(l pi u / s) / M_l`` with
``M_0 = sqrt(s)``, ``M_l = sqrt(s / 2)``.

Radial functions, normalised to 1 on ``r = a``: outgoing ``H_m^(2)(k_0 r)`` and decaying
``K_m(k_n r)`` outside, ``I_m(lam_l r)`` inside, azimuthal orders m = 0 (heave) and 1
(surge, pitch); only their logarithmic derivatives and ratios on ``r = a`` are needed.

The propagating mode is written relative to ``cosh(k_0 h)`` (``sinh(k_0 u)/cosh(k_0 h)``
and so on are evaluated as differences of exponentials), so nothing overflows for any
``k_0 h``; the normalisation constant ``c_0 -> sqrt(2 k_0)`` in deep water.

References
----------
J. N. Newman, "Numerical solutions of the water-wave dispersion relation",
Applied Ocean Research 12 (1990) 14-18 (root brackets of the evanescent modes).
"""

from __future__ import annotations

import numpy as np
from scipy import special

#: Newton iterations for the dispersion roots (quadratic convergence from the starting
#: guesses below: 4 reach machine precision for omega 0.01..5 rad/s, h 30..300 m; checked
#: in the tests)
_NEWTON_STEPS = 5


def propagating_wavenumber(nu, depth):
    """Real root ``k_0`` of ``k tanh(k h) = nu``.

    Newton's method on ``f(x) = x tanh x - y`` (``x = k h``, ``y = nu h``) from Eckart's
    approximation ``x = y / sqrt(tanh y)``, which is exact in both the shallow and the deep
    limit; ``f`` is increasing and the iteration converges quadratically.

    Parameters
    ----------
    nu : array_like
        ``omega^2 / g`` [1/m], positive.
    depth : float
        water depth ``h`` [m].

    Returns
    -------
    ndarray
        ``k_0`` [1/m], same shape as ``nu``.
    """
    y = np.asarray(nu, dtype=float) * depth
    x = y / np.sqrt(np.tanh(y))
    for _ in range(_NEWTON_STEPS):
        t = np.tanh(x)
        f = x * t - y
        x = x - f / (t + x * (1.0 - t * t))
    return x / depth


def evanescent_wavenumbers(nu, depth, n_modes, first=1):
    """Roots ``k_n``, n = first..first+n_modes-1, of ``k tan(k h) = -nu``.

    With ``k_n h = n pi - delta``, ``0 < delta < pi/2`` solves
    ``G(delta) = delta - arctan(y / (n pi - delta)) = 0`` (``y = nu h``). ``G`` is
    increasing, ``1 - 1/pi <= G' <= 1``, so Newton converges from the start
    ``delta = arctan(y / (n pi))`` for every ``n`` and ``y``.

    Parameters
    ----------
    nu : array_like, shape (n_w,)
    depth : float
    n_modes, first : int
        number of roots and index of the first one.

    Returns
    -------
    ndarray, shape (n_w, n_modes)
    """
    y = np.asarray(nu, dtype=float)[:, None] * depth
    npi = np.pi * np.arange(first, first + n_modes)[None, :]
    delta = np.arctan(y / npi)
    for _ in range(_NEWTON_STEPS):
        c = npi - delta
        g_val = delta - np.arctan(y / c)
        dg = 1.0 - y / (c * c + y * y)
        delta = np.clip(delta - g_val / dg, 0.0, 0.5 * np.pi)
    return (npi - delta) / depth


def _sinh_over_cosh(x, y):
    """``sinh(x) / cosh(y)`` for ``0 <= x <= y``, without overflow."""
    return np.exp(x - y) * (1.0 - np.exp(-2.0 * x)) / (1.0 + np.exp(-2.0 * y))


def propagating_mode(k0, depth, gap):
    """Normalisation and side-wall integrals of ``Z_0 = c_0 cosh(k_0 u) / cosh(k_0 h)``.

    ``c_0^-2 = int_0^h cosh^2(k_0 u) du / cosh^2(k_0 h) = h sech^2(k_0 h)/2 + tanh(k_0 h)/(2 k_0)``;
    on the wall (``s < u < h``, ``z = u - h``, draft ``d = h - s``):
    ``int Z_0 dz = c_0 [tanh(k_0 h) - sinh(k_0 s)/cosh(k_0 h)] / k_0`` and
    ``int z Z_0 dz = c_0 [d sinh(k_0 s)/cosh(k_0 h) / k_0 - (1 - cosh(k_0 s)/cosh(k_0 h)) / k_0^2]``,
    where ``1 - cosh(k s)/cosh(k h) = (1 - e^{-k(h+s)})(1 - e^{-k d}) / (1 + e^{-2 k h})``
    (no cancellation in long waves, no overflow in short ones).

    Returns
    -------
    c0, wall0, wall1 : ndarray, shape of ``k0``
    """
    h, s = float(depth), float(gap)
    d = h - s
    tanh_h = np.tanh(k0 * h)
    sech_h = 2.0 * np.exp(-k0 * h) / (1.0 + np.exp(-2.0 * k0 * h))
    c0 = 1.0 / np.sqrt(0.5 * h * sech_h**2 + tanh_h / (2.0 * k0))
    sh_s = _sinh_over_cosh(k0 * s, k0 * h)
    one_minus_ch = np.expm1(-k0 * (h + s)) * np.expm1(-k0 * d) / (1.0 + np.exp(-2.0 * k0 * h))
    wall0 = c0 * (tanh_h - sh_s) / k0
    wall1 = c0 * (d * sh_s / k0 - one_minus_ch / k0**2)
    return c0, wall0, wall1


def evanescent_modes(k, depth, gap):
    """Normalisation and side-wall integrals of ``Z_n = c_n cos(k_n u)``.

    ``c_n^-2 = h/2 + sin(2 k_n h)/(4 k_n)``; ``int_{-d}^0 Z_n dz = c_n [sin(k_n h) - sin(k_n s)] / k_n``;
    ``int_{-d}^0 z Z_n dz = c_n [d sin(k_n s) / k_n + (cos(k_n h) - cos(k_n s)) / k_n^2]``.

    Returns
    -------
    c, wall0, wall1 : ndarray, shape of ``k``
    """
    h, s = float(depth), float(gap)
    d = h - s
    c = 1.0 / np.sqrt(0.5 * h + np.sin(2.0 * k * h) / (4.0 * k))
    sin_s, sin_h = np.sin(k * s), np.sin(k * h)
    wall0 = c * (sin_h - sin_s) / k
    wall1 = c * (d * sin_s / k + (np.cos(k * h) - np.cos(k * s)) / k**2)
    return c, wall0, wall1


class InnerModes:
    """Vertical eigenfunctions ``Y_l = cos(lam_l u) / M_l`` of the gap under the hull.

    Parameters
    ----------
    gap : float
        ``s = h - d`` [m].
    n_modes : int
        number ``L`` of inner modes, ``lam_l = l pi / s``, l = 0..L-1.

    Attributes
    ----------
    lam, m_norm : (L,) eigenvalues and norms (``M_0 = sqrt(s)``, ``M_l = sqrt(s/2)``)
    at_bottom : (L,) ``Y_l(s)``, on the hull bottom
    mean : (L,) ``int_0^s Y_l du``
    moment2 : (L,) ``int_0^s u^2 Y_l du = 2 s (-1)^l / (lam_l^2 M_l)`` (``s^3 / (3 M_0)``)
    """

    def __init__(self, gap, n_modes):
        self.s = float(gap)
        l_idx = np.arange(n_modes)
        sign = 1.0 - 2.0 * (l_idx % 2)
        self.lam = l_idx * np.pi / self.s
        self.m_norm = np.where(l_idx == 0, np.sqrt(self.s), np.sqrt(self.s / 2.0))
        self.at_bottom = sign / self.m_norm
        self.mean = np.where(l_idx == 0, self.s / self.m_norm, 0.0)
        lam_safe = np.where(l_idx == 0, 1.0, self.lam)
        self.moment2 = np.where(l_idx == 0, self.s**3 / 3.0,
                                2.0 * self.s * sign / lam_safe**2) / self.m_norm


# ----------------------------------------------------------------- radial functions
# Only ratios are needed (the radial functions are normalised to 1 on r = a): computed from
# exponentially scaled Bessel functions (scipy.special.k0e, k1e, i0e, i1e) below x = 15 and
# from their asymptotic series above (DLMF 10.40.1-2); nothing overflows.

_X_ASYMPTOTIC = 15.0
_N_TERMS = 9


def _asymptotic_sum(nu, x, sign):
    """``sum_k sign^k a_k(nu) / x^k`` with ``a_k = prod_j (4 nu^2 - (2j-1)^2) / (k! 8^k)``."""
    total = np.ones_like(x)
    term = np.ones_like(x)
    for k in range(1, _N_TERMS):
        term = term * sign * (4.0 * nu * nu - (2 * k - 1) ** 2) / (k * 8.0 * x)
        total = total + term
    return total


def _ratio(x, scaled_num, scaled_den, nu_num, nu_den, sign):
    x = np.asarray(x, dtype=float)
    out = np.empty_like(x)
    small = x < _X_ASYMPTOTIC
    out[small] = scaled_num(x[small]) / scaled_den(x[small])
    xl = x[~small]
    out[~small] = _asymptotic_sum(nu_num, xl, sign) / _asymptotic_sum(nu_den, xl, sign)
    return out


def k1_over_k0(x):
    """``K_1(x) / K_0(x)`` for ``x > 0``."""
    return _ratio(x, special.k1e, special.k0e, 1.0, 0.0, +1.0)


def i1_over_i0(x):
    """``I_1(x) / I_0(x)`` for ``x > 0``."""
    return _ratio(x, special.i1e, special.i0e, 1.0, 0.0, -1.0)


def k_log_derivatives(x):
    """``x K_m'(x) / K_m(x)`` for m = 0 and 1: ``-x K_1/K_0`` and ``-x K_0/K_1 - 1``."""
    r = k1_over_k0(x)
    return -x * r, -x / r - 1.0


def i_log_derivatives(x):
    """``x I_m'(x) / I_m(x)`` for m = 0 and 1: ``x I_1/I_0`` and ``x I_0/I_1 - 1``."""
    r = i1_over_i0(x)
    return x * r, x / r - 1.0


def i_next_ratios(x):
    """``I_{m+1}(x) / I_m(x)`` for m = 0 and 1: ``I_1/I_0`` and ``I_0/I_1 - 2/x``."""
    r = i1_over_i0(x)
    return r, 1.0 / r - 2.0 / x


def hankel_log_derivative(m, x):
    """``x H_m^(2)'(x) / H_m^(2)(x)`` (outgoing waves for time dependence ``exp(+i w t)``)."""
    return x * special.hankel2(m - 1, x) / special.hankel2(m, x) - m
