"""Free-surface elevation on the upwave wall of a truncated vertical cylinder.

What and why
------------
The slamming constraint needs the free surface relative to the hull at the upwave wall
(``r = a``, ``theta = pi``, i.e. ``x = -a``, ``z = 0``). The incident wave alone misses the
waves the hull scatters and radiates, which near the wall are of the same size (the
diffracted total reaches ~2 in short waves: a standing wave on a wall).
:func:`wall_elevation` returns, per unit incident amplitude, the total (incident plus
scattered) elevation ``eta_wave`` there and, per unit displacement of each rigid-body
mode, the radiated elevation ``eta_rad``; the relative free surface is then
``xi3 + a xi5 - (eta_wave + sum_j eta_rad_j xi_j)``.

Formulation (conventions of :mod:`.analytic_batch`: z up, ``u = z + h``, ``Re[. e^{i w t}]``,
incident crest at x = 0, so the incident wave alone gives ``exp(+i k a)`` at ``x = -a``)
--------------------------------------------------------------------------------
Matched eigenfunctions with the edge Galerkin of :mod:`.analytic_batch` (Garrett 1971,
Yeung 1981, Mavrakos 1988; Porter & Evans 1995 for the edge basis), for every azimuthal
order ``m``: the incident wave ``phi_I = (i g / w) Z_0(u)/c_0 sum_m eps_m (-i)^m J_m(k r)
cos(m theta)`` is expanded in ``cos(m theta)``; for each ``m`` the radial velocity on the
gap ``r = a, u < s`` is ``v = sum_p a_p q_p(u)`` (six edge-singular Gegenbauer functions,
(5, 1) of the two families of :mod:`.edge`; (8, 2) in the test oracle
``tests/oracles/wall_single_hull.py``), the outer
potential ``sum_n A_n R_n(r) Z_n(u)`` (``R_0 = H_m^(2)``,
``R_n = K_m``), the inner one ``sum_l B_l I_m(lam_l r) Y_l(u)`` (plus the bottom
particular solutions of heave and pitch), and continuity of the potential tested with
every ``q_p`` gives ``[sum_n V_p V_q / R_n' - sum_l W_p W_q / rho_l'] a = rhs``. The
potential on the waterline is then

    psi_m(a, h) = C_m c_0 D_m + c_0 (V_0 . a) / R_0' + sum_n Z_n(h) (V_n . a) / R_n',
    D_m = -2 i / (pi k a H_m^(2)'(k a)),   C_m = (i g / w) eps_m (-i)^m / c_0,

whose first term alone (no gap, ``d -> h``) is MacCamy & Fuchs's exact bottom-mounted
cylinder; ``eta = -(i w / g) sum_m (-1)^m psi_m``. Radiation: m = 0 (heave) and m = 1
(surge with wall velocity 1, pitch about +y with wall velocity z and bottom velocity -x),
``eta_j = (w^2 / g) psi_j cos(m pi)`` per unit displacement (velocity ``i w xi``); sway,
roll and yaw vanish at ``theta = pi``.

Truncation and convergence
--------------------------
- Azimuthal orders: up to the first ``m > k a`` whose MacCamy-Fuchs term
  ``2 |2 / (pi k a H_m'(k a))|`` is below :data:`M_TOL` (the terms fall like
  ``(e k a / 2 m)^m`` beyond ``k a``); ~``k a + 8`` orders.
- Outer series: ``n_modes`` (100) evanescent modes in the waterline sum, the first
  ``n_gram`` (80) of them in the Gram sums, closed by the Kummer-type remainder of
  :mod:`.series` (entries ~ ``n^-beta``); the waterline sum ``sum_n Z_n(h) (V_n . a) / R_n'``
  converges only like ``N^(-5/3)`` (the ``(s - u)^(-1/3)`` edge velocity projects on ``Z_n``
  like ``n^(-2/3)``, oscillating as ``cos(n pi d / h)``, i.e. hardly at all for shallow
  drafts): its tail is the oscillatory Kummer remainder of :mod:`.wall_tail` (a fit of
  ``n^-beta cos/sin(n pi d / h)`` over the last :data:`TAIL_WINDOW` modes, summed to
  infinity), which converges where the former raised-cosine taper over 200 modes erred by
  up to 7e-3 (``TAIL_WINDOW = 0`` restores the taper; results_wall.md).
  The waterline ``r = a, z = 0`` is a regular point of the analytic solution (only the
  keel corner ``r = a, z = -d`` is singular), so the truncated sums converge there.
- Inner series: ``n_inner`` modes plus the remainder (frequency independent).
- Orders ``m >= 2`` above ``k d =`` :data:`KD_DEEP` are MacCamy-Fuchs's (the gap changes
  them by ~``exp(-2 k d)``; 1e-4 measured).
- Frequencies: every grid frequency by default; optionally nodes, from which each
  order's gap factor ``psi_m / psi_m^MF`` (1 for a bottom-mounted cylinder) and the
  radiated elevations are interpolated locally (4-point Lagrange) and the MacCamy-Fuchs
  terms evaluated exactly at every frequency (:func:`.wall_orders.assemble`): the
  creeping-wave ripples of ``|eta|`` (large deep hulls, 0.6-1 rad/s) are in the exact part.
  ``n_nodes`` equally spaced nodes: 27 of 80 err by 1e-2 of the incident amplitude, 3 % of
  the radiated (results_wall.md). ``n_nodes="band"`` (:func:`band_nodes`, what the model
  uses): 29 nodes on 0.05-4 rad/s, spaced 0.075 rad/s on 0.25-1.75 rad/s, where the gap
  factors of the lower orders turn fastest with ``k d`` and ``k a``, and 0.25-0.5 rad/s
  above, where the orders ``m >= 2`` are MacCamy-Fuchs's or nearly (``exp(-2 k d)``) and
  the rest is smooth: against every frequency solved (150 random hulls, 200 and 60 m)
  ``eta_wave`` within 9e-4 of the incident amplitude below 1.75 rad/s and 6e-3 above, the
  radiated elevations within 4e-3 / 6e-3 of each mode's maximum; the RMS relative free
  surface of 600 random designs at Hs 6 and 10 m within 5.4e-4 (median 3e-5).
- Measured against the reference (3000 modes): ``eta_wave`` within 3.5e-3 of the incident
  amplitude, the radiated elevations within ~1 % up to 2 rad/s (2.5 % pitch of a 4 m, 3 m
  draft hull in 200 m) and 3 % at 3-4 rad/s (results_wall.md).

References
----------
R. C. MacCamy and R. A. Fuchs, "Wave forces on piles: a diffraction theory", US Army
Beach Erosion Board TM 69 (1954). C. J. R. Garrett, J. Fluid Mech. 46 (1971) 129-139.
R. W. Yeung, Applied Ocean Research 3 (1981) 119-133. S. A. Mavrakos, Ocean Engineering
15 (1988) 213-229. R. Porter and D. V. Evans, J. Fluid Mech. 294 (1995) 155-180.
D. E. Amos, Math. Comp. 28 (1974) 239-251 (bounds of ``I_{m+1}/I_m``).
"""

