"""One switch between the thesis's model and the best estimate, each choice overridable.

- ``physics="thesis"`` gives the numbers the model gave before the switch existed: the
  named thesis designs and 36 random designs of every class at Hs 6 and 10 m, evaluated by
  the previous release (commit bed56ae) into ``tests/data/thesis_physics_regression.csv``,
  every numeric column to 1e-12 (with that release's default stability convention, the
  system's);
- the best estimate with every choice set back to the thesis's value is the thesis's model;
- each choice moves what it should and nothing else it should not;
- bad choices are one-line errors.
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fowt_mdo.physics import conventions
from fowt_mdo.study.evaluate import evaluate_designs
from fowt_mdo.study.model import build_problem

DATA = Path(__file__).parent / "data" / "thesis_physics_regression.csv"
INPUTS = ["case", "radius_m", "draft_m", "water_depth_m", "mooring", "line_tension_t",
          "line_angle_deg", "hs_m"]


@pytest.fixture(scope="module")
def regression():
    return pd.read_csv(DATA, keep_default_na=False)


def _numeric(df):
    return [c for c in df.columns if c not in INPUTS and c != "reason"
            and pd.api.types.is_numeric_dtype(df[c])]


def test_thesis_physics_gives_the_previous_numbers(regression):
    ours = evaluate_designs(regression[INPUTS], physics="thesis", stability_convention="system")
    for col in _numeric(regression):
        want, got = regression[col].to_numpy(float), ours[col].to_numpy(float)
        scale = np.nanmax(np.abs(want)) if np.isfinite(want).any() else 1.0
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * scale, err_msg=col)
    assert list(ours.reason) == list(regression.reason)


def test_best_with_every_choice_set_back_is_the_thesis_model(regression):
    rows = regression[INPUTS].iloc[::9]
    back = {k: v for k, v in conventions.PRESETS["thesis"].items()}
    a = evaluate_designs(rows, physics="best", **back)
    b = evaluate_designs(rows, physics="thesis")
    for col in _numeric(regression):
        np.testing.assert_array_equal(a[col].to_numpy(float), b[col].to_numpy(float), err_msg=col)


def test_each_choice_moves_what_it_should(regression):
    rows = regression[regression.case == "example_d200"][INPUTS]
    thesis = evaluate_designs(rows, physics="thesis")

    def moved(**choice):
        other = evaluate_designs(rows, physics="thesis", **choice)
        return {c: float(np.max(np.abs(other[c] / thesis[c] - 1.0)))
                for c in ("surge_offset_m", "rms_heave_m", "rms_pitch_deg", "nacelle_rms_acc_g",
                          "free_surface_rms_m", "wn_pitch")}

    rotor = moved(rotor="bem")
    assert rotor["surge_offset_m"] == pytest.approx(1 - 677.3 / 800.0, abs=0.02)   # thrust
    drag = moved(cd_side=0.8, cd_keel=0.6)
    assert drag["surge_offset_m"] == 0.0 and drag["rms_pitch_deg"] > 0.01
    grid = moved(grid="resolved")
    assert grid["surge_offset_m"] == 0.0 and 0.0 < grid["rms_heave_m"]
    modes = moved(natural_frequencies="coupled")
    assert modes["wn_pitch"] > 0.01 and modes["rms_pitch_deg"] < 1e-12


@pytest.mark.parametrize("choice, message", [
    ({"physics": "fast"}, "physics: must be one of best, thesis"),
    ({"rotor": "fast"}, "rotor: must be one of thesis, bem"),
    ({"cd_side": -0.1}, "cd_side: must be a non-negative number"),
    ({"grid": 3}, "grid: must be one of uniform, resolved"),
])
def test_bad_choices_are_one_line_errors(choice, message):
    with pytest.raises(ValueError, match=message) as err:
        build_problem(mooring="tlp", **choice)
    assert "\n" not in str(err.value)
