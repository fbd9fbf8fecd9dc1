"""``run_problem X --polish``: the SLSQP refinement of a recorded Pareto set.

On a copy of the session's short NSGA-II run (``tests/real_runs.py``): the polish records
one row per front design in ``/polish`` and leaves the record's core as it was, every
polished design is acceptable and dominates or equals the design it started from, so the
hypervolume does not fall (and rises where a design moved), ``pareto.csv`` holds both
fronts, a stopped polish resumes without redoing a design (stopped by ``limit`` in
process, and by SIGKILL in a real process), and bad input is one line and exit code 2.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import test_cli

from fowt_mdo import cli
from fowt_mdo.optimise.pareto import OBJECTIVE_COLUMNS, hypervolume
from fowt_mdo.recorders import read_group, read_run
from fowt_mdo.study import gradient, polish

#: the copy of the session's short run, and the one-line check of bad input, of test_cli
ref_copy, _bad = test_cli.ref_copy, test_cli._bad
REPO = Path(__file__).resolve().parents[1]
#: run_problem, as its console script runs it
MAIN = "import sys; from fowt_mdo import cli; sys.exit(cli.main(sys.argv[1:]))"
#: run_problem whose polish sleeps after writing its first design (a test kills it then)
PAUSING_MAIN = """
import sys, time
from fowt_mdo import cli
from fowt_mdo.study import polish

save = polish._save

def pausing(*args, **kwargs):
    save(*args, **kwargs)
    time.sleep(60)

polish._save = pausing
sys.exit(cli.main(sys.argv[1:]))
"""


def test_polish_raises_the_hypervolume_and_records_both_fronts(ref_copy, capsys):
    script, run_dir, record = ref_copy
    before = read_run(record)
    assert len(before.pareto) >= 2
    assert cli.main([str(script), "--polish", "--run-dir", str(run_dir)]) == 0
    out = capsys.readouterr().out
    assert "hypervolume" in out and "Traceback" not in out
    after = read_run(record)
    pd.testing.assert_frame_equal(after.cases, before.cases)  # the core untouched
    group = read_group(record, polish.GROUP)
    assert sorted(group["arrays"]["case_id"]) == sorted(before.pareto.index)
    table = pd.read_csv(run_dir / "pareto.csv", index_col=0)
    old, new = table[table["front"] == "nsga2"], table[table["front"] == "polished"]
    assert len(old) == len(new) == len(before.pareto)
    new = new.loc[old.index]
    objectives = list(OBJECTIVE_COLUMNS)
    # each polished design at least as good as its start in every objective (rel. 1e-12)
    assert (new[objectives].to_numpy() <= old[objectives].to_numpy() * (1 + 1e-12)).all()
    moved = new["moved"].astype(bool)
    assert moved.any(), "no front design improved: the polish did nothing"
    assert (new.loc[moved, "nacelle_rms_acc_g"] < old.loc[moved, "nacelle_rms_acc_g"]).all()
    assert hypervolume(new) > hypervolume(old)
    rows = group["arrays"]
    kept = rows["acceptable"] & rows["within"]
    assert kept.sum() >= moved.sum()
    for view in ("pareto_acc_vs_tension.png", "pareto_acc_vs_displacement.png",
                 "pareto_tension_vs_displacement.png", "pareto_3d.png"):
        assert (run_dir / view).stat().st_size > 1000


def test_a_stopped_polish_resumes_without_redoing_a_design(ref_copy, monkeypatch):
    script, run_dir, record = ref_copy
    study = cli.load_study(script)
    assert polish.polish(study, run_dir, limit=1, fsync=False) == 0
    first = read_group(record, polish.GROUP)["arrays"]
    assert len(first["case_id"]) == 1
    calls = []
    refine = gradient.refine

    def counting(prob, start, **bounds):
        calls.append(tuple(start))
        return refine(prob, start, **bounds)

    monkeypatch.setattr(gradient, "refine", counting)
    assert polish.polish(study, run_dir, fsync=False) == 0
    n_front = len(read_run(record).pareto)
    assert len(calls) == n_front - 1
    rows = read_group(record, polish.GROUP)["arrays"]
    j = list(rows["case_id"]).index(first["case_id"][0])
    assert rows["seconds"][j] == first["seconds"][0]  # kept, not redone
    calls.clear()
    assert polish.polish(study, run_dir, fsync=False) == 0  # all done: nothing evaluated
    assert calls == []


def test_a_killed_polish_resumes(ref_copy):
    script, run_dir, record = ref_copy
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-c", PAUSING_MAIN, str(script), "--polish",
                             "--run-dir", str(run_dir)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            group = read_group(record, polish.GROUP)
            if group is not None:
                break
            time.sleep(0.2)
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    proc.communicate()
    rows = read_group(record, polish.GROUP)["arrays"]
    assert len(rows["case_id"]) == 1
    done = subprocess.run([sys.executable, "-c", MAIN, str(script), "--polish",
                           "--run-dir", str(run_dir)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    after = read_group(record, polish.GROUP)["arrays"]
    assert sorted(after["case_id"]) == sorted(read_run(record).pareto.index)
    j = list(after["case_id"]).index(rows["case_id"][0])
    assert after["seconds"][j] == rows["seconds"][0]


def test_bad_input_is_one_line(ref_copy, tmp_path, capsys):
    script, run_dir, record = ref_copy
    empty = tmp_path / "empty"
    empty.mkdir()
    _bad(capsys, [script, "--polish", "--run-dir", empty], "holds no record to polish")
    _bad(capsys, [script, "--polish", "--resume", "--run-dir", run_dir], "--resume",
         "does not apply to --polish")
    _bad(capsys, [script, "--polish", "--sweep", "--run-dir", run_dir], "--polish",
         "does not apply to --sweep")
    other = tmp_path / "other.py"
    other.write_text(script.read_text().replace('"e2e_slack"', '"another"'))
    _bad(capsys, [other, "--polish", "--run-dir", run_dir], "--polish")
    _bad(capsys, [REPO / "problems" / "tlp_10m_slsqp.py", "--polish", "--run-dir", run_dir],
         "does not apply to an SLSQP")
    assert read_group(record, polish.GROUP) is None  # nothing written by any of them
