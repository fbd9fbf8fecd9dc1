"""Wave spectra and the linear dispersion relation.

Spectra are one-sided, in wave frequency omega [rad/s], S [m^2 s/rad], with
``integral S d omega = m0 = Hs^2 / 16``:

- ``"pm"`` (default, Tracy 2007): the one-parameter, fully developed Pierson-Moskowitz /
  ITTC form in Hs alone, ``S = 8.1e-3 g^2 omega^-5 exp(-3.11 / (Hs^2 omega^4))``; identical
  to the ISSC two-parameter form with ``T1 = 3.86 sqrt(Hs)``. Peak ``(4 * 3.11 / (5 Hs^2))^(1/4)``:
  0.51 rad/s at Hs 6 m, 0.40 rad/s at Hs 10 m. Its printed constants integrate to
  ``8.1e-3 g^2 / (4 * 3.11) Hs^2 = 0.0626 Hs^2``, 0.2 % above Hs^2/16.
- ``"bretschneider"`` (Hs, Tp): ``S = 5/16 Hs^2 wp^4 omega^-5 exp(-5/4 (wp/omega)^4)``.
- ``"jonswap"`` (Hs, Tp, gamma = 3.3): Bretschneider times the peak enhancement
  ``gamma^exp(-(omega - wp)^2 / (2 sigma^2 wp^2))``, sigma 0.07 / 0.09 below / above the
  peak (DNV-RP-C205 section 3.5.5), rescaled so that m0 = Hs^2/16 exactly.
"""

from __future__ import annotations

import numpy as np

from fowt_mdo.constants import G

SPECTRA = ("pm", "bretschneider", "jonswap")
PM_ALPHA = 8.1e-3
PM_BETA = 3.11  # m^2 s^-4
JONSWAP_GAMMA = 3.3
_JONSWAP_SIGMA = (0.07, 0.09)


def pierson_moskowitz(omega, hs, g=G):
    """One-parameter Pierson-Moskowitz (ITTC) spectrum, shape broadcast(omega, hs)."""
    w = np.asarray(omega, float)
    hs = np.asarray(hs, float)
    return PM_ALPHA * g**2 * w**-5.0 * np.exp(-PM_BETA / (hs**2 * w**4))


def bretschneider(omega, hs, tp):
    """Two-parameter Bretschneider spectrum in (Hs, Tp)."""
    w = np.asarray(omega, float)
    wp = 2.0 * np.pi / np.asarray(tp, float)
    return 5.0 / 16.0 * np.asarray(hs, float) ** 2 * wp**4 * w**-5.0 * np.exp(-1.25 * (wp / w) ** 4)


def _jonswap_shape(w, wp, gamma):
    sigma = np.where(w <= wp, _JONSWAP_SIGMA[0], _JONSWAP_SIGMA[1])
    peak = gamma ** np.exp(-((w - wp) ** 2) / (2.0 * sigma**2 * wp**2))
    return w**-5.0 * np.exp(-1.25 * (wp / w) ** 4) * peak


def jonswap(omega, hs, tp, gamma=JONSWAP_GAMMA):
    """JONSWAP spectrum in (Hs, Tp, gamma), normalised to m0 = Hs^2/16."""
    w = np.asarray(omega, float)
    wp = 2.0 * np.pi / np.asarray(tp, float)
    # normalise on a dense grid in omega/wp (the shape depends on wp only through the ratio)
    x = np.linspace(0.2, 12.0, 6000)
    m0_unit = np.trapezoid(_jonswap_shape(x, 1.0, gamma), x)  # for wp = 1
    scale = np.asarray(hs, float) ** 2 / 16.0 / (m0_unit * wp**-4)
    return scale * _jonswap_shape(w, wp, gamma)


def spectrum(name, omega, *, hs, tp=None, gamma=JONSWAP_GAMMA, g=G):
    """Spectrum ``name`` on the grid omega; arrays broadcast (e.g. hs (n, 1), omega (n_w,))."""
    if name == "pm":
        return pierson_moskowitz(omega, hs, g=g)
    if tp is None:
        raise ValueError(f"spectrum {name!r} needs a peak period tp")
    if name == "bretschneider":
        return bretschneider(omega, hs, tp)
    if name == "jonswap":
        return jonswap(omega, hs, tp, gamma)
    raise ValueError(f"spectrum must be one of {SPECTRA}, got {name!r}")


#: Newton iterations for the dispersion root: quadratic convergence from Eckart's start;
#: 4 reach machine precision for omega 0.01-5 rad/s and depths 30-3000 m (tested)
DISPERSION_NEWTON_STEPS = 5


def dispersion_root(nu, depth):
    """Real root ``k`` [1/m] of ``k tanh(k h) = nu`` (``nu = omega^2 / g`` [1/m]); broadcasts.

    Newton's method on ``f(x) = x tanh x - y`` (``x = k h``, ``y = nu h``) from Eckart's
    approximation ``x = y / sqrt(tanh y)``, exact in both the shallow and the deep limit;
    ``f`` is increasing and the iteration converges quadratically.
    """
    y = np.asarray(nu, dtype=float) * depth
    x = y / np.sqrt(np.tanh(y))
    for _ in range(DISPERSION_NEWTON_STEPS):
        t = np.tanh(x)
        f = x * t - y
        x = x - f / (t + x * (1.0 - t * t))
    return x / depth


def wavenumber(omega, depth, g=G):
    """Real root k [1/m] of the finite-depth dispersion relation ``omega^2 = g k tanh(k h)``
    (:func:`dispersion_root`); shapes broadcast."""
    w = np.asarray(omega, float)
    return dispersion_root(w * w / g, np.asarray(depth, float))
