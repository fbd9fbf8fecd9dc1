"""Bessel-type functions of the batched cylinder solver, on blocks of many hulls' arguments.

- :func:`cosh_transform`: the edge basis's ``int_0^1 q(t) cosh(x t) dt / cosh(x_ref)`` of the
  propagating mode (:mod:`.edge`), with ``I_mu(x) e^-x`` from its power series below
  ``x = 30`` (downward recurrence) or its asymptotic series at the two lowest orders of each
  family above (upward recurrence, which loses at most ``e^(mu^2/x)`` ~ 1e3 ulp there);
  compiled (:mod:`.series_kernels`);
- :func:`k1_over_k0`, :func:`i1_over_i0`: the fitted pieces below ``x = 15`` and the ratio of
  the asymptotic series above (:mod:`.bessel_tables`), compiled
  (:func:`.kernels.bessel_ratio`); below the fitted octaves (``x < 2^-13``: a radius below
  ~1e-4 of the depth) scipy's exponentially scaled functions, which the fit does not cover;
- :func:`outgoing_wave_functions`: ``H_m^(2)`` and ``J_m`` of integer order from
  ``scipy.special.j0, j1, y0, y1``.

Results in component-first layout ``(P, ...)``. The numpy formulations of the compiled
code are the tests' oracles (``tests/oracles/hydro_numpy.py``); ``tests/test_hydro_analytic.py``
checks both against scipy and against each other.
"""

from __future__ import annotations

import numpy as np
from scipy import special

from fowt_mdo.physics.hydrodynamics import bessel_tables as bt
from fowt_mdo.physics.hydrodynamics import edge, kernels, series_kernels


def cosh_transform(x, x_ref, counts):
    """``int_0^1 q(t) cosh(x t) dt / cosh(x_ref)`` (``0 < x <= x_ref``, 1-D), shape ``(P, N)``.

    ``I_mu(x) = (I_mu(x) e^-x) e^x`` and ``e^x / cosh(x_ref) = 2 e^(x - x_ref) / (1 + e^(-2 x_ref))``:
    nothing overflows. C-contiguous work arrays: one compiled specialisation.
    """
    lam, p, pref = edge._family_constants(counts)
    ive = np.empty((lam.size, x.size))
    small = x < bt.X_I_SERIES
    n_small = np.count_nonzero(small)
    table, lams, n_per, two_pow = bt.series_constants(counts, bt.N_I_SERIES)
    if n_small:
        xs = x[small] if n_small < x.size else np.ascontiguousarray(x, dtype=float)
        part = np.empty((lam.size, n_small))
        series_kernels.families_by_series(xs, table, lams, n_per, two_pow, 1.0, part)
        ive[:, small] = part * np.exp(-xs)
    if n_small < x.size:
        part = np.empty((lam.size, x.size - n_small))
        series_kernels.ive_large(np.ascontiguousarray(x[~small]), *bt.ive_constants(), lams,
                                 n_per, part)
        ive[:, ~small] = part
    scale = 2.0 * np.exp(x - x_ref) / (1.0 + np.exp(-2.0 * x_ref))
    return (pref * (-1.0) ** p)[:, None] * ive * scale


def _ratio(x, kind, sign):
    x = np.ascontiguousarray(x, dtype=float)
    out = np.empty_like(x)
    kernels.bessel_ratio(x, *bt.compiled_ratio_constants(kind, sign), out)
    tiny = bt.below_fitted_octaves(x)
    if tiny.any():
        num, den = bt.SMALL_RATIOS[kind]
        out[tiny] = num(x[tiny]) / den(x[tiny])
    return out


def k1_over_k0(x):
    """``K_1(x) / K_0(x)`` for ``x > 0`` (any shape)."""
    return _ratio(x, "k", 1.0)


def i1_over_i0(x):
    """``I_1(x) / I_0(x)`` for ``x > 0`` (any shape)."""
    return _ratio(x, "i", -1.0)


def outgoing_wave_functions(x):
    """``J_0, J_1`` and the log-derivatives ``x H_m^(2)'(x) / H_m^(2)(x)``, m = 0, 1.

    ``H_m^(2) = J_m - i Y_m``; ``x H_0'/H_0 = -x H_1/H_0`` and ``x H_1'/H_1 = x H_0/H_1 - 1``.
    """
    j0, j1 = special.j0(x), special.j1(x)
    h0, h1 = j0 - 1j * special.y0(x), j1 - 1j * special.y1(x)
    return j0, j1, (-x * h1 / h0, x * h0 / h1 - 1.0)
