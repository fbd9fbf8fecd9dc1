"""The OpenMDAO chain of one design, hull to figures of merit, checked against independent
calculations: MoorPy's own equilibrium solver, finite differences of MoorPy tensions,
head-sea symmetry and closed forms."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from fowt_mdo.constants import PITCH, RHO_WATER, TONNE, G
from fowt_mdo.physics import dynamics, turbine, waves
from fowt_mdo.physics.mooring import moorpy_system
from fowt_mdo.physics.mooring import system as mooring
from fowt_mdo.study.evaluate import evaluate_designs
from fowt_mdo.study.model import build_problem

OMEGA = np.linspace(0.1, 3.5, 35)
EXAMPLE = dict(radius=10.0, draft=29.125, water_depth=200.0, line_tension=488.0 * TONNE * G,
               line_angle=90.0, hs=6.0)
SLACK = dict(radius=10.0, draft=41.54, water_depth=200.0, line_tension=48.56 * TONNE * G,
             line_angle=45.0, hs=6.0)
TAUT = dict(radius=22.0, draft=3.966, water_depth=200.0, line_tension=782.6 * TONNE * G,
            line_angle=45.0, hs=10.0)
CASES = {"tlp": EXAMPLE, "slack": SLACK, "taut": TAUT}


def _run(kind, design):
    prob = build_problem(mooring=kind, omega=OMEGA)
    prob.setup(check=False)
    for name, val in design.items():
        prob.set_val(name, val)
    prob.run_model()
    return prob


@pytest.fixture(scope="module", params=sorted(CASES))
def solved(request):
    return request.param, _run(request.param, CASES[request.param])


def test_closed_form_outputs_of_worked_example():
    p = _run("tlp", EXAMPLE)
    vol = np.pi * 10.0**2 * 29.125
    m_wt = turbine.properties()["mass"]
    steel = p.get_val("platform.steel_mass")[0]
    assert steel / TONNE == pytest.approx(326.0, rel=0.01)  # thesis table 3
    assert p.get_val("mooring0.f3")[0] == pytest.approx(8 * EXAMPLE["line_tension"], rel=1e-9)
    expect = RHO_WATER * vol - steel - 8 * 488.0 * TONNE - m_wt
    assert p.get_val("platform.concrete_mass")[0] == pytest.approx(expect, rel=1e-9)
    assert p.get_val("hydrostatics.c33")[0] == pytest.approx(3.17e6, rel=0.01)  # table 5


def test_static_offset_equals_moorpy_equilibrium(solved):
    """The Newton solve inside OpenMDAO against MoorPy's own equilibrium solver."""
    kind, p = solved
    ext = np.zeros((1, 6))
    ext[0, 0], ext[0, PITCH] = p.get_val("turbine.thrust")[0], p.get_val("turbine.moment")[0]
    d = CASES[kind]
    ref = moorpy_system.static_equilibrium_reference(
        kind, radius=d["radius"], draft=d["draft"], depth=d["water_depth"],
        angle_deg=d["line_angle"], line_length=p.get_val("mooring0.line_length"),
        f3=p.get_val("mooring0.f3"), c_hydro=p.get_val("hydrostatics.c_hydro"),
        external_force=ext)
    ours = [p.get_val("statics.surge")[0], p.get_val("statics.heave")[0],
            p.get_val("statics.pitch")[0]]
    assert ours[0] == pytest.approx(ref[0, 0], rel=1e-4, abs=1e-4)
    assert ours[1] == pytest.approx(ref[0, 2], rel=1e-4, abs=1e-4)
    assert ours[2] == pytest.approx(ref[0, PITCH], rel=1e-4, abs=1e-7)
    assert p.get_val("mooring.no_equilibrium")[0] == 0.0


def test_head_seas_excite_no_sway_roll_yaw(solved):
    _, p = solved
    rms = p.get_val("dynamics.rms_motion")[0]
    assert rms[0] > 0.05 and rms[4] > 1e-4
    assert rms[1] < 1e-8 * rms[0] and rms[3] < 1e-8 * rms[4] and rms[5] < 1e-8 * rms[4]


def test_tension_raos_equal_finite_differences_of_moorpy(solved):
    """sum_i k_i xi_i against central differences of MoorPy's fairlead tensions along xi."""
    kind, p = solved
    d = CASES[kind]
    xi = p.get_val("dynamics.rao_re")[0] + 1j * p.get_val("dynamics.rao_im")[0]
    k = waves.wavenumber(OMEGA, d["water_depth"])[None]
    der = dynamics.derived_raos(OMEGA, xi[None], hub_height=90.0,
                                radius=np.array([d["radius"]]), wavenumber=k,
                                tension_sensitivity=p.get_val("mooring.tension_sensitivity"))
    j = int(np.argmax(np.abs(xi[:, 0])))  # the frequency of largest surge
    off = np.array([[p.get_val("statics.surge")[0], 0, p.get_val("statics.heave")[0], 0,
                     p.get_val("statics.pitch")[0], 0]])
    for part in (np.real, np.imag):
        direction = part(xi[j])
        eps = 1e-4 / max(np.abs(direction).max(), 1e-12)
        t = [mooring.at_offset(kind, radius=d["radius"], draft=d["draft"],
                               depth=d["water_depth"], angle_deg=d["line_angle"],
                               line_length=p.get_val("mooring0.line_length"),
                               offset=off + s * eps * direction)["tension"][0]
             for s in (1.0, -1.0)]
        fd = (t[0] - t[1]) / (2 * eps)
        assert np.allclose(part(der["tension"][0, j]), fd, rtol=1e-3,
                           atol=1e-6 * np.abs(fd).max())


