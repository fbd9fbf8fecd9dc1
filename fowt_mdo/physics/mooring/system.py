"""Mooring block: the eight-line system on the rigid hull (adapter over MoorPy).

Layout ([T] section 2): four groups of ``LINES_PER_GROUP = 2`` coincident identical lines at
azimuths ``GROUP_AZIMUTHS_DEG = (180, 0, 90, 270)`` (180 = windward/upwind; wind and waves
along +x). Body frame: origin at the centre of the waterplane, z up. Fairlead of the group at
azimuth ``a`` on the keel rim, ``(r cos a, r sin a, -d)``; anchor on the seabed ``z = -h`` on
the same azimuth at horizontal radius ``r + (h - d)/tan(theta)``, with ``theta`` the angle
between the free surface and the straight chord fairlead-anchor (the TLP's anchor is
exactly below its fairlead). Line properties per kind: :mod:`.lines`.

Offsets ``xi = (x, y, z, roll, pitch, yaw)`` are those of the body reference point [m, rad];
the rotation is MoorPy's ``R = Rz(yaw) Ry(pitch) Rx(roll)``
(:func:`fowt_mdo.physics.rigid_body.rotation_matrix`), so that a positive pitch moves the
tower top toward +x. A fairlead at
body position ``p`` sits at ``x_i = xi_t + R p`` and, with ``s_i = R p``, the mooring force
and moment about the displaced reference point (global axes) are::

    F = sum_i n f_i,    M = sum_i n s_i x f_i,     n = LINES_PER_GROUP.

Stiffness ``K = -d(F, M)/d xi`` (exact Jacobian in the Euler angles): with the line
stiffness ``K_i = -df_i/dx_i`` (the analytic catenary stiffness of the line solver),
``J_i = [I, -[s_i x] E(angles)]`` the fairlead's 3x6 motion Jacobian and ``E`` the map from
Euler-angle rates to angular velocity::

    K[:3] = sum n K_i J_i,   K[3:] = sum n ([s_i x] K_i J_i),   K[3:, 3:] -= sum n [f_i x][s_i x] E

which is MoorPy's ``Body.getStiffnessA`` (small rotations about global axes) times
``blockdiag(I, E)``; at zero rotation ``E = I``. The rotational block is not symmetric away
from zero offset (the ``[f x][s x]`` term), as it should not be. Tension sensitivity of a
line, ``dT_i/d xi = -(f_i^T K_i J_i)/T_i``.

Only four distinct lines exist, so each group's catenary is solved once and counted
``LINES_PER_GROUP`` times; ``zero_offset`` solves a single line (the four groups are
identical there by symmetry). Both functions work on the whole batch of designs at once:
the lines of all designs (``4 n`` in ``at_offset``, ``n`` in ``zero_offset``) go to
:mod:`.batch` in one call and the sums above are einsums over the design axis. Invalid
designs are left out of the line solve and get the finite fallbacks.

Line solvers
------------
``line_solver="numpy"`` (``DEFAULT_LINE_SOLVER``) solves the lines with the compiled
catenary :mod:`.catenary` (one call for all lines); ``"moorpy"`` with MoorPy's
``Catenary.catenary`` line by line (:mod:`.lines`), the reference the tests compare with.
Both run the same length iteration for the pretension (:mod:`.batch`), the same assembly,
the same reasons; on 200 random designs per kind at zero and random offsets (up to 10 m,
0.02 rad) they agree to 1.4e-8 of the largest entry of force, stiffness, tensions and
dT/dxi (moments divided by the hull radius), MoorPy's own tolerance (1e-8 m on the
catenary); lengths and ``f3`` to ~2e-11. The numpy engine is the default because it is
60-230 times faster per design in batches (``benchmarks/history_physics.md``).

References
----------
[T]  C. Tracy, *Parametric Design of Floating Wind Turbines*, S.M. thesis, MIT, 2007,
     sections 2.3.1 (F3), 2.3.6 (statics, mooring stiffness) and 2.3.7 (tension sensitivity).
[MP] M. Hall et al., MoorPy 1.3 (NREL): ``Body.getStiffnessA``, ``System.solveEquilibrium``.
"""

from __future__ import annotations

import logging

import numpy as np

from fowt_mdo.constants import (
    GROUP_AZIMUTHS_DEG,
    LEEWARD_GROUP,
    LINES_PER_GROUP,
    N_LINES,
    TONNE,
    WINDWARD_GROUP,
    G,
)
from fowt_mdo.physics.mooring.batch import (
    LINE_SOLVERS,
    check_line_solver,
    lengths_for_pretension,
    solve_lines,
)
from fowt_mdo.physics.mooring.lines import line_type
from fowt_mdo.physics.rigid_body import euler_rate_matrix, rotation_matrix, skew

