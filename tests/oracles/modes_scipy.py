"""The vertical modes and radial functions of one hull from their definitions (scipy).

The test oracle's building blocks of :mod:`oracles.cylinder_single_hull`: the normalisations
and side-wall integrals of the outer modes ``Z_0 = c_0 cosh(k_0 u)/cosh(k_0 h)`` and
``Z_n = c_n cos(k_n u)``, the inner modes ``Y_l = cos(lam_l u)/M_l`` (definitions in
:mod:`fowt_mdo.physics.hydrodynamics.eigen`), the radial ratios ``K_1/K_0``, ``I_1/I_0`` from
``scipy.special``'s exponentially scaled functions below ``x = 15`` and their asymptotic
series above (DLMF 10.40.1-2), ``x H_m^(2)'/H_m^(2)`` from ``scipy.special.hankel2``, and the
edge basis's cosh transform from ``scipy.special.ive``. The product computes these inside
the batched solver's kernels (:mod:`fowt_mdo.physics.hydrodynamics.analytic_batch`).
"""

from __future__ import annotations

import numpy as np
from scipy import special

from fowt_mdo.physics.hydrodynamics import edge
from fowt_mdo.physics.hydrodynamics.bessel_tables import N_RATIO_TERMS, X_RATIO_ASYMPTOTIC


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


def _asymptotic_sum(nu, x, sign):
    """``sum_k sign^k a_k(nu) / x^k`` with ``a_k = prod_j (4 nu^2 - (2j-1)^2) / (k! 8^k)``."""
    total = np.ones_like(x)
    term = np.ones_like(x)
    for k in range(1, N_RATIO_TERMS):
        term = term * sign * (4.0 * nu * nu - (2 * k - 1) ** 2) / (k * 8.0 * x)
        total = total + term
    return total


def _ratio(x, scaled_num, scaled_den, nu_num, nu_den, sign):
    x = np.asarray(x, dtype=float)
    out = np.empty_like(x)
    small = x < X_RATIO_ASYMPTOTIC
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


def cosh_transform(x, x_ref, counts):
    """``int_0^1 q(t) cosh(x t) dt / cosh(x_ref)`` (``x <= x_ref``), overflow-free.

    Uses ``I_mu(x) = ive(mu, x) e^x`` and ``e^x / cosh(x_ref) = 2 e^(x - x_ref) / (1 + e^(-2 x_ref))``.
    """
    lam, p, pref = edge._family_constants(counts)
    xx = np.asarray(x, dtype=float)[..., None]
    xr = np.asarray(x_ref, dtype=float)[..., None]
    scale = 2.0 * np.exp(xx - xr) / (1.0 + np.exp(-2.0 * xr))
    return pref * (-1.0) ** p * special.ive(lam + 2 * p, xx) / xx**lam * scale
