"""Coupled natural frequencies of the head-sea modes (surge, heave, pitch).

- without coupling they are the uncoupled estimates of the thesis's model;
- each one is a root of ``det(C - w^2 (M + A(w)))`` found independently: Brent's method on
  the determinant with the added mass solved at every trial frequency (no spline, no fixed
  point), within 1e-3 (the spline's error in A; measured 1e-5);
- the model reports them as ``wn_*`` in the best-estimate physics and the uncoupled
  estimates in the thesis's.
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from fowt_mdo.physics import dynamics, response
from fowt_mdo.physics.hydrodynamics import batch_coefficients
from fowt_mdo.study.model import build_problem

DESIGNS = {  # class -> radius, draft, tension [t], angle, depth
    "tlp": (16.5, 6.14, 400.0, 90.0, 200.0),
    "slack": (11.5, 22.97, 48.4, 45.0, 200.0),
    "taut": (22.0, 3.97, 782.6, 45.0, 200.0),
    "tlp60": (12.5, 29.23, 280.0, 90.0, 60.0),
}


def _inputs(name, physics="best"):
    kind = "tlp" if name.startswith("tlp") else name
    r, d, t, angle, depth = DESIGNS[name]
    prob = build_problem(mooring=kind, num_designs=1, physics=physics, wall_wave="incident")
    prob.setup()
    for key, value in (("radius", r), ("draft", d), ("line_tension", t * 9806.65),
                       ("line_angle", angle), ("water_depth", depth), ("hs", 6.0)):
        prob.set_val(key, [value])
    prob.run_model()
    g = prob.get_val
    return prob, {
        "omega": prob.model.dynamics.options["omega"],
        "mass": g("dynamics.platform_mass_matrix") + g("dynamics.turbine_mass_matrix"),
        "added_mass": g("dynamics.added_mass"),
        "stiffness": g("dynamics.c_hydro") + g("dynamics.stiffness"), "hull": (r, d, depth)}


def test_without_coupling_they_are_the_uncoupled_estimates():
    _, inp = _inputs("slack")
    keep = np.zeros((6, 6), bool)
    keep[np.diag_indices(6)] = True
    m, c = inp["mass"] * keep, inp["stiffness"] * keep
    a = inp["added_mass"] * keep
    w = inp["omega"]
    start = dynamics.natural_frequencies(w, mass=m, added_mass=a, stiffness=c)
    freq, _ = response.coupled_frequencies(w, mass=response.block(m), added_mass=response.block(a),
                                           stiffness=response.block(c), start=start)
    # the two differ only in the interpolation of A between grid points (linear / cubic)
    np.testing.assert_allclose(freq, start, rtol=2e-3)


@pytest.mark.parametrize("name", list(DESIGNS))
def test_each_frequency_is_a_root_of_the_determinant(name):
    prob, inp = _inputs(name)
    wn = prob.get_val("dynamics.natural_frequencies")[0]
    m, c = response.block(inp["mass"])[0], response.block(inp["stiffness"])[0]
    r, d, h = inp["hull"]

    def det(w):
        a = response.block(batch_coefficients([r], [d], [h], np.array([w]))[0])[0, 0]
        return np.linalg.det(c - w * w * (m + a)) / np.linalg.det(c)

    for w in wn:
        if not w:
            continue
        root = brentq(det, 0.97 * w, 1.03 * w, xtol=1e-12)
        assert root == pytest.approx(w, rel=1e-3)


def test_the_model_reports_coupled_frequencies_only_in_the_best_estimate():
    best, _ = _inputs("tlp60")
    thesis, inp = _inputs("tlp60", physics="thesis")
    uncoupled = dynamics.natural_frequencies(inp["omega"], mass=inp["mass"],
                                             added_mass=inp["added_mass"], stiffness=inp["stiffness"])
    np.testing.assert_array_equal(thesis.get_val("dynamics.natural_frequencies"), uncoupled)
    coupled = best.get_val("dynamics.natural_frequencies")
    assert np.abs(coupled / uncoupled - 1).max() > 0.05      # coupling matters on this hull
