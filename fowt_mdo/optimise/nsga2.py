"""NSGA-II over an OpenMDAO model, one generation at a time, with a checkpoint per generation.

:class:`NSGA2Driver` is an OpenMDAO driver (so recorders, N2 and the ``openmdao`` command
work on it) that runs pymoo's NSGA-II (Deb, Pratap, Agarwal and Meyarivan, IEEE Trans.
Evol. Comput. 6(2), 2002) through its ask / tell interface instead of
``pymoo.optimize.minimize``. That is what ``om.pymooDriver`` cannot do: after every
generation the driver hands each recorder that has a ``commit_generation`` method a
:class:`~fowt_mdo.optimise.base.GenerationReport` holding the surviving population and the
pickled algorithm (:mod:`fowt_mdo.optimise.nsga2_state`). Calling
:meth:`NSGA2Driver.resume_from` with that checkpoint continues bit for bit where the
interrupted run stood, so a resumed run ends with the Pareto set of an uninterrupted one.

Constraints go to NSGA-II as constraints, never as penalties
(:mod:`fowt_mdo.optimise.layout`). A population is evaluated ``num_designs`` designs per
model run by :class:`~fowt_mdo.optimise.base.BatchedDriver`; a design whose run raises, or
whose outputs are not finite, is not acceptable.

MPI: under ``mpirun -n N`` rank 0 runs NSGA-II, records and checkpoints, and every
population is spread over the N ranks, each running its share through its own copy of the
model (:mod:`fowt_mdo.optimise.mpi`); the result is the single-process one, bit for bit.
"""

from __future__ import annotations

import logging
import time

import numpy as np
from pymoo.core.problem import Problem

from fowt_mdo.optimise import mpi as driver_mpi
from fowt_mdo.optimise import nsga2_state
from fowt_mdo.optimise.base import BatchedDriver, Stopwatch

logger = logging.getLogger(__name__)


class _ModelProblem(Problem):
    """pymoo problem whose evaluation is the driver's; the callback is not pickled.

    (Checkpoints pickle it under this module and name: moving or renaming it needs an
    entry in :data:`.nsga2_state.MOVED_MODULES`, or the records written so far cannot be
    resumed.)
    """

    def __init__(self, *, n_var, n_obj, n_ieq, n_eq, xl, xu):
        super().__init__(n_var=n_var, n_obj=n_obj, n_ieq_constr=n_ieq, n_eq_constr=n_eq,
                         xl=xl, xu=xu, exclude_from_serialization=["evaluate_batch"])
        self.evaluate_batch = None

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"], out["G"], out["H"] = self.evaluate_batch(np.atleast_2d(x))


