"""The eight-line system as MoorPy builds it: an independent reference of :mod:`.system`.

:func:`build_system` puts one design's hull (a free body with linear hydrostatics) and all
eight lines into a MoorPy ``System``, with :mod:`.system`'s layout and :mod:`.lines`'s line
type; :func:`static_equilibrium_reference` solves its static offset with MoorPy's own
equilibrium solver. The model never calls them: they let a user (and the tests) check a
design's mooring forces, stiffness and offset against MoorPy's assembly and solver.

References
----------
[T]  C. Tracy, *Parametric Design of Floating Wind Turbines*, S.M. thesis, MIT, 2007,
     section 2.3.6 (statics, mooring stiffness).
[MP] M. Hall et al., MoorPy 1.3 (NREL): ``Body.getStiffnessA``, ``System.solveEquilibrium``.
"""

from __future__ import annotations

import logging

import numpy as np
from moorpy import Body, System

from fowt_mdo.constants import LINES_PER_GROUP, RHO_WATER, G
from fowt_mdo.physics.mooring.lines import line_type, quiet_moorpy
from fowt_mdo.physics.mooring.system import _AZ, _anchor_radius, _batch, layout

logger = logging.getLogger(__name__)

#: position tolerance of MoorPy's equilibrium solver in the reference solution [m]
REFERENCE_TOL = 1.0e-7


class _LinearHydrostaticBody(Body):
    """MoorPy Body with linear hydrostatics: ``F = f3 e_3 - C xi + F_ext`` plus the lines.

    ``f3`` is the net buoyancy minus weight (upward) and ``C`` the 6x6 hydrostatic + gravity
    restoring about the body reference point, in the same offset convention as MoorPy's
    ``r6``. MoorPy's own weight/buoyancy/waterplane terms are zero (m = v = AWP = 0).
    """

    def __init__(self, system, c_hydro, f3, external_force):
        super().__init__(system, len(system.bodyList) + 1, 0, np.zeros(6),
                         f6Ext=np.asarray(external_force, float))
        self.c_hydro = np.asarray(c_hydro, float)
        self.f3 = float(f3)

    def getForces(self, lines_only=False, all_DOFs=False):  # noqa: N802 (MoorPy API)
        f6 = super().getForces(lines_only=lines_only, all_DOFs=True)
        if not lines_only:
            f6 = f6 - self.c_hydro @ self.r6
            f6[2] += self.f3
        return f6 if all_DOFs else f6[self.DOFs]

    def getStiffnessA(self, lines_only=False, all_DOFs=False):  # noqa: N802 (MoorPy API)
        k6 = super().getStiffnessA(lines_only=lines_only, all_DOFs=True)
        if not lines_only:
            k6 = k6 + self.c_hydro
        return k6 if all_DOFs else k6[:, self.DOFs][self.DOFs, :]


def build_system(kind, *, radius, draft, depth, angle_deg, line_length, f3=0.0,
                 c_hydro=None, external_force=None) -> System:
    """MoorPy ``System`` of one design: a free linear-hydrostatic body and all eight lines.

    Scalars only. Anchors are fixed points on the seabed, fairleads points fixed to the body;
    every line is a separate MoorPy ``Line`` (two coincident lines per group).
    """
    lt = line_type(kind)["moorpy"]
    ms = System(depth=depth, rho=RHO_WATER, g=G)
    body = _LinearHydrostaticBody(ms, np.zeros((6, 6)) if c_hydro is None else c_hydro, f3,
                                  np.zeros(6) if external_force is None else external_force)
    ms.bodyList.append(body)
    fair, anchor = layout(radius, draft, depth,
                           _anchor_radius(kind, radius, draft, depth, angle_deg))
    for g in range(len(_AZ)):
        for _ in range(LINES_PER_GROUP):
            pa = ms.addPoint(1, anchor[g])
            pb = ms.addPoint(1, fair[g], body=body.number)
            ms.addLine(line_length, lt, pointA=pa.number, pointB=pb.number)
    ms.initialize()
    return ms


def static_equilibrium_reference(kind: str, *, radius, draft, depth, angle_deg, line_length,
                                 f3, c_hydro, external_force) -> np.ndarray:
    """Static offset by MoorPy's own equilibrium solver (independent reference, [T] 2.3.6).

    Solves ``F_moor(xi) + f3 e_3 - C xi + F_ext = 0`` for the six dofs of a free MoorPy body
    (``System.solveEquilibrium``, analytic system stiffness) carrying all eight lines.

    Parameters
    ----------
    kind, radius, draft, depth, angle_deg, line_length : as :func:`at_offset`
    f3 : (n,) net buoyancy minus weight, upward [N] (the zero-offset ``f3``)
    c_hydro : (n, 6, 6) or (6, 6) hydrostatic + gravity restoring [N/m, N m/rad]
    external_force : (n, 6) or (6,) constant force and moment about the reference point,
        e.g. ``(800e3, 0, 0, 0, 72e6, 0)`` for the rated thrust at 90 m [N, N m]

    Returns
    -------
    (n, 6) offsets ``(x, y, z, roll, pitch, yaw)`` [m, rad]; NaN rows where MoorPy failed
    (logged as warnings).
    """
    c_all = np.asarray(c_hydro, float).reshape(-1, 6, 6)
    f_all = np.asarray(external_force, float).reshape(-1, 6)
    rows = np.broadcast_shapes((c_all.shape[0],), (f_all.shape[0],))[0]
    b = _batch(rows, radius=radius, draft=draft, depth=depth, angle_deg=angle_deg,
               line_length=line_length, f3=f3)
    n = b["radius"].size
    c_all, f_all = np.broadcast_to(c_all, (n, 6, 6)), np.broadcast_to(f_all, (n, 6))
    out = np.full((n, 6), np.nan)
    for i in range(n):
        args = {key: float(val[i]) for key, val in b.items()}
        try:
            with quiet_moorpy():
                ms = build_system(kind, c_hydro=c_all[i], external_force=f_all[i], **args)
                ms.solveEquilibrium(tol=REFERENCE_TOL, maxIter=500)
            out[i] = ms.bodyList[0].r6
        except Exception as err:  # noqa: BLE001 - MoorPy raises bare Exceptions
            logger.warning("MoorPy equilibrium failed for design %d (%s): %s", i, kind, err)
    return out
