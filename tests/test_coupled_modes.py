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

from fowt_mdo.physics import dynamics, modes, response, spectral_grid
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


def test_closed_form_eigenvalues_against_numpy():
    """modes._cubic_roots / _eigenvector against numpy.linalg.eig on random 3 x 3 matrices
    K = M^-1 C of the kind the model builds (M symmetric positive definite, C symmetric
    with eigenvalue scales 1e-4..10, i.e. four decades as on a TLP), and on non-symmetric
    ones with a complex pair (real parts compared): eigenvalues within 1e-12 of the largest,
    residual |K v - lambda v| within 1e-10 |K|."""
    rng = np.random.default_rng(4)
    roots, v = np.empty(3), np.empty(3)
    for trial in range(400):
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        m = q @ np.diag(rng.uniform(0.5, 2.0, 3)) @ q.T
        q2, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        c = q2 @ np.diag(10.0 ** rng.uniform(-4, 1, 3)) @ q2.T
        k = np.linalg.solve(m, c) if trial % 4 else rng.normal(size=(3, 3))
        modes._cubic_roots(k, roots)
        ref = np.sort(np.linalg.eigvals(k).real)
        scale = np.abs(ref).max()
        np.testing.assert_allclose(roots, ref, rtol=0, atol=1e-12 * scale)
        if trial % 4:
            for lam in roots:
                modes._eigenvector(k, lam, v)
                assert np.linalg.norm(k @ v - lam * v) <= 1e-10 * np.abs(k).max()
                assert np.linalg.norm(v) == pytest.approx(1.0)


def test_compiled_fixed_point_against_numpy_iteration():
    """modes.coupled_frequencies against the same fixed point written with numpy's batched
    solve and eig (the implementation it replaced), on the four designs: within 1e-9."""
    for name in DESIGNS:
        _, inp = _inputs(name)
        w = inp["omega"]
        m3, c3 = response.block(inp["mass"]), response.block(inp["stiffness"])
        a3 = response.block(inp["added_mass"])
        start = dynamics.natural_frequencies(w, mass=inp["mass"], added_mass=inp["added_mass"],
                                             stiffness=inp["stiffness"])
        freq, vec = response.coupled_frequencies(w, mass=m3, added_mass=a3, stiffness=c3,
                                                 start=start)
        spline = spectral_grid.RowSpline(w, a3)
        rank = np.argsort(np.argsort(start, axis=1, kind="stable"), axis=1)
        x = np.clip(start, w[0], w[-1])
        for _ in range(modes.MODE_ITER):
            a = spline.at(x, np.arange(len(x)))
            val, vv = np.linalg.eig(np.linalg.solve(m3[:, None] + a, np.broadcast_to(c3[:, None], a.shape)))
            lam = np.take_along_axis(np.sort(val.real, axis=-1), rank[..., None], axis=-1)[..., 0]
            new = np.clip(np.sqrt(np.maximum(lam, 0.0)), w[0], w[-1])
            done = np.all(np.abs(new - x) <= modes.MODE_TOL * np.maximum(new, 1.0))
            x = new
            if done:
                break
        np.testing.assert_allclose(freq, np.sqrt(np.maximum(lam, 0.0)), rtol=1e-9)
        # the shapes: eigenvectors of (M + A(w_j))^-1 C at each mode's own frequency
        a = spline.at(np.clip(freq, w[0], w[-1]), np.arange(len(x)))
        for j in range(3):
            k = np.linalg.solve(m3[0] + a[0, j], c3[0])
            assert np.linalg.norm(k @ vec[0, :, j] - freq[0, j] ** 2 * vec[0, :, j]) <= 1e-8 * np.abs(k).max()
