"""The batched-driver base: evaluate designs on the model, record the cases, report.

:class:`BatchedDriver` is what :class:`fowt_mdo.optimise.nsga2.NSGA2Driver` and
:class:`fowt_mdo.optimise.sweep.SweepDriver` share. Both evaluate rows of designs
``num_designs`` at a time (the model's batch axis, :class:`fowt_mdo.optimise.layout.Layout`):

- a short last batch is padded with copies of its last design, which are neither returned
  nor recorded;
- a batch whose model run raises is split in halves and run again, down to single designs,
  so that a failing design cannot spoil the others (a raising run is recorded only for a
  single design, with its error);
- each run is handed to the recorders with the driver's :class:`CaseContext` (which cases,
  which generation, the error, the wall time), on this process or, for a run made on
  another MPI rank, afterwards (:meth:`BatchedDriver.record_run`);
- after every generation (a sweep's batch) a :class:`GenerationReport` goes to each
  recorder's ``commit_generation``, then to the listeners.

So the HDF5 recorder, resume and the reader (:mod:`fowt_mdo.recorders`) serve both drivers.
"""

from __future__ import annotations

import contextlib
import logging
import time
from dataclasses import dataclass, field

import numpy as np
from openmdao.core.driver import Driver, RecordingDebugging

from fowt_mdo.optimise.layout import Layout

logger = logging.getLogger(__name__)


@dataclass
class CaseContext:
    """What the driver is evaluating, for recorders (``driver.case_context``).

    Attributes
    ----------
    generation : int
        Generation being evaluated (1 = the initial population).
    case_ids : numpy.ndarray
        Case id of each real design of this model run (rows beyond are padding).
    error : str
        ``''``, or the exception the model run raised (``"Type: message"``).
    eval_seconds : float
        Wall time of this model run divided by its number of real designs [s].
    """

    generation: int = 0
    case_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    error: str = ""
    eval_seconds: float = 0.0


@dataclass
class GenerationReport:
    """One completed generation, as handed to recorders and listeners.

    Attributes
    ----------
    generation, n_generations : int
        The generation just completed (1-based) and the total planned.
    n_eval, n_acceptable : int
        Evaluations and acceptable evaluations so far (the whole run, resumed or not).
    front_size : int
        Acceptable non-dominated designs in the current population.
    elapsed, eta : float
        Wall time of this process's run so far and its estimate of the time left [s].
    population : dict of numpy.ndarray
        ``case_id``, ``rank`` and ``crowding`` of the surviving population.
    pareto_ids : numpy.ndarray
        Case ids of the acceptable non-dominated designs of the population.
    checkpoint : bytes
        The pickled pymoo algorithm after this generation.
    final : bool
        True for the last generation of the run.
    """

    generation: int
    n_generations: int
    n_eval: int
    n_acceptable: int
    front_size: int
    elapsed: float
    eta: float
    population: dict
    pareto_ids: np.ndarray
    checkpoint: bytes
    final: bool


@dataclass
class ModelRun:
    """One model run over consecutive designs of a population, as its results travel.

    Attributes
    ----------
    ids : numpy.ndarray
        Case ids of its (real, not padding) designs.
    desvars : dict
        Design variable values by driver name, ``(n, width)`` arrays in model units.
    responses : dict or None
        ``{"f": objectives, "c": constraints}``, each ``(n, width)`` arrays by driver name;
        None when the run raised.
    error : str
        ``''``, or the exception the run raised (``"Type: message"``).
    seconds : float
        Wall time of the run divided by its number of designs [s].
    extras : dict
        What the run listeners returned for it, by the listener's ``key`` (travels with the
        run from a worker rank to rank 0, :meth:`BatchedDriver.add_run_listener`).
    """

    ids: np.ndarray
    desvars: dict
    responses: dict | None
    error: str = ""
    seconds: float = 0.0
    extras: dict = field(default_factory=dict)


class Stopwatch:
    """Wall time since a run started and its estimate of the time left.

    Parameters
    ----------
    first : int
        The first generation this process evaluates (later than 1 when resumed).
    """

    def __init__(self, first: int = 1):
        self.first = first
        self.start = time.perf_counter()

    def elapsed(self) -> float:
        """Seconds since the start."""
        return time.perf_counter() - self.start

    def eta(self, elapsed: float, generation: int, n_generations: int) -> float:
        """Seconds left after ``generation``, at the mean pace of the generations so far."""
        return elapsed / (generation - self.first + 1) * (n_generations - generation)


