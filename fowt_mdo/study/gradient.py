"""SLSQP on the model: the least nacelle acceleration under every constraint and bounds on
displacement and line tension (issue 16), the epsilon-constraint problem of a front point.

The problem (one design, :func:`gradient_problem`): minimise ``merit.nacelle_rms_acc``
subject to every smooth margin that applies to the class (``merit.smooth_margins``,
:func:`fowt_mdo.physics.criteria.applicable_smooth`), the displacement below a bound and
each line's static + 3 sigma tension below a bound (``epsilon.margins``, the bounds inputs
of :class:`fowt_mdo.components.epsilon.EpsilonComp`, so one set-up serves every bound),
with OpenMDAO's ``ScipyOptimizeDriver(optimizer="SLSQP")`` in forward mode.

Decisions, measured on the fronts of ``problems/tlp_10m.py`` and ``slack_10m.py``:

- Scaling: each design variable maps its study bounds onto [0, 1] (``ref0``/``ref``), the
  margins are dimensionless by construction (O(0.01-1)), the epsilon margins relative to
  their bound, and the objective in m/s^2 (O(1) on these fronts), so no direction of the
  QP is 1e6 times another's (the pretension in N was).
- Margins are asked to hold with :data:`INSET` to spare: SLSQP ends on its active
  constraints within its own tolerance, either side; the inset makes the designs it ends on
  acceptable in NSGA-II's strict sense (every margin >= 0), so they compare with its designs.
- The failure flags are not given to SLSQP: they are 0 wherever the design is sound, with no
  gradient there, and a constraint no design variable moves is what OpenMDAO warns of (the
  warning is right: SLSQP cannot act on it). A result is checked instead (:func:`refine`:
  ``acceptable`` uses the flags and NSGA-II's margins).
- The derivatives' step (:data:`fowt_mdo.components.derivatives.FD_STEP`, 1e-5 of each
  input) against the solvers' tolerances: the statics' Newton (residual below 1e-6 of the
  thrust) enters the totals through the implicit function theorem, not through the
  differences, and the drag iteration converges to 1e-10, so the default needed no change:
  steps 1e-3 and 1e-7 end every start on the same design (at 1e-7 two slack starts need
  2-3 times the model runs, the differences' noise reaching the line search). What did
  matter was the scaling above: unscaled, the TLP's farthest start fails and most others stop
  0.03-5.4 % short (``benchmarks/results_derivatives.md``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
import openmdao.api as om

from fowt_mdo.constants import TONNE, G
from fowt_mdo.physics import criteria
from fowt_mdo.study.spec import FLAGS, MARGINS, Study

logger = logging.getLogger(__name__)
OBJECTIVE = "merit.nacelle_rms_acc"
SMOOTH, EPSILON = "merit.smooth_margins", "epsilon.margins"
#: room every margin is asked to keep (dimensionless, as the margins)
INSET = 1e-6
#: SLSQP's settings: iterations at most and its accuracy on the (O(1)) objective
MAXITER, TOL = 100, 1e-8
#: one tonne-force [N]: the pretension's unit in problem scripts
TONNE_FORCE = TONNE * G


def gradient_problem(study: Study, *, maxiter: int = MAXITER, tol: float = TOL) -> om.Problem:
    """The epsilon-constraint problem of one design of ``study``, set up (forward mode) with
    its depth, sea state and line angle; bounds and start are set by :func:`refine`."""
    from fowt_mdo.components.epsilon import EpsilonComp

    prob = study.build_model(1)
    model = prob.model
    model.options["auto_order"] = True  # the epsilon block after merit, which it reads
    bounds = om.IndepVarComp()
    bounds.add_output("displacement_max", val=np.ones(1), units="kg", desc="displacement bound")
    bounds.add_output("tension_max", val=np.ones(1), units="N", desc="line tension bound")
    model.add_subsystem("bounds", bounds)
    model.add_subsystem("epsilon", EpsilonComp(num_designs=1))
    for name in ("displacement_max", "tension_max"):
        model.connect(f"bounds.{name}", f"epsilon.{name}")
    model.connect("merit.displacement", "epsilon.displacement")
    model.connect("merit.line_tensions", "epsilon.line_tensions")
    for name, (lo, hi), factor in (("radius", study.radius, 1.0), ("draft", study.draft, 1.0),
                                   ("line_tension", study.line_tension_t, TONNE_FORCE)):
        model.add_design_var(name, lower=lo * factor, upper=hi * factor, ref0=lo * factor,
                             ref=hi * factor)
    model.add_objective(OBJECTIVE)
    columns = criteria.applicable_smooth(
        study.mooring, tuple(study.criteria.get("static_pitch_classes", ("slack",))))
    model.add_constraint(SMOOTH, lower=INSET, indices=columns, flat_indices=True)
    model.add_constraint(EPSILON, lower=INSET)
    prob.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", maxiter=maxiter, tol=tol,
                                         disp=False)
    prob.setup(mode="fwd")
    study.set_fixed_inputs(prob)
    return prob


def refine(prob: om.Problem, start, *, displacement_max: float, tension_max: float) -> dict:
    """SLSQP from ``start`` (radius [m], draft [m], pretension [N]) under the bounds
    (displacement [kg], line tension [N]).

    Returns
    -------
    dict
        ``radius``, ``draft``, ``line_tension`` [SI] of the design SLSQP ends on, its
        ``nacelle_rms_acc``, ``displacement``, ``max_tension`` [SI], ``converged`` (SLSQP's
        own exit), ``acceptable`` (every margin of NSGA-II >= 0, no flag), ``within``
        (both bounds hold), ``gradients`` (total derivative evaluations, about SLSQP's
        iterations), ``evaluations`` (model runs) and ``seconds``.
    """
    prob.set_val("bounds.displacement_max", [displacement_max])
    prob.set_val("bounds.tension_max", [tension_max])
    for name, value in zip(("radius", "draft", "line_tension"), start):
        prob.set_val(name, [float(value)])
    began = time.perf_counter()
    result = prob.run_driver()
    seconds = time.perf_counter() - began
    prob.run_model()  # the model at the design SLSQP returned (its last run may be another)
    out = {name: float(prob.get_val(name)[0]) for name in ("radius", "draft", "line_tension")}
    out.update({name: float(prob.get_val(f"merit.{name}")[0])
                for name in ("nacelle_rms_acc", "displacement", "max_tension")})
    out.update(converged=bool(result.success),
               acceptable=bool(criteria.is_acceptable(prob.get_val(MARGINS),
                                                      prob.get_val(FLAGS))[0]),
               within=bool(np.all(prob.get_val(EPSILON) >= 0.0)),
               gradients=int(result.deriv_evals), evaluations=int(result.model_evals),
               seconds=seconds)
    logger.debug("SLSQP from %s: %s", tuple(start), out)
    return out


def in_bounds(cases, displacement_max: float, tension_max: float):
    """Rows of recorded ``cases`` (SI columns) that are acceptable and within both bounds."""
    ok = cases["acceptable"].astype(bool)
    return cases[ok & (cases["displacement"] <= displacement_max)
                 & (cases["max_tension"] <= tension_max)]


@dataclass(frozen=True)
class SLSQPStudy:
    """A problem script's SLSQP problem: ``study``'s model, the epsilon-bounds and starts.

    Parameters
    ----------
    study : Study
        The NSGA-II problem whose front gave the bounds (its model, sea state, bounds).
    displacement_t, tension_t : float
        Bounds [t]: the medians of that front's displacement and largest tension.
    starts : tuple
        Starts ``(radius m, draft m, pretension t)``.
    best_nsga2 : tuple or None
        ``(radius, draft, pretension t)`` of the recorded NSGA-II design of least
        acceleration within the bounds (None: the record holds none); re-evaluated by
        :meth:`run`, so the comparison is with today's model.
    source : str
        Where the numbers come from (the record and the tool that read them).
    """

    study: Study
    displacement_t: float
    tension_t: float
    starts: tuple
    best_nsga2: tuple | None
    source: str

    @property
    def name(self) -> str:
        return f"{self.study.name}_slsqp"

    @classmethod
    def beside(cls, script, nsga2_script: str, displacement_t, tension_t, starts, best_nsga2):
        """The SLSQP problem of a script (``__file__``) on the study of the NSGA-II script
        ``nsga2_script`` in the same folder, from whose record the numbers were read by
        ``benchmarks/make_slsqp_bounds.py``."""
        import runpy
        from pathlib import Path

        path = Path(script).with_name(nsga2_script)
        study = runpy.run_path(str(path), run_name="__fowt_problem__")["study"]
        return cls(study, float(displacement_t), float(tension_t), tuple(starts), best_nsga2,
                   source=f"NSGA-II record of {path.name} ({study.pop_size} x "
                          f"{study.generations}, seed {study.seed}), read by "
                          "benchmarks/make_slsqp_bounds.py")

    def run(self, prob: om.Problem | None = None):
        """SLSQP from every start: a table, one row per start (report units: g, t), with
        ``best_nsga2_acc_g``, the re-evaluated best NSGA-II design's acceleration (NaN
        without one) and whether each start ``beats`` it (no higher, converged,
        acceptable, within the bounds)."""
        import pandas as pd

        prob = gradient_problem(self.study) if prob is None else prob
        bounds = dict(displacement_max=self.displacement_t * TONNE,
                      tension_max=self.tension_t * TONNE_FORCE)
        best = np.nan
        if self.best_nsga2 is not None:
            r, d, t = self.best_nsga2
            ref = evaluate(prob, (r, d, t * TONNE_FORCE), **bounds)
            best = ref["nacelle_rms_acc"] / G if ref["acceptable"] and ref["within"] else np.nan
        rows = []
        for k, (r, d, t) in enumerate(self.starts):
            out = refine(prob, (r, d, t * TONNE_FORCE), **bounds)
            rows.append({"start": k, "start_radius_m": r, "start_draft_m": d,
                         "start_line_tension_t": t, **report_units(out)})
        table = pd.DataFrame(rows).set_index("start")
        table["best_nsga2_acc_g"] = best
        ok = table["converged"] & table["acceptable"] & table["within"]
        table["beats"] = ok & ~(table["nacelle_rms_acc_g"] > best)
        return table


def evaluate(prob: om.Problem, design, *, displacement_max: float, tension_max: float) -> dict:
    """The model at ``design`` (radius [m], draft [m], pretension [N]) under the bounds:
    objectives [SI], ``acceptable`` and ``within`` as :func:`refine` gives them."""
    prob.set_val("bounds.displacement_max", [displacement_max])
    prob.set_val("bounds.tension_max", [tension_max])
    for name, value in zip(("radius", "draft", "line_tension"), design):
        prob.set_val(name, [float(value)])
    prob.run_model()
    out = {name: float(prob.get_val(f"merit.{name}")[0])
           for name in ("nacelle_rms_acc", "displacement", "max_tension")}
    out["acceptable"] = bool(criteria.is_acceptable(prob.get_val(MARGINS),
                                                    prob.get_val(FLAGS))[0])
    out["within"] = bool(np.all(prob.get_val(EPSILON) >= 0.0))
    return out


def report_units(out: dict) -> dict:
    """:func:`refine`'s result with the design and objectives in report units (m, t, g)."""
    from fowt_mdo.study.report import REPORT_UNITS

    return {REPORT_UNITS[k][0] if k in REPORT_UNITS else k:
            v * REPORT_UNITS[k][1] if k in REPORT_UNITS else v for k, v in out.items()}


