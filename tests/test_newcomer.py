"""The rough edges a newcomer hit (issue 11, item 3), one test or more each, through the CLIs.

First run compiling in silence, ``--resume`` on a mistyped folder, the Pareto table's number
formats, the colour of the Pareto views and a run with nothing acceptable, ``read_run``'s
units, ``fowt-evaluate``'s success line, line numbers and ``--help``, ``fowt-thesis``'s summary
and ``--out``, and a study beyond the model's range.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import real_runs

from fowt_mdo import cli
from fowt_mdo.recorders import read_run
from fowt_mdo.study import evaluate, report, thesis_comparison
from fowt_mdo.study.model import COMPILING, announce_compilation

REPO = Path(__file__).resolve().parents[1]
EXE = Path(sys.executable).parent
GOOD = dict(case="ok", radius_m=10.0, draft_m=29.125, water_depth_m=200.0, mooring="tlp",
            line_tension_t=488.0, line_angle_deg=90.0, hs_m=6.0)
#: the e2e study with a hull too small for the thesis's volume range: nothing acceptable
NOTHING_ACCEPTABLE = real_runs.SCRIPT.replace("radius=(9.0, 10.5), draft=(36.0, 43.0)",
                                              "radius=(4.0, 4.5), draft=(2.0, 3.0)").replace(
    "pop_size=8, generations=3", "pop_size=4, generations=1")
assert NOTHING_ACCEPTABLE.count("(4.0, 4.5)") == 1 and "generations=1" in NOTHING_ACCEPTABLE


def _one_error_line(capsys, prefix="run_problem: error: ") -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(prefix), err
    return err[0]


# ------------------------------------------------------------- compilation said, once
@pytest.mark.unit
def test_compilation_notice_is_one_line_and_only_when_numba_compiles(caplog):
    import numba

    caplog.set_level("INFO", logger="fowt_mdo.study.model")
    first, second = numba.njit(lambda x: x + 1), numba.njit(lambda x: 2 * x)
    with announce_compilation():
        first(1)
        second(1.0)  # a second compilation in the block: still one line
    assert [r.getMessage() for r in caplog.records] == [COMPILING]
    caplog.clear()
    with announce_compilation():
        first(2)  # compiled already: nothing to say
    assert caplog.records == []


def test_first_run_says_it_compiles_and_the_second_is_silent(tmp_path):
    """A cold numba cache (its own folder, as on a fresh install) compiles with one line of
    notice, before the ~30 s; the next run loads what it cached and says nothing."""
    src = tmp_path / "in.csv"
    pd.DataFrame([GOOD]).to_csv(src, index=False)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba_cache")}
    cmd = [str(EXE / "fowt-evaluate"), str(src), "--out", str(tmp_path / "out.csv")]
    runs = [subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600,
                           check=False) for _ in range(2)]
    assert [r.returncode for r in runs] == [0, 0], runs[0].stderr
    assert runs[0].stderr.splitlines().count(COMPILING) == 1, runs[0].stderr
    assert "compiling" not in runs[1].stderr and runs[1].stderr.strip() == ""


# ------------------------------------------------------------- --resume on a typo
def test_resume_of_a_folder_without_a_record_is_a_usage_error(tmp_path, capsys):
    script = real_runs.write_script(tmp_path)
    typo = tmp_path / "runs" / "typo"
    assert cli.main([str(script), "--resume", "--run-dir", str(typo)]) == 2
    line = _one_error_line(capsys)
    assert "--resume" in line and str(typo) in line and "holds no record" in line
    assert not (tmp_path / "runs").exists()  # nothing written
    typo.mkdir(parents=True)
    assert cli.main([str(script), "--resume", "--run-dir", str(typo)]) == 2
    _one_error_line(capsys)
    assert list(typo.iterdir()) == []  # no lock, no run.log, no record


def test_resume_of_the_thesis_study_in_a_folder_without_one_is_a_usage_error(tmp_path, capsys):
    typo = tmp_path / "typo"
    assert cli.main([str(REPO / "problems" / "thesis_study.py"), "--resume",
                     "--run-dir", str(typo)]) == 2
    assert "holds no run of this study" in _one_error_line(capsys)
    assert not typo.exists()


# ------------------------------------------------------------- the Pareto table
def _decimals(cell: str) -> int:
    return len(cell.split(".")[1]) if "." in cell else 0


def _assert_fixed_columns(text: str, floats: list):
    """Every float column of a printed table: no exponents, one number of decimals."""
    lines = text.splitlines()
    header = lines[0].split()
    rows = [ln.split() for ln in lines[2:]]  # after the index-name line
    assert "e+" not in text and "e-" not in text
    for col in floats:
        j = header.index(col) + 1  # the index is the first cell of a row
        assert len({_decimals(r[j]) for r in rows}) == 1, (col, [r[j] for r in rows])
    return header, rows


@pytest.mark.unit
def test_table_prints_every_row_of_a_column_alike_and_tells_rows_apart():
    table = pd.DataFrame({
        "generation": [1, 2, 3, 3],
        "displacement_t": [9999.6, 10000.2, 10012.31, 10012.44],  # apart in the 5th digit
        "nacelle_rms_acc_g": [0.1165, 0.11848, 0.1185, 0.1185],   # two equal values
        "max_tension_t": [300.0, 601.2, 610.1, 1234.4],
    }, index=pd.Index([15, 18, 23, 5], name="case_id"))
    text = report.format_table(table)
    header, rows = _assert_fixed_columns(text, ["displacement_t", "nacelle_rms_acc_g",
                                                "max_tension_t"])
    disp = [r[header.index("displacement_t") + 1] for r in rows]
    assert disp == ["9999.6", "10000.2", "10012.3", "10012.4"]
    acc = [r[header.index("nacelle_rms_acc_g") + 1] for r in rows]
    assert acc == ["0.11650", "0.11848", "0.11850", "0.11850"]
    assert [r[header.index("max_tension_t") + 1] for r in rows] == ["300", "601", "610", "1234"]
    assert report.format_table(table.iloc[:0]) == "(no acceptable design on the front)"


def test_run_output_says_acceptable_and_prints_fixed_columns():
    ref = real_runs.reference()
    assert ref.code == 0, ref.stderr
    progress = [ln for ln in ref.stderr.splitlines() if " generation " in ln]
    assert progress and all("  acceptable " in ln for ln in progress)
    assert "feasible" not in ref.stderr + ref.stdout
    lines = ref.stdout.splitlines()
    table = "\n".join(lines[1:-1])  # between the summary line and "record, ... in"
    floats = ["radius_m", "draft_m", "volume_m3", "line_tension_t", "nacelle_rms_acc_g",
              "displacement_t", "max_tension_t"]
    header, rows = _assert_fixed_columns(table, floats)
    assert len(rows) == len(read_run(ref.run_dir / "record.h5").pareto)
    assert len({tuple(r[1:]) for r in rows}) == len(rows)  # no two rows print alike


# ------------------------------------------------------------- the Pareto views
@pytest.fixture
def saved_figures(monkeypatch):
    """Figures saved while the test runs (by file name), left open for inspection."""
    from matplotlib.figure import Figure

    saved = {}
    monkeypatch.setattr(Figure, "savefig",
                        lambda self, path, **kw: saved.__setitem__(Path(path).name, self))
    return saved


def test_run_views_colour_each_pair_of_objectives_by_the_third(tmp_path, capsys,
                                                              saved_figures):
    ref = real_runs.reference()
    run_dir = tmp_path / "run"
    shutil.copytree(ref.run_dir, run_dir)
    for png in run_dir.glob("*.png"):
        png.unlink()
    # resuming the complete record evaluates nothing and writes the report again
    assert cli.main([str(real_runs.write_script(tmp_path)), "--resume",
                     "--run-dir", str(run_dir)]) == 0
    capsys.readouterr()
    front = report.report_table(read_run(run_dir / "record.h5").pareto)
    objectives = {report.ACC, report.DISP, report.TENSION}
    for name, (x, y) in report.VIEWS.items():
        (third,) = objectives - {x, y}
        fig = saved_figures[name]
        ax, bar = fig.axes
        cloud, pareto = ax.collections
        np.testing.assert_allclose(pareto.get_offsets(), front[[x, y]].to_numpy())
        np.testing.assert_allclose(pareto.get_array(), front[third].to_numpy())
        assert bar.get_ylabel() == report._LABELS[third]
        assert third not in (ax.get_xlabel(), ax.get_ylabel())
    assert "pareto_3d.png" in saved_figures


def test_a_run_with_nothing_acceptable_says_so_in_its_views(tmp_path, capsys, saved_figures):
    script = tmp_path / "nothing.py"
    script.write_text(NOTHING_ACCEPTABLE)
    assert cli.main([str(script), "--run-dir", str(tmp_path / "run")]) == 0
    out = capsys.readouterr().out
    assert " 0 acceptable, 0 on the Pareto front" in out
    assert "(no acceptable design on the front)" in out
    assert set(saved_figures) == {*report.VIEWS, "pareto_3d.png"}
    for fig in saved_figures.values():
        (ax,) = fig.axes  # no colour bar, no empty axes with made-up ranges
        assert not ax.axison and len(ax.collections) == 0
        assert [t.get_text() for t in ax.texts] == [report.NOTHING]


def test_sweep_panels_colour_by_the_objective_off_their_axes(tmp_path, saved_figures):
    table = report.report_table(read_run(real_runs.reference().run_dir / "record.h5").pareto)
    report.plot_panels(table, tmp_path / "panels.png")
    fig = saved_figures["panels.png"]
    scatter_axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(scatter_axes) == len(report.PANELS)
    for ax, (x, y) in zip(scatter_axes, report.PANELS):
        np.testing.assert_allclose(ax.collections[0].get_array(),
                                   table[report.colour_of(x, y)].to_numpy())
        assert report.colour_of(x, y) not in (x, y)
    report.plot_panels(table.iloc[:0], tmp_path / "empty.png")
    empty = saved_figures["empty.png"]
    assert len(empty.axes) == 4 and all(not ax.collections for ax in empty.axes)
    assert [t.get_text() for ax in empty.axes for t in ax.texts] == [report.NOTHING] * 4


# ------------------------------------------------------------- read_run: units, metadata
def test_read_run_names_the_unit_of_each_column_and_pareto_csv_converts_them():
    ref = real_runs.reference()
    run = read_run(ref.run_dir / "record.h5")
    assert isinstance(run.metadata, dict)
    assert run.units == {"radius": "m", "draft": "m", "line_tension": "N",
                         "nacelle_rms_acc": "m/s**2", "displacement": "kg",
                         "max_tension": "N", "eval_seconds": "s"}
    assert set(run.units) <= set(run.cases.columns)
    csv = pd.read_csv(ref.run_dir / "pareto.csv", index_col="case_id")
    for col, (name, factor) in report.REPORT_UNITS.items():
        np.testing.assert_allclose(csv[name], run.pareto.loc[csv.index, col] * factor)
    from openmdao.utils.units import convert_units

    np.testing.assert_allclose(csv["displacement_t"], convert_units(
        run.pareto.loc[csv.index, "displacement"].to_numpy(), run.units["displacement"], "t"))


# ------------------------------------------------------------- fowt-evaluate
def test_evaluate_ends_with_a_success_line(tmp_path, capsys):
    src, out = tmp_path / "in.csv", tmp_path / "out.csv"
    pd.DataFrame([GOOD, dict(GOOD, case="b", hs_m=10.0)]).to_csv(src, index=False)
    assert evaluate.main([str(src), "--out", str(out)]) == 0
    std = capsys.readouterr()
    n_ok = int(pd.read_csv(out)["acceptable"].sum())
    assert std.out.strip().splitlines() == [f"2 rows evaluated, {n_ok} acceptable: wrote {out}"]
    assert std.err.strip() == ""


def test_evaluate_names_bad_rows_by_their_line_in_the_file(tmp_path, capsys):
    src, out = tmp_path / "in.csv", tmp_path / "out.csv"
    body = pd.DataFrame([GOOD, dict(GOOD, case="bad", radius_m=-1.0),
                         dict(GOOD, case="deep", water_depth_m=1e9)]).to_csv(index=False)
    header, good, bad, deep = body.strip().splitlines()
    src.write_text("\n".join([header, good, bad, "", deep]) + "\n")  # a blank line 4
    assert evaluate.main([str(src), "--out", str(out)]) == 1
    std = capsys.readouterr()
    assert std.err.strip().splitlines() == [
        f"error: {src}: line 3: radius_m: must be positive, got -1",
        f"error: {src}: line 5: water_depth_m: 1e+09 m beyond the model's range (at most 3000 m)"]
    assert std.out.strip() == f"3 rows evaluated, {int(pd.read_csv(out)['acceptable'].sum())} " \
                              f"acceptable, 2 with bad input: wrote {out}"
    assert list(pd.read_csv(out)["case"]) == ["ok", "bad", "deep"]


def test_evaluate_help_lists_the_columns_and_the_mooring_values(capsys):
    with pytest.raises(SystemExit) as stop:
        evaluate.main(["--help"])
    assert stop.value.code == 0
    text = capsys.readouterr().out
    for col in evaluate.INPUT_COLUMNS:
        assert re.search(rf"^\s+{col}\s", text, re.M), col
    assert "tlp, slack, taut" in text


def test_evaluate_usage_errors_are_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        evaluate.main([str(tmp_path / "in.csv"), "--out", "o.csv", "--workers", "two"])
    assert stop.value.code == 2
    assert "--workers" in _one_error_line(capsys, "error: ")


# ------------------------------------------------------------- fowt-thesis
def test_thesis_comparison_prints_a_summary_and_writes_nothing_unasked(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert thesis_comparison.main([]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert 3 <= len(lines) <= 8 and lines[0].startswith("thesis beside ours: 7 named designs")
    assert any(ln.strip().startswith("worked example: steel mass +0.1 %") for ln in lines)
    assert "--full" in lines[-1] and "--out" in lines[-1]
    assert list(tmp_path.iterdir()) == []


def test_thesis_comparison_full_table_and_csv_on_request(tmp_path, capsys):
    out = tmp_path / "v.csv"
    assert thesis_comparison.main(["--full", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    table = pd.read_csv(out)
    assert list(table.columns) == ["design", "quantity", "thesis", "ours", "diff_pct"]
    assert len(text.splitlines()) > len(table)  # the summary, then every row
    assert text.strip().splitlines()[-1] == f"wrote {out}"
    assert thesis_comparison.main(["--out", str(tmp_path / "no" / "v.csv")]) == 2
    assert "cannot write" in _one_error_line(capsys, "error: ")


# ------------------------------------------------------------- the model's range, up front
@pytest.mark.parametrize(("change", "message"), [
    ("water_depth=1e9", "water_depth: 1e+09 m beyond the model's range (at most 3000 m)"),
    ("radius=(4.0, 150.0)", "radius: upper bound 150 m beyond the model's range (at most 100 m)"),
])
def test_a_study_beyond_the_models_range_is_refused_like_evaluate_does(tmp_path, capsys,
                                                                       monkeypatch, change,
                                                                       message):
    monkeypatch.chdir(tmp_path)
    key = change.split("=")[0]
    script = tmp_path / "beyond.py"
    text = re.sub(rf"{key}=(\([^)]*\)|[0-9.]+)", change, real_runs.SCRIPT, count=1)
    assert change in text
    script.write_text(text)
    assert cli.main([str(script)]) == 2
    assert _one_error_line(capsys).endswith(message)
    assert not (tmp_path / "runs").exists()
    # the same words as fowt-evaluate for the same value (one implementation)
    row = dict(GOOD, water_depth_m=1e9) if key == "water_depth" else dict(GOOD, radius_m=150.0)
    (err,) = evaluate.check_rows(pd.DataFrame([row]))
    assert message.endswith(err.message)


def test_sweep_radii_beyond_the_models_range_are_refused(tmp_path, capsys):
    assert cli.main([str(REPO / "problems" / "slack_6m.py"), "--sweep", "--radii", "10,150",
                     "--run-dir", str(tmp_path / "sweep")]) == 2
    assert "150 m beyond the model's range" in _one_error_line(capsys)
    assert not (tmp_path / "sweep").exists()
