"""HDF5 recorder and reader: round trip, failures, batching, crash safety, cost, real model."""

import functools
import json
import os
import pickle

import h5py
import numpy as np
import pytest
from toy_problem import build_toy, run_toy

from fowt_mdo import constants
from fowt_mdo.optimise.checkpoint_seal import unseal
from fowt_mdo.physics import criteria
from fowt_mdo.recorders import HDF5Recorder, RecordError, read_run
from fowt_mdo.recorders.reader import read_metadata
from fowt_mdo.study.spec import Study, classify

OMEGA = np.linspace(0.1, 3.5, 30)


def _toy_values(cases):
    x, y = cases["x"].to_numpy(), cases["y"].to_numpy()
    return x**2 + y, (x - 2.0) ** 2 + y, x + y


def test_round_trip_of_a_toy_run(tmp_path):
    path = tmp_path / "record.h5"
    prob = run_toy(path)
    driver = prob.driver
    run = read_run(path, checkpoint=True)
    cases = run.cases
    # every evaluation, numbered in order, with the values the model computed
    assert len(cases) == driver.algorithm.evaluator.n_eval == run.metadata["n_cases"]
    assert list(cases.index) == list(range(len(cases)))
    f1, f2, g = _toy_values(cases)
    np.testing.assert_allclose(cases["f1"], f1, rtol=1e-14)
    np.testing.assert_allclose(cases["f2"], f2, rtol=1e-14)
    np.testing.assert_allclose(cases["g"], g, rtol=1e-14)
    # acceptable exactly where the constraint holds, with the reason otherwise
    np.testing.assert_array_equal(cases["acceptable"], g >= 0.5)
    assert set(cases.loc[~cases["acceptable"], "reason"]) == {"g violated"}
    assert set(cases.loc[cases["acceptable"], "reason"]) == {""}
    # generations, populations, Pareto set and checkpoint
    assert list(run.generations["generation"]) == [1, 2, 3, 4, 5, 6]
    assert list(run.generations["n_eval"]) == list(np.cumsum(
        cases.groupby("generation").size()))
    assert (run.populations.groupby("generation").size() == 12).all()
    assert run.populations["case_id"].isin(cases.index).all()
    np.testing.assert_array_equal(np.sort(run.pareto.index), np.sort(driver.pareto_ids))
    np.testing.assert_allclose(run.pareto.loc[driver.pareto_ids, ["f1", "f2"]],
                               driver.pareto["F"])
    assert run.pareto["acceptable"].all()
    # sealed (fowt_mdo.optimise.checkpoint_seal); pymoo counts the next generation
    assert pickle.loads(unseal(run.checkpoint)).n_gen == 7
    # metadata
    meta = run.metadata
    assert meta["problem"] == "toy" and meta["seed"] == 5 and meta["status"] == "complete"
    assert meta["specification"]["pop_size"] == 12
    assert meta["constants"]["G"] == constants.G
    assert {"numpy", "openmdao", "pymoo", "h5py", "python"} <= set(meta["versions"])
    assert meta["variables"]["x"]["role"] == "design_var"
    assert run.columns == {"design_var": ["x", "y"], "objective": ["f1", "f2"],
                           "constraint": ["g"]}


def test_failed_model_runs_are_recorded_and_the_search_goes_on(tmp_path):
    path = tmp_path / "record.h5"
    prob = run_toy(path, fail_above=2.0)
    cases = read_run(path).cases
    failed = cases["x"] > 2.0
    assert failed.any() and (~failed).any()
    assert not cases.loc[failed, "acceptable"].any()
    assert cases.loc[failed, "reason"].str.startswith("model run failed: RuntimeError").all()
    assert cases.loc[failed, ["f1", "f2", "g"]].isna().all().all()
    assert not cases.loc[~failed, ["f1", "f2", "g"]].isna().any().any()
    assert len(prob.driver.pareto_ids) > 0
    assert (cases.loc[prob.driver.pareto_ids, "x"] <= 2.0).all()


@pytest.mark.parametrize("fail_above", [np.inf, 2.0])
def test_batched_evaluation_equals_one_by_one(tmp_path, fail_above):
    run_toy(tmp_path / "one.h5", fail_above=fail_above)
    run_toy(tmp_path / "batch.h5", fail_above=fail_above, num_designs=5)
    one, batch = read_run(tmp_path / "one.h5").cases, read_run(tmp_path / "batch.h5").cases
    cols = ["generation", "x", "y", "f1", "f2", "g", "acceptable", "reason"]
    assert one[cols].equals(batch[cols])


def test_record_is_always_a_complete_generation_when_a_commit_fails(tmp_path, monkeypatch):
    path = tmp_path / "record.h5"

    class Failing(HDF5Recorder):
        def _write_generation(self, f, cases, report):
            super()._write_generation(f, cases, report)
            if report.generation == 3:
                raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space"):
        run_toy(path, recorder_cls=Failing)
    run = read_run(path)
    assert run.metadata["last_generation"] == 2 and run.metadata["status"] == "running"
    assert len(run.cases) == run.generations["n_eval"].iloc[-1] == 24