class NSGA2Driver(BatchedDriver):
    """Multi-objective NSGA-II (pymoo) driver with per-generation checkpoints.

    Options ``pop_size``, ``generations`` (pymoo ``n_gen``: the initial population counts
    as generation 1), ``seed`` and ``num_designs`` (designs per model run). After
    ``run_driver`` the attributes ``algorithm`` (the pymoo object), ``pareto_ids`` (case
    ids of the final acceptable non-dominated set) and ``pareto`` (``{'X': ..., 'F': ...}``
    arrays of that set) hold the result.
    """

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.algorithm = None
        self.pareto_ids = np.zeros(0, dtype=np.int64)
        self.pareto = {"X": None, "F": None}
        self._checkpoint = None
        self._trusted = False
        self._ranks = None
        self._next_case_id = 0

    def _declare_options(self):
        self.options.declare("pop_size", default=100, types=int, lower=4,
                             desc="NSGA-II population size")
        self.options.declare("generations", default=50, types=int, lower=1,
                             desc="number of generations, the initial population included")
        self.options.declare("seed", default=1, types=int, desc="seed of pymoo's random state")
        super()._declare_options()

    def _get_name(self):
        return "NSGA2"

    def _setup_driver(self, problem):
        """OpenMDAO's set-up; under mpirun, rank 0 also takes charge of the workers now, so
        that they are released at exit even if it never runs (a locked folder, say)."""
        super()._setup_driver(problem)
        self._ranks = driver_mpi.ranks_for(self)

    def resume_from(self, checkpoint: bytes, *, trusted: bool = False) -> None:
        """Continue from a checkpoint (``GenerationReport.checkpoint``) at the next run;
        one not sealed on this machine only if ``trusted`` (:mod:`.checkpoint_seal`)."""
        self._checkpoint = checkpoint
        self._trusted = trusted

    def run(self):
        """Run NSGA-II to its last generation; return True when no design is acceptable.

        Returns
        -------
        bool
            Failure flag (OpenMDAO convention).
        """
        self._check_for_missing_objective()
        layout = self._make_layout()
        if driver_mpi.is_worker():  # under mpirun, ranks > 0 evaluate rank 0's designs
            driver_mpi.serve(self)
            return False
        problem = _ModelProblem(n_var=len(layout.xl), n_obj=layout.width("f"),
                                n_ieq=layout.width("g"), n_eq=layout.width("h"),
                                xl=layout.xl, xu=layout.xu)
        problem.evaluate_batch = self._evaluate_population
        sizes = {"pop_size": self.options["pop_size"], "generations": self.options["generations"]}
        if self._checkpoint is not None:
            self.algorithm = nsga2_state.restore_algorithm(
                self._checkpoint, problem, owner=self.msginfo, trusted=self._trusted, **sizes)
        else:
            self.algorithm = nsga2_state.new_algorithm(problem, seed=self.options["seed"],
                                                       **sizes)
        self._checkpoint = None
        try:
            self._generations(problem)
        finally:
            if self._ranks is not None:
                self._ranks.release()
        self._set_pareto(problem)
        return len(self.pareto_ids) == 0

    def _generations(self, problem):
        """The ask / evaluate / tell loop, one report per generation."""
        algorithm, n_generations = self.algorithm, self.options["generations"]
        cpu_start = time.process_time()
        clock = Stopwatch(first=algorithm.n_gen or 1)
        while algorithm.has_next():
            generation = algorithm.n_gen or 1
            self.case_context.generation = generation
            pop = algorithm.ask()
            if pop is None or len(pop) == 0:  # pymoo found no new offspring: it stops here
                logger.info("NSGA-II stopped after generation %d: no new offspring",
                            generation - 1)
                self._notify(nsga2_state.generation_report(
                    algorithm, generation - 1, n_generations, clock.elapsed(), 0.0, final=True))
                break
            self._next_case_id = first = algorithm.evaluator.n_eval
            algorithm.evaluator.eval(problem, pop)
            pop.set("case_id", first + np.arange(len(pop)))
            nsga2_state.count_acceptable(algorithm, pop)
            algorithm.tell(infills=pop)
            elapsed = clock.elapsed()
            self._notify(nsga2_state.generation_report(
                algorithm, generation, n_generations, elapsed,
                clock.eta(elapsed, generation, n_generations)))
        logger.debug("NSGA-II loop: %.3f s wall, %.3f s CPU in this process",
                     clock.elapsed(), time.process_time() - cpu_start)

    def _evaluate_population(self, x):
        """F, G and H of every row of ``x`` (pymoo's callback), over the MPI ranks if any."""
        n, first = x.shape[0], self._next_case_id
        ids = first + np.arange(n)
        self._next_case_id += n
        if self._ranks is not None and self._ranks.active:
            runs = self._ranks.evaluate(self, x, ids)
            for run in runs:  # made on several ranks: recorded here, in case order
                self.record_run(run)
        else:
            runs = self.evaluate_rows(x, ids, record=True)
        return self.layout.population_values(runs, first, n)

    def _set_pareto(self, problem):
        front = nsga2_state.acceptable_front(self.algorithm)
        if len(front):
            self.pareto_ids = front.get("case_id").astype(np.int64)
            self.pareto = {"X": front.get("X"), "F": front.get("F")}
        else:
            self.pareto_ids = np.zeros(0, dtype=np.int64)
            self.pareto = {"X": np.zeros((0, problem.n_var)), "F": np.zeros((0, problem.n_obj))}