def bounds_from_record(record, n_starts: int = 5) -> dict:
    """The numbers of an :class:`SLSQPStudy` from an NSGA-II record: the medians of its
    Pareto set's displacement and largest tension [t], the recorded acceptable design of
    least acceleration within them (or None), and ``n_starts`` starts from the Pareto set:
    its designs ordered by how far they lie beyond the bounds (the relative excess of
    displacement plus that of tension; 0 within), taken evenly over that order, from the
    nearest to the farthest, so the starts range from feasible to far outside."""
    from fowt_mdo.recorders import read_run

    run = read_run(record)
    front = run.pareto
    d_med, t_med = float(front["displacement"].median()), float(front["max_tension"].median())
    excess = (np.maximum(front["displacement"] / d_med - 1.0, 0.0)
              + np.maximum(front["max_tension"] / t_med - 1.0, 0.0))
    order = front.assign(excess=excess).sort_values(["excess", "nacelle_rms_acc"])
    picks = order.iloc[np.unique(np.linspace(0, len(order) - 1, n_starts).round().astype(int))]
    inside = in_bounds(run.cases, d_med, t_med)
    best = None
    if len(inside):
        row = inside.loc[inside["nacelle_rms_acc"].idxmin()]
        best = (float(row["radius"]), float(row["draft"]), float(row["line_tension"]) / TONNE_FORCE)
    return {"displacement_t": d_med / TONNE, "tension_t": t_med / TONNE_FORCE,
            "starts": tuple((float(r.radius), float(r.draft), float(r.line_tension) / TONNE_FORCE)
                            for r in picks.itertuples()),
            "best_nsga2": best, "front_size": len(front), "cases": len(run.cases),
            "last_generation": int(run.metadata["last_generation"])}


