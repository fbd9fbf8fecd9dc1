"""Resolved frequency grids and the coefficients interpolated onto them.

- the nodes solve their equation (the normalised integral of the monitor density at node i
  is i / (N - 1)), computed here independently with numpy;
- a Lorentzian peak of any width down to 1e-5 of its frequency is integrated to 1e-4 by the
  grid's quadrature on 160 nodes (the uniform 80-point grid misses it by 1.5-200 %);
- the spline interpolation reproduces cubics exactly, turns a fast phase exactly, and gives
  the analytic hydrodynamic coefficients at the nodes within 2e-3 of their band maximum
  (measured 1e-5 to 7.5e-4)
  (solved at the nodes themselves for comparison).
"""

import numpy as np
import pytest

from fowt_mdo.constants import N_RESOLVED, default_omega, resolved_base_omega
from fowt_mdo.physics import spectral_grid, waves
from fowt_mdo.physics.hydrodynamics import batch_coefficients

LO, HI = 0.05, 4.0


def _monitor_cdf(w, centres, widths):
    """Independent numpy formula of the normalised node equation, one row."""
    share, core = spectral_grid.UNIFORM_SHARE, spectral_grid.CORE_SHARE
    beta = (1.0 - share) / len(centres)

    def raw(x):
        total = share * (x - LO) / (HI - LO)
        for c, g in zip(centres, widths):
            total += beta * core / np.pi * (np.arctan((x - c) / g) - np.arctan((LO - c) / g))
            span = np.arcsinh((HI - c) / g) - np.arcsinh((LO - c) / g)
            total += beta * (1 - core) * (np.arcsinh((x - c) / g) - np.arcsinh((LO - c) / g)) / span
        return total

    return raw(w) / raw(HI)


@pytest.mark.parametrize("widths", [(1e-2, 1e-3, 5e-2), (1e-5, 2e-4, 1e-1)])
def test_nodes_solve_their_equation(widths):
    centres = np.array([[0.08, 0.62, 1.3]])
    g = np.array([widths]) * centres
    nodes, weights = spectral_grid.resolved_grid(160, LO, HI, centres, g)
    assert weights.shape == (1, 160) and np.all(weights > 0)
    np.testing.assert_allclose(weights.sum(), HI - LO, rtol=1e-3)   # measured 1.4e-4, 2.3e-4
    assert nodes.shape == (1, 160)
    assert nodes[0, 0] == LO and nodes[0, -1] == HI
    assert np.all(np.diff(nodes[0]) > 0)
    f = _monitor_cdf(nodes[0], centres[0], g[0])
    np.testing.assert_allclose(f, np.linspace(0, 1, 160), atol=1e-11, rtol=0)


@pytest.mark.parametrize("zeta", [3e-2, 1e-2, 1e-3, 1e-5])
def test_a_lorentzian_peak_is_integrated_on_the_resolved_grid_not_on_the_uniform_one(zeta):
    c = 0.62
    gamma = zeta * c
    exact = (np.arctan((HI - c) / gamma) - np.arctan((LO - c) / gamma)) / gamma

    def peak(w):
        return 1.0 / ((w - c) ** 2 + gamma**2)

    nodes, weights = (v[0] for v in spectral_grid.resolved_grid(
        160, LO, HI, np.array([[0.1, c, 2.0]]), np.array([[0.01, gamma, 0.1]])))
    assert abs((weights * peak(nodes)).sum() / exact - 1.0) < 1e-4
    uniform = default_omega()
    assert abs(np.trapezoid(peak(uniform), uniform) / exact - 1.0) > 0.01


