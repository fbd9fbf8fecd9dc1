"""Edge-singular Galerkin basis and the fast Bessel functions it needs.

The radial velocity ``v(u)`` on the cylinder ``r = a`` below the hull (``0 <= u <= s``,
``u = z + h``) is singular at the bottom edge like ``(s - u)^(-1/3)`` (a 270 degree fluid
corner), and the local expansion carries the powers ``rho^(-1/3)``, ``rho^(1/3)``, ... .
It is expanded in two families of even Gegenbauer functions of ``t = u / s``
(even in ``t``: no flux through the seabed):

    q_{f,p}(u) = (1 - t^2)^(lam_f - 1/2) C_{2p}^(lam_f)(t),   lam_f in {1/6, 5/6},

the first with weight ``(1 - t^2)^(-1/3)``, the second with ``(1 - t^2)^(+1/3)``. Their
projections on the vertical modes are closed form (Gradshteyn & Ryzhik 7.321, DLMF 18.17):

    int_0^1 (1 - t^2)^(lam - 1/2) C_{2p}^lam(t) cos(x t) dt
        = pi 2^-lam (-1)^p Gamma(2p + 2 lam) / ((2p)! Gamma(lam)) J_{2p+lam}(x) / x^lam,

and the same with ``cosh`` and ``(-1)^p I_{2p+lam}``.

:func:`cosine_transform` evaluates the Bessel functions of fractional order in numpy (power
series below ``x = 12``, Hankel's asymptotic series above, then upward recurrence, which is
stable for ``x`` above the order). The solver uses it for :func:`inner_table` only: the
projections on the inner modes, ``x = l pi`` from ``x = 0`` on, once per series length
(cached). The outer modes' transforms (``x = k_n s > 0``, ~1e5 per hull) are formed in
the compiled kernels (:mod:`.kernels`, :mod:`.series_kernels`) from the same series.

References
----------
R. Porter and D. V. Evans, "Complementary approximations to wave scattering by vertical
barriers", J. Fluid Mech. 294 (1995) 155-180 (Gegenbauer edge bases).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import special

#: Gegenbauer parameters of the two basis families (velocity ~ (s - u)^(lam - 1/2))
FAMILIES = (1.0 / 6.0, 5.0 / 6.0)
#: switch from the power series to the asymptotic series of J_mu
_X_SERIES = 12.0
_N_SERIES = 34
_N_ASYMPTOTIC = 10
_X_FEW_TERMS = 60.0
_N_FEW_TERMS = 6


def family_orders(counts):
    """Gegenbauer parameter ``lam`` and index ``p`` of every basis function, in order.

    ``counts`` gives the number of functions of each family in :data:`FAMILIES`.
    """
    lam = np.repeat(FAMILIES, counts)
    p = np.concatenate([np.arange(n) for n in counts])
    return lam, p


def _prefactor(lam, p):
    """``pi 2^-lam (-1)^p Gamma(2p + 2 lam) / ((2p)! Gamma(lam))``."""
    return (np.pi * 2.0**-lam * (-1.0) ** p * special.gamma(2 * p + 2 * lam)
            / (special.gamma(2 * p + 1.0) * special.gamma(lam)))


@lru_cache(maxsize=8)
def _family_constants(counts):
    """``lam``, ``p`` and the transform prefactor of every basis function (cached)."""
    lam, p = family_orders(counts)
    return lam, p, _prefactor(lam, p)


def _hankel_asymptotic(mu, x):
    """``J_mu(x)`` for large ``x`` from Hankel's expansion (DLMF 10.17.3), all ``mu`` at once.

    ``mu`` has shape (n_mu, 1); returns (n_mu, n_x). For ``mu < 2`` ten terms give ~1e-9 at
    x = 12, and five terms the same above x = 60 (the terms fall like ``(k / 2x)^k``).
    """
    x = np.asarray(x, dtype=float)
    if x.size and x.min() < _X_FEW_TERMS:
        out = np.empty((mu.shape[0], x.size))
        near = x < _X_FEW_TERMS
        out[:, near] = _hankel_series(mu, x[near], _N_ASYMPTOTIC)
        out[:, ~near] = _hankel_series(mu, x[~near], _N_FEW_TERMS)
        return out
    return _hankel_series(mu, x, _N_FEW_TERMS)


def _hankel_series(mu, x, n_terms):
    four_mu2 = 4.0 * mu * mu
    inv8x = 1.0 / (8.0 * x)
    p_sum = np.ones((mu.shape[0], x.size))
    q_sum = np.zeros_like(p_sum)
    term = np.ones_like(p_sum)
    for k in range(1, n_terms):
        term = term * ((four_mu2 - (2 * k - 1) ** 2) / k) * inv8x
        if k % 2:
            q_sum += term if k % 4 == 1 else -term
        else:
            p_sum += term if k % 4 == 0 else -term
    chi = x - (0.5 * mu + 0.25) * np.pi
    return np.sqrt(2.0 / (np.pi * x)) * (p_sum * np.cos(chi) - q_sum * np.sin(chi))


def _j_families_large(counts, x):
    """``J_{lam+2p}(x)`` of every basis function by upward recurrence (stable for x > order)
    from Hankel's expansion of the two lowest orders of each family; shape (n_x, P)."""
    base = np.array([[lam + j] for lam in FAMILIES for j in (0.0, 1.0)])
    start = _hankel_asymptotic(base, x)
    out = np.empty((x.size, sum(counts)))
    col = 0
    for f, (lam, n_p) in enumerate(zip(FAMILIES, counts)):
        j_prev, j_cur = start[2 * f], start[2 * f + 1]
        out[:, col] = j_prev
        mu = lam + 1.0
        for p in range(1, n_p):
            for _ in range(2):  # J_{mu+1} = 2 mu / x J_mu - J_{mu-1}
                j_prev, j_cur = j_cur, 2.0 * mu / x * j_cur - j_prev
                mu += 1.0
            out[:, col + p] = j_prev
        col += n_p
    return out