def run_slsqp(problem: SLSQPStudy, run_dir=None) -> int:
    """``run_problem X_slsqp.py``: SLSQP from every start of ``problem`` into ``run_dir``
    (default ``runs/<name>/``): ``slsqp.csv`` and ``run.log`` there, the table printed."""
    from pathlib import Path

    from fowt_mdo.study.report import format_table
    from fowt_mdo.study.run import locked_and_logged, prepare_folder

    run_dir = Path("runs") / problem.name if run_dir is None else Path(run_dir)
    prepare_folder(run_dir)
    with locked_and_logged(run_dir):
        logger.info("SLSQP from %d starts; bounds %.1f t displacement, %.1f t line tension "
                    "(%s)", len(problem.starts), problem.displacement_t, problem.tension_t,
                    problem.source)
        table = problem.run()
        table.to_csv(run_dir / "slsqp.csv")
    shown = ["nacelle_rms_acc_g", "displacement_t", "max_tension_t", "radius_m", "draft_m",
             "line_tension_t", "converged", "acceptable", "within", "gradients", "beats"]
    print(format_table(table[shown]))
    best = table["best_nsga2_acc_g"].iloc[0]
    versus = (f"no worse than the best NSGA-II design within them, {best:.5f} g"
              if np.isfinite(best) else "(no NSGA-II design of the record meets both bounds)")
    print(f"{problem.name}: {int(table['beats'].sum())} of {len(table)} starts converged to an "
          f"acceptable design within the bounds {versus}; slsqp.csv in {run_dir}")
    return 0
