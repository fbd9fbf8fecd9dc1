"""Viscous drag, stochastically linearised, and the head-sea response it enters.

- Borgman's equivalent damping of one design's hull (the model's converged linearisation)
  against a Monte Carlo estimate: the relative velocity at every strip simulated as a
  random-phase sum over the design's own grid and spectrum of relative-velocity RAOs
  (160 harmonics, 2 x 10^5 samples of a long record), the quadratic Morison force computed
  on it, and the least-squares linear coefficient of the force on the velocity, within 3 %
  at every strip and in the total surge damping;
- the linearisation is a fixed point: the sigmas of the returned response equal the sigmas
  the damping was built from, to 1e-9;
- continuity as Cd -> 0: Cd = 1e-6 against the potential-flow response (the 6-dof solve of
  the thesis's model on the same grid), 1e-5 relative;
- the wave kinematics against the textbook cosh / sinh formulas, and the strips' quadrature.
"""

import numpy as np
import pytest

from fowt_mdo.constants import RHO_WATER, default_omega
from fowt_mdo.physics import drag, dynamics, response, waves
from fowt_mdo.study.model import build_problem

DESIGN = {"radius": 11.5, "draft": 22.97, "line_tension": 48.4e3 * 9.80665, "line_angle": 45.0}


@pytest.fixture(scope="module")
def slack_inputs():
    """The dynamics block's inputs of one slack design at Hs 6 m (the model's own)."""
    prob = build_problem(mooring="slack", num_designs=1, physics="best", wall_wave="incident")
    prob.setup()
    for key, value in DESIGN.items():
        prob.set_val(key, [value])
    prob.set_val("hs", [6.0])
    prob.run_model()
    g = prob.get_val
    w = prob.model.dynamics.options["omega"]
    return {
        "base": w, "mass": g("dynamics.platform_mass_matrix") + g("dynamics.turbine_mass_matrix"),
        "added_mass": g("dynamics.added_mass"),
        "damping": g("dynamics.damping") + g("dynamics.turbine_damping")[None, None],
        "stiffness": g("dynamics.c_hydro") + g("dynamics.stiffness"),
        "force": g("dynamics.excitation_re") + 1j * g("dynamics.excitation_im"),
        "radius": g("dynamics.radius"), "draft": g("dynamics.draft"),
        "depth": g("dynamics.water_depth"), "hs": np.array([6.0]), "spectrum": "pm",
        "start": g("dynamics.natural_frequencies"),
    }


def _solve(inp, **kw):
    args = dict(inp, n_points=160, cd_side=0.8, cd_keel=0.6)
    args.update(kw)
    return response.head_sea_response(**args)


def test_borgman_damping_against_monte_carlo(slack_inputs):
    res = _solve(slack_inputs)
    w, wt, s = res["omega"][0], res["weights"][0], res["spectrum"][0]
    z, length = drag.side_strips(slack_inputs["draft"])
    u, wz = drag.wave_velocities(res["omega"], res["wavenumber"], slack_inputs["depth"], z,
                                 slack_inputs["draft"])
    xi = res["xi"][0]
    ur = u[0] - 1j * w[:, None] * (xi[:, 0:1] + z[0][None, :] * xi[:, 2:3])       # (N, q)
    # random-phase synthesis on the grid's own nodes, amplitudes sqrt(2 S dw) with the grid's
    # quadrature weights as dw (so that the simulated variance is the model's), long record
    rng = np.random.default_rng(20261217)
    amp = np.sqrt(2.0 * wt * s)
    phases = rng.uniform(0.0, 2 * np.pi, w.size)
    t = rng.uniform(0.0, 1e6, 200_000)
    series = np.zeros((t.size, ur.shape[1]))
    for k in range(0, w.size, 40):
        ph = np.exp(1j * (np.outer(t, w[k:k + 40]) + phases[k:k + 40]))
        series += (ph @ (amp[k:k + 40, None] * ur[k:k + 40])).real
    half_rho_cd_d = 0.5 * RHO_WATER * 0.8 * 2.0 * slack_inputs["radius"][0]
    force = half_rho_cd_d * np.abs(series) * series
    c_mc = (force * series).mean(0) / (series**2).mean(0)                       # per unit length
    sigma = np.sqrt((np.abs(ur) ** 2 * (wt * s)[:, None]).sum(0))
    np.testing.assert_allclose(series.std(0), sigma, rtol=0.02)          # the same process
    c_model, _ = drag.linear_coefficients(sigma[None], np.zeros(1), radius=slack_inputs["radius"],
                                          cd_side=0.8, cd_keel=0.6)
    b11_mc, b11 = (c_mc * length[0]).sum(), (c_model[0] * length[0]).sum()
    assert b11 == pytest.approx(res["drag_damping"][0, 0, 0], rel=1e-6)
    assert b11_mc == pytest.approx(b11, rel=0.03)
    np.testing.assert_allclose(c_mc, c_model[0], rtol=0.03)


