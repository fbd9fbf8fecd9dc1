"""Tests of the vectorised elastic catenary ``fowt_mdo.physics.mooring.catenary``.

Order: analytic limits, a round trip through the textbook equations, invariances and
smoothness, then MoorPy 1.3 (``moorpy.Catenary.catenary`` with ``CB = 0``) on a few
hundred lines of the project's three mooring kinds, then central finite differences of
the stiffness.

Tolerances
----------
* Against MoorPy at its default tolerance (``Tol = 1e-6`` m on the closure of X and Z):
  ``|dH|, |dV| <= 1e-6 T + (|k_1| + |k_2|) 1e-6 m`` per row of the stiffness ``k``, the
  tension change MoorPy's own tolerance allows (up to ~7e-6 T on stiff slack wire).
* Against MoorPy at ``Tol = 1e-10`` m: ``rtol = 1e-8`` of the tension.
* MoorPy's analytic stiffness (inverse of its Jacobian at its last iterate):
  ``1e-4`` of the largest entry.
* Own central differences: ``1e-6`` of the largest entry.
* Compiled kernel against the numpy reference (``tests/oracles/catenary_numpy.py``): a few
  to a few million machine epsilons of each output's natural scale (forces of ``T + EA``),
  chosen to cover a libm one ulp off (``tests/ulp_twin.py``; see ``KERNEL_BOUND``); NaN
  patterns and integer/boolean/string outputs equal.
"""

from __future__ import annotations

import contextlib
import io
import sys

import numpy as np
import pytest
from moorpy.Catenary import catenary as moorpy_catenary
from oracles import catenary_numpy as numpy_ref
from ulp_twin import ulp_twin

from fowt_mdo.physics.mooring import catenary as cat

# line properties of fowt_mdo.physics.mooring.lines (MoorPy wire / polyester at MBL 3050 t)
WIRE = {"ea": 2.84e9, "w": 1197.0}
POLYESTER = {"ea": 4.19e8, "w": 166.0}
TONNE_FORCE = 9806.65  # N
MOORPY_TOL = 1.0e-6  # m, moorpy.Catenary.catenary default
MOORPY_VERTICAL = 1.0e-4  # X/Z below which MoorPy returns H = 0 (its vertical branch)


def _moorpy(x, z, length, ea, w, tol=MOORPY_TOL):
    """(H, V, 2x2 stiffness, profile type) of MoorPy's catenary, its output silenced."""
    hook = sys.breakpointhook
    sys.breakpointhook = lambda *a, **k: None
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            _, _, fh, fv, info = moorpy_catenary(x, z, length, ea, w, CB=0, Tol=tol,
                                                 MaxIter=100)
    finally:
        sys.breakpointhook = hook
    return -fh, -fv, np.asarray(info["stiffnessB"], float), info["ProfileType"]


def _length_for_tension(x, z, tension, ea, w):
    """Unstretched length giving fairlead tension ``tension`` (bisection on solve)."""
    lo = np.hypot(x, z) / (1.0 + tension / ea) * 0.5
    hi = x + numpy_ref.hanging_length(z, ea, w)
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        tight = cat.solve(span=x, height=z, length=mid, ea=ea, w=w)["tension"] > tension
        lo, hi = np.where(tight, mid, lo), np.where(tight, hi, mid)
    return 0.5 * (lo + hi)


def _tlp_lines(rng, n=100):
    """Steel wire tendons, L 150-200 m, 100-1000 t, spans 0 to 5 % of the height."""
    length = rng.uniform(150.0, 200.0, n)
    v = rng.uniform(100.0, 1000.0, n) * TONNE_FORCE
    ea, w = WIRE["ea"], WIRE["w"]
    z = length + w * length**2 / (2.0 * ea) + (v - w * length) * length / ea
    ratio = rng.uniform(0.0, 0.05, n)
    ratio[:10] = 0.0
    ratio[10:20] = 10.0 ** rng.uniform(-8, -4, 10)
    ratio[20:30] = 10.0 ** rng.uniform(-4, -2, 10)
    return ratio * z, z, length, ea, w


