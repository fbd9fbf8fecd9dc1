"""Analytic partial derivatives of the closed-form blocks: platform, hydrostatics, criteria.

The formulas are those of :mod:`.platform`, :mod:`.hydrostatics` and :mod:`.criteria`,
differentiated by hand (the hydrostatics and the margins) or in forward mode with a
small dual number (the platform's parts, whose mass matrix is a sum over four bodies).
``tests/test_partials.py`` holds every one of them to central differences of the block's
own ``compute``, so a change of a formula that is not carried here fails there.
"""

from __future__ import annotations

import numpy as np

from fowt_mdo import constants as K


class _Dual:
    """A value (n,) and its gradient (n, m) with respect to m inputs (forward mode)."""

    __slots__ = ("v", "g")

    def __init__(self, v, g):
        self.v, self.g = np.asarray(v, float), np.asarray(g, float)

    def _lift(self, o):
        if isinstance(o, _Dual):
            return o
        return _Dual(np.broadcast_to(o, self.v.shape), np.zeros_like(self.g))

    def __add__(self, o):
        o = self._lift(o)
        return _Dual(self.v + o.v, self.g + o.g)

    __radd__ = __add__

    def __sub__(self, o):
        o = self._lift(o)
        return _Dual(self.v - o.v, self.g - o.g)

    def __rsub__(self, o):
        return self._lift(o) - self

    def __neg__(self):
        return _Dual(-self.v, -self.g)

    def __mul__(self, o):
        o = self._lift(o)
        return _Dual(self.v * o.v, self.g * o.v[:, None] + o.g * self.v[:, None])

    __rmul__ = __mul__

    def __truediv__(self, o):
        o = self._lift(o)
        return _Dual(self.v / o.v,
                     (self.g * o.v[:, None] - o.g * self.v[:, None]) / (o.v**2)[:, None])


#: inputs of :func:`platform_partials`, in the order of its gradients' last axis
PLATFORM_WRT = ("radius", "draft", "f3", "turbine_mass")
#: (row, col, sign, aggregate) of the platform mass matrix's non-zero entries
MASS_MATRIX_ENTRIES = ((0, 0, 1, "mass"), (1, 1, 1, "mass"), (2, 2, 1, "mass"),
                       (0, 4, 1, "moment"), (4, 0, 1, "moment"), (1, 3, -1, "moment"),
                       (3, 1, -1, "moment"), (3, 3, 1, "inertia_xy"), (4, 4, 1, "inertia_xy"),
                       (5, 5, 1, "inertia_z"))


def platform_partials(*, radius, draft, f3, turbine_mass, rho_water=K.RHO_WATER,
                      rho_concrete=K.RHO_CONCRETE, g=K.G, freeboard=K.FREEBOARD,
                      areal_density=K.STEEL_AREAL_DENSITY) -> dict:
    """Gradients (n, 4) with respect to :data:`PLATFORM_WRT` of the platform's outputs
    (:func:`fowt_mdo.physics.platform.ballast` and ``mass_properties``): ``volume``,
    ``displacement_mass``, ``steel_mass``, ``concrete_mass``, ``concrete_height``, ``mass``,
    ``cg_z``, ``inertia_cg_xy`` (roll = pitch), ``inertia_z``, and the aggregates of the
    mass matrix about the waterplane centre, ``moment`` (sum m z), ``inertia_xy``
    (sum I_xx + m z^2), ``inertia_z``, placed by :data:`MASS_MATRIX_ENTRIES`."""
    r0 = np.atleast_1d(np.asarray(radius, float))
    n = r0.size
    eye = np.eye(4)

    def var(v, k):
        return _Dual(np.broadcast_to(np.asarray(v, float), (n,)), np.tile(eye[k], (n, 1)))

    r, d, f, mt = var(r0, 0), var(draft, 1), var(f3, 2), var(turbine_mass, 3)
    fb, sigma = freeboard, areal_density
    vol = np.pi * r * r * d
    steel = sigma * 2.0 * np.pi * r * (r + d + fb)
    m_c = rho_water * vol - steel - f / g - mt
    h_c = m_c / (rho_concrete * np.pi * r * r)
    length = d + fb
    m_side, m_cap = sigma * 2.0 * np.pi * r * length, sigma * np.pi * r * r
    z_c = h_c / 2.0 - d
    # (mass, z, roll inertia about own CG, yaw inertia) of side, bottom, top, concrete
    parts = ((m_side, (fb - d) / 2.0, m_side * (r * r / 2.0 + length * length / 12.0),
              m_side * r * r),
             (m_cap, -d, m_cap * r * r / 4.0, m_cap * r * r / 2.0),
             (m_cap, _Dual(np.full(n, fb), np.zeros((n, 4))), m_cap * r * r / 4.0,
              m_cap * r * r / 2.0),
             (m_c, z_c, m_c * (r * r / 4.0 + h_c * h_c / 12.0), m_c * r * r / 2.0))
    mass = parts[0][0] + parts[1][0] + parts[2][0] + parts[3][0]
    moment = sum((m * z for m, z, _, _ in parts[1:]), parts[0][0] * parts[0][1])
    inertia_xy = sum((i + m * z * z for m, z, i, _ in parts[1:]),
                     parts[0][2] + parts[0][0] * parts[0][1] * parts[0][1])
    inertia_z = parts[0][3] + parts[1][3] + parts[2][3] + parts[3][3]
    cg_z = moment / mass
    out = {"volume": vol, "displacement_mass": rho_water * vol, "steel_mass": steel,
           "concrete_mass": m_c, "concrete_height": h_c, "mass": mass, "cg_z": cg_z,
           "moment": moment, "inertia_xy": inertia_xy, "inertia_z": inertia_z,
           "inertia_cg_xy": inertia_xy - mass * cg_z * cg_z}
    return {k: v.g for k, v in out.items()}


