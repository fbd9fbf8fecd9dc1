"""What ``run_problem`` runs in a run folder: an NSGA-II run, a sweep, or the thesis campaign.

:mod:`fowt_mdo.cli` parses the command line and calls one of :func:`optimise`,
:func:`sweep` and :func:`campaign`; each raises :class:`fowt_mdo.study.console.UsageError`
(one line, exit code 2) for what the user can mend, and returns the exit code otherwise.

The NSGA-II run folder (default ``runs/<problem>/``) holds ``record.h5`` (every evaluation
and generation, :mod:`fowt_mdo.recorders`), ``pareto.csv``, the PNG views of the front,
``explorer.html`` (the Pareto explorer, :mod:`fowt_mdo.study.explorer`; a sweep's folder and
the thesis study's have one too, :func:`explorer` rebuilds it),
``run.log`` (debug log, tracebacks of internal errors) and ``.lock`` (one writer at a
time). Decisions:

- An existing record is never overwritten: without ``resume`` the run refuses. ``resume``
  on a folder without a record refuses too (a mistyped folder must not start a new run; a
  run killed before its first generation left none: start it again without it).
- A resumed run may raise ``generations`` (the run continues the same search); any other
  change of the study refuses, as does a record of another problem.
- The problem is set up before the run folder is touched, so ``openmdao n2 PROBLEM.py``
  (which stops at ``final_setup``) leaves no record behind.
- A full disk is a usage error too: the record stays readable up to its last complete
  generation, and the run resumes once there is room.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import tempfile
from pathlib import Path

from fowt_mdo.study import console
from fowt_mdo.study.console import UsageError, clock

logger = logging.getLogger(__name__)
RECORD = "record.h5"


# ---------------------------------------------------------------------- NSGA-II
def optimise(study, run_dir=None, *, resume: bool = False, n2: bool = False,
             trust_record: bool = False) -> int:
    """NSGA-II on ``study`` into ``run_dir`` (default ``runs/<name>/``), then its report;
    ``n2`` writes ``n2.html`` there instead and stops; ``trust_record`` resumes a checkpoint
    not sealed on this machine (:mod:`fowt_mdo.optimise.checkpoint_seal`)."""
    from fowt_mdo.optimise import mpi

    run_dir = Path("runs") / study.name if run_dir is None else Path(run_dir)
    record = run_dir / RECORD
    recorder = study.recorder(record)
    prob = study.setup(recorder=recorder)
    prob.final_setup()  # `openmdao n2 PROBLEM.py` stops here, before any file is touched
    if mpi.is_worker():  # mpirun ranks > 0 evaluate rank 0's designs, write nothing
        prob.run_driver()
        return 0
    if resume and not record.exists():  # before anything is written
        raise UsageError(f"--resume: {run_dir} holds no record to continue; start the run "
                         "without --resume, or give the right --run-dir")
    prepare_folder(run_dir)
    if n2:
        return _write_n2(prob, run_dir)
    with locked_and_logged(run_dir):
        try:
            if _plan(study, resume, prob, recorder, record, trust_record):
                _optimise(prob, record)
            _finish(study, record, run_dir)
        finally:
            _close(prob)
    return 0


def _write_n2(prob, run_dir: Path) -> int:
    import openmdao.api as om

    out = run_dir / "n2.html"
    om.n2(prob, outfile=str(out), show_browser=False, display_in_notebook=False)
    print(f"wrote {out}")
    return 0


def _plan(study, resume: bool, prob, recorder, record: Path, trusted: bool = False) -> bool:
    """Check the record against the run; return True when generations remain to run."""
    from fowt_mdo.recorders import RecordError, check_same_problem, load_checkpoint
    from fowt_mdo.recorders.resume import remove_stale_temp
    from fowt_mdo.study.spec import NOT_IDENTIFYING, current_specification

    remove_stale_temp(record)
    if not record.exists():
        return True
    if not resume:
        raise UsageError(f"{record} already holds a run; continue it with --resume, or "
                         "choose another --run-dir")
    try:
        meta = check_same_problem(record, study.name, study.to_dict(), ignore=NOT_IDENTIFYING,
                                  normalise=current_specification)
        checkpoint = load_checkpoint(record)
    except RecordError as err:
        raise UsageError(str(err)) from None
    done = int(meta["last_generation"])
    if done >= study.generations:
        logger.info("%s already holds %d generations: nothing to evaluate", record, done)
        return False
    from fowt_mdo.optimise import checkpoint_seal

    if not (trusted or checkpoint_seal.is_sealed_here(checkpoint)):
        try:
            checkpoint_seal.unseal(checkpoint)
        except checkpoint_seal.UntrustedCheckpoint as err:
            raise UsageError(f"--resume: {record}: {err}") from None
    recorder.append = True
    prob.driver.resume_from(checkpoint, trusted=trusted)
    return True


def _optimise(prob, record: Path) -> None:
    prob.driver.add_generation_listener(_progress)
    logger.info("NSGA-II: population %d, %d generations, seed %d, %d design(s) per model run",
                *(prob.driver.options[k] for k in ("pop_size", "generations", "seed",
                                                    "num_designs")))
    try:
        prob.run_driver()
    except OSError as err:
        from fowt_mdo.recorders import RecordError, read_metadata

        try:
            kept = f"generation {read_metadata(record)['last_generation']}"
        except RecordError:
            kept = "its last complete generation"
        raise UsageError(f"cannot write the record {record} ({_os_reason(err)}); it stays "
                         f"readable up to {kept}: make room and continue with --resume") \
            from None


def _progress(report) -> None:
    logger.info("generation %d/%d  evaluations %d  acceptable %d  front %d  elapsed %s  ETA %s",
                report.generation, report.n_generations, report.n_eval, report.n_acceptable,
                report.front_size, clock(report.elapsed), clock(report.eta))


def _close(prob) -> None:
    """Shut the recorders down: a generation still being written is finished first."""
    try:
        prob.cleanup()
    except OSError as err:  # reported already if the run failed on it; else say so here
        logger.error("the record could not be completed: %s", err)


def _finish(study, record: Path, run_dir: Path) -> None:
    from fowt_mdo.recorders import read_run
    from fowt_mdo.study.report import format_table, plot_front, report_table

    run = read_run(record)
    table = report_table(run.pareto)
    try:
        table.to_csv(run_dir / "pareto.csv")
        plot_front(run.cases, run.pareto, run_dir, title=study.name)
    except OSError as err:
        raise UsageError(f"cannot write the report in {run_dir} ({_os_reason(err)}); the "
                         f"record {record} is complete") from None
    page = _explorer_step(study, record, run_dir, "continue with --resume to write it")
    print(f"{study.name}: {len(run.cases)} evaluations, {int(run.cases['acceptable'].sum())} "
          f"acceptable, {len(table)} on the Pareto front ({run.metadata['status']})")
    print(format_table(table))
    print(f"record, pareto.csv{page} and plots in {run_dir}")


def _explorer_step(study, record: Path, run_dir: Path, again: str) -> str:
    """The end-of-run step of the Pareto explorer: the front's card data into the record
    (once: a current group is left alone, :mod:`fowt_mdo.study.explorer_data`), then
    ``explorer.html`` (:mod:`fowt_mdo.study.explorer`); call it holding the folder's lock.
    Returns ``", explorer.html"`` for the closing line, or ``""`` when the folder could
    not take it: then a warning says so and how to write it ``again`` (the page is a view of
    the record, which is complete; the run does not fail for want of it)."""
    from fowt_mdo.study.explorer import write_explorer
    from fowt_mdo.study.explorer_data import record_card_data

    try:
        record_card_data(record, study, fsync=True)
        write_explorer(run_dir, title=study.name)
    except OSError as err:
        logger.warning("explorer.html not written in %s (%s); the record %s is complete: once "
                       "there is room, %s", run_dir, _os_reason(err), record, again)
        return ""
    return ", explorer.html"


def _os_reason(err: OSError) -> str:
    """The operating system's words for ``err`` (h5py wraps them in a long message)."""
    match = re.search(r"error message = '([^']+)'", str(err))
    if match:
        return match.group(1)
    if err.errno:
        return os.strerror(err.errno)
    return str(err).splitlines()[0] if str(err) else type(err).__name__


