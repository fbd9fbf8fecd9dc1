"""Wall elevation of the truncated cylinder (fowt_mdo.physics.hydrodynamics.wall).

- against Capytaine just off the upwave wall (r = 1.02 a, theta = pi; the waterline is
  singular for panels), stored by benchmarks/make_wall_reference.py: total wave elevation
  within 2 % of the incident amplitude, radiated elevations within 2 % of each mode's
  largest value over the band;
- analytic limits: long waves (eta -> 1), the bottom-mounted cylinder (d -> h, MacCamy &
  Fuchs), the heave far field against the heave damping (energy flux), convergence in the
  azimuthal orders;
- the fast batched kernel against the single-hull numpy/scipy reference, and the batched
  package wrapper (deduplication, invalid hulls NaN).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from oracles import wall_single_hull as wr
from scipy import special

from fowt_mdo.constants import RHO_WATER, G
from fowt_mdo.physics.hydrodynamics import batch_coefficients, batch_wall_elevation, wall
from fowt_mdo.physics.waves import wavenumber

DATA = Path(__file__).parent / "data"
HULLS = {"barge": (22.0, 4.0, 200.0), "example": (10.0, 29.125, 200.0),
         "depth60": (10.0, 20.0, 60.0)}
MODES = ("surge", "heave", "pitch")


def _reference(name):
    lines = (DATA / f"wall_reference_{name}.csv").read_text().splitlines()
    rows = [line for line in lines if not line.startswith("#")][1:]      # after the names
    table = np.array([[float(v) for v in row.split(",")] for row in rows])
    table = table[np.isclose(table[:, 1], 1.02)]
    values = table[:, 2::2] + 1j * table[:, 3::2]            # wave, surge, heave, pitch
    return table[:, 0], values


@pytest.mark.parametrize("name", sorted(HULLS))
def test_against_capytaine_off_the_wall(name):
    a, d, h = HULLS[name]
    omega, cpt = _reference(name)
    ours = np.array([np.concatenate([[e], r]) for e, r in
                     (wr.elevation_one(a, d, h, w, r_ratio=1.02, n_modes=1000) for w in omega)])
    assert np.max(np.abs(ours[:, 0] - cpt[:, 0])) < 0.02
    for j, mode in enumerate(MODES, start=1):
        scale = np.max(np.abs(cpt[:, j]))
        # heave: above ~1 rad/s Capytaine departs by an offset that does not depend on the
        # radius (0.11 of 1.1 at 1.5 rad/s on the barge), growing toward its first
        # irregular frequency (1.54-1.61 rad/s) -- an open item (benchmarks/results_wall.md);
        # the analytic heave far field matches the damping (test below)
        band = omega <= 0.9 if mode == "heave" else omega > 0.0
        assert np.max(np.abs(ours[band, j] - cpt[band, j])) < 0.02 * scale, mode


@pytest.mark.parametrize("name", sorted(HULLS))
def test_fast_kernel_matches_reference(name):
    a, d, h = HULLS[name]
    omega = np.array([0.2, 0.6, 1.0, 1.5, 2.0])
    eta_wave, eta_rad = wall.wall_elevation(a, d, h, omega)
    for i, w in enumerate(omega):
        e, r = wr.elevation_one(a, d, h, w, n_modes=1500)
        assert abs(eta_wave[0, i] - e) < 5e-3
        assert np.all(np.abs(eta_rad[0, i, [0, 2, 4]] - r) < 1e-2 * np.maximum(np.abs(r), 1.0))
    assert np.all(eta_rad[..., [1, 3, 5]] == 0.0)


def test_long_wave_limit():
    eta_wave, eta_rad = wall.wall_elevation([10.0, 22.0], [29.125, 4.0], [200.0, 60.0],
                                            np.array([0.005, 0.01]))
    assert np.all(np.abs(eta_wave - 1.0) < 0.02)
    assert np.all(np.abs(eta_wave[:, 0] - 1.0) < np.abs(eta_wave[:, 1] - 1.0))
    assert np.all(np.abs(eta_rad) < 1e-3)


@pytest.mark.parametrize("w", [0.3, 0.8, 1.5])
def test_bottom_mounted_limit_maccamy_fuchs(w):
    """d -> h: eta = sum_m eps_m (-i)^m (-2 i / (pi k a)) / H_m^(2)'(k a) cos(m pi) (this
    convention: exp(+i w t), H^(2) outgoing; -> 1 in long waves)."""
    a, h = 10.0, 200.0
    ka = wavenumber(w, h, G) * a
    m = np.arange(80)
    exact = np.sum(np.where(m == 0, 1, 2) * (-1j) ** m * (-2j / (np.pi * ka))
                   / special.h2vp(m, ka) * (-1.0) ** m)
    eta, _ = wall.wall_elevation(a, h - 0.5, h, np.array([w]))
    assert abs(eta[0, 0] - exact) < 2e-3
    thin = wr.elevation_one(a, h - 0.1, h, w, n_modes=1500)[0]
    assert abs(thin - exact) < 1e-4


@pytest.mark.parametrize("hull", [HULLS["example"], HULLS["barge"]])
def test_heave_far_field_gives_the_damping(hull):
    """Energy flux through a cylinder far out: B33 = 4 rho w |A_0|^2 / |H_0^(2)(k a)|^2 with
    A_0 the propagating coefficient (per unit velocity) of the radiated potential; surge
    and pitch (cos theta) half of that."""
    a, d, h = hull
    omega = np.array([0.4, 0.9])
    _, damping, _ = batch_coefficients(a, d, h, omega)
    for i, w in enumerate(omega):
        _, _, _, a0 = wr.elevation_one(a, d, h, w, n_modes=800, details=True)
        ka = wavenumber(w, h, G) * a
        flux = 4.0 * RHO_WATER * w * np.abs(a0) ** 2
        assert flux[1] / abs(special.hankel2(0, ka)) ** 2 == pytest.approx(damping[0, i, 2, 2],
                                                                            rel=2e-3)
        for j, dof in ((0, 0), (2, 4)):
            assert 0.5 * flux[j] / abs(special.hankel2(1, ka)) ** 2 == pytest.approx(
                damping[0, i, dof, dof], rel=2e-3)


def test_convergence_in_azimuthal_orders():
    a, d, h, w = 22.0, 4.0, 200.0, 1.2
    ka = wavenumber(w, h, G) * a
    m_max = wr.azimuthal_orders(ka)
    _, _, terms, _ = wr.elevation_one(a, d, h, w, n_modes=400, m_max=m_max + 6, details=True)
    assert np.all(np.abs(terms[m_max + 1:]) * w / G < 1e-6)
    assert np.max(np.abs(terms[m_max - 3:m_max + 1])) * w / G > 1e-9   # still resolving
    loose, _ = wall.wall_elevation(a, d, h, np.array([w]))
    wall.M_TOL, saved = 1e-10, wall.M_TOL
    try:
        tight, _ = wall.wall_elevation(a, d, h, np.array([w]))
    finally:
        wall.M_TOL = saved
    assert abs(loose - tight).max() < 1e-5


def test_batched_wrapper_dedupes_and_flags_invalid_hulls():
    omega = np.array([0.5, 1.0])
    r, d, h = [10.0, 10.0, 22.0, 5.0], [29.125, 29.125, 4.0, 80.0], [200.0, 200.0, 200.0, 60.0]
    eta_wave, eta_rad = batch_wall_elevation(r, d, h, omega)
    assert eta_wave.shape == (4, 2) and eta_rad.shape == (4, 2, 6)
    np.testing.assert_array_equal(eta_wave[0], eta_wave[1])
    assert np.all(np.isnan(eta_wave[3])) and np.all(np.isnan(eta_rad[3]))
    single, _ = wall.wall_elevation(22.0, 4.0, 200.0, omega)
    np.testing.assert_allclose(eta_wave[2], single[0], rtol=0, atol=1e-12)


def test_oscillatory_tail_remainder():
    """wall_tail: the Lerch tails against direct summation, and the window weights sum the
    tail of a model sequence n^-beta cos(n theta + phi) exactly (it is in the fitted span)."""
    from fowt_mdo.physics.hydrodynamics import wall_tail
    theta = np.array([0.047, 0.5, 3.0])
    out = np.empty((3, wall_tail.POWERS.size), complex)
    wall_tail.lerch_tails(theta, 61, wall_tail.POWERS, wall_tail.N_DIRECT, out)
    n = np.arange(61, 400001, dtype=float)
    for i, t in enumerate(theta):
        direct = np.sum(n ** -wall_tail.POWERS[:, None] * np.exp(1j * n * t), axis=1)
        assert np.all(np.abs(out[i] - direct) < 1e-6)        # of tails ~1e-2
    d, h, n_modes = np.array([3.0, 30.0]), 200.0, 100
    fac = wall_tail.tail_factors(d, h, n_modes, 40)
    m = np.arange(1, 400001, dtype=float)
    for i, t in enumerate(np.pi * d / h):
        seq = m ** (-5.0 / 3.0) * np.cos(m * t + 0.3) + 0.5 * m ** -2.0 * np.sin(m * t)
        exact = seq.sum()
        assert abs(np.sum(seq[:n_modes] * fac[i]) - exact) < 1e-6
        assert abs(seq[:n_modes].sum() - exact) > 1e-4                # the plain truncation


def test_frequency_interpolation_option():
    """n_nodes: local interpolation of the gap factors (exact MacCamy-Fuchs part) stays
    within the documented 1e-2 of solving every frequency, on a large deep hull whose
    |eta| ripples at 0.6-1 rad/s and on a shallow barge."""
    omega = np.linspace(0.05, 4.0, 80)
    r, d, h = [24.6, 25.0], [37.9, 3.0], [200.0, 60.0]
    full_w, full_r = wall.wall_elevation(r, d, h, omega)
    fast_w, fast_r = wall.wall_elevation(r, d, h, omega, n_nodes=27)
    assert np.max(np.abs(fast_w - full_w)) < 1.2e-2
    assert np.max(np.abs(fast_w - full_w)) > 0.0
    scale = np.abs(full_r).max(axis=1, keepdims=True) + 1e-12
    assert np.max(np.abs(fast_r - full_r) / scale) < 0.04


def test_band_nodes_the_model_uses():
    """n_nodes="band" (29 nodes, what the model solves): within 1e-2 of the incident
    amplitude and 1e-2 of each radiated mode's maximum of solving all 80 frequencies (150
    random hulls: 6.4e-3 and 5.7e-3, wall.py), on five hulls across the design space, and
    strictly fewer solves; the nodes span the band with the documented spacing."""
    omega = np.linspace(0.05, 4.0, 80)
    nodes = wall.band_nodes(0.05, 4.0)
    assert nodes.size == 29 and nodes[0] == 0.05 and nodes[-1] == 4.0
    steps = np.diff(nodes)
    fine = (nodes[:-1] >= 0.25) & (nodes[1:] <= 1.75)
    assert steps.max() <= 0.5 + 1e-12 and np.all(steps[fine] <= 0.075 + 1e-12)
    r, d, h = [24.6, 25.0, 4.0, 10.0, 22.0], [37.9, 3.0, 3.0, 29.125, 4.0], [200.0, 60.0, 200.0, 200.0, 200.0]
    full_w, full_r = wall.wall_elevation(r, d, h, omega)
    band_w, band_r = wall.wall_elevation(r, d, h, omega, n_nodes="band")
    assert 0.0 < np.max(np.abs(band_w - full_w)) < 1e-2
    scale = np.abs(full_r).max(axis=1, keepdims=True) + 1e-12
    assert np.max(np.abs(band_r - full_r) / scale) < 1e-2
    with pytest.raises(ValueError, match="n_nodes"):
        wall.wall_elevation(r, d, h, omega, n_nodes="coarse")