def _slack_lines(rng, depth, n=100):
    """Wire at 45 deg chords, fairlead 0-30 m deep, pretension 20-150 t (above w L_h)."""
    ea, w = WIRE["ea"], WIRE["w"]
    z = depth - rng.uniform(0.0, 30.0, n)
    t_min = 1.05 * w * numpy_ref.hanging_length(z, ea, w)
    tension = np.maximum(rng.uniform(20.0, 150.0, n) * TONNE_FORCE, t_min)
    return z, z, _length_for_tension(z, z, tension, ea, w), ea, w


def _taut_lines(rng, n=100):
    """Polyester at 45 deg chords, 60-200 m high, pretension 300-1400 t."""
    ea, w = POLYESTER["ea"], POLYESTER["w"]
    z = rng.uniform(60.0, 200.0, n)
    tension = rng.uniform(300.0, 1400.0, n) * TONNE_FORCE
    return z, z, _length_for_tension(z, z, tension, ea, w), ea, w


def _touchdown_lines(rng, n=100):
    """Slack wire with much length on the seabed: X/Z 1-8, L from chord to X + L_h."""
    ea, w = WIRE["ea"], WIRE["w"]
    z = rng.uniform(40.0, 200.0, n)
    x = z * rng.uniform(1.0, 8.0, n)
    chord = np.hypot(x, z)
    length = chord + rng.uniform(0.05, 0.98, n) * (x + numpy_ref.hanging_length(z, ea, w) - chord)
    return x, z, length, ea, w


LINE_SETS = {
    "tlp": lambda rng: _tlp_lines(rng),
    "slack_60m": lambda rng: _slack_lines(rng, 60.0),
    "slack_200m": lambda rng: _slack_lines(rng, 200.0),
    "taut": lambda rng: _taut_lines(rng),
    "touchdown": lambda rng: _touchdown_lines(rng),
}


@pytest.fixture(scope="module", params=sorted(LINE_SETS))
def lines(request):
    """One class of lines, its solution and MoorPy's (default and tight tolerance)."""
    x, z, length, ea, w = LINE_SETS[request.param](np.random.default_rng(7))
    sol = cat.solve(span=x, height=z, length=length, ea=ea, w=w)
    ref = [_moorpy(*args, ea, w) for args in zip(x, z, length)]
    tight = [_moorpy(*args, ea, w, tol=1e-10) for args in zip(x, z, length)]
    return request.param, (x, z, length, ea, w), sol, ref, tight


# ---------------------------------------------------------------- analytic limits


def test_weightless_line_is_a_straight_elastic_bar():
    x, z = np.array([30.0, 100.0, 0.0]), np.array([40.0, 50.0, 80.0])
    chord, length, ea = np.hypot(x, z), np.array([45.0, 100.0, 70.0]), 1.0e9
    sol = cat.solve(span=x, height=z, length=length, ea=ea, w=0.0)
    tension = ea * (chord / length - 1.0)
    np.testing.assert_allclose(sol["tension"], tension, rtol=1e-12)
    np.testing.assert_allclose(sol["h"], tension * x / chord, rtol=1e-12, atol=1e-9)
    n = np.stack([x, z], axis=-1) / chord[:, None]
    nn = n[:, :, None] * n[:, None, :]
    k_bar = ea / length[:, None, None] * nn + (tension / chord)[:, None, None] * (np.eye(2) - nn)
    np.testing.assert_allclose(sol["k"], k_bar, rtol=1e-10, atol=1e-6 * ea / length.min())
    assert sol["ok"].all() and not sol["touchdown"].any()


def test_nearly_neutral_line_tends_to_the_bar():
    """w -> 0: a taut line becomes the bar, a slack one an inelastic catenary with T ~ w."""
    args = dict(span=np.array([30.0, 60.0]), height=40.0, length=np.array([49.9, 75.0]),
                ea=1.0e9)
    exact = cat.solve(**args, w=0.0)
    light = cat.solve(**args, w=1.0e-6)
    lighter = cat.solve(**args, w=1.0e-9)
    assert light["ok"].all() and lighter["ok"].all()
    assert light["tension"][0] == pytest.approx(exact["tension"][0], rel=1e-9)
    assert exact["regime"][1] == "slack" and exact["tension"][1] == 0.0
    # the shape of a line with T << EA does not depend on w: (H, V)/w is a fixed catenary
    np.testing.assert_allclose(light["h"][1] / 1e-6, lighter["h"][1] / 1e-9, rtol=1e-8)
    np.testing.assert_allclose(light["v"][1] / 1e-6, lighter["v"][1] / 1e-9, rtol=1e-8)