def test_spline_reproduces_cubics_and_removes_a_phase():
    base = default_omega()
    rng = np.random.default_rng(3)
    coef = rng.normal(size=(4, 3))
    values = np.stack([np.polyval(c, base) for c in coef.T])[..., None]     # (3, nb, 1)
    nodes = np.sort(rng.uniform(LO, HI, (3, 50)), axis=1)
    got = spectral_grid.interpolate_rows(base, values, nodes)[..., 0]
    want = np.stack([np.polyval(c, x) for c, x in zip(coef.T, nodes)])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    depth, radius = np.array([[200.0]]), np.array([[22.0]])

    def phase(w):
        return waves.wavenumber(w, depth) * radius

    turning = np.exp(1j * phase(base[None, :]))                            # k a up to 36 rad
    got = spectral_grid.interpolate_rows(base, turning, nodes[:1], phase=phase)
    np.testing.assert_allclose(got, np.exp(1j * phase(nodes[:1])), atol=1e-13)
    plain = spectral_grid.interpolate_rows(base, turning, nodes[:1])
    assert np.abs(plain - np.exp(1j * phase(nodes[:1]))).max() > 1e-4   # why the phase is removed


@pytest.mark.parametrize("hull", [(10.0, 29.125, 200.0), (22.0, 3.97, 200.0), (12.5, 29.23, 60.0)])
@pytest.mark.parametrize("base_grid", ["uniform 80", "resolved base 60"])
def test_interpolated_coefficients_match_those_solved_at_the_nodes(hull, base_grid):
    """Coefficients spline-interpolated from the base grid onto a resolved grid against those
    solved at its nodes, as fractions of each coefficient's band maximum: within 2e-3 below
    2 rad/s from either grid, and above 2 rad/s within 2e-3 from the uniform 80 points and
    1e-2 from the model's 60-point base (0.1 rad/s steps there, where a wide shallow hull's
    exciting force turns with k a; what that does to the RMS values, at most 5e-4 with the
    spectra of Hs 6 and 10 m, is measured by benchmarks/bench_grid.py)."""
    base = default_omega() if base_grid == "uniform 80" else resolved_base_omega()
    a, b, x = batch_coefficients(*([v] for v in hull), base)
    nodes = spectral_grid.resolved_grid(N_RESOLVED, LO, HI, np.array([[0.12, 0.6, 1.1]]),
                                        np.array([[0.003, 0.002, 0.01]]))[0]
    a_n, b_n, x_n = batch_coefficients(*([v] for v in hull), nodes[0])
    low, high = nodes[0] < 2.0, nodes[0] >= 2.0
    worst = {"low": 0.0, "high": 0.0}
    for exact, coarse in ((a_n, a), (b_n, b), (x_n, x)):
        got = spectral_grid.interpolate_rows(base, coarse, nodes)
        scale = np.abs(exact).reshape(exact.shape[0], exact.shape[1], -1).max(axis=1)
        mask = scale > 1e-6 * scale.max()
        for band, sel in (("low", low), ("high", high)):
            err = np.abs(got - exact)[:, sel].reshape(scale.shape[0], int(sel.sum()), -1).max(axis=1)
            worst[band] = max(worst[band], float(np.max(err[mask] / scale[mask])))
    print(f"{hull} from {base_grid}: below 2 rad/s {worst['low']:.1e}, above {worst['high']:.1e}")
    assert worst["low"] <= 2e-3
    assert worst["high"] <= (2e-3 if base_grid == "uniform 80" else 1e-2)


@pytest.mark.parametrize("grid", ["uniform", "non-uniform"])
def test_row_spline_equals_scipy_cubic_spline(grid):
    """RowSpline's compiled not-a-knot coefficients (the slopes' factored tridiagonal
    system) against ``scipy.interpolate.CubicSpline`` on real and complex rows, on the
    uniform base grid and a graded one, at nodes inside and beyond the grid's ends: within
    1e-12 of each row's largest value."""
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(8)
    base = default_omega() if grid == "uniform" else np.cumsum(rng.uniform(0.02, 0.2, 40))
    values = rng.normal(size=(5, base.size, 3)) + 1j * rng.normal(size=(5, base.size, 3))
    nodes = np.sort(rng.uniform(base[0] - 0.05, base[-1] + 0.05, (5, 37)), axis=1)
    for v in (values.real, values):
        got = spectral_grid.RowSpline(base, v).at(nodes)
        for r in range(5):
            ref = CubicSpline(base, v[r], axis=0)(nodes[r])
            assert np.max(np.abs(got[r] - ref)) <= 1e-12 * np.abs(v[r]).max()
    with pytest.raises(ValueError, match="ascending"):
        spectral_grid.RowSpline(base[::-1].copy(), values.real)
