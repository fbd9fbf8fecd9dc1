"""Rigid-body mass matrices about a reference point, batched over a leading axis.

The 6x6 mass matrix of a body of mass ``m``, centre of gravity ``r_g`` and inertia tensor
``I_g`` about its centre of gravity, about the origin (Fossen, *Handbook of Marine Craft
Hydrodynamics and Motion Control*, 2011, eq. 3.44)::

    M = [[ m 1,      -m S(r_g)             ],
         [ m S(r_g),  I_g - m S(r_g) S(r_g) ]]

with ``S(r) v = r x v``. For ``r_g = (0, 0, z_g)`` this gives ``M15 = m z_g``, ``M24 = -m z_g``
and ``M55 = I_g,yy + m z_g^2`` (the parallel-axis term).

Rotations by the Euler angles (roll, pitch, yaw) as MoorPy orders them,
``R = Rz(yaw) Ry(pitch) Rx(roll)``, and the map ``E`` from the angles' rates to the angular
velocity in global axes.
"""

from __future__ import annotations

import numpy as np


def skew(r: np.ndarray) -> np.ndarray:
    """Skew-symmetric cross-product matrices, shape (..., 3, 3), of vectors r (..., 3)."""
    r = np.asarray(r, float)
    s = np.zeros(r.shape[:-1] + (3, 3))
    s[..., 0, 1], s[..., 0, 2] = -r[..., 2], r[..., 1]
    s[..., 1, 0], s[..., 1, 2] = r[..., 2], -r[..., 0]
    s[..., 2, 0], s[..., 2, 1] = -r[..., 1], r[..., 0]
    return s


def mass_matrix(*, mass, cg, inertia_cg) -> np.ndarray:
    """6x6 rigid-body mass matrices about the origin.

    Parameters
    ----------
    mass : (...,) kg
    cg : (..., 3) centre of gravity [m]
    inertia_cg : (..., 3, 3) inertia tensor about the centre of gravity [kg m^2]
    """
    m = np.asarray(mass, float)
    s = skew(cg)
    out = np.zeros(m.shape + (6, 6))
    out[..., :3, :3] = m[..., None, None] * np.eye(3)
    out[..., :3, 3:] = -m[..., None, None] * s
    out[..., 3:, :3] = m[..., None, None] * s
    out[..., 3:, 3:] = np.asarray(inertia_cg, float) - m[..., None, None] * (s @ s)
    return out


def diag_inertia(ixx, iyy, izz) -> np.ndarray:
    """Diagonal inertia tensors, shape (..., 3, 3)."""
    ixx, iyy, izz = np.broadcast_arrays(*(np.asarray(v, float) for v in (ixx, iyy, izz)))
    out = np.zeros(ixx.shape + (3, 3))
    out[..., 0, 0], out[..., 1, 1], out[..., 2, 2] = ixx, iyy, izz
    return out


def combine(parts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Total mass, centre of gravity and 6x6 mass matrix of parts ``(mass, cg, inertia_cg)``."""
    mats = [mass_matrix(mass=m, cg=c, inertia_cg=i) for m, c, i in parts]
    total = sum(mats)
    m = total[..., 0, 0]
    # centre of gravity from the coupling block: M26 = m xg, M16 = -m yg, M15 = m zg
    with np.errstate(divide="ignore", invalid="ignore"):
        cg = np.stack([total[..., 1, 5], -total[..., 0, 5], total[..., 0, 4]], axis=-1)
        cg = cg / np.where(m == 0.0, np.nan, m)[..., None]
    return m, cg, total


def rotation_matrix(roll, pitch, yaw):
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` (``moorpy.helpers.rotationMatrix``), (..., 3, 3)."""
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    out = np.empty(np.shape(cr * cp * cy) + (3, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 0, 2] = cy * cp, cy * sp * sr - cr * sy, sy * sr + cy * cr * sp
    out[..., 1, 0], out[..., 1, 1], out[..., 1, 2] = cp * sy, cy * cr + sy * sp * sr, cr * sy * sp - cy * sr
    out[..., 2, 0], out[..., 2, 1], out[..., 2, 2] = -sp, cp * sr, cp * cr
    return out


def euler_rate_matrix(roll, pitch, yaw):
    """``E``: angular velocity (global) = E @ d(roll, pitch, yaw)/dt for Rz(yaw)Ry(pitch)Rx(roll).

    Broadcasts: scalars give (3, 3), (n,) angles (n, 3, 3); ``roll`` does not enter.
    """
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    out = np.zeros(np.shape(cy * cp * np.asarray(roll, float)) + (3, 3))
    out[..., 0, 0], out[..., 0, 1] = cy * cp, -sy
    out[..., 1, 0], out[..., 1, 1] = sy * cp, cy
    out[..., 2, 0], out[..., 2, 2] = -sp, 1.0
    return out
