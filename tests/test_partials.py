"""Analytic partials of the closed-form blocks against central differences of their compute.

``check_partials`` on the whole model (each block at the inputs the model gives it) for the
platform, hydrostatics and figures of merit, and for the statics' exact partials
(``c_hydro``, ``f3``, ``thrust``, ``moment``; its partials with respect to the states and
the mooring geometry are differences themselves and are checked through the totals,
``tests/test_totals.py``): one thesis design
of each class, and a batch of 50 random designs of each class. Within 1e-5 relative: the
largest entry error of a sub-Jacobian over its largest entry.
"""

from __future__ import annotations

import numpy as np
import pytest

from fowt_mdo.study.model import build_problem

G = 9.80665
#: one sound design of each class (the thesis's Tables 10, 18 and 22 designs at Hs = 6 m)
DESIGNS = {
    "tlp": dict(radius=10.5, draft=30.17, water_depth=200.0, line_tension=254e3 * G,
                line_angle=90.0, hs=6.0),
    "slack": dict(radius=10.0, draft=41.54, water_depth=200.0, line_tension=48.56e3 * G,
                  line_angle=45.0, hs=6.0),
    "taut": dict(radius=22.0, draft=3.966, water_depth=200.0, line_tension=782.6e3 * G,
                 line_angle=45.0, hs=6.0),
}
#: pretension range [t] of the random batches, per class
TENSION_T = {"tlp": (200.0, 600.0), "slack": (30.0, 80.0), "taut": (300.0, 900.0)}
ANALYTIC = ["platform", "hydrostatics", "merit"]
STATICS_EXACT = ("c_hydro", "f3", "thrust", "moment")
RTOL = 1e-5


def random_designs(mooring, n, seed=16):
    """n designs of one class over the ranges NSGA-II searches (some fail: that is fine)."""
    rng = np.random.default_rng(seed)
    lo, hi = TENSION_T[mooring]
    return dict(radius=rng.uniform(7.0, 15.0, n), draft=rng.uniform(10.0, 50.0, n),
                water_depth=np.full(n, 200.0), line_tension=rng.uniform(lo, hi, n) * 1e3 * G,
                line_angle=np.full(n, 90.0 if mooring == "tlp" else 45.0),
                hs=rng.choice([6.0, 10.0], n))


def model_at(mooring, design, physics="best"):
    n = np.size(design["radius"])
    prob = build_problem(mooring=mooring, num_designs=n, physics=physics)
    prob.setup(mode="fwd")
    for name, val in design.items():
        prob.set_val(name, val)
    prob.run_model()
    return prob


def worst_errors(data, skip=()):
    """{(component, of, wrt): relative error} of every checked sub-Jacobian."""
    out = {}
    for comp, pairs in data.items():
        for (of, wrt), v in pairs.items():
            if wrt in skip or "J_fwd" not in v:
                continue
            fd, an = np.asarray(v["J_fd"]), np.asarray(v["J_fwd"])
            scale = np.max(np.abs(fd))
            out[comp, of, wrt] = 0.0 if scale == 0 and not an.any() else \
                np.max(np.abs(an - fd)) / max(scale, 1e-300)
    return out


def check(prob, includes, step=1e-6):
    return prob.check_partials(includes=includes, method="fd", form="central", step=step,
                               step_calc="rel_avg", out_stream=None)


@pytest.mark.parametrize("mooring", list(DESIGNS))
@pytest.mark.parametrize("physics", ["best", "thesis"])
def test_analytic_partials_of_one_design(mooring, physics):
    prob = model_at(mooring, DESIGNS[mooring], physics)
    err = worst_errors(check(prob, ANALYTIC))
    assert {c for c, _, _ in err} == set(ANALYTIC)
    assert max(err.values()) < RTOL, max(err.items(), key=lambda kv: kv[1])
    statics = worst_errors(check(prob, ["statics"]),
                           skip=set(DESIGNS[mooring]) | {"line_length", "surge", "heave", "pitch"})
    assert {w for _, _, w in statics} == set(STATICS_EXACT)
    assert max(statics.values()) < RTOL, max(statics.items(), key=lambda kv: kv[1])


