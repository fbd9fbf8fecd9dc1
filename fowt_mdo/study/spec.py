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
from dataclasses import dataclass, field

import numpy as np

from fowt_mdo.constants import TONNE, WIND_SPEED, G
from fowt_mdo.physics import criteria
from fowt_mdo.study.spec_checks import check_study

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
        Frequency grid [rad/s]; default that of :func:`fowt_mdo.study.model.build_problem`
        (the thesis's uniform 80 points, or the 60-point base of the resolved grid).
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
        check_study(self)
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

        # under mpirun each rank evaluates its share of a population in one model run
        num_designs = -(-self.pop_size // driver_mpi.world_size()) if self.batch else 1
        prob = self.build_model(num_designs)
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

    def build_model(self, num_designs: int):
        """The OpenMDAO problem of ``num_designs`` designs with this study's model and no
        driver, variables or responses (:meth:`build` adds NSGA-II's; a gradient driver its
        own, :mod:`fowt_mdo.study.gradient`)."""
        from fowt_mdo.study.model import build_problem

        options = dict(self.criteria)
        if "static_pitch_classes" in options:
            options["static_pitch_classes"] = tuple(options["static_pitch_classes"])
        if "pitch_sigma" in options:
            options["pitch_sigma"] = float(options["pitch_sigma"])
        options.update(self.physics_options)
        return build_problem(mooring=self.mooring, num_designs=num_designs,
                             omega=None if self.omega is None else np.asarray(self.omega),
                             hydro_backend=self.hydro_backend, spectrum=self.spectrum,
                             tp=self.tp, physics=self.physics, wind_speed=float(self.wind_speed),
                             **options)

    def set_fixed_inputs(self, prob) -> None:
        """Set depth, sea state and line angle on a problem that has been set up."""
        n = prob.model.options["num_designs"]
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
