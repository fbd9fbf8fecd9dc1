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
