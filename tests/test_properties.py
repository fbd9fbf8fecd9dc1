"""Property-based test of the evaluate interface across and beyond the design space:
no exception but the documented validation, and no NaN/infinity in a figure of merit
without a reason."""

import numpy as np
import pandas as pd
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fowt_mdo.study.evaluate import evaluate_designs

OMEGA = np.linspace(0.1, 3.0, 16)
MERIT = ["nacelle_rms_acc_g", "displacement_t", "windward_max_t", "leeward_max_t"]


BAD = st.sampled_from([float("nan"), float("inf"), 0.0, -1.0, 1e9])


@st.composite
def rows_(draw):
    """A row across and beyond the design space; sometimes one field made invalid."""
    row = {
        "radius_m": draw(st.floats(1.0, 40.0)), "draft_m": draw(st.floats(1.0, 70.0)),
        "water_depth_m": draw(st.sampled_from([30.0, 60.0, 200.0, 300.0])),
        "mooring": draw(st.sampled_from(["tlp", "slack", "taut"])),
        "line_tension_t": draw(st.floats(1.0, 4000.0)), "line_angle_deg": 90.0,
        "hs_m": draw(st.floats(0.5, 20.0)),
    }
    if row["mooring"] != "tlp":
        row["line_angle_deg"] = draw(st.floats(5.0, 89.0))
    if draw(st.integers(0, 4)) == 0:  # one bad field in five rows
        field = draw(st.sampled_from(sorted(row) + ["mooring"]))
        row[field] = "spar" if field == "mooring" else draw(BAD)
    return row


ROW = rows_()


evaluated = []


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(ROW, min_size=1, max_size=4))
def test_evaluate_never_raises_and_never_hides_a_nan(rows):
    out = evaluate_designs(pd.DataFrame(rows), omega=OMEGA)
    evaluated.append(int((~out.reason.str.startswith("invalid input")).sum()))
    assert len(out) == len(rows)
    for _, r in out.iterrows():
        finite = np.all(np.isfinite(r[MERIT].to_numpy(float)))
        if r.acceptable:
            assert finite and r.reason == ""
        else:
            assert isinstance(r.reason, str) and r.reason != ""
        if not finite:
            assert r.reason != ""


def test_the_property_test_reached_the_model():
    """Guard against a strategy that only ever produces invalid rows: of the rows the property
    test evaluated (30 lists of 1-4 rows), at least 10 passed the input validation and went
    through the model."""
    if not evaluated:  # run alone, or before the property test: run it here
        test_evaluate_never_raises_and_never_hides_a_nan()
    assert evaluated, "the property test evaluated nothing"
    assert sum(evaluated) >= 10
