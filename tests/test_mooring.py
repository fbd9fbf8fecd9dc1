"""Tests of the mooring adapter (fowt_mdo.physics.mooring: system, lines, batch).

Order: analytic benchmarks, consistency of the analytic derivatives with central finite
differences (of our own force and of MoorPy's own line tensions), agreement with MoorPy's
``Body`` and ``System``, invariances of the symmetric layout, failure handling, and the
two line solvers: the vectorised catenary (``line_solver="numpy"``, the default) against
MoorPy's per-line catenary (``"moorpy"``) on random batches of all three kinds, batched
against one-by-one, and mixed batches of valid and invalid designs.

Tolerance of numpy against moorpy: ``1e-6`` of the largest entry of each design's block
of one unit (forces, moments; the four 3x3 blocks of the stiffness; tensions; the
translational and rotational columns of dT/dxi); lengths and ``f3`` ``1e-10`` (the same
length iteration on both engines, to ``ln T`` within ``1e-9``; measured ~2e-11).
"""

from __future__ import annotations

import numpy as np
import pytest

from fowt_mdo.constants import (
    LEEWARD_GROUP,
    LINE_BREAKING_LOAD,
    LINES_PER_GROUP,
    MOORING_TYPES,
    N_LINES,
    PITCH,
    RHO_WATER,
    ROLL,
    SURGE,
    SWAY,
    TONNE,
    WINDWARD_GROUP,
    G,
)
from fowt_mdo.physics.mooring import batch as mooring_batch
from fowt_mdo.physics.mooring import moorpy_system
from fowt_mdo.physics.mooring import system as mooring
from fowt_mdo.physics.mooring.lines import hanging_length
from fowt_mdo.physics.rigid_body import euler_rate_matrix

#: one representative design per class: (radius, draft, depth, pretension [t], angle)
DESIGNS = {
    "tlp": (10.0, 29.125, 200.0, 488.0, 90.0),     # the thesis's worked example
    "slack": (10.0, 41.54, 200.0, 48.56, 45.0),    # thesis slack1_hs6_d200
    "taut": (22.0, 3.966, 200.0, 782.6, 45.0),     # thesis taut1_hs6_d200
}
#: a generic offset with all six dofs non-zero [m, rad]
GENERIC_OFFSET = np.array([3.0, 0.4, -0.08, 0.012, 0.021, 0.015])
THRUST, MOMENT = 800.0e3, 72.0e6


SOLVERS = mooring.LINE_SOLVERS


def _design(kind, line_solver=mooring.DEFAULT_LINE_SOLVER):
    r, d, h, t0, ang = DESIGNS[kind]
    z = mooring.zero_offset(kind, radius=r, draft=d, depth=h, pretension=t0 * TONNE * G,
                            angle_deg=ang, line_solver=line_solver)
    assert z["ok"].all(), z["reason"]
    geo = dict(radius=r, draft=d, depth=h, angle_deg=ang, line_length=z["line_length"])
    return geo, z


def _c_hydro(radius):
    """A plausible linear restoring for the tests (waterplane terms plus a pitch margin)."""
    c = np.zeros((6, 6))
    c[2, 2] = RHO_WATER * G * np.pi * radius**2
    c[3, 3] = c[4, 4] = RHO_WATER * G * np.pi * radius**4 / 4.0 + 2.0e8
    return c


def _central_fd(fun, x0, steps):
    """Columns d fun / d x_j by central differences."""
    cols = []
    for j, h in enumerate(steps):
        e = np.zeros_like(x0)
        e[j] = h
        cols.append((fun(x0 + e) - fun(x0 - e)) / (2.0 * h))
    return np.stack(cols, axis=-1)


FD_STEPS = np.array([1e-3, 1e-3, 1e-4, 1e-5, 1e-5, 1e-5])


def _assert_close_by_column(a, b, rtol):
    """|a - b| <= rtol * (largest entry of b's column), the scale of each dof."""
    scale = np.broadcast_to(np.max(np.abs(b), axis=-2, keepdims=True), b.shape)
    np.testing.assert_array_less(np.abs(a - b), rtol * scale + 1e-12)


