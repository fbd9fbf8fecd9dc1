"""Single-hull reference of the wall elevation (``fowt_mdo.physics.hydrodynamics.wall``).

The formulation of the product's ``wall`` module (see there) in plain numpy and scipy,
solved hull by hull, frequency by frequency, with scipy's Bessel functions, many modes
and no frequency interpolation: the oracle of the fast batched version and the analytic
side of the Capytaine comparison, which needs the elevation just off the wall
(``r > a``; the waterline is singular for panels), where the outer radial functions
``H_m^(2)(k_0 r)/H_m^(2)(k_0 a)`` and ``K_m(k_n r)/K_m(k_n a)`` enter. About 0.1 s per
hull and frequency with the defaults.
"""

from __future__ import annotations

import numpy as np
from scipy import special

from fowt_mdo.constants import G
from fowt_mdo.physics.hydrodynamics import bessel_batch, edge, eigen
from fowt_mdo.physics.waves import dispersion_root

#: edge basis functions (the solver's default, :data:`.series.N_EDGE`)
COUNTS = (8, 2)


def azimuthal_orders(ka, tol=1e-7):
    """Highest azimuthal order ``M`` kept at ``k_0 a = ka``: the first ``m > ka`` whose
    MacCamy-Fuchs term ``2 |2 / (pi ka H_m^(2)'(ka))|`` is below ``tol`` (beyond ``ka`` the
    terms fall faster than geometrically, like ``(e ka / 2m)^m``)."""
    m = np.arange(0, int(ka + 12.0 * np.cbrt(ka) + 30.0))
    term = 4.0 / (np.pi * ka * np.abs(special.h2vp(m, ka)))
    small = (term < tol) & (m > ka)
    return int(m[np.argmax(small)]) if small.any() else int(m[-1])


def _log_derivative(kind, m, x):
    """``x F_m'(x)/F_m(x)`` for ``F = K`` or ``I`` from the exponentially scaled functions."""
    if kind == "k":
        return m - x * special.kve(m + 1, x) / special.kve(m, x)
    return m + x * special.ive(m + 1, x) / special.ive(m, x)


def _vertical(k0, kn, a, s, h, n_inner):
    """Projections of one depth, gap and frequency: the edge basis on the outer modes
    ``V`` (N+1, P), the side-wall integrals ``F`` (N+1, 2) of ``Z_n`` and ``(z Z_n)``, the
    surface values ``Z_n(h)`` (N+1,) and the inner projections ``W`` (L, P)."""
    d = h - s
    c0 = 1.0 / np.sqrt(0.5 * h / np.cosh(k0 * h) ** 2 + np.tanh(k0 * h) / (2.0 * k0))
    cn = 1.0 / np.sqrt(0.5 * h + np.sin(2.0 * kn * h) / (4.0 * kn))
    v0 = s * c0 * bessel_batch.cosh_transform(np.array([k0 * s]), np.array([k0 * h]), COUNTS)[:, 0]
    vn = s * cn[:, None] * edge.cosine_transform(kn * s, COUNTS)
    sh_s = (np.exp(k0 * (s - h)) - np.exp(-k0 * (s + h))) / (1.0 + np.exp(-2.0 * k0 * h))
    ch_s = (np.exp(k0 * (s - h)) + np.exp(-k0 * (s + h))) / (1.0 + np.exp(-2.0 * k0 * h))
    f0 = c0 * np.array([(np.tanh(k0 * h) - sh_s) / k0, d * sh_s / k0 - (1.0 - ch_s) / k0**2])
    fn = cn[:, None] * np.stack([(np.sin(kn * h) - np.sin(kn * s)) / kn,
                                 d * np.sin(kn * s) / kn + (np.cos(kn * h) - np.cos(kn * s)) / kn**2],
                                axis=1)
    norm = np.sqrt(np.where(np.arange(n_inner) == 0, s, 0.5 * s))
    w = s * edge.inner_table(n_inner, COUNTS) / norm[:, None]
    return (np.vstack([v0, vn]), np.vstack([f0, fn]),
            np.concatenate([[c0], cn * np.cos(kn * h)]), w, norm)


def _order(m, k0, kn, a, s, r, n_inner):
    """Radial data of order ``m``: outer ``1/R_n'`` (N+1,), ``R_n(r)`` (N+1,) and inner
    ``1/rho_l'`` (L,) (0 for the constant mode of m = 0)."""
    x0 = k0 * a
    inv_r = np.empty(kn.size + 1, complex)
    inv_r[0] = special.hankel2(m, x0) / (k0 * special.h2vp(m, x0))
    inv_r[1:] = a / _log_derivative("k", m, kn * a)
    radial = np.empty(kn.size + 1, complex)
    radial[0] = special.hankel2(m, k0 * r) / special.hankel2(m, x0)
    radial[1:] = special.kve(m, kn * r) / special.kve(m, kn * a) * np.exp(-kn * (r - a))
    lam_a = np.pi * np.arange(n_inner) * a / s
    inv_rho = np.zeros(n_inner)
    inv_rho[1:] = a / _log_derivative("i", m, lam_a[1:])
    if m > 0:
        inv_rho[0] = a / m
    return inv_r, radial, inv_rho


