"""The single-hull formulation of the truncated cylinder's matched eigenfunctions (numpy).

The equations of :mod:`fowt_mdo.physics.hydrodynamics.analytic_batch` (its module docstring)
for one hull, written as readably as numpy allows: the outer series as Gram sums over
mode vectors (exact head, Lagrange-interpolated tails, Kummer remainder), the inner series
from :mod:`oracles.modes_scipy`'s mode functions, and the Galerkin systems of each azimuthal
order solved as complex systems with ``numpy.linalg.solve`` (the heave system with its
constant inner mode as an extra unknown). The product solves every hull with the batched,
compiled solver; ``tests/test_hydro_analytic.py`` compares the two (within 3e-8 of each
coefficient's band maximum: the Galerkin systems' condition numbers are ~1e12) and checks
the physics (long-wave limits, Haskind-Newman, symmetry, convergence, Capytaine) here.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy import special

from fowt_mdo.physics.hydrodynamics import edge, eigen
from fowt_mdo.physics.hydrodynamics.inner_batch import gram, gram_with_remainder
from fowt_mdo.physics.hydrodynamics.series import (
    N_EDGE,
    N_SERIES,
    N_TAIL_NODES,
    chebyshev_nodes,
    edge_decay,
    lagrange_weights,
    remainder_window,
    section_bounds,
    series_options,
)
from fowt_mdo.physics.waves import dispersion_root
from oracles import modes_scipy as modes

logger = logging.getLogger(__name__)


def _gram_with_remainder(vectors, weight, index, decay):
    """Gram sum plus the Kummer-type estimate of the series remainder beyond the last index
    (:mod:`fowt_mdo.physics.hydrodynamics.series`): vectors (..., n, k), weight (..., n),
    index (n,) mode numbers, decay (k,)."""
    return gram_with_remainder(vectors, weight, *remainder_window(index, decay))


def _evanescent_vectors(k, depth, gap, n_edge):
    """Mode vectors ``[V_p (2 n_edge), wall0, wall1]`` of evanescent modes, shape k.shape + (P+2,)."""
    c, wall0, wall1 = modes.evanescent_modes(k, depth, gap)
    v = (c * gap)[..., None] * edge.cosine_transform(k * gap, n_edge)
    return np.concatenate([v, wall0[..., None], wall1[..., None]], axis=-1)


def _mode_terms(nu, first, count, a, h, s, n_edge):
    """Vectors ``b_n`` and weights ``1/R_n'`` (m = 0, 1) of modes first..first+count-1."""
    k = eigen.evanescent_wavenumbers(nu, h, count, first=first)
    dlog = modes.k_log_derivatives(k * a)
    return _evanescent_vectors(k, h, s, n_edge), [a / d for d in dlog]


def _outer_grams(nu, a, h, s, opts):
    """Outer Gram matrices ``sum_n b_n b_n^T / R_n'`` over the evanescent modes, m = 0 and 1.

    Modes 1..n_head exactly at every frequency, ``n_head = max(n_modes, c nu_max h / pi)``
    (``c = HEAD_FACTOR`` of :mod:`.series`): the modes whose roots move far from their long-wave values
    ``n pi / h`` over the band.
    The terms of the higher modes are analytic in ``nu`` on [0, max nu] and are interpolated
    (Lagrange, ``n_tail_nodes`` Chebyshev nodes; three nodes beyond ``4 n_head``, where they
    are nearly linear in ``nu``); the series is closed by the remainder estimate of
    :func:`_gram_with_remainder`. Returns a list of two (n_w, P+2, P+2) arrays.
    """
    n_edge, n_series = opts["n_edge"], opts["n_series"]
    n_head, n_far = section_bounds(nu.max(), h, opts)
    decay = np.concatenate([edge_decay(n_edge), [1.0, 1.0]])
    b, w = _mode_terms(nu, 1, n_head, a, h, s, n_edge)
    near = chebyshev_nodes(nu.max(), opts["n_tail_nodes"])
    far = chebyshev_nodes(nu.max(), 3)
    bn, wn = _mode_terms(near, n_head + 1, n_far - n_head, a, h, s, n_edge)
    bf, wf = _mode_terms(far, n_far + 1, n_series - n_far, a, h, s, n_edge)
    l_near, l_far = lagrange_weights(nu, near), lagrange_weights(nu, far)
    grams = []
    for m in (0, 1):
        tail = _gram_with_remainder(bf, wf[m], np.arange(n_far + 1, n_series + 1), decay)
        grams.append(gram(b, w[m]) + np.einsum("wj,jik->wik", l_near, gram(bn, wn[m]))
                     + np.einsum("wj,jik->wik", l_far, tail))
    return grams


def _propagating(nu, a, h, s, n_edge):
    """Propagating mode: ``k_0``, ``c_0``, vector ``b_0`` (n_w, P+2) and ``1/R_0'(a)`` for m = 0, 1."""
    k0 = dispersion_root(nu, h)
    c0, wall0, wall1 = modes.propagating_mode(k0, h, s)
    v = (c0 * s)[:, None] * modes.cosh_transform(k0 * s, k0 * h, n_edge)
    b0 = np.concatenate([v, wall0[:, None], wall1[:, None]], axis=1)
    inv_r0 = [a / modes.hankel_log_derivative(m, k0 * a) for m in (0, 1)]
    return k0, c0, b0, inv_r0


