"""The specification of a problem: a :class:`Study`.

A problem script (``problems/slack_10m.py``) declares one study and hands it to
:func:`fowt_mdo.cli.run`::

    from fowt_mdo.cli import run
    from fowt_mdo.study import Study

    study = Study("slack_10m", mooring="slack", water_depth=200.0, hs=10.0,
                  line_tension_t=(30.0, 150.0), pop_size=100, generations=60, seed=1)

    if __name__ == "__main__":
        run(study)

``python problems/slack_10m.py [options]`` then does what ``run_problem
problems/slack_10m.py [options]`` does.

Every study has the same three objectives (minimised: nacelle RMS acceleration,
displacement, largest static + 3 sigma line tension) and the same constraints (every margin
of :data:`fowt_mdo.physics.criteria.CONSTRAINT_NAMES` >= 0 and no failure flag of
:data:`fowt_mdo.physics.criteria.FLAG_NAMES` raised); the design variables are the hull radius and
draft and the line pretension, with the line angle fixed per mooring class (90 deg for the
TLP, 45 deg for the catenaries) and the depth and sea state fixed per study.

Hull volume is not a design variable: the model's design inputs are radius and draft, and
the thesis's volume range 2000-15000 m^3 is enforced by the ``volume_min``/``volume_max``
constraints.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field

import numpy as np

from fowt_mdo.constants import MOORING_TYPES, TONNE, WIND_SPEED, G
from fowt_mdo.physics import criteria

#: line angle of each mooring class [deg] (angle of the fairlead-anchor chord to the surface)
LINE_ANGLE_DEG = {"tlp": 90.0, "slack": 45.0, "taut": 45.0}
#: thesis design space, Tracy (2007) section 3
RADIUS_RANGE = (4.0, 22.0)
DRAFT_RANGE = (2.0, 50.0)
#: OpenMDAO names of the objectives and constraint outputs
OBJECTIVES = ("merit.nacelle_rms_acc", "merit.displacement", "merit.max_tension")
MARGINS, FLAGS = "merit.margins", "merit.flags"
#: specification fields that do not identify the search (a resumed run may change them)
NOT_IDENTIFYING = ("generations",)
_CRITERIA_OPTIONS = ("stability_convention", "pitch_sigma", "static_pitch_classes")


@dataclass(frozen=True)
class Study:
    """One optimisation problem: design space, sea state, mooring class and NSGA-II settings.

    Parameters
    ----------
    name : str
        Problem name (letters, digits, ``_ . -``); names the run folder ``runs/<name>/``.
    mooring : str
        ``"tlp"``, ``"slack"`` or ``"taut"``.
    water_depth, hs : float
        Water depth [m] (at most 3000 m, the model's range) and significant wave height
        [m], fixed for the study.
    radius, draft : tuple of float
        Bounds (lower, upper) [m] of the hull radius (at most 100 m) and draft; the draft
        stays below the water depth.
    line_tension_t : tuple of float
        Bounds of the pretension per line at zero offset [t] (tonnes-force).
    line_angle_deg : float, optional
        Line angle [deg]; default per class, :data:`LINE_ANGLE_DEG`.
    spectrum : str
        Wave spectrum, one of :data:`fowt_mdo.physics.waves.SPECTRA` (``"pm"``: the thesis's
        one-parameter Pierson-Moskowitz); ``tp`` [s] is required by the others.
    pop_size, generations, seed : int
        NSGA-II population (>= 4), generations (>= 1, the initial population counts as
        generation 1) and random seed.
    omega : sequence of float, optional
        Frequency grid [rad/s]; default :func:`fowt_mdo.constants.default_omega`.
    hydro_backend : str
        ``"analytic"`` (default) or ``"bem"``.
    criteria : dict
        Options of the constraints: ``stability_convention``, ``pitch_sigma``,
        ``static_pitch_classes`` (see :mod:`fowt_mdo.physics.criteria`); the stability
        convention's default is the physics preset's.
    physics : str
        ``"best"`` (default: the best estimate) or ``"thesis"`` (Tracy's model, its numbers
        unchanged), :mod:`fowt_mdo.physics.conventions`.
    physics_options : dict
        Overrides of single physics choices: ``rotor``, ``grid``, ``natural_frequencies``,
        ``wall_wave``, ``cd_side``, ``cd_keel`` (the stability convention is a criterion).
    wind_speed : float
        Hub-height wind speed of the rotor's operating point [m/s] (3-25 with the
        blade-element rotor; the thesis's rotor exists at 11 m/s only).
    batch : bool
        Evaluate each generation in one model run (``num_designs = pop_size``, the
        default: the same numbers as one design per run, with the set-up and the solves
        shared) instead of one design per run. Under ``mpirun -n N`` each rank runs
        ``ceil(pop_size / N)`` designs at a time (:mod:`fowt_mdo.optimise.mpi`).

    Raises
    ------
    ValueError
        One line naming the offending field.
    """

    name: str
    mooring: str
    water_depth: float
    hs: float
    line_tension_t: tuple
    radius: tuple = RADIUS_RANGE
    draft: tuple = DRAFT_RANGE
    line_angle_deg: float | None = None
    spectrum: str = "pm"
    tp: float | None = None
    pop_size: int = 100
    generations: int = 50
    seed: int = 1
    omega: tuple | None = None
    hydro_backend: str = "analytic"
    criteria: dict = field(default_factory=dict)
    batch: bool = True
    physics: str = "best"
    physics_options: dict = field(default_factory=dict)
    wind_speed: float = WIND_SPEED

    def __post_init__(self):
        _check(self)
        if self.line_angle_deg is None:
            object.__setattr__(self, "line_angle_deg", LINE_ANGLE_DEG[self.mooring])
        for key in ("radius", "draft", "line_tension_t"):
            object.__setattr__(self, key, tuple(float(v) for v in getattr(self, key)))
        if self.omega is not None:
            object.__setattr__(self, "omega", tuple(float(w) for w in self.omega))

    # ------------------------------------------------------------------ specification
    def to_dict(self) -> dict:
        """The specification as plain JSON-able data (stored in every record)."""
        spec = dataclasses.asdict(self)
        for key in ("radius", "draft", "line_tension_t", "omega"):
            if spec[key] is not None:
                spec[key] = list(spec[key])
        spec["criteria"] = dict(self.criteria)
        spec["physics_options"] = dict(self.physics_options)
        if "static_pitch_classes" in spec["criteria"]:
            spec["criteria"]["static_pitch_classes"] = list(
                spec["criteria"]["static_pitch_classes"])
        return spec

    @classmethod
    def from_dict(cls, spec: dict) -> Study:
        """Inverse of :meth:`to_dict`."""
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(spec) - known)
        if unknown:
            raise ValueError(f"{unknown[0]}: unknown study field")
        spec = dict(spec)
        if "physics" not in spec:
            # written before the physics switch: those runs were the thesis's model with the
            # then-default stability convention of the whole system
            spec["physics"] = "thesis"
            spec["criteria"] = {"stability_convention": "system", **spec.get("criteria", {})}
        return cls(**spec)

    def physics_choices(self) -> dict:
        """Every physics choice of the study (the preset, its overrides, the criteria's
        stability convention)."""
        from fowt_mdo.physics import conventions

        return conventions.resolve(self.physics, **self.physics_options,
                                   stability_convention=self.criteria.get("stability_convention"))

    def replace(self, **changes) -> Study:
        """A copy with some fields changed (checked again); ``None`` values are ignored."""
        return dataclasses.replace(self, **{k: v for k, v in changes.items() if v is not None})

    # ------------------------------------------------------------------ the problem
    def build(self):
        """The OpenMDAO problem (not set up), with the NSGA-II driver and its variables.

        Returns
        -------
        openmdao.api.Problem
        """
        from fowt_mdo.optimise import mpi as driver_mpi
        from fowt_mdo.optimise.nsga2 import NSGA2Driver
        from fowt_mdo.study.model import build_problem

        # under mpirun each rank evaluates its share of a population in one model run
        num_designs = -(-self.pop_size // driver_mpi.world_size()) if self.batch else 1
        options = dict(self.criteria)
        if "static_pitch_classes" in options:
            options["static_pitch_classes"] = tuple(options["static_pitch_classes"])
        if "pitch_sigma" in options:
            options["pitch_sigma"] = float(options["pitch_sigma"])
        options.update(self.physics_options)
        prob = build_problem(mooring=self.mooring, num_designs=num_designs,
                             omega=None if self.omega is None else np.asarray(self.omega),
                             hydro_backend=self.hydro_backend, spectrum=self.spectrum,
                             tp=self.tp, physics=self.physics, wind_speed=float(self.wind_speed),
                             **options)
        model = prob.model
        model.add_design_var("radius", lower=self.radius[0], upper=self.radius[1])
        model.add_design_var("draft", lower=self.draft[0], upper=self.draft[1])
        newtons = TONNE * G
        model.add_design_var("line_tension", lower=self.line_tension_t[0] * newtons,
                             upper=self.line_tension_t[1] * newtons)
        for name in OBJECTIVES:
            model.add_objective(name)
        model.add_constraint(MARGINS, lower=0.0)
        model.add_constraint(FLAGS, upper=0.0)
        prob.driver = NSGA2Driver(pop_size=self.pop_size, generations=self.generations,
                                  seed=self.seed, num_designs=num_designs)
        return prob

    def set_fixed_inputs(self, prob) -> None:
        """Set depth, sea state and line angle on a problem that has been set up."""
        n = prob.driver.options["num_designs"]
        prob.set_val("water_depth", np.full(n, self.water_depth))
        prob.set_val("hs", np.full(n, self.hs))
        prob.set_val("line_angle", np.full(n, self.line_angle_deg))

    def setup(self, recorder=None):
        """:meth:`build`, ``setup`` and :meth:`set_fixed_inputs` in one call, with
        ``recorder`` (e.g. :meth:`recorder`) on the driver."""
        prob = self.build()
        if recorder is not None:
            prob.driver.add_recorder(recorder)
        prob.setup()
        self.set_fixed_inputs(prob)
        return prob

    def recorder(self, path, **options):
        """The HDF5 recorder of this study's runs (NSGA-II and sweeps alike) at ``path``;
        ``options`` go to :class:`fowt_mdo.recorders.HDF5Recorder`."""
        from fowt_mdo.recorders import HDF5Recorder

        return HDF5Recorder(path, run_info={"name": self.name, "specification": self.to_dict(),
                                            "seed": self.seed},
                            columns=self.recorder_columns(), classify=classify, **options)

    def recorder_columns(self) -> dict:
        """Names of the margin and flag columns of the record."""
        return {MARGINS: [f"margin_{c}" for c in criteria.CONSTRAINT_NAMES],
                FLAGS: [f"flag_{c}" for c in criteria.FLAG_NAMES]}


def current_specification(spec: dict) -> dict:
    """A recorded specification in the current form (:meth:`Study.from_dict` fills the fields
    added since, e.g. a record from before the physics switch is the thesis's physics with
    the system's stability convention); as it is where it is no valid study."""
    try:
        return Study.from_dict(spec).to_dict()
    except (TypeError, ValueError):
        return spec


def classify(values: dict):
    """Acceptability and reason of recorded designs (the recorder's ``classify`` hook).

    Parameters
    ----------
    values : dict
        ``(n, width)`` arrays by OpenMDAO name, with ``merit.margins`` and ``merit.flags``.

    Returns
    -------
    acceptable : numpy.ndarray of bool
    reasons : list of str
    """
    margins, flags = values[MARGINS], values[FLAGS]
    ok = criteria.is_acceptable(margins, flags)
    reasons = ["" if good else criteria.reason_text(m, f)
               for good, m, f in zip(ok, margins, flags)]
    return ok, reasons


# ---------------------------------------------------------------------- input checks
def _check(s: Study) -> None:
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


def _check_model_options(s: Study) -> None:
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
        if key not in _CRITERIA_OPTIONS:
            raise ValueError(f"criteria: unknown option {key!r} (known: "
                             f"{', '.join(_CRITERIA_OPTIONS)})")
        if key == "stability_convention" and value not in CONVENTIONS:
            raise ValueError(f"criteria: stability_convention must be one of "
                             f"{', '.join(CONVENTIONS)}, got {value!r}")
        if key == "pitch_sigma":
            _positive("criteria: pitch_sigma", value, "")
        if key == "static_pitch_classes" and (
                isinstance(value, str) or not set(value) <= set(MOORING_TYPES)):
            raise ValueError(f"criteria: static_pitch_classes must be a list of mooring "
                             f"classes, got {value!r}")


def _check_physics(s: Study) -> None:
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
