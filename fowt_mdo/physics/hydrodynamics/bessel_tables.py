"""Constants and coefficient tables of the batched solver's Bessel-type functions.

A leaf module: the compiled kernels (:mod:`.kernels`, :mod:`.series_kernels`) take these
tables as arguments and :mod:`.bessel_batch` hands them over; the tests' numpy formulations
(``tests/oracles/hydro_numpy.py``) read the same tables.

- power series of ``J_mu(x)/x^lam`` and ``I_mu(x)/x^lam``, ``mu = lam + 2p`` (DLMF 10.2.2,
  10.25.2): ``(x/2)^(mu - lam) 2^-lam sum_k (+-x^2/4)^k / (k! Gamma(mu + k + 1))``;
- Hankel's expansion (DLMF 10.17.3, 10.40.1): terms ``c_k (8x)^-k`` with
  ``c_k = prod_{j<=k} (4 mu^2 - (2j-1)^2) / j``;
- ``K_1/K_0`` and ``I_1/I_0``: below ``x = 15`` piecewise polynomials fitted once to
  ``scipy.special`` (an eighth of an octave of ``x`` per piece, degree 9, least squares at
  48 Chebyshev points; within 3e-15 of scipy), above the ratio of the asymptotic series
  ``sum_k (+-1)^k a_k(nu) x^-k``, ``a_k = prod_j (4 nu^2 - (2j-1)^2) / (k! 8^k)``
  (DLMF 10.40.1-2), :data:`N_RATIO_TERMS` terms.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import special

from fowt_mdo.physics.hydrodynamics import edge

#: power-series terms of the fractional-order I functions below X_I_SERIES (enough at x = 30)
X_I_SERIES = 30.0
N_I_SERIES = 60
#: terms of the asymptotic series of I_mu e^-x (mu < 2) above X_I_SERIES: < 1e-17 at x = 30
N_I_ASYMPTOTIC = 24
#: octaves 2^(e-1) <= x < 2^e of the fitted K_1/K_0 and I_1/I_0 (below: scipy), pieces per
#: octave and their polynomial degree (max deviation from scipy 3e-15)
FIT_OCTAVES = (-12, 4)
FIT_PIECES = 8
FIT_DEGREE = 9
#: the radial ratios by their asymptotic series from this argument on, with this many terms
X_RATIO_ASYMPTOTIC = 15.0
N_RATIO_TERMS = 9
#: the two ratios below X_RATIO_ASYMPTOTIC: scipy's exponentially scaled numerator and
#: denominator (the data of the fit, and the values below the fitted octaves)
SMALL_RATIOS = {"k": (special.k1e, special.k0e), "i": (special.i1e, special.i0e)}


@lru_cache(maxsize=16)
def series_table(counts, n_terms):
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


@lru_cache(maxsize=16)
def series_constants(counts, n_terms):
    """Arguments of :func:`.series_kernels.families_by_series`: the table of
    :func:`series_table` as (n_terms, 2, families), ``lam``, counts and ``2^-lam``."""
    return (series_table(counts, n_terms)[..., 0].copy(), np.array(edge.FAMILIES),
            np.array(counts, dtype=np.int64), np.array([2.0**-lam for lam in edge.FAMILIES]))


@lru_cache(maxsize=32)
def hankel_coefficients(mu, n_terms):
    """``c_k = prod_{j<=k} (4 mu^2 - (2j-1)^2) / j``, k = 0..n_terms-1: the terms of Hankel's
    expansion are ``c_k (8x)^-k``."""
    c = np.ones(n_terms)
    for k in range(1, n_terms):
        c[k] = c[k - 1] * (4.0 * mu * mu - (2 * k - 1) ** 2) / k
    return c


@lru_cache(maxsize=8)
def ive_constants():
    """Alternating Hankel coefficients of orders ``lam``, ``lam + 1`` (families, terms) of
    the asymptotic ``I_mu(x) e^-x`` (:func:`.series_kernels.ive_large`)."""
    alternate = (-1.0) ** np.arange(N_I_ASYMPTOTIC)
    return tuple(np.array([hankel_coefficients(lam + j, N_I_ASYMPTOTIC) * alternate
                           for lam in edge.FAMILIES]) for j in (0.0, 1.0))


@lru_cache(maxsize=8)
def ratio_coefficients(nu, sign):
    """Horner coefficients (highest first) of ``sum_k sign^k a_k(nu) x^-k``."""
    c = np.ones(N_RATIO_TERMS)
    for k in range(1, N_RATIO_TERMS):
        c[k] = c[k - 1] * sign * (4.0 * nu * nu - (2 * k - 1) ** 2) / (k * 8.0)
    return tuple(c[::-1])


@lru_cache(maxsize=2)
def ratio_table(kind):
    """Monomial coefficients (highest power first) of ``K_1/K_0`` (kind "k") or ``I_1/I_0``
    ("i") on every piece: octave ``x = m 2^e`` (``frexp``) split into :data:`FIT_PIECES`
    equal parts of ``m``, in the local variable ``t`` in [-1, 1]. Shape (degree + 1, pieces)."""
    num, den = SMALL_RATIOS[kind]
    cheb = np.polynomial.chebyshev
    nodes = np.cos(np.pi * (np.arange(48) + 0.5) / 48)
    rows = []
    for e in range(FIT_OCTAVES[0], FIT_OCTAVES[1] + 1):
        for j in range(FIT_PIECES):
            x = 2.0**e * (0.5 + 0.5 * (j + 0.5 * (nodes + 1.0)) / FIT_PIECES)
            coef = cheb.cheb2poly(cheb.chebfit(nodes, num(x) / den(x), FIT_DEGREE))
            rows.append(np.pad(coef, (0, FIT_DEGREE + 1 - coef.size))[::-1])
    return np.array(rows).T.copy()


@lru_cache(maxsize=2)
def compiled_ratio_constants(kind, sign):
    """Arguments of :func:`.kernels.bessel_ratio`: the fitted pieces (pieces, degree + 1)
    and the numerator and denominator series of ``K_1/K_0`` (sign +1) or ``I_1/I_0`` (-1)."""
    return (ratio_table(kind).T.copy(), np.array(ratio_coefficients(1.0, sign)),
            np.array(ratio_coefficients(0.0, sign)))


def below_fitted_octaves(x):
    """True where ``x`` lies below the fitted octaves (``x < 2^(FIT_OCTAVES[0] - 1)``)."""
    return x < 2.0 ** (FIT_OCTAVES[0] - 1)
