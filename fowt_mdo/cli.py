"""``run_problem PROBLEM.py``: run a problem script's study with NSGA-II, record, report.

::

    run_problem PROBLEM.py [--run-dir DIR] [--pop-size N] [--generations N] [--seed S]
                           [--resume] [--n2]
    run_problem PROBLEM.py --sweep [--radii R,R,...] [--volumes N] [--run-dir DIR]
    run_problem problems/thesis_study.py [--run-dir DIR] [--resume] [--pop-size N]
                           [--generations N] [--seed S] [--radii R,R,...] [--volumes N]
    run_problem PROBLEM.py [--sweep] --explorer [--run-dir DIR]
    run_problem PROBLEM.py --polish [--run-dir DIR]
    run_problem PROBLEM_slsqp.py [--run-dir DIR]

A script's ``study`` is a :class:`fowt_mdo.study.Study` (NSGA-II, or with ``--sweep`` the
thesis's full-factorial grid of its class, depth and sea state; ``--radii`` and
``--volumes`` restrict the grid) or a :class:`fowt_mdo.study.campaign.ThesisStudy` (the
thesis's ten cases and the study report). ``--explorer`` rebuilds a run folder's
``explorer.html`` from its record, evaluating nothing. ``--polish`` refines the recorded
Pareto set with SLSQP (:mod:`fowt_mdo.study.polish`); a script whose ``study`` is a
:class:`fowt_mdo.study.gradient.SLSQPStudy` runs SLSQP from its starts. What each mode does
in its run folder is :mod:`fowt_mdo.study.run` (and those two modules);
:data:`MODE_OPTIONS` says which options each mode takes. This module parses, picks the mode
and turns the outcome into an exit code.

Exit codes: 0 done, 1 internal error (one line; traceback in ``run.log``), 2 bad input
(one line on stderr, nothing overwritten) or a run folder that can no longer be written (a
full disk: one line; the record stays readable up to its last complete generation and
resumes), 130 interrupted (the record resumes).
"""

from __future__ import annotations

import argparse
import logging
import runpy
import sys
from pathlib import Path

from fowt_mdo.study import console
from fowt_mdo.study.console import UsageError

logger = logging.getLogger("fowt_mdo.cli")
PROG = "run_problem"
#: the options that pick or shape a mode (argparse dests, in the order of the help)
OPTIONS = ("pop_size", "generations", "seed", "resume", "trust_record", "n2", "sweep", "radii",
           "volumes", "explorer", "polish")
#: the options each mode takes (besides --run-dir), and what to say of any other option
#: given: "<option> does not apply to <what>"
MODE_OPTIONS = {
    "nsga2": ({"pop_size", "generations", "seed", "resume", "trust_record", "n2", "explorer"},
              "an NSGA-II run (--radii and --volumes restrict a sweep: add --sweep)"),
    "sweep": ({"sweep", "radii", "volumes", "explorer"},
              "--sweep (a sweep evaluates the grid once: no NSGA-II settings, --resume or --n2)"),
    "thesis study": ({"pop_size", "generations", "seed", "resume", "radii", "volumes",
                      "explorer"},
                     "the thesis study (--sweep and --n2 apply to one problem)"),
    "polish": ({"polish"}, "--polish (it refines the recorded front with SLSQP: no NSGA-II "
                           "settings, --resume, --n2, --sweep or --explorer)"),
    "slsqp": (set(), "an SLSQP problem (it runs SLSQP from its starts: only --run-dir)"),
}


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
    p.add_argument("--trust-record", action="store_true",
                   help="with --resume: continue a record whose checkpoint this machine did not "
                        "seal (written elsewhere or by an older version); it runs code from it")
    p.add_argument("--n2", action="store_true", help="write n2.html in the run folder and stop")
    p.add_argument("--sweep", action="store_true",
                   help="evaluate the thesis's full-factorial grid instead of running NSGA-II")
    p.add_argument("--radii", type=_radii, metavar="R,R,...",
                   help="sweep only these hull radii [m] (default: the thesis's 37)")
    p.add_argument("--volumes", type=_count, metavar="N",
                   help="sweep N volumes per radius (default: the thesis's 21)")
    p.add_argument("--explorer", action="store_true",
                   help="rebuild explorer.html from the record in the run folder (with --sweep: "
                        "the sweep's folder) and stop; evaluates nothing")
    p.add_argument("--polish", action="store_true",
                   help="refine the Pareto set recorded in the run folder with SLSQP (each "
                        "design's epsilon-constraint problem), recorded in its record.h5; "
                        "a stopped polish resumes")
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


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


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
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = _parser(False).parse_args(argv)
    except UsageError as err:
        sys.exit(_fail(err, 2))
    sys.exit(_run_checked(study, args))


