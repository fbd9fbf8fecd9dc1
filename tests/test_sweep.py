"""Full-factorial sweeps: Pareto sets, records, counts, the CLI and the thesis study."""

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fowt_mdo.constants import TONNE, G
from fowt_mdo.optimise.pareto import HV_REFERENCE, HV_SCALES, hypervolume, non_dominated
from fowt_mdo.physics import criteria
from fowt_mdo.recorders import read_run
from fowt_mdo.study.grid import thesis_grid, thesis_hulls
from fowt_mdo.study.spec import Study

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
SMALL = {"radii": (8.0, 12.0), "n_volumes": 3}  # 6 hulls


def brute_force_front(f, mask):
    """Non-dominated rows among ``mask``, straight from the definition, O(n^2)."""
    out = np.zeros(len(f), bool)
    for i in np.flatnonzero(mask):
        dominated = any(np.all(f[j] <= f[i]) and np.any(f[j] < f[i])
                        for j in np.flatnonzero(mask) if j != i)
        out[i] = not dominated
    return out


@pytest.mark.parametrize("seed", range(6))
def test_non_dominated_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 120))
    f = rng.random((n, 3))
    f[:, 1] = np.round(f[:, 1], 1)  # ties in one objective
    if n > 3:
        f[1] = f[0]  # an exact duplicate: both or neither non-dominated
    mask = rng.random(n) < 0.8
    np.testing.assert_array_equal(non_dominated(f, mask), brute_force_front(f, mask))


@pytest.mark.parametrize("seed", range(4))
def test_pareto_archive_of_a_stream_is_the_front_of_the_whole(seed):
    """The sweep's incremental archive, fed batch by batch (ties, exact duplicates across
    batches, non-finite and unacceptable rows, batches with nothing acceptable), holds the
    brute-force front of all the rows, with the counts."""
    from fowt_mdo.optimise.pareto import ParetoArchive

    rng = np.random.default_rng(seed)
    n = 400
    f = rng.random((n, 3))
    f[:, 1] = np.round(f[:, 1], 1)
    f[rng.integers(0, n, 20)] = f[rng.integers(0, n, 20)]  # duplicates, across batches too
    f[rng.integers(0, n, 5), 2] = np.nan
    ok = rng.random(n) < 0.7
    ok[100:140] = False                                      # a batch with nothing acceptable
    archive = ParetoArchive(3)
    for start in range(0, n, 40):
        archive.add(np.arange(start, min(start + 40, n)), f[start:start + 40], ok[start:start + 40])
    expected = np.flatnonzero(brute_force_front(f, ok & np.isfinite(f).all(1)))
    np.testing.assert_array_equal(archive.ids, expected)
    np.testing.assert_array_equal(archive.objectives, f[expected])
    assert archive.n_seen == n and archive.n_acceptable == int((ok & np.isfinite(f).all(1)).sum())


def test_non_dominated_ignores_non_finite_and_empty():
    f = np.array([[1.0, 1.0, 1.0], [np.nan, 0.0, 0.0], [2.0, 0.5, 2.0]])
    np.testing.assert_array_equal(non_dominated(f), [True, False, True])
    assert not non_dominated(f, np.zeros(3, bool)).any()


def test_hypervolume_of_a_box_and_of_a_dominated_point():
    one = pd.DataFrame({"nacelle_rms_acc_g": [0.05], "displacement_t": [5000.0],
                        "max_tension_t": [500.0]})
    scaled = [0.05 / HV_SCALES["nacelle_rms_acc_g"], 5000.0 / HV_SCALES["displacement_t"],
              500.0 / HV_SCALES["max_tension_t"]]
    box = np.prod(np.asarray(HV_REFERENCE) - scaled)
    assert hypervolume(one) == pytest.approx(box, rel=1e-12)
    worse = one * 1.1
    assert hypervolume(pd.concat([one, worse])) == pytest.approx(box, rel=1e-12)
    assert hypervolume(one.iloc[:0]) == 0.0