# ---------------------------------------------------------------- line properties, benchmarks

@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_line_types_have_the_thesis_breaking_load(kind):
    lt = mooring.line_type(kind)
    assert lt["mbl"] == pytest.approx(LINE_BREAKING_LOAD, rel=1e-9)
    assert lt["EA"] > 1e8 and lt["w"] > 0.0 and 0.1 < lt["d_nom"] < 0.4


def test_slack_line_is_light_enough_for_the_thesis_pretensions():
    """Hanging weight over 171 m (29 m draft, 200 m depth) below the 47 t of [T]'s slack."""
    lt = mooring.line_type("slack")
    assert lt["w"] * 171.0 / G / TONNE < 47.0


@pytest.mark.parametrize("solver", SOLVERS)
def test_tlp_vertical_force_is_eight_pretensions(solver):
    geo, z = _design("tlp", solver)
    t0 = DESIGNS["tlp"][3] * TONNE * G
    assert z["f3"][0] == pytest.approx(N_LINES * t0, rel=1e-12)
    a = mooring.at_offset("tlp", offset=np.zeros(6), line_solver=solver, **geo)
    np.testing.assert_allclose(a["force"][0], [0, 0, -N_LINES * t0, 0, 0, 0], atol=1e-6)
    np.testing.assert_allclose(a["tension"][0], [t0, t0], rtol=1e-12)


def test_tlp_zero_offset_stiffness_against_vertical_tendon_theory():
    """K33 = n EA/L exactly; K11 = n / (ln(V_F/V_A)/w + L/EA) ~ n T/L (weight: ~2 % lower)."""
    geo, _ = _design("tlp")
    lt = mooring.line_type("tlp")
    t0 = DESIGNS["tlp"][3] * TONNE * G
    length = geo["line_length"][0]
    k = mooring.at_offset("tlp", offset=np.zeros(6), **geo)["stiffness"][0]
    assert k[2, 2] == pytest.approx(N_LINES * lt["EA"] / length, rel=1e-9)
    v_a = t0 - lt["w"] * length
    k_lat = 1.0 / (np.log(t0 / v_a) / lt["w"] + length / lt["EA"])
    assert k[0, 0] == pytest.approx(N_LINES * k_lat, rel=1e-9)
    assert k[0, 0] == pytest.approx(N_LINES * t0 / length, rel=0.03)
    # MoorPy's iterative catenary just beyond its vertical threshold (0.017 m here) agrees;
    # the FD error grows as h^2 (K11 rises by 3e-2 per m^2 of surge)
    def surge_force(x):
        return mooring.at_offset("tlp", offset=[x[0], 0, 0, 0, 0, 0], **geo)["force"][0, :1]
    k_fd = -_central_fd(surge_force, np.zeros(1), [0.02])[0, 0]
    assert k[0, 0] == pytest.approx(k_fd, rel=1e-5)


# ---------------------------------------------------------------- derivatives vs FD

