"""What the command-line tools share: logging to the terminal and to ``run.log``, one-line
usage errors and the clock of progress lines.

``run_problem`` (:mod:`fowt_mdo.cli`) logs progress at INFO to stderr (:func:`setup_logging`)
and, while a run holds its folder, everything from the run machinery to ``run.log``
(:func:`attach_log`). ``fowt-evaluate`` and ``fowt-thesis`` log warnings only
(:func:`log_to_terminal`). All three show the one line said when numba compiles the kernels
(:data:`fowt_mdo.study.model.COMPILING`).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import sys
from pathlib import Path


class UsageError(Exception):
    """Bad input to ``run_problem``, said in one line: exit code 2, nothing overwritten."""


class OneLineParser(argparse.ArgumentParser):
    """Command-line parser whose usage errors are one line (``error: ...``), exit 2."""

    def error(self, message):
        self.exit(2, f"error: {message}\n")


def log_to_terminal() -> None:
    """Warnings on stderr, one line each, and the notice of a first compilation
    (``fowt-evaluate``, ``fowt-thesis``)."""
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    logging.getLogger("fowt_mdo.study.model").setLevel(logging.INFO)


#: the run.log of the run in progress (empty outside a run): where tracebacks went
LOG_FILE: list = []


class _StderrHandler(logging.StreamHandler):
    """Progress to whatever ``sys.stderr`` is at the time (pytest and notebooks swap it)."""

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value):
        pass


def setup_logging() -> None:
    """Progress (INFO and above from ``fowt_mdo``) to stderr, with the time of day."""
    root = logging.getLogger("fowt_mdo")
    if not any(isinstance(h, _StderrHandler) for h in root.handlers):
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("%(asctime)s %(message)s", "%H:%M:%S"))
        handler.setLevel(logging.INFO)
        root.addHandler(handler)
    root.setLevel(logging.DEBUG)


def _run_log_filter(record: logging.LogRecord) -> bool:
    """run.log: everything from the run machinery, INFO and above from the physics."""
    return record.levelno >= logging.INFO or record.name.startswith(_DEBUG_LOGGERS)


_DEBUG_LOGGERS = ("fowt_mdo.cli", "fowt_mdo.optimise", "fowt_mdo.recorders", "fowt_mdo.study.spec")


class _RunLogHandler(logging.FileHandler):
    """run.log that falls silent when the disk is full instead of printing tracebacks
    (the run itself reports the full disk, in one line)."""

    failed = False

    def emit(self, record):
        if not self.failed:
            super().emit(record)

    def handleError(self, record):  # noqa: N802 -- logging's name
        self.failed = True

    def close(self):
        with contextlib.suppress(OSError):
            super().close()


def attach_log(run_dir: Path) -> logging.Handler:
    """Log to ``run_dir/run.log`` (:func:`_run_log_filter`); the caller removes the handler."""
    path = run_dir / "run.log"
    handler = _RunLogHandler(path)
    handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(levelname)s %(message)s"))
    handler.setLevel(logging.DEBUG)
    handler.addFilter(_run_log_filter)
    logging.getLogger("fowt_mdo").addHandler(handler)
    LOG_FILE[:] = [os.fspath(path)]
    return handler


def clock(seconds: float) -> str:
    """``h:mm:ss`` of a duration [s] in a progress line (``?`` when it is not known)."""
    if seconds != seconds:  # NaN: no estimate yet
        return "?"
    seconds = round(seconds)
    return f"{seconds // 3600}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"