__all__ = ["LINE_SOLVERS", "DEFAULT_LINE_SOLVER", "line_type", "zero_offset", "at_offset"]

logger = logging.getLogger(__name__)

#: line angle of a TLP [deg]: vertical tendons by definition
TLP_ANGLE_DEG = 90.0
#: regularising stiffness returned for an invalid design (flagged not ok), so that a
#: downstream linear solve stays finite [N/m, N/m, N/m, N m/rad, N m/rad, N m/rad]
FALLBACK_STIFFNESS = np.array([1.0e4, 1.0e4, 1.0e6, 1.0e8, 1.0e8, 1.0e8])
#: engine of the line solves of zero_offset and at_offset (one of LINE_SOLVERS; module
#: docstring, "Line solvers")
DEFAULT_LINE_SOLVER = "numpy"

_AZ = np.radians(np.asarray(GROUP_AZIMUTHS_DEG))


def _batch(n_rows=1, **arrays):
    """Broadcast scalar-or-(n,) inputs (and ``n_rows`` rows of a matrix input) to shape (n,)."""
    flat = [np.ravel(np.asarray(a, float)) for a in arrays.values()]
    n = np.broadcast_shapes(*(a.shape for a in flat), (n_rows,))
    return dict(zip(arrays, (np.broadcast_to(a, n) for a in flat)))


def _design_problems(kind, radius, draft, depth, angle_deg) -> list[list[str]]:
    """Per design, the reasons why its mooring geometry is impossible (empty when fine)."""
    finite = np.isfinite(radius) & np.isfinite(draft) & np.isfinite(depth) & np.isfinite(angle_deg)
    if kind == "tlp":
        angle_msg, bad_angle = "a TLP has vertical tendons: line angle must be 90 deg, got {a:g}", (
            angle_deg != TLP_ANGLE_DEG)
    else:
        angle_msg, bad_angle = "line angle {a:g} deg outside (0, 90]", ~((angle_deg > 0.0)
                                                                          & (angle_deg <= 90.0))
    checks = (
        (~finite, "non-finite mooring input"),
        (finite & ((radius <= 0.0) | (draft <= 0.0)),
         "radius {r:g} m and draft {d:g} m must be positive"),
        (finite & (draft >= depth), "draft {d:.1f} m exceeds water depth {h:.1f} m"),
        (finite & bad_angle, angle_msg),
    )
    problems = [[] for _ in range(np.size(radius))]
    for mask, msg in checks:
        for i in np.flatnonzero(mask):
            problems[i].append(msg.format(r=radius[i], d=draft[i], h=depth[i], a=angle_deg[i]))
    return problems


def _anchor_radius(kind, radius, draft, depth, angle_deg) -> np.ndarray:
    """Horizontal radius of the anchors [m]: ``r + (h - d)/tan(theta)``; ``r`` for a TLP."""
    radius, angle_deg = np.asarray(radius, float), np.asarray(angle_deg, float)
    vertical = np.full(radius.shape, True) if kind == "tlp" else angle_deg == 90.0
    tan = np.tan(np.radians(np.where(vertical, 45.0, angle_deg)))
    return np.where(vertical, radius, radius + (depth - draft) / tan)


def layout(radius, draft, depth, anchor_radius):
    """Fairleads in the body frame and anchors in the global frame, both (..., 4, 3) [m]."""
    c, s = np.cos(_AZ), np.sin(_AZ)
    r, ra = np.asarray(radius, float)[..., None], np.asarray(anchor_radius, float)[..., None]
    fair, anchor = np.empty(r.shape[:-1] + (len(_AZ), 3)), np.empty(r.shape[:-1] + (len(_AZ), 3))
    fair[..., 0], fair[..., 1], fair[..., 2] = r * c, r * s, -np.asarray(draft, float)[..., None]
    anchor[..., 0], anchor[..., 1] = ra * c, ra * s
    anchor[..., 2] = -np.asarray(depth, float)[..., None]
    return fair, anchor