def test_vertical_taut_line():
    """X = 0: V = EA (Z/L - 1) + w L/2, dV/dZ = EA/L, dH/dX = 1/(ln(V/V_A)/w + L/EA)."""
    length, ea, w = np.array([150.0, 175.0, 200.0]), WIRE["ea"], WIRE["w"]
    z = length * (1.0 + np.array([1e-4, 1e-3, 5e-3]))
    sol = cat.solve(span=0.0, height=z, length=length, ea=ea, w=w)
    v = ea * (z / length - 1.0) + 0.5 * w * length
    np.testing.assert_allclose(sol["v"], v, rtol=1e-10)
    assert np.all(sol["h"] == 0.0)
    k_lat = 1.0 / (np.log(v / (v - w * length)) / w + length / ea)
    np.testing.assert_allclose(sol["k"][:, 0, 0], k_lat, rtol=1e-10)
    np.testing.assert_allclose(sol["k"][:, 1, 1], ea / length, rtol=1e-10)
    assert np.all(sol["k"][:, 0, 1] == 0.0) and np.all(sol["k"][:, 1, 0] == 0.0)
    np.testing.assert_allclose(sol["anchor_v"], v - w * length, rtol=1e-10)


def test_fully_slack_line_hangs_vertically():
    """X <= L - L_h: H = 0, V = w L_h, Z = L_h + w L_h^2/(2 EA); MoorPy profile 4."""
    ea, w, z = WIRE["ea"], WIRE["w"], 180.0
    l_h = numpy_ref.hanging_length(z, ea, w)
    assert l_h + w * l_h**2 / (2.0 * ea) == pytest.approx(z, rel=1e-14)
    x, length = np.array([0.0, 100.0, 300.0]), 600.0
    sol = cat.solve(span=x, height=z, length=length, ea=ea, w=w)
    assert list(sol["regime"]) == ["slack"] * 3 and sol["ok"].all()
    np.testing.assert_allclose(sol["v"], w * l_h, rtol=1e-14)
    np.testing.assert_allclose(sol["laid_length"], length - l_h, rtol=1e-14)
    h_ref, v_ref, k_ref, kind = _moorpy(300.0, z, length, ea, w)
    assert kind == 4 and h_ref == 0.0
    assert sol["v"][2] == pytest.approx(v_ref, rel=1e-12)
    assert sol["k"][2, 1, 1] == pytest.approx(k_ref[1, 1], rel=1e-12)
    assert sol["k"][2, 0, 0] == 0.0  # the limit; MoorPy uses 0.01 w


def test_slack_limit_is_continuous():
    """Just past the fully slack span the touchdown solution tends to H = 0, V = w L_h."""
    ea, w, z, length = WIRE["ea"], WIRE["w"], 180.0, 600.0
    x0 = length - numpy_ref.hanging_length(z, ea, w)
    x = x0 + np.array([1e-4, 1e-3, 1e-2, 1e-1, 1.0])
    sol = cat.solve(span=x, height=z, length=length, ea=ea, w=w)
    assert sol["ok"].all() and list(sol["regime"]) == ["touchdown"] * 5
    assert np.all(np.diff(sol["h"]) > 0.0) and sol["h"][0] < 1e-3 * w * z
    np.testing.assert_allclose(sol["v"][:2], w * numpy_ref.hanging_length(z, ea, w), rtol=1e-6)


