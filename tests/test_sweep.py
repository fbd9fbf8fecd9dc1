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


def test_thesis_study_tiny(tmp_path):
    from fowt_mdo.study.campaign import ThesisStudy, run_study
    from fowt_mdo.study.grid import LEVELS
    from fowt_mdo.study.report import report_table

    plan = ThesisStudy(pop_size=4, generations=2, workers=1, radii=(10.0,), n_volumes=2,
                       cases=(("slack", 200.0, 6.0), ("slack", 60.0, 6.0)))
    info = run_study(plan, tmp_path)
    counts = pd.read_csv(tmp_path / "counts.csv")
    assert list(counts.case) == ["slack_6m", "slack_6m_60m"]
    assert list(counts.thesis_acceptable) == [108, 1]
    report = (tmp_path / "report.md").read_text()
    for heading in ("Design counts", "NSGA-II against the sweep", "60 m catenaries",
                    "Named thesis designs", "Why our numbers differ"):
        assert heading in report
    shown_counts = _md_table(report, "## Design counts")
    shown_hv = _md_table(report, "## NSGA-II against the sweep")
    hv = pd.read_csv(tmp_path / "hypervolume.csv", index_col="case")
    for row in counts.to_dict("records"):
        case, kind = row["case"], row["class"]
        summary = json.loads((tmp_path / case / "sweep" / "summary.json").read_text())
        sweep = read_run(tmp_path / case / "sweep" / "record.h5")
        grid = thesis_grid(kind, water_depth=row["depth_m"], hs=row["hs_m"], radii=plan.radii,
                           n_volumes=plan.n_volumes)
        # the thesis's own count is its whole grid: 777 hulls x the class's pretension levels
        assert row["thesis_designs"] == 777 * LEVELS[kind]
        # 1 radius x 2 volumes x 1 slack level
        assert row["designs"] == len(grid) == len(sweep.cases) == summary["designs"] == 2
        for convention in ("system", "thesis"):
            acceptable = summary["by_convention"][convention]["acceptable"]
            pareto = summary["by_convention"][convention]["pareto"]
            assert (row[f"acceptable_{convention}"], row[f"pareto_{convention}"]) == (
                acceptable, pareto)
            assert pareto <= acceptable <= row["designs"]
        # the record's Pareto rows are the non-dominated ones among its acceptable rows
        ok = sweep.cases.acceptable.to_numpy(bool)
        f = sweep.cases[["nacelle_rms_acc", "displacement", "max_tension"]].to_numpy()
        assert ok.sum() == row["acceptable_system"]
        assert set(sweep.pareto.index) == set(np.flatnonzero(brute_force_front(f, ok)))
        # the report shows the counts of counts.csv and the hypervolumes of hypervolume.csv
        for column in ("thesis_designs", "designs", "thesis_acceptable", "acceptable_system",
                       "pareto_system", "acceptable_thesis", "pareto_thesis"):
            assert float(shown_counts[case][column]) == row[column], (case, column)
        assert re.search(rf"{case}: {row['acceptable_thesis']} acceptable under the thesis "
                         rf"convention \({row['acceptable_system']} system; thesis "
                         rf"{row['thesis_acceptable']}\)", report), case
        nsga = read_run(tmp_path / case / "nsga2" / "record.h5")
        assert hv.loc[case, "sweep_designs"] == row["designs"]
        assert hv.loc[case, "sweep_front"] == row["pareto_system"]
        assert hv.loc[case, "hv_sweep"] == pytest.approx(hypervolume(report_table(sweep.pareto)),
                                                         rel=1e-12)
        assert hv.loc[case, "nsga2_evaluations"] == len(nsga.cases) == 4 * 2  # pop x generations
        assert hv.loc[case, "nsga2_front"] == len(nsga.pareto)
        # printed to 4 significant digits: within half a unit of the 4th
        assert float(shown_hv[case]["hv_sweep"]) == pytest.approx(hv.loc[case, "hv_sweep"],
                                                                  rel=5e-4)
    assert len(hv) == 2
    # the report prints the wall time to whole seconds, info holds it to 0.1 s
    shown = re.search(r"Wall time of this session: (\d+) s", report)
    assert shown and abs(int(shown.group(1)) - info["seconds"]) <= 0.55
    with pytest.raises(FileExistsError):
        run_study(plan, tmp_path)
    again = run_study(plan, tmp_path, resume=True)  # everything there: only the report
    assert again["tasks"] == []


def test_thesis_study_on_two_workers_gives_the_same_results(tmp_path, caplog):
    """The tasks in the forked pool (fowt_mdo.study.workers) against one process: the same
    counts, fronts, comparison and records, and the workers' progress all heard."""
    import real_runs

    from fowt_mdo.study.campaign import ThesisStudy, run_study
    from fowt_mdo.study.campaign_cases import case_name

    plan = ThesisStudy(pop_size=4, generations=2, workers=1, radii=(10.0,), n_volumes=2,
                       cases=(("slack", 200.0, 6.0), ("tlp", 60.0, 6.0)))
    run_study(plan, tmp_path / "one")
    caplog.set_level("INFO", logger="fowt_mdo.study.campaign")
    info = run_study(plan.replace(workers=2), tmp_path / "two")
    assert sorted((t["kind"], t["case"]) for t in info["tasks"]) == sorted(
        (kind, case) for kind, case, _ in plan.tasks())
    for name in ("counts.csv", "hypervolume.csv", "thesis_comparison.csv"):
        assert (tmp_path / "one" / name).read_text() == (tmp_path / "two" / name).read_text()
    for case in plan.cases:
        for kind in ("sweep", "nsga2"):
            one, two = (real_runs.comparable(read_run(tmp_path / run / case_name(*case) / kind
                                                      / "record.h5")) for run in ("one", "two"))
            for a, b in zip(one, two):
                pd.testing.assert_frame_equal(a, b)
    total = sum(units for _, _, units in plan.tasks())
    last = [r.getMessage() for r in caplog.records if "thesis study " in r.getMessage()][-1]
    assert "100%" in last and f"evaluations {total}/{total}" in last and "tasks 5/5" in last
