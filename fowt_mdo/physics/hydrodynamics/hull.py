"""What a hull and a frequency grid must be for the hydrodynamic backends.

A leaf of :mod:`fowt_mdo.physics.hydrodynamics`: the package interface and the BEM backend
both check their input here. The upper ends of the model's range (water depth, hull
radius) are those of :data:`fowt_mdo.physics.criteria.RANGE_LIMITS`, with the same words.
"""

from __future__ import annotations

import numpy as np

from fowt_mdo.physics.criteria import range_error


def check_hull(*, radius, draft, depth, omega) -> np.ndarray:
    """Validate a hull [m] and a frequency grid [rad/s]; return omega as a 1-D float array.

    Raises
    ------
    ValueError
        naming the offending argument: non-scalar, non-finite or non-positive radius, draft
        or depth; depth or radius beyond the model's range; draft >= depth; omega empty,
        not 1-D, non-finite or <= 0.
    """
    for name, value in (("radius", radius), ("draft", draft), ("depth", depth)):
        v = np.asarray(value, dtype=float)
        if v.ndim != 0:
            raise ValueError(f"{name} must be a scalar, got shape {v.shape}")
        if not np.isfinite(v):
            raise ValueError(f"{name} must be finite, got {value}")
        if v <= 0.0:
            raise ValueError(f"{name} must be positive, got {value}")
    for name, key, value in (("depth", "water_depth", depth), ("radius", "radius", radius)):
        beyond = range_error(key, value)
        if beyond:
            raise ValueError(f"{name} {beyond}")
    if float(draft) >= float(depth):
        raise ValueError(f"draft {float(draft):g} m must be less than depth {float(depth):g} m")
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.ndim != 1 or w.size == 0:
        raise ValueError("omega must be a non-empty 1-D array of frequencies")
    if not np.all(np.isfinite(w)):
        raise ValueError("omega must be finite (NaN or infinity found)")
    if np.any(w <= 0.0):
        raise ValueError(f"omega must be positive, got min {w.min():g} rad/s")
    return w
