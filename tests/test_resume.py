"""Interrupted-then-resumed runs end exactly where uninterrupted runs of the same seed end."""

import contextlib
import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import real_runs
import toy_problem
from toy_problem import build_toy, run_toy

from fowt_mdo import cli
from fowt_mdo.recorders import HDF5Recorder, journal, load_checkpoint, read_metadata, read_run

TESTS = Path(__file__).parent


def _assert_same_run(a, b):
    for x, y in zip(real_runs.comparable(a), real_runs.comparable(b)):
        pd.testing.assert_frame_equal(x, y)


class _Stop(Exception):
    pass


def _interrupted_toy(path, after, generations=6):
    """Run the toy problem and stop it (an exception) once generation ``after`` is saved."""
    def stop(report):
        if report.generation == after:
            raise _Stop

    prob = build_toy(generations=generations)
    prob.driver.add_recorder(HDF5Recorder(path, run_info={"name": "toy"}))
    prob.driver.add_generation_listener(stop)
    prob.setup()
    with pytest.raises(_Stop):
        prob.run_driver()
    prob.cleanup()  # as at interpreter exit: the generation being written is finished


@pytest.fixture(scope="module")
def toy_reference(tmp_path_factory):
    path = tmp_path_factory.mktemp("toy") / "reference.h5"
    run_toy(path)
    return read_run(path)


@pytest.mark.parametrize("after", [1, 3, 5])
def test_toy_resume_equals_uninterrupted(tmp_path, toy_reference, after):
    path = tmp_path / "record.h5"
    _interrupted_toy(path, after)
    assert read_metadata(path)["last_generation"] == after
    prob = run_toy(path, resume=True)
    # nothing already recorded is evaluated again: one model run per remaining case
    assert prob.driver.iter_count == len(toy_reference.cases) - len(
        toy_reference.cases.query(f"generation <= {after}"))
    _assert_same_run(read_run(path), toy_reference)


def test_resume_may_extend_the_run(tmp_path):
    run_toy(tmp_path / "long.h5", generations=9)
    run_toy(tmp_path / "short.h5", generations=6)
    run_toy(tmp_path / "short.h5", resume=True, generations=9)
    _assert_same_run(read_run(tmp_path / "short.h5"), read_run(tmp_path / "long.h5"))


def test_checkpoint_refuses_another_problem(tmp_path):
    run_toy(tmp_path / "record.h5", generations=2)
    prob = build_toy(pop_size=16)
    prob.setup()
    prob.driver.resume_from(load_checkpoint(tmp_path / "record.h5"))
    with pytest.raises(RuntimeError, match="population 12, not 16"):
        prob.run_driver()


def test_checkpoint_written_before_the_layers_resumes(tmp_path, monkeypatch):
    """A record whose checkpoint names the problem class where it lived before the package
    was layered (``fowt_mdo.driver._ModelProblem``) resumes to the uninterrupted run."""
    import pickle
    import types

    from fowt_mdo.optimise import nsga2

    run_toy(tmp_path / "long.h5", generations=4)
    run_toy(tmp_path / "old.h5", generations=2)
    from fowt_mdo.optimise.checkpoint_seal import unseal

    algorithm = pickle.loads(unseal(load_checkpoint(tmp_path / "old.h5")))
    old_home = types.ModuleType("fowt_mdo.driver")
    old_home._ModelProblem = nsga2._ModelProblem
    with monkeypatch.context() as mp:   # pickle it as the old layout did
        mp.setitem(sys.modules, "fowt_mdo.driver", old_home)
        mp.setattr(nsga2._ModelProblem, "__module__", "fowt_mdo.driver")
        blob = pickle.dumps(algorithm)
    assert b"fowt_mdo.driver" in blob and "fowt_mdo.driver" not in sys.modules
    monkeypatch.setattr(toy_problem, "load_checkpoint", lambda record: blob)
    run_toy(tmp_path / "old.h5", resume=True, trusted=True, generations=4)
    _assert_same_run(read_run(tmp_path / "old.h5"), read_run(tmp_path / "long.h5"))


def _wait_for(proc, predicate, timeout=120.0):
    start = time.monotonic()
    while not predicate():
        if proc.poll() is not None:
            raise AssertionError(f"the run ended before it could be killed: {proc.returncode}")
        if time.monotonic() - start > timeout:
            proc.kill()
            raise AssertionError("timed out waiting for the run")
        time.sleep(0.05)