@pytest.mark.parametrize("kind", MOORING_TYPES)
@pytest.mark.parametrize("where", ["zero", "generic"])
def test_stiffness_is_minus_the_jacobian_of_the_force(kind, where):
    """Analytic stiffness vs central FD of our force, rtol 1e-5 of each column's scale."""
    geo, _ = _design(kind)
    xi0 = np.zeros(6) if where == "zero" else GENERIC_OFFSET

    def force(xi):
        return mooring.at_offset(kind, offset=xi, **geo)["force"][0]

    a = mooring.at_offset(kind, offset=xi0, **geo)
    assert a["ok"].all(), a["reason"]
    _assert_close_by_column(a["stiffness"][0], -_central_fd(force, xi0, FD_STEPS), 1e-5)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_tensions_and_sensitivities_against_moorpy_lines(kind, solver):
    """Tensions equal MoorPy's ``Line.TB``; dT/dxi vs central FD of them (rtol 1e-5)."""
    geo, _ = _design(kind, solver)
    scalars = {key: float(np.ravel(val)[0]) for key, val in geo.items()}
    ms = moorpy_system.build_system(kind, **scalars)
    body = ms.bodyList[0]
    first_line = {g: g * LINES_PER_GROUP for g in (WINDWARD_GROUP, LEEWARD_GROUP)}

    def moorpy_tensions(xi):
        body.setPosition(xi)
        for line in ms.lineList:
            line.staticSolve(tol=1e-10)
        return np.array([ms.lineList[first_line[g]].TB for g in (WINDWARD_GROUP, LEEWARD_GROUP)])

    a = mooring.at_offset(kind, offset=GENERIC_OFFSET, line_solver=solver, **geo)
    np.testing.assert_allclose(a["tension"][0], moorpy_tensions(GENERIC_OFFSET), rtol=1e-8)
    fd = _central_fd(moorpy_tensions, GENERIC_OFFSET, FD_STEPS)
    _assert_close_by_column(a["tension_sensitivity"][0], fd, 1e-5)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_force_and_stiffness_equal_moorpy_body(kind, solver):
    """Our 4-line assembly vs MoorPy's 8-line Body (getForces, getStiffnessA x Euler map)."""
    geo, _ = _design(kind, solver)
    scalars = {key: float(np.ravel(val)[0]) for key, val in geo.items()}
    ms = moorpy_system.build_system(kind, **scalars)
    body = ms.bodyList[0]
    xi = np.array([4.0, 0.3, -0.04, 0.002, 0.013, 0.003])
    body.setPosition(xi)
    for line in ms.lineList:
        line.staticSolve(tol=1e-10)
    f_mp = body.getForces(lines_only=True, all_DOFs=True)
    e_map = np.eye(6)
    e_map[3:, 3:] = euler_rate_matrix(*xi[3:])
    k_mp = body.getStiffnessA(lines_only=True, all_DOFs=True) @ e_map
    a = mooring.at_offset(kind, offset=xi, line_solver=solver, **geo)
    np.testing.assert_allclose(a["force"][0], f_mp, rtol=1e-7, atol=1e-3)
    _assert_close_by_column(a["stiffness"][0], k_mp, 1e-7)


# ---------------------------------------------------------------- invariances and signs

@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_zero_offset_symmetry(kind):
    geo, z = _design(kind)
    a = mooring.at_offset(kind, offset=np.zeros(6), **geo)
    k = a["stiffness"][0]
    scale = np.abs(k).max()
    np.testing.assert_allclose(k, k.T, atol=1e-10 * scale)
    assert k[SWAY, SWAY] == pytest.approx(k[SURGE, SURGE], rel=1e-10)
    assert k[ROLL, ROLL] == pytest.approx(k[PITCH, PITCH], rel=1e-10)
    assert k[SWAY, ROLL] == pytest.approx(-k[SURGE, PITCH], rel=1e-10)
    np.testing.assert_allclose(a["force"][0], [0, 0, -z["f3"][0], 0, 0, 0],
                               atol=1e-7 * z["f3"][0])
    t0 = DESIGNS[kind][3] * TONNE * G
    np.testing.assert_allclose(a["group_tension"][0], t0, rtol=1e-8)


@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_sway_and_roll_mirror_surge_and_pitch(kind):
    """A 90 deg turn of the offset about z turns force, moment and group tensions with it."""
    geo, _ = _design(kind)
    s, zz, th = 3.0, -0.05, 0.02
    a = mooring.at_offset(kind, offset=[s, 0, zz, 0, th, 0], **geo)
    b = mooring.at_offset(kind, offset=[0, s, zz, -th, 0, 0], **geo)
    fa, fb = a["force"][0], b["force"][0]
    turned = np.array([-fa[1], fa[0], fa[2], -fa[4], fa[3], fa[5]])
    np.testing.assert_allclose(fb, turned, rtol=1e-8, atol=1e-6 * np.abs(fa).max())
    # group order (180, 0, 90, 270): the 180 deg group's role goes to the 270 deg group
    np.testing.assert_allclose(b["group_tension"][0][[3, 2, 0, 1]], a["group_tension"][0],
                               rtol=1e-8)


