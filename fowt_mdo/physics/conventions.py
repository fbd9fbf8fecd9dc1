"""Named physics conventions: the thesis's model, or the best estimate, one switch.

``physics="thesis"`` is Tracy's (2007) model as this project first reproduced it (its
numbers unchanged): the rotor's 800 kN thrust with the quasi-steady damping 2T/U at
11 m/s, no viscous drag, the uniform 80-point grid, uncoupled natural frequencies, the
incident wave alone at the hull's wall, and the platform's own C55 in the stability
constraints. ``physics="best"`` (the default) is the best estimate: the NREL 5 MW rotor
from blade-element momentum (:mod:`.rotor`), Morison drag linearised with the response
(:mod:`.drag`), a grid that resolves each design's coupled resonances
(:mod:`.spectral_grid`, :mod:`.response`), coupled natural frequencies, the total wave at
the wall (incident, diffracted and radiated) and the whole system's C55. Every choice can
be overridden on its own (:func:`resolve`).
"""

from __future__ import annotations

from fowt_mdo import constants as K

PHYSICS = ("best", "thesis")

#: option -> its allowed values (None: a non-negative number)
CHOICES = {
    "rotor": ("thesis", "bem"),
    "grid": ("uniform", "resolved"),
    "natural_frequencies": ("uncoupled", "coupled"),
    "wall_wave": ("incident", "total"),
    "stability_convention": ("system", "thesis"),
    "cd_side": None,
    "cd_keel": None,
}

PRESETS = {
    "thesis": {"rotor": "thesis", "grid": "uniform", "natural_frequencies": "uncoupled",
               "wall_wave": "incident", "stability_convention": "thesis",
               "cd_side": 0.0, "cd_keel": 0.0},
    "best": {"rotor": "bem", "grid": "resolved", "natural_frequencies": "coupled",
             "wall_wave": "total", "stability_convention": "system",
             "cd_side": K.DRAG_CD_SIDE, "cd_keel": K.DRAG_CD_KEEL},
}


def resolve(physics: str = "best", **overrides) -> dict:
    """Every physics option: the preset ``physics`` with ``overrides`` (None ignored).

    Raises ValueError (one line naming the option) for an unknown preset, option or value.
    """
    if physics not in PRESETS:
        raise ValueError(f"physics: must be one of {', '.join(PHYSICS)}, got {physics!r}")
    out = dict(PRESETS[physics])
    for key, value in overrides.items():
        if value is None:
            continue
        if key not in CHOICES:
            raise ValueError(f"physics option {key!r} unknown (known: {', '.join(CHOICES)})")
        allowed = CHOICES[key]
        if allowed is None:
            ok = (isinstance(value, (int, float)) and not isinstance(value, bool)
                  and value == value and 0.0 <= value < float("inf"))
            if not ok:
                raise ValueError(f"{key}: must be a non-negative number, got {value!r}")
            value = float(value)
        elif value not in allowed:
            raise ValueError(f"{key}: must be one of {', '.join(allowed)}, got {value!r}")
        out[key] = value
    return out
