"""Steady offset under rotor thrust: the nonlinear static equilibrium (Tracy 2007, 2.3.6).

Unknowns: surge x, heave z and pitch theta of the centre of the waterplane (sway, roll, yaw
stay zero by symmetry). Residual, the net steady force on the hull::

    R(xi) = F_moor(xi) + F3 e_3 - C_hs xi + F_wind

``F_moor`` is the nonlinear mooring force at the offset (:mod:`.mooring`), ``F3 e_3`` the net
buoyancy minus weight (equal to the downward mooring force at zero offset by the ballast
balance, so ``R(0) = F_wind``), ``C_hs`` the linear hydrostatic + gravity restoring, and
``F_wind = (T, 0, T z_hub)`` the thrust and its moment about the waterline. The Jacobian is
``dR/dxi = -(K_moor(xi) + C_hs)`` with the mooring stiffness taken *at the offset*.
"""

from __future__ import annotations

import numpy as np

from fowt_mdo.constants import HEAVE, PITCH, SURGE

#: the three dofs of the static problem, as indices into 6-vectors
STATIC_DOFS = (SURGE, HEAVE, PITCH)
#: residual tolerance relative to the thrust for an equilibrium to count as found
RESIDUAL_RTOL = 1e-6


def offset6(surge, heave, pitch) -> np.ndarray:
    """Six-dof offsets (n, 6) from surge, heave [m] and pitch [rad]."""
    surge = np.atleast_1d(np.asarray(surge, float))
    out = np.zeros(surge.shape + (6,))
    out[:, SURGE], out[:, HEAVE], out[:, PITCH] = surge, heave, pitch
    return out


def external_force(thrust, moment, n) -> np.ndarray:
    """Thrust and its moment about the waterline as (n, 3) in (surge, heave, pitch)."""
    f = np.zeros((n, 3))
    f[:, 0], f[:, 2] = thrust, moment
    return f


def residual(*, offset, mooring_force, f3, c_hydro, thrust, moment) -> np.ndarray:
    """Net steady force (n, 3) in surge [N], heave [N] and pitch [N m]."""
    idx = list(STATIC_DOFS)
    xi = np.asarray(offset, float)
    r = np.asarray(mooring_force, float)[:, idx].copy()
    r[:, 1] += f3
    r -= np.einsum("nij,nj->ni", np.asarray(c_hydro)[:, idx][:, :, idx], xi[:, idx])
    return r + external_force(thrust, moment, xi.shape[0])


def jacobian(*, mooring_stiffness, c_hydro) -> np.ndarray:
    """dR/dxi, (n, 3, 3), with the mooring stiffness at the offset."""
    idx = list(STATIC_DOFS)
    k = np.asarray(mooring_stiffness) + np.asarray(c_hydro)
    return -k[:, idx][:, :, idx]


def linear_guess(*, stiffness0, c_hydro, thrust, moment) -> np.ndarray:
    """Linear estimate of the offset (n, 3) from the zero-offset stiffness."""
    jac = jacobian(mooring_stiffness=stiffness0, c_hydro=c_hydro)
    n = jac.shape[0]
    rhs = external_force(thrust, moment, n)
    out = np.zeros((n, 3))
    det = np.linalg.det(jac)
    ok = np.isfinite(det) & (np.abs(det) > 0)
    out[ok] = -np.linalg.solve(jac[ok], rhs[ok][..., None])[..., 0]
    return out


def converged(res, *, thrust, moment, rtol=RESIDUAL_RTOL) -> np.ndarray:
    """True where the force and moment residuals are below ``rtol`` x thrust and moment."""
    scale = np.array([thrust, thrust, moment])
    return np.all(np.isfinite(res) & (np.abs(res) <= rtol * scale), axis=1)