# ---------------------------------------------------------------------- the run folder
def prepare_folder(run_dir: Path) -> None:
    """Create ``run_dir`` and make sure a file can be written there (else a usage error)."""
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=run_dir):
            pass
    except OSError as err:
        raise UsageError(f"run folder {run_dir} is not writable ({err.strerror or err})") \
            from None


@contextlib.contextmanager
def locked_and_logged(run_dir: Path):
    """Hold the run folder's lock (taken: a usage error) and write ``run.log`` meanwhile."""
    from fowt_mdo.recorders import RunLock, RunLockedError

    try:
        lock = RunLock(run_dir).acquire()
    except RunLockedError as err:
        raise UsageError(str(err)) from None
    log = console.attach_log(run_dir)
    try:
        yield
    finally:
        logging.getLogger("fowt_mdo").removeHandler(log)
        log.close()
        lock.release()


# ---------------------------------------------------------------------- sweep
def sweep(study, run_dir=None, *, radii=None, n_volumes=None) -> int:
    """The thesis's full-factorial grid of ``study``'s class, depth and sea state into
    ``run_dir`` (default ``runs/<name>_sweep/``), restricted to ``radii`` and ``n_volumes``
    volumes per radius if given (:func:`fowt_mdo.study.sweep.run_sweep`). Under ``mpirun
    -n N`` the batches spread over the ranks (:class:`fowt_mdo.optimise.sweep.SweepDriver`):
    rank 0 does all of this, the others only evaluate (:func:`fowt_mdo.study.sweep.serve_sweep`)."""
    from fowt_mdo.optimise import mpi
    from fowt_mdo.recorders import read_run
    from fowt_mdo.study.grid import N_VOLUMES
    from fowt_mdo.study.report import format_table, report_table
    from fowt_mdo.study.sweep import RECORD as SWEEP_RECORD
    from fowt_mdo.study.sweep import run_sweep, serve_sweep, summary_line

    n_volumes = N_VOLUMES if n_volumes is None else n_volumes
    if mpi.is_worker():  # mpirun ranks > 0 evaluate rank 0's batches, write nothing
        serve_sweep(study, radii=radii, n_volumes=n_volumes)
        return 0
    run_dir = Path("runs") / f"{study.name}_sweep" if run_dir is None else Path(run_dir)
    try:
        if (run_dir / SWEEP_RECORD).exists():
            raise UsageError(f"{run_dir / SWEEP_RECORD} already holds a sweep; choose another "
                             "--run-dir")
        prepare_folder(run_dir)
        with locked_and_logged(run_dir):
            summary = run_sweep(study, run_dir, radii=radii, listener=_sweep_progress,
                                n_volumes=n_volumes)
            page = _explorer_step(study, run_dir / SWEEP_RECORD, run_dir,
                                  "--sweep --explorer writes the page (without its cards)")
    finally:
        mpi.release_workers()  # a refusal before the sweep ran must not leave them waiting
    print(summary_line(summary))
    print(format_table(report_table(read_run(run_dir / SWEEP_RECORD, cases=False).pareto)))
    print(f"record, summary.json, pareto.csv{page} and plots in {run_dir}")
    return 0


