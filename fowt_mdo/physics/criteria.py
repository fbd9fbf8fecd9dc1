"""Constraints as signed margins and the three figures of merit (Tracy 2007, section 2.4).

Every constraint is a dimensionless margin, ``(allowed - actual) / scale``: a design holds
it when the margin is >= 0. The last margin, ``solved``, is
-1 when any failure flag (below) is raised, so that an optimiser that sees only the margins
never takes a failed evaluation for a feasible one. A constraint that does not apply to a
design's class (slack tendons for catenaries, the static-pitch limit outside ``static_pitch_classes``) gets the
margin +1, always satisfied. Beside the margins, *flags* record numerical failures (no
mooring solution, no static equilibrium, singular equations of motion, non-finite
hydrodynamics, invalid input); any flag makes a design unacceptable.

For gradient drivers (issue 16) the same constraints come without kinks
(:func:`smooth_margins`, :data:`SMOOTH_NAMES`): each margin on ``|static pitch|`` is two
one-sided margins, one per sign of the pitch, the tension margins are per line already
(:func:`line_tensions` gives each line's static + 3 sigma tension, the per-line form of the
largest-tension objective, for bounds on it), and ``solved`` is left to the flags, a
constraint of their own. NSGA-II's margins are the smaller side of each pair
(:func:`margins_of`), equal to the margins of ``|pitch|`` to the last bit, so its runs and
records are unchanged. :func:`epsilon_margins` are the bounds of an epsilon-constraint
refinement (:mod:`fowt_mdo.study.gradient`).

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


#: the margins of a gradient driver: those of :data:`CONSTRAINT_NAMES` with every ``|x|`` of
#: a signed quantity (the static pitch) split into its two one-sided constraints (``_up``:
#: pitch >= 0 side, ``_down``: pitch <= 0 side), and without ``solved`` (the flags are their
#: own constraint). Each is smooth wherever the design is sound.
SMOOTH_NAMES = (
    "towing_stability", "operating_stability", "dynamic_pitch_up", "dynamic_pitch_down",
    "static_pitch_up", "static_pitch_down", "windward_tension", "leeward_tension",
    "windward_slack", "leeward_slack", "slamming_up", "slamming_down", "concrete_mass",
    "ballast_height", "volume_min", "volume_max",
)
#: margin of :data:`CONSTRAINT_NAMES` -> the smooth margins it is the smallest of
#: (``solved`` has none: it is set from the flags)
MARGIN_SOURCES = {name: tuple(s for s in SMOOTH_NAMES if s == name or s.rsplit("_", 1)[0] == name)
                  for name in CONSTRAINT_NAMES if name != "solved"}


def smooth_margins(*, mooring, radius, draft, c55_hydro, c55_mooring, pitch_static, pitch_rms,
                   tension_static, tension_rms, free_surface_rms, concrete_mass,
                   concrete_height, displacement_mass, volume,
                   pitch_sigma=K.DYNAMIC_PITCH_SIGMA, static_pitch_classes=("slack",),
                   max_pitch_deg=K.MAX_DYNAMIC_PITCH_DEG,
                   max_static_pitch_deg=K.MAX_STATIC_PITCH_DEG,
                   breaking_load=K.LINE_BREAKING_LOAD, safety_factor=K.LINE_SAFETY_FACTOR):
    """Signed dimensionless margins, shape (n, len(SMOOTH_NAMES)), smooth in every input.

    Angles in rad, tensions (n, 2) windward/leeward in N, c55 in N m/rad. The constraints
    on ``|static pitch|`` are each two: one per sign of the pitch (the one of the other
    sign holds with room to spare), so a gradient sees no kink at zero pitch.
    """
    th = np.asarray(pitch_static, float)
    n = th.shape[0]
    ones = np.ones(n)
    t_max = line_tensions(tension_static=tension_static, tension_rms=tension_rms)
    t_min = tension_static - K.TENSION_SIGMA * tension_rms
    tlp = mooring == "tlp"
    lim_dyn, lim_stat = np.radians(max_pitch_deg), np.radians(max_static_pitch_deg)
    static_pitch = mooring in static_pitch_classes
    cols = {
        "towing_stability": (c55_hydro - K.TOWING_C55_MIN) / K.TOWING_C55_MIN,
        "operating_stability": (c55_hydro + c55_mooring - K.OPERATING_C55_MIN)
        / K.OPERATING_C55_MIN,
        "windward_tension": (breaking_load - safety_factor * t_max[:, 0]) / breaking_load,
        "leeward_tension": (breaking_load - safety_factor * t_max[:, 1]) / breaking_load,
        "windward_slack": t_min[:, 0] / breaking_load if tlp else ones,
        "leeward_slack": t_min[:, 1] / breaking_load if tlp else ones,
        "concrete_mass": concrete_mass / displacement_mass,
        "ballast_height": (draft - concrete_height) / draft,
        "volume_min": (volume - K.VOLUME_MIN) / K.VOLUME_MIN,
        "volume_max": (K.VOLUME_MAX - volume) / K.VOLUME_MAX,
    }
    for side, s in (("up", th), ("down", -th)):  # s = |theta| on the side's own sign
        cols[f"dynamic_pitch_{side}"] = (lim_dyn - (s + pitch_sigma * pitch_rms)) / lim_dyn
        cols[f"static_pitch_{side}"] = (lim_stat - s) / lim_stat if static_pitch else ones
        cols[f"slamming_{side}"] = (draft - radius * s - K.SLAMMING_SIGMA * free_surface_rms) \
            / draft
    return np.stack([np.broadcast_to(cols[c], (n,)) for c in SMOOTH_NAMES], axis=1)


def margins_of(smooth) -> np.ndarray:
    """The margins of :data:`CONSTRAINT_NAMES` (n, 14) from :func:`smooth_margins` (n, 16):
    each the smallest of its :data:`MARGIN_SOURCES` (the two sides of ``|pitch|``: the
    margin of ``|pitch|`` itself, to the last bit), ``solved`` +1 (the flags set it)."""
    smooth = np.asarray(smooth, float)
    idx = {name: i for i, name in enumerate(SMOOTH_NAMES)}
    cols = [np.min(smooth[:, [idx[s] for s in MARGIN_SOURCES[c]]], axis=1)
            if c in MARGIN_SOURCES else np.ones(smooth.shape[0]) for c in CONSTRAINT_NAMES]
    return np.stack(cols, axis=1)


def margins(**inputs):
    """Signed dimensionless margins, shape (n, len(CONSTRAINT_NAMES)), the constraints of
    NSGA-II and of the records: :func:`margins_of` of :func:`smooth_margins` (same inputs)."""
    return margins_of(smooth_margins(**inputs))


def line_tensions(*, tension_static, tension_rms) -> np.ndarray:
    """Static + 3 sigma tension of each line (n, 2) [N], windward and leeward: the
    per-line form of the third objective, for gradient constraints."""
    return np.asarray(tension_static, float) + K.TENSION_SIGMA * np.asarray(tension_rms, float)


def figures_of_merit(*, nacelle_acc_rms, displacement_mass, tension_static, tension_rms):
    """The three objectives: nacelle RMS acceleration [m/s^2], displacement [kg] and the
    largest static + 3 sigma line tension [N], windward or leeward."""
    t_max = np.max(line_tensions(tension_static=tension_static, tension_rms=tension_rms), axis=1)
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


#: names of :func:`epsilon_margins`' columns
EPSILON_NAMES = ("displacement_bound", "windward_tension_bound", "leeward_tension_bound")


def epsilon_margins(*, displacement, line_tensions, displacement_max, tension_max):
    """Margins of the epsilon-constraints of a refinement, (n, 3), >= 0 holds: displacement
    [kg] below ``displacement_max`` and each line's static + 3 sigma tension [N] (n, 2)
    below ``tension_max``, relative to the bound (dimensionless, smooth; per line, so that
    no maximum of the two lines enters a gradient)."""
    d, t = np.asarray(displacement, float), np.asarray(line_tensions, float)
    dmax, tmax = np.asarray(displacement_max, float), np.asarray(tension_max, float)
    return np.column_stack([(dmax - d) / dmax, (tmax - t[:, 0]) / tmax,
                            (tmax - t[:, 1]) / tmax])


def applicable_smooth(mooring, static_pitch_classes=("slack",)) -> list:
    """Columns of :data:`SMOOTH_NAMES` that constrain a design of ``mooring``: the others
    (slack tendons outside the TLP, the static pitch outside ``static_pitch_classes``) are
    +1 whatever the design, a constraint no design variable moves, which a gradient driver
    must not be given (OpenMDAO rightly warns of one)."""
    return [i for i, name in enumerate(SMOOTH_NAMES)
            if not (name.endswith("_slack") and mooring != "tlp")
            and not (name.startswith("static_pitch") and mooring not in static_pitch_classes)]
