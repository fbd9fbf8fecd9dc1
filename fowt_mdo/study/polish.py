"""``run_problem X --polish``: the epsilon-constraint refinement of a recorded Pareto set.

Each design of the record's Pareto set starts SLSQP (:func:`fowt_mdo.study.gradient.refine`)
on its own epsilon-constraint problem: the least nacelle acceleration with every constraint
and its own displacement and largest tension as the bounds. What SLSQP ends on is kept when
it is acceptable, within both bounds and lower in acceleration, and so dominates the design
it started from; otherwise the design stays as it was. The polished front is the set of
those designs, one per recorded front design (not its union with the old front), so its
hypervolume (:func:`fowt_mdo.optimise.pareto.hypervolume`) is at least the old one's.

Decisions:

- Recorded in the run's own ``record.h5``, in the group ``/polish`` (one row per front
  design: its ``case_id``, the design SLSQP ended on, its objectives and checks), written
  through :func:`fowt_mdo.recorders.write_group` after every design: journaled in place
  (its cost what it writes), so a killed polish leaves the record as it was before that
  design or with it whole, and the next
  ``--polish`` skips the designs the group holds (it resumes). The NSGA-II core of the
  record is never touched; a resumed NSGA-II run carries the group along.
- A design whose SLSQP does not converge is still kept if it is acceptable, within the
  bounds and better: it is a real evaluation of the model; ``converged`` says which.
- ``pareto.csv`` holds both fronts, the column ``front`` saying which (``nsga2`` before,
  ``polished`` after; ``moved`` where the polish changed the design), and the PNG views
  show the polished front over the NSGA-II front (open red circles).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from fowt_mdo.study.console import UsageError

logger = logging.getLogger(__name__)
GROUP = "polish"
#: the per-design columns of ``/polish``
DESIGN = ("radius", "draft", "line_tension")
OBJECTIVES = ("nacelle_rms_acc", "displacement", "max_tension")
CHECKS = ("converged", "acceptable", "within")
COUNTS = ("gradients", "evaluations", "seconds")


def polish(study, run_dir=None, *, limit: int | None = None, fsync: bool = True) -> int:
    """Polish the Pareto set recorded in ``run_dir`` (default ``runs/<name>/``), resuming a
    polish that was stopped; ``limit``: at most this many designs more (None: all).
    Writes ``pareto.csv`` and the plots, prints the hypervolumes; returns the exit code."""
    from fowt_mdo.optimise.pareto import hypervolume
    from fowt_mdo.recorders import RecordError, read_group
    from fowt_mdo.study.run import RECORD, locked_and_logged, prepare_folder

    run_dir = Path("runs") / study.name if run_dir is None else Path(run_dir)
    record = run_dir / RECORD
    if not record.is_file():
        raise UsageError(f"--polish: {run_dir} holds no record to polish; run the problem "
                         "first, or give the right --run-dir")
    try:
        prepare_folder(run_dir)
        with locked_and_logged(run_dir):  # no NSGA-II run may be writing the record meanwhile
            run = _checked_run(study, record)
            front = run.pareto
            if front.empty:
                raise UsageError(f"--polish: {record} has no acceptable design on its Pareto "
                                 "set: nothing to polish")
            rows = _rows(read_group(record, GROUP), front.index)
            _refine_front(study, record, front, rows, limit, fsync)
            after = polished_front(front, rows)
            hv = {"nsga2": hypervolume(_report(front)), "polished": hypervolume(_report(after))}
            _write_report(study, run, front, after, run_dir)
    except RecordError as err:
        raise UsageError(f"--polish: {err}") from None
    except OSError as err:
        raise UsageError(f"--polish: cannot write in {run_dir} ({err.strerror or err}); the "
                         "designs polished so far are in the record: run --polish again") \
            from None
    done, moved = len(rows), int(after["moved"].sum())
    print(f"{study.name}: {done} of {len(front)} front designs polished, {moved} improved; "
          f"hypervolume {hv['nsga2']:.6f} -> {hv['polished']:.6f} "
          f"({100.0 * (hv['polished'] / hv['nsga2'] - 1.0):+.3f} %)"
          if hv["nsga2"] > 0 else f"{study.name}: {done} of {len(front)} polished")
    print(f"record (/{GROUP}), pareto.csv (column 'front') and plots in {run_dir}")
    return 0


def _checked_run(study, record):
    """The record, refused in one line if it is another problem's."""
    from fowt_mdo.recorders import RecordError, check_same_problem, read_run
    from fowt_mdo.study.spec import NOT_IDENTIFYING, current_specification

    try:
        check_same_problem(record, study.name, study.to_dict(), ignore=NOT_IDENTIFYING,
                           normalise=current_specification)
    except RecordError as err:
        raise UsageError(f"--polish: {err}") from None
    return read_run(record)


