"""``run_problem``: the end-to-end run, the outputs, N2, and every kind of bad input."""

import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import real_runs

from fowt_mdo import cli
from fowt_mdo.constants import TONNE, G
from fowt_mdo.recorders import RunLock, read_run

REPO = Path(__file__).resolve().parents[1]
PROBLEMS = sorted((REPO / "problems").glob("*.py"))
VIEWS = ("pareto_acc_vs_tension.png", "pareto_acc_vs_displacement.png",
         "pareto_tension_vs_displacement.png", "pareto_3d.png")


def _digest(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@pytest.fixture
def ref_copy(tmp_path):
    """A private copy of the reference run (script + complete run folder)."""
    ref = real_runs.reference()
    assert ref.code == 0, ref.stderr
    script = real_runs.write_script(tmp_path)
    run_dir = tmp_path / "run"
    shutil.copytree(ref.run_dir, run_dir)
    return script, run_dir, run_dir / "record.h5"


def _bad(capsys, argv, *fragments):
    """Run main, expect exit 2 and one line on stderr holding ``fragments``."""
    code = cli.main([str(a) for a in argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith("run_problem: error: "), err
    for text in fragments:
        assert text in err[0]
    return err[0]


def test_end_to_end_run_reports_the_pareto_set():
    ref = real_runs.reference()
    assert ref.code == 0, ref.stderr
    progress = [line for line in ref.stderr.splitlines() if " generation " in line]
    assert len(progress) == 3
    for field in ("generation 3/3", "evaluations 24", "acceptable", "front", "elapsed", "ETA"):
        assert field in progress[-1]
    assert "Traceback" not in ref.stderr
    run = read_run(ref.run_dir / "record.h5")
    assert run.metadata["status"] == "complete" and len(run.cases) == real_runs.N_CASES
    assert len(run.pareto) > 0 and run.pareto["acceptable"].all()
    table = pd.read_csv(ref.run_dir / "pareto.csv", index_col="case_id")
    assert list(table.columns) == ["generation", "radius_m", "draft_m", "volume_m3",
                                   "line_tension_t", "nacelle_rms_acc_g", "displacement_t",
                                   "max_tension_t"]
    assert sorted(table.index) == sorted(run.pareto.index)
    p = run.pareto.loc[table.index]
    np.testing.assert_allclose(table["nacelle_rms_acc_g"], p["nacelle_rms_acc"] / G)
    np.testing.assert_allclose(table["displacement_t"], p["displacement"] / TONNE)
    np.testing.assert_allclose(table["max_tension_t"], p["max_tension"] / (TONNE * G))
    for name in VIEWS:
        assert (ref.run_dir / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "nacelle_rms_acc_g" in ref.stdout and f"{len(table)} on the Pareto front" in ref.stdout


def test_resume_of_a_complete_record_evaluates_nothing(ref_copy, capsys):
    script, run_dir, record = ref_copy
    before = _digest(record)
    assert cli.main([str(script), "--run-dir", str(run_dir), "--resume"]) == 0
    assert "nothing to evaluate" in capsys.readouterr().err
    assert _digest(record) == before


def test_existing_record_is_never_overwritten(ref_copy, capsys):
    script, run_dir, record = ref_copy
    before = _digest(record)
    _bad(capsys, [script, "--run-dir", run_dir], "already holds a run", "--resume")
    _bad(capsys, [script, "--run-dir", run_dir, "--resume", "--pop-size", "10"],
         "another specification", "pop_size")
    assert _digest(record) == before


def test_foreign_or_corrupt_records_refuse_to_resume(ref_copy, tmp_path, capsys):
    script, run_dir, record = ref_copy
    other = tmp_path / "other.py"
    other.write_text(script.read_text().replace('"e2e_slack"', '"other_problem"'))
    _bad(capsys, [other, "--run-dir", run_dir, "--resume"],
         "belongs to problem 'e2e_slack', not 'other_problem'")
    for name, data in (("junk", b"this is not HDF5\n" * 64),
                       ("truncated", record.read_bytes()[:4096])):
        folder = tmp_path / name
        folder.mkdir()
        (folder / "record.h5").write_bytes(data)
        _bad(capsys, [script, "--run-dir", folder, "--resume"], str(folder / "record.h5"))
        assert (folder / "record.h5").read_bytes() == data


def test_second_run_on_a_locked_folder_refuses(ref_copy, capsys):
    script, run_dir, _ = ref_copy
    with RunLock(run_dir):
        _bad(capsys, [script, "--run-dir", run_dir, "--resume"], "in use by another run")


def test_bad_scripts_and_options(tmp_path, capsys):
    script = real_runs.write_script(tmp_path)
    _bad(capsys, [tmp_path / "missing.py"], "not found")
    (tmp_path / "nostudy.py").write_text("x = 1\n")
    _bad(capsys, [tmp_path / "nostudy.py"], "defines no `study")
    (tmp_path / "broken.py").write_text("import no_such_module_here\n")
    _bad(capsys, [tmp_path / "broken.py"], "ModuleNotFoundError")
    (tmp_path / "invalid.py").write_text(
        "from fowt_mdo.study.spec import Study\nstudy = Study('bad', mooring='spar', "
        "water_depth=200.0, hs=6.0, line_tension_t=(1.0, 2.0))\n")
    _bad(capsys, [tmp_path / "invalid.py"], "mooring: unknown mooring 'spar'")
    _bad(capsys, [script, "--frobnicate"], "unrecognized arguments: --frobnicate")
    _bad(capsys, [script, "--pop-size", "two"], "--pop-size")
    _bad(capsys, [script, "--pop-size", "2"], "pop_size: must be >= 4")
    _bad(capsys, [script, "--generations", "0"], "generations: must be >= 1")
    _bad(capsys, [], "the following arguments are required: problem")
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    _bad(capsys, [script, "--run-dir", blocker / "run"], "is not writable")


@pytest.mark.parametrize(("script", "options", "refused"), [
    ("slack_6m.py", ["--radii", "10"], "--radii does not apply to an NSGA-II run"),
    ("slack_6m.py", ["--volumes", "2"], "--volumes does not apply to an NSGA-II run"),
    ("slack_6m.py", ["--sweep", "--resume", "--n2"], "--resume and --n2 do not apply to --sweep"),
    ("slack_6m.py", ["--sweep", "--seed", "3"], "--seed does not apply to --sweep"),
    ("thesis_study.py", ["--sweep"], "--sweep does not apply to the thesis study"),
    ("thesis_study.py", ["--n2"], "--n2 does not apply to the thesis study"),
    ("slack_6m.py", ["--sweep", "--volumes", "0"], "--volumes: must be at least 1, got 0"),
])
def test_options_a_mode_does_not_take_are_refused(tmp_path, capsys, monkeypatch, script, options,
                                                  refused):
    """cli.MODE_OPTIONS: what combines with what, refused before anything is written."""
    monkeypatch.chdir(tmp_path)
    _bad(capsys, [REPO / "problems" / script, *options], refused)
    assert list(tmp_path.iterdir()) == []


def test_console_script_gives_one_line_and_exit_2():
    exe = Path(sys.executable).with_name("run_problem")
    proc = subprocess.run([str(exe), "missing.py", "--bogus"], capture_output=True,
                          text=True, timeout=120, check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "run_problem: error: unrecognized arguments: --bogus"


def test_problem_scripts_define_valid_studies():
    names = {p.stem for p in PROBLEMS}
    assert names >= {"tlp_6m", "tlp_10m", "slack_6m", "slack_10m", "taut_6m", "taut_10m",
                     "tlp_6m_60m", "tlp_10m_60m", "slack_6m_60m"}
    from fowt_mdo.study.campaign import ThesisStudy
    from fowt_mdo.study.gradient import SLSQPStudy

    for path in PROBLEMS:
        study = cli.load_study(path)
        assert study.name == path.stem
        if isinstance(study, ThesisStudy):  # the ten-case study, tested in test_sweep.py
            continue
        if isinstance(study, SLSQPStudy):  # on the study of its NSGA-II script (test_slsqp.py)
            study = study.study
        depth = 60.0 if path.stem.endswith("_60m") else 200.0
        assert study.water_depth == depth and study.hs == float(path.stem.split("_")[1][:-1])
        assert study.line_angle_deg == (90.0 if study.mooring == "tlp" else 45.0)


#: the blocks of components/group.py in the N2 order (the thesis's data flow)
N2_BLOCKS = ["design", "turbine", "mooring0", "platform", "hydrostatics", "hydrodynamics",
             "statics", "mooring", "dynamics", "merit"]
#: connections the physics cannot do without (a sample of FOWTGroup._wire)
N2_SOME_CONNECTIONS = {
    ("design.radius", "hydrodynamics.radius"), ("design.hs", "dynamics.hs"),
    ("turbine.thrust", "statics.thrust"), ("turbine.mass", "platform.turbine_mass"),
    ("mooring0.f3", "platform.f3"), ("mooring0.f3", "statics.f3"),
    ("mooring0.line_length", "mooring.line_length"),
    ("platform.mass_matrix", "dynamics.platform_mass_matrix"),
    ("hydrostatics.c_hydro", "statics.c_hydro"), ("hydrostatics.c_hydro", "dynamics.c_hydro"),
    ("hydrodynamics.added_mass", "dynamics.added_mass"), ("statics.pitch", "mooring.pitch"),
    ("mooring.stiffness", "dynamics.stiffness"),
    ("mooring.tension_sensitivity", "dynamics.tension_sensitivity"),
    ("dynamics.nacelle_rms_acc", "merit.nacelle_rms_acc_in"),
}


def _n2_page_model(path):
    """The model data an N2 page embeds: ``var compressedModel = "..."``, zlib-compressed JSON
    in base64 (openmdao/visualization/htmlpp.py, the ``compress`` flag of ``hpp_pyvar``)."""
    import base64
    import json
    import re
    import zlib

    found = re.search(r'var compressedModel = "([A-Za-z0-9+/=]+)"', Path(path).read_text())
    assert found, f"{path}: no embedded model data"
    return json.loads(zlib.decompress(base64.b64decode(found.group(1))))


def _check_n2_model(model):
    """Blocks in order, the sample connections, every input fed, the data flow forward."""
    tree = model["tree"]
    assert [c["name"] for c in tree["children"] if c["type"] == "subsystem"] == N2_BLOCKS
    connections = {(c["src"], c["tgt"]) for c in model["connections_list"]}
    assert N2_SOME_CONNECTIONS <= connections, N2_SOME_CONNECTIONS - connections
    inputs = {f"{block['name']}.{var['name']}" for block in tree["children"]
              for var in block.get("children", []) if var["type"] == "input"}
    assert inputs == {tgt for _, tgt in connections}  # no input left at its default
    order = {name: i for i, name in enumerate(N2_BLOCKS)}
    backward = [(src, tgt) for src, tgt in connections
                if order[src.split(".")[0]] >= order[tgt.split(".")[0]]]
    assert not backward, backward  # the N2 is upper-triangular: no feedback
    return connections


def test_n2_shows_every_block_as_a_subsystem(tmp_path):
    from openmdao.visualization.n2_viewer.n2_viewer import _get_viewer_data

    prob = cli.load_study(REPO / "problems" / "slack_10m.py").setup()
    prob.final_setup()
    _check_n2_model(_get_viewer_data(prob))


def test_n2_from_the_script_and_from_openmdao(tmp_path):
    script = REPO / "problems" / "slack_10m.py"
    proc = subprocess.run([sys.executable, str(script), "--n2", "--run-dir", "n2run"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    ours = _check_n2_model(_n2_page_model(tmp_path / "n2run" / "n2.html"))
    exe = Path(sys.executable).with_name("openmdao")
    proc = subprocess.run([str(exe), "n2", "--no_browser", "-o", "om_n2.html", str(script)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    assert _check_n2_model(_n2_page_model(tmp_path / "om_n2.html")) == ours
    assert not (tmp_path / "runs").exists()  # stopped at final_setup: no record made