def test_restricted_grid():
    from fowt_mdo.study.campaign_report import thesis_counts
    from fowt_mdo.study.grid import LEVELS

    assert len(thesis_hulls()) == 777
    for row in thesis_counts().itertuples():  # the whole grid is the thesis's design count
        assert row.designs == 777 * LEVELS[row.mooring]
        assert len(thesis_grid(row.mooring, water_depth=row.water_depth_m, hs=row.hs_m)) == row.designs
    grid = thesis_grid("tlp", water_depth=200.0, hs=6.0, **SMALL)
    assert len(grid) == 2 * 3 * 7
    assert set(grid.radius_m) == {8.0, 12.0}
    vol = np.pi * grid.radius_m**2 * grid.draft_m
    assert vol.min() == pytest.approx(2000.0) and vol.max() <= 15000.0 + 1e-6
    with pytest.raises(ValueError, match="radii"):
        thesis_hulls(radii=[-1.0])


# ---------------------------------------------------------------------- a small sweep
@pytest.fixture(scope="module")
def tlp_sweep(tmp_path_factory):
    from fowt_mdo.study.sweep import run_sweep

    study = Study("tlp_small", mooring="tlp", water_depth=200.0, hs=6.0,
                  line_tension_t=(100.0, 1400.0))
    folder = tmp_path_factory.mktemp("sweep")
    summary = run_sweep(study, folder, batch_size=36, **SMALL)  # 42 designs: 35 + 7 (padded)
    return study, folder, summary


def test_sweep_record_reads_back(tlp_sweep):
    study, folder, summary = tlp_sweep
    run = read_run(folder / "record.h5")
    grid = thesis_grid("tlp", water_depth=200.0, hs=6.0, **SMALL)
    assert run.metadata["status"] == "complete"
    assert run.metadata["specification"] == json.loads(json.dumps(study.to_dict()))
    assert list(run.cases.index) == list(range(len(grid)))
    assert sorted(run.cases.generation.unique()) == [1, 2]  # the batch of each case
    assert summary["grid"]["batch_size"] == 35  # whole hulls: 5 x 7 levels
    np.testing.assert_allclose(run.cases.radius, grid.radius_m)
    np.testing.assert_allclose(run.cases.draft, grid.draft_m)
    np.testing.assert_allclose(run.cases.line_tension, grid.line_tension_t * TONNE * G)
    assert list(run.generations.n_eval) == [35, len(grid)]
    assert (run.cases.error == "").all()


def test_sweep_counts_acceptable_and_pareto(tlp_sweep):
    _, folder, summary = tlp_sweep
    run = read_run(folder / "record.h5")
    margins = run.cases[[f"margin_{c}" for c in criteria.CONSTRAINT_NAMES]].to_numpy()
    flags = run.cases[[f"flag_{c}" for c in criteria.FLAG_NAMES]].to_numpy()
    ok = criteria.is_acceptable(margins, flags)
    np.testing.assert_array_equal(run.cases.acceptable, ok)
    f = run.cases[["nacelle_rms_acc", "displacement", "max_tension"]].to_numpy()
    front = brute_force_front(f, ok)
    assert set(run.pareto.index) == set(np.flatnonzero(front))
    assert summary["designs"] == len(run.cases)
    assert summary["acceptable"] == int(ok.sum()) and summary["pareto"] == int(front.sum())
    assert json.loads((folder / "summary.json").read_text()) == summary
    assert len(pd.read_csv(folder / "pareto.csv")) == summary["pareto"]
    for name in ("acceptable_panels.png", "pareto_panels.png", "conventions.csv"):
        assert (folder / name).stat().st_size > 0


def test_sweep_equals_evaluate_under_both_conventions(tlp_sweep):
    """Batched, padded sweep = evaluate_designs, and the convention tap = a thesis run."""
    from fowt_mdo.study.evaluate import evaluate_designs

    _, folder, summary = tlp_sweep
    run = read_run(folder / "record.h5")
    rows = thesis_grid("tlp", water_depth=200.0, hs=6.0, **SMALL).drop(columns=["hull", "level"])
    conv = pd.read_csv(folder / "conventions.csv", index_col="case_id")
    for convention in ("system", "thesis"):
        ours = evaluate_designs(rows, stability_convention=convention)
        np.testing.assert_array_equal(conv[f"acceptable_{convention}"], ours.acceptable)
        assert summary["by_convention"][convention]["acceptable"] == int(ours.acceptable.sum())
    np.testing.assert_allclose(run.cases.nacelle_rms_acc / G, ours.nacelle_rms_acc_g, rtol=1e-9)
    assert summary["by_convention"]["thesis"]["acceptable"] >= summary["acceptable"]


