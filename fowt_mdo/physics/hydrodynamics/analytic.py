"""Truncated vertical cylinder in finite depth: matched eigenfunctions with an edge Galerkin.

Radiation (surge, heave, pitch) and diffraction of a surface-piercing vertical circular
cylinder, radius ``a``, draft ``d``, in water of depth ``h`` (gap ``s = h - d`` under the
hull), after Yeung (1981), Garrett (1971) and Mavrakos (1988), with the unknown radial
velocity below the hull expanded in edge-singular Gegenbauer functions (Porter & Evans
1995) instead of the inner eigenfunctions, which turns the slowly converging mode
truncation into a 10 x 10 system per frequency and azimuthal order, and the
series into sums computed once per hull with a tail correction.

Formulation (z up, ``u = z + h``, time factor ``exp(+i w t)``, ``nu = w^2 / g``)
----------------------------------------------------------------------------
Azimuthal order ``m = 0`` (heave) and ``m = 1`` (``cos theta``: surge, pitch), potential per
unit body velocity ``phi = psi(r, u) cos(m theta)``:

- outer region ``r >= a``: ``psi = sum_n A_n R_n(r) Z_n(u)``, ``R_0 = H_m^(2)(k_0 r)/H_m^(2)(k_0 a)``
  (outgoing), ``R_n = K_m(k_n r)/K_m(k_n a)``, ``Z_n`` orthonormal (:mod:`.eigen`);
- inner region (``r <= a``, ``0 <= u <= s``): ``psi = psi_p + sum_l B_l I_m(lam_l r)/I_m(lam_l a) Y_l(u)``
  with the particular solutions ``psi_p = [u^2 - r^2/2]/(2s)`` (heave, ``d psi/dz = 1`` on the
  bottom) and ``psi_p = -[r u^2 - r^3/4]/(2s)`` (pitch about +y, ``d psi/dz = -x``);
- side wall (``u > s``) body condition ``d psi/dr = f``: ``f = 1`` (surge), ``z`` (pitch), 0 (heave);
- on ``r = a, u < s`` the radial velocity is ``v(u) = sum_p a_p q_p(u)`` (:mod:`.edge`). Then
  ``A_n R_n'(a) = int v Z_n + int f Z_n`` and ``B_l I_m'/I_m lam_l = int v Y_l - int psi_p,r Y_l``
  in closed form, and continuity of the potential, tested with every ``q_p`` (Galerkin),
  gives ``[sum_n V_pn V_qn / R_n' - sum_l W_pl W_ql / rho_l'] a_q = rhs_p``. For ``m = 0`` the
  constant inner mode adds the unknown ``B_0`` and the flux condition ``int v Y_0 = int psi_p,r Y_0``.

Diffraction: incident wave of unit amplitude toward +x with crest at x = 0,
``phi_I = (i g / w) cosh k_0(z+h)/cosh k_0 h exp(-i k_0 x)``,
``exp(-i k r cos theta) = sum_m eps_m (-i)^m J_m(k r) cos(m theta)``, same equations with
the incident field added to the outer potential and ``v`` the total radial velocity.

Coefficients, normals ``n`` out of the body: ``A_ij - i B_ij / w = -rho int phi_j n_i dS``,
``X_i = i w rho int (phi_I + phi_S) n_i dS``; ``n_5 = z n_x - x n_z`` (pitch about +y).
By symmetry ``A22 = A11``, ``A44 = A55``, ``A24 = A42 = -A15`` (roll about +x: the 90 degree turn
about z maps surge to sway and pitch to minus roll); yaw and heave-pitch couplings vanish.

Series and their truncation (convergence study, 40 frequencies over 0.1-2 rad/s)
-------------------------------------------------------------------------------
- Edge basis (:mod:`.edge`): two Gegenbauer families, ``(1 - t^2)^(-1/3) C_2p^(1/6)``
  (the ``rho^(-1/3)`` edge term) and ``(1 - t^2)^(+1/3) C_2p^(5/6)`` (the ``rho^(+1/3)`` term),
  ``n_edge = (8, 2)`` functions. The families overlap in their smooth parts, so the Galerkin
  matrix grows ill-conditioned with more functions (condition number ~1e12 at (8, 2),
  ~1e17 at (5, 5), where results became erratic); (8, 2) is the measured compromise.
- Outer series: the ``n_head = max(n_modes, nu_max h / (2 pi))`` lowest evanescent modes
  exactly at every frequency; the higher modes up to ``n_series`` at ``n_tail_nodes``
  Chebyshev nodes in ``nu`` on ``[0, nu_max]`` (three nodes beyond ``4 n_head``, where the
  terms are nearly linear in ``nu``), Lagrange-interpolated; beyond, a Kummer-type remainder
  (the terms decay like known powers of n, :func:`_gram_with_remainder`). Inner series:
  ``n_series`` terms plus the same remainder, frequency independent. Without the node
  interpolation (all modes at every frequency) the cost would be about ten times higher;
  with a fixed ``n_head`` of 8 the interpolation fails in short waves (errors of 1-10 %
  measured at 5 rad/s), hence its growth with ``nu_max h`` (:data:`HEAD_FACTOR`).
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
  1e-3 asked (``tests/test_hydro_analytic.py`` checks the doubling). For comparison,
  the plain eigenfunction matching (inner modes instead of the edge basis, inner/outer mode
  counts in the ratio of the region heights) needs about 160 outer modes for the same
  0.1 % (heave added mass of the worked example changes by 0.83 %, 0.14 %, 0.05 % from 40
  to 80, 160, 320 modes) and two seconds for 200 frequencies.
- Cost: about 10^4 (mode, frequency) evaluations of elementary functions; one 200-frequency
  solve takes ~16 ms of CPU on this project's 2-core machine (``benchmarks/bench_hydro.py``).
  Many hulls on one grid: :func:`fowt_mdo.physics.hydrodynamics.analytic_batch.solve_batch`, the
  same numbers (to the rounding noise of these ill-conditioned systems) several times
  faster per hull (``benchmarks/bench_hydro.py --batch``).

Validation (``tests/test_hydro_analytic.py``)
---------------------------------------------
- Long waves: ``X3 -> rho g pi a^2``, ``B33 -> rho pi^2 a^4 w / (4h)``,
  ``X1 -> i g k (rho V + A11)``, ``X5 -> i g k (M_FK + A51)`` (to 1e-4 at w = 0.002-0.005).
- Haskind-Newman relation in finite depth, ``B_jj = k |X_j|^2 / (4 rho g c_g)`` (heave) and
  ``k |X_j|^2 / (8 rho g c_g)`` (surge, pitch), B from the radiation solution and X from the
  diffraction solution: satisfied to 5e-6 or better on the four reference hulls;
  ``A15 = A51`` (two independent integrals) to 2e-5.
- OpenFLASH 1.0.41 (independent eigenfunction code, heave only), worked example hull at
  0.2-1.5 rad/s with 200 harmonics: A33 within 0.13 %, B33 within 0.3 %, about its own
  truncation error (its results move by 0.1-0.2 % between 50, 100 and 200 harmonics).
- Capytaine (:mod:`.bem`): signs and phases agree (A24 = -A15 with roll about +x, and
  X = conj of Capytaine's exciting force). On the spar (4.5, 50, 200) the BEM converges to
  first order in the panel size toward this solver: A11 differs by 3.1, 2.4, 1.7 % on the
  fine, finer and finest meshes, B55 by 4.7, 3.6, 2.6 %, and the Richardson extrapolation of
  the three meshes agrees within 0.1 % (A11, A55, A15, B11, B55) and 0.2-0.4 % (A33, B33).
  Worked example against the ``"fine"`` mesh (``benchmarks/bench_hydro.py``, 200
  frequencies): A33 0.27 %, B33 0.89 %, A11 1.55 %, A55 1.73 %, B55 2.10 %, ``|X|`` < 0.8 %,
  the same first-order mesh error as on the spar at that mesh.

References
----------
R. W. Yeung, "Added mass and damping of a vertical cylinder in finite-depth waters",
Applied Ocean Research 3 (1981) 119-133.
C. J. R. Garrett, "Wave forces on a circular dock", J. Fluid Mech. 46 (1971) 129-139.
S. A. Mavrakos, "Hydrodynamic coefficients for a thick-walled bottomless cylindrical body
floating in water of finite depth", Ocean Engineering 15 (1988) 213-229.
R. Porter and D. V. Evans, J. Fluid Mech. 294 (1995) 155-180 (edge-singular bases).
"""

