"""Constraints as signed margins and the three figures of merit (Tracy 2007, section 2.4).

Every constraint is a dimensionless margin, ``(allowed - actual) / scale``: a design holds
it when the margin is >= 0. The last margin, ``solved``, is
-1 when any failure flag (below) is raised, so that an optimiser that sees only the margins
never takes a failed evaluation for a feasible one. A constraint that does not apply to a design's class (slack
tendons for catenaries, the static-pitch limit outside ``static_pitch_classes``) gets the
margin +1, always satisfied. Beside the margins, *flags* record numerical failures (no
mooring solution, no static equilibrium, singular equations of motion, non-finite
hydrodynamics, invalid input); any flag makes a design unacceptable.

Conventions that differ from the thesis, as named options:

- ``stability_convention="system"`` (default) uses the hydrostatic C55 of the whole floating
  system (turbine included) for towing and operating stability; ``"thesis"`` uses the
  platform's own C55 as Tracy did.
- ``pitch_sigma`` = 1 (Tracy writes 3 sigma but evaluated 1 sigma in every table).
- slamming: ``d - r theta_s - 3 sigma_fs >= 0`` (the thesis's arithmetic dropped theta).
"""

from __future__ import annotations

import numpy as np

from fowt_mdo import constants as K

CONSTRAINT_NAMES = (
    "towing_stability", "operating_stability", "dynamic_pitch", "static_pitch",
    "windward_tension", "leeward_tension", "windward_slack", "leeward_slack", "slamming",
    "concrete_mass", "ballast_height", "volume_min", "volume_max", "solved",
)
FLAG_NAMES = ("invalid_input", "mooring_zero_offset", "static_equilibrium", "mooring_offset",
              "hydrodynamics", "dynamics")

_MESSAGES = {
    "towing_stability": "towing C55 below 7.0e7 N m/rad",
    "operating_stability": "operating C55 below 4.2e8 N m/rad",
    "dynamic_pitch": "static + dynamic pitch above the limit",
    "static_pitch": "static pitch above the limit",
    "windward_tension": "windward line tension x safety factor above breaking load",
    "leeward_tension": "leeward line tension x safety factor above breaking load",
    "windward_slack": "windward tendon goes slack (static - 3 sigma < 0)",
    "leeward_slack": "leeward tendon goes slack (static - 3 sigma < 0)",
    "slamming": "keel emerges at the windward edge (slamming)",
    "concrete_mass": "not buildable: ballast mass negative",
    "ballast_height": "not buildable: ballast taller than the draft",
    "volume_min": "hull volume below 2000 m^3",
    "volume_max": "hull volume above 15000 m^3",
    "solved": "",  # +1 when no flag is raised, -1 otherwise: the flags carry the message
    "invalid_input": "invalid input",
    "mooring_zero_offset": "no mooring solution at zero offset",
    "static_equilibrium": "no static equilibrium under thrust",
    "mooring_offset": "mooring failed at the static offset",
    "hydrodynamics": "hydrodynamic coefficients not finite",
    "dynamics": "equations of motion singular or drag linearisation not converged",
}