def _sweep_progress(report) -> None:
    logger.info("sweep batch %d/%d  designs %d  acceptable %d  front %d  elapsed %s  ETA %s",
                report.generation, report.n_generations, report.n_eval, report.n_acceptable,
                report.front_size, clock(report.elapsed), clock(report.eta))


# ---------------------------------------------------------------------- the campaign
def campaign(plan, run_dir=None, *, resume: bool = False) -> int:
    """The thesis campaign ``plan`` (:class:`fowt_mdo.study.campaign.ThesisStudy`) into
    ``run_dir`` (default ``runs/<name>/``), then its counts on the terminal."""
    import pandas as pd

    from fowt_mdo.optimise import mpi
    from fowt_mdo.study import campaign_ranks
    from fowt_mdo.study.campaign import run_study, run_task
    from fowt_mdo.study.campaign_cases import task_folder
    from fowt_mdo.study.report import markdown

    if mpi.is_worker():  # mpirun ranks > 0 run the tasks rank 0 hands out, write no report
        return campaign_ranks.serve(plan, run_task)
    run_dir = Path("runs") / plan.name if run_dir is None else Path(run_dir)
    try:
        if resume and not any(task_folder(run_dir, kind, case).exists()
                              for kind, case, _ in plan.tasks() if case is not None):
            raise UsageError(f"--resume: {run_dir} holds no run of this study to continue; "
                             "start it without --resume, or give the right --run-dir")
        info = run_study(plan, run_dir, resume=resume)
    except FileExistsError as err:
        raise UsageError(str(err)) from None
    finally:
        campaign_ranks.release()  # a refusal before the tasks ran must not leave them waiting
    from fowt_mdo.study.explorer import write_study_explorer

    try:
        write_study_explorer(plan, run_dir, record_cards=True)
        page = ", explorer.html"
    except OSError as err:  # a view of the records, which are complete: said, not fatal
        logger.warning("explorer.html not written in %s (%s): once there is room, --resume "
                       "writes it", run_dir, _os_reason(err))
        page = ""
    counts = pd.read_csv(run_dir / "counts.csv").drop(columns="thesis_note")
    print(markdown(counts))
    print(f"thesis study done in {info['seconds']:.0f} s; report.md, counts.csv{page} and "
          f"figures in {run_dir}")
    return 0


# ---------------------------------------------------------------------- --explorer
def explorer(study, run_dir=None, *, sweep: bool = False) -> int:
    """``run_problem X --explorer``: rebuild ``explorer.html`` from the record(s) in
    ``run_dir`` (default the mode's folder: ``runs/<name>/``, with ``sweep``
    ``runs/<name>_sweep/``), evaluating nothing; a folder without a record is a usage error."""
    from fowt_mdo.recorders import RecordError
    from fowt_mdo.study.explorer import write_explorer, write_study_explorer
    from fowt_mdo.study.spec import Study

    name = f"{study.name}_sweep" if sweep else study.name
    run_dir = Path("runs") / name if run_dir is None else Path(run_dir)
    try:
        if isinstance(study, Study):
            if not (run_dir / RECORD).is_file():
                raise UsageError(f"--explorer: {run_dir} holds no record to show; run the problem "
                                 "first, or give the right --run-dir")
            info = write_explorer(run_dir, title=study.name)
        else:
            info = write_study_explorer(study, run_dir)
    except RecordError as err:
        raise UsageError(f"--explorer: {err}") from None
    except OSError as err:
        raise UsageError(f"--explorer: cannot write {run_dir / 'explorer.html'} "
                         f"({_os_reason(err)})") from None
    print(f"wrote {info['path']} ({info['bytes'] / 1e6:.1f} MB: {info['front']} front designs "
          f"of {info['cases']} evaluations, built in {info['seconds']:.1f} s)")
    return 0
