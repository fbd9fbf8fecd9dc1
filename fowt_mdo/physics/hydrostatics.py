"""Hydrostatic and gravitational restoring of the floating system.

Tracy (2007) section 2.3.3 (after Newman, *Marine Hydrodynamics*, 1977)::

    C33 = rho g pi r^2
    C44 = C55 = rho g pi r^4 / 4 + rho g V z_B - g sum(m_k z_Gk),   z_B = -d/2

The default (``convention="system"``) counts every mass that floats: platform and turbine.
The turbine's centre of gravity is some 64 m above the waterline, so its term
``-m_wt g z_wt`` (about -4.4e8 N m/rad) is as large as the operating-stability limit. The
thesis evaluated its stability constraints with the platform's own C55 and left the
turbine's weight to its turbine matrices; ``platform_c55`` gives that number so the
thesis's convention can be reproduced (see :mod:`fowt_mdo.physics.criteria`).
"""

from __future__ import annotations

import numpy as np

from fowt_mdo.constants import HEAVE, PITCH, RHO_WATER, ROLL, G

CONVENTIONS = ("system", "thesis")


def waterplane_terms(*, radius, draft, rho=RHO_WATER, g=G):
    """C33 [N/m] and the buoyancy part of C55, ``rho g (pi r^4/4 + V z_B)`` [N m/rad]."""
    r = np.asarray(radius, float)
    d = np.asarray(draft, float)
    c33 = rho * g * np.pi * r**2
    vol = np.pi * r**2 * d
    c55_b = rho * g * (np.pi * r**4 / 4.0 - vol * d / 2.0)
    return c33, c55_b


def restoring(*, radius, draft, platform_mass, platform_zg, turbine_mass, turbine_zg,
              rho=RHO_WATER, g=G):
    """Hydrostatic + gravity restoring of the whole system.

    Returns
    -------
    c (n, 6, 6) restoring matrix of the floating system [N/m, N m/rad],
    c55_system (n,), c55_platform (n,) — the latter with the platform's weight only.
    """
    c33, c55_b = waterplane_terms(radius=radius, draft=draft, rho=rho, g=g)
    c55_platform = c55_b - g * np.asarray(platform_mass, float) * np.asarray(platform_zg, float)
    c55_system = c55_platform - g * turbine_mass * turbine_zg
    c33, c55_system = np.broadcast_arrays(np.atleast_1d(c33), np.atleast_1d(c55_system))
    c = np.zeros(c33.shape + (6, 6))
    c[..., HEAVE, HEAVE] = c33
    c[..., ROLL, ROLL] = c55_system
    c[..., PITCH, PITCH] = c55_system
    return c, c55_system, np.broadcast_to(c55_platform, c33.shape)
