"""Panel layout of the axisymmetric hull and lid meshes of the BEM backend (:mod:`.bem`).

A preset is a target panel size ``dx`` [m] (absolute: the shortest wave, 15.4 m at
2 rad/s, is absolute), so panel counts scale with the hull: ``n_r = ceil(r/dx)`` uniform
radial panels (at least 3) on the bottom and the lid; side-wall panels of ``dx`` refined
toward the waterline (:func:`panel_nodes`); ``n_theta = max(2 pi r, 100 m)/dx`` sectors
(multiple of 4). The sector floor is there because the surge/pitch error of constant
panels is first order in the azimuthal spacing, ~``1.25/n_theta`` whatever the radius
(spar: A11 -1.46 % from 40 to 80 sectors, -0.79 % from 80 to 160); sectors are cheap with
the symmetry. Hull panels ``n_theta (n_r + n_z)``, lid ``n_theta n_r``; worked example
(r = 10 m, d = 29.125 m):

=============  ============  ===========  ==========  ===================
preset         dx [m]        hull panels  lid panels  use
=============  ============  ===========  ==========  ===================
``"coarse"``   2.6           760          160         tests
``"fine"``     0.77          7 128        1 716       default
``"finer"``    0.77/sqrt(2)  13 984       3 496       reference data
``"finest"``   0.385         27 300       6 760       convergence checks
=============  ============  ===========  ==========  ===================

Each step halves the panel area; the measured change from ``"fine"`` to ``"finer"`` is in
``tests/data/capytaine_reference_README.md`` (below 1 % of each coefficient's largest value
over 0.1-2 rad/s). A mesh of ~4 600 panels (84 sectors) meets that criterion too but keeps
a ~1.5 % bias in A11, A55, B11, B55 against the analytic backend, hence the sector floor.
A float is accepted as well: the panel size in metres.
"""

from __future__ import annotations

import numpy as np

#: mesh resolution presets: target panel edge length [m] (see the module docstring)
RESOLUTIONS = {"coarse": 2.6, "fine": 0.77, "finer": 0.77 / np.sqrt(2.0), "finest": 0.385}
#: minimum panel counts along the radius and along the draft
MIN_N_R, MIN_N_Z = 3, 3
#: azimuthal panels: n_theta = max(2 pi r, this length)/dx; the surge and pitch error of the
#: constant panels is ~1.25/n_theta (measured: first order in 1/n_theta, independent of r)
MIN_AZIMUTHAL_LENGTH = 100.0
#: side-wall panel size at the waterline, as a fraction of dx, and its growth ratio downward
WATERLINE_FRACTION, WATERLINE_GROWTH = 0.3, 1.2


def panel_size(resolution) -> float:
    """Target panel edge length [m] of a resolution preset name or a float.

    Raises
    ------
    ValueError
        unknown preset name or non-positive size.
    """
    if isinstance(resolution, str):
        if resolution not in RESOLUTIONS:
            raise ValueError(f"resolution must be one of {tuple(RESOLUTIONS)} or a panel "
                             f"size in metres, got {resolution!r}")
        return float(RESOLUTIONS[resolution])
    size = float(resolution)
    if not np.isfinite(size) or size <= 0.0:
        raise ValueError(f"panel size must be positive, got {resolution!r}")
    return size


def mesh_layout(*, radius, draft, resolution="fine") -> dict:
    """Panel counts of the axisymmetric hull mesh.

    Returns
    -------
    dict
        ``panel_size`` [m], ``n_theta`` (sectors), ``n_r`` (radial panels on the bottom and
        the lid), ``n_z`` (panels along the draft), ``hull_panels``, ``lid_panels``.
    """
    dx = panel_size(resolution)
    n_theta = 4 * int(np.ceil(max(2.0 * np.pi * radius, MIN_AZIMUTHAL_LENGTH) / dx / 4.0))
    n_r = max(MIN_N_R, int(np.ceil(radius / dx)))
    n_z = _side_depths(draft, dx).size - 1
    return {"panel_size": dx, "n_theta": n_theta, "n_r": n_r, "n_z": n_z,
            "hull_panels": n_theta * (n_r + n_z), "lid_panels": n_theta * n_r}


def _side_depths(draft, dx):
    """Depths of the side-wall nodes, 0 (waterline) to draft; see :func:`panel_nodes`."""
    sizes = WATERLINE_FRACTION * dx * WATERLINE_GROWTH ** np.arange(64)
    sizes = sizes[sizes < dx]
    sizes = sizes[np.cumsum(sizes) < 0.5 * draft]
    rest = draft - sizes.sum()
    n_rest = max(MIN_N_Z, int(np.ceil(rest / dx)))
    return np.concatenate([[0.0], np.cumsum(sizes),
                           sizes.sum() + rest * np.linspace(0.0, 1.0, n_rest + 1)[1:]])


def panel_nodes(*, radius, draft, layout):
    """Node positions along the radius (bottom and lid) and along the draft (side wall).

    Radius: ``n_r`` uniform panels. Side wall: panels of about ``dx`` up from the keel,
    shrinking geometrically (ratio ``1/WATERLINE_GROWTH``) to ``WATERLINE_FRACTION * dx``
    at z = 0, which resolves the high-frequency fields (``exp(k z)``) and the hull-lid
    junction while the keel corner keeps equal side and bottom panels. Measured on the
    worked example (dx = 1.1 m, against the analytic backend): the waterline refinement
    cuts the error of B55 at 1.8 rad/s from 20 % to 3 % and leaves heave unchanged; a
    sine grading, coarser at the keel, spoilt A33 by 2 %.

    Returns
    -------
    r_nodes : (n_r + 1,) ndarray, 0 to radius
    z_nodes : (n_z + 1,) ndarray, -draft to 0
    """
    r_nodes = np.linspace(0.0, radius, layout["n_r"] + 1)
    return r_nodes, -_side_depths(draft, layout["panel_size"])[::-1]