def hydrostatics_partials(*, radius, draft, platform_mass, platform_zg, turbine_mass,
                          turbine_zg, rho=K.RHO_WATER, g=K.G) -> dict:
    """Partials of :func:`fowt_mdo.physics.hydrostatics.restoring`: ``{(output, input):
    (n,)}`` for the outputs ``c33``, ``c55_platform``, ``c55_system`` (C44 = C55)."""
    r, d = np.asarray(radius, float), np.asarray(draft, float)
    mp, zp = np.asarray(platform_mass, float), np.asarray(platform_zg, float)
    one = np.ones_like(r)
    c55 = {"radius": rho * g * np.pi * (r**3 - r * d**2), "draft": -rho * g * np.pi * r**2 * d,
           "platform_mass": -g * zp, "platform_cg_z": -g * mp}
    out = {("c33", "radius"): 2.0 * rho * g * np.pi * r}
    for name, val in c55.items():
        out["c55_platform", name] = out["c55_system", name] = val
    out["c55_system", "turbine_mass"] = -g * turbine_zg * one
    out["c55_system", "turbine_cg_z"] = -g * turbine_mass * one
    return out


def margin_partials(*, mooring, radius, draft, pitch_static, pitch_rms, tension_static,
                    tension_rms, free_surface_rms, concrete_mass, concrete_height,
                    displacement_mass, pitch_sigma=K.DYNAMIC_PITCH_SIGMA,
                    static_pitch_classes=("slack",)) -> dict:
    """Partials of :func:`fowt_mdo.physics.criteria.smooth_margins` (its default limits):
    ``{(margin, input): (n,)}``, inputs named as its arguments (``tension_static_0`` for
    the windward line, ``_1`` the leeward; ``c55`` for ``c55_hydro``). Every margin is
    smooth (the pitch's two signs are two margins), so these are its derivatives, no sign
    function anywhere; the margins of ``|pitch|`` take those of their active side."""
    r, d, th = (np.asarray(v, float) for v in (radius, draft, pitch_static))
    lim_dyn, lim_stat = np.radians(K.MAX_DYNAMIC_PITCH_DEG), np.radians(K.MAX_STATIC_PITCH_DEG)
    bl, sf, ts = K.LINE_BREAKING_LOAD, K.LINE_SAFETY_FACTOR, K.TENSION_SIGMA
    fs = np.asarray(free_surface_rms, float)
    mc, md = np.asarray(concrete_mass, float), np.asarray(displacement_mass, float)
    one = np.ones_like(r)
    out = {("towing_stability", "c55"): one / K.TOWING_C55_MIN,
           ("operating_stability", "c55"): one / K.OPERATING_C55_MIN,
           ("operating_stability", "c55_mooring"): one / K.OPERATING_C55_MIN,
           ("concrete_mass", "concrete_mass"): 1.0 / md,
           ("concrete_mass", "displacement_mass"): -mc / md**2,
           ("ballast_height", "draft"): np.asarray(concrete_height, float) / d**2,
           ("ballast_height", "concrete_height"): -1.0 / d,
           ("volume_min", "volume"): one / K.VOLUME_MIN,
           ("volume_max", "volume"): -one / K.VOLUME_MAX}
    for side, sgn in (("up", 1.0), ("down", -1.0)):  # the margin of s = sgn * theta
        out[f"dynamic_pitch_{side}", "pitch_static"] = -sgn * one / lim_dyn
        out[f"dynamic_pitch_{side}", "pitch_rms"] = -pitch_sigma * one / lim_dyn
        out[f"slamming_{side}", "draft"] = (r * sgn * th + K.SLAMMING_SIGMA * fs) / d**2
        out[f"slamming_{side}", "radius"] = -sgn * th / d
        out[f"slamming_{side}", "pitch_static"] = -r * sgn / d
        out[f"slamming_{side}", "free_surface_rms"] = -K.SLAMMING_SIGMA * one / d
        if mooring in static_pitch_classes:
            out[f"static_pitch_{side}", "pitch_static"] = -sgn * one / lim_stat
    for j, side in enumerate(("windward", "leeward")):
        out[f"{side}_tension", f"tension_static_{j}"] = -sf * one / bl
        out[f"{side}_tension", f"tension_rms_{j}"] = -sf * ts * one / bl
        if mooring == "tlp":
            out[f"{side}_slack", f"tension_static_{j}"] = one / bl
            out[f"{side}_slack", f"tension_rms_{j}"] = -ts * one / bl
    return out
