"""OpenMDAO case recorder writing one crash-safe HDF5 record per optimisation run.

Attach :class:`HDF5Recorder` to a driver (``prob.driver.add_recorder(rec)``). Every model
run is buffered in memory; the driver's ``commit_generation`` hook
(:class:`fowt_mdo.optimise.base.BatchedDriver` calls it once per generation) writes the
buffered cases, the surviving population, the current Pareto set and the algorithm
checkpoint in one atomic commit. The layout is described in :mod:`fowt_mdo.recorders.schema`.

How a commit is made (format version 2; the measurements that chose it are in
``benchmarks/recorder.md``):

- the first commit creates the file copy-on-write (:func:`fowt_mdo.recorders.atomic.update`:
  the image built in memory, written to ``record.h5.tmp``, renamed into place);
- every later commit is journaled in place (:func:`fowt_mdo.recorders.journal.update`): HDF5
  applies the generation to an in-memory overlay of the file; the pages it adds are written
  past the file's end, the committed pages it changes into a checksummed journal after
  them, one ``fsync`` (the commit point), then the journal is copied over the old pages
  and cut off. The cost is what the generation adds plus a few metadata pages, flat in the
  record's size; the rest of the file is never read or rewritten.

At any instant ``record.h5`` therefore holds, as read by :func:`fowt_mdo.recorders.read_run`
(which reads a committed journal and ignores the bytes of an unfinished commit), exactly
the cases of generations ``1..last_generation`` and the checkpoint taken right after the
last of them; the next writer replays or cuts off what a kill left. Cases of an unfinished
generation are lost by design: the checkpoint that would continue from them does not exist,
and a resumed run evaluates them again. ``tests/test_crash_safety.py`` and
``tests/test_record_large.py`` check that runs killed at random moments, and inside writes,
resume to the populations and Pareto set of the uninterrupted run.

Rejected: copy-on-write for every commit (format 1: a commit rewrote the whole file, ~1 s a
commit at 10^6 cases, quadratic over a run); HDF5's SWMR mode (a killed SWMR writer leaves a
file that plain HDF5 refuses to open and that cannot be reopened for writing without
``h5clear``, and a generation's rows, attributes and checkpoint are not committed together).

The commit is paid once per generation, on a worker thread while the next generation is
evaluated (``benchmarks/bench_recorder.py``).
"""

from __future__ import annotations

import functools
import logging
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from openmdao.recorders.case_recorder import CaseRecorder

from fowt_mdo.recorders import atomic, journal, schema
from fowt_mdo.recorders.reader import read_metadata

logger = logging.getLogger(__name__)

@dataclass
class _Var:
    """A recorded OpenMDAO variable: dataset name, role, source key, width per design."""

    key: str
    name: str
    role: str
    source: str
    width: int
    columns: list
    units: str | None
    bounds: dict