def margins(*, mooring, radius, draft, c55_hydro, c55_mooring, pitch_static, pitch_rms,
            tension_static, tension_rms, free_surface_rms, concrete_mass, concrete_height,
            displacement_mass, volume, pitch_sigma=K.DYNAMIC_PITCH_SIGMA,
            static_pitch_classes=("slack",), max_pitch_deg=K.MAX_DYNAMIC_PITCH_DEG,
            max_static_pitch_deg=K.MAX_STATIC_PITCH_DEG, breaking_load=K.LINE_BREAKING_LOAD,
            safety_factor=K.LINE_SAFETY_FACTOR):
    """Signed dimensionless margins, shape (n, len(CONSTRAINT_NAMES)).

    Angles in rad, tensions (n, 2) windward/leeward in N, c55 in N m/rad.
    """
    th_s = np.abs(np.asarray(pitch_static, float))
    n = th_s.shape[0]
    ones = np.ones(n)
    t_max = tension_static + K.TENSION_SIGMA * tension_rms
    t_min = tension_static - K.TENSION_SIGMA * tension_rms
    tlp = mooring == "tlp"
    lim_dyn, lim_stat = np.radians(max_pitch_deg), np.radians(max_static_pitch_deg)
    cols = {
        "towing_stability": (c55_hydro - K.TOWING_C55_MIN) / K.TOWING_C55_MIN,
        "operating_stability": (c55_hydro + c55_mooring - K.OPERATING_C55_MIN)
        / K.OPERATING_C55_MIN,
        "dynamic_pitch": (lim_dyn - (th_s + pitch_sigma * pitch_rms)) / lim_dyn,
        "static_pitch": (lim_stat - th_s) / lim_stat if mooring in static_pitch_classes else ones,
        "windward_tension": (breaking_load - safety_factor * t_max[:, 0]) / breaking_load,
        "leeward_tension": (breaking_load - safety_factor * t_max[:, 1]) / breaking_load,
        "windward_slack": t_min[:, 0] / breaking_load if tlp else ones,
        "leeward_slack": t_min[:, 1] / breaking_load if tlp else ones,
        "slamming": (draft - radius * th_s - K.SLAMMING_SIGMA * free_surface_rms) / draft,
        "concrete_mass": concrete_mass / displacement_mass,
        "ballast_height": (draft - concrete_height) / draft,
        "volume_min": (volume - K.VOLUME_MIN) / K.VOLUME_MIN,
        "volume_max": (K.VOLUME_MAX - volume) / K.VOLUME_MAX,
        "solved": ones,
    }
    return np.stack([np.broadcast_to(cols[c], (n,)) for c in CONSTRAINT_NAMES], axis=1)


def figures_of_merit(*, nacelle_acc_rms, displacement_mass, tension_static, tension_rms):
    """The three objectives: nacelle RMS acceleration [m/s^2], displacement [kg] and the
    largest static + 3 sigma line tension [N], windward or leeward."""
    t_max = np.max(tension_static + K.TENSION_SIGMA * tension_rms, axis=1)
    return nacelle_acc_rms, displacement_mass, t_max


def is_acceptable(margins_, flags) -> np.ndarray:
    """True where every margin is >= 0 (and finite) and no flag is raised."""
    m = np.atleast_2d(margins_)
    f = np.atleast_2d(flags)
    return np.all(np.isfinite(m) & (m >= 0.0), axis=1) & ~np.any(f > 0.5, axis=1)


def reason_text(margins_row, flags_row, *, details=()) -> str:
    """'' for an acceptable design; else the failures, '; '-separated, flags first."""
    parts = [_MESSAGES[n] for n, f in zip(FLAG_NAMES, flags_row) if f > 0.5]
    parts += list(details)
    parts += [_MESSAGES[n] for n, m in zip(CONSTRAINT_NAMES, margins_row)
              if not (np.isfinite(m) and m >= 0.0)]
    return "; ".join(p for p in dict.fromkeys(parts) if p)


#: inputs with an upper end of the model's range [m] (beyond it an input is rejected)
RANGE_LIMITS = {"water_depth": K.MAX_WATER_DEPTH, "radius": K.MAX_HULL_RADIUS}


def range_error(name: str, value) -> str | None:
    """Why ``value`` [m] of input ``name`` (a key of :data:`RANGE_LIMITS`) is beyond the
    model's range, or None: the one message of :mod:`fowt_mdo.study.evaluate`,
    :class:`fowt_mdo.study.spec.Study` and :func:`.hydrodynamics.hull.check_hull`."""
    limit = RANGE_LIMITS[name]
    if float(value) > limit:
        return f"{float(value):g} m beyond the model's range (at most {limit:g} m)"
    return None


def invalid_input(*, radius, draft, depth, tension, hs) -> np.ndarray:
    """True where a design's inputs are outside what the model accepts (non-positive, NaN,
    draft >= depth, depth or radius beyond the model's range)."""
    vals = [np.asarray(v, float) for v in (radius, draft, depth, tension, hs)]
    bad = np.zeros(vals[0].shape, bool)
    for v in vals:
        bad |= ~np.isfinite(v) | (v <= 0.0)
    return (bad | (vals[1] >= vals[2]) | (vals[2] > RANGE_LIMITS["water_depth"])
            | (vals[0] > RANGE_LIMITS["radius"]))