def test_signs_thrust_direction_and_windward_tightening():
    geo, _ = _design("tlp")
    a = mooring.at_offset("tlp", offset=[4.0, 0, 0, 0, 0.006, 0], **geo)
    assert a["force"][0, SURGE] < 0.0            # restoring against +x surge
    t_w, t_l = a["tension"][0]
    assert t_w > t_l                             # windward (180 deg) lines tighten
    sens = a["tension_sensitivity"][0]
    assert sens[0, SURGE] > 0 and sens[0, PITCH] > 0 and sens[1, PITCH] < 0


# ---------------------------------------------------------------- static equilibrium

@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_static_reference_against_linear_estimate_for_small_thrust(kind):
    """2 % of the rated thrust: surge and pitch within 0.5 % of (K0 + C)^-1 F, heave ~ 0.

    Not smaller: MoorPy's vertical-line branch gives a tendon no horizontal force below a
    span of 1e-4 of its height (0.017 m), so MoorPy's own solver drifts to that span.
    """
    geo, z = _design(kind)
    c = _c_hydro(geo["radius"])
    ext = np.array([THRUST, 0, 0, 0, MOMENT, 0]) * 0.02
    xi = moorpy_system.static_equilibrium_reference(kind, f3=z["f3"], c_hydro=c, external_force=ext,
                                              **geo)[0]
    k0 = mooring.at_offset(kind, offset=np.zeros(6), **geo)["stiffness"][0]
    xi_lin = np.linalg.solve(k0 + c, ext)
    np.testing.assert_allclose(xi[[SURGE, PITCH]], xi_lin[[SURGE, PITCH]], rtol=5e-3)
    np.testing.assert_allclose(xi[[SWAY, 2, ROLL, 5]], 0.0, atol=2e-3 * abs(xi_lin[SURGE]))


@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_static_reference_balances_our_force_at_rated_thrust(kind):
    """MoorPy's equilibrium (8 lines) zeroes our residual F(xi) + f3 e3 - C xi + F_ext."""
    geo, z = _design(kind)
    c = _c_hydro(geo["radius"])
    ext = np.array([THRUST, 0, 0, 0, MOMENT, 0])
    xi = moorpy_system.static_equilibrium_reference(kind, f3=z["f3"], c_hydro=c, external_force=ext,
                                              **geo)[0]
    assert xi[PITCH] > 0.0                       # tower top toward +x
    # taut 45 deg lines on the wide, shallow hull couple pitch into surge (K15 > 0):
    # its keel drifts slightly upwind
    assert xi[SURGE] > 0.0 if kind != "taut" else xi[SURGE] < 0.0
    res = mooring.at_offset(kind, offset=xi, **geo)["force"][0] - c @ xi + ext
    res[2] += z["f3"][0]
    np.testing.assert_array_less(np.abs(res), 1e-6 * np.array([THRUST] * 3 + [MOMENT] * 3))


# ---------------------------------------------------------------- failures stay finite