def test_line_too_short_is_taut_and_elastic():
    """Half the chord: strain ~100 %, still the elastic catenary (closure and bar limit)."""
    x, z, length, ea, w = 300.0, 400.0, 250.0, WIRE["ea"], WIRE["w"]
    sol = cat.solve(span=x, height=z, length=length, ea=ea, w=w)
    assert sol["ok"] and sol["regime"] == "suspended"
    xs, zs, *_ = numpy_ref.profile(sol["h"], sol["v"], length, ea, w)
    assert abs(xs - x) < 1e-9 and abs(zs - z) < 1e-9
    assert sol["tension"] == pytest.approx(ea * (500.0 / length - 1.0), rel=1e-4)
    h_ref, v_ref, _, _ = _moorpy(x, z, length, ea, w, tol=1e-10)
    assert sol["h"] == pytest.approx(h_ref, rel=1e-10)
    assert sol["v"] == pytest.approx(v_ref, rel=1e-10)


# ----------------------------------------------- round trip through the textbook equations


def _textbook(h, v, length, ea, w):
    """[J]'s equations in their original asinh/sqrt form: (X, Z) from (H, V)."""
    va = v - w * length
    hw = h / w
    sus = va >= 0.0
    x_s = hw * (np.arcsinh(v / h) - np.arcsinh(va / h)) + h * length / ea
    z_s = hw * (np.sqrt(1 + (v / h) ** 2) - np.sqrt(1 + (va / h) ** 2)) + (
        v * length - 0.5 * w * length**2) / ea
    x_t = length - v / w + hw * np.arcsinh(v / h) + h * length / ea
    z_t = hw * (np.sqrt(1 + (v / h) ** 2) - 1.0) + v**2 / (2.0 * ea * w)
    return np.where(sus, x_s, x_t), np.where(sus, z_s, z_t)


def test_round_trip_through_the_textbook_equations():
    rng = np.random.default_rng(3)
    n = 4000
    length = rng.uniform(50.0, 2000.0, n)
    ea = 10.0 ** rng.uniform(8.0, 10.0, n)
    w = 10.0 ** rng.uniform(1.0, 4.0, n)
    h = np.minimum(w * length * 10.0 ** rng.uniform(-2.0, 2.0, n), 0.05 * ea)
    v = np.minimum(w * length * rng.uniform(0.05, 3.0, n), 0.05 * ea)
    x, z = _textbook(h, v, length, ea, w)
    sol = cat.solve(span=x, height=z, length=length, ea=ea, w=w, tol=1e-13)
    assert sol["ok"].all()
    assert np.array_equal(sol["touchdown"], v < w * length)
    np.testing.assert_allclose(sol["h"], h, rtol=1e-8)
    np.testing.assert_allclose(sol["v"], v, rtol=1e-8)
    assert sol["iterations"].max() <= 20


# ------------------------------------------------------------ invariances, smoothness


def test_smooth_through_zero_span():
    """TLP: H/X -> k_lat and V, k continuous as X -> 0 (no switch at MoorPy's 1e-4)."""
    length, ea, w = 175.0, WIRE["ea"], WIRE["w"]
    z = 175.5
    ratio = np.array([0.0, 1e-9, 1e-7, 1e-5, 9.9e-5, 1.01e-4, 1e-3, 1e-2])
    sol = cat.solve(span=ratio * z, height=z, length=length, ea=ea, w=w)
    k0 = sol["k"][0]
    bound = 1e3 * ratio**2 + 1e-12  # the O((X/Z)^2) terms, ~300 (X/Z)^2 for this tendon
    assert np.all(np.abs(sol["h"][1:] / (ratio[1:] * z) / k0[0, 0] - 1.0) <= bound[1:])
    assert np.all(np.abs(sol["v"] / sol["v"][0] - 1.0) <= bound)
    diag = sol["k"][:, [0, 1], [0, 1]]
    assert np.all(np.abs(diag / diag[0] - 1.0) <= bound[:, None])
    # the cross terms dH/dZ = dV/dX are odd in X: proportional to X near zero
    cross = sol["k"][1:, 0, 1] / ratio[1:]
    assert np.all(np.abs(cross / cross[0] - 1.0) <= bound[1:])
    np.testing.assert_array_equal(sol["k"][1:, 0, 1], sol["k"][1:, 1, 0])
    # H is an odd, smooth function of X: second differences on a fine grid are tiny
    x = np.linspace(-1.0, 1.0, 201) * 1e-3 * z
    hx = np.sign(x) * cat.solve(span=np.abs(x), height=z, length=length, ea=ea, w=w)["h"]
    assert np.abs(np.diff(hx, 2)).max() < 1e-6 * np.abs(hx).max()