def test_reader_refuses_files_that_are_not_records(tmp_path):
    with pytest.raises(RecordError, match="does not exist"):
        read_run(tmp_path / "missing.h5")
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5 at all" * 100)
    with pytest.raises(RecordError, match="not a readable HDF5 file"):
        read_run(junk)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["data"] = [1, 2, 3]
    with pytest.raises(RecordError, match="not a fowt_mdo run record"):
        read_metadata(other)
    good = tmp_path / "good.h5"
    run_toy(good, generations=2)
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(good.read_bytes()[: os.path.getsize(good) // 2])
    with pytest.raises(RecordError):
        read_run(truncated)


def test_real_model_round_trip(tmp_path):
    """A short run of the real model: every margin, flag and reason as criteria says."""
    study = Study("rt_slack", mooring="slack", water_depth=200.0, hs=6.0,
                  line_tension_t=(40.0, 60.0), radius=(9.0, 10.5), draft=(36.0, 43.0),
                  pop_size=4, generations=2, seed=3, omega=OMEGA)
    prob = study.build()
    rec = HDF5Recorder(tmp_path / "record.h5", run_info={
        "name": study.name, "specification": study.to_dict(), "seed": study.seed},
        columns=study.recorder_columns(), classify=classify)
    prob.driver.add_recorder(rec)
    prob.setup()
    study.set_fixed_inputs(prob)
    prob.run_driver()
    run = read_run(tmp_path / "record.h5")
    cases = run.cases
    assert len(cases) == prob.driver.algorithm.evaluator.n_eval
    margins = cases[[f"margin_{c}" for c in criteria.CONSTRAINT_NAMES]].to_numpy()
    flags = cases[[f"flag_{c}" for c in criteria.FLAG_NAMES]].to_numpy()
    np.testing.assert_array_equal(cases["acceptable"], criteria.is_acceptable(margins, flags))
    assert list(cases["reason"]) == [criteria.reason_text(m, f) if not ok else ""
                                     for m, f, ok in zip(margins, flags, cases["acceptable"])]
    # the last generation (one batched model run) is still in the model: exact values
    last = cases[cases["generation"] == 2]
    n = len(last)
    np.testing.assert_array_equal(last["nacelle_rms_acc"],
                                  prob.get_val("merit.nacelle_rms_acc")[:n])
    np.testing.assert_array_equal(last["line_tension"], prob.get_val("line_tension")[:n])
    np.testing.assert_array_equal(last[[f"margin_{c}" for c in criteria.CONSTRAINT_NAMES]],
                                  prob.get_val("merit.margins")[:n])
    assert json.loads(json.dumps(run.metadata["specification"])) == study.to_dict()
    assert Study.from_dict(run.metadata["specification"]) == study


def test_real_model_batched_population_equals_one_by_one(tmp_path):
    runs = {}
    for batch in (False, True):
        study = Study("batch", mooring="slack", water_depth=200.0, hs=6.0,
                      line_tension_t=(40.0, 60.0), radius=(9.0, 10.5), draft=(36.0, 43.0),
                      pop_size=4, generations=1, seed=11, omega=OMEGA, batch=batch)
        prob = study.build()
        path = tmp_path / f"batch_{batch}.h5"
        prob.driver.add_recorder(HDF5Recorder(path, columns=study.recorder_columns(),
                                              classify=classify))
        prob.setup()
        study.set_fixed_inputs(prob)
        prob.run_driver()
        assert prob.driver.iter_count == (1 if batch else 4)
        runs[batch] = read_run(path).cases.drop(columns=["eval_seconds", "time"])
    assert runs[True].equals(runs[False])


def _no_offspring(algorithm):
    """What pymoo's GeneticAlgorithm._infill does when mating yields nothing new."""
    algorithm.termination.force_termination = True


def test_an_early_stop_of_pymoo_completes_the_record(tmp_path):
    """pymoo stops when mating yields no new offspring: the record still ends complete."""
    prob = build_toy(generations=6)
    prob.driver.add_recorder(HDF5Recorder(tmp_path / "record.h5", run_info={"name": "toy"}))

    def no_offspring_after_2(report):
        if report.generation == 2:
            algorithm = prob.driver.algorithm
            algorithm._infill = functools.partial(_no_offspring, algorithm)

    prob.driver.add_generation_listener(no_offspring_after_2)
    prob.setup()
    prob.run_driver()
    run = read_run(tmp_path / "record.h5")
    assert run.metadata["status"] == "complete" and run.metadata["last_generation"] == 2
    assert list(run.generations["generation"]) == [1, 2]
    np.testing.assert_array_equal(np.sort(run.pareto.index), np.sort(prob.driver.pareto_ids))