@pytest.mark.parametrize("kind, radius, draft, depth, pretension_t, angle, words", [
    ("slack", 10.0, 29.0, 200.0, 10.0, 45.0, "hanging weight"),
    ("tlp", 10.0, 29.0, 200.0, 10.0, 90.0, "slack tendon"),
    ("taut", 10.0, 70.0, 60.0, 500.0, 45.0, "exceeds water depth"),
    ("tlp", 10.0, 29.0, 200.0, 488.0, 45.0, "must be 90"),
    ("slack", 10.0, 29.0, 200.0, -5.0, 45.0, "must be positive"),
    ("taut", np.nan, 29.0, 200.0, 500.0, 45.0, "non-finite"),
])
@pytest.mark.parametrize("solver", SOLVERS)
def test_impossible_designs_are_flagged_with_finite_numbers(kind, radius, draft, depth,
                                                            pretension_t, angle, words, solver):
    z = mooring.zero_offset(kind, radius=radius, draft=draft, depth=depth,
                            pretension=pretension_t * TONNE * G, angle_deg=angle,
                            line_solver=solver)
    assert not z["ok"][0] and words in z["reason"][0]
    for key in ("line_length", "anchor_radius", "f3"):
        assert np.isfinite(z[key]).all()
    a = mooring.at_offset(kind, radius=radius, draft=draft, depth=depth, angle_deg=angle,
                          line_length=z["line_length"], offset=np.zeros(6), line_solver=solver)
    for key in ("force", "stiffness", "tension", "tension_sensitivity"):
        assert np.isfinite(a[key]).all()


def test_batch_mixes_good_and_bad_designs():
    r = np.array([10.0, 10.0, 12.0])
    d = np.array([29.125, 250.0, 20.0])
    z = mooring.zero_offset("tlp", radius=r, draft=d, depth=200.0,
                            pretension=488.0 * TONNE * G, angle_deg=90.0)
    np.testing.assert_array_equal(z["ok"], [True, False, True])
    assert z["reason"][0] == "" and "exceeds water depth" in z["reason"][1]
    offsets = np.array([[3.0, 0, 0, 0, 0.005, 0], [0.0] * 6, [-170.0, 0, 0, 0, 0, 0]])
    a = mooring.at_offset("tlp", radius=r, draft=d, depth=200.0, angle_deg=90.0,
                          line_length=z["line_length"], offset=offsets)
    assert a["ok"][0] and not a["ok"][1]
    assert a["stiffness"].shape == (3, 6, 6) and np.isfinite(a["stiffness"]).all()


@pytest.mark.parametrize("solver", SOLVERS)
def test_leeward_tendon_going_slack_is_reported(solver):
    geo, _ = _design("tlp", solver)
    a = mooring.at_offset("tlp", offset=[0, 0, 0, 0, np.radians(3.0), 0], line_solver=solver,
                          **geo)
    assert not a["ok"][0] and "slack" in a["reason"][0]
    assert np.isfinite(a["stiffness"]).all()


# ---------------------------------------------------------------- the two line solvers

#: agreement of the numpy and moorpy line solvers (module docstring)
SOLVER_RTOL = 1e-6
#: half-ranges of the random offsets (surge, sway, heave [m], roll, pitch, yaw [rad]);
#: TLPs take 0.3 of them (their tendons go slack beyond about 1 deg of pitch)
OFFSET_RANGE = np.array([10.0, 3.0, 0.5, 0.01, 0.02, 0.02])
#: the numeric outputs of at_offset
AT_OFFSET_ARRAYS = ("force", "stiffness", "tension", "tension_sensitivity", "group_tension")


def _random_designs(kind, n, seed):
    """``n`` random designs of one kind (zero_offset arguments) and random offsets (n, 6).

    Radius 4-22 m, depth 60-300 m, draft 2-50 m (at least 20 m above the seabed); TLP
    pretension 100-1000 t; slack 1.3-3 times the hanging weight, taut 300-1400 t, both
    with chord angles of 30-60 deg.
    """
    rng = np.random.default_rng(seed)
    depth = rng.uniform(60.0, 300.0, n)
    draft = np.minimum(rng.uniform(2.0, 50.0, n), depth - 20.0)
    des = {"radius": rng.uniform(4.0, 22.0, n), "draft": draft, "depth": depth,
           "angle_deg": np.full(n, 90.0) if kind == "tlp" else rng.uniform(30.0, 60.0, n)}
    if kind == "slack":
        lt = mooring.line_type(kind)
        des["pretension"] = lt["w"] * hanging_length(depth - draft, lt) * rng.uniform(1.3, 3.0, n)
    else:
        lo, hi = (100.0, 1000.0) if kind == "tlp" else (300.0, 1400.0)
        des["pretension"] = rng.uniform(lo, hi, n) * TONNE * G
    scale = 0.3 if kind == "tlp" else 1.0
    return des, rng.uniform(-1.0, 1.0, (n, 6)) * OFFSET_RANGE * scale


