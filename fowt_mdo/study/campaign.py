"""The thesis's whole study in one command: ``run_problem problems/thesis_study.py``.

A :class:`ThesisStudy` runs the ten (class, depth, Hs) cases of Tracy (2007) listed in
``fowt_mdo/data/README.md`` (:data:`fowt_mdo.study.campaign_cases.CASES`) under each
physics of :attr:`ThesisStudy.physics` (default both: ``"thesis"``, Tracy's model, and
``"best"``, the best estimate, :mod:`fowt_mdo.physics.conventions`), so that the report
puts the two side by side. Per case and physics it runs

- the full-factorial sweep of the thesis's grid (:mod:`fowt_mdo.study.sweep`), counting
  acceptable and Pareto designs under both stability conventions from one evaluation;
- an NSGA-II run on the continuous design space (default population 100 x 40 generations,
  :attr:`ThesisStudy.pop_size`: 4000 evaluations, fewer than the TLP grid's 5439), for the
  hypervolume comparison with the sweep;

and per physics the named thesis designs under both conventions
(:mod:`fowt_mdo.study.thesis_comparison`, its physics named explicitly). Then
:func:`fowt_mdo.study.campaign_report.write_report` writes ``report.md``, ``counts.csv``
and the figures to the run folder.

Folder layout (:mod:`fowt_mdo.study.campaign_cases`): the thesis physics keeps the layout
of before the physics switch, ``<case>/sweep/``, ``<case>/nsga2/`` and
``thesis_comparison.csv``; the best estimate goes beside it under ``best/``:
``<case>/best/sweep/``, ``<case>/best/nsga2/`` and ``best/thesis_comparison.csv``. A run
folder of the thesis study made before the switch (the thesis's model) therefore resumes
with only the best estimate's tasks to run.

Under both physics the sweeps' records and the NSGA-II runs use the whole system's
stability convention (:data:`fowt_mdo.study.campaign_cases.FRONT_CONVENTION`, as before
the switch), so the fronts and hypervolumes of the two physics are compared under one
convention; each sweep's counts come under both conventions.

The cases' names and NSGA-II design spaces are those of ``problems/*.py`` with the
population and generations of the study, and one change
(:data:`fowt_mdo.study.campaign_cases.TENSION_BOUNDS_T`): the TLP pretension starts at
10 t, not 100 t, so that NSGA-II's design space contains the sweep's grid (its TLP levels
start at 0.1 of the hull's excess buoyancy, 12.9 t per line for the smallest hull; with the
scripts' 100 t NSGA-II cannot reach the grid's low-tension Pareto designs).

Tasks run on ``workers`` processes (default 2, the cores of the study machine), the largest
first, in the study layer's forked pool (:mod:`fowt_mdo.study.workers`, where the choice of
fork is explained). Progress of the whole study is one log line (stderr) every few
seconds. With ``--resume`` a task whose outputs exist is not run again (a sweep with its
``summary.json``, an NSGA-II run with a complete record, a named-designs table).
"""

from __future__ import annotations

import dataclasses
import json
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from fowt_mdo.study import workers as pool
from fowt_mdo.study.campaign_cases import (
    CASES,
    COMPARISON,
    COMPARISON_CSV,
    FRONT_CONVENTION,
    NSGA2,
    REFERENCE_PHYSICS,
    SWEEP,
    TENSION_BOUNDS_T,
    case_name,
    split_kind,
    task_done,
    task_folder,
    task_kind,
)
from fowt_mdo.study.console import clock
from fowt_mdo.study.grid import LEVELS, N_VOLUMES, RADII

logger = logging.getLogger(__name__)

#: seconds between two progress lines
PROGRESS_EVERY = 5.0
#: evaluations of a comparison task (one physics): 7 named designs x 2 sea states x 2
#: conventions
COMPARISON_UNITS = 28
#: the physics of a study unless it says otherwise: both, side by side
PHYSICS = ("thesis", "best")