def zero_offset(kind: str, *, radius, draft, depth, pretension, angle_deg,
                line_solver: str = DEFAULT_LINE_SOLVER) -> dict:
    """Line length and vertical mooring force on the hull at zero offset ([T] 2.3.1, F3).

    Parameters
    ----------
    kind : {'tlp', 'slack', 'taut'}
    radius, draft, depth : (n,) or scalar [m]
    pretension : (n,) or scalar
        Fairlead tension per line at zero offset [N].
    angle_deg : (n,) or scalar
        Line (chord) angle to the free surface [deg]; must be 90 for 'tlp'.
    line_solver : {'numpy', 'moorpy'}
        Engine of the line solves (module docstring); default ``DEFAULT_LINE_SOLVER``.

    Returns
    -------
    dict
        ``line_length`` (n,) unstretched length [m] with fairlead tension ``pretension``;
        ``anchor_radius`` (n,) [m]; ``f3`` (n,) total downward vertical mooring force of the
        eight lines, ``8 V_F`` [N] (> 0); ``ok`` (n,) bool; ``reason`` list of str ('' when
        ok). Impossible designs get ``ok = False``, a reason and the finite fallbacks
        ``f3 = 8 T_0 sin(theta)``, ``L = chord/(1 + T_0/EA)`` (``L = (h - d)/sin(theta)``
        where the geometry itself is impossible).
    """
    lt = line_type(kind)
    check_line_solver(line_solver)
    b = _batch(radius=radius, draft=draft, depth=depth, pretension=pretension,
               angle_deg=angle_deg)
    r, d, h, t0, ang = (b[key] for key in ("radius", "draft", "depth", "pretension", "angle_deg"))
    problems = _design_problems(kind, r, d, h, ang)
    for i in np.flatnonzero(~(np.isfinite(t0) & (t0 > 0.0))):
        problems[i].append(f"pretension {t0[i] / G / TONNE:g} t must be positive")
    reason = ["; ".join(p) for p in problems]
    # fallbacks of impossible geometry: L = (h - d)/sin(theta), f3 = 8 T_0 sin(theta)
    sin_a = np.where(np.isfinite(ang), np.sin(np.radians(np.clip(ang, 1.0, 90.0))), 1.0)
    zf = np.where(np.isfinite(h - d) & (h > d), h - d, 1.0)
    out = {"line_length": zf / sin_a, "anchor_radius": np.where(np.isfinite(r), r, 0.0),
           "f3": N_LINES * np.where(np.isfinite(t0), np.maximum(t0, 0.0), 0.0) * sin_a}
    good = np.flatnonzero([not p for p in problems])
    if good.size:
        r_anchor = _anchor_radius(kind, r[good], d[good], h[good], ang[good])
        length, v_fair, why = lengths_for_pretension(r_anchor - r[good], zf[good], t0[good],
                                                     lt, line_solver)
        failed = np.array([bool(s) for s in why])
        out["line_length"][good], out["anchor_radius"][good] = length, r_anchor
        out["f3"][good] = N_LINES * np.where(failed, t0[good] * sin_a[good], v_fair)
        for i, s in zip(good, why):
            reason[i] = s
    return {**out, "ok": np.array([not s for s in reason], bool), "reason": reason}


def at_offset(kind: str, *, radius, draft, depth, angle_deg, line_length, offset,
              line_solver: str = DEFAULT_LINE_SOLVER) -> dict:
    """Mooring force, stiffness and line tensions at a body offset ([T] 2.3.6-2.3.7).

    Parameters
    ----------
    kind : {'tlp', 'slack', 'taut'}
    radius, draft, depth, angle_deg, line_length : (n,) or scalar [m, deg]
    offset : (n, 6) or (6,)
        ``(x, y, z, roll, pitch, yaw)`` of the body reference point [m, rad].
    line_solver : {'numpy', 'moorpy'}
        Engine of the line solves (module docstring); default ``DEFAULT_LINE_SOLVER``.

    Returns
    -------
    dict
        ``force`` (n, 6) mooring force and moment about the displaced reference point,
        global axes [N, N m]; ``stiffness`` (n, 6, 6) ``-dF/d offset`` at the offset
        (analytic, module docstring); ``tension`` (n, 2) fairlead tension of one windward
        and one leeward line [N]; ``tension_sensitivity`` (n, 2, 6) ``dT/d offset``;
        ``group_tension`` (n, 4) per group in ``GROUP_AZIMUTHS_DEG`` order [N]; ``ok``
        (n,) bool; ``reason`` list of str. Never raises; failures are flagged with finite
        numbers.
    """
    lt = line_type(kind)
    check_line_solver(line_solver)
    xi = np.asarray(offset, float).reshape(-1, 6)
    b = _batch(xi.shape[0], radius=radius, draft=draft, depth=depth, angle_deg=angle_deg,
               line_length=line_length)
    n = b["radius"].size
    xi = np.broadcast_to(xi, (n, 6))
    problems = _design_problems(kind, b["radius"], b["draft"], b["depth"], b["angle_deg"])
    length = b["line_length"]
    for i in np.flatnonzero(~(np.isfinite(length) & (length > 0.0))):
        problems[i].append(f"line length {length[i]:g} m must be positive")
    for i in np.flatnonzero(~np.isfinite(xi).all(axis=1)):
        problems[i].append("non-finite offset")
    # finite stand-in for an impossible design: zero force, regularising stiffness
    out = {"force": np.zeros((n, 6)), "stiffness": np.zeros((n, 6, 6)) + np.diag(FALLBACK_STIFFNESS),
           "group_tension": np.zeros((n, 4)), "group_sensitivity": np.zeros((n, 4, 6))}
    reason = ["; ".join(p) for p in problems]
    good = np.flatnonzero([not p for p in problems])
    if good.size:
        res, why = _offset_lines(kind, lt, xi[good], {key: val[good] for key, val in b.items()},
                                 line_solver)
        for key, val in res.items():
            out[key][good] = val
        for i, s in zip(good, why):
            reason[i] = s
    pair = [WINDWARD_GROUP, LEEWARD_GROUP]
    return {"force": out["force"], "stiffness": out["stiffness"],
            "tension": out["group_tension"][:, pair],
            "tension_sensitivity": out["group_sensitivity"][:, pair],
            "group_tension": out["group_tension"], "ok": np.array([not s for s in reason], bool),
            "reason": reason}


