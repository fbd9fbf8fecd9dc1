"""Batches of :func:`fowt_mdo.study.evaluate.evaluate_designs` spread over worker processes.

One process evaluates about 200-400 designs a second; the physics is numpy, mostly
single-threaded, so a second core doubles that only with a second process. The pool is
created on first use and kept for the life of the calling process. Its workers are forked
(Linux): they start in milliseconds with the caller's imports and set-up problems, and,
unlike ``spawn`` or ``forkserver``, they do not re-import the caller's script (a script
without an ``if __name__ == "__main__"`` guard would run again in every worker). A process
in which MPI is initialised is never forked; there the batches run in the process itself.

Each batch is evaluated by exactly the code that evaluates it in the calling process
(:func:`fowt_mdo.study.evaluate._run_batch`), so the results are the same whatever the number of
workers (``tests/test_evaluate_workers.py``). Under MPI, use ``mpirun`` and the drivers'
own scale-out instead (:mod:`fowt_mdo.optimise.mpi`): a pool per rank would oversubscribe
the cores.
"""

from __future__ import annotations

import atexit
import logging
import multiprocessing
import sys
from concurrent.futures import ProcessPoolExecutor

log = logging.getLogger(__name__)

_POOLS: dict[int, ProcessPoolExecutor] = {}


def _pool(workers: int) -> ProcessPoolExecutor:
    pool = _POOLS.get(workers)
    if pool is None:
        ctx = multiprocessing.get_context("fork")
        pool = _POOLS[workers] = ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
        log.debug("started %d evaluation workers", workers)
    return pool


def can_fork() -> bool:
    """Whether worker processes may be forked here: a POSIX fork, and no MPI initialised."""
    if "fork" not in multiprocessing.get_all_start_methods():
        return False
    mpi = sys.modules.get("mpi4py.MPI")
    return mpi is None or not mpi.Is_initialized()


def _evaluate(kind, rows, model_options):
    from fowt_mdo.study.evaluate import _run_batch

    return _run_batch(kind, rows, model_options)


def run_batches(tasks, model_options, workers: int):
    """Results of ``_run_batch`` for ``tasks`` (``(kind, rows, index)`` triples), in order,
    computed by ``workers`` processes (in this process where :func:`can_fork` is false)."""
    if not can_fork():
        log.warning("workers=%d ignored: cannot fork worker processes here (MPI?)", workers)
        return [_evaluate(kind, rows, model_options) for kind, rows, _ in tasks]
    pool = _pool(int(workers))
    futures = [pool.submit(_evaluate, kind, rows, model_options) for kind, rows, _ in tasks]
    return [f.result() for f in futures]


@atexit.register
def shutdown():
    """Stop every pool (also called at exit)."""
    while _POOLS:
        _, pool = _POOLS.popitem()
        pool.shutdown(wait=True, cancel_futures=True)