def load_study(path):
    """The ``study`` defined by the problem script at ``path`` (raise UsageError if none)."""
    from fowt_mdo.study.campaign import ThesisStudy
    from fowt_mdo.study.gradient import SLSQPStudy
    from fowt_mdo.study.spec import Study

    path = Path(path)
    if not path.is_file():
        raise UsageError(f"problem script {path} not found")
    try:
        namespace = runpy.run_path(str(path), run_name="__fowt_problem__")
    except SystemExit as err:
        raise UsageError(f"problem script {path} exited while loading (code {err.code})") \
            from None
    except ValueError as err:  # a Study input check names its field
        raise UsageError(f"{path}: {err}") from None
    except Exception as err:  # noqa: BLE001 -- any failure of a user script is bad input
        raise UsageError(f"problem script {path} failed: {type(err).__name__}: {err}") from None
    study = namespace.get("study")
    if not isinstance(study, (Study, ThesisStudy, SLSQPStudy)):
        raise UsageError(f"problem script {path} defines no `study = Study(...)`")
    return study


def _fail(err, code) -> int:
    text = str(err).strip().splitlines()
    print(f"{PROG}: error: {text[0] if text else type(err).__name__}", file=sys.stderr)
    return code


def _run_checked(study, args) -> int:
    console.setup_logging()
    console.LOG_FILE.clear()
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
    from fowt_mdo.study import run
    from fowt_mdo.study.gradient import SLSQPStudy
    from fowt_mdo.study.spec import Study

    mode = "sweep" if args.sweep else "polish" if args.polish else "nsga2"
    if isinstance(study, SLSQPStudy):
        mode = "slsqp"
    elif not isinstance(study, Study):  # a ThesisStudy (problems/thesis_study.py)
        mode = "thesis study"
    if args.polish and mode not in ("polish", "nsga2"):
        raise UsageError(f"--polish does not apply to {MODE_OPTIONS[mode][1]}")
    _check_options(mode, args)
    if mode in ("polish", "slsqp"):
        _not_under_mpirun(f"{'--polish' if mode == 'polish' else 'SLSQP'} (one design at a "
                          "time)")
        return _gradient_mode(mode, study, args.run_dir)
    if args.explorer:
        _explorer_alone(args)
        _not_under_mpirun("--explorer (it writes one page)")
        return run.explorer(study, args.run_dir, sweep=args.sweep)
    try:
        study = study.replace(**_overrides(mode, args))
    except ValueError as err:
        raise UsageError(str(err)) from None
    if mode == "thesis study":
        return run.campaign(study, args.run_dir, resume=args.resume)
    if mode == "sweep":
        return run.sweep(study, args.run_dir, radii=args.radii, n_volumes=args.volumes)
    if args.trust_record and not args.resume:
        raise UsageError("--trust-record goes with --resume")
    return run.optimise(study, args.run_dir, resume=args.resume, n2=args.n2,
                        trust_record=args.trust_record)


def _gradient_mode(mode: str, study, run_dir) -> int:
    """``--polish`` of a recorded front, or an SLSQP problem from its starts."""
    if mode == "polish":
        from fowt_mdo.study.polish import polish

        return polish(study, run_dir)
    from fowt_mdo.study.gradient import run_slsqp

    return run_slsqp(study, run_dir)


def _check_options(mode: str, args) -> None:
    """Refuse the options ``mode`` does not take (:data:`MODE_OPTIONS`), in one line."""
    takes, what = MODE_OPTIONS[mode]
    given = [name for name in OPTIONS
             if getattr(args, name) not in (None, False) and name not in takes]
    if given:
        flags = [f"--{name.replace('_', '-')}" for name in given]
        verb = "does" if len(flags) == 1 else "do"
        raise UsageError(f"{' and '.join(flags)} {verb} not apply to {what}")


def _explorer_alone(args) -> None:
    """Refuse, in one line, what does not go with ``--explorer`` (which only reads the
    record): every option but ``--run-dir`` and ``--sweep``."""
    given = [f"--{name.replace('_', '-')}" for name in OPTIONS
             if name not in ("explorer", "sweep") and getattr(args, name) not in (None, False)]
    if given:
        verb = "does" if len(given) == 1 else "do"
        raise UsageError(f"{' and '.join(given)} {verb} not apply to --explorer (it rebuilds the "
                         "page from the record, evaluating nothing)")


def _overrides(mode: str, args) -> dict:
    """The study's fields that the options change (``None``: unchanged)."""
    changes = {"pop_size": args.pop_size, "generations": args.generations, "seed": args.seed}
    if mode == "thesis study":
        changes.update(n_volumes=args.volumes,
                       radii=None if args.radii is None else tuple(args.radii))
    return changes


class _QuietExit(Exception):
    """Leave with this exit code, printing nothing (the other MPI ranks of a refused run)."""

    def __init__(self, code: int):
        super().__init__(code)
        self.code = code


def _not_under_mpirun(what: str) -> None:
    """Refuse ``what`` under ``mpirun -n N > 1``: rank 0 says why in one line, every rank
    exits 2 (a run that every rank would repeat, writing the same folder)."""
    from fowt_mdo.optimise import mpi

    if mpi.world_size() > 1:
        if mpi.is_worker():
            raise _QuietExit(2)
        raise UsageError(f"{what} does not spread over MPI ranks: run it without mpirun")
