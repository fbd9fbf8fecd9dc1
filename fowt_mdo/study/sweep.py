"""The thesis's full-factorial sweep of one problem: ``run_problem PROBLEM.py --sweep``.

:func:`run_sweep` evaluates the grid of :func:`fowt_mdo.study.grid.thesis_grid` for the
problem's mooring class, water depth and sea state (777 hulls times the class's pretension
levels) through the problem's own OpenMDAO model, driven by
:class:`fowt_mdo.optimise.sweep.SweepDriver` (one ``run_model`` per batch of designs) and
recorded by the same :class:`fowt_mdo.recorders.HDF5Recorder` as an NSGA-II run, so
:func:`fowt_mdo.recorders.read_run` reads it. Beside ``record.h5`` the run folder gets:

- ``summary.json``: ``designs``, ``acceptable``, ``pareto`` (under the study's stability
  convention), the same counts under each stability convention (``by_convention``), the
  grid and the wall time;
- ``pareto.csv``: the Pareto set (non-dominated acceptable designs) in report units;
- ``conventions.csv``: per case, acceptable and Pareto-optimal under each stability
  convention, and why not under the other one;
- ``acceptable_panels.png`` and ``pareto_panels.png``: the thesis's views, every acceptable
  design in four panels coloured by acceleration, and the Pareto-optimal ones alone.

Both stability conventions (:data:`fowt_mdo.physics.hydrostatics.CONVENTIONS`) come out of one
evaluation: after each model run the criteria component alone is run again under the other
convention (only the C55 used by the two stability constraints differs), then restored.
The record holds the study's own convention.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd

from fowt_mdo.constants import TONNE, G
from fowt_mdo.optimise.pareto import ParetoArchive
from fowt_mdo.physics.hydrostatics import CONVENTIONS
from fowt_mdo.study.evaluate import BATCH_SIZE
from fowt_mdo.study.grid import N_VOLUMES, thesis_grid

logger = logging.getLogger(__name__)

RECORD = "record.h5"
SUMMARY = "summary.json"


def convention_of(study) -> str:
    """The study's stability convention (its criteria's, else its physics preset's)."""
    return study.physics_choices()["stability_convention"]


def sweep_problem(study, grid: pd.DataFrame, *, batch_size: int = BATCH_SIZE):
    """The study's model under a :class:`SweepDriver` holding ``grid`` (not run, set up).

    Parameters
    ----------
    study : fowt_mdo.study.spec.Study
        The problem (class, depth, sea state, criteria, model options).
    grid : pandas.DataFrame
        Designs: columns ``radius_m``, ``draft_m``, ``line_tension_t``.
    batch_size : int
        Designs per model run.

    Returns
    -------
    openmdao.api.Problem
    """
    from fowt_mdo.optimise import mpi as driver_mpi
    from fowt_mdo.optimise.sweep import SweepDriver

    nb = max(4, min(int(batch_size), len(grid)))
    # Study.build gives each of N MPI ranks a model of a population's N-th share; a sweep's
    # rank evaluates whole batches (SweepDriver under MPI), so ask for N batches' worth
    prob = study.replace(pop_size=nb * driver_mpi.world_size(), batch=True).build()
    prob.driver = SweepDriver(num_designs=nb, description=f"full-factorial sweep of "
                              f"{len(grid)} designs ({study.mooring})")
    prob.driver.set_designs({"radius": grid["radius_m"].to_numpy(float),
                             "draft": grid["draft_m"].to_numpy(float),
                             "line_tension": grid["line_tension_t"].to_numpy(float) * TONNE * G})
    return prob