def test_the_linearisation_is_a_fixed_point(slack_inputs):
    res = _solve(slack_inputs)
    assert res["converged"].all()
    z, length = drag.side_strips(slack_inputs["draft"])
    u, wz = drag.wave_velocities(res["omega"], res["wavenumber"], slack_inputs["depth"], z,
                                 slack_inputs["draft"])
    side, keel = drag.relative_sigmas(res["omega"], res["weights"] * res["spectrum"], res["xi"],
                                      u, wz, z)
    c_side, c_keel = drag.linear_coefficients(side, keel, radius=slack_inputs["radius"],
                                              cd_side=0.8, cd_keel=0.6)
    b, _ = drag.drag_terms(c_side, c_keel, z, length, u, wz)
    np.testing.assert_allclose(b, res["drag_damping"], rtol=1e-9, atol=1e-9 * np.abs(b).max())


def test_response_is_continuous_as_cd_goes_to_zero(slack_inputs):
    """Cd = 1e-6 on the uniform grid against the thesis model's 6-dof solve on it."""
    inp = slack_inputs
    res = _solve(inp, cd_side=1e-6, cd_keel=1e-6, grid="uniform")
    xi6, bad = dynamics.raos(inp["base"], mass=inp["mass"], added_mass=inp["added_mass"],
                             damping=inp["damping"], stiffness=inp["stiffness"],
                             excitation=inp["force"])
    assert not bad.any()
    head = xi6[..., list(response.HEAD)]
    np.testing.assert_allclose(res["xi"], head, rtol=0, atol=1e-5 * np.abs(head).max())
    with_drag = _solve(inp, grid="uniform")
    assert np.abs(with_drag["xi"] - head).max() > 1e-2 * np.abs(head).max()   # drag matters


def test_wave_kinematics_and_strips():
    w = default_omega()[None, :]
    depth, draft = np.array([60.0]), np.array([25.0])
    k = waves.wavenumber(w, depth[:, None])
    z, length = drag.side_strips(draft)
    u, wz = drag.wave_velocities(w, k, depth, z, draft)
    kk, h = k[..., None], depth[0]
    np.testing.assert_allclose(u, w[..., None] * np.cosh(kk * (z[:, None, :] + h)) / np.sinh(kk * h),
                               rtol=1e-12)
    np.testing.assert_allclose(wz, 1j * w * np.sinh(k * (h - draft[0])) / np.sinh(k * h), rtol=1e-12)
    # Gauss-Legendre strips integrate exp(k z) over the draft: 1e-8 for k d < 6 (where the
    # wave reaches the keel); 1 % at k d = 40 (4 rad/s, where exp(k z) is gone in 2 m)
    exact = (1 - np.exp(-k[0] * draft[0])) / k[0]
    got = (np.exp(k[0][:, None] * z[0]) * length[0]).sum(1)
    low = k[0] * draft[0] < 6
    np.testing.assert_allclose(got[low], exact[low], rtol=1e-8)
    np.testing.assert_allclose(got, exact, rtol=1e-2)


def test_singular_head_sea_systems_are_flagged_and_zeroed():
    w = np.array([[0.5, 1.0]])
    z0 = np.zeros((1, 2, 3, 3), complex)
    z0[0, 1] = np.diag([1.0, 2.0, 3.0])
    x, bad = response.solve3(z0, w, np.zeros((1, 3, 3)), np.ones((1, 2, 3), complex))
    assert bad.tolist() == [[True, False]]
    np.testing.assert_array_equal(x[0, 0], 0.0)
    np.testing.assert_allclose(x[0, 1], [1.0, 0.5, 1.0 / 3.0], rtol=1e-15)