@lru_cache(maxsize=8)
def _series_coefficients(counts):
    """Power-series factors of ``J_mu(x) / x^lam``, ``mu = lam + 2p``: ``1 / Gamma(mu + 1)`` and
    the term ratios ``-1 / (4 k (mu + k))``, k = 1.._N_SERIES-1."""
    lam, p = family_orders(counts)
    mu = lam + 2.0 * p
    k = np.arange(1, _N_SERIES)[:, None]
    return 1.0 / special.gamma(mu + 1.0), -0.25 / (k * (mu + k)), lam, p


def _j_families_small(counts, x):
    """``J_{lam+2p}(x) / x^lam`` of every basis function from the power series (x < 12)."""
    first, ratios, lam, p = _series_coefficients(counts)
    x2 = (x * x)[:, None]
    term = np.broadcast_to(first, (x.size, first.size)).copy()
    total = term.copy()
    for ratio in ratios:
        term *= x2 * ratio
        total += term
    return total * (0.5 * x[:, None]) ** (2.0 * p) * 2.0**-lam


def cosine_transform(x, counts):
    """``int_0^1 q(t) cos(x t) dt`` for every basis function, shape ``x.shape + (P,)``.

    Parameters
    ----------
    x : ndarray
        non-negative arguments (``k s`` or ``lam_l s``); ``x = 0`` gives the plain integral.
    counts : tuple of int
        functions per family.
    """
    x = np.asarray(x, dtype=float)
    lam_all, _, pref = _family_constants(counts)
    flat = x.ravel()
    out = np.empty((flat.size, lam_all.size))
    small = flat < _X_SERIES
    xs, xl = flat[small], flat[~small]
    out[small] = _j_families_small(counts, xs)
    large = _j_families_large(counts, xl)
    start = 0
    for lam, n_p in zip(FAMILIES, counts):     # divide by x^lam: one power per family
        large[:, start:start + n_p] *= (xl ** -lam)[:, None]
        start += n_p
    out[~small] = large
    out *= pref
    return out.reshape(x.shape + (lam_all.size,))


@lru_cache(maxsize=8)
def moments(counts, power):
    """``int_0^1 q(t) t^power dt`` for every basis function (Gauss-Gegenbauer quadrature)."""
    out = []
    for lam, n_p in zip(FAMILIES, counts):
        t, w = special.roots_gegenbauer(40, lam)
        for p in range(n_p):
            out.append(0.5 * np.sum(w * special.eval_gegenbauer(2 * p, lam, t) * t**power))
    return np.array(out)


@lru_cache(maxsize=8)
def inner_table(n_inner, counts):
    """``int_0^1 q(t) cos(l pi t) dt`` for l = 0..n_inner-1 (hull-independent, cached)."""
    table = cosine_transform(np.pi * np.arange(n_inner), counts)
    table.setflags(write=False)
    return table
