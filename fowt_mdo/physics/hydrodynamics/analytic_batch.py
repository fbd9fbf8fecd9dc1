"""Truncated vertical cylinders in finite depth: matched eigenfunctions with an edge Galerkin.

Radiation (surge, heave, pitch) and diffraction of surface-piercing vertical circular
cylinders, radius ``a``, draft ``d``, in water of depth ``h`` (gap ``s = h - d`` under the
hull), after Yeung (1981), Garrett (1971) and Mavrakos (1988), with the unknown radial
velocity below the hull expanded in edge-singular Gegenbauer functions (Porter & Evans
1995) instead of the inner eigenfunctions, which turns the slowly converging mode
truncation into a 10 x 10 system per frequency and azimuthal order, and the series into
sums computed once per hull with a tail correction (:mod:`.series`). Many hulls on one
frequency grid are solved together; one hull is a batch of one.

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

Batching
--------
- hulls are grouped by water depth; within a group every hull has the same mode counts,
  so the dispersion roots, the normalisations ``c_n``, ``sin k_n h``, ``cos k_n h``, the
  Lagrange weights of the interpolated outer tail and the Hurwitz-zeta factors of the
  remainders are computed once per depth (:func:`.series.depth_tables`, cached);
- hulls are processed in chunks of about :data:`CHUNK_POINTS` (hull, mode, frequency)
  points; the Gram sums of every section of the outer series in one compiled call per
  section (:func:`.kernels.section_grams_hulls`), those of the inner series by
  :func:`.inner_batch.inner_grams`;
- the Galerkin systems of all (hull, frequency) pairs of a chunk are solved together:
  their matrix is ``R + i gamma u u^T``, ``R`` real (outer minus inner Gram), the rank-one
  imaginary part from the propagating mode (:func:`.linalg_batch.solve_galerkin`); the
  heave system's constant inner mode is eliminated as a bordered block.

The Galerkin systems have condition numbers ~1e12: the coefficients move by up to ~8e-9 of
a coefficient's band maximum when the radius changes by one ulp (depth 200 m; ~1e-11 at
60 m). Memory: ~15-25 MB of work arrays per chunk whatever the number of hulls, plus the
outputs (0.7 kB per hull and frequency).

Validation (``tests/test_hydro_analytic.py``)
---------------------------------------------
- Long waves: ``X3 -> rho g pi a^2``, ``B33 -> rho pi^2 a^4 w / (4h)``,
  ``X1 -> i g k (rho V + A11)``, ``X5 -> i g k (M_FK + A51)`` (to 1e-4 at w = 0.002-0.005).
- The single-hull formulation of the same equations in numpy
  (``tests/oracles/cylinder_single_hull.py``): within 3e-8 of each coefficient's band
  maximum (the one-ulp sensitivity above).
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
from functools import lru_cache

import numpy as np

from fowt_mdo.physics.hydrodynamics import bessel_batch, bessel_tables, edge, kernels
from fowt_mdo.physics.hydrodynamics.inner_batch import inner_grams
from fowt_mdo.physics.hydrodynamics.linalg_batch import solve_galerkin
from fowt_mdo.physics.hydrodynamics.series import (
    N_EDGE,
    N_SERIES,
    N_TAIL_NODES,
    cached_depth_tables,
    series_options,
)

logger = logging.getLogger(__name__)

#: (hull, mode, frequency) points per chunk of hulls: bounds the work arrays (~100 bytes a
#: point: ~25 MB) and amortises the per-chunk numpy calls
CHUNK_POINTS = 2**18
_EMPTY = np.empty(0)


def section_grams(tab, sec, a, s, tail):
    """Gram sums ``sum_n b_n b_n^T / R_n'`` of one section (:class:`.series.Section`),
    m = 0 (P x P) and m = 1 ((P+2) square), each (nc, rows, K, K); the far tail (``tail``)
    with its remainder. One compiled call, :func:`.kernels.section_grams_hulls`, with
    ``K_1/K_0`` passed in where a section has arguments below the fitted octaves."""
    counts = tab.opts["n_edge"]
    consts = _kernel_constants(counts)
    n_p = consts[1].size
    grams = [np.empty((a.size * sec.rows, n, n)) for n in (n_p, n_p + 2)]
    given = _EMPTY
    if bessel_tables.below_fitted_octaves(a.min() * sec.k_min):
        given = bessel_batch.k1_over_k0(a[:, None] * sec.k).ravel()
    if tail:
        start, n_pow, n_win = tab.far_window
        tail_args = (start, n_pow, n_pow * n_win, tab.far_zeta)
    else:
        tail_args = consts[-1]
    kernels.section_grams_hulls(
        a, s, tab.depth, s[:, None] ** (0.5 - consts[0]), sec.rows, sec.k, sec.inv_k, sec.c,
        sec.sin_h, sec.cos_h, sec.amplitude, sec.modes, *consts[2:-1], given, *tail_args, *grams)
    return [g.reshape(a.size, sec.rows, *g.shape[1:]) for g in grams]


@lru_cache(maxsize=4)
def _kernel_constants(counts):
    """Hull-independent arguments of :func:`.kernels.section_grams`."""
    lam = np.array(edge.FAMILIES)
    sign = np.where(np.arange(10) % 4 < 2, 1.0, -1.0)
    hankel = np.array([[bessel_tables.hankel_coefficients(mu, 10) * sign for mu in (f, f + 1.0)]
                       for f in edge.FAMILIES])
    phi = (0.5 * lam + 0.25) * np.pi
    n_k = sum(counts) + 2
    table, lams, n_per, two_pow = bessel_tables.series_constants(counts, edge._N_SERIES)
    return (lam, edge._family_constants(counts)[2], n_per, lams, edge._family_constants(counts)[2],
            hankel, np.stack([np.cos(phi), np.sin(phi)], 1), table, two_pow,
            *bessel_tables.compiled_ratio_constants("k", 1.0),
            (-1, np.ones((n_k, 1)), np.ones((n_k, 1)), np.ones((n_k, n_k))))   # no remainder


def _outer_grams(tab, a, s):
    """Outer Gram matrices of the evanescent series: m = 0 (P x P) and m = 1 (P+2 square),
    each (nc, n_w, K, K); head exact, tails interpolated from their nodes, remainder added."""
    head, near, far = (section_grams(tab, sec, a, s, tail=i == 2)
                       for i, sec in enumerate(tab.sections))
    weights = np.concatenate(tab.lagrange, axis=1)                    # (n_w, nodes)
    for m in (0, 1):                     # head += sum_j l_j(nu) G(node j)
        nodes = np.concatenate([near[m], far[m]], axis=1)                # (nc, nodes, K, K)
        head[m] += (weights @ nodes.reshape(nodes.shape[0], nodes.shape[1], -1)).reshape(head[m].shape)
    return head


def _propagating(tab, w, g, a, s):
    """Propagating mode: ``b_0`` (nc, n_w, P+2), ``1/R_0'`` and ``beta`` (incident forcing) for
    m = 0 and 1, each (nc, n_w)."""
    counts = tab.opts["n_edge"]
    h, k0, c0 = tab.depth, tab.k0, tab.c0
    sc = s[:, None]
    d = h - sc
    xs, xh = k0 * sc, k0 * h
    tanh_h = np.tanh(xh)
    sh_s = np.exp(xs - xh) * (1.0 - np.exp(-2.0 * xs)) / (1.0 + np.exp(-2.0 * xh))
    one_minus_ch = np.expm1(-k0 * (h + sc)) * np.expm1(-k0 * d) / (1.0 + np.exp(-2.0 * xh))
    b0 = np.empty(xs.shape + (sum(counts) + 2,))
    trans = bessel_batch.cosh_transform(xs.ravel(), np.broadcast_to(xh, xs.shape).ravel(), counts)
    b0[..., :-2] = (c0 * sc)[..., None] * trans.T.reshape(b0[..., :-2].shape)
    b0[..., -2] = c0 * (tanh_h - sh_s) / k0
    b0[..., -1] = c0 * (d * sh_s / k0 - one_minus_ch / k0**2)
    xa = k0 * a[:, None]
    j0, j1, dlog = bessel_batch.outgoing_wave_functions(xa)
    inv_r0 = [a[:, None] / dl for dl in dlog]
    jm, jpm = (j0, j1), (-j1, j0 - j1 / xa)
    alpha = (1j * g / (w * c0), 2.0 * g / (w * c0))
    beta = [alpha[m] * (jm[m] - k0 * jpm[m] * inv_r0[m]) for m in (0, 1)]
    return b0, inv_r0, beta


def _heave(a, s, b0, inv_r0, beta, g_out, inner, counts):
    """m = 0 radiation and diffraction: ``int phi n_3 dS`` (nc, n_w, 2)."""
    n_p = sum(counts)
    g_in, e0 = inner
    u = b0[..., :n_p]
    m0, m2 = s[:, None] * edge.moments(counts, 0), s[:, None] ** 3 * edge.moments(counts, 2)
    rhs_h = ((m2 - (0.5 * a * a)[:, None] * m0) / (2.0 * s[:, None]))[:, None, :]
    cols = np.stack(np.broadcast_arrays(rhs_h, e0[:, None, :n_p]), axis=-1)
    y, z_u = solve_galerkin(g_out, g_in, inv_r0.real, inv_r0.imag, u, cols)
    y_h, z = y[..., 0], y[..., 1]
    y_d = -beta[..., None] * z_u
    e0p = e0[:, None, :n_p]
    ez = np.sum(e0p * z, axis=-1)
    b_h = (e0[:, None, n_p + 1] - np.sum(e0p * y_h, axis=-1)) / ez
    b_d = -np.sum(e0p * y_d, axis=-1) / ez
    coef = np.stack([y_h + b_h[..., None] * z, y_d + b_d[..., None] * z], axis=-1)
    bottom = np.einsum("cp,cwpr->cwr", g_in[:, n_p, :n_p], coef)
    bottom += e0[:, None, n_p, None] * np.stack([b_h, b_d], axis=-1)
    bottom[..., 0] += ((s * s * a * a / 2.0 - a**4 / 8.0) / (2.0 * s))[:, None]
    return -2.0 * np.pi * bottom


def _surge_pitch(a, s, b0, inv_r0, beta, g_out, inner, counts):
    """m = 1 radiation (surge, pitch) and diffraction: ``int phi n_1 dS``, ``int phi n_5 dS``,
    each (nc, n_w, 3)."""
    n_p = sum(counts)
    iw = [n_p, n_p + 1]                     # wall rows of the outer Gram
    ib, iqp = n_p, n_p + 2                  # bottom and pitch-Q rows of the inner Gram
    g_in, _ = inner
    u = b0[..., :n_p]
    m0, m2 = s[:, None] * edge.moments(counts, 0), s[:, None] ** 3 * edge.moments(counts, 2)
    ac, sc = a[:, None], s[:, None]
    pitch = (-(ac * m2 - ac**3 / 4.0 * m0) / (2.0 * sc) - g_in[:, :n_p, iqp])[:, None, :]
    cols = np.stack([-g_out[..., :n_p, iw[0]], pitch - g_out[..., :n_p, iw[1]]], axis=-1)
    y, z_u = solve_galerkin(g_out, g_in, inv_r0.real, inv_r0.imag, u, cols)
    shift = inv_r0[..., None] * b0[..., iw]                            # (nc, n_w, 2)
    coef = np.stack([y[..., 0] - shift[..., None, 0] * z_u, y[..., 1] - shift[..., None, 1] * z_u,
                     -beta[..., None] * z_u], axis=-1)                 # (nc, n_w, P, 3)
    rows = g_out[..., iw, :] + inv_r0[..., None, None] * b0[..., iw, None] * b0[..., None, :]
    forcing = np.stack([rows[..., iw[0]], rows[..., iw[1]], b0[..., iw] * beta[..., None]], axis=-1)
    wall = rows[..., :n_p] @ coef + forcing                            # (nc, n_w, 2, 3)
    bottom = np.einsum("cp,cwpr->cwr", g_in[:, ib, :n_p], coef)
    bottom[..., 1] -= g_in[:, None, ib, iqp]
    bottom[..., 1] += (-(s * s * a**4 / 4.0 - a**6 / 24.0) / (2.0 * s))[:, None]
    n1 = np.pi * a[:, None, None] * wall[..., 0, :]
    n5 = np.pi * a[:, None, None] * wall[..., 1, :] + np.pi * bottom
    return n1, n5


def _coefficients(w, rho, n1, n3, n5):
    """A, B (nc, n_w, 6, 6) and X (nc, n_w, 6) from the integrals ``int phi n_i dS``
    (module docstring: ``A - i B / w = -rho int phi_j n_i dS``, ``X = i w rho int phi n dS``;
    sway and roll from surge and pitch by the 90 degree turn about z)."""
    radiation = np.zeros(n1.shape[:2] + (6, 6), complex)
    radiation[..., 2, 2] = n3[..., 0]
    radiation[..., 0, 0], radiation[..., 0, 4] = n1[..., 0], n1[..., 1]
    radiation[..., 4, 0], radiation[..., 4, 4] = n5[..., 0], n5[..., 1]
    radiation[..., 1, 1], radiation[..., 3, 3] = radiation[..., 0, 0], radiation[..., 4, 4]
    radiation[..., 1, 3], radiation[..., 3, 1] = -radiation[..., 0, 4], -radiation[..., 4, 0]
    impedance = -rho * radiation
    force = np.zeros(n1.shape[:2] + (6,), complex)
    force[..., 0], force[..., 2], force[..., 4] = n1[..., 2], n3[..., 1], n5[..., 2]
    return impedance.real, -w[:, None, None] * impedance.imag, 1j * w[:, None] * rho * force


def _solve_chunk(tab, w, g, rho, a, s):
    """A, B, X of the hulls (radius ``a``, gap ``s``) of one chunk at the depth of ``tab``."""
    counts = tab.opts["n_edge"]
    outer = _outer_grams(tab, a, s)
    inner = inner_grams(tab, a, s)
    b0, inv_r0, beta = _propagating(tab, w, g, a, s)
    n3 = _heave(a, s, b0, inv_r0[0], beta[0], outer[0], inner[0], counts)
    n1, n5 = _surge_pitch(a, s, b0, inv_r0[1], beta[1], outer[1], inner[1], counts)
    return _coefficients(w, rho, n1, n3, n5)


def solve_batch(radius, draft, depth, omega, *, rho, g, n_modes=None, n_edge=N_EDGE,
                n_series=N_SERIES, n_tail_nodes=N_TAIL_NODES, chunk_points=CHUNK_POINTS):
    """Added mass, radiation damping and exciting force of many truncated vertical cylinders.

    Parameters
    ----------
    radius, draft, depth : array_like, broadcast to shape (n,)
        ``a``, ``d``, ``h`` [m] of every hull, ``0 < d < h`` (not checked here: see
        :func:`.hull.check_hull`).
    omega : ndarray, shape (n_w,)
        positive wave frequencies [rad/s], common to all hulls.
    rho, g : float
        water density [kg/m^3], gravity [m/s^2].
    n_modes, n_edge, n_series, n_tail_nodes
        truncation options (:func:`.series.series_options`).
    chunk_points : int
        about how many (hull, mode, frequency) points are processed at once (work arrays
        ~100 bytes a point; at least one hull per chunk).

    Returns
    -------
    A : ndarray (n, n_w, 6, 6)
        added mass about (0, 0, 0) [kg, kg m, kg m^2].
    B : ndarray (n, n_w, 6, 6)
        radiation damping [N s/m, N s, N m s].
    X : ndarray (n, n_w, 6) complex
        exciting force per unit wave amplitude [N/m, N m/m], ``Re[X e^{i w t}]``, phase of
        the crest at x = 0.
    """
    a, d, h = (np.ravel(v).astype(float) for v in np.broadcast_arrays(radius, draft, depth))
    w = np.asarray(omega, dtype=float)
    nu = w * w / g
    n, n_w = a.size, w.size
    added_mass, damping = np.empty((n, n_w, 6, 6)), np.empty((n, n_w, 6, 6))
    force = np.empty((n, n_w, 6), complex)
    for h_value in np.unique(h):
        hulls = np.flatnonzero(h == h_value)
        opts = series_options(nu.max(), float(h_value), n_modes=n_modes, n_edge=n_edge,
                              n_series=n_series, n_tail_nodes=n_tail_nodes)
        tab = cached_depth_tables(nu.tobytes(), float(h_value), tuple(sorted(opts.items())))
        step = max(1, int(chunk_points) // (sum(sec.k.size for sec in tab.sections)
                                             + opts["n_series"]))
        logger.debug("depth %g m: %d hulls in chunks of %d, options %s", h_value, hulls.size,
                     step, opts)
        for start in range(0, hulls.size, step):
            sel = hulls[start:start + step]
            s = float(h_value) - d[sel]
            added_mass[sel], damping[sel], force[sel] = _solve_chunk(tab, w, g, rho, a[sel], s)
    return added_mass, damping, force