from __future__ import annotations

import logging

import numpy as np
from scipy import special

from fowt_mdo.physics.hydrodynamics import edge, eigen
from fowt_mdo.physics.hydrodynamics.eigen import (
    InnerModes,
    evanescent_modes,
    evanescent_wavenumbers,
    propagating_mode,
    propagating_wavenumber,
)

logger = logging.getLogger(__name__)

#: defaults chosen by the convergence study in the module docstring
N_EDGE = (8, 2)
N_MODES = 8
N_SERIES = 800
N_TAIL_NODES = 8
#: modes computed exactly at every frequency: at least HEAD_FACTOR nu_max h / pi (measured:
#: 0.5 with 8 nodes is as accurate as 1.0 with 6 nodes, and 30 % cheaper)
HEAD_FACTOR = 0.5


def _gram(vectors, weight):
    """``sum_n v_n v_n^T w_n`` over the mode axis (-2): (..., n, k), (..., n) -> (..., k, k)."""
    return np.swapaxes(vectors * weight[..., None], -1, -2) @ vectors


def _gram_with_remainder(vectors, weight, index, decay):
    """Gram sum plus an estimate of the series remainder beyond the last index.

    Every entry decays like ``C n^-beta`` (with oscillating parts) where
    ``beta_ij = decay_i + decay_j + 1``; ``C`` is the mean of ``n^beta`` times the terms over
    the last quarter of the series (the oscillations average out), and the remainder is
    ``C zeta(beta, N + 1)`` (Hurwitz zeta): a Kummer-type tail correction. ``n^beta_ij`` is
    separable, so the mean is itself a Gram sum.

    Parameters
    ----------
    vectors : (..., n, k);  weight : (..., n);  index : (n,) mode numbers;  decay : (k,)
    """
    total = _gram(vectors, weight)
    window = slice(3 * index.size // 4, None)
    n_w = index[window].astype(float)
    scaled = vectors[..., window, :] * n_w[:, None] ** decay
    coef = _gram(scaled, weight[..., window] * n_w) / n_w.size
    beta = decay[:, None] + decay[None, :] + 1.0
    return total + coef * special.zeta(beta, index[-1] + 1.0)


def _edge_decay(counts):
    """Decay exponents of the edge projections: ``T_p(x) ~ x^-(lam + 1/2)``."""
    lam, _ = edge.family_orders(counts)
    return lam + 0.5


def _evanescent_vectors(k, depth, gap, n_edge):
    """Mode vectors ``[V_p (2 n_edge), wall0, wall1]`` of evanescent modes, shape k.shape + (P+2,)."""
    c, wall0, wall1 = evanescent_modes(k, depth, gap)
    v = (c * gap)[..., None] * edge.cosine_transform(k * gap, n_edge)
    return np.concatenate([v, wall0[..., None], wall1[..., None]], axis=-1)


def _lagrange(x, nodes):
    """Lagrange interpolation weights of ``nodes`` at ``x``: (x.size, nodes.size)."""
    out = np.ones((x.size, nodes.size))
    for i in range(nodes.size):
        for q in range(nodes.size):
            if q != i:
                out[:, i] *= (x - nodes[q]) / (nodes[i] - nodes[q])
    return out


def _chebyshev_nodes(top, count):
    """Chebyshev-Lobatto nodes on [0, top]."""
    return top * 0.5 * (1.0 - np.cos(np.pi * np.arange(count) / (count - 1)))


def _mode_terms(nu, first, count, a, h, s, n_edge):
    """Vectors ``b_n`` and weights ``1/R_n'`` (m = 0, 1) of modes first..first+count-1."""
    k = evanescent_wavenumbers(nu, h, count, first=first)
    dlog = eigen.k_log_derivatives(k * a)
    return _evanescent_vectors(k, h, s, n_edge), [a / d for d in dlog]


def _outer_grams(nu, a, h, s, opts):
    """Outer Gram matrices ``sum_n b_n b_n^T / R_n'`` over the evanescent modes, m = 0 and 1.

    Modes 1..n_head exactly at every frequency, ``n_head = max(n_modes, c nu_max h / pi)``
    (``c =`` :data:`HEAD_FACTOR`): the modes whose roots move far from their long-wave values
    ``n pi / h`` over the band.
    The terms of the higher modes are analytic in ``nu`` on [0, max nu] and are interpolated
    (Lagrange, ``n_tail_nodes`` Chebyshev nodes; three nodes beyond ``4 n_head``, where they
    are nearly linear in ``nu``); the series is closed by the remainder estimate of
    :func:`_gram_with_remainder`. Returns a list of two (n_w, P+2, P+2) arrays.
    """
    n_edge, n_series = opts["n_edge"], opts["n_series"]
    n_head = max(opts["n_modes"], int(np.ceil(HEAD_FACTOR * nu.max() * h / np.pi)))
    n_far = min(max(4 * n_head, n_head + 64), n_series - 64)
    decay = np.concatenate([_edge_decay(n_edge), [1.0, 1.0]])
    b, w = _mode_terms(nu, 1, n_head, a, h, s, n_edge)
    near = _chebyshev_nodes(nu.max(), opts["n_tail_nodes"])
    far = _chebyshev_nodes(nu.max(), 3)
    bn, wn = _mode_terms(near, n_head + 1, n_far - n_head, a, h, s, n_edge)
    bf, wf = _mode_terms(far, n_far + 1, n_series - n_far, a, h, s, n_edge)
    l_near, l_far = _lagrange(nu, near), _lagrange(nu, far)
    grams = []
    for m in (0, 1):
        tail = _gram_with_remainder(bf, wf[m], np.arange(n_far + 1, n_series + 1), decay)
        grams.append(_gram(b, w[m]) + np.einsum("wj,jik->wik", l_near, _gram(bn, wn[m]))
                     + np.einsum("wj,jik->wik", l_far, tail))
    return grams


def _propagating(nu, a, h, s, n_edge):
    """Propagating mode: ``k_0``, ``c_0``, vector ``b_0`` (n_w, P+2) and ``1/R_0'(a)`` for m = 0, 1."""
    k0 = propagating_wavenumber(nu, h)
    c0, wall0, wall1 = propagating_mode(k0, h, s)
    v = (c0 * s)[:, None] * edge.cosh_transform(k0 * s, k0 * h, n_edge)
    b0 = np.concatenate([v, wall0[:, None], wall1[:, None]], axis=1)
    inv_r0 = [a / eigen.hankel_log_derivative(m, k0 * a) for m in (0, 1)]
    return k0, c0, b0, inv_r0


def _inner_grams(a, s, opts):
    """Inner Gram ``sum_l e_l e_l^T / rho_l'`` with ``e_l = [W_p, Y_l(s) bottom_l, Qh_l, Qp_l]``.

    ``W_pl = int q_p Y_l``; ``bottom_l = int_0^a I_m(lam r)/I_m(lam a) r^(m+1) dr``; ``Qh, Qp`` the
    projections of the heave and pitch particular solutions' radial velocity on ``Y_l``;
    ``rho_l' = lam I_m'(lam a)/I_m(lam a)``. The constant mode of m = 0 has ``rho_0' = 0`` and is
    left out (its coefficient is an unknown of the heave system). Returns, for m = 0 and 1,
    the Gram matrix and ``e_0``.
    """
    inner = InnerModes(s, opts["n_series"])
    w = s * edge.inner_table(opts["n_series"], opts["n_edge"]) / inner.m_norm[:, None]
    lam = inner.lam[1:]
    x = lam * a
    next_ratio = eigen.i_next_ratios(x)
    dlog = eigen.i_log_derivatives(x)
    q_heave = -a / (2.0 * s) * inner.mean
    q_pitch = -(inner.moment2 - 0.75 * a * a * inner.mean) / (2.0 * s)
    decay = np.concatenate([_edge_decay(opts["n_edge"]), [1.0, 1.0, 2.0]])
    index = np.arange(1, inner.lam.size)
    out = []
    for m in (0, 1):
        bottom = np.empty_like(inner.lam)
        bottom[0] = a**2 / 2.0 if m == 0 else a**3 / 4.0
        bottom[1:] = a ** (m + 1) * next_ratio[m] / lam
        e = np.column_stack([w, inner.at_bottom * bottom, q_heave, q_pitch])
        gram = _gram_with_remainder(e[1:], a / dlog[m], index, decay)
        if m == 1:
            gram = gram + np.outer(e[0], e[0]) * a      # rho_0' = 1/a for (r/a)^1
        out.append((gram, e[0]))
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
    g_out = outer[0] + _gram(b0[:, None, :], inv_r0[:, None])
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
    g_out = outer[1] + _gram(b0[:, None, :], inv_r0[:, None])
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


def series_options(nu_max, depth, *, n_modes=None, n_edge=N_EDGE, n_series=N_SERIES,
                   n_tail_nodes=N_TAIL_NODES):
    """Validated truncation options of one depth and frequency band (see :func:`solve`).

    Returns a dict with ``n_modes`` (the minimum of exact modes), ``n_edge`` (a tuple of counts),
    ``n_series`` (raised to six times the exact modes of this band) and ``n_tail_nodes``.
    """
    head = N_MODES if n_modes is None else int(n_modes)
    counts = (int(n_edge), int(n_edge)) if np.ndim(n_edge) == 0 else tuple(int(n) for n in n_edge)
    if min(counts) < 1 or len(counts) != len(edge.FAMILIES) or int(n_tail_nodes) < 2:
        raise ValueError(f"n_edge must be positive ({len(edge.FAMILIES)} counts) and "
                         f"n_tail_nodes >= 2, got n_edge={n_edge}, n_tail_nodes={n_tail_nodes}")
    head_max = max(head, int(np.ceil(HEAD_FACTOR * nu_max * depth / np.pi)))
    return {"n_modes": head, "n_edge": counts, "n_series": max(int(n_series), 6 * head_max),
            "n_tail_nodes": int(n_tail_nodes)}


def solve(radius, draft, depth, omega, *, rho, g, n_modes=None, n_edge=N_EDGE,
          n_series=N_SERIES, n_tail_nodes=N_TAIL_NODES):
    """Added mass, radiation damping and exciting force of a truncated vertical cylinder.

    Parameters
    ----------
    radius, draft, depth : float
        ``a``, ``d``, ``h`` [m], ``0 < d < h`` (checked by the caller,
        :func:`fowt_mdo.physics.hydrodynamics.check_hull`).
    omega : ndarray, shape (n_w,)
        positive wave frequencies [rad/s].
    rho, g : float
        water density [kg/m^3], gravity [m/s^2].
    n_modes : int, optional
        outer evanescent modes computed exactly at every frequency (default
        :data:`N_MODES`), raised to ``HEAD_FACTOR max(nu) h / pi`` in short waves.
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