def test_sweep_and_nsga2_records_share_one_format(tlp_sweep, tmp_path):
    from fowt_mdo.study.campaign import run_nsga

    study, folder, _ = tlp_sweep
    run_nsga(study.replace(pop_size=4, generations=1), tmp_path)
    nsga, sweep = read_run(tmp_path / "record.h5"), read_run(folder / "record.h5")
    assert nsga.metadata["variables"] == sweep.metadata["variables"]
    assert list(nsga.cases.columns) == list(sweep.cases.columns)


# ---------------------------------------------------------------------- the CLI
def test_cli_sweep_end_to_end(tmp_path, capsys):
    from fowt_mdo.cli import main

    run_dir = tmp_path / "s"
    args = [str(PROBLEMS / "slack_6m_60m.py"), "--sweep", "--radii", "10,14", "--volumes", "3",
            "--run-dir", str(run_dir)]
    assert main(args) == 0
    out = capsys.readouterr().out
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["designs"] == 6 and summary["water_depth_m"] == 60.0
    assert f"{summary['designs']} designs, {summary['acceptable']} acceptable" in out
    assert len(read_run(run_dir / "record.h5").cases) == 6
    assert main(args) == 2  # never overwrites a record
    assert "already holds" in capsys.readouterr().err
    assert main([str(PROBLEMS / "slack_6m.py"), "--radii", "10", "--run-dir",
                 str(tmp_path / "x")]) == 2
    assert main([str(PROBLEMS / "slack_6m.py"), "--sweep", "--radii", "ten"]) == 2


# ---------------------------------------------------------------------- the thesis study
#: today's counts.csv of the whole thesis study (thesis physics): its columns come first
REGRESSION_COUNTS = Path(__file__).resolve().parents[1] / "benchmarks" / "same_results" / "counts.csv"
#: the best estimate in these tests: the incident wave at the wall, for speed only (the
#: total wave's solve is being sped up); the tests check the campaign, not the physics
FAST_BEST = {"wall_wave": "incident"}
TINY = {"pop_size": 4, "generations": 2, "workers": 1, "radii": (10.0,), "n_volumes": 2,
        "physics_options": FAST_BEST}
TINY_CASES = (("slack", 200.0, 6.0), ("slack", 60.0, 6.0))


def _md_table(report, heading):
    """The first markdown table after ``heading``: {first cell: {column: cell text}}."""
    lines = report.split(heading, 1)[1].splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("|"))
    block = []
    for line in lines[first:]:
        if not line.startswith("|"):
            break
        block.append([cell.strip() for cell in line.strip("|").split("|")])
    header, rows = block[0], block[2:]  # block[1] is the |---| rule
    return {row[0]: dict(zip(header, row)) for row in rows}


@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory):
    """A tiny thesis study under both physics: (plan, run folder, run_study's info)."""
    from fowt_mdo.study.campaign import ThesisStudy, run_study

    plan = ThesisStudy(cases=TINY_CASES, **TINY)
    assert plan.physics == ("thesis", "best")  # the default: both
    folder = tmp_path_factory.mktemp("thesis_study")
    return plan, folder, run_study(plan, folder)


