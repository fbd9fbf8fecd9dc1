"""The thesis's full-factorial design grid (Tracy 2007, sections 3-7; ``fowt_mdo/data/README.md``).

Hulls: 37 radii, 4 to 22 m in 0.5 m steps, times 21 volumes evenly spaced from
``max(2000, 2 pi r^2)`` to ``min(15000, 50 pi r^2)`` m^3, draft ``V / (pi r^2)`` — 777 hulls,
drafts 2 to 50 m. Every named design of the thesis lies on this grid.

Pretension levels per hull (the thesis does not print them; ours, chosen and documented):

- ``tlp``: 7 levels, ``T0 = f (rho V - m_steel - m_turbine) g / 8`` with
  ``f = 0.1, 0.2, ..., 0.7``: a fraction of the hull's excess buoyancy carried by the eight
  tendons, so the ballast ``(1 - f)`` of it is never negative. The thesis's named TLPs sit
  at f = 0.21, 0.28 and 0.47 on this scale.
- ``taut``: 4 levels evenly spaced in 300-1400 t per line (the thesis's stated range).
- ``slack``: 1 level, 50 t per line (the thesis's slack designs have 47.6-53.6 t).

Line angles: 90 deg (TLP), 45 deg (slack and taut), as in the thesis.

For quick looks and tests the grid can be restricted: ``radii`` (a subset of the radii)
and ``n_volumes`` (fewer volumes per radius, evenly spaced over the same range; the
default 21 is the thesis's grid).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from fowt_mdo.constants import N_LINES, RHO_WATER, TONNE, VOLUME_MAX, VOLUME_MIN
from fowt_mdo.physics import platform, turbine

RADII = np.arange(4.0, 22.0 + 1e-9, 0.5)
N_VOLUMES = 21
TLP_FRACTIONS = np.round(np.arange(0.1, 0.71, 0.1), 10)
TAUT_LEVELS_T = np.linspace(300.0, 1400.0, 4)
SLACK_LEVEL_T = 50.0
LINE_ANGLE_DEG = {"tlp": 90.0, "slack": 45.0, "taut": 45.0}
LEVELS = {"tlp": len(TLP_FRACTIONS), "slack": 1, "taut": len(TAUT_LEVELS_T)}


def thesis_hulls(*, radii=None, n_volumes: int = N_VOLUMES) -> pd.DataFrame:
    """The hulls of the grid: columns ``radius_m, volume_m3, draft_m``.

    Parameters
    ----------
    radii : sequence of float, optional
        Radii [m] to use instead of :data:`RADII` (all 37 by default: 777 hulls).
    n_volumes : int
        Volumes per radius, evenly spaced from ``max(2000, 2 pi r^2)`` to
        ``min(15000, 50 pi r^2)`` m^3 (21 in the thesis).

    Returns
    -------
    pandas.DataFrame
    """
    radii = RADII if radii is None else np.asarray(radii, float).ravel()
    if radii.size == 0 or np.any(~np.isfinite(radii)) or np.any(radii <= 0):
        raise ValueError(f"radii: must be positive numbers [m], got {list(radii)}")
    if int(n_volumes) < 1:
        raise ValueError(f"n_volumes: must be at least 1, got {n_volumes}")
    rows = []
    for r in radii:
        area = np.pi * r**2
        lo, hi = max(VOLUME_MIN, 2.0 * area), min(VOLUME_MAX, 50.0 * area)
        for v in np.linspace(lo, hi, int(n_volumes)):
            rows.append((float(r), v, v / area))
    return pd.DataFrame(rows, columns=["radius_m", "volume_m3", "draft_m"])


def pretensions_t(mooring: str, hulls: pd.DataFrame) -> np.ndarray:
    """Pretension levels per line [t], shape (n_hulls, n_levels)."""
    n = len(hulls)
    if mooring == "tlp":
        r, d = hulls.radius_m.to_numpy(), hulls.draft_m.to_numpy()
        excess = (RHO_WATER * platform.displaced_volume(radius=r, draft=d)
                  - platform.steel_mass(radius=r, draft=d) - turbine.properties()["mass"])
        return excess[:, None] / N_LINES / TONNE * TLP_FRACTIONS[None, :]
    if mooring == "taut":
        return np.broadcast_to(TAUT_LEVELS_T, (n, len(TAUT_LEVELS_T))).copy()
    if mooring == "slack":
        return np.full((n, 1), SLACK_LEVEL_T)
    raise ValueError(f"mooring must be one of {tuple(LEVELS)}, got {mooring!r}")


def thesis_grid(mooring: str, *, water_depth: float, hs: float, radii=None,
                n_volumes: int = N_VOLUMES) -> pd.DataFrame:
    """Every design of one class, depth and sea state, as evaluate input rows.

    Columns: ``hull, level`` (indices) then the inputs of :mod:`fowt_mdo.study.evaluate`.
    ``radii`` and ``n_volumes`` restrict the grid (:func:`thesis_hulls`).
    """
    hulls = thesis_hulls(radii=radii, n_volumes=n_volumes)
    levels = pretensions_t(mooring, hulls)
    n_h, n_l = levels.shape
    hull_idx = np.repeat(np.arange(n_h), n_l)
    return pd.DataFrame({
        "hull": hull_idx, "level": np.tile(np.arange(n_l), n_h),
        "radius_m": hulls.radius_m.to_numpy()[hull_idx],
        "draft_m": hulls.draft_m.to_numpy()[hull_idx],
        "water_depth_m": float(water_depth), "mooring": mooring,
        "line_tension_t": levels.ravel(), "line_angle_deg": LINE_ANGLE_DEG[mooring],
        "hs_m": float(hs),
    })