def test_vertical_line_in_3d_is_isotropic():
    out = cat.fairlead_force_and_stiffness(anchor=[5.0, -3.0, -200.0],
                                           fairlead=[5.0, -3.0, -24.5], length=175.0, **WIRE)
    kk = out["stiffness"]
    assert kk[0, 0] == kk[1, 1] == out["k"][0, 0] > 0.0
    assert np.count_nonzero(kk - np.diag(np.diag(kk))) == 0
    np.testing.assert_array_equal(out["force"][:2], 0.0)


def test_rotation_about_the_vertical():
    rng = np.random.default_rng(5)
    anchor = np.array([-400.0, 0.0, -200.0])
    fairlead = np.array([-20.0, 3.0, -30.0])
    psi = rng.uniform(0.0, 2.0 * np.pi, 6)
    c, s = np.cos(psi), np.sin(psi)
    rot = np.zeros((6, 3, 3))
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = c, -s, s, c, 1.0
    base = cat.fairlead_force_and_stiffness(anchor=anchor, fairlead=fairlead, length=420.0,
                                            **WIRE)
    turned = cat.fairlead_force_and_stiffness(anchor=rot @ anchor, fairlead=rot @ fairlead,
                                              length=420.0, **WIRE)
    np.testing.assert_allclose(turned["force"], rot @ base["force"], rtol=1e-10, atol=1e-4)
    k_rot = rot @ base["stiffness"] @ np.swapaxes(rot, 1, 2)
    np.testing.assert_allclose(turned["stiffness"], k_rot, rtol=1e-9, atol=1e-6)


def test_broadcasting_and_warm_start():
    x = np.linspace(300.0, 700.0, 12).reshape(3, 4)
    lengths = np.array([[640.0], [700.0], [760.0]])
    sol = cat.solve(span=x, height=171.0, length=lengths, **WIRE)
    assert sol["h"].shape == (3, 4) and sol["k"].shape == (3, 4, 2, 2)
    flat = cat.solve(span=x.ravel(), height=171.0, length=np.repeat(lengths.ravel(), 4),
                     **WIRE)
    np.testing.assert_array_equal(sol["v"].ravel(), flat["v"])
    warm = cat.solve(span=x * (1 + 1e-4), height=171.0, length=lengths, h0=sol["h"],
                     v0=sol["v"], **WIRE)
    cold = cat.solve(span=x * (1 + 1e-4), height=171.0, length=lengths, **WIRE)
    np.testing.assert_allclose(warm["h"], cold["h"], rtol=1e-9, atol=1e-6)
    iterated = ~cold["slack"]
    assert warm["iterations"][iterated].max() < cold["iterations"][iterated].max()


def test_infeasible_inputs_are_flagged_and_finite():
    bad = dict(span=[np.nan, np.inf, 10.0, 10.0, 10.0, 10.0, -1.0, 10.0],
               height=[50.0, 50.0, 0.0, -5.0, 50.0, 50.0, 50.0, 50.0],
               length=[60.0, 60.0, 60.0, 60.0, 0.0, 60.0, 60.0, 60.0],
               ea=[1e9, 1e9, 1e9, 1e9, 1e9, -1.0, 1e9, 1e9],
               w=[100.0, 100.0, 100.0, 100.0, 100.0, 100.0, 100.0, -1.0])
    sol = cat.solve(**bad)
    assert not sol["ok"].any() and set(sol["regime"]) == {"infeasible"}
    for key in ("h", "v", "tension", "anchor_h", "anchor_v", "laid_length", "k"):
        assert np.all(sol[key] == 0.0), key
    out = cat.fairlead_force_and_stiffness(anchor=[0.0, 0.0, 0.0], fairlead=[10.0, 0.0, -1.0],
                                           length=20.0, **WIRE)
    assert not out["ok"] and np.all(out["force"] == 0.0) and np.all(out["stiffness"] == 0.0)


# ------------------------------------------------------------------------ against MoorPy


