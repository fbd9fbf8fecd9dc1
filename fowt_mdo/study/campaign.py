"""The thesis's whole study in one command: ``run_problem problems/thesis_study.py``.

A :class:`ThesisStudy` runs the ten (class, depth, Hs) cases of Tracy (2007) listed in
``fowt_mdo/data/README.md`` (:data:`CASES`). Per case it runs

- the full-factorial sweep of the thesis's grid (:mod:`fowt_mdo.study.sweep`) into
  ``<run_dir>/<case>/sweep/``, counting acceptable and Pareto designs under both stability
  conventions from one evaluation;
- an NSGA-II run on the continuous design space into ``<run_dir>/<case>/nsga2/``
  (default population 100 x 40 generations, :attr:`ThesisStudy.pop_size`: 4000
  evaluations, fewer than the TLP grid's 5439; 90 s for the whole study), for the
  hypervolume comparison with the sweep;

and once the named thesis designs under both conventions (:mod:`fowt_mdo.study.thesis_comparison`). Then
:func:`fowt_mdo.study.campaign_report.write_report` writes ``report.md``, ``counts.csv`` and the
figures to the run folder.

The cases' names and NSGA-II design spaces are those of ``problems/*.py`` with the
population and generations of the study, and one change (:data:`TENSION_BOUNDS_T`): the
TLP pretension starts at 10 t, not 100 t, so that NSGA-II's design space contains the
sweep's grid (its TLP levels start at 0.1 of the hull's excess buoyancy, 12.9 t per line
for the smallest hull; with the scripts' 100 t NSGA-II cannot reach the grid's low-tension
Pareto designs).

Tasks run on ``workers`` processes (default 2, the cores of the study machine; ``spawn``
start method, one BLAS thread each); the largest first. Progress of the whole study is one
log line (stderr) every few seconds. With ``--resume`` a task whose outputs exist is not
run again (a sweep with its ``summary.json``, an NSGA-II run with a complete record).
"""

from __future__ import annotations

import json
import logging
import os
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

import pandas as pd

from fowt_mdo.study.grid import LEVELS, N_VOLUMES, RADII

logger = logging.getLogger(__name__)

#: the ten cases of the thesis's full-factorial study: (class, depth [m], Hs [m])
CASES = (("tlp", 200.0, 6.0), ("tlp", 200.0, 10.0), ("slack", 200.0, 6.0),
         ("slack", 200.0, 10.0), ("taut", 200.0, 6.0), ("taut", 200.0, 10.0),
         ("tlp", 60.0, 6.0), ("tlp", 60.0, 10.0), ("slack", 60.0, 6.0), ("slack", 60.0, 10.0))
#: pretension bounds of NSGA-II per class [t per line]: problems/*.py's, but TLP from 10 t
#: (not 100 t) so that the design space contains the sweep's grid (TLP levels from 12.9 t)
TENSION_BOUNDS_T = {"tlp": (10.0, 1400.0), "slack": (30.0, 150.0), "taut": (300.0, 1400.0)}
#: seconds between two progress lines
PROGRESS_EVERY = 5.0
_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def case_name(mooring: str, depth: float, hs: float) -> str:
    """Name of a case, as the problem scripts name it: ``tlp_6m``, ``slack_10m_60m``."""
    return f"{mooring}_{hs:g}m" + ("" if depth == 200.0 else f"_{depth:g}m")


