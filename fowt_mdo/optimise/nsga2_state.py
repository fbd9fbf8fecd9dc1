"""NSGA-II's state between generations: the pymoo algorithm, new or from a checkpoint, and
what a generation's report says of it.

The checkpoint is the pickled ``pymoo.algorithms.moo.nsga2.NSGA2`` object after a
generation: population, offspring, termination and its ``numpy.random.Generator``, with
the driver's count of acceptable evaluations in ``algorithm.data``. Unpickling it and
continuing the ask / tell loop gives the generations an uninterrupted run would have given,
bit for bit (``tests/test_resume.py``, ``tests/test_crash_safety.py``).

A design is *acceptable* when it meets every constraint; pymoo's flag for it is ``FEAS``
(its constraint violation is zero). A failed design has a violation of at least
:data:`fowt_mdo.optimise.layout.FAILED_VALUE`, so it never is.
"""

from __future__ import annotations

import io
import logging
import pickle

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.termination.max_gen import MaximumGenerationTermination

from fowt_mdo.optimise import checkpoint_seal
from fowt_mdo.optimise.base import GenerationReport

logger = logging.getLogger(__name__)

#: key of the run's count of acceptable evaluations in ``algorithm.data``; the checkpoint's
#: name for it, kept so that the records written so far can be resumed
ACCEPTABLE_COUNT = "n_feasible"
#: where the checkpoint's own classes lived before the package was layered (records
#: written then name them so)
MOVED_MODULES = {"fowt_mdo.driver": "fowt_mdo.optimise.nsga2"}


class _CheckpointUnpickler(pickle.Unpickler):
    """Unpickler that finds the problem class of records written before the layers."""

    def find_class(self, module, name):
        return super().find_class(MOVED_MODULES.get(module, module), name)


def new_algorithm(problem, *, pop_size, generations, seed):
    """pymoo's NSGA-II set up on ``problem`` for ``generations`` (the initial population
    counts as generation 1), duplicates eliminated, seeded."""
    algorithm = NSGA2(pop_size=pop_size, eliminate_duplicates=True)
    algorithm.setup(problem, termination=("n_gen", generations), seed=seed, verbose=False)
    algorithm.data[ACCEPTABLE_COUNT] = 0
    return algorithm


def restore_algorithm(checkpoint: bytes, problem, *, pop_size, generations, owner: str,
                      trusted: bool = False):
    """The algorithm of a checkpoint, set to continue on ``problem`` up to ``generations``.

    Parameters
    ----------
    checkpoint : bytes
        :attr:`fowt_mdo.optimise.base.GenerationReport.checkpoint` of an earlier run.
    problem : pymoo.core.problem.Problem
        This run's problem: the same variables, objectives, constraints and bounds.
    pop_size, generations : int
        This run's population size (must be the checkpoint's) and total generations (may
        be more than the checkpoint's run planned).
    owner : str
        Who asks, for error messages.

    Raises
    ------
    RuntimeError
        The checkpoint belongs to another problem or another population size.
    """
    payload = checkpoint_seal.unseal(checkpoint, trusted=trusted)  # before any unpickling
    algorithm = _CheckpointUnpickler(io.BytesIO(payload)).load()
    old = algorithm.problem
    if (old.n_var, old.n_obj, old.n_ieq_constr, old.n_eq_constr) != (
            problem.n_var, problem.n_obj, problem.n_ieq_constr, problem.n_eq_constr) \
            or not (np.array_equal(old.xl, problem.xl) and np.array_equal(old.xu, problem.xu)):
        raise RuntimeError(f"{owner}: the checkpoint belongs to another problem")
    if algorithm.pop_size != pop_size:
        raise RuntimeError(f"{owner}: the checkpoint has population {algorithm.pop_size}, "
                           f"not {pop_size}")
    algorithm.problem = problem
    termination = MaximumGenerationTermination(generations)
    termination.perc = (algorithm.n_gen - 1) / generations
    algorithm.termination = termination
    logger.info("resuming after generation %d (%d evaluations recorded)",
                algorithm.n_gen - 1, algorithm.evaluator.n_eval)
    return algorithm


def count_acceptable(algorithm, pop) -> None:
    """Add the acceptable designs of the evaluated ``pop`` to the run's count."""
    algorithm.data[ACCEPTABLE_COUNT] += int(np.count_nonzero(pop.get("FEAS")))


def acceptable_front(algorithm):
    """The acceptable designs of pymoo's current non-dominated set (a pymoo Population)."""
    opt = algorithm.opt
    if opt is None or len(opt) == 0:
        return algorithm.pop[[]]
    return opt[np.asarray(opt.get("FEAS"), bool).ravel()]


def generation_report(algorithm, generation, n_generations, elapsed, eta,
                      final=None) -> GenerationReport:
    """The :class:`GenerationReport` of ``algorithm`` after ``generation``, checkpoint included.

    ``final`` defaults to whether the algorithm has finished.
    """
    pop = algorithm.pop
    front = acceptable_front(algorithm)
    return GenerationReport(
        generation=generation, n_generations=n_generations,
        n_eval=algorithm.evaluator.n_eval, n_acceptable=algorithm.data[ACCEPTABLE_COUNT],
        front_size=len(front), elapsed=elapsed, eta=eta,
        population={"case_id": pop.get("case_id").astype(np.int64),
                    "rank": _column(pop, "rank", -1).astype(np.int64),
                    "crowding": _column(pop, "crowding", np.nan)},
        pareto_ids=front.get("case_id").astype(np.int64),
        checkpoint=checkpoint_seal.seal(pickle.dumps(algorithm, protocol=pickle.HIGHEST_PROTOCOL)),
        final=not algorithm.has_next() if final is None else final)


def _column(pop, key, missing):
    """``pop.get(key)`` as floats, ``missing`` where pymoo left it unset."""
    return np.array([missing if v is None else v for v in pop.get(key)], dtype=float)