from __future__ import annotations

import logging
from functools import lru_cache

import numpy as np
from scipy import special

from fowt_mdo.constants import RHO_WATER, G
from fowt_mdo.physics.hydrodynamics import (
    bessel_batch,
    edge,
    eigen,
    series,
    wall_kernels,
    wall_orders,
    wall_tail,
)
from fowt_mdo.physics.waves import dispersion_root

logger = logging.getLogger(__name__)

COUNTS = (5, 1)
N_MODES = 100
#: outer modes of the Gram sums (the rest only enter the waterline sum), see outer_solve
N_GRAM = 80
N_INNER = 200
TAPER = 0.5
#: frequencies solved before interpolation: None solves every frequency of the grid (the
#: default; 27 equally spaced nodes of 0.05-4 rad/s err by up to 1e-2 of the incident
#: amplitude and 3 % of the radiated elevations, benchmarks/results_wall.md); "band" the
#: nodes of :func:`band_nodes`
N_NODES = None
#: the spacing of :func:`band_nodes` [rad/s]: (upper end of a band, spacing in it)
BAND_SPACING = ((0.25, 0.1), (1.75, 0.075), (2.5, 0.25), (np.inf, 0.5))
M_TOL = 1e-6
CHUNK = 64
#: above this k d the orders m >= 2 are taken as the bottom-mounted cylinder's (MacCamy-Fuchs):
#: the gap under the hull changes them by ~exp(-2 k d)
KD_DEEP = 5.0
#: modes of the window of the oscillatory remainder of the waterline sum (0: the taper)
TAIL_WINDOW = 40