def _rows(group, front_ids) -> dict:
    """``{case_id: row}`` of the designs ``/polish`` holds that are on the front."""
    if group is None:
        return {}
    arrays = group["arrays"]
    ids = np.asarray(arrays.get("case_id", []), int)
    keep = set(int(i) for i in front_ids)
    return {int(cid): {k: arrays[k][j].item() for k in arrays if k != "case_id"}
            for j, cid in enumerate(ids) if int(cid) in keep}


def _refine_front(study, record, front, rows: dict, limit, fsync) -> None:
    """SLSQP from each front design not in ``rows`` yet (adding it there), the group
    rewritten after each."""
    from fowt_mdo.study.gradient import gradient_problem, refine

    todo = [cid for cid in front.index if int(cid) not in rows]
    if limit is not None:
        todo = todo[:limit]
    if not todo:
        logger.info("every front design is polished already: nothing to evaluate")
        return
    logger.info("polishing %d of %d front designs (%d done before)", len(todo), len(front),
                len(rows))
    prob = gradient_problem(study)
    for k, cid in enumerate(todo, start=1):
        design = front.loc[cid]
        out = refine(prob, [design[c] for c in DESIGN],
                     displacement_max=float(design["displacement"]),
                     tension_max=float(design["max_tension"]))
        rows[int(cid)] = out
        _save(record, rows, fsync)
        logger.info("polish %d/%d: case %d  acc %.5f -> %.5f g  %s", k, len(todo), cid,
                    design["nacelle_rms_acc"] / 9.80665, out["nacelle_rms_acc"] / 9.80665,
                    "kept" if _better(design, out) else "not kept")


def _save(record, rows: dict, fsync: bool) -> None:
    from fowt_mdo.recorders import write_group
    from fowt_mdo.study.gradient import INSET

    ids = sorted(rows)
    arrays = {"case_id": np.array(ids, int)}
    for key in DESIGN + OBJECTIVES + CHECKS + COUNTS:
        arrays[key] = np.array([rows[i][key] for i in ids])
    write_group(record, GROUP, arrays, {"method": "SLSQP epsilon-constraint from each front "
                                        "design", "inset": INSET}, fsync=fsync)


def _better(design, out: dict) -> bool:
    """True where SLSQP's design is acceptable, within the bounds and lower in acceleration."""
    return bool(out["acceptable"] and out["within"]
                and out["nacelle_rms_acc"] < design["nacelle_rms_acc"])


def polished_front(front: pd.DataFrame, rows: dict) -> pd.DataFrame:
    """The front after the polish (record columns, SI): each design replaced by SLSQP's
    where that is better (:func:`_better`), ``moved`` saying where."""
    after = front.copy()
    after["moved"] = False
    for cid, out in rows.items():
        if cid in after.index and _better(front.loc[cid], out):
            for key in DESIGN + OBJECTIVES:
                after.loc[cid, key] = out[key]
            after.loc[cid, "moved"] = True
    return after


def _report(cases: pd.DataFrame) -> pd.DataFrame:
    from fowt_mdo.study.report import report_table

    return report_table(cases)


def _write_report(study, run, front, after, run_dir: Path) -> None:
    """``pareto.csv`` with both fronts and the PNG views of the polished one over the old."""
    from fowt_mdo.study.report import VIEWS, _save, front_figures

    table = pd.concat([_report(front).assign(front="nsga2", moved=False),
                       _report(after).assign(front="polished", moved=after["moved"])])
    table.to_csv(run_dir / "pareto.csv")
    before = _report(front)
    figures = front_figures(run.cases, after, title=f"{study.name} (polished)")
    for fname, fig in figures.items():
        ax = fig.axes[0]
        if fname in VIEWS and len(ax.collections) > 1:  # [acceptable designs, front]
            ax.collections[1].set_label("polished front (--polish)")
            x, y = VIEWS[fname]
            ax.scatter(before[x], before[y], s=40, facecolors="none", edgecolors="tab:red",
                       linewidths=0.8, label="NSGA-II front (before --polish)")
            ax.legend(loc="best", fontsize="small")
        _save(fig, run_dir / fname)