@dataclass(frozen=True)
class ThesisStudy:
    """The ten-case study: which cases and physics, NSGA-II settings, grid and processes.

    Parameters
    ----------
    name : str
        Names the run folder ``runs/<name>/``.
    pop_size, generations, seed : int
        NSGA-II settings of every case.
    workers : int
        Processes evaluating the tasks (1: all in this process).
    radii : tuple of float, optional
        Restrict the sweeps to these radii (default the thesis's 37); quick looks, tests.
    n_volumes : int
        Volumes per radius of the sweeps (thesis: 21).
    cases : tuple
        ``(class, depth, Hs)`` of each case (default
        :data:`fowt_mdo.study.campaign_cases.CASES`).
    physics : tuple of str
        The physics every case runs under (:data:`fowt_mdo.physics.conventions.PHYSICS`),
        default both, ``("thesis", "best")``; one alone for a quick look or a test.
    physics_options : dict
        Overrides of the best estimate's choices (``Study.physics_options``, e.g.
        ``{"wall_wave": "incident"}`` for a faster run); the thesis physics takes none (it
        is Tracy's model, its numbers those of before the physics switch).
    """

    name: str = "thesis_study"
    pop_size: int = 100
    generations: int = 40
    seed: int = 1
    workers: int = 2
    radii: tuple | None = None
    n_volumes: int = N_VOLUMES
    cases: tuple = field(default=CASES)
    physics: tuple = PHYSICS
    physics_options: dict = field(default_factory=dict)

    def __post_init__(self):
        for key, low in (("pop_size", 4), ("generations", 1), ("workers", 1), ("n_volumes", 1)):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{key}: must be an integer >= {low}, got {value!r}")
        if self.radii is not None:
            object.__setattr__(self, "radii", tuple(float(r) for r in self.radii))
        object.__setattr__(self, "cases", tuple((str(k), float(d), float(h))
                                                for k, d, h in self.cases))
        _check_physics(self)

    def replace(self, **changes) -> ThesisStudy:
        """A copy with some fields changed (checked again); ``None`` values are ignored."""
        return dataclasses.replace(self, **{k: v for k, v in changes.items() if v is not None})

    def case_study(self, mooring: str, depth: float, hs: float,
                   physics: str = REFERENCE_PHYSICS):
        """The :class:`fowt_mdo.study.spec.Study` of one case under ``physics`` (its record
        and NSGA-II under :data:`~fowt_mdo.study.campaign_cases.FRONT_CONVENTION`)."""
        from fowt_mdo.study.spec import Study

        return Study(case_name(mooring, depth, hs), mooring=mooring, water_depth=depth, hs=hs,
                     line_tension_t=TENSION_BOUNDS_T[mooring], pop_size=self.pop_size,
                     generations=self.generations, seed=self.seed, physics=physics,
                     physics_options=self.options_of(physics),
                     criteria={"stability_convention": FRONT_CONVENTION})

    def options_of(self, physics: str) -> dict:
        """The physics overrides of ``physics`` (none for the thesis physics)."""
        return {} if physics == REFERENCE_PHYSICS else dict(self.physics_options)

    def n_sweep_designs(self, mooring: str) -> int:
        """Designs of one sweep of this study's grid."""
        n_radii = len(RADII) if self.radii is None else len(self.radii)
        return n_radii * self.n_volumes * LEVELS[mooring]

    def tasks(self) -> list:
        """Every task ``(kind, case, units)``, largest first; units = evaluations; the kind
        names the physics (:func:`fowt_mdo.study.campaign_cases.task_kind`). Among tasks of
        equal size the best estimate's, the slower, come first."""
        out = []
        for physics in sorted(self.physics, key=lambda p: p == REFERENCE_PHYSICS):
            out.append((task_kind(COMPARISON, physics), None, COMPARISON_UNITS))
            for case in self.cases:
                out.append((task_kind(SWEEP, physics), case, self.n_sweep_designs(case[0])))
                out.append((task_kind(NSGA2, physics), case, self.pop_size * self.generations))
        return sorted(out, key=lambda t: -t[2])


