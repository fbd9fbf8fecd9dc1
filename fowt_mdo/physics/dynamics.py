"""Frequency-domain dynamics: equations of motion, natural frequencies, RAOs, RMS values.

Tracy (2007) sections 2.3.8-2.3.14::

    [-w^2 (M + A(w)) + i w (B(w) + B_wt) + C] xi(w) = X(w)

with ``M`` the mass matrix of platform and turbine about the centre of the waterplane,
``A``, ``B``, ``X`` the hydrodynamic coefficients, ``B_wt`` the aerodynamic damping and
``C`` the hydrostatic restoring plus the mooring stiffness at the static offset. Complex
amplitudes use ``Re[xi e^{i w t}]`` per unit wave amplitude. Derived RAOs:

- nacelle displacement ``xi1 + z_hub xi5`` and acceleration ``-w^2 (xi1 + z_hub xi5)``;
- line tension ``sum_i k_i xi_i`` with ``k_i = dT/dxi_i`` of the windward and leeward line;
- relative free surface at the windward (upwave) edge x = -r: ``xi3 + r xi5 - e^{i k r}``,
  the hull's vertical motion there less the incident wave elevation ``e^{-i k x}``.

RMS values ``sigma^2 = integral |RAO|^2 S dw`` by the trapezoidal rule on the model's grid.
Arrays carry a leading design axis n and a frequency axis n_w.
"""

from __future__ import annotations

import numpy as np

from fowt_mdo.constants import HEAVE, PITCH, SURGE

#: modes whose uncoupled natural frequency is reported
NATURAL_MODES = (SURGE, HEAVE, PITCH)


def impedance(omega, *, mass, added_mass, damping, stiffness):
    """``Z = -w^2 (M + A) + i w B + C``, shape (n, n_w, 6, 6).

    ``mass``, ``stiffness`` (n, 6, 6); ``added_mass``, ``damping`` (n, n_w, 6, 6).
    """
    w = np.asarray(omega, float)[None, :, None, None]
    return (-(w**2) * (mass[:, None] + added_mass) + 1j * w * damping
            + stiffness[:, None])


def raos(omega, *, mass, added_mass, damping, stiffness, excitation):
    """Motion RAOs xi (n, n_w, 6) and a flag (n,) that is True where Z was singular.

    One batched solve; if any matrix is exactly singular, the designs are solved one by
    one and the singular ones get zero RAOs and the flag.
    """
    z = impedance(omega, mass=mass, added_mass=added_mass, damping=damping, stiffness=stiffness)
    n = z.shape[0]
    singular = np.zeros(n, bool)
    try:
        xi = np.linalg.solve(z, excitation[..., None])[..., 0]
    except np.linalg.LinAlgError:
        xi = np.zeros(excitation.shape, complex)
        for i in range(n):
            try:
                xi[i] = np.linalg.solve(z[i], excitation[i][..., None])[..., 0]
            except np.linalg.LinAlgError:
                singular[i] = True
    bad = singular | ~np.all(np.isfinite(xi).reshape(n, -1), axis=1)
    xi[bad] = 0.0
    return xi, bad


def _interp_rows(x, grid, table):
    """Linear interpolation of each row of ``table`` (n, n_w) at its own ``x`` (n,), held
    constant beyond the ends of ``grid`` (like ``np.interp``)."""
    xc = np.clip(x, grid[0], grid[-1])
    j = np.clip(np.searchsorted(grid, xc) - 1, 0, grid.size - 2)
    t = (xc - grid[j]) / (grid[j + 1] - grid[j])
    rows = np.arange(table.shape[0])
    return table[rows, j] * (1.0 - t) + table[rows, j + 1] * t