def _geometry(des):
    return {key: des[key] for key in ("radius", "draft", "depth", "angle_deg")}


def _in_force_units(key, arr, radius):
    """Rotational dofs divided by the hull radius (moments as forces at the fairleads)."""
    if key in ("tension", "group_tension"):
        return arr
    unit = np.ones(arr.shape[:1] + (6,))
    unit[:, 3:] = 1.0 / np.asarray(radius, float)[:, None]
    out = arr * unit.reshape(unit.shape[:1] + (1,) * (arr.ndim - 2) + (6,))
    return out * unit[:, :, None] if key == "stiffness" else out


def _assert_close_to_largest(key, a, b, radius, rtol):
    """Per design: ``|a - b| <= rtol`` x the largest entry of ``b`` (in force units)."""
    a, b = _in_force_units(key, a, radius), _in_force_units(key, b, radius)
    axes = tuple(range(1, b.ndim))
    scale = np.broadcast_to(np.max(np.abs(b), axis=axes, keepdims=True), b.shape)
    np.testing.assert_array_less(np.abs(a - b), rtol * scale, err_msg=key)


def test_unknown_line_solver_is_rejected():
    with pytest.raises(ValueError, match="line_solver"):
        mooring.at_offset("tlp", offset=np.zeros(6), line_solver="fortran",
                          **_design("tlp")[0])


@pytest.mark.parametrize("where", ["zero", "offset"])
@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_numpy_and_moorpy_line_solvers_agree(kind, where):
    """Random batch: same lengths, f3, reasons; force, K, T, dT/dxi within SOLVER_RTOL."""
    des, xi = _random_designs(kind, 12, seed=MOORING_TYPES.index(kind))
    z = {s: mooring.zero_offset(kind, **des, line_solver=s) for s in SOLVERS}
    assert z["numpy"]["reason"] == z["moorpy"]["reason"] and z["moorpy"]["ok"].all()
    np.testing.assert_allclose(z["numpy"]["line_length"], z["moorpy"]["line_length"], rtol=1e-10)
    np.testing.assert_allclose(z["numpy"]["f3"], z["moorpy"]["f3"], rtol=1e-10)
    xi = xi if where == "offset" else np.zeros_like(xi)
    a = {s: mooring.at_offset(kind, **_geometry(des), line_length=z["moorpy"]["line_length"],
                              offset=xi, line_solver=s) for s in SOLVERS}
    assert a["numpy"]["reason"] == a["moorpy"]["reason"]
    ok = a["moorpy"]["ok"]
    assert ok.sum() >= 10
    for key in AT_OFFSET_ARRAYS:
        _assert_close_to_largest(key, a["numpy"][key][ok], a["moorpy"][key][ok],
                                 des["radius"][ok], SOLVER_RTOL)


