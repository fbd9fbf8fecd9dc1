"""Viscous drag on the hull: Morison's quadratic drag, stochastically linearised (Borgman).

Morison's drag per unit length of the side, ``dF = 1/2 rho Cd D |u_r| u_r dz``, with ``u_r``
the horizontal velocity of the water relative to the hull, and on the keel disc
``F = 1/2 rho Cd_keel pi r^2 |w_r| w_r`` with the vertical one. For a Gaussian ``u_r`` of
standard deviation ``sigma`` the linear force with the least mean square error is
``1/2 rho Cd D sqrt(8/pi) sigma u_r`` (Borgman 1967; DNV-RP-C205 section 7.2), so the drag
becomes, per strip, a damping ``c = 1/2 rho Cd D sqrt(8/pi) sigma`` on the hull's velocity
and an exciting force ``c u`` of the undisturbed wave's velocity ``u``. The sigmas depend on
the response, which depends on the damping: :func:`fowt_mdo.physics.response.head_sea_response`
iterates the two to a fixed point for each design and sea state.

Geometry and kinematics (head seas, the axis x = 0 of the hull, z up, per unit wave
amplitude, ``Re[. e^{i w t}]`` with the crest at x = 0):

- side: Gauss-Legendre strips on ``-d <= z <= 0`` (:data:`SIDE_NODES`), each strip's
  relative velocity ``u(z) - i w (xi1 + z xi5)`` (pitch about +y through the waterplane
  centre moves a point at height z by ``z xi5`` along x); its force ``dF`` gives surge and,
  with lever arm z, pitch: ``B11 += c``, ``B15 = B51 += c z``, ``B55 += c z^2``;
- keel: the disc's mean vertical velocity ``w(-d) - i w xi3``, heave only (the pitch part
  ``-x xi5`` averages out over the disc and its quadratic drag moment is left out);
- undisturbed wave velocities ``u = w cosh k(z+h) / sinh k h``,
  ``w_z = i w sinh k(z+h) / sinh k h``, written with decaying exponentials only.

Drag coefficients are study inputs; the defaults (:data:`fowt_mdo.constants.DRAG_CD_SIDE`,
:data:`fowt_mdo.constants.DRAG_CD_KEEL`) are those of the RAFT comparison, with their source
there. Drag on the tower and in the wind is left out.
"""

from __future__ import annotations

import numba
import numpy as np

from fowt_mdo.constants import RHO_WATER

#: Gauss-Legendre nodes along the draft (the wave velocity decays like exp(k z): eight
#: nodes integrate it to 1e-8 for k d < 6, 1 % at k d = 40, where it is gone in 2 m; tested)
SIDE_NODES = 8
#: Borgman's factor E[|u| u^2] / (sigma E[u^2]) for a Gaussian u
BORGMAN = np.sqrt(8.0 / np.pi)


def side_strips(draft, n_nodes: int = SIDE_NODES):
    """Heights ``z`` (n, q) [m] and lengths (n, q) [m] of the Gauss-Legendre strips on [-d, 0]."""
    x, wq = np.polynomial.legendre.leggauss(n_nodes)
    d = np.asarray(draft, float)[:, None]
    return -0.5 * d * (1.0 - x[None, :]), 0.5 * d * wq[None, :]


def wave_velocities(omega, k, depth, z, draft):
    """Undisturbed horizontal velocity at the strips (n, N, q) and vertical velocity at the
    keel (n, N), per unit wave amplitude; ``omega``, ``k`` (n, N), ``depth``, ``draft`` (n,)."""
    h = np.asarray(depth, float)[:, None]
    w, kk = np.asarray(omega, float), np.asarray(k, float)
    den = 1.0 - np.exp(-2.0 * kk * h)                                      # (n, N)

    def ratio(zz, sign):   # cosh (+) or sinh (-) of k(z + h) over sinh(k h), z <= 0
        return (np.exp(kk[..., None] * zz) + sign * np.exp(-kk[..., None] * (zz + 2.0 * h[..., None])))

    u = w[..., None] * ratio(z[:, None, :], 1.0) / den[..., None]
    keel = -np.asarray(draft, float)[:, None, None]
    wz = 1j * w * ratio(keel, -1.0)[..., 0] / den
    return u, wz


@numba.njit(cache=True, nogil=True)
def _sigmas_kernel(omega, weighted, xi, u, wz, z, side, keel):
    """Integrals of |relative velocity|^2 S over each row's grid (``weighted`` = weights x S)."""
    n, nf = omega.shape
    nq = z.shape[1]
    for r in range(n):
        for f in range(nf):
            weight = weighted[r, f]
            iw = 1j * omega[r, f]
            for q in range(nq):
                ur = u[r, f, q] - iw * (xi[r, f, 0] + z[r, q] * xi[r, f, 2])
                side[r, q] += (ur.real * ur.real + ur.imag * ur.imag) * weight
            wr = wz[r, f] - iw * xi[r, f, 1]
            keel[r] += (wr.real * wr.real + wr.imag * wr.imag) * weight


def relative_sigmas(omega, weighted, xi, u, wz, z):
    """Standard deviations of the relative velocities: side strips (n, q), keel (n,).

    ``xi`` (n, N, 3) complex RAOs of surge, heave, pitch; ``u`` (n, N, q), ``wz`` (n, N)
    wave velocities on the rows' grids ``omega`` (n, N); ``weighted`` (n, N) the quadrature
    weights of the grids times the spectrum (the same quadrature as every RMS value).
    """
    side = np.zeros(z.shape)
    keel = np.zeros(z.shape[0])
    c = np.ascontiguousarray
    _sigmas_kernel(c(omega, float), c(weighted, float), c(xi, complex), c(u, complex),
                   c(wz, complex), c(z, float), side, keel)
    return np.sqrt(side), np.sqrt(keel)


def linear_coefficients(sigma_side, sigma_keel, *, radius, cd_side, cd_keel, rho=RHO_WATER):
    """Equivalent linear drag per unit length of the side (n, q) [N s/m^2] and of the keel
    (n,) [N s/m]: ``1/2 rho Cd (D or pi r^2) sqrt(8/pi) sigma``."""
    r = np.asarray(radius, float)
    side = 0.5 * rho * np.asarray(cd_side, float)[..., None] * (2.0 * r[:, None]) * BORGMAN * sigma_side
    keel = 0.5 * rho * np.asarray(cd_keel, float) * np.pi * r**2 * BORGMAN * sigma_keel
    return side, keel


def drag_terms(c_side, c_keel, z, length, u, wz):
    """Damping (n, 3, 3) in surge, heave, pitch and exciting force (n, N, 3) of the
    linearised drag (module docstring)."""
    cl = c_side * length                                                   # (n, q)
    n = cl.shape[0]
    b = np.zeros((n, 3, 3))
    b[:, 0, 0] = cl.sum(1)
    b[:, 0, 2] = b[:, 2, 0] = (cl * z).sum(1)
    b[:, 2, 2] = (cl * z * z).sum(1)
    b[:, 1, 1] = c_keel
    x = np.empty(u.shape[:2] + (3,), complex)
    x[..., 0] = (u * cl[:, None, :]).sum(-1)
    x[..., 1] = c_keel[:, None] * wz
    x[..., 2] = (u * (cl * z)[:, None, :]).sum(-1)
    return b, x