def test_matches_moorpy_at_its_default_tolerance(lines):
    name, (x, z, length, ea, w), sol, ref, _ = lines
    assert sol["ok"].all(), name
    h_ref, v_ref = np.array([r[0] for r in ref]), np.array([r[1] for r in ref])
    k = np.abs(sol["k"])
    allowed = 1e-6 * sol["tension"][:, None] + 1.5 * MOORPY_TOL * k.sum(axis=2)
    vertical = x < MOORPY_VERTICAL * z
    # MoorPy's vertical branch drops the span: chord - Z = X^2/(2 Z) of stretch
    allowed[:, 1] += np.where(vertical, ea / length * x**2 / z, 0.0)
    assert np.all(np.abs(sol["v"] - v_ref) <= allowed[:, 1]), name
    assert np.all(np.abs(sol["h"] - h_ref)[~vertical] <= allowed[~vertical, 0]), name
    # ... where it returns H = 0; the exact small-span limit is H = k_lat X
    v = sol["v"][vertical]
    k_lat = 1.0 / (np.log(v / (v - w * length[vertical])) / w + length[vertical] / ea)
    np.testing.assert_allclose(sol["h"][vertical], k_lat * x[vertical], rtol=1e-6, atol=1e-9)


def test_matches_moorpy_at_tight_tolerance(lines):
    name, (x, z, length, ea, w), sol, _, tight = lines
    solved = x >= MOORPY_VERTICAL * z
    h_ref, v_ref = np.array([r[0] for r in tight]), np.array([r[1] for r in tight])
    scale = 1e-8 * sol["tension"]
    assert np.all(np.abs(sol["h"] - h_ref)[solved] <= scale[solved]), name
    assert np.all(np.abs(sol["v"] - v_ref)[solved] <= scale[solved]), name


def test_stiffness_matches_moorpy(lines):
    name, (x, z, length, ea, w), sol, ref, _ = lines
    for i, (_, _, k_ref, kind) in enumerate(ref):
        if kind in (1, 2, 3):  # MoorPy's analytic Jacobian of a catenary solve
            err = np.abs(sol["k"][i] - k_ref).max() / np.abs(k_ref).max()
            assert err < 1e-4, (name, i, err)


# --------------------------------------------------------------- finite differences


def test_stiffness_matches_central_differences(lines):
    name, (x, z, length, ea, w), sol, _, _ = lines
    step = 1e-4 * np.hypot(x, z) / 200.0
    fd = np.zeros(sol["k"].shape)
    for j, (dx, dz) in enumerate([(step, 0.0), (0.0, step)]):
        plus = cat.solve(span=x + dx, height=z + dz, length=length, ea=ea, w=w, tol=1e-14)
        minus = cat.solve(span=np.abs(x - dx), height=z - dz, length=length, ea=ea, w=w,
                          tol=1e-14)
        sign = np.where(x - dx < 0.0, -1.0, 1.0) if j == 0 else 1.0
        fd[:, 0, j] = (plus["h"] - sign * minus["h"]) / (2.0 * step)
        fd[:, 1, j] = (plus["v"] - minus["v"]) / (2.0 * step)
    err = np.abs(fd - sol["k"]).max(axis=(1, 2)) / np.abs(sol["k"]).max(axis=(1, 2))
    assert err.max() < 1e-6, (name, err.max())


def test_3d_stiffness_matches_central_differences():
    rng = np.random.default_rng(11)
    n = 40
    anchor = np.stack([rng.uniform(-800, 800, n), rng.uniform(-800, 800, n),
                       np.full(n, -200.0)], axis=-1)
    fairlead = np.stack([rng.uniform(-30, 30, n), rng.uniform(-30, 30, n),
                         rng.uniform(-40, -10, n)], axis=-1)
    span = np.hypot(*(fairlead - anchor)[:, :2].T)
    length = rng.uniform(0.95, 1.05, n) * np.hypot(span, fairlead[:, 2] + 200.0) + 40.0
    out = cat.fairlead_force_and_stiffness(anchor=anchor, fairlead=fairlead, length=length,
                                           **WIRE)
    fd = np.zeros((n, 3, 3))
    for j in range(3):
        d = np.zeros(3)
        d[j] = 1e-3
        fp = cat.fairlead_force_and_stiffness(anchor=anchor, fairlead=fairlead + d,
                                              length=length, tol=1e-14, **WIRE)["force"]
        fm = cat.fairlead_force_and_stiffness(anchor=anchor, fairlead=fairlead - d,
                                              length=length, tol=1e-14, **WIRE)["force"]
        fd[:, :, j] = -(fp - fm) / 2e-3
    err = np.abs(fd - out["stiffness"]).max(axis=(1, 2)) / np.abs(fd).max(axis=(1, 2))
    assert out["ok"].all() and err.max() < 1e-6
    np.testing.assert_allclose(np.linalg.norm(out["force"], axis=-1), out["tension"])


