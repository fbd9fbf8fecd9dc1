"""Wave spectra, dispersion relation and the NREL 5 MW turbine data."""

import numpy as np
import pytest

from fowt_mdo.constants import G
from fowt_mdo.physics import turbine, waves

W = np.linspace(0.02, 8.0, 40000)


@pytest.mark.parametrize("hs", [2.0, 6.0, 10.0])
def test_pm_variance_is_hs2_over_16(hs):
    m0 = np.trapezoid(waves.spectrum("pm", W, hs=hs), W)
    # the printed constants 8.1e-3 and 3.11 give 0.0626 Hs^2: 0.2 % above Hs^2/16
    assert m0 == pytest.approx(hs**2 / 16, rel=0.005)


@pytest.mark.parametrize("name", ["bretschneider", "jonswap"])
@pytest.mark.parametrize("hs,tp", [(6.0, 12.0), (10.0, 15.0)])
def test_two_parameter_variance(name, hs, tp):
    m0 = np.trapezoid(waves.spectrum(name, W, hs=hs, tp=tp), W)
    assert m0 == pytest.approx(hs**2 / 16, rel=1e-3)


def test_spectral_peaks():
    for name, tp in (("bretschneider", 12.0), ("jonswap", 12.0)):
        s = waves.spectrum(name, W, hs=6.0, tp=tp)
        assert W[s.argmax()] == pytest.approx(2 * np.pi / tp, rel=2e-3)
    for hs, wp in ((6.0, 0.51), (10.0, 0.40)):
        assert W[waves.spectrum("pm", W, hs=hs).argmax()] == pytest.approx(wp, abs=0.01)


def test_unknown_spectrum_and_missing_tp():
    with pytest.raises(ValueError, match="spectrum"):
        waves.spectrum("ochi", W, hs=6.0)
    with pytest.raises(ValueError, match="tp"):
        waves.spectrum("jonswap", W, hs=6.0)


def test_dispersion_relation_and_limits():
    w = np.array([0.05, 0.3, 1.0, 3.0])
    for h in (30.0, 60.0, 200.0):
        k = waves.wavenumber(w, h)
        assert np.allclose(G * k * np.tanh(k * h), w**2, rtol=1e-12)
    assert waves.wavenumber(3.0, 200.0) == pytest.approx(9.0 / G, rel=1e-12)  # deep water
    assert waves.wavenumber(0.01, 30.0) == pytest.approx(0.01 / np.sqrt(G * 30.0), rel=1e-3)


def test_turbine_mass_properties_against_nrel():
    p = turbine.properties()
    assert p["mass"] == pytest.approx(697.46e3, rel=1e-6)  # 110 + 240 + 347.46 t
    # the tapered-tube tower's centre of mass against the published 38.234 m
    assert p["tower_cm_height"] == pytest.approx(38.234, rel=0.005)
    mm = p["mass_matrix"]
    assert np.allclose(mm, mm.T)
    assert mm[0, 4] == pytest.approx(p["mass"] * p["cg"][2])
    assert p["moment"] == pytest.approx(72.0e6)  # 800 kN x 90 m, thesis table 2
    b = p["damping"]
    assert np.all(np.linalg.eigvalsh(b) >= -1e-6 * b.max())
    assert b[4, 4] == pytest.approx(b[0, 0] * 90.0**2)
