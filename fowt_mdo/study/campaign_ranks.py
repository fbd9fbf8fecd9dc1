"""The thesis study over MPI ranks: ``mpirun -n N run_problem problems/thesis_study.py``.

The study's tasks (:meth:`fowt_mdo.study.campaign.ThesisStudy.tasks`: the sweeps, the
NSGA-II runs and the named designs' tables, largest first) go one at a time to whichever
rank asks for one, rank 0 included, so that a slow rank or a long task does not hold the
others. Rank 0 runs tasks like the others and answers the workers' requests between the
batches (sweeps) and generations (NSGA-II) of its own task, in its progress callback: no
thread and no idle coordinator rank. Each task runs on its rank alone
(:func:`fowt_mdo.optimise.mpi.alone`: its driver sees no other rank, its model lives on
``MPI.COMM_SELF``), so a task's outputs are those of the one-process study bit for bit,
whichever rank ran it, and ``counts.csv`` is the same (``tests/test_mpi.py``).

Rank 0 alone decides what runs (the ``--resume`` and "folder already holds a study" checks),
logs the study's progress (the workers send it their evaluations as they go), writes the
report, ``timing.json`` and the explorer page; the ranks write each task's own folder. They
therefore share the run folder: one machine, or a cluster's shared file system (the report
reads every task's outputs from there). A rank 0 that refuses to start tells the workers
to stop (:func:`release`); a task that fails on a worker stops the study with its one-line
reason, as a failed task does with worker processes.

Protocol (mpi4py, pickled messages): rank 0 -> worker on tag :data:`_ORDER`: the run folder
(or None: stop before starting), then tasks ``(kind, case)`` (None: no more); worker -> rank
0 on tag :data:`_REPORT`: ``("ready", None)``, ``("progress", n)``, ``("done", timing)``,
``("failed", reason)``.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

from fowt_mdo.optimise import mpi

logger = logging.getLogger(__name__)

_ORDER, _REPORT = 7201, 7202  # message tags
_POLL_SECONDS = 2e-3
#: whether rank 0 has sent the workers their start (or stop) already
_STARTED = False


def run_tasks(plan, run_dir: Path, todo: list, progress, run_task) -> list:
    """Rank 0: every task of ``todo`` over all ranks, each by ``run_task`` (the study's
    :func:`fowt_mdo.study.campaign.run_task`, passed in: this module sits below the
    campaign); returns their timings (as ``run_task`` gives them, with the ``rank`` that
    ran the task) in the order they ended."""
    from mpi4py import MPI

    global _STARTED
    comm = mpi.world()
    for rank in range(1, comm.size):
        comm.send(str(run_dir), dest=rank, tag=_ORDER)
    _STARTED = True
    queue = [(kind, case) for kind, case, _ in todo]
    waiting = set(range(1, comm.size))       # workers not told "no more" yet
    timings = []
    status = MPI.Status()

    def answer():
        while comm.iprobe(source=MPI.ANY_SOURCE, tag=_REPORT, status=status):
            rank = status.Get_source()
            what, payload = comm.recv(source=rank, tag=_REPORT)
            if what == "progress":
                progress.add(payload)
                continue
            if what == "failed":
                raise RuntimeError(f"a task failed on MPI rank {rank}: {payload}")
            if what == "done":
                timings.append(payload)
                progress.task_done()
            task = queue.pop(0) if queue else None
            comm.send(task, dest=rank, tag=_ORDER)
            if task is None:
                waiting.discard(rank)
            else:
                logger.debug("rank %d: %s %s", rank, *task)

    def counted(n):
        progress.add(n)
        answer()

    answer()
    while queue:
        kind, case = queue.pop(0)
        with mpi.alone():
            timings.append({**run_task(plan, run_dir, kind, case, progress=counted), "rank": 0})
        progress.task_done()
        answer()
    while waiting:
        answer()
        time.sleep(_POLL_SECONDS)
    return timings


def serve(plan, run_task) -> int:
    """A worker rank: run the tasks rank 0 hands out, each by ``run_task`` (as for
    :func:`run_tasks`), until it says no more; returns 0 (1 after a task failed: rank 0 was
    told why, and stops the study)."""
    from fowt_mdo.study.model import load_compiled_kernels

    comm = mpi.world()
    run_dir = mpi.receive(comm, 0, _ORDER)
    if run_dir is None:              # rank 0 refused to start
        return 0
    load_compiled_kernels()
    comm.send(("ready", None), dest=0, tag=_REPORT)

    def counted(n):
        comm.send(("progress", n), dest=0, tag=_REPORT)

    while (task := mpi.receive(comm, 0, _ORDER)) is not None:
        kind, case = task
        try:
            with mpi.alone():
                timing = run_task(plan, Path(run_dir), kind, case, progress=counted)
        except Exception as err:  # noqa: BLE001 -- rank 0 reports it and stops the study
            logger.debug("task %s %s failed on rank %d", kind, case, comm.rank, exc_info=True)
            comm.send(("failed", f"{kind} {case}: {type(err).__name__}: "
                                 f"{str(err).splitlines()[0] if str(err) else ''}"),
                      dest=0, tag=_REPORT)
            return 1
        comm.send(("done", {**timing, "rank": comm.rank}), dest=0, tag=_REPORT)
    return 0


def release() -> None:
    """Rank 0: if the workers were not started, tell them to stop (a refusal before the
    study ran must not leave them waiting); nothing otherwise. Idempotent."""
    global _STARTED
    comm = mpi.world()
    if comm is None or comm.rank != 0 or _STARTED:
        return
    _STARTED = True
    for rank in range(1, comm.size):
        comm.send(None, dest=rank, tag=_ORDER)