def _offset_lines(kind, lt, xi, geo, line_solver):
    """All four groups of ``m`` valid designs at offsets ``xi`` (m, 6), in one line solve.

    Returns the arrays of :func:`at_offset` for these designs (``group_sensitivity``
    (m, 4, 6) in place of the windward/leeward pair) and a reason per design.
    """
    fair, anchor = layout(geo["radius"], geo["draft"], geo["depth"],
                           _anchor_radius(kind, geo["radius"], geo["draft"], geo["depth"],
                                          geo["angle_deg"]))
    rot = rotation_matrix(xi[:, 3], xi[:, 4], xi[:, 5])
    arm = np.einsum("nij,ngj->ngi", rot, fair)
    fairlead = xi[:, None, :3] + arm
    m, n_groups = arm.shape[:2]
    lines = solve_lines(fairlead.reshape(-1, 3), anchor.reshape(-1, 3),
                        np.repeat(geo["line_length"], n_groups), lt, line_solver)
    force, stiff, sens = _assemble(arm, lines.force.reshape(m, n_groups, 3),
                                   lines.stiffness.reshape(m, n_groups, 3, 3),
                                   lines.tension.reshape(m, n_groups),
                                   euler_rate_matrix(xi[:, 3], xi[:, 4], xi[:, 5]))
    below = fairlead[..., 2] <= -geo["depth"][:, None]
    error = lines.error.reshape(m, n_groups)
    failed = error != ""
    slack = ~failed & (lines.taut_excess.reshape(m, n_groups) <= 0.0) & (kind == "tlp")
    why = [""] * m
    for i in np.flatnonzero((below | failed | slack).any(axis=1)):
        msgs = []
        for g, az in enumerate(GROUP_AZIMUTHS_DEG):
            if below[i, g]:
                msgs.append(f"fairlead of the {az:.0f} deg group at or below the seabed")
            if failed[i, g]:
                msgs.append(f"{error[i, g]} for the {az:.0f} deg group")
            elif slack[i, g]:
                msgs.append(f"tendon of the {az:.0f} deg group slack at this offset")
        why[i] = "; ".join(msgs)
    return {"force": force, "stiffness": stiff, "group_tension": lines.tension.reshape(m, n_groups),
            "group_sensitivity": sens}, why


def _assemble(arm, force, stiffness, tension, e_rate):
    """Rigid-body force (m, 6), stiffness (m, 6, 6) and group dT/dxi (m, 4, 6) (module docstring).

    ``arm`` (m, 4, 3) are the rotated fairlead arms ``s_i``, ``force``, ``stiffness`` and
    ``tension`` those of one line per group, ``e_rate`` (m, 3, 3) the Euler-rate maps.
    """
    n_l = LINES_PER_GROUP
    s_arm = skew(arm)
    jac = np.zeros(arm.shape[:2] + (3, 6))
    jac[..., :3] = np.eye(3)
    jac[..., 3:] = -np.einsum("ngij,njk->ngik", s_arm, e_rate)
    k_j = np.einsum("ngij,ngjk->ngik", stiffness, jac)
    f6 = np.concatenate([force.sum(axis=1), np.einsum("ngij,ngj->ni", s_arm, force)], axis=-1)
    k6 = np.concatenate([k_j.sum(axis=1), np.einsum("ngij,ngjk->nik", s_arm, k_j)], axis=1)
    fs = np.einsum("ngij,ngjk->nik", skew(force), s_arm)
    k6[:, 3:, 3:] -= np.einsum("nij,njk->nik", fs, e_rate)
    sens = -np.einsum("ngi,ngik->ngk", force, k_j) / np.maximum(tension, 1e-9)[..., None]
    return n_l * f6, n_l * k6, sens