def test_toy_sigkill_in_the_middle_of_a_write(tmp_path, toy_reference):
    path = tmp_path / "record.h5"
    proc = subprocess.Popen([sys.executable, str(TESTS / "toy_problem.py"), str(path),
                             "--pause-in-commit"], stdout=subprocess.PIPE, text=True)
    try:
        for line in proc.stdout:
            if line.strip() == "writing 3":
                os.kill(proc.pid, signal.SIGKILL)
                break
    finally:
        proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    # HDF5 appends the generation to an in-memory overlay (recorders/journal.py): nothing
    # half written reached the disk (the disk write is killed in tests/test_crash_safety.py)
    assert not Path(str(path) + ".tmp").exists() and journal.state(path) == "clean"
    meta = read_metadata(path)  # the record itself is intact, at generation 2
    assert meta["last_generation"] == 2 and meta["n_cases"] == 24
    run_toy(path, resume=True)
    _assert_same_run(read_run(path), toy_reference)


def test_real_run_killed_after_generation_1_resumes_to_the_same_pareto_set(tmp_path):
    ref = real_runs.reference()
    assert ref.code == 0, ref.stderr
    script = real_runs.write_script(tmp_path)
    run_dir = tmp_path / "run"
    record = run_dir / "record.h5"

    def generation_recorded():
        try:
            return record.exists() and read_metadata(record)["last_generation"] >= 1
        except Exception:  # noqa: BLE001 -- replaced between exists() and open: retry
            return False

    proc = subprocess.Popen([sys.executable, "-c", real_runs.PAUSING_MAIN, str(script),
                             "--run-dir", str(run_dir)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait_for(proc, generation_recorded, timeout=150)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=60)
    killed = read_run(record)
    done = killed.metadata["last_generation"]
    assert done == 1 and killed.metadata["status"] == "running"
    assert (run_dir / ".lock").exists()  # left by the dead run: must not block the resume
    assert cli.main([str(script), "--run-dir", str(run_dir), "--resume"]) == 0
    resumed = read_run(record)
    assert resumed.metadata["status"] == "complete"
    _assert_same_run(resumed, read_run(ref.run_dir / "record.h5"))
    assert len(resumed.pareto) > 0
    # what was recorded before the kill was kept, not evaluated again
    before = killed.cases.index
    pd.testing.assert_series_equal(resumed.cases.loc[before, "time"], killed.cases["time"])


OLD_SCRIPT = '''import numpy as np
from fowt_mdo.cli import run
from fowt_mdo.study import Study
study = Study("old_slack", mooring="slack", water_depth=200.0, hs=6.0, radius=(9.0, 10.5),
              draft=(36.0, 43.0), line_tension_t=(40.0, 60.0), pop_size=8, generations={gens},
              seed=7, omega=np.linspace(0.1, 3.5, 30){extra})
if __name__ == "__main__":
    run(study)
'''


def test_record_written_before_the_physics_switch_resumes_as_the_thesis_physics(tmp_path, capsys):
    """A record whose specification has no physics fields (written before the switch) is the
    thesis's model with the system's stability convention: a script saying so resumes it
    to the uninterrupted run's cases; the unchanged script (now the best estimate) is refused
    in one line naming the fields."""
    import json

    import h5py

    thesis = ', physics="thesis", criteria={"stability_convention": "system"}'
    scripts = {}
    for key, gens, extra in (("short", 2, thesis), ("long", 3, thesis), ("old", 3, "")):
        scripts[key] = tmp_path / f"{key}.py"
        scripts[key].write_text(OLD_SCRIPT.format(gens=gens, extra=extra))
    with contextlib.redirect_stdout(io.StringIO()):
        assert cli.main([str(scripts["long"]), "--run-dir", str(tmp_path / "ref")]) == 0
        assert cli.main([str(scripts["short"]), "--run-dir", str(tmp_path / "run")]) == 0
    record = tmp_path / "run" / "record.h5"
    with h5py.File(record, "r+") as f:   # as the release before the switch wrote it
        spec = json.loads(f.attrs["specification"])
        for key in ("physics", "physics_options", "wind_speed"):
            del spec[key]
        spec["criteria"] = {}
        f.attrs["specification"] = json.dumps(spec)
    capsys.readouterr()
    assert cli.main([str(scripts["old"]), "--run-dir", str(tmp_path / "run"), "--resume"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "differs in: criteria, physics" in err[0], err
    with contextlib.redirect_stdout(io.StringIO()):
        assert cli.main([str(scripts["long"]), "--run-dir", str(tmp_path / "run"),
                         "--resume"]) == 0
    _assert_same_run(read_run(record), read_run(tmp_path / "ref" / "record.h5"))
