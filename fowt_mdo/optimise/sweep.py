"""Full-factorial evaluation of a table of designs as an OpenMDAO driver.

:class:`SweepDriver` evaluates a given list of designs (the thesis's grid,
:mod:`fowt_mdo.study.grid`) through the same model and the same recorders as
:class:`fowt_mdo.optimise.nsga2.NSGA2Driver`: ``num_designs`` designs per ``run_model`` (a short
last batch is padded with copies of its last design, which are neither returned nor
recorded), a ``case_context`` for the recorders, and after every batch a
:class:`fowt_mdo.optimise.base.GenerationReport` handed to each recorder's ``commit_generation``
and to the listeners. So an :class:`fowt_mdo.recorders.HDF5Recorder` writes a sweep in the
very format of an NSGA-II run and :func:`fowt_mdo.recorders.read_run` reads it back:

- ``generation`` of a case is the (1-based) batch that evaluated it;
- ``/generations`` has one row per batch (``front_size``: the non-dominated feasible
  designs found so far);
- ``/populations`` is empty (a sweep has no surviving population) and the checkpoint is
  empty (a sweep does not resume);
- ``/pareto`` holds the feasible non-dominated designs of every case evaluated so far: the
  sweep's Pareto set once the record is complete.

Feasibility is the driver's own, from the constraints' declared bounds (as NSGA-II sees
them: ``lower <= value <= upper``, ``value == equals``) with finite objectives; the
non-dominated set among the feasible designs is :func:`fowt_mdo.optimise.pareto.non_dominated`.

A batch whose model run raises is split in halves and evaluated again, down to single
designs (as NSGA2Driver does); such a design is recorded with its error, infeasible.
"""

from __future__ import annotations

import logging
import time

import numpy as np
from openmdao.core.driver import Driver, RecordingDebugging

from fowt_mdo.optimise.base import CaseContext, GenerationReport, declare_supports, notify
from fowt_mdo.optimise.pareto import non_dominated

logger = logging.getLogger(__name__)