@dataclass(frozen=True)
class ThesisStudy:
    """The ten-case study: which cases, NSGA-II settings, grid and processes.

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
        ``(class, depth, Hs)`` of each case (default :data:`CASES`).
    """

    name: str = "thesis_study"
    pop_size: int = 100
    generations: int = 40
    seed: int = 1
    workers: int = 2
    radii: tuple | None = None
    n_volumes: int = N_VOLUMES
    cases: tuple = field(default=CASES)

    def __post_init__(self):
        for key, low in (("pop_size", 4), ("generations", 1), ("workers", 1), ("n_volumes", 1)):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{key}: must be an integer >= {low}, got {value!r}")
        if self.radii is not None:
            object.__setattr__(self, "radii", tuple(float(r) for r in self.radii))
        object.__setattr__(self, "cases", tuple((str(k), float(d), float(h))
                                                for k, d, h in self.cases))

    def case_study(self, mooring: str, depth: float, hs: float):
        """The :class:`fowt_mdo.study.spec.Study` of one case."""
        from fowt_mdo.study.spec import Study

        return Study(case_name(mooring, depth, hs), mooring=mooring, water_depth=depth, hs=hs,
                     line_tension_t=TENSION_BOUNDS_T[mooring], pop_size=self.pop_size,
                     generations=self.generations, seed=self.seed)

    def n_sweep_designs(self, mooring: str) -> int:
        """Designs of one sweep of this study's grid."""
        n_radii = len(RADII) if self.radii is None else len(self.radii)
        return n_radii * self.n_volumes * LEVELS[mooring]

    def tasks(self) -> list:
        """Every task ``(kind, case, units)``, largest first; units = evaluations."""
        out = [("validate", None, 28)]
        for case in self.cases:
            out.append(("sweep", case, self.n_sweep_designs(case[0])))
            out.append(("nsga2", case, self.pop_size * self.generations))
        return sorted(out, key=lambda t: -t[2])


def task_folder(run_dir: Path, kind: str, case) -> Path:
    """Where a task writes: ``<run_dir>/<case>/sweep``, ``.../nsga2`` or ``<run_dir>``."""
    return Path(run_dir) if case is None else Path(run_dir) / case_name(*case) / kind


def task_done(run_dir: Path, kind: str, case) -> bool:
    """True when the task's outputs exist (a resumed study skips it)."""
    folder = task_folder(run_dir, kind, case)
    if kind == "sweep":
        return (folder / "summary.json").is_file()
    if kind == "nsga2":
        from fowt_mdo.recorders import RecordError, read_metadata

        try:
            return read_metadata(folder / "record.h5")["status"] == "complete"
        except RecordError:
            return False
    return (folder / "validation.csv").is_file()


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
    if kind == "validate":
        _validate(folder)
        progress(28)
    elif kind == "sweep":
        _clean(folder, ("record.h5", "record.h5.tmp"))
        from fowt_mdo.study.sweep import run_sweep

        seen = [0]

        def batch(report):
            progress(report.n_eval - seen[0])
            seen[0] = report.n_eval

        run_sweep(plan.case_study(*case), folder, radii=plan.radii, n_volumes=plan.n_volumes,
                  listener=batch)
    else:
        _clean(folder, ("record.h5", "record.h5.tmp"))
        run_nsga(plan.case_study(*case), folder, progress)
    return {"kind": kind, "case": case, "seconds": time.perf_counter() - t0}


def _clean(folder: Path, names) -> None:
    for name in names:
        (folder / name).unlink(missing_ok=True)


def _validate(folder: Path) -> None:
    from fowt_mdo.study import thesis_comparison as validate

    tables = []
    for convention in ("system", "thesis"):
        table = validate.run(convention)
        table.insert(0, "convention", convention)
        tables.append(table)
    folder.mkdir(parents=True, exist_ok=True)
    pd.concat(tables, ignore_index=True).to_csv(folder / "validation.csv", index=False)


def run_nsga(study, folder, progress=None) -> None:
    """NSGA-II on ``study`` into ``folder/record.h5`` (no resume), with its ``pareto.csv``."""
    from fowt_mdo.recorders import read_run
    from fowt_mdo.study.report import report_table
    from fowt_mdo.study.sweep import make_recorder, run_driver_quietly

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    prob = study.build()
    prob.driver.add_recorder(make_recorder(study, folder / "record.h5"))
    prob.setup()
    study.set_fixed_inputs(prob)
    if progress is not None:
        prob.driver.add_generation_listener(lambda report: progress(study.pop_size))
    run_driver_quietly(prob)
    report_table(read_run(folder / "record.h5").pareto).to_csv(folder / "pareto.csv")