class BatchedDriver(Driver):
    """An OpenMDAO driver that evaluates rows of designs, ``num_designs`` per model run.

    Subclasses set :attr:`optimization`, make :attr:`layout` (:meth:`_make_layout`) before
    evaluating, and call :meth:`_notify` once per generation.
    """

    #: whether the driver optimises (OpenMDAO's ``supports["optimization"]``)
    optimization = True

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        sup = self.supports
        sup["optimization"] = self.optimization
        for key in ("inequality_constraints", "equality_constraints", "two_sided_constraints",
                    "multiple_objectives"):
            sup[key] = True
        for key in ("gradients", "integer_design_vars", "distributed_design_vars"):
            sup[key] = False
        sup._read_only = True
        self.case_context = CaseContext()
        self.layout = None
        self._listeners = []
        self._run_listeners = []

    def _declare_options(self):
        self.options.declare("num_designs", default=1, types=int, lower=1,
                             desc="designs evaluated per model run (the model's batch axis)")

    def check_relevance(self):
        """Skip OpenMDAO's derivative-based relevance check: these drivers use no derivatives."""

    def add_generation_listener(self, listener) -> None:
        """Call ``listener(report)`` (a :class:`GenerationReport`) after every generation,
        once the recorders committed it: progress reports."""
        self._listeners.append(listener)

    def add_run_listener(self, listener) -> None:
        """Call ``listener(case_ids)`` after every model run of this process that did not raise.

        The model holds that run's outputs at that moment: its first ``len(case_ids)``
        rows are those designs, the rest padding. (A listener may re-run a downstream
        component, e.g. the criteria under another option, and must restore it.) What it
        returns, if not None, is kept in the run's ``extras`` under the listener's ``key``
        attribute, so that a run made on a worker rank carries it to rank 0.
        """
        self._run_listeners.append(listener)

    def _make_layout(self) -> Layout:
        self.layout = Layout(self)
        return self.layout

    def _notify(self, report) -> None:
        """Hand a generation's report to the committing recorders, then to the listeners."""
        for recorder in self._rec_mgr:
            commit = getattr(recorder, "commit_generation", None)
            if commit is not None:
                commit(report)
        for listener in self._listeners:
            listener(report)

    # ------------------------------------------------------------------ evaluation
    def evaluate_rows(self, x, ids, *, record=True) -> list:
        """Evaluate the designs ``x`` in model runs of ``num_designs``, failures split off.

        A batch whose model run raises is split in halves and run again, down to single
        designs; the result lists the runs that count, in case order.

        Parameters
        ----------
        x : numpy.ndarray
            ``(n, n_var)`` design vectors (:attr:`layout` ``x``).
        ids : numpy.ndarray
            Their case ids.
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
            rows = todo.pop(0)  # in order: cases are recorded by increasing id
            run = self._run_rows(x[rows], ids[rows], record)
            if run.responses is None and rows.stop - rows.start > 1:
                logger.debug("cases %d-%d raised together; splitting", ids[rows.start],
                             ids[rows.stop - 1])
                mid = (rows.start + rows.stop) // 2
                todo[:0] = [slice(rows.start, mid), slice(mid, rows.stop)]
            else:
                runs.append(run)
        return runs

    def _run_rows(self, rows, ids, record) -> ModelRun:
        """One model run over ``rows`` (padded to ``num_designs``) as a :class:`ModelRun`."""
        nb, n = self.options["num_designs"], len(rows)
        padded = np.concatenate([rows, np.repeat(rows[-1:], nb - n, axis=0)])
        for s in self.layout.slots["x"]:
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
            except Exception as err:  # noqa: BLE001 -- a failing design must not stop the run
                ctx.error = f"{type(err).__name__}: {err}".splitlines()[0]
                if n > 1:  # retried in halves: those runs are recorded instead
                    ctx.case_ids = ctx.case_ids[:0]
            ctx.eval_seconds = (time.perf_counter() - t0) / n
        if ctx.error:
            logger.debug("cases %s: %s", ids, ctx.error)
        desvars = {name: np.array(val, float).reshape(nb, -1)[:n] for name, val in
                   self.get_design_var_values(driver_scaling=False).items()}
        responses = None if ctx.error else self._response_values(n)
        run = ModelRun(np.asarray(ids), desvars, responses, ctx.error, ctx.eval_seconds)
        if responses is not None:
            for listener in self._run_listeners:
                value = listener(ctx.case_ids)
                if value is not None:
                    run.extras[getattr(listener, "key", type(listener).__name__)] = value
        return run

    def _response_values(self, n) -> dict:
        """Objectives and constraints of the first ``n`` designs of the last model run."""
        nb = self.options["num_designs"]
        out = {}
        for key, values in (("f", self.get_objective_values(driver_scaling=False)),
                            ("c", self.get_constraint_values(driver_scaling=False))):
            out[key] = {name: np.array(val, float).reshape(nb, -1)[:n]
                        for name, val in values.items()}
        return out

    def record_run(self, run) -> None:
        """Hand a model run made on another MPI rank to this driver's recorders.

        The recorders see what they would have seen had the run been made on this rank: the
        driver's variables by source name, and the driver's ``case_context`` of the run.

        Parameters
        ----------
        run : ModelRun
        """
        ctx = self.case_context
        ctx.case_ids, ctx.error, ctx.eval_seconds = run.ids, run.error, run.seconds
        output = {self._designvars[name]["source"]: val.ravel()
                  for name, val in run.desvars.items()}
        if run.responses is not None:
            for key, metas in (("f", self._objs), ("c", self._cons)):
                for name, val in run.responses[key].items():
                    output[metas[name]["source"]] = val.ravel()
        name = self._get_name()
        meta = self._get_recorder_metadata(name)
        meta.update(success=0 if run.error else 1, msg=run.error)
        self._recording_iter.push((name, self.iter_count))
        try:
            self._rec_mgr.record_iteration(self, {"input": {}, "output": output,
                                                  "residual": {}}, meta)
        finally:
            self._recording_iter.pop()
        self.iter_count += 1