@pytest.mark.parametrize("mooring", list(DESIGNS))
def test_analytic_partials_of_a_batch_of_50(mooring):
    prob = model_at(mooring, random_designs(mooring, 50))
    err = worst_errors(check(prob, ANALYTIC))
    assert {c for c, _, _ in err} == set(ANALYTIC)
    assert max(err.values()) < RTOL, max(err.items(), key=lambda kv: kv[1])


def test_the_check_can_fail():
    """A wrong analytic partial is caught: the platform's with the ballast's sign flipped."""
    from fowt_mdo.components import platform as comp

    prob = model_at("tlp", DESIGNS["tlp"])
    platform = prob.model.platform
    original = comp.PlatformComp.compute_partials

    def wrong(self, inputs, partials):
        original(self, inputs, partials)
        partials["concrete_mass", "radius"] = -partials["concrete_mass", "radius"]

    platform.compute_partials = wrong.__get__(platform)
    err = worst_errors(check(prob, ["platform"]))
    assert err["platform", "concrete_mass", "radius"] > 1.0


def test_margins_of_the_smooth_sides_are_the_margins_of_abs_pitch_bit_for_bit():
    """NSGA-II's margins, now the smaller of each ``|pitch|`` margin's two smooth sides,
    equal the formulas with ``|pitch|`` to the last bit (so its runs are unchanged), for
    pitches of both signs, zero and NaN; the other margins are the smooth ones themselves."""
    from fowt_mdo import constants as K
    from fowt_mdo.physics import criteria

    rng = np.random.default_rng(7)
    n = 400
    th = rng.normal(0.0, 0.05, n)
    th[:3] = (0.0, -0.0, np.nan)
    args = dict(radius=rng.uniform(5, 20, n), draft=rng.uniform(5, 40, n),
                c55_hydro=rng.uniform(1e7, 1e9, n), c55_mooring=rng.uniform(0, 1e8, n),
                pitch_static=th, pitch_rms=rng.uniform(0, 0.05, n),
                tension_static=rng.uniform(1e5, 1e7, (n, 2)),
                tension_rms=rng.uniform(0, 1e6, (n, 2)), free_surface_rms=rng.uniform(0, 3, n),
                concrete_mass=rng.uniform(-1e6, 1e7, n), concrete_height=rng.uniform(0, 30, n),
                displacement_mass=rng.uniform(1e6, 2e7, n), volume=rng.uniform(1e3, 2e4, n))
    for mooring in ("tlp", "slack"):
        m = criteria.margins(mooring=mooring, **args)
        a = np.abs(th)
        lim_dyn = np.radians(K.MAX_DYNAMIC_PITCH_DEG)
        lim_stat = np.radians(K.MAX_STATIC_PITCH_DEG)
        col = criteria.CONSTRAINT_NAMES.index
        np.testing.assert_array_equal(
            m[:, col("dynamic_pitch")], (lim_dyn - (a + K.DYNAMIC_PITCH_SIGMA * args["pitch_rms"]))
            / lim_dyn)
        np.testing.assert_array_equal(
            m[:, col("slamming")], (args["draft"] - args["radius"] * a - K.SLAMMING_SIGMA
                                    * args["free_surface_rms"]) / args["draft"])
        if mooring == "slack":
            np.testing.assert_array_equal(m[:, col("static_pitch")], (lim_stat - a) / lim_stat)
        smooth = criteria.smooth_margins(mooring=mooring, **args)
        for name, sources in criteria.MARGIN_SOURCES.items():
            if len(sources) == 1:
                np.testing.assert_array_equal(m[:, col(name)],
                                              smooth[:, criteria.SMOOTH_NAMES.index(name)])
