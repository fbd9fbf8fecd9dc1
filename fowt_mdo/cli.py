"""``run_problem PROBLEM.py``: run a problem script's study with NSGA-II, record, report.

::

    run_problem PROBLEM.py [--run-dir DIR] [--pop-size N] [--generations N] [--seed S]
                           [--resume] [--n2]
    run_problem PROBLEM.py --sweep [--radii R,R,...] [--volumes N] [--run-dir DIR]
    run_problem problems/thesis_study.py [--run-dir DIR] [--resume] [...]

``--sweep`` evaluates the thesis's full-factorial grid of the problem's class, depth and
sea state instead of running NSGA-II (:mod:`fowt_mdo.study.sweep`; default folder
``runs/<problem>_sweep/``); ``--radii`` and ``--volumes`` restrict the grid (quick looks,
tests). A script defining a :class:`fowt_mdo.study.campaign.ThesisStudy` runs the thesis's
ten cases and writes the study report (:mod:`fowt_mdo.study.campaign`).

The run folder (default ``runs/<problem>/``) holds ``record.h5`` (every evaluation and
generation, :mod:`fowt_mdo.recorders`), ``pareto.csv``, the PNG views of the front,
``run.log`` (debug log, tracebacks of internal errors) and ``.lock`` (one writer at a time).

Decisions:

- An existing record is never overwritten: without ``--resume`` the run refuses (use
  ``--resume`` to continue it, ``--run-dir`` for a new one). ``--resume`` on a folder
  without a record is a usage error (a mistyped folder must not start a new run; a run
  killed before its first generation left none: start it again without ``--resume``).
- ``--resume`` may raise ``--generations`` (the run continues the same search); any other
  change of the study refuses, as does a record of another problem.
- ``--n2`` writes ``n2.html`` in the run folder and stops, like ``openmdao n2``.
- The problem is set up before the run folder is touched, so ``openmdao n2 PROBLEM.py``
  (which stops at ``final_setup``) leaves no record behind.

Exit codes: 0 done, 1 internal error (one line; traceback in ``run.log``), 2 bad input
(one line on stderr, nothing overwritten) or a run folder that can no longer be written (a
full disk: one line; the record stays readable up to its last complete generation and
resumes), 130 interrupted (the record resumes).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import re
import runpy
import sys
import tempfile
import warnings
from pathlib import Path

from fowt_mdo.study import console

logger = logging.getLogger("fowt_mdo.cli")
PROG = "run_problem"
RECORD = "record.h5"


class UsageError(Exception):
    """Bad input: reported as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _parser(with_problem: bool) -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description="Run NSGA-II on a fowt_mdo problem script, record "
                "every evaluation to HDF5 and report the Pareto set.")
    if with_problem:
        p.add_argument("problem", help="problem script defining `study = Study(...)`")
    p.add_argument("--run-dir", type=Path, help="run folder (default runs/<problem>/)")
    p.add_argument("--pop-size", type=int, help="override the study's population size")
    p.add_argument("--generations", type=int, help="override the number of generations")
    p.add_argument("--seed", type=int, help="override the random seed")
    p.add_argument("--resume", action="store_true",
                   help="continue the record in the run folder from its last generation")
    p.add_argument("--n2", action="store_true", help="write n2.html in the run folder and stop")
    p.add_argument("--sweep", action="store_true",
                   help="evaluate the thesis's full-factorial grid instead of running NSGA-II")
    p.add_argument("--radii", type=_radii, metavar="R,R,...",
                   help="sweep only these hull radii [m] (default: the thesis's 37)")
    p.add_argument("--volumes", type=int, metavar="N",
                   help="sweep N volumes per radius (default: the thesis's 21)")
    return p


def _radii(text: str) -> list:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of radii: {text!r}") \
            from None
    if not values or any(not v > 0 for v in values):
        raise argparse.ArgumentTypeError(f"radii must be positive numbers [m], got {text!r}")
    from fowt_mdo.physics.criteria import range_error

    beyond = next(filter(None, (range_error("radius", v) for v in values)), None)
    if beyond:
        raise argparse.ArgumentTypeError(f"radius {beyond}")
    return values


