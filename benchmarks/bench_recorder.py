"""Recorder cost per case: the HDF5 recorder against OpenMDAO's SqliteRecorder; commit
cost against the record's size.

::

    python benchmarks/bench_recorder.py [--repeats 3] [--pop-size 40] [--generations 4]
    python benchmarks/bench_recorder.py --commits [--cases 1000000] [--population 1000]

``--commits`` records a synthetic run of ``--cases`` evaluations, ``--population`` a
generation, of the real model's schema (``tests/test_record_large.py``: its variables,
units, bounds and columns; values from a seeded generator, a 1 MB checkpoint per generation
as pymoo's NSGA-II pickles at population 1000) through :class:`HDF5Recorder`, writing in the
driver's thread (``background=False``) so that every commit is timed alone. It prints the
commit time at 10^4, 10^5 and 10^6 recorded cases (medians of the 10 commits that follow
each mark), the copy-on-write commit of format 1 (:func:`fowt_mdo.recorders.atomic.update`,
3 on a copy of the record) at the same marks, and the whole run's recording time as a
fraction of its evaluation time, estimated from ``--throughput`` designs per second (the
real model's measured rate, ~400 designs/s on 2 workers).

The same NSGA-II run (same problem, same seed, hence the same evaluations) is made with no
recorder, with :class:`fowt_mdo.recorders.HDF5Recorder` and with ``om.SqliteRecorder``
attached to the driver, on two models:

- ``toy``: a two-variable analytic problem (``tests/toy_problem.py``) whose evaluation costs
  almost nothing, so that the recorder's cost is the whole difference;
- ``slack``: the real model (slack catenary, Hs = 6 m, 30 frequencies), for evaluations per
  second.

For each it reports evaluations per second; the recording cost per case in the driver's
thread, measured around ``Driver.record_iteration`` (OpenMDAO's gathering of the values
plus every recorder) and around the HDF5 recorder's per-generation commit call; the time of
the HDF5 writes themselves ("HDF5 writes": the commits, journaled in place, on the recorder's
worker thread, overlapping the next generation's evaluations, except for the last
generation); and the wall-time overhead per case against the run without a recorder.
Medians over ``--repeats`` runs.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import openmdao.api as om

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from toy_problem import build_toy  # noqa: E402

from fowt_mdo.recorders import HDF5Recorder  # noqa: E402
from fowt_mdo.study.spec import Study, classify  # noqa: E402

KINDS = ("none", "hdf5", "sqlite")


def _problem(model, pop_size, generations, batch):
    if model == "toy":
        return build_toy(pop_size=pop_size, generations=generations, seed=3), None
    study = Study("bench_slack", mooring="slack", water_depth=200.0, hs=6.0,
                  line_tension_t=(40.0, 60.0), radius=(9.0, 10.5), draft=(36.0, 43.0),
                  pop_size=pop_size, generations=generations, seed=3,
                  omega=np.linspace(0.1, 3.5, 30), batch=batch)
    return study.build(), study


def run_once(model, kind, folder, pop_size, generations, batch=False):
    """One run; return (cases, wall seconds, recording seconds in the driver's thread,
    seconds of HDF5 writes, on the recorder's worker thread but for the last)."""
    prob, study = _problem(model, pop_size, generations, batch)
    rec = None
    if kind.startswith("hdf5"):
        columns = study.recorder_columns() if study else None
        rec = HDF5Recorder(folder / f"{model}.h5", run_info={"name": model}, columns=columns,
                           classify=classify if study else None)
    elif kind == "sqlite":
        rec = om.SqliteRecorder(str(folder / f"{model}.sql"), record_viewer_data=False)
    if rec is not None:
        prob.driver.add_recorder(rec)
    prob.setup()
    if study is not None:
        study.set_fixed_inputs(prob)
    spent = [0.0]
    record_iteration = prob.driver.record_iteration

    def timed():
        t0 = time.perf_counter()
        record_iteration()
        spent[0] += time.perf_counter() - t0

    prob.driver.record_iteration = timed
    t0 = time.perf_counter()
    prob.run_driver()
    wall = time.perf_counter() - t0
    written = 0.0
    if rec is not None and kind.startswith("hdf5"):
        spent[0] += rec.timing["commit"]
        written = rec.timing["write"]
    cases = prob.driver.algorithm.evaluator.n_eval
    prob.cleanup()
    return cases, wall, spent[0], written


def bench(model, repeats, pop_size, generations):
    """Medians over ``repeats`` of every recorder kind on ``model``; print a table.

    The comparison evaluates one design per model run (as ``om.pymooDriver`` does); on the
    real model the last row adds the batched evaluation (a generation per model run).
    """
    kinds = KINDS + (("hdf5+batch",) if model != "toy" else ())
    results = {k: [] for k in kinds}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats):
            for kind in kinds:
                folder = Path(tmp) / f"{kind}{i}"
                folder.mkdir()
                results[kind].append(run_once(model, kind, folder, pop_size, generations,
                                              batch=kind.endswith("batch")))
    cases = results["none"][0][0]
    base = statistics.median(r[1] for r in results["none"])
    print(f"\n{model}: population {pop_size}, {generations} generations, {cases} cases, "
          f"median of {repeats}")
    print(f"{'recorder':<10} {'evals/s':>9} {'recording ms/case':>18} {'HDF5 writes':>16} "
          f"{'wall overhead ms/case':>22}")
    for kind in kinds:
        wall = statistics.median(r[1] for r in results[kind])
        rec = statistics.median(r[2] for r in results[kind]) / cases * 1e3
        write = statistics.median(r[3] for r in results[kind]) / cases * 1e3
        over = (wall - base) / cases * 1e3
        print(f"{kind:<10} {cases / wall:9.1f} {rec:18.3f} {write:16.3f} {over:22.3f}")