def test_batch_equals_one_by_one():
    rows = pd.DataFrame([
        dict(radius_m=10, draft_m=29.125, water_depth_m=200, mooring="tlp", line_tension_t=488,
             line_angle_deg=90, hs_m=6),
        dict(radius_m=9, draft_m=47.89, water_depth_m=200, mooring="tlp", line_tension_t=400.7,
             line_angle_deg=90, hs_m=10),
        dict(radius_m=12, draft_m=20, water_depth_m=60, mooring="tlp", line_tension_t=300,
             line_angle_deg=90, hs_m=6),
    ])
    batch = evaluate_designs(rows, omega=OMEGA)
    single = evaluate_designs(rows, omega=OMEGA, batch_size=1)
    num = batch.select_dtypes("number").columns
    assert np.allclose(batch[num].to_numpy(float), single[num].to_numpy(float), rtol=1e-9,
                       equal_nan=True)
    assert list(batch.reason) == list(single.reason)


def test_impossible_designs_are_infeasible_with_reason_not_nan():
    rows = pd.DataFrame([
        # tiny hull, huge tendon tension: negative ballast
        dict(radius_m=4, draft_m=10, water_depth_m=200, mooring="tlp", line_tension_t=1400,
             line_angle_deg=90, hs_m=6),
        # long, heavy hull with no ballast room: ballast taller than the draft is impossible
        # for concrete heavier than water, so check the other limit: a slack line too light
        dict(radius_m=10, draft_m=30, water_depth_m=200, mooring="slack", line_tension_t=1,
             line_angle_deg=45, hs_m=6),
    ])
    out = evaluate_designs(rows, omega=OMEGA)
    assert not out.acceptable.any()
    assert "ballast mass negative" in out.reason[0]
    assert "mooring" in out.reason[1]
    merit = ["nacelle_rms_acc_g", "displacement_t", "windward_max_t", "leeward_max_t"]
    assert np.all(np.isfinite(out[merit].to_numpy(float)))


def test_cli_reports_bad_rows_and_still_writes_the_good(tmp_path):
    good = dict(case="ok", radius_m=10, draft_m=29.125, water_depth_m=200, mooring="tlp",
                line_tension_t=488, line_angle_deg=90, hs_m=6)
    bad = [dict(good, case="r", radius_m=-1), dict(good, case="d", draft_m=250),
           dict(good, case="m", mooring="spar"), dict(good, case="t", line_tension_t=np.nan),
           dict(good, case="h", hs_m=0)]
    src = tmp_path / "in.csv"
    pd.DataFrame([good] + bad).to_csv(src, index=False)
    out = tmp_path / "out.csv"
    proc = subprocess.run([sys.executable, "-m", "fowt_mdo.study.evaluate", str(src), "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("error:")]
    assert len(lines) == 5
    for ln, field in zip(lines, ["radius_m", "draft_m", "mooring", "line_tension_t", "hs_m"]):
        assert field in ln and " line " in ln
    assert "Traceback" not in proc.stderr
    res = pd.read_csv(out)
    assert list(res.case) == ["ok", "r", "d", "m", "t", "h"]
    assert np.isfinite(res.nacelle_rms_acc_g[0])
    assert res.reason[1:].str.startswith("invalid input").all()


def test_cli_missing_file_is_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "fowt_mdo.study.evaluate", str(tmp_path / "nope.csv"),
                           "--out", str(tmp_path / "o.csv")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "nope.csv" in proc.stderr


def test_inputs_beyond_the_models_range_are_rejected_by_name():
    """A 1e9 m depth once asked the hydrodynamics for tens of GB: now an input error."""
    from fowt_mdo.physics.hydrodynamics import cylinder_coefficients

    with pytest.raises(ValueError, match="depth"):
        cylinder_coefficients(10.0, 29.0, 1e9, OMEGA)
    with pytest.raises(ValueError, match="radius"):
        cylinder_coefficients(1e9, 29.0, 200.0, OMEGA)
    rows = pd.DataFrame([dict(radius_m=10, draft_m=29, water_depth_m=1e9, mooring="tlp",
                              line_tension_t=488, line_angle_deg=90, hs_m=6)])
    out = evaluate_designs(rows, omega=OMEGA)
    assert out.reason[0].startswith("invalid input: water_depth_m")