def _inner_grams(a, s, opts):
    """Inner Gram ``sum_l e_l e_l^T / rho_l'`` with ``e_l = [W_p, Y_l(s) bottom_l, Qh_l, Qp_l]``.

    ``W_pl = int q_p Y_l``; ``bottom_l = int_0^a I_m(lam r)/I_m(lam a) r^(m+1) dr``; ``Qh, Qp`` the
    projections of the heave and pitch particular solutions' radial velocity on ``Y_l``;
    ``rho_l' = lam I_m'(lam a)/I_m(lam a)``. The constant mode of m = 0 has ``rho_0' = 0`` and is
    left out (its coefficient is an unknown of the heave system). Returns, for m = 0 and 1,
    the Gram matrix and ``e_0``.
    """
    inner = modes.InnerModes(s, opts["n_series"])
    w = s * edge.inner_table(opts["n_series"], opts["n_edge"]) / inner.m_norm[:, None]
    lam = inner.lam[1:]
    x = lam * a
    next_ratio = modes.i_next_ratios(x)
    dlog = modes.i_log_derivatives(x)
    q_heave = -a / (2.0 * s) * inner.mean
    q_pitch = -(inner.moment2 - 0.75 * a * a * inner.mean) / (2.0 * s)
    decay = np.concatenate([edge_decay(opts["n_edge"]), [1.0, 1.0, 2.0]])
    index = np.arange(1, inner.lam.size)
    out = []
    for m in (0, 1):
        bottom = np.empty_like(inner.lam)
        bottom[0] = a**2 / 2.0 if m == 0 else a**3 / 4.0
        bottom[1:] = a ** (m + 1) * next_ratio[m] / lam
        e = np.column_stack([w, inner.at_bottom * bottom, q_heave, q_pitch])
        g_m = _gram_with_remainder(e[1:], a / dlog[m], index, decay)
        if m == 1:
            g_m = g_m + np.outer(e[0], e[0]) * a      # rho_0' = 1/a for (r/a)^1
        out.append((g_m, e[0]))
    return out


def _incident_forcing(m, w, g, k0, c0, a, inv_r0):
    """``beta = alpha_m [J_m(k0 a) - k0 J_m'(k0 a) / R_0'(a)]``: the incident wave's share of the
    outer mode-0 coefficient (its own amplitude on r = a plus the scattered part it forces),
    with ``alpha_m = (i g / w) eps_m (-i)^m / c_0``."""
    alpha = (1j * g / (w * c0)) if m == 0 else (2.0 * g / (w * c0))
    x = k0 * a
    return alpha * (special.jv(m, x) - k0 * special.jvp(m, x) * inv_r0)


def _heave_order(w, a, s, g, prop, outer, inner, opts):
    """m = 0: heave radiation and diffraction; returns ``int phi n_3 dS`` (n_w, 2)."""
    n_edge = opts["n_edge"]
    n_p = sum(n_edge)
    k0, c0, b0, inv_r0 = prop[0], prop[1], prop[2], prop[3][0]
    g_out = outer[0] + gram(b0[:, None, :], inv_r0[:, None])
    g_in, e0 = inner[0]
    beta = _incident_forcing(0, w, g, k0, c0, a, inv_r0)
    mat = np.zeros((w.size, n_p + 1, n_p + 1), complex)
    mat[:, :n_p, :n_p] = g_out[:, :n_p, :n_p] - g_in[:n_p, :n_p]
    mat[:, :n_p, n_p] = -e0[:n_p]
    mat[:, n_p, :n_p] = e0[:n_p]
    m0, m2 = s * edge.moments(n_edge, 0), s**3 * edge.moments(n_edge, 2)
    rhs = np.zeros((w.size, n_p + 1, 2), complex)
    rhs[:, :n_p, 0] = (m2 - 0.5 * a * a * m0) / (2.0 * s)     # int q_p psi_p, heave
    rhs[:, n_p, 0] = e0[n_p + 1]                                 # flux: int v Y_0 = Qh_0
    rhs[:, :n_p, 1] = -b0[:, :n_p] * beta[:, None]
    sol = np.linalg.solve(mat, rhs)
    coef, b_const = sol[:, :n_p], sol[:, n_p]
    bottom = np.einsum("p,wpr->wr", g_in[n_p, :n_p], coef) + e0[n_p] * b_const
    bottom[:, 0] += (s * s * a * a / 2.0 - a**4 / 8.0) / (2.0 * s)
    return -2.0 * np.pi * bottom