def _check_physics(plan: ThesisStudy) -> None:
    """``physics``: a non-empty tuple of distinct known physics; ``physics_options``: valid
    overrides (checked by :func:`fowt_mdo.physics.conventions.resolve`)."""
    from fowt_mdo.physics import conventions

    physics = (plan.physics,) if isinstance(plan.physics, str) else tuple(plan.physics)
    if not physics or len(set(physics)) != len(physics) or not set(physics) <= set(
            conventions.PHYSICS):
        raise ValueError(f"physics: must be distinct names among {', '.join(conventions.PHYSICS)},"
                         f" got {plan.physics!r}")
    if not isinstance(plan.physics_options, dict) or "stability_convention" in plan.physics_options:
        raise ValueError("physics_options: must be a dict of physics choices (the stability "
                         f"convention is the campaign's), got {plan.physics_options!r}")
    try:
        conventions.resolve("best", **plan.physics_options)
    except ValueError as err:
        raise ValueError(f"physics_options: {err}") from None
    object.__setattr__(plan, "physics", physics)


# ---------------------------------------------------------------------- tasks
def run_task(plan: ThesisStudy, run_dir, kind: str, case, progress=None) -> dict:
    """Run one task of ``plan`` into ``run_dir``; ``progress(n)`` counts evaluations done.

    Returns
    -------
    dict
        ``kind``, ``case``, ``seconds``.
    """
    progress = progress or (lambda n: None)
    t0 = time.perf_counter()
    folder = task_folder(run_dir, kind, case)
    base, physics = split_kind(kind)
    if base == COMPARISON:
        compare_named_designs(folder, physics, plan.options_of(physics))
        progress(COMPARISON_UNITS)
    elif base == SWEEP:
        _clean(folder, ("record.h5", "record.h5.tmp"))
        from fowt_mdo.study.sweep import run_sweep

        seen = [0]

        def batch(report):
            progress(report.n_eval - seen[0])
            seen[0] = report.n_eval

        run_sweep(plan.case_study(*case, physics), folder, radii=plan.radii,
                  n_volumes=plan.n_volumes, listener=batch)
    else:
        _clean(folder, ("record.h5", "record.h5.tmp"))
        run_nsga(plan.case_study(*case, physics), folder, progress)
    return {"kind": kind, "case": case, "seconds": time.perf_counter() - t0}


def _clean(folder: Path, names) -> None:
    for name in names:
        (folder / name).unlink(missing_ok=True)


def compare_named_designs(folder: Path, physics: str = REFERENCE_PHYSICS,
                          options: dict | None = None) -> None:
    """The named thesis designs beside ours under ``physics`` (with ``options``, its
    overrides) and both stability conventions, written to ``folder/thesis_comparison.csv``
    (:func:`fowt_mdo.study.thesis_comparison.run`)."""
    from fowt_mdo.study import thesis_comparison

    tables = []
    for convention in ("system", "thesis"):
        table = thesis_comparison.run(convention, physics=physics, **(options or {}))
        table.insert(0, "convention", convention)
        tables.append(table)
    folder.mkdir(parents=True, exist_ok=True)
    pd.concat(tables, ignore_index=True).to_csv(folder / COMPARISON_CSV, index=False)


def run_nsga(study, folder, progress=None) -> None:
    """NSGA-II on ``study`` into ``folder/record.h5`` (no resume), with its ``pareto.csv``."""
    from fowt_mdo.recorders import read_run
    from fowt_mdo.study.report import report_table
    from fowt_mdo.study.sweep import run_driver_quietly

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    prob = study.setup(recorder=study.recorder(folder / "record.h5"))
    if progress is not None:
        prob.driver.add_generation_listener(lambda report: progress(study.pop_size))
    run_driver_quietly(prob)
    report_table(read_run(folder / "record.h5").pareto).to_csv(folder / "pareto.csv")


