"""The NREL 5 MW rotor table (fowt_mdo.physics.rotor) against published and RAFT numbers.

No WISDEM here: the table is shipped data (``fowt_mdo/data/nrel5mw_rotor.csv``) and RAFT's
value is ``tests/data/rotor_raft_reference.csv``, both written by one run of
``benchmarks/make_rotor_table.py``. The tests read the CSV themselves (pandas) rather than
through the module, so the module's reading and interpolation are checked, not echoed.
"""

import math
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fowt_mdo.physics import rotor

#: NREL 5 MW steady thrust [kN] from NREL/turbine-models, Offshore/NREL_5MW_126_RWT_corrected.csv
#: (the curve FLORIS v4 ships as "nrel_5MW"; OpenFAST steady states). The uncorrected
#: NREL_5MW_126_RWT.csv lies 94.0 kN higher at every wind speed: the rotor weight along the
#: 5 deg shaft (110 t g sin 5 deg) that OpenFAST's RotThrust contains. Along the shaft.
PUBLISHED_THRUST_KN = {5.0: 174.88, 8.0: 384.00, 11.0: 696.60, 15.0: 426.43, 20.0: 324.77}
#: tolerance on the published thrust: the table is 3.7 % low at 5 m/s, 2.4-2.6 % low at
#: 8-11 m/s, 0.9 % low at 15 and 1.5 % high at 20 m/s (rigid blades, RAFT's 20-element
#: blade with thickness-blended polars and its wt_ops schedule against OpenFAST's AeroDyn
#: with its controller; benchmarks/results_rotor.md)
PUBLISHED_REL_TOL = 0.05
#: the issue's requirement: damping at 11 m/s within 5 % of RAFT's on the same rotor
RAFT_REL_TOL = 0.05
#: rated mechanical power [W]: 5 MW electrical / 94.4 % generator efficiency, [J] table 1-1
RATED_MECHANICAL_POWER = 5.0e6 / 0.944
#: the table's aerodynamic power in region 3 (12-22 m/s) stays within 2.4 % of it; beyond
#: 22 m/s RAFT's schedule pitches more than this rigid-blade BEM needs (down to -4.4 % at 24)
REGION3 = (12.0, 22.0)
POWER_REL_TOL = 0.03
#: rated wind speed [m/s] and rotor speed range [rpm], [J] table 1-1
RATED_WIND = 11.4
ROTOR_RPM_RANGE = (6.9, 12.1)
#: rotor-speed schedule tolerance above rated [rpm] (RAFT's wt_ops has 12.11 at two points)
RPM_TOL = 0.02
#: shaft tilt [deg], [J] table 1-1
SHAFT_TILT_DEG = 5.0

REFERENCE = Path(__file__).parent / "data" / "rotor_raft_reference.csv"


@pytest.fixture(scope="module")
def csv():
    """The shipped table, read independently of the module."""
    with resources.files("fowt_mdo.data").joinpath(rotor.TABLE_FILE).open() as fh:
        return pd.read_csv(fh, comment="#")


@pytest.fixture(scope="module")
def raft_reference():
    return pd.read_csv(REFERENCE, comment="#").iloc[0]


@pytest.mark.parametrize("wind", sorted(PUBLISHED_THRUST_KN))
def test_thrust_against_the_published_curve(wind):
    thrust = rotor.operating_point(wind)["thrust_shaft"]
    assert thrust == pytest.approx(PUBLISHED_THRUST_KN[wind] * 1e3, rel=PUBLISHED_REL_TOL)


def test_damping_and_thrust_at_11_m_s_match_raft(raft_reference):
    op = rotor.operating_point(float(raft_reference["wind_speed_m_s"]))
    assert op["damping"] == pytest.approx(raft_reference["raft_damping_N_s_m"], rel=RAFT_REL_TOL)
    assert op["thrust"] == pytest.approx(raft_reference["raft_thrust_N"], rel=RAFT_REL_TOL)
    assert str(raft_reference["raft_version"]) == "2.0.4"