# -------------------------------------------------- compiled kernel against numpy


def _mixed_lines(rng, n=4000):
    """Random lines of every regime: taut, suspended, touchdown, fully slack, vertical
    (``X = 0``), neutral (``w = 0``), infeasible, and lines that reach ``maxiter``."""
    z = rng.uniform(5.0, 300.0, n)
    x = z * np.where(rng.random(n) < 0.1, 0.0, 10.0 ** rng.uniform(-8.0, 1.0, n))
    ea = 10.0 ** rng.uniform(6.0, 10.0, n)
    w = np.where(rng.random(n) < 0.05, 0.0, 10.0 ** rng.uniform(0.0, 3.5, n))
    chord = np.hypot(x, z)
    # L from strained (0.9 chord) through taut and touchdown to fully slack (X + 1.5 L_h)
    length = chord + rng.uniform(-0.1, 1.5, n) * (x + numpy_ref.hanging_length(z, ea, w) - chord)
    length[w == 0.0] = chord[w == 0.0] * rng.uniform(0.9, 1.1, int((w == 0.0).sum()))
    bad = rng.random(n) < 0.03
    for arr, val in zip((x, z, length, ea, w), (-1.0, 0.0, np.nan, -1.0, np.inf)):
        arr[bad & (rng.random(n) < 0.3)] = val
    return x, z, length, ea, w


# Kernel against its numpy formulation: the same formulas in the same order, but numpy may
# run its own SIMD exp/log/log1p/pow (AVX-512 CPUs) where the kernel calls the C library,
# so the two agree to a tolerance, not bit for bit. The bounds are in units of the machine
# epsilon ``EPS`` of each output's natural scale: a line's forces to that of ``T + EA``
# (a last-bit change of the geometry moves the force by ~EA times it), the laid length to
# that of ``L``, the 2x2 stiffness to that of ``max|k| + EA/L``. Measured against
# numpy formulations whose transcendentals are one ulp off (``tests/ulp_twin.py``, six
# seeds, 4000 lines each): forces <= 2, laid length <= 77, stiffness <= 2.0e5 EPS (the
# stiffness is the inverse Jacobian at the last iterate, ~1e8-conditioned near touchdown).
# The bounds leave a factor of ~8-20 over that; outputs that classify a line (regime,
# convergence, touchdown, iterations) must be equal.
EPS = np.finfo(float).eps
KERNEL_BOUND = {"force": 16.0, "length": 1024.0, "stiffness": 4.0e6}  # in EPS of the scale
FORCES = ("h", "v", "tension", "anchor_h", "anchor_v", "force")


def _kernel_bound(key, ref, ea, length):
    """Allowed difference of output ``key`` (broadcast to its shape)."""
    ea = np.where(np.isfinite(ea), np.abs(ea), 0.0)
    length = np.where(np.isfinite(length), np.abs(length), 0.0)
    val = ref[key]
    if key in FORCES:
        scale = np.abs(ref["tension"]) + ea
    elif key == "laid_length":
        scale = length
    else:  # "k" (..., 2, 2), "stiffness" (..., 3, 3)
        with np.errstate(over="ignore"):
            scale = np.abs(val).max(axis=(-1, -2)) + ea / np.maximum(length, 1e-300)
    scale = scale.reshape(scale.shape + (1,) * (val.ndim - scale.ndim))
    kind = "force" if key in FORCES else "length" if key == "laid_length" else "stiffness"
    return np.broadcast_to(KERNEL_BOUND[kind] * EPS * scale, val.shape)