def test_thesis_study_tiny(tiny_study):
    from fowt_mdo.study.campaign import run_study
    from fowt_mdo.study.campaign_cases import case_name, task_folder, task_kind
    from fowt_mdo.study.grid import LEVELS
    from fowt_mdo.study.report import report_table

    plan, tmp_path, info = tiny_study
    counts = pd.read_csv(tmp_path / "counts.csv")
    # today's columns first, unchanged (the thesis physics), then the best estimate's
    today = list(pd.read_csv(REGRESSION_COUNTS, nrows=0).columns)
    assert list(counts.columns[:len(today)]) == today
    assert list(counts.columns[len(today):]) == [
        f"{k}_{c}_best" for c in ("system", "thesis") for k in ("acceptable", "pareto")]
    assert list(counts.case) == ["slack_6m", "slack_6m_60m"]
    assert list(counts.thesis_acceptable) == [108, 1]
    report = (tmp_path / "report.md").read_text()
    for heading in ("Design counts", "Thesis physics beside the best estimate",
                    "NSGA-II against the sweep", "60 m catenaries", "Named thesis designs",
                    "Why our numbers differ"):
        assert heading in report
    shown_counts = _md_table(report, "## Design counts")
    shown_hv = _md_table(report, "## NSGA-II against the sweep")
    hv = pd.read_csv(tmp_path / "hypervolume.csv", index_col="case")
    for row in counts.to_dict("records"):
        case, kind = row["case"], row["class"]
        key = {case_name(*c): c for c in plan.cases}[case]
        grid = thesis_grid(kind, water_depth=row["depth_m"], hs=row["hs_m"], radii=plan.radii,
                           n_volumes=plan.n_volumes)
        # the thesis's own count is its whole grid: 777 hulls x the class's pretension levels
        assert row["thesis_designs"] == 777 * LEVELS[kind]
        assert row["designs"] == len(grid) == 2  # 1 radius x 2 volumes x 1 slack level
        for physics, sfx in (("thesis", ""), ("best", "_best")):
            folder = task_folder(tmp_path, task_kind("sweep", physics), key)
            assert folder == tmp_path / case / ("sweep" if physics == "thesis" else "best/sweep")
            summary = json.loads((folder / "summary.json").read_text())
            sweep = read_run(folder / "record.h5")
            assert sweep.metadata["specification"]["physics"] == physics
            assert len(sweep.cases) == summary["designs"] == row["designs"]
            for convention in ("system", "thesis"):
                acceptable = summary["by_convention"][convention]["acceptable"]
                pareto = summary["by_convention"][convention]["pareto"]
                assert (row[f"acceptable_{convention}{sfx}"], row[f"pareto_{convention}{sfx}"]) \
                    == (acceptable, pareto)
                assert pareto <= acceptable <= row["designs"]
            # the record (system convention, both physics): its Pareto rows are the
            # non-dominated ones among its acceptable rows
            assert summary["stability_convention"] == "system"
            ok = sweep.cases.acceptable.to_numpy(bool)
            f = sweep.cases[["nacelle_rms_acc", "displacement", "max_tension"]].to_numpy()
            assert ok.sum() == row[f"acceptable_system{sfx}"]
            assert set(sweep.pareto.index) == set(np.flatnonzero(brute_force_front(f, ok)))
            nsga = read_run(task_folder(tmp_path, task_kind("nsga2", physics), key) / "record.h5")
            assert nsga.metadata["specification"]["physics"] == physics
            assert hv.loc[case, f"sweep_designs{sfx}"] == row["designs"]
            assert hv.loc[case, f"sweep_front{sfx}"] == row[f"pareto_system{sfx}"]
            assert hv.loc[case, f"hv_sweep{sfx}"] == pytest.approx(
                hypervolume(report_table(sweep.pareto)), rel=1e-12)
            assert hv.loc[case, f"nsga2_evaluations{sfx}"] == len(nsga.cases) == 4 * 2
            assert hv.loc[case, f"nsga2_front{sfx}"] == len(nsga.pareto)
            # printed to 4 significant digits: within half a unit of the 4th
            assert float(shown_hv[case][f"hv_sweep{sfx}"]) == pytest.approx(
                hv.loc[case, f"hv_sweep{sfx}"], rel=5e-4)
        # the report shows the counts of counts.csv, both physics
        for column in ("thesis_designs", "designs", "thesis_acceptable", "acceptable_system",
                       "pareto_system", "acceptable_thesis", "pareto_thesis",
                       "acceptable_system_best", "pareto_system_best", "acceptable_thesis_best",
                       "pareto_thesis_best"):
            assert float(shown_counts[case][column]) == row[column], (case, column)
        assert re.search(rf"{case}: {row['acceptable_thesis']} acceptable under the thesis "
                         rf"convention \({row['acceptable_system']} system; thesis "
                         rf"{row['thesis_acceptable']}\)", report), case
    assert len(hv) == 2
    change = pd.read_csv(tmp_path / "physics_change.csv", index_col="case")
    for row in counts.to_dict("records"):
        assert change.loc[row["case"], "acceptable_thesis change"] == (
            row["acceptable_thesis_best"] - row["acceptable_thesis"])
    merit = pd.read_csv(tmp_path / "figures_of_merit.csv")
    assert len(merit) == 2 * 3 and (merit["designs compared"] == 2).all()
    assert (merit[merit["figure of merit"] == "displacement [t]"]["median change %"] == 0).all()
    # the report prints the wall time to whole seconds, info holds it to 0.1 s
    shown = re.search(r"Wall time of this session: (\d+) s", report)
    assert shown and abs(int(shown.group(1)) - info["seconds"]) <= 0.55
    with pytest.raises(FileExistsError):
        run_study(plan, tmp_path)
    again = run_study(plan, tmp_path, resume=True)  # everything there: only the report
    assert again["tasks"] == []


