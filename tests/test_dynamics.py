"""Equations of motion and statistics against independent hand calculations."""

import numpy as np
import pytest

from fowt_mdo.constants import HEAVE, PITCH, RHO_WATER, SURGE, G
from fowt_mdo.physics import dynamics, platform, waves
from fowt_mdo.physics.hydrodynamics import cylinder_coefficients


def test_natural_frequency_solves_its_own_definition():
    """w_n = sqrt(C / (M + A(w_n))) with A varying with w, checked by root finding by hand."""
    w = np.linspace(0.1, 4.0, 400)
    a = np.zeros((1, w.size, 6, 6))
    a[0, :, HEAVE, HEAVE] = 2.0e6 * (1.0 + 0.5 * np.exp(-w))  # a smooth A33(w)
    m = np.zeros((1, 6, 6))
    m[0, HEAVE, HEAVE] = 5.0e6
    c = np.zeros((1, 6, 6))
    c[0, HEAVE, HEAVE] = 3.0e7
    wn = dynamics.natural_frequencies(w, mass=m, added_mass=a, stiffness=c)[0, 1]
    # independent: bisection on f(x) = x^2 (M + A(x)) - C with the same A(x)
    lo, hi = 0.1, 4.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        f = mid**2 * (5.0e6 + np.interp(mid, w, a[0, :, 2, 2])) - 3.0e7
        lo, hi = (lo, mid) if f > 0 else (mid, hi)
    assert wn == pytest.approx(0.5 * (lo + hi), rel=1e-8)


def test_no_natural_frequency_without_positive_mass_or_stiffness():
    """Negative mass (a design with negative ballast) or no stiffness: 0, not a huge number;
    the other designs of the batch keep theirs."""
    w = np.linspace(0.1, 4.0, 40)
    a = np.zeros((3, w.size, 6, 6))
    m = np.zeros((3, 6, 6))
    c = np.zeros((3, 6, 6))
    for dof in (SURGE, HEAVE, PITCH):
        m[:, dof, dof] = [5.0e6, -5.0e6, 5.0e6]
        c[:, dof, dof] = [3.0e7, 3.0e7, 0.0]
    wn = dynamics.natural_frequencies(w, mass=m, added_mass=a, stiffness=c)
    np.testing.assert_allclose(wn[0], np.sqrt(3.0e7 / 5.0e6), rtol=1e-12)
    assert np.all(wn[1:] == 0.0)


def test_single_dof_rms_matches_closed_form():
    """A damped oscillator under white noise S0: sigma^2 = pi S0 / (2 b c)."""
    w = np.linspace(1e-3, 60.0, 200001)
    m, b, c = 1.0, 0.4, 4.0
    mass = np.eye(6)[None] * m
    stiff = np.eye(6)[None] * c
    damp = np.broadcast_to(np.eye(6) * b, (1, w.size, 6, 6))
    exc = np.zeros((1, w.size, 6), complex)
    exc[0, :, HEAVE] = 1.0
    xi, singular = dynamics.raos(w, mass=mass, added_mass=np.zeros_like(damp), damping=damp,
                                 stiffness=stiff, excitation=exc)
    assert not singular[0]
    s0 = 0.3
    sigma = dynamics.rms(w, xi, np.full((1, w.size), s0))[0, HEAVE]
    # integral_0^inf dw / ((c - m w^2)^2 + (b w)^2) = pi / (2 b c)
    assert sigma**2 == pytest.approx(s0 * np.pi / (2 * b * c), rel=2e-3)


def test_singular_equations_are_flagged_not_nan():
    w = np.array([0.5, 1.0])
    z6 = np.zeros((1, 6, 6))
    xi, singular = dynamics.raos(w, mass=z6, added_mass=np.zeros((1, 2, 6, 6)),
                                 damping=np.zeros((1, 2, 6, 6)), stiffness=z6,
                                 excitation=np.ones((1, 2, 6), complex))
    assert singular[0] and np.all(np.isfinite(xi))


def test_free_floating_heave_rao_tends_to_one():
    """A free-floating hull follows the long waves: heave RAO -> 1 as w -> 0."""
    r, d, h = 10.0, 20.0, 200.0
    w = np.array([0.02, 0.04, 0.08])
    hc = cylinder_coefficients(r, d, h, w)
    mass = np.zeros((1, 6, 6))
    mass[0] = np.diag([1.0, 1.0, RHO_WATER * platform.displaced_volume(radius=r, draft=d),
                       1.0, 1.0, 1.0]) * np.array([1e7, 1e7, 1, 1e9, 1e9, 1e9])
    stiff = np.zeros((1, 6, 6))
    stiff[0, HEAVE, HEAVE] = RHO_WATER * G * np.pi * r**2
    stiff[0, 3, 3] = stiff[0, PITCH, PITCH] = 1e9
    stiff[0, SURGE, SURGE] = stiff[0, 1, 1] = stiff[0, 5, 5] = 1e5
    xi, _ = dynamics.raos(w, mass=mass, added_mass=hc.added_mass[None],
                          damping=hc.radiation_damping[None], stiffness=stiff,
                          excitation=hc.excitation_force[None])
    assert abs(xi[0, 0, HEAVE]) == pytest.approx(1.0, abs=0.01)
    assert abs(abs(xi[0, -1, HEAVE]) - 1) > abs(abs(xi[0, 0, HEAVE]) - 1)


def test_relative_free_surface_of_a_fixed_hull_is_the_wave():
    """With no motion the relative free surface RAO is the incident wave: |RAO| = 1."""
    w = np.linspace(0.2, 2.0, 10)
    xi = np.zeros((1, w.size, 6), complex)
    k = waves.wavenumber(w, 200.0)[None]
    der = dynamics.derived_raos(w, xi, hub_height=90.0, radius=np.array([10.0]), wavenumber=k,
                                tension_sensitivity=np.zeros((1, 2, 6)))
    assert np.allclose(np.abs(der["free_surface"]), 1.0)
    assert np.allclose(der["nacelle_acc"], 0.0)