class ConventionTap:
    """Acceptability of every evaluated design under another stability convention.

    A run listener of :class:`SweepDriver`: runs the model's ``merit`` component again
    with ``stability_convention`` switched, keeps margins-based acceptability and reasons,
    and restores the component; returns them too, so that a run made on another MPI rank
    brings them to rank 0's tap (:meth:`absorb`).
    """

    key = "convention_tap"

    def __init__(self, prob, convention: str):
        self.prob, self.convention = prob, convention
        # compact per case (a 10^6-design sweep: ~13 bytes a case): case ids, acceptability
        # and the code of the reason in the table of distinct reasons
        self.case_ids, self.acceptable, self.codes = [], [], []
        self.reasons = {}

    def absorb(self, run) -> None:
        """Take what the tap of the rank that made ``run`` found for its designs."""
        value = run.extras.get(self.key)
        if value is not None:
            self._add(run.ids, *value)

    def _add(self, case_ids, acceptable, reasons) -> None:
        self.case_ids.append(np.asarray(case_ids, np.int64).ravel())
        self.acceptable.append(np.asarray(acceptable, bool).ravel())
        self.codes.append(np.array([self.reasons.setdefault(r, len(self.reasons))
                                    for r in reasons], np.int32))

    def __call__(self, case_ids):
        from fowt_mdo.study.spec import FLAGS, MARGINS, classify

        merit = self.prob.model.merit
        own = merit.options["stability_convention"]
        n = len(case_ids)
        merit.options["stability_convention"] = self.convention
        try:
            merit.run_solve_nonlinear()
            values = {MARGINS: self.prob.get_val(MARGINS)[:n].copy(),
                      FLAGS: self.prob.get_val(FLAGS)[:n].copy()}
        finally:
            merit.options["stability_convention"] = own
            merit.run_solve_nonlinear()
        ok, reasons = classify(values)
        value = ([bool(v) for v in ok], list(reasons))
        self._add(case_ids, *value)
        return value

    def table(self) -> pd.DataFrame:
        """``case_id`` index; ``acceptable`` and ``reason`` under :attr:`convention`."""
        def joined(parts, dtype):
            return np.concatenate(parts) if parts else np.zeros(0, dtype)

        text = np.array(list(self.reasons), dtype=object)
        codes = joined(self.codes, np.int32)
        return pd.DataFrame({"acceptable": joined(self.acceptable, bool),
                             "reason": text[codes] if len(text) else np.zeros(0, object)},
                            index=pd.Index(joined(self.case_ids, np.int64), name="case_id"))


def evaluate_grid(study, grid, record, *, batch_size=BATCH_SIZE, listener=None) -> pd.DataFrame:
    """Run the sweep of ``grid`` into ``record``; return the other convention's table.

    Parameters
    ----------
    study : fowt_mdo.study.spec.Study
    grid : pandas.DataFrame
        As for :func:`sweep_problem`.
    record : pathlib.Path
        Record file to write (must not exist).
    batch_size : int
        Designs per model run.
    listener : callable, optional
        ``listener(report)`` after every batch (progress).

    Returns
    -------
    pandas.DataFrame
        :meth:`ConventionTap.table` of the other stability convention.
    """
    prob, tap = _set_up(study, grid, batch_size, study.recorder(record))
    if listener is not None:
        prob.driver.add_generation_listener(listener)
    run_driver_quietly(prob)
    return tap.table()


def _set_up(study, grid, batch_size, recorder=None):
    """The sweep's problem, set up, with its :class:`ConventionTap` (and ``recorder``)."""
    prob = sweep_problem(study, grid, batch_size=batch_size)
    if recorder is not None:
        prob.driver.add_recorder(recorder)
    prob.setup()
    study.set_fixed_inputs(prob)
    other = next(c for c in CONVENTIONS if c != convention_of(study))
    tap = ConventionTap(prob, other)
    prob.driver.add_run_listener(tap)
    return prob, tap


def serve_sweep(study, *, radii=None, n_volumes: int = N_VOLUMES,
                batch_size: int = BATCH_SIZE) -> None:
    """A worker rank's part of ``mpirun -n N run_problem X --sweep``: the problem of rank
    0's :func:`run_sweep` (same grid, same batch size), no recorder, evaluating the batches
    rank 0 hands out (:class:`SweepDriver` under MPI) until it says stop; writes nothing."""
    grid, batch_size = sweep_grid(study, radii=radii, n_volumes=n_volumes, batch_size=batch_size)
    prob, _ = _set_up(study, grid, batch_size)
    run_driver_quietly(prob)


