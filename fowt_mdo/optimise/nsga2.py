"""NSGA-II over an OpenMDAO model, one generation at a time, with a checkpoint per generation.

:class:`NSGA2Driver` is an OpenMDAO driver (so recorders, N2 and the ``openmdao`` command
work on it) that runs pymoo's NSGA-II through its ask/tell interface instead of
``pymoo.optimize.minimize``. That is what ``om.pymooDriver`` cannot do: after every
generation the driver hands each recorder that has a ``commit_generation`` method a
:class:`GenerationReport` holding the surviving population and the pickled algorithm
(population, offspring, termination and its ``numpy.random.Generator``). Unpickling that
checkpoint and calling :meth:`NSGA2Driver.resume_from` continues bit for bit where the
interrupted run stood, so a resumed run ends with the Pareto set of an uninterrupted one.

Constraints go to NSGA-II as constraints (pymoo's ``G <= 0`` / ``H = 0``; its survival and
tournament rank by feasibility first), never as penalties on the objectives: a constraint
``lower=L`` becomes ``G = L - value``, ``upper=U`` becomes ``G = value - U``.

Batched evaluation: with option ``num_designs = n`` every design variable, objective and
constraint has a leading axis of ``n`` designs (the model's ``num_designs`` option), and the
driver evaluates ``n`` individuals per ``run_model``; a short last batch is padded with
copies of its last design, which are neither returned nor recorded. A batch whose model run
raises is split in halves and evaluated again, down to single designs, so that a failing
design cannot spoil the others (a raising run is recorded only for a single design). A
design whose run raises, or whose outputs are not finite, is infeasible.

MPI: under ``mpirun -n N`` rank 0 runs NSGA-II, records and checkpoints, and every
population is spread over the N ranks, each running its share through its own copy of the
model (:mod:`fowt_mdo.optimise.mpi`); the result is the single-process one, bit for bit.

The driver works in model units: design variables and responses must not be scaled
(``ref``, ``scaler``, ...) -- NSGA-II's operators act relative to the bounds anyway.
"""

from __future__ import annotations

import contextlib
import logging
import pickle
import time
from dataclasses import dataclass

import numpy as np
from openmdao.core.driver import Driver, RecordingDebugging
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.termination.max_gen import MaximumGenerationTermination

from fowt_mdo.optimise import mpi as driver_mpi
from fowt_mdo.optimise.base import CaseContext, GenerationReport, ModelRun, declare_supports, notify

logger = logging.getLogger(__name__)

#: objective and constraint value given to a design whose evaluation failed (pymoo needs
#: finite numbers; a violation this large ranks the design behind every real one)
FAILED_VALUE = 1.0e30


def _column(pop, key, missing):
    """``pop.get(key)`` as floats, ``missing`` where pymoo left it unset (infeasible)."""
    return np.array([missing if v is None else v for v in pop.get(key)], dtype=float)


class _ModelProblem(Problem):
    """pymoo problem whose evaluation is the driver's; the callback is not pickled."""

    def __init__(self, *, n_var, n_obj, n_ieq, n_eq, xl, xu):
        super().__init__(n_var=n_var, n_obj=n_obj, n_ieq_constr=n_ieq, n_eq_constr=n_eq,
                         xl=xl, xu=xu, exclude_from_serialization=["evaluate_batch"])
        self.evaluate_batch = None

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"], out["G"], out["H"] = self.evaluate_batch(np.atleast_2d(x))


@dataclass
class _Slot:
    """Where one OpenMDAO variable sits in pymoo's per-design vectors."""

    name: str
    start: int
    width: int
    kind: str = ""          # constraints: 'lower', 'upper' or 'equals'
    bound: np.ndarray | None = None


