"""The Pareto explorer's data: the end-of-run step's card data in ``record.h5`` and the page
built from a record (fowt_mdo/study/explorer_data.py, explorer.py, recorders/extras.py),
without a browser (that is tests/test_explorer_browser.py)."""

import base64
import gzip
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
import real_runs

from fowt_mdo import cli
from fowt_mdo.constants import G
from fowt_mdo.physics import dynamics
from fowt_mdo.recorders import RecordError, journal, read_group, read_run, write_group
from fowt_mdo.recorders.atomic import PAUSE_ENV
from fowt_mdo.study import Study, explorer, explorer_data, run

REPO = Path(__file__).resolve().parents[1]


def _digest(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def page_payload(path) -> dict:
    """The data a page embeds (gzip-compressed JSON in base64), decoded."""
    html = Path(path).read_text()
    blob = re.search(r'<script id="payload" type="application/octet-stream">([^<]*)</script>',
                     html).group(1)
    return json.loads(gzip.decompress(base64.b64decode(blob)))


@pytest.fixture
def ref_copy(tmp_path):
    """A private copy of the session's reference NSGA-II run (tests/real_runs.py)."""
    ref = real_runs.reference()
    assert ref.code == 0, ref.stderr
    shutil.copytree(ref.run_dir, tmp_path / "run")
    return real_runs.write_script(tmp_path), tmp_path / "run"


def test_a_run_ends_with_the_fronts_card_data_in_its_record_and_its_page():
    ref = real_runs.reference()
    record = ref.run_dir / "record.h5"
    run_ = read_run(record)
    group = read_group(record, explorer_data.GROUP)
    ids, names = group["arrays"]["case_id"], group["arrays"]["name"]
    assert sorted(ids[ids >= 0]) == sorted(run_.pareto.index)
    # the slack designs of the thesis at 200 m, evaluated at the run's sea state
    assert sorted(names[ids < 0]) == ["slack1_hs10_d200", "slack1_hs6_d200", "slack2_hs6_d200"]
    assert explorer_data.is_current(group, run_)
    front = ids >= 0
    recorded = run_.cases.loc[ids[front], ["nacelle_rms_acc", "displacement", "max_tension"]]
    np.testing.assert_allclose(group["arrays"]["objectives"][front], recorded.to_numpy(), rtol=1e-9)
    n_w = len(group["arrays"]["omega"])
    assert group["arrays"]["rao"].shape == (len(ids), 6, n_w) == (len(ids), 6, 30)
    assert (ref.run_dir / "explorer.html").is_file()
    assert "explorer.html" in ref.stdout.splitlines()[-1]


def test_the_cards_curves_are_the_models():
    """Under the thesis's physics (uniform grid, no drag) the model integrates the RAOs on
    the common grid: the card's nacelle-acceleration RAO and spectrum give the objective, and
    the fairleads of the drawn lines are the hull's keel corners."""
    study = Study("t", mooring="tlp", water_depth=200.0, hs=6.0, line_tension_t=(100.0, 900.0),
                  physics="thesis", omega=np.linspace(0.1, 3.5, 40))
    designs = pd.DataFrame({"radius_m": [10.0, 12.0, 9.0], "draft_m": [29.125, 25.0, 40.0],
                            "line_tension_t": [488.0, 600.0, 400.0]})
    cards = explorer_data.evaluate_cards(study, designs)
    w = cards["omega"][0]
    rms = dynamics.rms(w, cards["rao"][:, 3], cards["spectrum"])
    np.testing.assert_allclose(rms, cards["objectives"][:, 0], rtol=1e-12)
    np.testing.assert_allclose(cards["lines"][:, 0, -1], cards["hull"][:, 0], atol=1e-6)  # windward
    np.testing.assert_allclose(cards["lines"][:, 1, -1], cards["hull"][:, 1], atol=1e-6)  # leeward
    np.testing.assert_allclose(cards["ballast"][:, 0], cards["hull"][:, 0], atol=1e-9)  # at the keel


def test_a_stale_group_is_written_again_and_a_current_one_left_alone(ref_copy):
    _, run_dir = ref_copy
    record = run_dir / "record.h5"
    before = _digest(record)
    assert explorer_data.record_card_data(record) is False and _digest(record) == before
    write_group(record, explorer_data.GROUP, {"case_id": np.array([0])},
                {"version": explorer_data.VERSION, "n_cases": 24})
    assert not explorer_data.is_current(read_group(record, explorer_data.GROUP), read_run(record))
    assert explorer_data.record_card_data(record) is True
    assert explorer_data.is_current(read_group(record, explorer_data.GROUP), read_run(record))
    reference = read_run(real_runs.reference().run_dir / "record.h5")
    pd.testing.assert_frame_equal(read_run(record).cases, reference.cases)  # the core untouched


def test_extra_groups_refuse_core_names_and_non_records(tmp_path, ref_copy):
    _, run_dir = ref_copy
    with pytest.raises(ValueError, match="not allowed"):
        write_group(run_dir / "record.h5", "cases", {"x": np.zeros(1)})
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5" * 100)
    with pytest.raises(RecordError):
        write_group(junk, "explorer", {"x": np.zeros(1)})
    assert read_group(run_dir / "record.h5", "no_such_group") is None


def test_a_kill_in_the_middle_of_the_card_write_leaves_a_whole_record(ref_copy):
    """The card data are written by the recorder's journaled update: SIGKILLed with its
    journal half copied into place, the record reads with the whole group (the commit
    point had passed) and its core as before; a resume finds the cards current, and the
    next writer replays the journal."""
    script, run_dir = ref_copy
    record = run_dir / "record.h5"
    with h5py.File(record, "r+") as f:
        del f[explorer_data.GROUP]
    core = real_runs.comparable(read_run(record))
    code = ("import sys; from fowt_mdo.study.explorer_data import record_card_data; "
            "record_card_data(sys.argv[1])")
    proc = subprocess.Popen([sys.executable, "-c", code, str(record)],
                            env={**os.environ, PAUSE_ENV: "60"}, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while journal.state(record) != "journal" and time.monotonic() < deadline \
            and proc.poll() is None:
        time.sleep(0.02)
    assert journal.state(record) == "journal", "the write never reached its journal"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    group = read_group(record, explorer_data.GROUP)  # read through the journal
    assert group is not None and group["arrays"]
    for a, b in zip(core, real_runs.comparable(read_run(record))):
        pd.testing.assert_frame_equal(a, b)
    assert cli.main([str(script), "--resume", "--run-dir", str(run_dir)]) == 0  # nothing to do
    journal.settle(record)  # what the next writer does first: the journal replayed
    assert journal.state(record) == "clean"
    again = read_group(record, explorer_data.GROUP)
    assert again["attrs"] == group["attrs"] and again["arrays"].keys() == group["arrays"].keys()


def test_the_page_holds_the_front_as_pareto_csv_and_no_network(ref_copy):
    _, run_dir = ref_copy
    html = (run_dir / "explorer.html").read_text()
    assert not re.search(r"<script[^>]+src=|<link\b|<img\b|@import", html)
    data = page_payload(run_dir / "explorer.html")
    (source,) = data["sources"]
    table = pd.read_csv(run_dir / "pareto.csv", float_precision="round_trip")
    front = pd.DataFrame(source["front"])[list(table.columns)]
    pd.testing.assert_frame_equal(front.reset_index(drop=True), table, check_exact=True)
    assert source["kind"] == "nsga2" and set(source["cards"]["by_case"]) == {
        str(i) for i in table["case_id"]}
    assert [v["colour"] for v in data["views"]] == ["displacement_t", "max_tension_t",
                                                    "nacelle_rms_acc_g"]
    assert all(v["colour"] not in (v["x"], v["y"]) for v in data["views"])
    assert data["view3d"]["colour"] not in (data["view3d"][k] for k in "xyz")
    assert len(source["cards"]["named"]) == 3 and os.path.getsize(run_dir / "explorer.html") < 10e6


def test_a_record_without_card_data_gives_a_page_that_says_what_is_missing(ref_copy, capsys):
    script, run_dir = ref_copy
    record = run_dir / "record.h5"
    with h5py.File(record, "r+") as f:  # a record written before the explorer existed
        del f[explorer_data.GROUP]
    (run_dir / "explorer.html").unlink()
    before = _digest(record)
    assert cli.main([str(script), "--explorer", "--run-dir", str(run_dir)]) == 0
    assert "wrote" in capsys.readouterr().out and _digest(record) == before  # nothing evaluated
    cards = page_payload(run_dir / "explorer.html")["sources"][0]["cards"]
    assert set(cards) == {"missing"} and "RAOs" in cards["missing"]


@pytest.mark.parametrize(("argv", "fragment"), [
    (["--explorer", "--run-dir", "{tmp}/nowhere"], "holds no record to show"),
    (["--explorer", "--pop-size", "8"], "--pop-size does not apply to --explorer"),
    (["--explorer", "--sweep", "--volumes", "2"], "--volumes does not apply to --explorer"),
])
def test_explorer_option_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, fragment):
    script = real_runs.write_script(tmp_path)
    code = cli.main([str(script)] + [a.format(tmp=tmp_path) for a in argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and fragment in err[0], err


def test_decimation_keeps_the_extent_and_at_most_the_limit():
    rng = np.random.default_rng(0)
    points = np.concatenate([rng.normal(size=(50000, 3)), [[40.0, 0, 0], [0, -30.0, 0]]])
    keep = explorer.decimate(points, 2000)
    assert len(keep) == 2000 and len(set(keep)) == 2000 and np.all(np.diff(keep) > 0)
    np.testing.assert_array_equal(points[keep].min(axis=0), points.min(axis=0))
    np.testing.assert_array_equal(points[keep].max(axis=0), points.max(axis=0))
    np.testing.assert_array_equal(explorer.decimate(points, 2000), keep)  # reproducible
    np.testing.assert_array_equal(explorer.decimate(points[:10], 2000), np.arange(10))


def test_nothing_acceptable_gives_a_page_with_the_reasons(tmp_path, capsys):
    from test_newcomer import NOTHING_ACCEPTABLE

    script = tmp_path / "nothing.py"
    script.write_text(NOTHING_ACCEPTABLE)
    assert cli.main([str(script), "--run-dir", str(tmp_path / "run")]) == 0
    capsys.readouterr()
    (source,) = page_payload(tmp_path / "run" / "explorer.html")["sources"]
    assert source["front"]["case_id"] == [] and source["n_acceptable"] == 0
    assert source["reasons"] and all(n > 0 for n in source["reasons"].values())


def test_a_sweep_and_the_thesis_study_get_their_pages(tmp_path, capsys):
    from fowt_mdo.study.campaign import ThesisStudy

    sweep_dir = tmp_path / "sweep"
    assert cli.main([str(REPO / "problems" / "slack_6m.py"), "--sweep", "--radii", "10",
                     "--volumes", "3", "--run-dir", str(sweep_dir)]) == 0
    (source,) = page_payload(sweep_dir / "explorer.html")["sources"]
    assert source["kind"] == "sweep" and source["n_cases"] == 3
    assert read_group(sweep_dir / "record.h5", explorer_data.GROUP) is not None
    plan = ThesisStudy("tiny", pop_size=4, generations=2, workers=1, radii=(10.0,), n_volumes=2,
                       cases=(("slack", 200.0, 6.0),), physics=("thesis",))
    assert run.campaign(plan, tmp_path / "study") == 0
    capsys.readouterr()
    data = page_payload(tmp_path / "study" / "explorer.html")
    assert [(s["kind"], s["case"], s["physics"], s["mooring"]) for s in data["sources"]] == [
        ("sweep", "slack_6m", "thesis", "slack"), ("nsga2", "slack_6m", "thesis", "slack")]
    for source in data["sources"]:  # the campaign's own NSGA-II record got its cards too
        assert "missing" not in source["cards"]
        assert set(source["cards"]["by_case"]) == {str(i) for i in source["front"]["case_id"]}
    assert cli.main([str(REPO / "problems" / "thesis_study.py"), "--explorer", "--run-dir",
                     str(tmp_path / "sweep")]) == 2
    assert "holds no record of the study" in capsys.readouterr().err


def test_acceleration_rao_units_on_the_page(ref_copy):
    """The page's nacelle-acceleration RAO is the record's, in g per metre of wave."""
    _, run_dir = ref_copy
    group = read_group(run_dir / "record.h5", explorer_data.GROUP)
    cards = page_payload(run_dir / "explorer.html")["sources"][0]["cards"]
    first = str(int(group["arrays"]["case_id"][0]))
    np.testing.assert_allclose(cards["by_case"][first]["rao"][3], group["arrays"]["rao"][0, 3] / G,
                               rtol=1e-4)


def test_a_time_domain_checks_ratios_reach_the_cards(ref_copy):
    """What the verification step will add (a ``time_domain`` table in the group, named by
    its attribute) shows on the cards; without it the cards say the check has not run."""
    _, run_dir = ref_copy
    record = run_dir / "record.h5"
    group = read_group(record, explorer_data.GROUP)
    assert "time_domain" not in page_payload(run_dir / "explorer.html")["sources"][0]["cards"][
        "named"][0]["card"]
    ratios = np.arange(2.0 * len(group["arrays"]["case_id"])).reshape(-1, 2)
    write_group(record, explorer_data.GROUP, {**group["arrays"], "time_domain": ratios},
                {**group["attrs"], "time_domain": ["nacelle_rms_acc", "max_tension"]})
    explorer.write_explorer(run_dir)
    cards = page_payload(run_dir / "explorer.html")["sources"][0]["cards"]
    first = str(int(group["arrays"]["case_id"][0]))
    assert cards["by_case"][first]["time_domain"] == {"nacelle_rms_acc": 0.0, "max_tension": 1.0}


def test_a_folder_that_cannot_take_the_page_warns_and_the_run_still_succeeds(ref_copy, capsys):
    """The page is a view of a complete record: failing to write it is said in one warning
    (how to write it later) and the run's exit code stays 0."""
    script, run_dir = ref_copy
    (run_dir / "explorer.html").unlink()
    (run_dir / "explorer.html").mkdir()  # writing the page fails (IsADirectoryError)
    assert cli.main([str(script), "--resume", "--run-dir", str(run_dir)]) == 0
    out, err = capsys.readouterr()
    assert "explorer.html not written" in err and "--resume" in err
    assert out.splitlines()[-1] == f"record, pareto.csv and plots in {run_dir}"