def _surge_pitch_order(w, a, s, g, prop, outer, inner, opts):
    """m = 1: surge, pitch radiation and diffraction.

    Returns ``int phi n_1 dS`` and ``int phi n_5 dS``, each (n_w, 3) for the columns
    (surge potential, pitch potential, diffraction potential).
    """
    n_edge = opts["n_edge"]
    n_p = sum(n_edge)
    iw0, iw1 = n_p, n_p + 1                        # wall rows of the outer Gram
    ib, iqp = n_p, n_p + 2                         # bottom and pitch-Q rows of the inner Gram
    k0, c0, b0, inv_r0 = prop[0], prop[1], prop[2], prop[3][1]
    g_out = outer[1] + gram(b0[:, None, :], inv_r0[:, None])
    g_in, _ = inner[1]
    beta = _incident_forcing(1, w, g, k0, c0, a, inv_r0)
    mat = g_out[:, :n_p, :n_p] - g_in[:n_p, :n_p]
    m0, m2 = s * edge.moments(n_edge, 0), s**3 * edge.moments(n_edge, 2)
    rhs = np.empty((w.size, n_p, 3), complex)
    rhs[:, :, 0] = -g_out[:, :n_p, iw0]
    rhs[:, :, 1] = -(a * m2 - a**3 / 4.0 * m0) / (2.0 * s) - g_in[:n_p, iqp] - g_out[:, :n_p, iw1]
    rhs[:, :, 2] = -b0[:, :n_p] * beta[:, None]
    coef = np.linalg.solve(mat, rhs)
    # side-wall integrals int psi dz, int z psi dz: A_n = (V_n . a + F_n) / R_n'
    forcing = np.stack([g_out[:, :, iw0], g_out[:, :, iw1], b0 * beta[:, None]], axis=-1)
    wall = np.einsum("wkp,wpr->wkr", g_out[:, :, :n_p], coef) + forcing   # rows iw0, iw1 used
    bottom = np.einsum("p,wpr->wr", g_in[ib, :n_p], coef)
    bottom[:, 1] -= g_in[ib, iqp]
    bottom[:, 1] += -(s * s * a**4 / 4.0 - a**6 / 24.0) / (2.0 * s)
    n1 = np.pi * a * wall[:, iw0]
    n5 = np.pi * a * wall[:, iw1] + np.pi * bottom
    return n1, n5


def solve(radius, draft, depth, omega, *, rho, g, n_modes=None, n_edge=N_EDGE,
          n_series=N_SERIES, n_tail_nodes=N_TAIL_NODES):
    """Added mass, radiation damping and exciting force of a truncated vertical cylinder.

    Parameters
    ----------
    radius, draft, depth : float
        ``a``, ``d``, ``h`` [m], ``0 < d < h``.
    omega : ndarray, shape (n_w,)
        positive wave frequencies [rad/s].
    rho, g : float
        water density [kg/m^3], gravity [m/s^2].
    n_modes, n_edge, n_series, n_tail_nodes
        truncation options (:func:`fowt_mdo.physics.hydrodynamics.series.series_options`).

    Returns
    -------
    A : ndarray (n_w, 6, 6)
        added mass about (0, 0, 0) [kg, kg m, kg m^2].
    B : ndarray (n_w, 6, 6)
        radiation damping [N s/m, N s, N m s].
    X : ndarray (n_w, 6) complex
        exciting force per unit wave amplitude, ``Re[X e^{i w t}]``, phase of the crest at x = 0.
    """
    a, d, h = float(radius), float(draft), float(depth)
    s = h - d
    w = np.asarray(omega, dtype=float)
    nu = w * w / g
    opts = series_options(nu.max(), h, n_modes=n_modes, n_edge=n_edge, n_series=n_series,
                          n_tail_nodes=n_tail_nodes)
    logger.debug("cylinder a=%g d=%g h=%g: %d frequencies, options %s", a, d, h, w.size, opts)
    outer = _outer_grams(nu, a, h, s, opts)
    inner = _inner_grams(a, s, opts)
    prop = _propagating(nu, a, h, s, opts["n_edge"])
    n3 = _heave_order(w, a, s, g, prop, outer, inner, opts)
    n1, n5 = _surge_pitch_order(w, a, s, g, prop, outer, inner, opts)
    radiation = np.zeros((w.size, 6, 6), complex)
    radiation[:, 2, 2] = n3[:, 0]
    radiation[:, 0, 0], radiation[:, 0, 4] = n1[:, 0], n1[:, 1]
    radiation[:, 4, 0], radiation[:, 4, 4] = n5[:, 0], n5[:, 1]
    # sway/roll from surge/pitch by the 90 degree turn about z (roll about +x = -pitch image)
    radiation[:, 1, 1], radiation[:, 3, 3] = radiation[:, 0, 0], radiation[:, 4, 4]
    radiation[:, 1, 3], radiation[:, 3, 1] = -radiation[:, 0, 4], -radiation[:, 4, 0]
    impedance = -rho * radiation                      # A - i B / w
    added_mass = impedance.real
    damping = -w[:, None, None] * impedance.imag
    force = np.zeros((w.size, 6), complex)
    force[:, 0], force[:, 2], force[:, 4] = n1[:, 2], n3[:, 1], n5[:, 2]
    return added_mass, damping, 1j * w[:, None] * rho * force