@lru_cache(maxsize=4)
def _constants(counts, n_modes, n_inner, taper, n_gram):
    """Hull-independent arrays of the kernels (cached)."""
    lam, _, pref = edge._family_constants(counts)
    first, ratios, _, _ = edge._series_coefficients(counts)
    hank = np.ones((len(edge.FAMILIES), 2, 10))
    for f, lf in enumerate(edge.FAMILIES):
        for j in range(2):
            mu2 = 4.0 * (lf + j) ** 2
            for k in range(1, 10):
                hank[f, j, k] = hank[f, j, k - 1] * (mu2 - (2 * k - 1) ** 2) / k
    decay = series.edge_decay(counts)
    beta = decay[:, None] + decay[None, :] + 1.0
    x = np.arange(1, n_modes + 1) / n_modes
    edge_x = 1.0 - taper
    window = np.where(x <= edge_x, 1.0, np.cos(0.5 * np.pi * (x - edge_x) / max(taper, 1e-12)) ** 2)
    return dict(
        counts_tuple=counts, n_gram=n_gram, lams=np.array(edge.FAMILIES),
        counts=np.array(counts, dtype=np.int64), first=first,
        ratios=np.ascontiguousarray(ratios), pref=pref, hank=hank, decay=decay,
        zeta_out=special.zeta(beta, n_gram + 1.0), zeta_in=special.zeta(beta, float(n_inner)),
        taper=window, table=edge.inner_table(n_inner, counts),
        m0=edge.moments(counts, 0), m2=edge.moments(counts, 2))


