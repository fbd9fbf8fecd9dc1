"""MPI scale-out of the batched drivers: NSGA-II's populations and a sweep's batches over N ranks.

``mpirun -n N run_problem problems/X.py`` starts N copies of the same run. Each rank sets
its own model up on ``MPI.COMM_SELF`` (:func:`model_comm`; OpenMDAO does not distribute the
model itself) with ``ceil(pop_size / N)`` designs per model run. Rank 0 alone runs pymoo's
ask/tell, holds the run-folder lock, records, commits the HDF5 record and prints; ranks
1..N-1 only evaluate:

1. rank 0 cuts the population's rows into N consecutive parts (``numpy.array_split``) and
   sends part r to rank r,
2. every rank runs its part through its model, batched, with the driver's usual handling
   of failing designs (:meth:`fowt_mdo.optimise.base.BatchedDriver.evaluate_rows`), without
   recording,
3. rank 0 gathers the runs, hands them to its recorders in case order
   (:meth:`fowt_mdo.optimise.base.BatchedDriver.record_run`) and tells pymoo.

A design's figures do not depend on which designs share its batch, so the populations, the
record and the Pareto set are those of the single-process run with the same seed, bit for
bit.

A sweep (:class:`fowt_mdo.optimise.sweep.SweepDriver`, ``mpirun -n N run_problem X
--sweep``) has no population to wait for: its batches, of the same fixed boundaries as in
one process, are handed out as ranks free up (:meth:`Ranks.evaluate_batches`: up to
:data:`AHEAD` queued on each worker, rank 0 evaluating the next one itself meanwhile), so a
slow rank does not hold the others, and rank 0 records them in batch order: the record is
the single process's. Without mpi4py, outside ``mpirun`` or with one rank, nothing here is used (OpenMDAO's
:data:`openmdao.utils.mpi.MPI` is ``None``).

Idle ranks wait by probing every 0.2 ms instead of spinning in a blocking receive, so that
a rank waiting for the others leaves its core to them (and to other users of a shared
machine). Rank 0 stops the workers when its driver's run ends, and at exit in any case
(a rank 0 that refuses to run, e.g. on a locked folder, does not leave them waiting).
"""

from __future__ import annotations

import atexit
import contextlib
import logging
import time

import numpy as np

logger = logging.getLogger(__name__)

_TASK, _RESULT = 7101, 7102  # message tags
_POLL_SECONDS = 2e-4
#: a sweep's batches queued on each worker rank at once (one running, one waiting)
AHEAD = 2
_RANKS = None
#: inside :func:`alone`: this process's runs ignore the other ranks
_ALONE = False


def world():
    """``MPI.COMM_WORLD`` when running under ``mpirun`` with more than one rank (and not
    inside :func:`alone`), else None."""
    from openmdao.utils.mpi import MPI

    if _ALONE or MPI is None or MPI.COMM_WORLD.size < 2:
        return None
    return MPI.COMM_WORLD


@contextlib.contextmanager
def alone():
    """Runs made inside see no other rank: their drivers evaluate everything on this rank,
    their models on ``MPI.COMM_SELF``. For work spread over the ranks a level above the
    drivers, one whole run per rank (the thesis study's tasks,
    :mod:`fowt_mdo.study.campaign_ranks`)."""
    global _ALONE
    before, _ALONE = _ALONE, True
    try:
        yield
    finally:
        _ALONE = before


def world_size() -> int:
    """Number of MPI ranks the populations are spread over (1 without MPI)."""
    comm = world()
    return 1 if comm is None else comm.size


def model_comm():
    """Communicator of this process's copy of the model.

    ``MPI.COMM_SELF`` under ``mpirun`` (each rank runs its own model; OpenMDAO never
    distributes it; inside :func:`alone` too), else OpenMDAO's serial ``FakeComm``: with ``comm=None`` OpenMDAO
    would import mpi4py, hence initialise MPI, in every process where it is installed.
    """
    from openmdao.utils.mpi import MPI, FakeComm

    return MPI.COMM_SELF if world() is not None or (_ALONE and MPI is not None) else FakeComm()


def is_worker() -> bool:
    """True on ranks 1..N-1 of an MPI run (they evaluate, never record or write)."""
    comm = world()
    return comm is not None and comm.rank > 0