def natural_frequencies(omega, *, mass, added_mass, stiffness, modes=NATURAL_MODES,
                        iterations=100, tol=1e-10):
    """Uncoupled natural frequencies ``w_j = sqrt(C_jj / (M_jj + A_jj(w_j)))``, (n, len(modes)).

    Fixed-point iteration from ``A(w_max)``, with ``A_jj(w)`` interpolated linearly on the
    grid (held constant beyond its ends), all designs and modes together; a value leaves
    the iteration once it moves by less than ``tol`` (relative, absolute below 1 rad/s).
    A mode without positive stiffness or positive mass (``M_jj + A_jj``) has no natural
    frequency: 0 is returned for it.
    """
    w = np.asarray(omega, float)
    modes = list(modes)
    n, k = mass.shape[0], len(modes)
    c = np.maximum(stiffness[:, modes, modes], 0.0).ravel()              # (n k,)
    m = mass[:, modes, modes].ravel()
    a = np.moveaxis(added_mass[:, :, modes, modes], 1, 2).reshape(n * k, -1)  # (n k, n_w)
    wn = np.sqrt(c / np.maximum(m + a[:, -1], 1e-30))
    active = np.arange(n * k)
    for _ in range(iterations):
        new = np.sqrt(c[active] / np.maximum(m[active] + _interp_rows(wn[active], w, a[active]),
                                              1e-30))
        moving = np.abs(new - wn[active]) > tol * np.maximum(new, 1.0)
        wn[active] = new
        active = active[moving]
        if active.size == 0:
            break
    # no natural frequency without positive mass either (a design whose ballast came out
    # negative: infeasible, reported as such); not the 1e19 rad/s the floor would give
    wn[m + _interp_rows(wn, w, a) <= 0.0] = 0.0
    return wn.reshape(n, k)


def derived_raos(omega, xi, *, hub_height, radius, wavenumber, tension_sensitivity, wall=None):
    """Nacelle displacement and acceleration, line tensions and relative free surface RAOs.

    ``omega`` (n_w,) common to all rows, or (n, n_w) each row's own grid; ``xi`` (n, n_w, 6).
    ``wall``: None for the incident wave alone at the upwave wall (the thesis), or
    ``(eta_wave (n, n_w), eta_rad (n, n_w, 6))``, the total elevation there per unit wave
    amplitude and the elevation radiated per unit amplitude of each mode, so that the
    relative free surface is ``xi3 + r xi5 - (eta_wave + sum_j eta_rad_j xi_j)``.

    Returns dict of complex arrays: ``nacelle`` (n, n_w), ``nacelle_acc`` (n, n_w),
    ``tension`` (n, n_w, 2) [N per m of wave], ``free_surface`` (n, n_w).
    """
    w = np.asarray(omega, float)
    w = w[None, :] if w.ndim == 1 else w
    nac = xi[..., SURGE] + hub_height * xi[..., PITCH]
    r = np.asarray(radius, float)[:, None]
    if wall is None:
        wave = np.exp(1j * wavenumber * r)
    else:
        wave = wall[0] + np.einsum("nfi,nfi->nf", wall[1], xi)
    fs = xi[..., HEAVE] + r * xi[..., PITCH] - wave
    tension = np.einsum("nfi,nli->nfl", xi, tension_sensitivity)
    return {"nacelle": nac, "nacelle_acc": -(w**2) * nac, "tension": tension, "free_surface": fs}


def rms(omega, rao, spectrum, weights=None):
    """``sqrt(integral |RAO|^2 S dw)`` over the frequency axis 1; ``spectrum`` (n, n_w);
    ``omega`` (n_w,) common, or (n, n_w) each row's grid; the trapezoidal rule, or the
    quadrature ``weights`` (n, n_w) of a resolved grid (:mod:`.spectral_grid`)."""
    if weights is not None:
        p = np.abs(rao) ** 2
        ws = np.asarray(weights, float) * np.asarray(spectrum, float)
        return np.sqrt((p * (ws[..., None] if p.ndim == 3 else ws)).sum(axis=1))
    s = np.asarray(spectrum, float)
    w = np.asarray(omega, float)
    p = np.abs(rao) ** 2
    if p.ndim == 3:
        s = s[..., None]
        w = w[..., None] if w.ndim == 2 else w
    return np.sqrt(np.trapezoid(p * s, w, axis=1))