class NSGA2Driver(Driver):
    """Multi-objective NSGA-II (pymoo) driver with per-generation checkpoints.

    Options ``pop_size``, ``generations`` (pymoo ``n_gen``: the initial population counts
    as generation 1), ``seed`` and ``num_designs`` (designs per model run). After
    ``run_driver`` the attributes ``algorithm`` (the pymoo object), ``pareto_ids`` (case
    numbers of the final feasible non-dominated set) and ``pareto`` (``{'X': ..., 'F': ...}``
    arrays of that set) hold the result.
    """

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        declare_supports(self, optimization=True)
        self.case_context = CaseContext()
        self.algorithm = None
        self.pareto_ids = np.zeros(0, dtype=np.int64)
        self.pareto = {"X": None, "F": None}
        self._checkpoint = None
        self._listeners = []
        self._slots = None
        self._ranks = None

    def _declare_options(self):
        self.options.declare("pop_size", default=100, types=int, lower=4,
                             desc="NSGA-II population size")
        self.options.declare("generations", default=50, types=int, lower=1,
                             desc="number of generations, the initial population included")
        self.options.declare("seed", default=1, types=int, desc="seed of pymoo's random state")
        self.options.declare("num_designs", default=1, types=int, lower=1,
                             desc="designs evaluated per model run (the model's batch axis)")

    def _get_name(self):
        return "NSGA2"

    def _setup_driver(self, problem):
        """OpenMDAO's set-up; under mpirun, rank 0 also takes charge of the workers now, so
        that they are released at exit even if it never runs (a locked folder, say)."""
        super()._setup_driver(problem)
        self._ranks = driver_mpi.ranks_for(self)

    def check_relevance(self):
        """Skip OpenMDAO's derivative-based relevance check: NSGA-II uses no derivatives."""

    def resume_from(self, checkpoint: bytes) -> None:
        """Continue from a checkpoint (``GenerationReport.checkpoint``) at the next run."""
        self._checkpoint = checkpoint

    def add_generation_listener(self, listener) -> None:
        """Call ``listener(report)`` after every generation, once the recorders committed."""
        self._listeners.append(listener)

    # ------------------------------------------------------------------ layout
    def _layout(self):
        """Per-design slots of design variables, objectives and constraints."""
        nb = self.options["num_designs"]

        def per_design(name, meta, what):
            for key, identity in (("total_scaler", 1.0), ("total_adder", 0.0)):
                if meta.get(key) is not None and np.any(np.asarray(meta[key]) != identity):
                    raise RuntimeError(f"{self.msginfo}: {what} '{name}' is scaled; "
                                       "NSGA2Driver works in model units")
            if meta["size"] % nb:
                raise RuntimeError(f"{self.msginfo}: {what} '{name}' has size {meta['size']}, "
                                   f"not a multiple of num_designs={nb}")
            return meta["size"] // nb

        def first_row(value, width):
            return np.broadcast_to(np.asarray(value, float), (nb * width,))[:width]

        slots = {"x": [], "f": [], "g": [], "h": []}
        xl, xu = [], []
        for name, meta in self._designvars.items():
            width = per_design(name, meta, "design variable")
            slots["x"].append(_Slot(name, sum(s.width for s in slots["x"]), width))
            xl.append(first_row(meta["lower"], width))
            xu.append(first_row(meta["upper"], width))
        for name, meta in self._objs.items():
            width = per_design(name, meta, "objective")
            slots["f"].append(_Slot(name, sum(s.width for s in slots["f"]), width))
        for name, meta in self._cons.items():
            width = per_design(name, meta, "constraint")
            bounds = ([("equals", meta["equals"])] if meta["equals"] is not None else
                      [(k, meta[k]) for k in ("lower", "upper") if meta[k] is not None
                       and np.all(np.isfinite(meta[k]))])
            for kind, bound in bounds:
                group = slots["h" if kind == "equals" else "g"]
                group.append(_Slot(name, sum(s.width for s in group), width, kind,
                                   first_row(bound, width)))
        if not slots["x"]:
            raise RuntimeError(f"{self.msginfo}: the problem has no design variables")
        if len(slots["f"]) == 0:
            raise RuntimeError(f"{self.msginfo}: the problem has no objective")
        self._slots = slots
        return np.concatenate(xl), np.concatenate(xu)

    def _width(self, key):
        return sum(s.width for s in self._slots[key])

    # ------------------------------------------------------------------ evaluation
    def _evaluate_population(self, x):
        """Objectives and constraints of every row of ``x`` (pymoo convention)."""
        n = x.shape[0]
        ids = self._next_case_id + np.arange(n)
        self._next_case_id += n
        if self._ranks is not None and self._ranks.active:
            runs = self._ranks.evaluate(self, x, ids)
            for run in runs:  # made on several ranks: recorded here, in case order
                driver_mpi.record_run(self, run)
        else:
            runs = self.evaluate_rows(x, ids, record=True)
        f = np.full((n, self._width("f")), np.nan)
        g = np.full((n, self._width("g")), np.nan)
        h = np.full((n, self._width("h")), np.nan)
        for run in runs:
            if run.responses is not None:
                rows = run.ids - ids[0]
                f[rows], g[rows], h[rows] = self._pymoo_rows(run.responses)
        bad = ~(np.all(np.isfinite(f), axis=1) & np.all(np.isfinite(g), axis=1)
                & np.all(np.isfinite(h), axis=1))
        f[~np.isfinite(f)] = FAILED_VALUE
        g[~np.isfinite(g)] = FAILED_VALUE
        h[~np.isfinite(h)] = FAILED_VALUE
        if g.shape[1]:
            g[bad] = np.maximum(g[bad], FAILED_VALUE)
        elif h.shape[1]:
            h[bad] = FAILED_VALUE
        return f, g, h

    def evaluate_rows(self, x, ids, *, record=True) -> list:
        """Evaluate the designs ``x`` (rows, pymoo order) in batches of ``num_designs``.

        A batch whose model run raises is split in halves and run again, down to single
        designs; the result lists the runs that count, in case order.

        Parameters
        ----------
        x : numpy.ndarray
            ``(n, n_var)`` design vectors.
        ids : numpy.ndarray
            Their case numbers.
        record : bool
            Hand every run to the recorders (False on the worker ranks of an MPI run).

        Returns
        -------
        list of ModelRun
        """
        nb = self.options["num_designs"]
        n = x.shape[0]
        runs = []
        todo = [slice(start, min(start + nb, n)) for start in range(0, n, nb)]
        while todo:
            rows = todo.pop(0)  # in order: cases are recorded by increasing number
            run = self._run_rows(x[rows], ids[rows], record)
            if run.responses is None and rows.stop - rows.start > 1:
                logger.debug("cases %d-%d raised together; splitting", ids[rows.start],
                             ids[rows.stop - 1])
                mid = (rows.start + rows.stop) // 2
                todo[:0] = [slice(rows.start, mid), slice(mid, rows.stop)]
            else:
                runs.append(run)
        return runs

    def _run_rows(self, rows, ids, record):
        """One model run over ``rows`` (padded to ``num_designs``) as a :class:`ModelRun`."""
        nb = self.options["num_designs"]
        padded = np.concatenate([rows, np.repeat(rows[-1:], nb - len(rows), axis=0)])
        for s in self._slots["x"]:
            self._set_design_var(s.name, padded[:, s.start:s.start + s.width].ravel())
        ctx = self.case_context
        ctx.case_ids, ctx.error = np.asarray(ids), ""
        t0 = time.perf_counter()
        recording = RecordingDebugging(self._get_name(), self.iter_count, self) if record \
            else contextlib.nullcontext()
        with recording:
            self.iter_count += 1
            try:
                self._run_solve_nonlinear()
            except Exception as err:  # noqa: BLE001 -- a failing design must not stop NSGA-II
                ctx.error = f"{type(err).__name__}: {err}".splitlines()[0]
                if len(rows) > 1:  # retried design by design: record those runs instead
                    ctx.case_ids = ctx.case_ids[:0]
            ctx.eval_seconds = (time.perf_counter() - t0) / len(rows)
        if ctx.error:
            logger.debug("cases %s: %s", ids, ctx.error)
        n = len(rows)
        desvars = {name: np.array(val, float).reshape(nb, -1)[:n] for name, val in
                   self.get_design_var_values(driver_scaling=False).items()}
        responses = None if ctx.error else self._response_values(n)
        return ModelRun(np.asarray(ids), desvars, responses, ctx.error, ctx.eval_seconds)

    def _response_values(self, n):
        """Objectives and constraints of the first ``n`` designs of the last model run."""
        nb = self.options["num_designs"]
        out = {}
        for key, values in (("f", self.get_objective_values(driver_scaling=False)),
                            ("c", self.get_constraint_values(driver_scaling=False))):
            out[key] = {name: np.array(val, float).reshape(nb, -1)[:n]
                        for name, val in values.items()}
        return out

    def _pymoo_rows(self, responses):
        """F, G, H (pymoo's ``G <= 0``, ``H = 0``) of the designs of one model run."""
        n = len(next(iter(responses["f"].values())))
        out = []
        for key in ("f", "g", "h"):
            arr = np.empty((n, self._width(key)))
            for s in self._slots[key]:
                val = responses["f" if key == "f" else "c"][s.name]
                if s.kind == "lower":
                    val = s.bound - val
                elif s.kind in ("upper", "equals"):
                    val = val - s.bound
                arr[:, s.start:s.start + s.width] = val
            out.append(arr)
        return tuple(out)

    # ------------------------------------------------------------------ the loop
    def _new_algorithm(self, problem):
        algorithm = NSGA2(pop_size=self.options["pop_size"], eliminate_duplicates=True)
        algorithm.setup(problem, termination=("n_gen", self.options["generations"]),
                        seed=self.options["seed"], verbose=False)
        algorithm.data["n_feasible"] = 0
        return algorithm

    def _restore_algorithm(self, problem):
        algorithm = pickle.loads(self._checkpoint)
        old = algorithm.problem
        if (old.n_var, old.n_obj, old.n_ieq_constr, old.n_eq_constr) != (
                problem.n_var, problem.n_obj, problem.n_ieq_constr, problem.n_eq_constr) \
                or not (np.array_equal(old.xl, problem.xl) and np.array_equal(old.xu, problem.xu)):
            raise RuntimeError(f"{self.msginfo}: the checkpoint belongs to another problem")
        if algorithm.pop_size != self.options["pop_size"]:
            raise RuntimeError(f"{self.msginfo}: the checkpoint has population "
                               f"{algorithm.pop_size}, not {self.options['pop_size']}")
        algorithm.problem = problem
        termination = MaximumGenerationTermination(self.options["generations"])
        termination.perc = (algorithm.n_gen - 1) / self.options["generations"]
        algorithm.termination = termination
        logger.info("resuming after generation %d (%d evaluations recorded)",
                    algorithm.n_gen - 1, algorithm.evaluator.n_eval)
        return algorithm

    def run(self):
        """Run NSGA-II to its last generation; return True when no design is feasible.

        Returns
        -------
        bool
            Failure flag (OpenMDAO convention).
        """
        self._check_for_missing_objective()
        xl, xu = self._layout()
        if driver_mpi.is_worker():  # under mpirun, ranks > 0 evaluate rank 0's designs
            driver_mpi.serve(self)
            return False
        problem = _ModelProblem(n_var=len(xl), n_obj=self._width("f"), n_ieq=self._width("g"),
                                n_eq=self._width("h"), xl=xl, xu=xu)
        problem.evaluate_batch = self._evaluate_population
        algorithm = (self._restore_algorithm(problem) if self._checkpoint is not None
                     else self._new_algorithm(problem))
        self._checkpoint = None
        self.algorithm = algorithm
        try:
            self._generations(problem)
        finally:
            if self._ranks is not None:
                self._ranks.release()
        self._set_pareto(problem)
        return len(self.pareto_ids) == 0

    def _generations(self, problem):
        """The ask / evaluate / tell loop, one report per generation."""
        algorithm = self.algorithm
        t_start, cpu_start = time.perf_counter(), time.process_time()
        gen_start = algorithm.n_gen or 1
        while algorithm.has_next():
            generation = algorithm.n_gen or 1
            self.case_context.generation = generation
            pop = algorithm.ask()
            if pop is None or len(pop) == 0:  # pymoo found no new offspring: it stops here
                logger.info("NSGA-II stopped after generation %d: no new offspring",
                            generation - 1)
                self._notify(self._report(generation - 1, time.perf_counter() - t_start, 0.0,
                                          final=True))
                break
            self._next_case_id = first = algorithm.evaluator.n_eval
            ids = first + np.arange(len(pop))
            algorithm.evaluator.eval(problem, pop)
            pop.set("case_id", ids)
            algorithm.data["n_feasible"] += int(np.count_nonzero(pop.get("FEAS")))
            algorithm.tell(infills=pop)
            elapsed = time.perf_counter() - t_start
            done = generation - gen_start + 1
            report = self._report(generation, elapsed,
                                  elapsed / done * (self.options["generations"] - generation))
            self._notify(report)
        logger.debug("NSGA-II loop: %.3f s wall, %.3f s CPU in this process",
                     time.perf_counter() - t_start, time.process_time() - cpu_start)

    def _report(self, generation, elapsed, eta, final=None):
        algorithm = self.algorithm
        pop = algorithm.pop
        pareto = self._pareto_population()
        return GenerationReport(
            generation=generation, n_generations=self.options["generations"],
            n_eval=algorithm.evaluator.n_eval, n_feasible=algorithm.data["n_feasible"],
            front_size=len(pareto), elapsed=elapsed, eta=eta,
            population={"case_id": pop.get("case_id").astype(np.int64),
                        "rank": _column(pop, "rank", -1).astype(np.int64),
                        "crowding": _column(pop, "crowding", np.nan)},
            pareto_ids=pareto.get("case_id").astype(np.int64),
            checkpoint=pickle.dumps(algorithm, protocol=pickle.HIGHEST_PROTOCOL),
            final=not algorithm.has_next() if final is None else final)

    def _pareto_population(self):
        opt = self.algorithm.opt
        if opt is None or len(opt) == 0:
            return self.algorithm.pop[[]]
        return opt[np.asarray(opt.get("FEAS"), bool).ravel()]

    def _notify(self, report):
        notify(self, report)

    def _set_pareto(self, problem):
        pareto = self._pareto_population()
        self.pareto_ids = pareto.get("case_id").astype(np.int64) if len(pareto) else \
            np.zeros(0, dtype=np.int64)
        if len(pareto):
            self.pareto = {"X": pareto.get("X"), "F": pareto.get("F")}
        else:
            self.pareto = {"X": np.zeros((0, problem.n_var)), "F": np.zeros((0, problem.n_obj))}
