"""Platform sizing: steel shell, concrete ballast and mass properties of the cylinder.

Tracy (2007) section 2.3.1-2.3.2, with the mass matrix made consistent (the thesis's is not:
misprint 7 in ``fowt_mdo/data/README.md``):
all parts about one reference point, the centre of the waterplane, with parallel-axis terms.

- steel shell: side wall and two end caps, area ``A = 2 pi r (r + d + fb)``, times the areal
  density of the plate (15 mm at 7850 kg/m^3 = 117.75 kg/m^2 reproduces the thesis);
- displacement ``rho_w pi r^2 d``;
- concrete ballast fills the bottom so that buoyancy equals weight plus the downward mooring
  force at zero offset: ``m_c = rho_w pi r^2 d - m_steel - F3/g - m_turbine``;
- ballast height ``h_c = m_c / (rho_c pi r^2)``.

A design with ``m_c < 0`` or ``h_c > d`` cannot be built; the functions still return finite
numbers (a negative ballast mass is kept as computed) and the criteria report it.
"""

from __future__ import annotations

import numpy as np

from fowt_mdo.constants import FREEBOARD, RHO_CONCRETE, RHO_WATER, STEEL_AREAL_DENSITY, G
from fowt_mdo.physics.rigid_body import combine, diag_inertia


def displaced_volume(*, radius, draft):
    """Submerged volume ``pi r^2 d`` [m^3]."""
    return np.pi * np.asarray(radius, float) ** 2 * np.asarray(draft, float)


def steel_mass(*, radius, draft, freeboard=FREEBOARD, areal_density=STEEL_AREAL_DENSITY):
    """Shell mass ``sigma 2 pi r (r + d + fb)`` [kg] (side wall and both end caps)."""
    r = np.asarray(radius, float)
    return areal_density * 2.0 * np.pi * r * (r + np.asarray(draft, float) + freeboard)


def ballast(*, radius, draft, f3, turbine_mass, rho_water=RHO_WATER, rho_concrete=RHO_CONCRETE,
            g=G, freeboard=FREEBOARD, areal_density=STEEL_AREAL_DENSITY):
    """Concrete ballast mass [kg] and height [m] that make buoyancy equal weight plus ``f3``.

    ``f3`` is the total downward vertical mooring force at zero offset [N].
    """
    vol = displaced_volume(radius=radius, draft=draft)
    m_s = steel_mass(radius=radius, draft=draft, freeboard=freeboard, areal_density=areal_density)
    m_c = rho_water * vol - m_s - np.asarray(f3, float) / g - turbine_mass
    h_c = m_c / (rho_concrete * np.pi * np.asarray(radius, float) ** 2)
    return m_c, h_c


def _shell_parts(r, d, fb, sigma):
    """(mass, cg, inertia_cg) of side wall, bottom cap and top cap (thin plates)."""
    zero = np.zeros_like(r)
    length = d + fb
    m_side = sigma * 2.0 * np.pi * r * length
    side = (m_side, np.stack([zero, zero, (fb - d) / 2.0], -1),
            diag_inertia(m_side * (r**2 / 2 + length**2 / 12), m_side * (r**2 / 2 + length**2 / 12),
                         m_side * r**2))
    m_cap = sigma * np.pi * r**2
    cap_i = diag_inertia(m_cap * r**2 / 4, m_cap * r**2 / 4, m_cap * r**2 / 2)
    bottom = (m_cap, np.stack([zero, zero, -d], -1), cap_i)
    top = (m_cap, np.stack([zero, zero, fb + zero], -1), cap_i)
    return [side, bottom, top]


def mass_properties(*, radius, draft, concrete_mass, concrete_height, freeboard=FREEBOARD,
                    areal_density=STEEL_AREAL_DENSITY):
    """Mass, centre of gravity and 6x6 mass matrix of the platform (shell + ballast).

    About the centre of the waterplane. The ballast is a solid cylinder of radius ``r`` and
    height ``h_c`` resting on the bottom cap.

    Returns
    -------
    mass (n,) [kg], cg (n, 3) [m], mass_matrix (n, 6, 6), inertia_cg (n, 3) [kg m^2]
    (roll, pitch, yaw inertia about the platform's own centre of gravity).
    """
    r = np.atleast_1d(np.asarray(radius, float))
    d = np.atleast_1d(np.asarray(draft, float))
    m_c = np.atleast_1d(np.asarray(concrete_mass, float))
    h_c = np.atleast_1d(np.asarray(concrete_height, float))
    zero = np.zeros_like(r)
    concrete = (m_c, np.stack([zero, zero, -d + h_c / 2.0], -1),
                diag_inertia(m_c * (r**2 / 4 + h_c**2 / 12), m_c * (r**2 / 4 + h_c**2 / 12),
                             m_c * r**2 / 2))
    mass, cg, mmat = combine(_shell_parts(r, d, freeboard, areal_density) + [concrete])
    zg = cg[..., 2]
    i_cg = np.stack([mmat[..., 3, 3] - mass * zg**2, mmat[..., 4, 4] - mass * zg**2,
                     mmat[..., 5, 5]], -1)
    return mass, cg, mmat, i_cg