def test_thesis_study_named_designs_under_each_physics(tiny_study):
    """The thesis comparison names its physics: thesis_comparison.csv is the thesis
    physics' (not the model's default, the best estimate), best/ holds the best estimate's."""
    from fowt_mdo.study import thesis_comparison

    _, tmp_path, _ = tiny_study
    ours = pd.read_csv(tmp_path / "thesis_comparison.csv")
    best = pd.read_csv(tmp_path / "best" / "thesis_comparison.csv")
    assert list(ours.columns) == list(best.columns) == [
        "convention", "design", "quantity", "thesis", "ours", "diff_pct"]
    expect = thesis_comparison.run("system", physics="thesis")
    np.testing.assert_allclose(ours[ours.convention == "system"]["ours"], expect["ours"],
                               rtol=1e-12)
    assert list(ours.quantity) == list(best.quantity)
    moved = ours.set_index(["convention", "design", "quantity"])["ours"] != best.set_index(
        ["convention", "design", "quantity"])["ours"]
    assert moved.any()  # the two physics differ on the dynamic quantities
    report = (tmp_path / "report.md").read_text()
    assert "| quantity | thesis | ours | diff % | ours_best | diff %_best |" in report


@pytest.mark.end_to_end
def test_thesis_physics_counts_do_not_depend_on_the_best_estimate(tiny_study, tmp_path):
    """physics=("thesis",) alone gives the same counts.csv as the thesis physics' columns of
    a study under both, and its folder resumes under both running the best estimate only."""
    import shutil

    from fowt_mdo.study.campaign import run_study

    plan, both, _ = tiny_study
    alone = plan.replace(physics=("thesis",))
    run_study(alone, tmp_path / "alone")
    counts = pd.read_csv(tmp_path / "alone" / "counts.csv")
    assert list(counts.columns) == list(pd.read_csv(REGRESSION_COUNTS, nrows=0).columns)
    full = pd.read_csv(both / "counts.csv")
    pd.testing.assert_frame_equal(counts, full[counts.columns])
    assert not (tmp_path / "alone" / "best").exists()
    shutil.copytree(tmp_path / "alone", tmp_path / "resumed")
    info = run_study(plan, tmp_path / "resumed", resume=True)
    assert info["tasks"] and all(t["kind"].startswith("best/") for t in info["tasks"])
    assert len(info["tasks"]) == len(plan.tasks()) // 2
    for name in ("counts.csv", "hypervolume.csv", "best/thesis_comparison.csv"):
        assert (tmp_path / "resumed" / name).read_text() == (both / name).read_text()


def test_thesis_study_on_two_workers_gives_the_same_results(tmp_path, caplog):
    """The tasks in the forked pool (fowt_mdo.study.workers) against one process: the same
    counts, fronts, comparison and records under both physics, and the workers' progress
    all heard."""
    import real_runs

    from fowt_mdo.study.campaign import ThesisStudy, run_study
    from fowt_mdo.study.campaign_cases import task_folder

    plan = ThesisStudy(cases=(("slack", 200.0, 6.0), ("tlp", 60.0, 6.0)), **TINY)
    run_study(plan, tmp_path / "one")
    caplog.set_level("INFO", logger="fowt_mdo.study.campaign")
    info = run_study(plan.replace(workers=2), tmp_path / "two")
    assert sorted((t["kind"], t["case"]) for t in info["tasks"]) == sorted(
        (kind, case) for kind, case, _ in plan.tasks())
    for name in ("counts.csv", "hypervolume.csv", "thesis_comparison.csv",
                 "best/thesis_comparison.csv", "physics_change.csv", "figures_of_merit.csv"):
        assert (tmp_path / "one" / name).read_text() == (tmp_path / "two" / name).read_text()
    for kind, case, _ in plan.tasks():
        if case is None:
            continue
        one, two = (real_runs.comparable(read_run(task_folder(tmp_path / run, kind, case)
                                                  / "record.h5")) for run in ("one", "two"))
        for a, b in zip(one, two):
            pd.testing.assert_frame_equal(a, b)
    total = sum(units for _, _, units in plan.tasks())
    last = [r.getMessage() for r in caplog.records if "thesis study " in r.getMessage()][-1]
    assert "100%" in last and f"evaluations {total}/{total}" in last and "tasks 10/10" in last