class SweepDriver(Driver):
    """Evaluate every design of a table (``set_designs``), ``num_designs`` per model run.

    Options ``num_designs`` (designs per model run, the model's batch axis) and
    ``description`` (free text stored with the record's driver options). After
    ``run_driver`` the attributes ``objectives`` (n, n_obj), ``feasible`` (n,) and
    ``pareto_ids`` (case numbers of the feasible non-dominated designs) hold the result.
    """

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        declare_supports(self, optimization=False)
        self.case_context = CaseContext()
        self.objectives = np.zeros((0, 0))
        self.feasible = np.zeros(0, bool)
        self.pareto_ids = np.zeros(0, np.int64)
        self._designs = None
        self._listeners = []
        self._run_listeners = []

    def _declare_options(self):
        self.options.declare("num_designs", default=1, types=int, lower=1,
                             desc="designs evaluated per model run (the model's batch axis)")
        self.options.declare("description", default="", types=str,
                             desc="what is swept (stored with the record)")

    def _get_name(self):
        return "Sweep"

    def check_relevance(self):
        """Skip OpenMDAO's derivative-based relevance check: a sweep uses no derivatives."""

    def set_designs(self, designs: dict) -> None:
        """The designs to evaluate: ``{design variable name: (n,) values in model units}``."""
        values = {k: np.asarray(v, float).ravel() for k, v in designs.items()}
        sizes = {len(v) for v in values.values()}
        if len(sizes) != 1:
            raise ValueError(f"designs: every design variable needs as many values, got {sizes}")
        self._designs = values

    def add_batch_listener(self, listener) -> None:
        """Call ``listener(report)`` (a GenerationReport) after every batch, once the
        recorders committed: progress reports."""
        self._listeners.append(listener)

    def add_run_listener(self, listener) -> None:
        """Call ``listener(case_ids)`` after every model run that did not raise.

        The model holds that run's outputs at that moment: its first ``len(case_ids)``
        rows are those designs, the rest padding. (A listener may re-run a downstream
        component, e.g. the criteria under another option, and must restore it.)
        """
        self._run_listeners.append(listener)

    @property
    def n_designs(self) -> int:
        """Number of designs to evaluate."""
        return 0 if self._designs is None else len(next(iter(self._designs.values())))

    # ------------------------------------------------------------------ the loop
    def run(self):
        """Evaluate every design; return True when none is feasible (OpenMDAO convention)."""
        if self._designs is None:
            raise RuntimeError(f"{self.msginfo}: no designs; call set_designs first")
        missing = sorted(set(self._designvars) - set(self._designs))
        if missing:
            raise RuntimeError(f"{self.msginfo}: no values for design variable(s) {missing}")
        n, nb = self.n_designs, self.options["num_designs"]
        self.objectives = np.full((n, sum(self._width(m) for m in self._objs.values())), np.nan)
        self.feasible = np.zeros(n, bool)
        batches = [np.arange(s, min(s + nb, n)) for s in range(0, n, nb)]
        t0 = time.perf_counter()
        for k, rows in enumerate(batches, start=1):
            self.case_context.generation = k
            self._evaluate(rows)
            elapsed = time.perf_counter() - t0
            self._notify(self._report(k, len(batches), rows[-1] + 1, elapsed))
        return not self.feasible.any()

    def _width(self, meta) -> int:
        return meta["size"] // self.options["num_designs"]

    def _evaluate(self, rows) -> None:
        todo = [rows]
        while todo:
            part = todo.pop(0)  # in order: cases are recorded by increasing number
            if self._run_rows(part) or len(part) == 1:
                continue
            logger.debug("cases %d-%d raised together; splitting", part[0], part[-1])
            mid = len(part) // 2
            todo[:0] = [part[:mid], part[mid:]]

    def _run_rows(self, rows) -> bool:
        """One model run over ``rows`` (padded to ``num_designs``); False if it raised."""
        nb = self.options["num_designs"]
        padded = np.concatenate([rows, np.repeat(rows[-1:], nb - len(rows))])
        for name in self._designvars:
            self._set_design_var(name, self._designs[name][padded])
        ctx = self.case_context
        ctx.case_ids, ctx.error = rows.astype(np.int64), ""
        t0 = time.perf_counter()
        with RecordingDebugging(self._get_name(), self.iter_count, self):
            self.iter_count += 1
            try:
                self._run_solve_nonlinear()
            except Exception as err:  # noqa: BLE001 -- a failing design must not stop the sweep
                ctx.error = f"{type(err).__name__}: {err}".splitlines()[0]
                if len(rows) > 1:  # retried in halves: record those runs instead
                    ctx.case_ids = ctx.case_ids[:0]
            ctx.eval_seconds = (time.perf_counter() - t0) / len(rows)
        if ctx.error:
            logger.debug("cases %s: %s", rows, ctx.error)
            return False
        self.objectives[rows], self.feasible[rows] = self._outcome(len(rows))
        for listener in self._run_listeners:
            listener(ctx.case_ids)
        return True

    def _outcome(self, n):
        """Objectives and feasibility of the first ``n`` designs of the last model run."""
        nb = self.options["num_designs"]
        objs = self.get_objective_values(driver_scaling=False)
        f = np.column_stack([np.asarray(objs[k], float).reshape(nb, -1) for k in self._objs])
        ok = np.all(np.isfinite(f), axis=1)
        cons = self.get_constraint_values(driver_scaling=False)
        for name, meta in self._cons.items():
            val = np.asarray(cons[name], float).reshape(nb, -1)
            good = np.isfinite(val)
            if meta["equals"] is not None:
                good &= np.isclose(val, _per_design(meta["equals"], val))
            if meta["lower"] is not None:
                good &= val >= _per_design(meta["lower"], val)
            if meta["upper"] is not None:
                good &= val <= _per_design(meta["upper"], val)
            ok &= np.all(good, axis=1)
        return f[:n], ok[:n]

    def _report(self, batch, n_batches, n_done, elapsed) -> GenerationReport:
        done = np.arange(n_done)
        front = done[non_dominated(self.objectives[:n_done], self.feasible[:n_done])]
        self.pareto_ids = front.astype(np.int64)
        empty = {"case_id": np.zeros(0, np.int64), "rank": np.zeros(0, np.int64),
                 "crowding": np.zeros(0)}
        return GenerationReport(
            generation=batch, n_generations=n_batches, n_eval=int(n_done),
            n_feasible=int(self.feasible[:n_done].sum()), front_size=len(front),
            elapsed=elapsed, eta=elapsed / batch * (n_batches - batch), population=empty,
            pareto_ids=self.pareto_ids, checkpoint=b"", final=batch == n_batches)

    def _notify(self, report) -> None:
        notify(self, report)


def _per_design(bound, val):
    """A constraint bound broadcast to the (designs, width) shape of its values."""
    b = np.asarray(bound, float)
    return b.reshape(val.shape) if b.size == val.size else b.ravel()[: val.shape[1]]
