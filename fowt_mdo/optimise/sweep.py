"""Full-factorial evaluation of a table of designs as an OpenMDAO driver.

:class:`SweepDriver` evaluates a given list of designs (the thesis's grid,
:mod:`fowt_mdo.study.grid`) through the same model, the same batched evaluation and the
same recorders as :class:`fowt_mdo.optimise.nsga2.NSGA2Driver`
(:class:`fowt_mdo.optimise.base.BatchedDriver`): one batch of ``num_designs`` designs is one
generation of the record. So an :class:`fowt_mdo.recorders.HDF5Recorder` writes a sweep in
the very format of an NSGA-II run and :func:`fowt_mdo.recorders.read_run` reads it back:

- ``generation`` of a case is the (1-based) batch that evaluated it;
- ``/generations`` has one row per batch (``front_size``: the acceptable non-dominated
  designs found so far);
- ``/populations`` is empty (a sweep has no surviving population) and the checkpoint is
  empty (a sweep does not resume);
- ``/pareto`` holds the acceptable non-dominated designs of every case evaluated so far:
  the sweep's Pareto set once the record is complete.

A design is acceptable to the driver when its objectives are finite and its constraints
hold their declared bounds (:func:`fowt_mdo.recorders.schema.bounds_violated`, the record's
default test); the non-dominated set among the acceptable designs is
:func:`fowt_mdo.optimise.pareto.non_dominated`.
A design whose model run raises is recorded with its error, not acceptable.

Under ``mpirun -n N`` the batches go to the ranks as they free up and rank 0 records them in
batch order (:meth:`fowt_mdo.optimise.mpi.Ranks.evaluate_batches`); run listeners run on the
rank that made the run, and what they return reaches rank 0's listeners' ``absorb(run)``.
"""

from __future__ import annotations

import numpy as np

from fowt_mdo.optimise import mpi as driver_mpi
from fowt_mdo.optimise.base import BatchedDriver, GenerationReport, Stopwatch
from fowt_mdo.optimise.pareto import ParetoArchive
from fowt_mdo.recorders.schema import bounds_violated


class SweepDriver(BatchedDriver):
    """Evaluate every design of a table (``set_designs``), ``num_designs`` per model run.

    Options ``num_designs`` (designs per model run, the model's batch axis) and
    ``description`` (free text stored with the record's driver options). After
    ``run_driver`` the attributes ``archive`` (:class:`fowt_mdo.optimise.pareto.ParetoArchive`:
    the front's case ids and objectives, the counts of designs and acceptable ones) and
    ``pareto_ids`` (case ids of the acceptable non-dominated designs) hold the result. The
    driver keeps no per-design array of outputs: its memory is bounded by the batch and the
    front, not by the grid (the record holds every case).
    """

    optimization = False

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.archive = ParetoArchive(0)
        self.pareto_ids = np.zeros(0, np.int64)
        self._designs = None
        self._ranks = None

    def _setup_driver(self, problem):
        """OpenMDAO's set-up; under mpirun, rank 0 also takes charge of the workers now."""
        super()._setup_driver(problem)
        self._ranks = driver_mpi.ranks_for(self)

    def _declare_options(self):
        super()._declare_options()
        self.options.declare("description", default="", types=str,
                             desc="what is swept (stored with the record)")

    def _get_name(self):
        return "Sweep"

    def set_designs(self, designs: dict) -> None:
        """The designs to evaluate: ``{design variable name: (n,) values in model units}``."""
        values = {k: np.asarray(v, float).ravel() for k, v in designs.items()}
        sizes = {len(v) for v in values.values()}
        if len(sizes) != 1:
            raise ValueError(f"designs: every design variable needs as many values, got {sizes}")
        self._designs = values

    @property
    def n_designs(self) -> int:
        """Number of designs to evaluate."""
        return 0 if self._designs is None else len(next(iter(self._designs.values())))

    def run(self):
        """Evaluate every design; return True when none is acceptable (OpenMDAO convention)."""
        x = self._design_rows()
        if driver_mpi.is_worker():  # under mpirun, ranks > 0 evaluate rank 0's batches
            driver_mpi.serve(self)
            return False
        n, nb = self.n_designs, self.options["num_designs"]
        self.archive = ParetoArchive(self.layout.width("f"))
        batches = [slice(s, min(s + nb, n)) for s in range(0, n, nb)]
        ids = np.arange(n, dtype=np.int64)
        clock = Stopwatch()
        if self._ranks is None:
            for k, rows in enumerate(batches, start=1):
                self.case_context.generation = k
                for run in self.evaluate_rows(x[rows], ids[rows]):
                    if run.responses is not None:
                        self._keep(run)
                self._notify(self._report(k, len(batches), rows.stop, clock))
            return self.archive.n_acceptable == 0

        def done(k, runs, remote):
            self.case_context.generation = k + 1
            for run in runs:
                self.record_run(run)
                if remote:
                    for listener in self._run_listeners:
                        if hasattr(listener, "absorb"):
                            listener.absorb(run)
                if run.responses is not None:
                    self._keep(run)
            self._notify(self._report(k + 1, len(batches), batches[k].stop, clock))

        try:
            self._ranks.evaluate_batches(self, x, ids, batches, done)
        finally:
            self._ranks.release()
        return self.archive.n_acceptable == 0

    def _design_rows(self) -> np.ndarray:
        """The designs as ``(n, n_var)`` rows of the layout's design vector."""
        if self._designs is None:
            raise RuntimeError(f"{self.msginfo}: no designs; call set_designs first")
        missing = sorted(set(self._designvars) - set(self._designs))
        if missing:
            raise RuntimeError(f"{self.msginfo}: no values for design variable(s) {missing}")
        layout = self._make_layout()
        x = np.empty((self.n_designs, layout.width("x")))
        for s in layout.slots["x"]:
            x[:, s.start:s.start + s.width] = self._designs[s.name].reshape(-1, s.width)
        return x

    def _keep(self, run) -> None:
        """The designs of a run that did not raise into the archive (objectives,
        acceptability)."""
        nb = self.options["num_designs"]
        f = np.column_stack([run.responses["f"][k] for k in self._objs])
        ok = np.all(np.isfinite(f), axis=1)
        for name, meta in self._cons.items():
            val = run.responses["c"][name]
            bounds = {k: _per_design(meta[k], nb, val) for k in ("lower", "upper", "equals")
                      if meta[k] is not None}
            ok &= ~np.any(bounds_violated(val, bounds), axis=1)
        self.archive.add(run.ids, f, ok)

    def _report(self, batch, n_batches, n_done, clock) -> GenerationReport:
        self.pareto_ids = self.archive.ids.copy()
        front = self.pareto_ids
        empty = {"case_id": np.zeros(0, np.int64), "rank": np.zeros(0, np.int64),
                 "crowding": np.zeros(0)}
        elapsed = clock.elapsed()
        return GenerationReport(
            generation=batch, n_generations=n_batches, n_eval=int(n_done),
            n_acceptable=self.archive.n_acceptable, front_size=len(front),
            elapsed=elapsed, eta=clock.eta(elapsed, batch, n_batches), population=empty,
            pareto_ids=self.pareto_ids, checkpoint=b"", final=batch == n_batches)


def _per_design(bound, nb, val):
    """A constraint bound broadcast to the ``(n, width)`` values of a run's first ``n``
    designs (a bound given per design of the batch, or one for every design)."""
    b = np.asarray(bound, float)
    n, width = val.shape
    return b.reshape(nb, width)[:n] if b.size == nb * width else b.ravel()[:width]
