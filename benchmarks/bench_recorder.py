"""Recorder cost per case: the HDF5 recorder against OpenMDAO's SqliteRecorder.

::

    python benchmarks/bench_recorder.py [--repeats 3] [--pop-size 40] [--generations 4]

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
the HDF5 writes themselves ("HDF5 writes": read, append, write, fsync, rename, on the recorder's
worker thread, overlapping the next generation's evaluations, except for the last
generation); and the wall-time overhead per case against the run without a recorder.
Medians over ``--repeats`` runs.
"""

from __future__ import annotations

import argparse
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


def main(argv=None):
    """Command line of the benchmark."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--pop-size", type=int, default=40, help="population of the real model")
    p.add_argument("--generations", type=int, default=4)
    p.add_argument("--skip-real", action="store_true", help="only the toy problem")
    args = p.parse_args(argv)
    bench("toy", args.repeats, 100, 10)
    if not args.skip_real:
        bench("slack", args.repeats, args.pop_size, args.generations)


if __name__ == "__main__":
    main()
