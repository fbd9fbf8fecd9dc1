"""Compiled (numba) power series of the batched cylinder solver's edge transforms.

- :func:`families_by_series`: ``J_{lam+2p}(x)/x^lam`` (below ``x = 12``, the outer sections)
  or ``I_{lam+2p}(x)/x^lam`` (below 30, the propagating mode) of every basis function, from
  the power series ``(x/2)^j 2^-lam sum_k (+-x^2/4)^k / (k! Gamma(mu+k+1))`` (``mu = lam + j``)
  at the two highest orders of every family, then the downward recurrence
  ``f_{mu-1} = (2 mu / x) f_mu -+ f_{mu+1}`` (stable for ``J``, ``+`` for ``I``);
- :func:`series_transform`: the edge transform ``scale int_0^1 q(t) cos(x t) dt`` from it;
- :func:`ive_large`: ``I_{lam+2p}(x) e^-x / x^lam`` above 30 from the asymptotic series
  (DLMF 10.40.1) at ``lam`` and ``lam + 1`` and the upward recurrence
  ``I_{mu+1} = I_{mu-1} - (2 mu / x) I_mu``.

Coefficient tables from :mod:`.bessel_tables`. Point by point, no fast-math (no FMA
contraction, no reassociation), powers by ``pow``; the numpy formulation of the same
operations is the tests' oracle (``tests/oracles/hydro_numpy.py``), equal to a few ulp
(``tests/test_hydro_analytic.py`` states the bounds). Exponentials stay in numpy.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: points per block: the loops over a block's points are what the compiler vectorises
BLOCK = 64


@njit(cache=True)
def families_by_series(x, table, lams, counts, two_pow, sign, out):
    """``J_{lam+2p}(x)/x^lam`` (sign -1) or ``I_{lam+2p}(x)/x^lam`` (+1) of 1-D ``x`` into
    ``out`` (P, N).

    ``table`` (n_terms, 2, families) the power-series coefficients of
    :func:`.bessel_tables.series_table` (highest power first), ``lams`` and ``counts`` per
    family, ``two_pow`` their ``2^-lam``, ``sign`` -1 for ``J``, +1 for ``I``.
    """
    n_terms = table.shape[0]
    n_fam = lams.size
    half = np.empty(BLOCK)
    t = np.empty(BLOCK)
    inv_x = np.empty(BLOCK)
    sums = np.empty((2, n_fam, BLOCK))
    cur = np.empty(BLOCK)
    above = np.empty(BLOCK)
    for i0 in range(0, x.size, BLOCK):
        n = min(BLOCK, x.size - i0)
        for i in range(n):
            half[i] = 0.5 * x[i0 + i]
            t[i] = sign * half[i] * half[i]
            inv_x[i] = 1.0 / x[i0 + i]
        for r in range(2):
            for f in range(n_fam):
                total = sums[r, f]
                c0, c1 = table[0, r, f], table[1, r, f]
                for i in range(n):
                    total[i] = c0 * t[i]
                    total[i] += c1
                for k in range(2, n_terms):
                    ck = table[k, r, f]
                    for i in range(n):
                        total[i] = total[i] * t[i] + ck
        col = 0
        for f in range(n_fam):
            n_p = counts[f]
            top = 2 * (n_p - 1)
            lam = lams[f]
            for i in range(n):
                if top == 0:                 # numpy's fast paths of ndarray ** int
                    power = 1.0
                elif top == 2:
                    power = half[i] * half[i]
                else:
                    power = half[i] ** np.float64(top)
                base = power * two_pow[f]
                cur[i] = base * sums[0, f, i]
                above[i] = base * half[i] * sums[1, f, i]
                out[col + n_p - 1, i0 + i] = cur[i]
            for j in range(top, 0, -1):      # f_{mu-1} = (2 mu / x) f_mu + sign f_{mu+1}
                two_mu = 2.0 * (lam + j)
                for i in range(n):
                    below = two_mu * inv_x[i] * cur[i]
                    below -= (-sign) * above[i]
                    above[i] = cur[i]
                    cur[i] = below
                if (j - 1) % 2 == 0:
                    row = col + (j - 1) // 2
                    for i in range(n):
                        out[row, i0 + i] = cur[i]
            col += n_p


@njit(cache=True)
def series_transform(x, table, lams, counts, two_pow, pref, scale, out):
    """``scale int_0^1 q(t) cos(x t) dt`` (P, N) of 1-D ``0 < x < 12``, written to ``out``
    (``pref`` the transform prefactors of :func:`.edge._family_constants`)."""
    families_by_series(x, table, lams, counts, two_pow, -1.0, out)
    for p in range(out.shape[0]):
        for i in range(x.size):
            out[p, i] = out[p, i] * (pref[p] * scale[i])


@njit(cache=True)
def ive_large(x, c0, c1, lams, counts, out):
    """``I_{lam+2p}(x) e^-x / x^lam`` of 1-D ``x >= 30`` into ``out`` (P, N): ``c0, c1``
    (families, terms) the alternating Hankel coefficients of orders ``lam`` and ``lam + 1``,
    lowest power first (:func:`.bessel_tables.ive_constants`)."""
    n_terms = c0.shape[1]
    for i in range(x.size):
        y = 0.125 / x[i]
        amp = 1.0 / np.sqrt(2.0 * np.pi * x[i])
        inv_x = 1.0 / x[i]
        col = 0
        for f in range(lams.size):
            h0 = c0[f, n_terms - 1] * y      # Horner, highest power first
            h0 += c0[f, n_terms - 2]
            h1 = c1[f, n_terms - 1] * y
            h1 += c1[f, n_terms - 2]
            for k in range(n_terms - 3, -1, -1):
                h0 *= y
                h0 += c0[f, k]
                h1 *= y
                h1 += c1[f, k]
            i_prev = amp * h0
            i_cur = amp * h1
            lam = lams[f]
            x_pow = x[i] ** -lam
            out[col, i] = i_prev * x_pow
            mu = lam + 1.0
            for p in range(1, counts[f]):
                for _ in range(2):
                    nxt = i_prev - (2.0 * mu) * inv_x * i_cur
                    i_prev = i_cur
                    i_cur = nxt
                    mu += 1.0
                out[col + p, i] = i_prev * x_pow
            col += counts[f]