def _solve(m, gram, w0, rhs, constraint):
    """Galerkin system of order ``m`` (m = 0: bordered by the constant inner mode)."""
    if m > 0:
        return np.linalg.solve(gram, rhs)
    n = gram.shape[0]
    big = np.zeros((n + 1, n + 1), complex)
    big[:n, :n], big[:n, n], big[n, :n] = gram, -w0, w0
    return np.linalg.solve(big, np.append(rhs, constraint))[:n]


def elevation_one(a, d, h, w, *, r_ratio=1.0, n_modes=2000, n_inner=None, m_max=None,
                  g=G, details=False, n_gram=None, taper=0.0):
    """Total elevation per unit wave amplitude and radiated elevations (surge, heave,
    pitch per unit displacement) at ``r = r_ratio a``, ``theta = pi``, ``z = 0``, one
    frequency ``w``: ``(eta_wave, eta_rad (3,))``; with ``details`` also the orders'
    contributions to ``eta_wave`` and the propagating coefficients ``A_0`` of the
    radiation problems (per unit velocity)."""
    s, r, nu = h - d, r_ratio * a, w * w / g
    n_inner = n_inner or max(200, int(n_modes * s / h))
    k0 = float(dispersion_root(np.array([nu]), h)[0])
    kn = eigen.evanescent_wavenumbers(np.array([nu]), h, n_modes)[0]
    v, f, z_top, wmat, norm = _vertical(k0, kn, a, s, h, n_inner)
    m0, m2 = s * edge.moments(COUNTS, 0), s**3 * edge.moments(COUNTS, 2)
    c0 = z_top[0]
    x = np.arange(n_modes + 1) / n_modes
    window = np.where(x <= 1 - taper, 1.0, np.cos(0.5 * np.pi * (x - 1 + taper) / max(taper, 1e-9)) ** 2)
    m_max = azimuthal_orders(k0 * a) if m_max is None else m_max
    terms = np.zeros(m_max + 1, complex)
    rad, a0 = np.zeros(3, complex), np.zeros(3, complex)
    for m in range(m_max + 1):
        inv_r, radial, inv_rho = _order(m, k0, kn, a, s, r, n_inner)
        ng = n_gram or v.shape[0]
        gram = (v[:ng].T * inv_r[:ng]) @ v[:ng] - (wmat.T * inv_rho) @ wmat
        top = radial * z_top * window
        cm = 1j * g / w * (1.0 if m == 0 else 2.0) * (-1j) ** m / c0
        dm = -2j / (np.pi * k0 * a * special.h2vp(m, k0 * a))
        coef = _solve(m, gram, wmat[0], -cm * dm * v[0], 0.0)
        amp = inv_r * (v @ coef)
        amp[0] -= inv_r[0] * cm * k0 * special.jvp(m, k0 * a)
        terms[m] = cm * special.jv(m, k0 * r) * c0 + top @ amp
        if m == 0:                              # heave: bottom particular solution
            rhs = (m2 - 0.5 * a * a * m0) / (2.0 * s)
            coef = _solve(0, gram, wmat[0], rhs, -a / (2.0 * np.sqrt(s)))
            amp = inv_r * (v @ coef)
            rad[1], a0[1] = nu * (top @ amp), amp[0]
        elif m == 1:                            # surge (wall 1), pitch (wall z, bottom -x)
            p_l = np.empty(n_inner)
            p_l[0] = -(s**3 / 3.0 - 0.75 * a * a * s) / (2.0 * s * norm[0])
            lpi = np.pi * np.arange(1, n_inner)
            p_l[1:] = -s * s * (1.0 - 2.0 * (np.arange(1, n_inner) % 2)) / (lpi**2 * norm[1:])
            rhs_p = (-(a * m2 - 0.25 * a**3 * m0) / (2.0 * s) - (wmat.T * inv_rho) @ p_l)
            for j, (col, extra) in enumerate(((0, 0.0), (1, rhs_p))):
                coef = _solve(1, gram, None, extra - (v.T * inv_r) @ f[:, col], None)
                amp = inv_r * (v @ coef + f[:, col])
                rad[2 * j], a0[2 * j] = -nu * (top @ amp), amp[0]
    eta_wave = -1j * w / g * np.sum(terms * (-1.0) ** np.arange(m_max + 1))
    if details:
        return eta_wave, rad, terms, a0
    return eta_wave, rad
