"""A run SIGKILLed in a commit of a large record (> 100 MB) resumes to the uninterrupted run.

The run is synthetic so that it reaches 100 MB in seconds: :class:`HDF5Recorder` records
cases of the real model's schema (the variables, units, bounds and columns of
``tests/data/record_v1_e2e_slack.h5``: 8 variables, 26 columns) made by a seeded generator,
not by the model; its "optimiser" is that generator, whose state is the checkpoint (plain
numbers), so a resumed run continues exactly where the record says the run was. Generation
1 holds ``FIRST`` cases (the record's bulk), every later one ``POP``. Run as a script it is
one such run (``python test_record_large.py RECORD [--resume]``); the test kills one in the
middle of the journaled commit of generation 2, half of its journal copied over the record
(the commit-pause hook), and resumes it.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from fowt_mdo.optimise.base import GenerationReport
from fowt_mdo.recorders import HDF5Recorder, journal, load_checkpoint, read_metadata, read_run
from fowt_mdo.recorders.hdf5_recorder import _Var
from fowt_mdo.recorders.journal import PAUSE_ENV

SCHEMA = Path(__file__).parent / "data" / "record_v1_e2e_slack.h5"
FIRST, POP, GENERATIONS = 300_000, 2_000, 4
MIN_BYTES = 100e6
PAUSE = 30.0  # seconds the killed run sleeps in its commit: the kill comes long before


def _variables():
    """The real model's recorded variables (from a real record's metadata)."""
    meta = read_metadata(SCHEMA)["variables"]
    return [_Var(key, v["name"], v["role"], v["name"], len(v["columns"]), v["columns"],
                 v["units"], v["bounds"]) for key, v in sorted(meta.items())]


def _classify(values):
    """Vectorised stand-in for the model's classification (margins >= 0, flags <= 0)."""
    ok = (values["merit.margins"] >= 0).all(axis=1) & (values["merit.flags"] <= 0).all(axis=1)
    return ok, np.where(ok, "", "margin_heel violated; static pitch above the limit").tolist()


def synthetic_recorder(record: Path, **options) -> HDF5Recorder:
    """An :class:`HDF5Recorder` of the real model's variables, without a driver."""
    rec = HDF5Recorder(record, classify=_classify, **options)
    rec._vars = _variables()  # what startup() learns from an OpenMDAO driver
    rec._reset_buffer()
    return rec


def record_cases(rec: HDF5Recorder, rng, generation: int, ids) -> None:
    """Hand ``rec`` one model run of cases ``ids`` (values from ``rng``), as a driver does."""
    outputs = {v.source: rng.standard_normal((len(ids), v.width)) for v in rec._vars}
    context = SimpleNamespace(case_ids=ids, generation=generation, error="", eval_seconds=0.0)
    rec.record_iteration_driver(SimpleNamespace(case_context=context), {"output": outputs}, {})


def run(record: Path, resume: bool) -> None:
    """One synthetic run to ``GENERATIONS`` generations, resumed from the record if asked."""
    rec = synthetic_recorder(record, run_info={"name": "large", "specification": {"pop": POP},
                                               "seed": 1}, append=resume)
    rng = np.random.Generator(np.random.PCG64(2026))
    start, n_eval = 1, 0
    if resume:
        state = json.loads(load_checkpoint(record))
        rng.bit_generator.state, start, n_eval = state["rng"], state["next"], state["n_eval"]
    t0 = time.perf_counter()
    for generation in range(start, GENERATIONS + 1):
        n = FIRST if generation == 1 else POP
        ids = np.arange(n_eval, n_eval + n)
        record_cases(rec, rng, generation, ids)
        n_eval += n
        survivors = np.sort(rng.choice(ids, POP, replace=False))
        population = {"case_id": survivors, "rank": rng.integers(0, 5, POP),
                      "crowding": rng.random(POP)}
        acceptable = int(rng.integers(n_eval))
        state = {"rng": rng.bit_generator.state, "next": generation + 1, "n_eval": n_eval}
        rec.commit_generation(GenerationReport(
            generation=generation, n_generations=GENERATIONS, n_eval=n_eval,
            n_acceptable=acceptable, front_size=10, elapsed=time.perf_counter() - t0,
            eta=0.0, population=population, pareto_ids=survivors[:10],
            checkpoint=json.dumps(state).encode(), final=generation == GENERATIONS))
        print(f"generation {generation}", flush=True)
    rec.shutdown()


def _comparable(r):
    """Everything but wall times."""
    return (r.cases.drop(columns=["eval_seconds", "time"]), r.populations, r.pareto.index,
            r.generations.drop(columns=["elapsed", "time"]))


def _child(record, *args, env=None):
    return subprocess.Popen([sys.executable, __file__, str(record), *args],
                            stdout=subprocess.PIPE, text=True, env=env)


@pytest.mark.end_to_end
def test_a_kill_in_a_commit_of_a_large_record_resumes_exactly(tmp_path):
    reference, record = tmp_path / "reference.h5", tmp_path / "record.h5"
    uninterrupted = _child(reference)
    env = {**os.environ, PAUSE_ENV: str(PAUSE)}
    killed = _child(record, env=env)
    try:
        lines = []
        for line in killed.stdout:  # generation 1 (the bulk) is committed ...
            lines.append(line)
            if line.startswith("generation 2"):
                break
        deadline = time.monotonic() + 60
        while journal.state(record) != "journal":  # ... and generation 2's commit paused
            assert killed.poll() is None and time.monotonic() < deadline, lines
            time.sleep(0.01)
        inode = record.stat().st_ino
        os.kill(killed.pid, signal.SIGKILL)
    finally:
        killed.kill()
        killed.wait(timeout=60)
    assert uninterrupted.wait(timeout=300) == 0
    assert record.stat().st_size >= MIN_BYTES and record.stat().st_ino == inode
    assert journal.state(record) == "journal"  # the record half overwritten by its journal
    meta = read_metadata(record)  # and read as generation 2, whole
    assert meta["last_generation"] == 2 and meta["n_cases"] == FIRST + POP
    kept = read_run(record).cases["time"]
    resumed = _child(record, "--resume")
    assert resumed.wait(timeout=300) == 0
    assert record.stat().st_ino == inode  # appended in place, never rewritten
    ref, run_ = read_run(reference), read_run(record)
    assert run_.metadata["status"] == "complete" and len(run_.cases) == FIRST + 3 * POP
    for a, b in zip(_comparable(run_), _comparable(ref)):
        if isinstance(a, pd.DataFrame):
            pd.testing.assert_frame_equal(a, b, check_exact=True)
        else:
            np.testing.assert_array_equal(a, b)
    pd.testing.assert_series_equal(run_.cases.loc[kept.index, "time"], kept)  # not redone


if __name__ == "__main__":
    run(Path(sys.argv[1]), resume="--resume" in sys.argv[2:])
