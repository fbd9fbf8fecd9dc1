"""Hydrodynamic coefficients of the truncated vertical cylinder.

One interface, two backends:

- ``"analytic"`` (default): matched eigenfunction expansions in finite depth
  (:mod:`.analytic_batch`), all hulls of a batch solved together, fast enough for every
  optimiser evaluation; one hull is a batch of one;
- ``"bem"``: Capytaine on an axisymmetric mesh with an interior lid, cached in HDF5 by
  geometry, depth, frequency grid and mesh (:mod:`.bem`), the independent reference.

Conventions (both backends): z up, still water line z = 0, seabed z = -depth, hull from
z = -draft to the free surface; coefficients about the centre of the waterplane; dofs
ordered surge, sway, heave, roll, pitch, yaw; unit-amplitude incident waves travelling
toward +x; complex amplitudes with time dependence ``exp(+i omega t)`` as ``Re[X e^{i w t}]``
and phase relative to the incident crest at x = 0, so the heave exciting force tends to
``+rho g pi r^2`` as omega -> 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fowt_mdo.constants import RHO_WATER, G
from fowt_mdo.physics.hydrodynamics.hull import check_hull

BACKENDS = ("analytic", "bem")


@dataclass(frozen=True)
class HydroCoefficients:
    """Frequency-domain coefficients of one hull.

    Attributes
    ----------
    omega : (n_w,) wave frequencies [rad/s]
    added_mass : (n_w, 6, 6) [kg, kg m, kg m^2]
    radiation_damping : (n_w, 6, 6) [N s/m, N s, N m s]
    excitation_force : (n_w, 6) complex, per unit wave amplitude [N/m, N m/m]
    """

    omega: np.ndarray
    added_mass: np.ndarray
    radiation_damping: np.ndarray
    excitation_force: np.ndarray


def cylinder_coefficients(radius, draft, depth, omega, *, backend="analytic", rho=RHO_WATER,
                          g=G, **backend_options) -> HydroCoefficients:
    """Added mass, radiation damping and exciting force of a truncated vertical cylinder.

    Parameters
    ----------
    radius, draft, depth : float
        hull radius, draft below the still water line, and water depth [m].
    omega : array_like
        wave frequencies [rad/s], all positive.
    backend : {"analytic", "bem"}
    rho, g : float
        water density [kg/m^3] and gravity [m/s^2].
    **backend_options
        passed to the backend (e.g. number of modes, mesh resolution, cache file).
    """
    w = check_hull(radius=radius, draft=draft, depth=depth, omega=omega)
    if backend == "analytic":
        from fowt_mdo.physics.hydrodynamics import analytic_batch

        a, b, x = (m[0] for m in analytic_batch.solve_batch(
            float(radius), float(draft), float(depth), w, rho=rho, g=g, **backend_options))
    elif backend == "bem":
        from fowt_mdo.physics.hydrodynamics import bem

        a, b, x = bem.solve(float(radius), float(draft), float(depth), w, rho=rho, g=g,
                            **backend_options)
    else:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    return HydroCoefficients(omega=w, added_mass=a, radiation_damping=b, excitation_force=x)


def batch_coefficients(radius, draft, depth, omega, *, backend="analytic", rho=RHO_WATER, g=G,
                       **backend_options):
    """Coefficients for a batch of hulls: arrays of shape (n, n_w, 6, 6), (n, n_w, 6, 6), (n, n_w, 6).

    Identical hulls (same radius, draft and depth, as in a sweep over pretensions) are solved
    once. Hulls that fail validation are returned as NaN (the caller reports them as
    infeasible). The analytic backend solves all valid hulls together
    (:func:`.analytic_batch.solve_batch`); the others hull by hull.
    """
    w = np.asarray(omega, float)
    hulls, inverse = _distinct_hulls(radius, draft, depth)
    m, nw = len(hulls), w.size
    a = np.full((m, nw, 6, 6), np.nan)
    b = np.full((m, nw, 6, 6), np.nan)
    x = np.full((m, nw, 6), np.nan + 0j)
    if backend == "analytic":
        _batch_analytic(hulls, w, (a, b, x), rho=rho, g=g, **backend_options)
    else:
        for i, (ri, di, hi) in enumerate(hulls):
            try:
                c = cylinder_coefficients(ri, di, hi, w, backend=backend, rho=rho, g=g,
                                          **backend_options)
            except ValueError:
                continue
            a[i], b[i], x[i] = c.added_mass, c.radiation_damping, c.excitation_force
    return a[inverse], b[inverse], x[inverse]


def _distinct_hulls(radius, draft, depth):
    """Distinct (radius, draft, depth) rows (m, 3) of a batch and the index (n,) of each
    design's row."""
    r, d, h = (np.ravel(v) for v in np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(x, float)) for x in (radius, draft, depth))))
    hulls, inverse = np.unique(np.stack([r, d, h], axis=1), axis=0, return_inverse=True)
    return hulls, np.ravel(inverse)


def _valid_hulls(hulls, omega):
    """Indices of the hulls that pass :func:`check_hull`, and the checked grid."""
    valid, w = [], None
    for i, (ri, di, hi) in enumerate(hulls):
        try:
            w = check_hull(radius=ri, draft=di, depth=hi, omega=omega)
        except ValueError:
            continue
        valid.append(i)
    return valid, w


def _batch_analytic(hulls, omega, out, *, rho, g, **options):
    """Fill ``out = (A, B, X)`` for the hulls (rows radius, draft, depth) that pass
    :func:`check_hull`, in one batched solve; the others, or all on bad options, stay NaN."""
    from fowt_mdo.physics.hydrodynamics import analytic_batch

    valid, w = _valid_hulls(hulls, omega)
    if not valid:
        return
    good = hulls[valid]
    try:
        result = analytic_batch.solve_batch(good[:, 0], good[:, 1], good[:, 2], w, rho=rho, g=g,
                                            **options)
    except ValueError:        # bad truncation options: every hull fails, as one by one
        return
    for array, values in zip(out, result):
        array[valid] = values


def batch_wall_elevation(radius, draft, depth, omega, *, rho=RHO_WATER, g=G, **options):
    """Free-surface elevation at the upwave wall for a batch of hulls (:func:`.wall.wall_elevation`).

    Returns ``eta_wave`` (n, n_w) complex, total elevation per unit incident amplitude at
    ``x = -radius, z = 0``, and ``eta_rad`` (n, n_w, 6) complex, radiated elevation there per
    unit displacement of each dof (same conventions as :func:`batch_coefficients`). Identical
    hulls are solved once; hulls that fail :func:`.hull.check_hull` (or all, on bad
    options) are NaN.
    """
    from fowt_mdo.physics.hydrodynamics import wall

    hulls, inverse = _distinct_hulls(radius, draft, depth)
    n_w = np.asarray(omega, float).size
    eta_wave = np.full((len(hulls), n_w), np.nan + 0j)
    eta_rad = np.full((len(hulls), n_w, 6), np.nan + 0j)
    valid, w = _valid_hulls(hulls, omega)
    if valid:
        good = hulls[valid]
        try:
            eta_wave[valid], eta_rad[valid] = wall.wall_elevation(
                good[:, 0], good[:, 1], good[:, 2], w, rho=rho, g=g, **options)
        except ValueError:
            pass
    return eta_wave[inverse], eta_rad[inverse]