def _cow_commit(record: Path, population: int, checkpoint) -> float:
    """Seconds of one format-1 commit (copy-on-write of the whole file) on a copy."""
    from fowt_mdo.recorders import atomic, journal, schema

    copy = record.with_name("cow.h5")
    shutil.copy(record, copy)
    journal.settle(copy)

    def write(f):  # the recorder's commit: a generation of rows, the checkpoint replaced
        rows = f["cases"][-population:]
        rows["case_id"] += population
        schema.append_rows(f["cases"], rows)
        schema.replace_rows(f["checkpoint"], checkpoint)
        f.attrs["n_cases"] = int(f.attrs["n_cases"]) + len(rows)

    t0 = time.perf_counter()
    atomic.update(copy, write)
    seconds = time.perf_counter() - t0
    copy.unlink()
    return seconds


def bench_commits(total: int, population: int, throughput: float) -> None:
    """Commit time against the record's size, and the recording overhead of a whole run."""
    from test_record_large import record_cases, synthetic_recorder

    from fowt_mdo.optimise.base import GenerationReport

    marks = [m for m in (10**4, 10**5, 10**6) if m <= total]
    rng = np.random.default_rng(1)
    checkpoint = rng.integers(0, 256, 10**6, dtype=np.uint8).tobytes()
    with tempfile.TemporaryDirectory() as tmp:
        record = Path(tmp) / "record.h5"
        rec = synthetic_recorder(record, run_info={"name": "bench"}, background=False)
        writes, cow, n_eval, generation = [], {}, 0, 0
        while n_eval < total:
            generation += 1
            ids = np.arange(n_eval, n_eval + population)
            record_cases(rec, rng, generation, ids)
            n_eval += population
            before = rec.timing["write"]
            rec.commit_generation(GenerationReport(
                generation, 0, n_eval, n_eval // 2, 10, 0.0, 0.0,
                {"case_id": ids, "rank": np.zeros(population, int),
                 "crowding": np.zeros(population)}, ids[:10], checkpoint, n_eval >= total))
            writes.append((n_eval, rec.timing["write"] - before))
            for mark in marks:
                if n_eval - population < mark <= n_eval and mark not in cow:
                    cow[mark] = statistics.median(_cow_commit(
                        record, population, np.frombuffer(checkpoint, np.uint8))
                        for _ in range(3))
        size = record.stat().st_size
    print(f"\ncommits: {n_eval} cases of the real schema, population {population}, "
          f"record {size / 1e6:.0f} MB ({size / n_eval:.0f} B a case)")
    print(f"{'cases recorded':>15} {'journaled commit ms':>20} {'copy-on-write ms':>17}")
    for mark in marks:
        after = [w for n, w in writes if mark < n <= mark + 10 * population] or [writes[-1][1]]
        print(f"{mark:>15} {statistics.median(after) * 1e3:20.1f} {cow[mark] * 1e3:17.0f}")
    recording = rec.timing["record"] + rec.timing["commit"]
    evaluation = n_eval / throughput
    print(f"whole run: recording {recording:.1f} s in the driver's thread (of which commits "
          f"{rec.timing['write']:.1f} s), evaluation ~{evaluation:.0f} s at {throughput:g} "
          f"designs/s (estimated): overhead {recording / evaluation:.2%}")


def main(argv=None):
    """Command line of the benchmark."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--pop-size", type=int, default=40, help="population of the real model")
    p.add_argument("--generations", type=int, default=4)
    p.add_argument("--skip-real", action="store_true", help="only the toy problem")
    p.add_argument("--commits", action="store_true", help="commit cost against record size")
    p.add_argument("--cases", type=int, default=10**6)
    p.add_argument("--population", type=int, default=1000)
    p.add_argument("--throughput", type=float, default=400.0,
                   help="designs per second of the real model, to estimate evaluation time")
    args = p.parse_args(argv)
    if args.commits:
        bench_commits(args.cases, args.population, args.throughput)
        return
    bench("toy", args.repeats, 100, 10)
    if not args.skip_real:
        bench("slack", args.repeats, args.pop_size, args.generations)


if __name__ == "__main__":
    main()