def main(argv=None) -> int:
    """Entry point of ``run_problem``; return the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = _parser(True).parse_args(argv)
        study = load_study(args.problem)
    except UsageError as err:
        return _fail(err, 2)
    return _run_checked(study, args)


def run(study, argv=None) -> None:
    """What a problem script's ``if __name__ == "__main__": run(study)`` does: run its
    :class:`~fowt_mdo.study.Study` (or :class:`~fowt_mdo.study.campaign.ThesisStudy`) as
    ``run_problem`` would, with ``argv`` (default ``sys.argv[1:]``), then exit with the code."""
    sys.exit(run_study(study, sys.argv[1:] if argv is None else list(argv)))


def run_study(study, argv) -> int:
    """Run ``study`` with command-line ``argv``; return the exit code."""
    try:
        args = _parser(False).parse_args(list(argv))
    except UsageError as err:
        return _fail(err, 2)
    return _run_checked(study, args)


def load_study(path):
    """The ``study`` defined by the problem script at ``path`` (raise UsageError if none)."""
    from fowt_mdo.study.spec import Study

    path = Path(path)
    if not path.is_file():
        raise UsageError(f"problem script {path} not found")
    try:
        namespace = runpy.run_path(str(path), run_name="__fowt_problem__")
    except SystemExit as err:
        raise UsageError(f"problem script {path} exited while loading (code {err.code})") \
            from None
    except ValueError as err:  # a Study validation error names its field
        raise UsageError(f"{path}: {err}") from None
    except Exception as err:  # noqa: BLE001 -- any failure of a user script is bad input
        raise UsageError(f"problem script {path} failed: {type(err).__name__}: {err}") from None
    study = namespace.get("study")
    from fowt_mdo.study.campaign import ThesisStudy

    if not isinstance(study, (Study, ThesisStudy)):
        raise UsageError(f"problem script {path} defines no `study = Study(...)`")
    return study


def _fail(err, code) -> int:
    text = str(err).strip().splitlines()
    print(f"{PROG}: error: {text[0] if text else type(err).__name__}", file=sys.stderr)
    return code


def _run_checked(study, args) -> int:
    from openmdao.utils.om_warnings import DerivativesWarning

    console.setup_logging()
    console.LOG_FILE.clear()
    # the physics components declare no partials; a gradient-free driver needs none
    warnings.filterwarnings("ignore", category=DerivativesWarning)
    try:
        return _dispatch(study, args)
    except UsageError as err:
        return _fail(err, 2)
    except _QuietExit as stop:
        return stop.code
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; the record resumes with --resume", file=sys.stderr)
        return 130
    except Exception as err:  # last resort: one line, the traceback goes to run.log
        logger.debug("internal error", exc_info=True)
        where = f" (traceback in {console.LOG_FILE[0]})" if console.LOG_FILE else ""
        return _fail(f"{type(err).__name__}: {err}{where}", 1)


def _dispatch(study, args) -> int:
    """NSGA-II run, sweep, or the thesis study, as the script and the options say."""
    from fowt_mdo.study.spec import Study

    if not isinstance(study, Study):  # a ThesisStudy (problems/thesis_study.py)
        from fowt_mdo.study.campaign import run_cli

        _not_under_mpirun("the thesis study (it starts its own worker processes)")
        try:
            return run_cli(study, args)
        except ValueError as err:
            raise UsageError(str(err)) from None
    if args.sweep:
        _not_under_mpirun("--sweep (it batches the grid in one process)")
        return _run_sweep(study, args)
    if args.radii is not None or args.volumes is not None:
        raise UsageError("--radii and --volumes restrict a sweep: use them with --sweep")
    return _run(study, args)


class _QuietExit(Exception):
    """Leave with this exit code, printing nothing (the other MPI ranks of a refused run)."""

    def __init__(self, code: int):
        super().__init__(code)
        self.code = code


def _not_under_mpirun(what: str) -> None:
    """Refuse ``what`` under ``mpirun -n N > 1``: rank 0 says why in one line, every rank
    exits 2 (a run that every rank would repeat, writing the same folder)."""
    from fowt_mdo.optimise import mpi as driver_mpi

    if driver_mpi.world_size() > 1:
        if driver_mpi.is_worker():
            raise _QuietExit(2)
        raise UsageError(f"{what} does not spread over MPI ranks: run it without mpirun")


def _run_sweep(study, args) -> int:
    from fowt_mdo.recorders import read_run
    from fowt_mdo.study.grid import N_VOLUMES
    from fowt_mdo.study.report import format_table, report_table
    from fowt_mdo.study.sweep import RECORD as SWEEP_RECORD
    from fowt_mdo.study.sweep import run_sweep, summary_line

    if args.resume or args.n2:
        raise UsageError("--sweep cannot be combined with --resume or --n2")
    if args.volumes is not None and args.volumes < 1:
        raise UsageError(f"--volumes must be at least 1, got {args.volumes}")
    run_dir = args.run_dir if args.run_dir is not None else Path("runs") / f"{study.name}_sweep"
    if (run_dir / SWEEP_RECORD).exists():
        raise UsageError(f"{run_dir / SWEEP_RECORD} already holds a sweep; choose another "
                         "--run-dir")
    _prepare_folder(run_dir)
    with _locked_and_logged(run_dir):
        summary = run_sweep(study, run_dir, radii=args.radii, listener=_sweep_progress,
                            n_volumes=N_VOLUMES if args.volumes is None else args.volumes)
    print(summary_line(summary))
    print(format_table(report_table(read_run(run_dir / SWEEP_RECORD).pareto)))
    print(f"record, summary.json, pareto.csv and plots in {run_dir}")
    return 0


def _sweep_progress(report) -> None:
    logger.info("sweep batch %d/%d  designs %d  acceptable %d  front %d  elapsed %s  ETA %s",
                report.generation, report.n_generations, report.n_eval, report.n_feasible,
                report.front_size, _clock(report.elapsed), _clock(report.eta))


def _run(study, args) -> int:
    from fowt_mdo.optimise import mpi as driver_mpi
    from fowt_mdo.recorders import HDF5Recorder

    try:
        study = study.replace(pop_size=args.pop_size, generations=args.generations,
                              seed=args.seed)
    except ValueError as err:
        raise UsageError(str(err)) from None
    run_dir = args.run_dir if args.run_dir is not None else Path("runs") / study.name
    record = run_dir / RECORD
    recorder = _recorder(HDF5Recorder, study, record)
    prob = study.build()
    prob.driver.add_recorder(recorder)
    prob.setup()
    study.set_fixed_inputs(prob)
    prob.final_setup()  # `openmdao n2 PROBLEM.py` stops here, before any file is touched
    if driver_mpi.is_worker():  # mpirun ranks > 0 evaluate rank 0's designs, write nothing
        prob.run_driver()
        return 0
    if args.resume and not record.exists():  # before anything is written
        raise UsageError(f"--resume: {run_dir} holds no record to continue; start the run "
                         "without --resume, or give the right --run-dir")
    _prepare_folder(run_dir)
    if args.n2:
        return _write_n2(prob, run_dir)
    with _locked_and_logged(run_dir):
        try:
            todo = _plan(study, args, prob, recorder, record)
            if todo:
                _optimise(prob, record)
            _finish(study, record, run_dir)
        finally:
            _close(prob)
    return 0


@contextlib.contextmanager
def _locked_and_logged(run_dir: Path):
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


def _recorder(cls, study, record):
    from fowt_mdo.study.spec import classify

    return cls(record, run_info={"name": study.name, "specification": study.to_dict(),
                                 "seed": study.seed},
               columns=study.recorder_columns(), classify=classify)


def _prepare_folder(run_dir: Path) -> None:
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=run_dir):
            pass
    except OSError as err:
        raise UsageError(f"run folder {run_dir} is not writable ({err.strerror or err})") \
            from None


def _write_n2(prob, run_dir: Path) -> int:
    import openmdao.api as om

    out = run_dir / "n2.html"
    om.n2(prob, outfile=str(out), show_browser=False, display_in_notebook=False)
    print(f"wrote {out}")
    return 0


def _plan(study, args, prob, recorder, record: Path) -> bool:
    """Check the record against the run; return True when generations remain to run."""
    from fowt_mdo.recorders import RecordError, check_same_problem, load_checkpoint
    from fowt_mdo.recorders.resume import remove_stale_temp
    from fowt_mdo.study.spec import NOT_IDENTIFYING

    remove_stale_temp(record)
    if not record.exists():
        return True
    if not args.resume:
        raise UsageError(f"{record} already holds a run; continue it with --resume, or "
                         "choose another --run-dir")
    try:
        meta = check_same_problem(record, study.name, study.to_dict(), ignore=NOT_IDENTIFYING)
        checkpoint = load_checkpoint(record)
    except RecordError as err:
        raise UsageError(str(err)) from None
    done = int(meta["last_generation"])
    if done >= study.generations:
        logger.info("%s already holds %d generations: nothing to evaluate", record, done)
        return False
    recorder.append = True
    prob.driver.resume_from(checkpoint)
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


def _os_reason(err: OSError) -> str:
    """The operating system's words for ``err`` (h5py wraps them in a long message)."""
    match = re.search(r"error message = '([^']+)'", str(err))
    if match:
        return match.group(1)
    if err.errno:
        return os.strerror(err.errno)
    return str(err).splitlines()[0] if str(err) else type(err).__name__


def _close(prob) -> None:
    """Shut the recorders down: a generation still being written is finished first."""
    try:
        prob.cleanup()
    except OSError as err:  # reported already if the run failed on it; else say so here
        logger.error("the record could not be completed: %s", err)


def _progress(report) -> None:
    logger.info("generation %d/%d  evaluations %d  acceptable %d  front %d  elapsed %s  ETA %s",
                report.generation, report.n_generations, report.n_eval, report.n_feasible,
                report.front_size, _clock(report.elapsed), _clock(report.eta))


def _clock(seconds: float) -> str:
    seconds = round(seconds)
    h, rest = divmod(seconds, 3600)
    return f"{h}:{rest // 60:02d}:{rest % 60:02d}"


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
    print(f"{study.name}: {len(run.cases)} evaluations, {int(run.cases['acceptable'].sum())} "
          f"acceptable, {len(table)} on the Pareto front ({run.metadata['status']})")
    print(format_table(table))
    print(f"record, pareto.csv and plots in {run_dir}")
