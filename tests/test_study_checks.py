"""The input checks of problem specifications: every bad Study field is refused before
anything runs, in one line that starts with the field's name (``field: what is wrong``), both
from ``Study(...)`` and from ``run_problem`` on a problem script (exit 2, nothing written)."""

import pytest

from fowt_mdo import cli
from fowt_mdo.study.spec import Study

BASE = {"name": "v", "mooring": "tlp", "water_depth": 200.0, "hs": 6.0,
        "line_tension_t": (100.0, 1400.0)}
NAN, INF = float("nan"), float("inf")
#: field -> bad values (each one on its own); bounds: unordered, non-positive, infinite,
#: not a pair; the draft range must stay below the water depth
BAD = {
    "name": ["a b", "", 5],
    "mooring": ["spar", None],
    "water_depth": [-5.0, 0, "deep", True],
    "hs": [NAN, INF, 0.0],
    "line_tension_t": [(-1.0, 5.0), (5.0, 1.0), (1.0,), "ab", (1.0, INF), (1.0, "x")],
    "radius": [(22.0, 4.0), (0.0, 5.0), (4.0, 4.0), None],
    "draft": [(2.0, 250.0), (2.0, 200.0), (50.0, 2.0), (-1.0, 10.0)],
    "line_angle_deg": [0.0, 95.0, NAN],
    "spectrum": ["nope"],
    "tp": [0.0],
    "pop_size": [3, 4.5, True],
    "generations": [0, 1.0],
    "seed": [-1, "1"],
    "omega": [[1.0, 0.5], [1.0], [0.0, 1.0], "abc", [[1.0, 2.0], [3.0, 4.0]]],
    "hydro_backend": ["cfd"],
    "criteria": [{"nonsense": 1}, "x", {"stability_convention": "other"},
                 {"pitch_sigma": -1.0}, {"static_pitch_classes": "tlp"}],
    "batch": ["yes"],
    "physics": ["fast", None],
    "physics_options": [{"rotor": "fast"}, "x", {"cd_side": -1.0}, {"grid": "fine"},
                        {"stability_convention": "thesis"}, {"drag": 1.0}],
    "wind_speed": [0.0, 30.0, "calm"],
}
CASES = [(field, {field: value}) for field, values in BAD.items() for value in values]
CASES += [("tp", {"spectrum": "jonswap"}), ("tp", {"spectrum": "jonswap", "tp": -1.0}),
          ("wind_speed", {"physics": "thesis", "wind_speed": 9.0})]
IDS = [f"{field}-{i}" for i, (field, _) in enumerate(CASES)]


def test_every_field_of_a_study_has_a_bad_case():
    import dataclasses

    assert {f.name for f in dataclasses.fields(Study)} == set(BAD)


@pytest.mark.parametrize(("field", "change"), CASES, ids=IDS)
def test_each_bad_field_is_one_line_naming_it(field, change):
    with pytest.raises(ValueError, match=f"^{field}: ") as info:
        Study(**{**BASE, **change})
    assert "\n" not in str(info.value)


def _script(folder, change):
    spec = ", ".join(f"{k}={v!r}" for k, v in {**BASE, **change}.items())
    path = folder / "bad_problem.py"
    path.write_text("from fowt_mdo.study.spec import Study\n"
                    f"nan, inf = float('nan'), float('inf')\nstudy = Study({spec})\n")
    return path


@pytest.mark.parametrize(("field", "change"), CASES, ids=IDS)
def test_run_problem_refuses_each_bad_field_before_running(tmp_path, capsys, monkeypatch,
                                                           field, change):
    monkeypatch.chdir(tmp_path)
    script = _script(tmp_path, change)
    assert cli.main([str(script)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"run_problem: error: {script}: {field}: "), err
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize(("option", "field"), [("--pop-size", "pop_size"),
                                                ("--generations", "generations"),
                                                ("--seed", "seed")])
def test_command_line_overrides_are_checked_too(tmp_path, capsys, monkeypatch, option, field):
    monkeypatch.chdir(tmp_path)
    script = _script(tmp_path, {})
    assert cli.main([str(script), option, "-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"run_problem: error: {field}: "), err
    assert not (tmp_path / "runs").exists()


def test_a_study_round_trips_through_its_specification():
    study = Study(**BASE)
    assert Study.from_dict(study.to_dict()) == study
    assert study.replace(pop_size=8).pop_size == 8


def test_an_unknown_field_in_a_stored_specification_is_named():
    with pytest.raises(ValueError, match="^colour: unknown study field$"):
        Study.from_dict({**Study(**BASE).to_dict(), "colour": "red"})