def _taper(cst, draft, depth):
    """Per-hull factors of the waterline-sum terms (nh, n_modes): the raised-cosine taper
    of :func:`_constants` (``TAIL_WINDOW = 0``) or the oscillatory remainder of
    :mod:`.wall_tail` over the last ``TAIL_WINDOW`` modes."""
    n_modes = cst["taper"].size
    if TAIL_WINDOW <= 0:
        return np.ascontiguousarray(np.broadcast_to(cst["taper"], (draft.size, n_modes)))
    return wall_tail.tail_factors(draft, depth, n_modes, min(TAIL_WINDOW, n_modes // 2))


def _hankel_orders(x, m_hi):
    """``H_m^(2)(x)`` and ``H_m^(2)'(x)``, m = 0..m_hi, by upward recurrence: (..., m_hi+1)."""
    h = np.empty(x.shape + (m_hi + 2,), complex)
    h[..., 0] = special.j0(x) - 1j * special.y0(x)
    h[..., 1] = special.j1(x) - 1j * special.y1(x)
    with np.errstate(over="ignore", invalid="ignore"):
        for m in range(1, m_hi + 1):
            h[..., m + 1] = 2.0 * m / x * h[..., m] - h[..., m - 1]
        m = np.arange(m_hi + 1)
        hp = np.empty(x.shape + (m_hi + 1,), complex)
        hp[..., 0] = -h[..., 1]
        hp[..., 1:] = h[..., :m_hi] - m[1:] / x[..., None] * h[..., 1:m_hi + 1]
    return h[..., :m_hi + 1], hp


def _orders(ka, m_hi=None):
    """Compiled :func:`_hankel_orders` and :func:`azimuthal_count` (the same recurrence):
    ``H_m^(2)``, ``H_m^(2)'`` (..., m_hi+1) (zero beyond an overflow) and the order count."""
    ka = np.ascontiguousarray(np.atleast_2d(ka), float)
    if m_hi is None:
        m_hi = int(np.max(ka + 12.0 * np.cbrt(ka) + 30.0))
    hm = np.empty(ka.shape + (m_hi + 1,), complex)
    hp = np.empty_like(hm)
    top = np.empty(ka.shape, np.int64)
    wall_orders.hankel_orders(ka, special.j0(ka) - 1j * special.y0(ka),
                               special.j1(ka) - 1j * special.y1(ka), M_TOL, hm, hp, top)
    return hm, hp, top


def azimuthal_count(ka, tol=M_TOL):
    """Highest order kept at each ``k a`` (see the module docstring), at least 1."""
    ka = np.asarray(ka, float)
    m_hi = int(np.max(ka + 12.0 * np.cbrt(ka) + 30.0))
    _, hp = _hankel_orders(ka, m_hi)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        term = 4.0 / (np.pi * ka[..., None] * np.abs(hp))
    m = np.arange(m_hi + 1)
    done = (np.nan_to_num(term, nan=0.0) < tol) & (m > ka[..., None])
    return np.maximum(np.argmax(done, axis=-1), 1)


def _depth_data(nu, h, n_modes):
    k0 = dispersion_root(nu, h)
    kn = eigen.evanescent_wavenumbers(nu, h, n_modes)
    cn = 1.0 / np.sqrt(0.5 * h + np.sin(2.0 * kn * h) / (4.0 * kn))
    tanh_h = np.tanh(k0 * h)
    sech_h = 2.0 * np.exp(-k0 * h) / (1.0 + np.exp(-2.0 * k0 * h))
    c0 = 1.0 / np.sqrt(0.5 * h * sech_h**2 + tanh_h / (2.0 * k0))
    return k0, c0, kn, cn, np.cos(kn * h), np.sin(kn * h)


def _solve_chunk(a, s, h, w, g, dep, cst, n_inner, ka_top):
    """Gap factors ``psi_m / psi_m^MF`` (nh, nc, M+1) (1 for the orders taken as
    MacCamy-Fuchs's) and radiated waterline potentials ``rad`` (nh, nc, 3) of the hulls of one
    chunk at the nodes ``w``, see :func:`.wall_kernels.outer_solve`; orders up to the count
    of ``ka_top`` (the highest ``k a`` at which the node is used by the interpolation)."""
    k0, c0, kn, cn, cos_h, sin_h = dep
    nh, nc = a.size, w.size
    ka = a[:, None] * k0[None, :]
    m_top = _orders(ka_top)[2]
    m_hi = int(m_top.max())
    m_solve = np.where(k0[None, :] * (h - s)[:, None] > KD_DEEP, 1, m_top).astype(np.int64)
    hm, hp, _ = _orders(ka, m_hi)
    m = np.arange(m_hi + 1)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        w0 = hm / (k0[None, :, None] * hp)
        cm = (1j * g / w)[None, :, None] * np.where(m == 0, 1.0, 2.0) * (-1j) ** m / c0[None, :, None]
        inc = cm * (-2j / (np.pi * ka[..., None] * hp))
    w0, inc = np.nan_to_num(w0), np.nan_to_num(inc)
    xs, xh = k0[None, :] * s[:, None], np.broadcast_to(k0 * h, (nh, nc))
    v0 = bessel_batch.cosh_transform(xs.ravel(), xh.ravel(), cst["counts_tuple"]).T.reshape(nh, nc, -1)
    v0 = v0 * (s[:, None] * c0[None, :])[..., None]
    sh_s = np.exp(xs - xh) * (1.0 - np.exp(-2.0 * xs)) / (1.0 + np.exp(-2.0 * xh))
    ch_s = np.exp(xs - xh) * (1.0 + np.exp(-2.0 * xs)) / (1.0 + np.exp(-2.0 * xh))
    d = (h - s)[:, None]
    f0 = c0[None, :, None] * np.stack([(np.tanh(xh) - sh_s) / k0,
                                       d * sh_s / k0 - (1.0 - ch_s) / k0**2], axis=-1)
    k1k0 = bessel_batch.k1_over_k0(a[:, None, None] * kn[None])
    m_hull = m_solve.max(axis=1)
    g_in = np.empty((nh, int(m_hull.max()) + 1, v0.shape[-1], v0.shape[-1]))
    pitch = np.empty((nh, v0.shape[-1]))
    w_start = 3 * n_inner // 4
    wall_kernels.inner_grams(a, s, m_hull, cst["table"], cst["decay"], cst["zeta_in"], w_start,
                             g_in, pitch)
    terms = np.zeros((nh, nc, m_hi + 1), complex)
    rad = np.empty((nh, nc, 3), complex)
    wall_kernels.outer_solve(
        a, s, float(h), kn, cn, cos_h, sin_h, _taper(cst, h - s, h), k1k0, m_solve,
        np.ascontiguousarray(v0), np.ascontiguousarray(f0), w0, inc, c0, g_in,
        cst["table"][0].copy(), pitch, cst["m0"], cst["m2"], cst["decay"], cst["zeta_out"],
        3 * cst["n_gram"] // 4, cst["n_gram"], cst["lams"], cst["counts"], cst["first"],
        cst["ratios"], cst["pref"], cst["hank"], terms, rad)
    mf = inc * c0[None, :, None]
    solved = (m[None, None, :] <= m_solve[..., None]) & (mf != 0.0)
    ratio = np.ones_like(terms)
    ratio[solved] = terms[solved] / mf[solved]
    return ratio, rad


def local_weights(x, nodes):
    """4-point Lagrange weights (n_x, 4) and first node indices (n_x,): each ``x`` from the
    two nodes either side of it (clipped at the ends); local, so a ripple between two nodes
    does not spread over the band as global (Chebyshev) interpolation does."""
    nodes = np.asarray(nodes, float)
    nc = nodes.size
    if nc < 4:
        raise ValueError("local interpolation needs at least 4 nodes")
    idx = np.clip(np.searchsorted(nodes, x, side="right") - 2, 0, nc - 4)
    pts = nodes[idx[:, None] + np.arange(4)]
    wt = np.ones((x.size, 4))
    for c in range(4):
        for e in range(4):
            if e != c:
                wt[:, c] *= (x - pts[:, e]) / (pts[:, c] - pts[:, e])
    return wt, idx.astype(np.int64)


def band_nodes(lo, hi):
    """Nodes on ``[lo, hi]`` with the spacing of :data:`BAND_SPACING` (fine where the gap
    factors turn, module docstring): each band ``[start, end]`` within ``[lo, hi]`` split
    into the fewest equal steps no longer than its spacing; ``lo`` and ``hi`` included."""
    edges = [lo] + [e for e, _ in BAND_SPACING if lo < e < hi] + [hi]
    spacing = [next(sp for e, sp in BAND_SPACING if x < e) for x in edges[:-1]]
    parts = [np.linspace(a, b, int(np.ceil((b - a) / sp - 1e-9)) + 1)[:-1]
             for a, b, sp in zip(edges[:-1], edges[1:], spacing)]
    return np.append(np.concatenate(parts), hi)


def interpolation_nodes(omega, n_nodes=N_NODES):
    """The frequencies solved: ``omega`` itself if ``n_nodes`` is None or the grid has no
    more points than the nodes would; else ``n_nodes`` equally spaced points on
    ``[omega.min(), omega.max()]``, or with ``n_nodes="band"`` :func:`band_nodes` there."""
    w = np.asarray(omega, float)
    if n_nodes is None:
        return w
    if isinstance(n_nodes, str):
        if n_nodes != "band":
            raise ValueError(f"n_nodes must be None, an integer or 'band', got {n_nodes!r}")
        nodes = band_nodes(float(w.min()), float(w.max()))
    else:
        nodes = np.linspace(w.min(), w.max(), int(n_nodes))
    return w if w.size <= max(nodes.size, 4) else nodes


def wall_elevation(radius, draft, depth, omega, *, rho=RHO_WATER, g=G, n_modes=N_MODES,
                   n_inner=N_INNER, taper=TAPER, n_nodes=N_NODES, chunk=CHUNK, n_gram=N_GRAM):
    """Total and radiated free-surface elevation at the upwave wall ``x = -a``, ``z = 0``.

    Parameters
    ----------
    radius, draft, depth : array_like, broadcast to (n,)
        ``a``, ``d``, ``h`` [m], ``0 < d < h`` (not checked: see :func:`.hull.check_hull`).
    omega : ndarray (n_w,)
        positive wave frequencies [rad/s], common to all hulls.
    rho, g : float
        water density (unused: elevations are kinematic) and gravity.
    n_modes, n_inner, taper, n_nodes, chunk, n_gram
        truncation (module docstring), frequency nodes (None: every frequency; an integer:
        that many equally spaced; "band": :func:`band_nodes`), hulls per compiled call,
        outer modes of the Gram sums.

    Returns
    -------
    eta_wave : (n, n_w) complex
        incident plus scattered elevation per unit incident amplitude, ``Re[. e^{i w t}]``,
        phase of the incident crest at x = 0 (incident alone: ``exp(i k a)``).
    eta_rad : (n, n_w, 6) complex
        radiated elevation per unit displacement [m/m, m/rad] of surge, sway, heave, roll,
        pitch (about +y through the waterplane centre), yaw; sway, roll, yaw are zero.
    """
    del rho
    a, d, h = (np.ravel(v).astype(float) for v in np.broadcast_arrays(radius, draft, depth))
    w = np.asarray(omega, float)
    nodes = interpolation_nodes(w, n_nodes)
    direct = nodes is w
    if direct:            # every frequency solved: one-hot weights on three padding nodes
        wt, idx = np.zeros((w.size, 4)), np.arange(w.size, dtype=np.int64)
        wt[:, 0] = 1.0
        top = np.arange(w.size)
    else:
        wt, idx = local_weights(w, nodes)
        top = np.minimum(np.arange(nodes.size) + 2, nodes.size - 1)
    cst = _constants(COUNTS, int(n_modes), int(n_inner), float(taper), min(int(n_gram), int(n_modes)))
    nu = nodes**2 / g
    eta_wave = np.empty((a.size, w.size), complex)
    rad = np.empty((a.size, nodes.size, 3), complex)
    for h_value in np.unique(h):
        hulls = np.flatnonzero(h == h_value)
        dep = _depth_data(nu, float(h_value), int(n_modes))
        k = dispersion_root(w**2 / g, float(h_value))
        for start in range(0, hulls.size, chunk):
            sel = hulls[start:start + chunk]
            ka_nodes = a[sel, None] * dep[0][None, :]
            ratio, rad[sel] = _solve_chunk(a[sel], h_value - d[sel], float(h_value), nodes, g,
                                           dep, cst, int(n_inner), ka_nodes[:, top])
            if direct:
                ratio = np.concatenate([ratio, np.ones((ratio.shape[0], 3, ratio.shape[2]))], axis=1)
            ka = a[sel, None] * k[None, :]
            h0 = special.j0(ka) - 1j * special.y0(ka)
            h1 = special.j1(ka) - 1j * special.y1(ka)
            out = np.empty(ka.shape, complex)
            wall_orders.assemble(ka, h0, h1, idx, wt, np.ascontiguousarray(ratio), M_TOL, out)
            eta_wave[sel] = out
    rad *= (nu[:, None] * np.array([1.0, -1.0, -1.0]))[None]       # heave, surge, pitch
    if not direct:
        full = np.zeros((a.size, w.size, 3), complex)
        for c in range(4):
            full += wt[None, :, c, None] * rad[:, idx + c]
        rad = full
    eta_rad = np.zeros((a.size, w.size, 6), complex)
    eta_rad[..., 2], eta_rad[..., 0], eta_rad[..., 4] = rad[..., 0], rad[..., 1], rad[..., 2]
    return eta_wave, eta_rad