def test_damping_is_the_frozen_derivative_projected_on_the_wind(csv):
    """RAFT's surge damping is cos^2(tilt) dT/dU; the table's dT/dU column is an independent
    finite difference of the thrust, the damping column CCBlade's analytic derivative."""
    ratio = csv["damping_N_s_m"] / csv["dthrust_dwind_frozen_N_s_m"]
    np.testing.assert_allclose(ratio, math.cos(math.radians(SHAFT_TILT_DEG)) ** 2, rtol=2e-3)
    assert np.all(csv["damping_N_s_m"] > 0.0)


def test_frozen_derivative_is_well_below_the_old_2t_over_u_near_rated():
    """Thrust at fixed rotor speed grows slower than U^2 (C_T falls with the tip-speed
    ratio): the old frozen-C_T estimate 2T/U overstates the damping near rated."""
    op = rotor.operating_point(11.0)
    assert op["damping"] < 0.75 * op["quasi_steady_2t_over_u"]
    np.testing.assert_allclose(op["quasi_steady_2t_over_u"], 2 * op["thrust"] / 11.0, rtol=1e-5)


def test_region3_power_is_rated(csv):
    rows = csv[csv["wind_speed_m_s"].between(*REGION3)]
    assert len(rows) > 0
    np.testing.assert_allclose(rows["power_W"], RATED_MECHANICAL_POWER, rtol=POWER_REL_TOL)


def test_power_is_torque_times_rotor_speed(csv):
    omega = csv["rotor_speed_rpm"] * math.pi / 30.0
    np.testing.assert_allclose(csv["power_W"], csv["torque_N_m"] * omega, rtol=1e-4)


def test_thrust_peaks_near_rated(csv):
    peak = csv["wind_speed_m_s"][csv["thrust_N"].idxmax()]
    assert abs(peak - RATED_WIND) <= 0.5
    below = csv[csv["wind_speed_m_s"] <= peak]
    assert np.all(np.diff(below["thrust_N"]) > 0.0)
    assert np.all(np.diff(below["power_W"]) > 0.0)


def test_pitch_is_zero_below_rated_and_rises_above(csv):
    below = csv[csv["wind_speed_m_s"] < RATED_WIND]
    above = csv[csv["wind_speed_m_s"] > RATED_WIND]
    assert np.all(below["blade_pitch_deg"] == 0.0)
    assert np.all(above["blade_pitch_deg"] > 0.0)
    assert np.all(np.diff(above["blade_pitch_deg"]) > 0.0)
    lo, hi = ROTOR_RPM_RANGE
    assert csv["rotor_speed_rpm"].min() >= lo
    assert csv["rotor_speed_rpm"].max() <= hi + RPM_TOL
    region3 = csv[csv["wind_speed_m_s"] >= REGION3[0]]
    np.testing.assert_allclose(region3["rotor_speed_rpm"], hi, atol=RPM_TOL)


def test_interpolation_reproduces_rows(csv):
    for _, row in csv.iterrows():
        op = rotor.operating_point(float(row["wind_speed_m_s"]))
        for key, name in rotor.COLUMNS.items():
            assert op[key] == row[name], (key, row["wind_speed_m_s"])


@pytest.mark.parametrize("i,t", [(0, 0.5), (16, 0.3), (17, 0.75), (43, 0.1)])
def test_interpolation_is_linear_between_rows(csv, i, t):
    a, b = csv.iloc[i], csv.iloc[i + 1]
    wind = (1 - t) * a["wind_speed_m_s"] + t * b["wind_speed_m_s"]
    op = rotor.operating_point(wind)
    for key, name in rotor.COLUMNS.items():
        assert op[key] == pytest.approx((1 - t) * a[name] + t * b[name], rel=1e-12, abs=1e-9)


def test_table_range_and_sources():
    assert rotor.wind_range() == (3.0, 25.0)
    header = " ".join(rotor.sources())
    for needed in ("CCBlade", "RAFT", "1.225", "aeroServoMod 1", "tilt"):
        assert needed in header


@pytest.mark.parametrize("bad", [2.99, 25.01, -11.0, math.nan, math.inf, -math.inf])
def test_bad_wind_speeds_raise(bad):
    with pytest.raises(ValueError, match=r"outside the rotor table's range \[3, 25\]") as err:
        rotor.operating_point(bad)
    assert repr(float(bad)) in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("bad", ["11", None, True])
def test_non_numbers_raise(bad):
    with pytest.raises(TypeError, match="real number"):
        rotor.operating_point(bad)
