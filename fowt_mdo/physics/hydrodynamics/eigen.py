"""Eigenfunctions of finite-depth water waves: the vertical modes and their dispersion roots.

The vertical coordinate is the height above the seabed, ``u = z + h`` (``0 <= u <= h``).
Outer region (full depth ``h``), normalised so that ``int_0^h Z_n^2 du = 1``:

- ``Z_0(u) = c_0 cosh(k_0 u) / cosh(k_0 h)`` with ``k_0 tanh(k_0 h) = nu = omega^2 / g``
  (:func:`fowt_mdo.physics.waves.dispersion_root`),
  ``c_0^-2 = h sech^2(k_0 h)/2 + tanh(k_0 h)/(2 k_0)``;
- ``Z_n(u) = c_n cos(k_n u)`` with ``k_n tan(k_n h) = -nu``, ``(n - 1/2) pi < k_n h < n pi``
  (:func:`evanescent_wavenumbers`), ``c_n^-2 = h/2 + sin(2 k_n h)/(4 k_n)``.

Inner region (gap ``s`` under the hull), ``Y_l(u) = cos(l pi u / s) / M_l`` with
``M_0 = sqrt(s)``, ``M_l = sqrt(s / 2)`` (:mod:`.inner_batch`). Radial functions,
normalised to 1 on ``r = a``: outgoing ``H_m^(2)(k_0 r)`` and decaying ``K_m(k_n r)``
outside, ``I_m(lam_l r)`` inside, azimuthal orders m = 0 (heave) and 1 (surge, pitch);
only their logarithmic derivatives on ``r = a`` are needed (:mod:`.bessel_batch`).

The propagating mode is written relative to ``cosh(k_0 h)`` (``sinh(k_0 u)/cosh(k_0 h)``
and so on as differences of exponentials), so nothing overflows for any ``k_0 h``.

References
----------
J. N. Newman, "Numerical solutions of the water-wave dispersion relation",
Applied Ocean Research 12 (1990) 14-18 (root brackets of the evanescent modes).
"""

from __future__ import annotations

import numpy as np

#: Newton iterations for the evanescent roots (4 reach machine precision for omega
#: 0.01..5 rad/s, h 30..300 m; checked in the tests)
_NEWTON_STEPS = 5


def evanescent_wavenumbers(nu, depth, n_modes, first=1):
    """Roots ``k_n`` [1/m], n = first..first+n_modes-1, of ``k tan(k h) = -nu``.

    With ``k_n h = n pi - delta``, ``0 < delta < pi/2`` solves
    ``G(delta) = delta - arctan(y / (n pi - delta)) = 0`` (``y = nu h``). ``G`` is
    increasing, ``1 - 1/pi <= G' <= 1``, so Newton converges from the start
    ``delta = arctan(y / (n pi))`` for every ``n`` and ``y``.

    Parameters
    ----------
    nu : array_like, shape (n_w,)
        ``omega^2 / g`` [1/m].
    depth : float
        water depth ``h`` [m].
    n_modes, first : int
        number of roots and index of the first one.

    Returns
    -------
    ndarray, shape (n_w, n_modes)
    """
    y = np.asarray(nu, dtype=float)[:, None] * depth
    npi = np.pi * np.arange(first, first + n_modes)[None, :]
    delta = np.arctan(y / npi)
    for _ in range(_NEWTON_STEPS):
        c = npi - delta
        g_val = delta - np.arctan(y / c)
        dg = 1.0 - y / (c * c + y * y)
        delta = np.clip(delta - g_val / dg, 0.0, 0.5 * np.pi)
    return (npi - delta) / depth
