"""The series of the cylinder solver: truncation, interpolation in frequency, remainders.

The outer potential is a sum over the evanescent modes of the water depth and the inner
potential one over the modes of the gap under the hull (:mod:`.eigen`); both sums are
truncated, the outer one partly interpolated in frequency and both closed by a remainder
estimate. This module holds the truncation options and the hull-independent tables of one
depth (:func:`depth_tables`): the wavenumbers, normalisations and Lagrange weights of
every section of the outer series and the Hurwitz-zeta factors of the remainders.

Series and their truncation (convergence study, 40 frequencies over 0.1-2 rad/s)
-------------------------------------------------------------------------------
- Edge basis (:mod:`.edge`): two Gegenbauer families, ``(1 - t^2)^(-1/3) C_2p^(1/6)``
  (the ``rho^(-1/3)`` edge term) and ``(1 - t^2)^(+1/3) C_2p^(5/6)`` (the ``rho^(+1/3)`` term),
  ``n_edge = (8, 2)`` functions. The families overlap in their smooth parts, so the Galerkin
  matrix grows ill-conditioned with more functions (condition number ~1e12 at (8, 2),
  ~1e17 at (5, 5), where results became erratic); (8, 2) is the measured compromise.
- Outer series: the ``n_head = max(n_modes, HEAD_FACTOR nu_max h / pi)`` lowest evanescent
  modes exactly at every frequency (the "head" section); the higher modes up to
  ``n_series`` at ``n_tail_nodes`` Chebyshev nodes in ``nu`` on ``[0, nu_max]`` (three
  nodes beyond ``4 n_head``, where the terms are nearly linear in ``nu``),
  Lagrange-interpolated (the "near" and "far" sections); beyond, a Kummer-type remainder:
  every Gram entry decays like ``C n^-beta``, ``beta_ij = decay_i + decay_j + 1``
  (:func:`edge_decay`), ``C`` is the mean of ``n^beta`` times the terms over the last
  quarter of the series (the oscillations average out) and the remainder is
  ``C zeta(beta, N + 1)`` (Hurwitz zeta; ``n^beta_ij`` is separable, so the mean is itself
  a Gram sum). Inner series: ``n_series`` terms plus the same remainder, frequency
  independent. With a fixed ``n_head`` of 8 the interpolation fails in short waves (errors
  of 1-10 % measured at 5 rad/s), hence its growth with ``nu_max h``.
- Measured on the reference hulls barge (22, 4, 200), worked example (10, 29.125, 200),
  spar (4.5, 50, 200) and 60 m site (10, 20, 60) [radius, draft, depth in m], as the
  largest change of A11, A33, A55, A15, B11, B33, B55, B15, X1, X3, X5 over the band,
  normalised by the coefficient's largest value:

  ==================================================  =======  =======  =======  =======
  change                                               barge    example  spar     60 m
  ==================================================  =======  =======  =======  =======
  ``n_series`` 800 -> 1600 (doubled)                   8.9e-5   6.3e-6   3.6e-6   3.7e-7
  ``n_modes`` 8 -> 16 and ``n_tail_nodes`` 8 -> 16     2.8e-5   5.4e-6   7.3e-6   3.8e-7
  ``n_edge`` (8, 2) -> (10, 3)                         5.8e-5   2.1e-5   1.2e-5   3.3e-6
  ``n_edge`` (8, 2) -> (4, 1) (halved)                 7.5e-3   1.3e-3   5.0e-3   6.3e-5
  defaults vs 12800 terms, 64 modes, 8 nodes, (10, 3)  1.1e-4   5.2e-6   5.5e-6   2.5e-7
  ``n_series`` 200 vs that reference                   3.7e-3   2.9e-4   1.9e-4   1.7e-5
  ``n_series`` 400 vs that reference                   5.9e-4   4.0e-5   2.1e-5   7.7e-6
  ==================================================  =======  =======  =======  =======

  On a log grid 0.01-5 rad/s (a hull in 300 m added) the defaults stay within 9e-5 of a
  6400-term, 64-mode reference. So the defaults are converged to about 1e-4, against the
  1e-3 asked (``tests/test_hydro_analytic.py`` checks the doubling). For comparison, the
  plain eigenfunction matching (inner modes instead of the edge basis, inner/outer mode
  counts in the ratio of the region heights) needs about 160 outer modes for the same
  0.1 % (heave added mass of the worked example changes by 0.83 %, 0.14 %, 0.05 % from 40
  to 80, 160, 320 modes).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import special

from fowt_mdo.physics.hydrodynamics import edge, eigen
from fowt_mdo.physics.waves import dispersion_root

#: defaults chosen by the convergence study in the module docstring
N_EDGE = (8, 2)
N_MODES = 8
N_SERIES = 800
N_TAIL_NODES = 8
#: modes computed exactly at every frequency: at least HEAD_FACTOR nu_max h / pi (measured:
#: 0.5 with 8 nodes is as accurate as 1.0 with 6 nodes, and 30 % cheaper)
HEAD_FACTOR = 0.5


def series_options(nu_max, depth, *, n_modes=None, n_edge=N_EDGE, n_series=N_SERIES,
                   n_tail_nodes=N_TAIL_NODES):
    """Validated truncation options of one depth and frequency band.

    Parameters
    ----------
    nu_max : float
        largest ``omega^2 / g`` of the band [1/m].
    depth : float
        water depth [m].
    n_modes : int, optional
        outer evanescent modes computed exactly at every frequency (default
        :data:`N_MODES`), raised to ``HEAD_FACTOR nu_max h / pi`` in short waves.
    n_edge : int or (int, int)
        Gegenbauer functions of the two edge families (default :data:`N_EDGE`); an int
        means the same number in both.
    n_series : int
        terms of the outer and inner series before the remainder estimate (raised to at
        least six times the exactly computed modes).
    n_tail_nodes : int
        Chebyshev nodes in ``nu`` of the outer series' frequency-interpolated part (>= 2).

    Returns
    -------
    dict with ``n_modes``, ``n_edge`` (a tuple of counts), ``n_series`` and ``n_tail_nodes``.
    """
    head = N_MODES if n_modes is None else int(n_modes)
    counts = (int(n_edge), int(n_edge)) if np.ndim(n_edge) == 0 else tuple(int(n) for n in n_edge)
    if min(counts) < 1 or len(counts) != len(edge.FAMILIES) or int(n_tail_nodes) < 2:
        raise ValueError(f"n_edge must be positive ({len(edge.FAMILIES)} counts) and "
                         f"n_tail_nodes >= 2, got n_edge={n_edge}, n_tail_nodes={n_tail_nodes}")
    head_max = max(head, int(np.ceil(HEAD_FACTOR * nu_max * depth / np.pi)))
    return {"n_modes": head, "n_edge": counts, "n_series": max(int(n_series), 6 * head_max),
            "n_tail_nodes": int(n_tail_nodes)}


def edge_decay(counts):
    """Decay exponents of the edge projections: ``T_p(x) ~ x^-(lam + 1/2)``."""
    lam, _ = edge.family_orders(counts)
    return lam + 0.5


def lagrange_weights(x, nodes):
    """Lagrange interpolation weights of ``nodes`` at ``x``: (x.size, nodes.size)."""
    out = np.ones((x.size, nodes.size))
    for i in range(nodes.size):
        for q in range(nodes.size):
            if q != i:
                out[:, i] *= (x - nodes[q]) / (nodes[i] - nodes[q])
    return out


def chebyshev_nodes(top, count):
    """Chebyshev-Lobatto nodes on [0, top]."""
    return top * 0.5 * (1.0 - np.cos(np.pi * np.arange(count) / (count - 1)))


def section_bounds(nu_max, depth, opts):
    """Last mode of the head and of the near section: ``n_head``, ``n_far``."""
    n_head = max(opts["n_modes"], int(np.ceil(HEAD_FACTOR * nu_max * depth / np.pi)))
    return n_head, min(max(4 * n_head, n_head + 64), opts["n_series"] - 64)


@dataclass(frozen=True)
class Section:
    """Evanescent modes of one part of the outer series at one depth: ``rows`` frequencies
    (the grid, or Chebyshev nodes in ``nu``) times ``modes`` consecutive modes, flattened."""

    rows: int
    modes: int
    k: np.ndarray          # (rows * modes,) wavenumbers
    inv_k: np.ndarray
    c: np.ndarray          # normalisations c_n
    sin_h: np.ndarray      # sin k h, cos k h
    cos_h: np.ndarray
    amplitude: np.ndarray  # (families, rows * modes): c sqrt(2/pi) k^-(lam + 1/2)
    k_min: float


@dataclass(frozen=True)
class DepthTables:
    """Hull-independent data of one depth."""

    depth: float
    opts: dict
    sections: tuple        # head (every frequency), near and far tails (at nodes)
    lagrange: tuple        # (n_w, nodes) weights of the near and far sections
    far_window: tuple      # (start, n^decay (K, n_win), n_win as float) of the outer remainder
    far_zeta: np.ndarray   # (K, K) zeta(beta, N + 1)
    inner_window: tuple    # the same for the inner series
    inner_zeta: np.ndarray
    k0: np.ndarray         # (n_w,) propagating wavenumbers
    c0: np.ndarray


def _section(k, h):
    lam = np.array(edge.FAMILIES)
    flat = k.ravel()
    c = 1.0 / np.sqrt(0.5 * h + np.sin(2.0 * flat * h) / (4.0 * flat))
    amplitude = c * np.sqrt(2.0 / np.pi) * flat ** -(lam[:, None] + 0.5)
    return Section(rows=k.shape[0], modes=k.shape[1], k=flat, inv_k=1.0 / flat, c=c,
                   sin_h=np.sin(flat * h), cos_h=np.cos(flat * h), amplitude=amplitude,
                   k_min=float(flat.min()))


def remainder_window(index, decay):
    """Window (last quarter of the series) and Hurwitz-zeta factors of the remainder
    estimate (module docstring) for mode numbers ``index``: ``(start, n_win^decay (K, n),
    n_win)`` and ``zeta(decay_i + decay_j + 1, N + 1)`` (K, K)."""
    start = 3 * index.size // 4
    n_win = index[start:].astype(float)
    zeta = special.zeta(decay[:, None] + decay[None, :] + 1.0, index[-1] + 1.0)
    return (start, n_win ** decay[:, None], n_win), zeta


def depth_tables(nu, h, opts):
    """The :class:`DepthTables` of depth ``h`` for the frequencies ``nu = omega^2 / g``."""
    n_edge, n_series = opts["n_edge"], opts["n_series"]
    n_head, n_far = section_bounds(nu.max(), h, opts)
    near = chebyshev_nodes(nu.max(), opts["n_tail_nodes"])
    far = chebyshev_nodes(nu.max(), 3)
    ks = [eigen.evanescent_wavenumbers(nu, h, n_head),
          eigen.evanescent_wavenumbers(near, h, n_far - n_head, first=n_head + 1),
          eigen.evanescent_wavenumbers(far, h, n_series - n_far, first=n_far + 1)]
    far_window, far_zeta = remainder_window(np.arange(n_far + 1, n_series + 1),
                                            np.concatenate([edge_decay(n_edge), [1.0, 1.0]]))
    inner_window, inner_zeta = remainder_window(
        np.arange(1, n_series), np.concatenate([edge_decay(n_edge), [1.0, 1.0, 2.0]]))
    k0 = dispersion_root(nu, h)
    tanh_h = np.tanh(k0 * h)
    sech_h = 2.0 * np.exp(-k0 * h) / (1.0 + np.exp(-2.0 * k0 * h))
    return DepthTables(
        depth=h, opts=opts, sections=tuple(_section(k, h) for k in ks),
        lagrange=(lagrange_weights(nu, near), lagrange_weights(nu, far)),
        far_window=far_window, far_zeta=far_zeta, inner_window=inner_window,
        inner_zeta=inner_zeta, k0=k0, c0=1.0 / np.sqrt(0.5 * h * sech_h**2 + tanh_h / (2.0 * k0)))


@lru_cache(maxsize=8)
def cached_depth_tables(nu_bytes, h, opts_items):
    """:func:`depth_tables` cached on (grid, depth, options): the part of a single-hull
    solve that does not depend on the hull (the tables are only read, never written)."""
    return depth_tables(np.frombuffer(nu_bytes), h, dict(opts_items))