def sweep_grid(study, *, radii=None, n_volumes: int = N_VOLUMES, batch_size: int = BATCH_SIZE):
    """The thesis grid of ``study`` and the batch size rounded down to whole hulls (a
    multiple of the class's pretension levels, whose levels then share one hydrodynamic
    solve): ``(grid, batch_size)``."""
    grid = thesis_grid(study.mooring, water_depth=study.water_depth, hs=study.hs, radii=radii,
                       n_volumes=n_volumes)
    levels = int(grid["level"].nunique())
    if batch_size >= levels:
        batch_size = levels * (batch_size // levels)
    return grid, batch_size


def run_driver_quietly(prob) -> None:
    """``prob.run_driver()``, then ``prob.cleanup()`` whatever happened."""
    try:
        prob.run_driver()
    finally:
        prob.cleanup()


def run_sweep(study, run_dir, *, radii=None, n_volumes: int = N_VOLUMES,
              batch_size: int = BATCH_SIZE, listener=None) -> dict:
    """Sweep the thesis grid of ``study`` into ``run_dir``; write record, tables, plots.

    Parameters
    ----------
    study : fowt_mdo.study.spec.Study
        The problem script's study (class, depth, sea state, criteria).
    run_dir : str or pathlib.Path
        Run folder (created); must not hold a record yet.
    radii, n_volumes :
        Restrict the grid (:func:`fowt_mdo.study.grid.thesis_hulls`); default the thesis's.
    batch_size : int
        Designs per model run, rounded down to whole hulls (a multiple of the class's
        pretension levels), whose levels then share one hydrodynamic solve.
    listener : callable, optional
        ``listener(report)`` after every batch (progress).

    Returns
    -------
    dict
        The summary written to ``summary.json``.
    """
    run_dir = Path(run_dir)
    record = run_dir / RECORD
    if record.exists():
        raise FileExistsError(f"{record} already holds a run; choose another run folder")
    run_dir.mkdir(parents=True, exist_ok=True)
    grid, batch_size = sweep_grid(study, radii=radii, n_volumes=n_volumes, batch_size=batch_size)
    levels = int(grid["level"].nunique())
    t0 = time.perf_counter()
    other = evaluate_grid(study, grid, record, batch_size=batch_size, listener=listener)
    seconds = time.perf_counter() - t0
    grid_info = {"radii": "thesis (37)" if radii is None else [float(r) for r in radii],
                 "n_volumes": int(n_volumes), "levels": levels, "batch_size": int(batch_size)}
    return write_outputs(study, run_dir, other, grid=grid_info, seconds=seconds)


def by_convention(cases: pd.DataFrame, other: pd.DataFrame, study, fronts: dict) -> pd.DataFrame:
    """Per case of ``cases``: acceptable and Pareto-optimal under each stability convention.

    Parameters
    ----------
    cases : pandas.DataFrame
        Cases of the sweep's record (the study's convention): all, or a slice of them
        (:func:`fowt_mdo.recorders.iter_cases`).
    other : pandas.DataFrame
        :meth:`ConventionTap.table` of the other convention.
    study : fowt_mdo.study.spec.Study
    fronts : dict
        Convention -> case ids of the acceptable non-dominated designs of the whole sweep
        under it (:func:`_fronts`).

    Returns
    -------
    pandas.DataFrame
        ``case_id`` index; ``acceptable_<c>``, ``pareto_<c>`` for both conventions and
        ``reason_<other>``.
    """
    own = convention_of(study)
    alt = next(c for c in CONVENTIONS if c != own)
    other = other.reindex(cases.index)
    out = pd.DataFrame(index=cases.index)
    out[f"acceptable_{own}"] = cases["acceptable"].to_numpy(bool)
    out[f"acceptable_{alt}"] = other["acceptable"].fillna(False).to_numpy(bool)
    for c in (own, alt):
        out[f"pareto_{c}"] = np.isin(cases.index.to_numpy(), fronts[c])
    out[f"reason_{alt}"] = other["reason"].fillna("model run failed").to_numpy(object)
    return out[[f"{k}_{c}" for c in CONVENTIONS for k in ("acceptable", "pareto")]
               + [f"reason_{alt}"]]


def _fronts(record, other: pd.DataFrame, study) -> tuple:
    """One pass over the record's slices: ``{convention: front case ids}`` (incremental
    archives, :class:`fowt_mdo.optimise.pareto.ParetoArchive`), the designs and acceptable
    counts per convention, and the acceptable designs' report table (for the panels)."""
    from fowt_mdo.recorders import iter_cases
    from fowt_mdo.study.report import report_table
    from fowt_mdo.study.spec import OBJECTIVES

    columns = [name.split(".")[-1] for name in OBJECTIVES]
    own = convention_of(study)
    archives = {c: ParetoArchive(len(columns)) for c in CONVENTIONS}
    n, tables = 0, []
    for part in iter_cases(record):
        n += len(part)
        f = part[columns].to_numpy(float)
        ok = {own: part["acceptable"].to_numpy(bool)}
        ok.update({c: other["acceptable"].reindex(part.index).fillna(False).to_numpy(bool)
                   for c in CONVENTIONS if c != own})
        for c in CONVENTIONS:
            archives[c].add(part.index.to_numpy(), f, ok[c])
        tables.append(report_table(part[part["acceptable"]]))
    fronts = {c: a.ids for c, a in archives.items()}
    counts = {c: {"acceptable": a.n_acceptable, "pareto": len(a.ids)} for c, a in archives.items()}
    return fronts, n, counts, pd.concat(tables)


def write_outputs(study, run_dir, other, *, grid=None, seconds=float("nan")) -> dict:
    """Summary, tables and plots of a recorded sweep in ``run_dir``; return the summary.

    The record is read slice by slice (:func:`fowt_mdo.recorders.iter_cases`), twice: the
    Pareto sets of both conventions by incremental archives, then ``conventions.csv``
    written slice by slice; what is held whole is the Pareto set, the acceptable designs'
    report table (for the panels) and the other convention's compact table, not every
    case's outputs (a 10^6-design sweep: ``benchmarks/bench_sweep_scale.py``).
    """
    from fowt_mdo.recorders import iter_cases, read_run
    from fowt_mdo.study.report import plot_panels, report_table

    run_dir = Path(run_dir)
    record = run_dir / RECORD
    run = read_run(record, cases=False)
    fronts, n_designs, counts, acceptable = _fronts(record, other, study)
    with open(run_dir / "conventions.csv", "w", newline="") as out:
        for i, part in enumerate(iter_cases(record)):
            by_convention(part, other, study, fronts).to_csv(out, header=i == 0)
    own = convention_of(study)
    if set(run.pareto.index) != set(fronts[own].tolist()):
        logger.warning("%s: the record's Pareto set differs from the recomputed one", study.name)
    report_table(run.pareto).to_csv(run_dir / "pareto.csv")
    title = f"{study.name}: sweep"
    plot_panels(acceptable, run_dir / "acceptable_panels.png", title=f"{title}, acceptable")
    plot_panels(report_table(run.pareto), run_dir / "pareto_panels.png",
                title=f"{title}, Pareto-optimal")
    summary = {
        "problem": study.name, "mooring": study.mooring, "water_depth_m": study.water_depth,
        "hs_m": study.hs, "stability_convention": own, "designs": int(n_designs),
        "acceptable": counts[own]["acceptable"], "pareto": int(len(run.pareto)),
        "by_convention": {c: counts[c] for c in CONVENTIONS},
        "grid": grid or {}, "seconds": round(float(seconds), 2), "record": RECORD,
    }
    (run_dir / SUMMARY).write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def reason_tally(reasons) -> pd.Series:
    """How often each failure reason occurs among ``reasons`` ('; '-separated strings).

    Returns
    -------
    pandas.Series
        Count per reason, most frequent first ('' entries, acceptable designs, skipped).
    """
    parts = [p for text in reasons if text for p in str(text).split("; ") if p]
    return pd.Series(parts, dtype=object).value_counts() if parts else pd.Series(dtype=int)


def summary_line(summary: dict) -> str:
    """One line of a sweep summary, for the terminal."""
    alt = {c: v for c, v in summary["by_convention"].items()
           if c != summary["stability_convention"]}
    text = ", ".join(f"{v['acceptable']} acceptable / {v['pareto']} Pareto under the {c} "
                     "convention" for c, v in alt.items())
    return (f"{summary['problem']} sweep: {summary['designs']} designs, "
            f"{summary['acceptable']} acceptable, {summary['pareto']} on the Pareto front "
            f"({summary['stability_convention']} convention; {text}) in "
            f"{summary['seconds']:.0f} s")
