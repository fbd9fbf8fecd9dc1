"""Checks of a :class:`fowt_mdo.study.spec.Study`'s fields: one line naming the bad field.

Kept apart from the specification itself so that each stays short; the messages are those
``run_problem`` prints (``run_problem: error: <script>: <field>: ...``).
"""

from __future__ import annotations

import math
import re

import numpy as np

from fowt_mdo.constants import MOORING_TYPES
from fowt_mdo.physics import criteria

#: the options a study's ``criteria`` may set
CRITERIA_OPTIONS = ("stability_convention", "pitch_sigma", "static_pitch_classes")


def check_study(s) -> None:
    """Raise ValueError, one line naming the field, for a bad field of the study ``s``."""
    if not isinstance(s.name, str) or not re.fullmatch(r"[A-Za-z0-9_.\-]+", s.name):
        raise ValueError(f"name: {s.name!r} is not a valid problem name "
                         "(letters, digits, '_', '.', '-')")
    if s.mooring not in MOORING_TYPES:
        raise ValueError(f"mooring: unknown mooring {s.mooring!r} "
                         f"(known: {', '.join(MOORING_TYPES)})")
    _positive("water_depth", s.water_depth, "m")
    _positive("hs", s.hs, "m")
    for key, unit in (("radius", "m"), ("draft", "m"), ("line_tension_t", "t")):
        _bounds(key, getattr(s, key), unit)
    for key, value, what in (("water_depth", s.water_depth, ""),
                             ("radius", s.radius[1], "upper bound ")):
        beyond = criteria.range_error(key, value)  # the range fowt-evaluate accepts
        if beyond:
            raise ValueError(f"{key}: {what}{beyond}")
    if s.draft[1] >= s.water_depth:
        raise ValueError(f"draft: upper bound {s.draft[1]:g} m is not below the water depth "
                         f"{s.water_depth:g} m")
    if s.line_angle_deg is not None:
        _positive("line_angle_deg", s.line_angle_deg, "deg")
        if s.line_angle_deg > 90.0:
            raise ValueError(f"line_angle_deg: {s.line_angle_deg:g} deg is above 90 deg")
    _check_model_options(s)
    _integer("pop_size", s.pop_size, 4)
    _integer("generations", s.generations, 1)
    _integer("seed", s.seed, 0)
    if not isinstance(s.batch, bool):
        raise ValueError(f"batch: must be True or False, got {s.batch!r}")  # noqa: TRY004


def _check_model_options(s) -> None:
    from fowt_mdo.physics.hydrodynamics import BACKENDS
    from fowt_mdo.physics.hydrostatics import CONVENTIONS
    from fowt_mdo.physics.waves import SPECTRA

    if s.spectrum not in SPECTRA:
        raise ValueError(f"spectrum: unknown spectrum {s.spectrum!r} (known: {', '.join(SPECTRA)})")
    if s.spectrum != "pm" or s.tp is not None:
        if s.tp is None:
            raise ValueError(f"tp: spectrum {s.spectrum!r} needs a peak period tp [s]")
        _positive("tp", s.tp, "s")
    if s.hydro_backend not in BACKENDS:
        raise ValueError(f"hydro_backend: unknown backend {s.hydro_backend!r} "
                         f"(known: {', '.join(BACKENDS)})")
    if s.omega is not None:
        w = np.asarray(s.omega, dtype=float) if _numbers(s.omega) else None
        if w is None or w.ndim != 1 or len(w) < 2 or np.any(w <= 0) or np.any(np.diff(w) <= 0):
            raise ValueError("omega: must be at least two increasing positive frequencies [rad/s]")
    _check_physics(s)
    if not isinstance(s.criteria, dict):
        raise ValueError("criteria: must be a dict of criteria options")  # noqa: TRY004
    for key, value in s.criteria.items():
        if key not in CRITERIA_OPTIONS:
            raise ValueError(f"criteria: unknown option {key!r} (known: "
                             f"{', '.join(CRITERIA_OPTIONS)})")
        if key == "stability_convention" and value not in CONVENTIONS:
            raise ValueError(f"criteria: stability_convention must be one of "
                             f"{', '.join(CONVENTIONS)}, got {value!r}")
        if key == "pitch_sigma":
            _positive("criteria: pitch_sigma", value, "")
        if key == "static_pitch_classes" and (
                isinstance(value, str) or not set(value) <= set(MOORING_TYPES)):
            raise ValueError(f"criteria: static_pitch_classes must be a list of mooring "
                             f"classes, got {value!r}")


def _check_physics(s) -> None:
    from fowt_mdo.physics import conventions, turbine

    if s.physics not in conventions.PHYSICS:
        raise ValueError(f"physics: must be one of {', '.join(conventions.PHYSICS)}, "
                         f"got {s.physics!r}")
    if not isinstance(s.physics_options, dict):
        raise ValueError("physics_options: must be a dict of physics choices")  # noqa: TRY004
    if "stability_convention" in s.physics_options:
        raise ValueError("physics_options: stability_convention is a criterion "
                         "(criteria={'stability_convention': ...})")
    try:
        chosen = conventions.resolve(s.physics, **s.physics_options)
    except ValueError as err:
        raise ValueError(f"physics_options: {err}") from None
    _positive("wind_speed", s.wind_speed, "m/s")
    try:
        turbine.rotor_loads(chosen["rotor"], float(s.wind_speed))
    except ValueError as err:
        raise ValueError(f"wind_speed: {err}".replace("wind_speed: wind_speed: ", "wind_speed: ")) \
            from None


def _numbers(values) -> bool:
    try:
        return all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool)
                   for v in values)
    except TypeError:
        return False


def _positive(key, value, unit) -> None:
    if (isinstance(value, bool) or not isinstance(value, (int, float, np.number))
            or not math.isfinite(value) or value <= 0):
        raise ValueError(f"{key}: must be a positive number{' [' + unit + ']' if unit else ''}, "
                         f"got {value!r}")


def _bounds(key, value, unit) -> None:
    if isinstance(value, (str, bytes)) or not _numbers(value) or len(value) != 2:
        raise ValueError(f"{key}: bounds must be two numbers (lower, upper) [{unit}], "
                         f"got {value!r}")
    lo, hi = (float(v) for v in value)
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo <= 0:
        raise ValueError(f"{key}: bounds must be positive and finite [{unit}], got {value!r}")
    if lo >= hi:
        raise ValueError(f"{key}: lower bound {lo:g} {unit} is not below upper bound "
                         f"{hi:g} {unit}")


def _integer(key, value, minimum) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{key}: must be an integer, got {value!r}")  # noqa: TRY004
    if value < minimum:
        raise ValueError(f"{key}: must be >= {minimum}, got {value}")