class HDF5Recorder(CaseRecorder):
    """Record a driver's evaluations and generations to one HDF5 file, journaled commits.

    Parameters
    ----------
    path : str or pathlib.Path
        The record file (conventionally ``runs/<problem>/record.h5``).
    run_info : dict, optional
        ``name`` (problem name), ``specification`` (dict, stored as JSON) and ``seed``.
    columns : dict, optional
        Column names for multi-column variables, by OpenMDAO name, e.g.
        ``{"merit.margins": CONSTRAINT_NAMES}``.
    classify : callable, optional
        ``classify(values) -> (acceptable, reasons)`` with ``values`` a dict of
        ``(n, width)`` arrays by OpenMDAO name. Default: acceptable when every constraint
        holds its bounds; the reason lists the violated constraints.
    append : bool
        Continue an existing record (resume) instead of starting a new one.
    fsync : bool
        ``fsync`` the file and its folder at every commit (power-loss safety).
    background : bool
        Write each generation on a worker thread while the next one is evaluated (the
        last one is written before ``run_driver`` returns).
    """

    def __init__(self, path, *, run_info=None, columns=None, classify=None, append=False,
                 fsync=True, background=True):
        super().__init__(record_viewer_data=False)
        self.path = Path(path)
        self.run_info = dict(run_info or {})
        self.columns = {k: list(v) for k, v in (columns or {}).items()}
        self.classify = classify
        self.append = append
        self.fsync = fsync
        self.background = background
        #: seconds in the driver's thread: buffering cases (record) and commit calls (commit,
        #: of which wait: waiting for the previous background write); seconds of the writes
        #: themselves (write, on the worker thread when background); cases recorded
        self.timing = {"record": 0.0, "commit": 0.0, "wait": 0.0, "write": 0.0, "cases": 0}
        self._pending = None
        self._pool = None
        self._vars = []
        self._driver_options = {}
        self._buffer = {}
        self._num_designs = 1
        self._generational = False
        self._migrate_from = None  # format version of the record continued, once checked

    # ------------------------------------------------------------------ OpenMDAO API
    def startup(self, recording_requester, comm=None):
        """Learn the driver's variables; called by OpenMDAO at ``final_setup``."""
        super().startup(recording_requester, comm)
        driver = recording_requester
        options = getattr(driver, "options", {})
        try:
            self._num_designs = int(options["num_designs"])
        except KeyError:  # a driver without a batch axis
            self._num_designs = 1
        self._driver_options = {k: options[k] for k in options
                                if isinstance(options[k], (int, float, str, bool))}
        self._vars = self._variables(driver)
        self._reset_buffer()
        schema.package_versions()  # cached: its one-off cost stays out of the first commit

    def _variables(self, driver):
        model = driver._problem().model
        meta_out = model._var_allprocs_abs2meta["output"]
        found, seen = [], set()
        roles = (("design_var", driver._designvars), ("objective", driver._objs),
                 ("constraint", driver._cons))
        for role, metas in roles:
            for name, meta in metas.items():
                key = name.split(".")[-1]
                key = name.replace(".", "/") if key in seen or key in schema.CASE_FIELDS else key
                seen.add(key)
                width = max(1, meta["size"] // self._num_designs)
                cols = self.columns.get(name) or (
                    [key] if width == 1 else [f"{key}[{i}]" for i in range(width)])
                units = meta.get("units") or meta_out.get(meta["source"], {}).get("units")
                bounds = {b: meta.get(b) for b in ("lower", "upper", "equals")
                          if meta.get(b) is not None}
                found.append(_Var(key, name, role, meta["source"], width, cols, units, bounds))
        return found

    def _reset_buffer(self):
        self._buffer = {v.key: [] for v in self._vars}
        self._buffer.update({f: [] for f in ("case_id", "generation", "error",
                                             "eval_seconds", "time")})

    def record_iteration_driver(self, recording_requester, data, metadata):
        """Buffer the designs of one model run (several when the model is batched)."""
        t0 = time.perf_counter()
        ctx = getattr(recording_requester, "case_context", None)
        self._generational = ctx is not None
        if ctx is None:
            ids, generation, error, seconds = [self._counter - 1], 0, "", np.nan
        else:
            ids, generation, error, seconds = (ctx.case_ids, ctx.generation, ctx.error,
                                               ctx.eval_seconds)
        n = len(ids)
        if n == 0:
            return
        outputs = data.get("output", {})
        buf = self._buffer
        for v in self._vars:
            val = outputs.get(v.source)
            if val is None or (error and v.role != "design_var"):
                buf[v.key].append(np.full((n, v.width), np.nan))
            else:
                buf[v.key].append(np.array(val, dtype=float).reshape(-1, v.width)[:n])
        buf["case_id"].append(np.asarray(ids, dtype=np.int64))
        buf["generation"].append(np.full(n, generation, dtype=np.int32))
        buf["error"].extend([error] * n)
        buf["eval_seconds"].append(np.full(n, seconds))
        buf["time"].append(np.full(n, time.time()))
        self.timing["cases"] += n
        self.timing["record"] += time.perf_counter() - t0

    def record_metadata_system(self, system, run_number=None):
        """Nothing: the record keeps the driver's variables, not system options."""

    def record_metadata_solver(self, solver, run_number=None):
        """Nothing: the record keeps the driver's variables, not solver options."""

    def record_derivatives_driver(self, recording_requester, data, metadata):
        """Nothing: NSGA-II uses no derivatives."""

    def record_iteration_system(self, recording_requester, data, metadata):
        """Refuse: this recorder belongs on a driver."""
        raise RuntimeError("HDF5Recorder records drivers only; attach it to prob.driver")

    record_iteration_solver = record_iteration_system
    record_iteration_problem = record_iteration_system

    def shutdown(self):
        """Commit what a driver without generations recorded; NSGA2Driver's unfinished
        generation is dropped on purpose (no checkpoint continues from it)."""
        self.wait()
        if self._buffer.get("case_id") and not self._generational:
            self.commit_generation(_PlainRun(self._counter))
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    # ------------------------------------------------------------------ commits
    def commit_generation(self, report) -> None:
        """Write the buffered cases and one generation (``GenerationReport``) atomically.

        With ``background=True`` the write runs on a worker thread while the driver goes on
        evaluating; the next commit (and the final one, which returns only once written)
        waits for it first and raises any error it met.
        """
        t0 = time.perf_counter()
        self.wait()
        cases = self._take_buffer()
        job = functools.partial(self._commit, cases, report)
        if self.background and not report.final:
            self._pending = self._executor().submit(job)
        else:
            job()
        self.timing["commit"] += time.perf_counter() - t0

    def wait(self) -> None:
        """Block until the commit in progress is written; raise its error if it failed."""
        pending, self._pending = self._pending, None
        if pending is not None:
            t0 = time.perf_counter()
            pending.result()
            self.timing["wait"] += time.perf_counter() - t0

    def _executor(self):
        if self._pool is None:
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="hdf5-commit")
        return self._pool

    def _commit(self, cases, report) -> None:
        t0 = time.perf_counter()
        self._atomic_update(lambda f: self._write_generation(f, cases, report))
        self.timing["write"] += time.perf_counter() - t0
        logger.debug("committed generation %d (%d cases) to %s", report.generation,
                     len(cases), self.path)

    def _take_buffer(self):
        """The buffered cases as one structured array (the row type of ``/cases``)."""
        buf = self._buffer
        ids = np.concatenate(buf["case_id"]) if buf["case_id"] else np.zeros(0, np.int64)
        rows = np.zeros(len(ids), dtype=schema.case_dtype((v.key, v.width) for v in self._vars))
        rows["case_id"] = ids
        if len(ids):
            for v in self._vars:
                rows[v.key] = np.concatenate(buf[v.key]).reshape(rows[v.key].shape)
            for key in ("generation", "eval_seconds", "time"):
                rows[key] = np.concatenate(buf[key])
        rows["error"] = buf["error"]
        rows["acceptable"], rows["reason"] = self._classify(rows)
        self._reset_buffer()
        return rows

    def _classify(self, cases):
        n = len(cases["case_id"])
        if n == 0:
            return np.zeros(0, bool), []
        values = {v.name: cases[v.key].reshape(n, v.width) for v in self._vars}
        if self.classify is not None:
            ok, reasons = self.classify(values)
            ok, reasons = np.asarray(ok, bool).copy(), list(reasons)
        else:
            ok, reasons = _bounds_classify(self._vars, values, n)
        for i, err in enumerate(cases["error"]):
            if err:
                ok[i] = False
                reasons[i] = f"model run failed: {err}"
        return ok, reasons

    def _atomic_update(self, write) -> None:
        if self.append and self.path.exists():
            if self._migrate_from is None:  # the first commit to an existing record
                self._migrate_from = self._check_version()
            journal.update(self.path, write, fsync=self.fsync)
        else:
            atomic.update(self.path, write, create=self._create, fsync=self.fsync)
            self._migrate_from = schema.FORMAT_VERSION
        self.append = True  # every later commit continues this file

    def _check_version(self) -> int:
        """The format version of the record continued (refused if it has no migration)."""
        version = int(read_metadata(self.path)["format_version"])
        schema.check_resumable(self.path, version)
        if version != schema.FORMAT_VERSION:
            logger.info("record %s: format version %d -> %d at this commit (%s)", self.path,
                        version, schema.FORMAT_VERSION, schema.MIGRATIONS[version])
        return version

    def _create(self, f) -> None:
        info = self.run_info
        now = datetime.now(UTC).isoformat(timespec="seconds")
        f.attrs.update({"format": schema.FORMAT, "format_version": schema.FORMAT_VERSION,
                        "problem": str(info.get("name", "")),
                        "specification": schema.to_json(info.get("specification", {})),
                        "seed": int(info.get("seed", -1)), "status": "running",
                        "created": now, "updated": now, "last_generation": 0, "n_cases": 0})
        meta = f.create_group("metadata")
        variables = {v.key: {"role": v.role, "name": v.name, "units": v.units,
                             "columns": v.columns, "bounds": v.bounds} for v in self._vars}
        meta.attrs.update({"constants": schema.to_json(schema.model_constants()),
                           "versions": schema.to_json(schema.package_versions()),
                           "driver": schema.to_json(self._driver_options),
                           "variables": schema.to_json(variables)})
        schema.new_table(f, "cases", schema.case_dtype((v.key, v.width) for v in self._vars))
        schema.new_table(f, "generations", schema.GENERATION_DTYPE)
        schema.new_table(f, "populations", schema.POPULATION_DTYPE)
        schema.new_table(f, "pareto", np.int64)
        f.create_dataset("checkpoint", shape=(0,), maxshape=(None,), dtype=np.uint8,
                         chunks=(1 << 14,))

    def _write_generation(self, f, cases, report) -> None:
        n_cases = int(f.attrs["n_cases"])
        ids = cases["case_id"]
        if len(ids) and ids[0] != n_cases:
            raise schema.RecordError(f"record {self.path} holds {n_cases} cases but the run "
                                     f"continues at case {ids[0]}")
        schema.append_rows(f["cases"], cases)
        if report.generation > int(f.attrs["last_generation"]):
            self._append_generation(f, report)
        schema.replace_rows(f["pareto"], np.asarray(report.pareto_ids, np.int64))
        schema.replace_rows(f["checkpoint"], np.frombuffer(report.checkpoint, dtype=np.uint8))
        if self._migrate_from not in (None, schema.FORMAT_VERSION):
            f.attrs["migrated_from"] = self._migrate_from
        f.attrs.update({
            "format_version": schema.FORMAT_VERSION,
            "specification": schema.to_json(self.run_info.get("specification", {})),
            "n_cases": n_cases + len(ids),
            "last_generation": max(report.generation, int(f.attrs["last_generation"])),
            "status": "complete" if report.final else "running",
            "updated": datetime.now(UTC).isoformat(timespec="seconds")})

    @staticmethod
    def _append_generation(f, report) -> None:
        pop = report.population
        members = np.zeros(len(pop["case_id"]), dtype=schema.POPULATION_DTYPE)
        members["generation"] = report.generation
        for key in ("case_id", "rank", "crowding"):
            members[key] = pop[key]
        schema.append_rows(f["populations"], members)
        schema.append_rows(f["generations"], np.array([(
            report.generation, report.n_eval, report.n_acceptable, report.front_size,
            report.elapsed, time.time())], dtype=schema.GENERATION_DTYPE))


@dataclass
class _PlainRun:
    """Stands in for a GenerationReport when a plain driver's run ends."""

    n_eval: int
    generation: int = 0
    n_acceptable: int = 0
    front_size: int = 0
    elapsed: float = 0.0
    population: dict = None
    pareto_ids: tuple = ()
    checkpoint: bytes = b""
    final: bool = True

    def __post_init__(self):
        self.population = {"case_id": [], "rank": [], "crowding": []}


def _bounds_classify(variables, values, n):
    """Acceptable when every constraint holds its lower/upper/equals bound."""
    ok = np.ones(n, bool)
    reasons = [[] for _ in range(n)]
    for v in variables:
        if v.role != "constraint":
            continue
        bad = schema.bounds_violated(values[v.name], v.bounds)
        for i, j in zip(*np.nonzero(bad)):
            reasons[i].append(f"{v.columns[j]} violated")
        ok &= ~np.any(bad, axis=1)
    return ok, ["; ".join(dict.fromkeys(r)) for r in reasons]
