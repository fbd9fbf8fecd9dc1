"""Worker processes of the study layer: one forked pool per process, for every parallel job.

Two callers share it: :func:`fowt_mdo.study.evaluate.evaluate_designs` (``workers=N``)
spreads its batches and takes the results in order (:func:`map_in_order`); the thesis
campaign (:mod:`fowt_mdo.study.campaign`) spreads its sweeps and NSGA-II runs, takes each
result when it is done and hears of the evaluations done meanwhile (:func:`as_done`,
:func:`tell`). The physics is numpy and mostly single-threaded, so a second core helps
only through a second process.

Why forked workers (the campaign used a spawned pool with a ``Manager`` queue before):

- a forked worker starts with the caller's imports, loaded numba kernels and set-up
  problems; a spawned one imports numpy, OpenMDAO and the model again and loads the
  kernels itself;
- a spawned worker re-imports the caller's main script: a script without an
  ``if __name__ == "__main__"`` guard would run again in every worker;
- progress comes back through a queue the workers inherit (:func:`tell`), with no
  ``Manager`` server process.

The workers keep the caller's BLAS threads (a forked process does not read
``OMP_NUM_THREADS`` again): the model's linear algebra is on small matrices that OpenBLAS
does not thread (one process's CPU time equals its wall time), so two workers on two cores
do not oversubscribe them. Fork is POSIX only, and a process in which MPI is initialised
is never forked (:func:`can_fork`); there the jobs run in the calling process, one after
the other. Under MPI use ``mpirun`` and the drivers' own scale-out
(:mod:`fowt_mdo.optimise.mpi`): a pool per rank would oversubscribe the cores.

A job runs the same function on the same arguments in a worker as in the caller, so its
results do not depend on the number of workers (``tests/test_evaluate_workers.py``).
"""

from __future__ import annotations

import atexit
import logging
import multiprocessing
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

log = logging.getLogger(__name__)

#: the pool of each worker count and the queue on which its workers :func:`tell`
_POOLS: dict[int, tuple[ProcessPoolExecutor, object]] = {}
#: in a worker, its pool's queue (None in the calling process)
_CHANNEL = None
#: in the calling process, while :func:`as_done` runs its jobs there: their ``progress``
_HERE = None
#: seconds between two looks at the progress queue while jobs run
POLL = 1.0


def can_fork() -> bool:
    """Whether worker processes may be forked here: a POSIX fork, and no MPI initialised."""
    if "fork" not in multiprocessing.get_all_start_methods():
        return False
    mpi = sys.modules.get("mpi4py.MPI")
    return mpi is None or not mpi.Is_initialized()


def _attach(channel) -> None:
    """A worker's start: keep the queue it inherited for :func:`tell`."""
    global _CHANNEL
    _CHANNEL = channel


def _pool(workers: int):
    entry = _POOLS.get(workers)
    if entry is None:
        ctx = multiprocessing.get_context("fork")
        channel = ctx.SimpleQueue()
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_attach,
                                   initargs=(channel,))
        entry = _POOLS[workers] = (pool, channel)
        log.debug("started %d worker processes", workers)
    return entry


def tell(n: int) -> None:
    """From a job in a worker: ``n`` more units of work done (the caller's ``progress``)."""
    if _CHANNEL is not None:
        _CHANNEL.put(n)
    elif _HERE is not None:
        _HERE(n)


def _drain(channel, progress) -> None:
    n = 0
    while not channel.empty():
        n += channel.get()
    if n and progress is not None:
        progress(n)


def map_in_order(fn, jobs, workers: int) -> list:
    """``[fn(*args) for args in jobs]`` computed by ``workers`` processes (in this process
    where :func:`can_fork` is false)."""
    jobs = list(jobs)
    if not can_fork():
        log.warning("workers=%d ignored: cannot fork worker processes here (MPI?)", workers)
        return [fn(*args) for args in jobs]
    pool, _ = _pool(int(workers))
    futures = [pool.submit(fn, *args) for args in jobs]
    return [f.result() for f in futures]


def as_done(fn, jobs, workers: int, progress=None):
    """Yield ``fn(*args)`` of each job as it finishes, computed by ``workers`` processes.

    A job reports progress with :func:`tell`; ``progress(n)`` hears it here, at most every
    :data:`POLL` seconds. The first job that fails raises here, and the jobs not started yet
    are cancelled. Where :func:`can_fork` is false the jobs run in this process.
    """
    global _HERE
    jobs = list(jobs)
    if not can_fork():
        log.warning("workers=%d ignored: cannot fork worker processes here (MPI?)", workers)
        _HERE = progress
        try:
            for args in jobs:
                yield fn(*args)
        finally:
            _HERE = None
        return
    pool, channel = _pool(int(workers))
    _drain(channel, None)  # what an earlier, interrupted caller left
    pending = {pool.submit(fn, *args) for args in jobs}
    try:
        while pending:
            finished, pending = wait(pending, timeout=POLL, return_when=FIRST_COMPLETED)
            _drain(channel, progress)
            for future in finished:
                yield future.result()
    finally:
        for future in pending:
            future.cancel()


@atexit.register
def shutdown():
    """Stop every pool (also called at exit)."""
    while _POOLS:
        _, (pool, _) = _POOLS.popitem()
        pool.shutdown(wait=True, cancel_futures=True)