@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_batched_equals_one_by_one(kind):
    des, xi = _random_designs(kind, 6, seed=10 + MOORING_TYPES.index(kind))
    z = mooring.zero_offset(kind, **des)
    a = mooring.at_offset(kind, **_geometry(des), line_length=z["line_length"], offset=xi)
    for i in range(6):
        zi = mooring.zero_offset(kind, **{key: val[i] for key, val in des.items()})
        for key in ("line_length", "anchor_radius", "f3"):
            np.testing.assert_allclose(zi[key], z[key][i:i + 1], rtol=1e-12, err_msg=key)
        ai = mooring.at_offset(kind, **{key: val[i] for key, val in _geometry(des).items()},
                               line_length=z["line_length"][i], offset=xi[i])
        assert ai["reason"] == a["reason"][i:i + 1]
        for key in AT_OFFSET_ARRAYS:
            _assert_close_to_largest(key, ai[key], a[key][i:i + 1], des["radius"][i:i + 1],
                                     1e-12)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_invalid_rows_do_not_disturb_the_others(kind, solver):
    """Rows 1-3 broken three ways: flagged with finite fallbacks; rows 0, 4, 5 as alone."""
    des, xi = _random_designs(kind, 6, seed=20 + MOORING_TYPES.index(kind))
    des["draft"][1] = des["depth"][1] + 5.0
    des["radius"][2] = np.nan
    des["pretension"][3] = -1.0e5
    z = mooring.zero_offset(kind, **des, line_solver=solver)
    np.testing.assert_array_equal(z["ok"], [True, False, False, False, True, True])
    words = {1: "exceeds water depth", 2: "non-finite", 3: "must be positive"}
    for i, w in words.items():
        assert w in z["reason"][i]
    for key in ("line_length", "anchor_radius", "f3"):
        assert np.isfinite(z[key]).all()
    length = z["line_length"].copy()
    length[3] = -1.0                   # row 3 at_offset: a non-positive length
    xi[5] = np.nan                     # row 5 at_offset: a non-finite offset
    a = mooring.at_offset(kind, **_geometry(des), line_length=length, offset=xi,
                          line_solver=solver)
    np.testing.assert_array_equal(a["ok"], [True, False, False, False, True, False])
    words.update({3: "line length -1 m must be positive", 5: "non-finite offset"})
    for i, w in words.items():
        assert w in a["reason"][i]
        np.testing.assert_array_equal(a["force"][i], 0.0)
        np.testing.assert_array_equal(a["stiffness"][i], np.diag(mooring.FALLBACK_STIFFNESS))
    for key in AT_OFFSET_ARRAYS:
        assert np.isfinite(a[key]).all()
    good = [0, 4]
    alone = mooring.at_offset(kind, **{key: val[good] for key, val in _geometry(des).items()},
                              line_length=length[good], offset=xi[good], line_solver=solver)
    for key in AT_OFFSET_ARRAYS:
        _assert_close_to_largest(key, a[key][good], alone[key], des["radius"][good], 1e-12)


@pytest.mark.parametrize("kind", MOORING_TYPES)
def test_fairleads_below_the_seabed_give_the_same_fallback_on_both_solvers(kind):
    geo, _ = _design(kind)
    sink = -(DESIGNS[kind][2] - DESIGNS[kind][1]) - 5.0   # every fairlead 5 m below the seabed
    a = {s: mooring.at_offset(kind, offset=[0, 0, sink, 0, 0, 0], line_solver=s, **geo)
         for s in SOLVERS}
    assert a["numpy"]["reason"] == a["moorpy"]["reason"]
    assert not a["numpy"]["ok"][0]
    assert "at or below the seabed" in a["numpy"]["reason"][0]
    assert "fairlead not above the anchor" in a["numpy"]["reason"][0]
    for key in AT_OFFSET_ARRAYS:
        assert np.isfinite(a["numpy"][key]).all()
        np.testing.assert_allclose(a["numpy"][key], a["moorpy"][key], rtol=1e-12, err_msg=key)


def test_batch_line_solves_of_both_engines_report_the_same_errors():
    """solve_lines: a line with its fairlead below the anchor, the other converged."""
    lt = mooring.line_type("taut")
    anchor = np.array([[200.0, 0.0, -200.0], [200.0, 0.0, -200.0]])
    fairlead = np.array([[20.0, 0.0, -10.0], [20.0, 0.0, -205.0]])
    out = {s: mooring_batch.solve_lines(fairlead, anchor, [250.0, 250.0], lt, s)
           for s in SOLVERS}
    assert list(out["numpy"].error) == list(out["moorpy"].error) == [
        "", "fairlead not above the anchor"]
    for field in ("force", "stiffness", "tension", "taut_excess"):
        np.testing.assert_allclose(getattr(out["numpy"], field), getattr(out["moorpy"], field),
                                   rtol=1e-7, err_msg=field)
