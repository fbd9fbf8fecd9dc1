"""Design-major batching, rows of one design solved once, and worker processes: none of them
may change a number. Each is checked against the plain evaluation it replaces."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fowt_mdo.physics.batching import repeated_rows
from fowt_mdo.study.evaluate import evaluate_designs

OMEGA = np.linspace(0.1, 3.5, 35)


def _designs():
    """Mixed classes, each design at two sea states (rows apart), and two bad rows."""
    rng = np.random.default_rng(7)
    rows = []
    for kind, tension, angle in (("tlp", (200, 900), 90.0), ("slack", (40, 120), 45.0),
                                 ("taut", (300, 1200), 45.0)):
        for _ in range(4):
            r = rng.uniform(6, 18)
            rows.append(dict(radius_m=r, draft_m=rng.uniform(4000, 12000) / (np.pi * r * r),
                             water_depth_m=200.0, mooring=kind,
                             line_tension_t=rng.uniform(*tension), line_angle_deg=angle))
    rows += [dict(radius_m=10.0, draft_m=29.125, water_depth_m=200.0, mooring="tlp",   # thesis
                  line_tension_t=488.0, line_angle_deg=90.0),                        # designs
             dict(radius_m=10.0, draft_m=41.54, water_depth_m=200.0, mooring="slack",
                  line_tension_t=48.56, line_angle_deg=45.0)]
    base = pd.DataFrame(rows)
    table = pd.concat([base.assign(hs_m=6.0), base.assign(hs_m=10.0)], ignore_index=True)
    table.loc[3, "draft_m"] = 500.0             # deeper than the water
    table.loc[17, "mooring"] = "spread"         # unknown class
    table.insert(0, "case", np.arange(len(table)))
    return table


@pytest.fixture(scope="module")
def reference():
    table = _designs()
    return table, evaluate_designs(table, omega=OMEGA, batch_size=1)


def _same(a, b, rtol=0.0):
    """Same columns, reasons and numbers (to ``rtol``; 0: bit for bit)."""
    num = a.select_dtypes("number").columns
    np.testing.assert_allclose(a[num].to_numpy(float), b[num].to_numpy(float), rtol=rtol,
                               atol=0.0)
    assert list(a.reason) == list(b.reason) and list(a.columns) == list(b.columns)


def test_batches_give_the_one_by_one_numbers(reference):
    """One batch per class against one row per run (the ill-conditioned hydrodynamic systems
    round differently in different batch shapes: ~1e-12 measured)."""
    table, single = reference
    assert single.acceptable.any() and (~single.acceptable).any()
    assert single.reason[3].startswith("invalid input: draft_m")
    _same(evaluate_designs(table, omega=OMEGA), single, rtol=1e-9)


def test_workers_give_the_same_numbers_bit_for_bit(reference):
    table, _ = reference
    here = evaluate_designs(table, omega=OMEGA, batch_size=5)
    _same(evaluate_designs(table, omega=OMEGA, batch_size=5, workers=2), here)


def test_output_follows_the_input_order(reference):
    table, single = reference
    order = np.random.default_rng(3).permutation(len(table))
    shuffled = evaluate_designs(table.iloc[order], omega=OMEGA)
    _same(shuffled, single.iloc[order].reset_index(drop=True), rtol=1e-9)


def test_sea_states_of_one_design_share_statics_but_not_responses(reference):
    table, _ = reference
    batched = evaluate_designs(table, omega=OMEGA)
    good = batched[~batched.reason.str.startswith("invalid")]
    for _, pair in good.groupby(["mooring", "radius_m", "draft_m", "line_tension_t"]):
        if len(pair) != 2:
            continue
        a, b = pair.iloc[0], pair.iloc[1]
        assert a.surge_offset_m == b.surge_offset_m and a.pitch_offset_deg == b.pitch_offset_deg
        assert a.rms_surge_m != b.rms_surge_m


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 3), st.integers(0, 2)), min_size=1, max_size=30))
def test_repeated_rows_reconstructs_every_row(pairs):
    a = np.array([p[0] for p in pairs], float)
    b = np.array([[p[1], -p[1]] for p in pairs], float)
    first, inverse = repeated_rows(a, b)
    assert np.all(np.diff(first) > 0) and np.all(np.diff(inverse) >= 0)
    np.testing.assert_array_equal(a[first][inverse], a)
    np.testing.assert_array_equal(b[first][inverse], b)
    runs = sum(1 for i, p in enumerate(pairs) if i == 0 or p != pairs[i - 1])
    assert len(first) == runs


def test_cli_workers(tmp_path):
    src, out = tmp_path / "in.csv", tmp_path / "out.csv"
    _designs().iloc[:6].to_csv(src, index=False)
    bad = subprocess.run([sys.executable, "-m", "fowt_mdo.study.evaluate", str(src), "--out", str(out),
                          "--workers", "0"], capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and not out.exists()
    assert bad.stderr.strip().splitlines() == ["error: --workers must be at least 1, got 0"]
    run = subprocess.run([sys.executable, "-m", "fowt_mdo.study.evaluate", str(src), "--out", str(out),
                          "--workers", "2"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 1 and "Traceback" not in run.stderr   # row 3 is bad input
    res = pd.read_csv(out)
    assert list(res.case) == list(range(6)) and np.isfinite(res.nacelle_rms_acc_g[0])