# ---------------------------------------------------------------------- the study
class _Progress:
    """One progress line for the whole study, at most every PROGRESS_EVERY seconds."""

    def __init__(self, total: int, n_tasks: int):
        self.total, self.n_tasks = max(1, total), n_tasks
        self.done, self.tasks_done = 0, 0
        self.t0 = self.last = time.perf_counter()

    def add(self, n: int, *, force: bool = False) -> None:
        self.done += n
        now = time.perf_counter()
        if force or now - self.last >= PROGRESS_EVERY:
            self.last = now
            frac = min(1.0, self.done / self.total)
            elapsed = now - self.t0
            eta = elapsed / frac - elapsed if frac > 0 else float("nan")
            logger.info("thesis study %3.0f%%  evaluations %d/%d  tasks %d/%d  elapsed %s  "
                        "ETA %s", 100 * frac, self.done, self.total, self.tasks_done,
                        self.n_tasks, clock(elapsed), clock(eta))

    def task_done(self) -> None:
        self.tasks_done += 1
        self.add(0, force=self.tasks_done == self.n_tasks)


def run_study(plan: ThesisStudy, run_dir, *, resume: bool = False) -> dict:
    """Run every task of ``plan`` into ``run_dir``, then write the report.

    Parameters
    ----------
    plan : ThesisStudy
    run_dir : str or pathlib.Path
        The study's run folder.
    resume : bool
        Skip the tasks whose outputs exist; without it the folder must not hold any.

    Returns
    -------
    dict
        ``seconds`` (wall time), ``tasks`` (per-task times) and ``report`` (path).
    """
    from fowt_mdo.study.campaign_report import write_report

    run_dir = Path(run_dir)
    tasks = plan.tasks()
    done = [t for t in tasks if task_done(run_dir, t[0], t[1])]
    if done and not resume:
        raise FileExistsError(f"{run_dir} already holds results of this study; continue it "
                              "with --resume, or choose another --run-dir")
    todo = [t for t in tasks if t not in done]
    run_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    progress = _Progress(sum(t[2] for t in todo), len(todo))
    logger.info("thesis study: %d cases under %s physics, %d task(s) to run on %s",
                len(plan.cases), " and ".join(plan.physics), len(todo), _where(plan, todo))
    timings = _run_tasks(plan, run_dir, todo, progress)
    seconds = time.perf_counter() - t0
    path = write_report(plan, run_dir, seconds=seconds, timings=timings)
    info = {"seconds": round(seconds, 1), "tasks": timings, "report": str(path)}
    (run_dir / "timing.json").write_text(json.dumps(info, indent=2, default=str) + "\n")
    return info


def _where(plan: ThesisStudy, todo: list) -> str:
    """What the tasks run on, for the log: processes, or MPI ranks."""
    from fowt_mdo.optimise import mpi

    if mpi.world_size() > 1:
        return f"{mpi.world_size()} MPI ranks"
    return f"{min(plan.workers, max(1, len(todo)))} process(es)"


def _run_tasks(plan: ThesisStudy, run_dir: Path, todo: list, progress: _Progress) -> list:
    """Every task of ``todo``: here one after the other, on ``plan.workers`` processes, or
    under ``mpirun -n N`` over the N ranks (:mod:`fowt_mdo.study.campaign_ranks`); a failed
    task stops the study (the tasks not started yet are cancelled)."""
    from fowt_mdo.optimise import mpi

    if mpi.world_size() > 1:
        from fowt_mdo.study import campaign_ranks

        return campaign_ranks.run_tasks(plan, run_dir, todo, progress, run_task)
    timings = []
    if plan.workers == 1 or len(todo) <= 1:
        for kind, case, _ in todo:
            timings.append(run_task(plan, run_dir, kind, case, progress=progress.add))
            progress.task_done()
        return timings
    from fowt_mdo.study.model import load_compiled_kernels

    load_compiled_kernels()  # once, here: the forked workers inherit the loaded kernels
    jobs = [(plan, run_dir, kind, case, pool.tell) for kind, case, _ in todo]
    for result in pool.as_done(run_task, jobs, plan.workers, progress=progress.add):
        timings.append(result)
        progress.task_done()
    return timings