def _assert_agree(out, ref, ea, length):
    """Same keys, dtypes and shapes; integer, boolean and string outputs equal; NaN
    patterns equal; floats within :func:`_kernel_bound`."""
    assert list(out) == list(ref)
    for key, val in ref.items():
        got = out[key]
        assert got.dtype == val.dtype and got.shape == val.shape, key
        if val.dtype.kind in "biU":
            np.testing.assert_array_equal(got, val, err_msg=key)
            continue
        np.testing.assert_array_equal(np.isnan(got), np.isnan(val), err_msg=key)
        fin = np.isfinite(val)
        excess = np.abs(got - val)[fin] / np.maximum(_kernel_bound(key, ref, ea, length)[fin], 1e-300)
        assert excess.max(initial=0.0) <= 1.0, f"{key}: {excess.max():.3g} x the bound"


def _solve_inputs(warm):
    x, z, length, ea, w = _mixed_lines(np.random.default_rng(11))
    h0 = v0 = None
    if warm:
        ref0 = numpy_ref.solve(x, z, length, ea, w)
        rng = np.random.default_rng(12)
        h0 = ref0["h"] * rng.uniform(0.5, 1.5, x.size)
        v0 = np.where(rng.random(x.size) < 0.2, np.nan, ref0["v"] * rng.uniform(0.8, 1.2, x.size))
    return x, z, length, ea, w, h0, v0


@pytest.mark.parametrize("warm, maxiter", [(False, cat.DEFAULT_MAXITER), (True, 50), (False, 3)])
def test_compiled_solve_matches_numpy_reference(warm, maxiter):
    x, z, length, ea, w, h0, v0 = _solve_inputs(warm)
    sol = cat.solve(span=x, height=z, length=length, ea=ea, w=w, h0=h0, v0=v0, maxiter=maxiter)
    ref = numpy_ref.solve(x, z, length, ea, w, h0, v0, maxiter=maxiter)
    regimes = set(ref["regime"])
    assert regimes == set(cat.REGIMES) and (maxiter > 3 or not ref["ok"].all())
    _assert_agree(sol, ref, ea, length)


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("warm", [False, True])
def test_kernel_bounds_cover_a_libm_one_ulp_off(warm, seed):
    """The bounds hold against a numpy formulation whose every transcendental and ``**``
    is one ulp off in a random half of its results: what another CPU's libm may give."""
    x, z, length, ea, w, h0, v0 = _solve_inputs(warm)
    sol = cat.solve(span=x, height=z, length=length, ea=ea, w=w, h0=h0, v0=v0)
    with np.errstate(all="ignore"):
        ref = ulp_twin(numpy_ref, seed).solve(x, z, length, ea, w, h0, v0)
    _assert_agree(sol, ref, ea, length)


def test_compiled_fairlead_force_matches_numpy_reference():
    x, z, length, ea, w = _mixed_lines(np.random.default_rng(13), n=2000)
    az = np.random.default_rng(14).uniform(0.0, 2.0 * np.pi, x.size)
    anchor = np.stack([np.full(x.size, 3.0), np.full(x.size, -2.0), np.zeros(x.size)], -1)
    fairlead = anchor + np.stack([x * np.cos(az), x * np.sin(az), z], -1)
    args = dict(anchor=anchor.reshape(40, 50, 3), fairlead=fairlead.reshape(40, 50, 3),
                length=length.reshape(40, 50), ea=ea.reshape(40, 50), w=w.reshape(40, 50))
    out = cat.fairlead_force_and_stiffness(**args)
    for ref in (numpy_ref.fairlead_force_and_stiffness(**args),
                ulp_twin(numpy_ref, 2).fairlead_force_and_stiffness(**args)):
        _assert_agree(out, ref, args["ea"], args["length"])
    one = cat.fairlead_force_and_stiffness(anchor=[0.0, 0.0, 0.0], fairlead=[30.0, 40.0, 150.0],
                                           length=200.0, **WIRE)
    assert one["force"].shape == (3,) and one["stiffness"].shape == (3, 3)
    assert one["h"].shape == () and one["regime"].shape == ()
