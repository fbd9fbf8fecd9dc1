"""Platform sizing and hydrostatics against the thesis's closed-form numbers (within 1 %; the
ballast, a residual of the buoyancy balance, within 2 % of the buoyancy)."""

import numpy as np
import pytest

from fowt_mdo.constants import RHO_CONCRETE, RHO_WATER, TONNE, G
from fowt_mdo.physics import hydrostatics, platform, turbine
from fowt_mdo.physics.mooring import system as mooring

R, D = 10.0, 29.125  # the worked example (draft printed 29, on the volume grid 29.125)
MOORING = {"TLP": "tlp", "slack catenary": "slack", "taut catenary": "taut"}


def test_steel_mass_matches_thesis(thesis_example):
    printed = thesis_example["structural_properties_table_3"]["steel_mass_t"]
    ours = platform.steel_mass(radius=R, draft=D) / TONNE
    assert ours == pytest.approx(printed, rel=0.01)


def test_displacement_and_c33(thesis_example):
    vol = platform.displaced_volume(radius=R, draft=D)
    assert vol == pytest.approx(np.pi * 100 * 29.125, rel=1e-12)
    # thesis Pareto tables list pi r^2 d under "displacement"
    c33, _ = hydrostatics.waterplane_terms(radius=R, draft=D)
    assert c33 == pytest.approx(thesis_example["restoring_coefficients_table_5"]["C33_N_per_m"],
                                rel=0.01)


def test_ballast_of_thesis_tlps_given_same_mooring_force(thesis_designs):
    """Pareto TLPs: the zero-offset mooring force is 8 T0 (vertical tendons)."""
    tlp = thesis_designs[(thesis_designs.mooring_type == "TLP")
                         & thesis_designs.id.str.startswith("tlp")]
    assert len(tlp) >= 2
    m_wt = turbine.properties()["mass"]
    for row in tlp.itertuples():
        f3 = 8 * row.line_tension_t * TONNE * G
        m_c, h_c = platform.ballast(radius=row.platform_radius_m, draft=row.draft_m, f3=f3,
                                    turbine_mass=m_wt)
        assert m_c / TONNE == pytest.approx(row.concrete_mass_t, rel=0.01), row.id
        assert h_c == pytest.approx(row.concrete_height_m, rel=0.01), row.id


def test_ballast_of_every_named_design_from_our_mooring_force(thesis_designs):
    """Our zero-offset mooring force F3 and our ballast balance against the thesis's ballast.

    The ballast is the residual of the buoyancy balance ``rho V - m_steel - F3/g - m_wt``, so
    its error is bounded as a share of the buoyancy ``rho V`` it balances: 2 %, since the
    thesis does not print its line properties and our catenaries' F3 (MoorPy's property
    scaling) differs from its LINES values by a few per cent. The worked example is left
    out: its own balance does not close (misprint 1 in fowt_mdo/data/README.md). The
    height per tonne of ballast, ``1 / (rho_c pi r^2)``, must match every printed pair to
    the printing's 3-4 digits (1 %), the example included.
    """
    m_wt = turbine.properties()["mass"]
    for row in thesis_designs.itertuples():
        r, d = row.platform_radius_m, row.draft_m
        zero = mooring.zero_offset(MOORING[row.mooring_type], radius=r, draft=d,
                                   depth=row.water_depth_m,
                                   pretension=row.line_tension_t * TONNE * G,
                                   angle_deg=row.mooring_angle_deg)
        assert zero["ok"].all(), (row.id, zero["reason"])
        m_c, h_c = platform.ballast(radius=r, draft=d, f3=zero["f3"], turbine_mass=m_wt)
        buoyancy = RHO_WATER * platform.displaced_volume(radius=r, draft=d)
        printed = row.concrete_mass_t * TONNE
        if row.id != "example_d200":
            assert abs(m_c[0] - printed) <= 0.02 * buoyancy, row.id
        assert h_c[0] / m_c[0] == pytest.approx(row.concrete_height_m / printed, rel=0.01), row.id


def test_mass_properties_of_worked_example(thesis_example):
    m_c = thesis_example["structural_properties_table_3"]["concrete_mass_t"] * TONNE
    h_c = m_c / (RHO_CONCRETE * np.pi * R**2)
    m, cg, mm, icg = platform.mass_properties(radius=R, draft=D, concrete_mass=m_c,
                                              concrete_height=h_c)
    assert cg[0, 2] == pytest.approx(thesis_example["mass_properties_table_4"]
                                     ["center_of_gravity_m"]["z"], abs=0.1)
    assert icg[0, 2] == pytest.approx(291.44e6, rel=0.01)  # yaw inertia, table 4
    # consistent rigid-body matrix: M15 = m zg, M55 = I_cg + m zg^2 (parallel axis)
    assert mm[0, 0, 4] == pytest.approx(m[0] * cg[0, 2], rel=1e-12)
    assert mm[0, 4, 4] == pytest.approx(icg[0, 1] + m[0] * cg[0, 2] ** 2, rel=1e-12)
    assert np.allclose(mm[0], mm[0].T)


def test_solid_cylinder_inertia_is_analytic():
    """A hull that is all ballast (no steel) has the solid cylinder's inertia about its CG."""
    r, d, m = 5.0, 20.0, 1.0e6
    _, cg, mm, icg = platform.mass_properties(radius=r, draft=d, concrete_mass=m,
                                              concrete_height=d, areal_density=0.0)
    assert cg[0, 2] == pytest.approx(-d / 2)
    assert icg[0, 0] == pytest.approx(m * (r**2 / 4 + d**2 / 12))
    assert icg[0, 2] == pytest.approx(m * r**2 / 2)


def test_system_c55_counts_turbine_weight_once():
    m_c = 5249e3
    h_c = m_c / (RHO_CONCRETE * np.pi * R**2)
    m, cg, _, _ = platform.mass_properties(radius=R, draft=D, concrete_mass=m_c,
                                           concrete_height=h_c)
    t = turbine.properties()
    c, c55s, c55p = hydrostatics.restoring(radius=R, draft=D, platform_mass=m,
                                           platform_zg=cg[:, 2], turbine_mass=t["mass"],
                                           turbine_zg=t["cg"][2])
    assert c55s[0] - c55p[0] == pytest.approx(-G * t["mass"] * t["cg"][2], rel=1e-12)
    # thesis 1.0716e8 (platform only); a small difference of two 1.4e9 terms, see README
    assert c55p[0] == pytest.approx(1.0716e8, rel=0.05)
    assert c[0, 3, 3] == c[0, 4, 4] == c55s[0]