class Ranks:
    """Rank 0's side of an MPI run: spread populations, collect the runs.

    Parameters
    ----------
    comm : mpi4py.MPI.Comm
        ``COMM_WORLD``; this process is its rank 0.
    """

    def __init__(self, comm):
        self.comm = comm
        self.active = True
        atexit.register(self.release)

    def evaluate(self, driver, x, ids) -> list:
        """Evaluate the rows ``x`` (case ids ``ids``) over all ranks.

        Parameters
        ----------
        driver : fowt_mdo.optimise.nsga2.NSGA2Driver
            Rank 0's driver (it evaluates the first part itself).
        x : numpy.ndarray
            ``(n, n_var)`` design vectors.
        ids : numpy.ndarray
            Their case ids.

        Returns
        -------
        list of fowt_mdo.optimise.base.ModelRun
            Every rank's runs, in case order.
        """
        comm = self.comm
        parts = np.array_split(np.arange(len(x)), comm.size)
        generation = driver.case_context.generation
        for rank in range(1, comm.size):
            comm.send((x[parts[rank]], ids[parts[rank]], generation), dest=rank, tag=_TASK)
        runs = driver.evaluate_rows(x[parts[0]], ids[parts[0]], record=False) \
            if len(parts[0]) else []
        for rank in range(1, comm.size):
            status, payload, cpu = receive(comm, rank, _RESULT)
            if status != "ok":
                raise RuntimeError(f"MPI rank {rank} failed: {payload}")
            runs.extend(payload)
            if len(parts[rank]):
                logger.debug("generation %d: rank %d evaluated cases %d-%d in %.3f s CPU",
                             generation, rank, ids[parts[rank][0]], ids[parts[rank][-1]], cpu)
        return runs

    def evaluate_batches(self, driver, x, ids, batches, done) -> None:
        """Evaluate the row slices ``batches`` of ``x`` over all ranks as they free up;
        ``done(k, runs, remote)`` for every batch ``k`` in order (``remote``: made on a
        worker rank, its run listeners' results in the runs' ``extras``)."""
        comm = self.comm
        todo = list(range(len(batches)))[::-1]           # pop(): the lowest batch left
        queued = {rank: [] for rank in range(1, comm.size)}
        results, nxt, sending = {}, 0, []

        def hand_out(rank):
            # non-blocking: a task queued behind a running one is only received when that
            # one's result has been sent, and a blocking send of it here would wait for
            # that while the worker waits for this rank to take the result (deadlock)
            k = todo.pop()
            sending.append(comm.isend((x[batches[k]], ids[batches[k]], k + 1), dest=rank,
                                      tag=_TASK))
            queued[rank].append(k)

        while nxt < len(batches):
            moved = False
            for rank, waiting in queued.items():
                while waiting and comm.iprobe(source=rank, tag=_RESULT):
                    status, payload, cpu = comm.recv(source=rank, tag=_RESULT)
                    if status != "ok":
                        raise RuntimeError(f"MPI rank {rank} failed: {payload}")
                    k = waiting.pop(0)
                    results[k] = (payload, True)
                    logger.debug("batch %d: rank %d evaluated cases %d-%d in %.3f s CPU", k + 1,
                                 rank, ids[batches[k]][0], ids[batches[k]][-1], cpu)
                    if todo:
                        hand_out(rank)
                    moved = True
            while nxt in results:
                runs, remote = results.pop(nxt)
                done(nxt, runs, remote)
                nxt, moved = nxt + 1, True
            if todo:            # rank 0 takes the next batch, the workers' queues topped up
                k = todo.pop()
                for rank, waiting in queued.items():
                    while len(waiting) < AHEAD and todo:
                        hand_out(rank)
                driver.case_context.generation = k + 1
                results[k] = (driver.evaluate_rows(x[batches[k]], ids[batches[k]],
                                                   record=False), False)
            elif not moved:
                time.sleep(_POLL_SECONDS)
            sending = [req for req in sending if not req.test()[0]]
        for req in sending:
            req.wait()

    def release(self) -> None:
        """Tell the workers to stop (once; later populations are evaluated on rank 0)."""
        if self.active:
            self.active = False
            for rank in range(1, self.comm.size):
                self.comm.send(None, dest=rank, tag=_TASK)


def ranks_for(driver):
    """Rank 0's :class:`Ranks` of this process under MPI, else None.

    Parameters
    ----------
    driver : fowt_mdo.optimise.base.BatchedDriver
        The driver about to run (its problem must live on ``MPI.COMM_SELF``).

    Returns
    -------
    Ranks or None
    """
    global _RANKS
    comm = world()
    if comm is None or comm.rank != 0:
        return None
    if driver._problem().comm.size > 1:
        raise RuntimeError(f"{driver.msginfo}: under mpirun the driver spreads its designs "
                           "over the ranks itself; set the problem up on MPI.COMM_SELF "
                           "(Study.build does)")
    if _RANKS is None:
        _RANKS = Ranks(comm)
    return _RANKS


def release_workers() -> None:
    """Rank 0: tell the workers to stop now, whether or not a driver took charge of them
    (a rank 0 that refuses to run before its driver is set up must not leave them
    waiting); nothing elsewhere. Idempotent."""
    global _RANKS
    comm = world()
    if comm is None or comm.rank != 0:
        return
    if _RANKS is None:
        _RANKS = Ranks(comm)
    _RANKS.release()


def serve(driver) -> None:
    """Worker rank: evaluate rank 0's designs until it says stop.

    Parameters
    ----------
    driver : fowt_mdo.optimise.base.BatchedDriver
        This rank's driver, its layout made (its ``run`` calls this).
    """
    comm = world()
    logger.debug("rank %d of %d: serving evaluations", comm.rank, comm.size)
    while True:
        task = receive(comm, 0, _TASK)
        if task is None:
            return
        x, ids, generation = task
        driver.case_context.generation = generation
        cpu = time.process_time()
        try:
            reply = ["ok", driver.evaluate_rows(x, ids, record=False) if len(x) else []]
        except Exception as err:  # noqa: BLE001 -- reported by rank 0, which stops the run
            logger.debug("evaluation failed on rank %d", comm.rank, exc_info=True)
            reply = ["error", f"{type(err).__name__}: {err}".splitlines()[0]]
        comm.send((*reply, time.process_time() - cpu), dest=0, tag=_RESULT)


def receive(comm, source, tag):
    """``comm.recv`` that sleeps between probes instead of spinning a core."""
    while not comm.iprobe(source=source, tag=tag):
        time.sleep(_POLL_SECONDS)
    return comm.recv(source=source, tag=tag)