def _worker_task(plan, run_dir, kind, case, queue):
    """Entry point of a worker process: a task, progress through ``queue``."""
    return run_task(plan, run_dir, kind, case, progress=lambda n: queue.put(n))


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
                        self.n_tasks, _clock(elapsed), _clock(eta))


def _clock(seconds: float) -> str:
    if seconds != seconds:  # NaN
        return "?"
    seconds = round(seconds)
    return f"{seconds // 3600}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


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
    logger.info("thesis study: %d cases, %d task(s) to run on %d process(es)",
                len(plan.cases), len(todo), min(plan.workers, max(1, len(todo))))
    if plan.workers == 1 or len(todo) <= 1:
        timings = [_inline(plan, run_dir, t, progress) for t in todo]
    else:
        timings = _pooled(plan, run_dir, todo, progress)
    seconds = time.perf_counter() - t0
    path = write_report(plan, run_dir, seconds=seconds, timings=timings)
    info = {"seconds": round(seconds, 1), "tasks": timings, "report": str(path)}
    (run_dir / "timing.json").write_text(json.dumps(info, indent=2, default=str) + "\n")
    return info


def _inline(plan, run_dir, task, progress) -> dict:
    result = run_task(plan, run_dir, task[0], task[1], progress=progress.add)
    progress.tasks_done += 1
    progress.add(0, force=progress.tasks_done == progress.n_tasks)
    return result


def _pooled(plan, run_dir, todo, progress) -> list:
    ctx = get_context("spawn")
    saved = {k: os.environ.get(k) for k in _THREAD_VARS}
    os.environ.update({k: "1" for k in _THREAD_VARS})  # inherited by the workers
    results = []
    try:
        with ctx.Manager() as manager, ProcessPoolExecutor(
                max_workers=plan.workers, mp_context=ctx) as pool:
            queue = manager.Queue()
            pending = {pool.submit(_worker_task, plan, run_dir, t[0], t[1], queue) for t in todo}
            while pending:
                finished, pending = wait(pending, timeout=1.0, return_when=FIRST_COMPLETED)
                _drain(queue, progress)
                for fut in finished:
                    results.append(fut.result())  # a failed task stops the study here
                    progress.tasks_done += 1
                    progress.add(0, force=progress.tasks_done == progress.n_tasks)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return results


def _drain(queue, progress) -> None:
    n = 0
    while not queue.empty():
        n += queue.get_nowait()
    progress.add(n)


def run_cli(plan: ThesisStudy, args) -> int:
    """``run_problem problems/thesis_study.py [options]``: the study, then its report."""
    if args.sweep or args.n2:
        raise ValueError("--sweep and --n2 apply to one problem, not to the thesis study")
    changes = {k: v for k, v in (("pop_size", args.pop_size), ("generations", args.generations),
                                 ("seed", args.seed), ("n_volumes", args.volumes))
               if v is not None}
    if args.radii is not None:
        changes["radii"] = tuple(args.radii)
    import dataclasses

    plan = dataclasses.replace(plan, **changes)
    run_dir = args.run_dir if args.run_dir is not None else Path("runs") / plan.name
    if args.resume and not any(task_folder(run_dir, kind, case).exists()
                               for kind, case, _ in plan.tasks() if case is not None):
        raise ValueError(f"--resume: {run_dir} holds no run of this study to continue; start "
                         "it without --resume, or give the right --run-dir")
    try:
        info = run_study(plan, run_dir, resume=args.resume)
    except FileExistsError as err:
        raise ValueError(str(err)) from None
    from fowt_mdo.study.campaign_report import markdown

    counts = pd.read_csv(Path(run_dir) / "counts.csv").drop(columns="thesis_note")
    print(markdown(counts))
    print(f"thesis study done in {info['seconds']:.0f} s; report.md, counts.csv and figures "
          f"in {run_dir}")
    return 0
