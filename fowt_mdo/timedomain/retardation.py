"""Radiation memory of the Cummins equation: A(inf), the retardation kernel and its state space.

Cummins (1962) writes the radiation force of a body moving with velocity ``v(t)`` as
``-A_inf a(t) - int_0^t K(t - tau) v(tau) dtau``; Ogilvie (1964) relates the kernel to the
frequency-domain coefficients::

    K(t) = (2/pi) int_0^inf B(w) cos(w t) dw,
    A(w) = A_inf - (1/w) int_0^inf K(t) sin(w t) dt,
    K(iw) = int_0^inf K(t) e^{-iwt} dt = B(w) + i w (A(w) - A_inf).

Here, for the head-sea block (surge, heave, pitch; sway, roll and yaw are not excited by
head seas and are left out):

- ``A_inf`` (:func:`added_mass_at_infinity`): the cylinder solver at two high frequencies
  (:data:`INF_OMEGA`) extrapolated with its ``A(w) = A_inf - K(0)/w^2`` tail (the leading
  term of Ogilvie's relation, integrated by parts); the next pair (:data:`INF_CHECK_OMEGA`)
  gives the same value to ~1e-6 (the convergence is shown by :func:`ogilvie_added_mass`
  and tested);
- the kernel (:func:`kernel`) by the trapezoidal rule on the fit grid, which reaches
  :data:`FIT_OMEGA_MAX`, where ``B`` has fallen below 1e-3 of its peak (surge and pitch
  ``B ~ w^-3``, heave exponentially); the tail beyond it is left out and bounded by
  ``int_{Wmax}^inf B dw <= B(Wmax) Wmax / 2``;
- the state-space form (:func:`fit_state_space`): each entry ``K_ij(iw)`` fitted by vector
  fitting (Gustavsen & Semlyen 1999), strictly proper, poles forced stable; the order is
  raised until the fit is within :data:`FIT_TOL` of the entry's peak. The states integrate
  with the motions (:mod:`.simulate`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from fowt_mdo.physics import dynamics
from fowt_mdo.physics.hydrodynamics import batch_coefficients
from fowt_mdo.physics.response import HEAD, block

logger = logging.getLogger(__name__)

#: pairs of high frequencies [rad/s] for A_inf (extrapolation) and its convergence check
INF_OMEGA = (20.0, 40.0)
INF_CHECK_OMEGA = (40.0, 80.0)
#: the fit grid [rad/s]: dense below the spectra's band end, geometric above it
FIT_OMEGA_MIN = 0.01
FIT_OMEGA_BAND = 4.0
FIT_OMEGA_MAX = 25.0
FIT_POINTS_BAND = 400
FIT_POINTS_TAIL = 60
#: head-sea entries (i, j) of the 3 x 3 block with memory: surge, surge-pitch, heave, pitch
ENTRIES = ((0, 0), (0, 2), (2, 0), (1, 1), (2, 2))
#: vector fitting: relative tolerance of the fit (max error / max |K_ij|), pole pairs tried,
#: pole relocation iterations
FIT_TOL = 2.0e-3
MIN_PAIRS, MAX_PAIRS = 2, 12
VF_ITERATIONS = 12
#: kernel time grid [s]
KERNEL_DT = 0.05
KERNEL_DURATION = 120.0
#: frequency step [rad/s] of the kernel's quadrature
KERNEL_DOMEGA = 0.005


def fit_grid() -> np.ndarray:
    """Frequencies [rad/s] of the fit: :data:`FIT_POINTS_BAND` uniform up to the band end,
    :data:`FIT_POINTS_TAIL` geometric above it to :data:`FIT_OMEGA_MAX`."""
    band = np.linspace(FIT_OMEGA_MIN, FIT_OMEGA_BAND, FIT_POINTS_BAND)
    tail = np.geomspace(FIT_OMEGA_BAND, FIT_OMEGA_MAX, FIT_POINTS_TAIL + 1)[1:]
    return np.concatenate([band, tail])


def _solve(radius, draft, depth, omega):
    a, b, x = batch_coefficients([radius], [draft], [depth], np.asarray(omega, float))
    if not np.isfinite(a).all():
        raise ValueError(f"hull radius {radius:g} m, draft {draft:g} m, depth {depth:g} m: "
                         "the cylinder solver returned no coefficients")
    return block(a[0]), block(b[0]), x[0][:, list(HEAD)]


def _extrapolate(omega_pair, a_pair):
    """``A_inf`` from ``A(w) = A_inf - c/w^2`` at two frequencies."""
    w1, w2 = omega_pair
    return (w2**2 * a_pair[1] - w1**2 * a_pair[0]) / (w2**2 - w1**2)


def added_mass_at_infinity(radius, draft, depth, omega_pair=INF_OMEGA) -> np.ndarray:
    """Head-sea added mass at infinite frequency (3, 3) [kg, kg m, kg m^2] (module docstring)."""
    a, _, _ = _solve(radius, draft, depth, omega_pair)
    return _extrapolate(omega_pair, a)


def kernel(omega, damping, t):
    """Retardation kernel ``K(t) = (2/pi) int B(w) cos(w t) dw`` (n_t, 3, 3) from ``damping``
    (n_w, 3, 3) on ``omega`` (n_w,): ``B`` resampled (cubic) onto a uniform grid of step
    :data:`KERNEL_DOMEGA` from 0 (where it is 0) to ``omega[-1]``, so that ``cos(w t)`` is
    resolved to ``t = pi / KERNEL_DOMEGA``; trapezoidal rule."""
    t = np.asarray(t, float)
    if t.max() > 0.5 * np.pi / KERNEL_DOMEGA:
        raise ValueError(f"kernel: t up to {t.max():g} s exceeds the resolved "
                         f"{0.5 * np.pi / KERNEL_DOMEGA:g} s")
    w0 = np.concatenate([[0.0], np.asarray(omega, float)])
    b0 = np.concatenate([np.zeros((1, 3, 3)), np.asarray(damping, float)])
    w = np.linspace(0.0, w0[-1], int(round(w0[-1] / KERNEL_DOMEGA)) + 1)
    b = CubicSpline(w0, b0, axis=0)(w)
    weights = np.full(w.size, w[1] - w[0])
    weights[[0, -1]] *= 0.5
    c = np.cos(np.outer(t, w)) * weights
    return (2.0 / np.pi) * np.einsum("tw,wij->tij", c, b)


def ogilvie_added_mass(omega, kern, t):
    """``A_inf`` (n_w, 3, 3) by Ogilvie's relation ``A(w) + (1/w) int K sin(w t) dt`` minus
    ``A(w)``, i.e. the memory term alone: add ``A(w)`` to get each frequency's estimate."""
    t = np.asarray(t, float)
    weights = np.full(t.size, t[1] - t[0])
    weights[[0, -1]] *= 0.5
    s = np.sin(np.outer(np.asarray(omega, float), t)) * weights
    return np.einsum("wt,tij->wij", s, kern) / np.asarray(omega, float)[:, None, None]


# ------------------------------------------------------------------ vector fitting (SISO)

def _basis(s, real, cplx):
    """Partial-fraction basis (K, n_states) of real poles and complex pairs (Im > 0)."""
    cols = [1.0 / (s - a) for a in real]
    for a in cplx:
        p, q = 1.0 / (s - a), 1.0 / (s - np.conj(a))
        cols += [p + q, 1j * (p - q)]
    return np.stack(cols, axis=1)


def _realisation(real, cplx):
    """Block-diagonal ``A`` and input ``b`` of the basis (``phi = (sI - A)^-1 b``)."""
    n = len(real) + 2 * len(cplx)
    a_mat, b_vec = np.zeros((n, n)), np.zeros(n)
    for i, a in enumerate(real):
        a_mat[i, i], b_vec[i] = a.real, 1.0
    for k, a in enumerate(cplx):
        i = len(real) + 2 * k
        a_mat[i:i + 2, i:i + 2] = [[a.real, a.imag], [-a.imag, a.real]]
        b_vec[i] = 2.0
    return a_mat, b_vec


def _split(poles):
    poles = np.where(poles.real > 0, -np.conj(poles), poles)      # flip unstable poles
    real = [p for p in poles if abs(p.imag) <= 1e-9 * max(abs(p), 1e-30)]
    cplx = [p for p in poles if p.imag > 1e-9 * max(abs(p), 1e-30)]
    return real, cplx


def _stacked(m):
    return np.concatenate([m.real, m.imag], axis=0)


def vector_fit(omega, values, n_pairs, iterations=VF_ITERATIONS):
    """Strictly proper rational fit of ``values`` (K,) complex at ``s = i omega``.

    Returns ``(A, b, c)`` of the real state space ``c (sI - A)^-1 b`` and the relative
    error ``max |fit - values| / max |values|``.
    """
    s = 1j * np.asarray(omega, float)
    f = np.asarray(values, complex)
    scale = np.abs(f).max()
    if not scale > 0:
        raise ValueError("vector_fit: the values to fit are all zero")
    f = f / scale
    beta = np.geomspace(omega[0] * 2.0, omega[-1] / 2.0, n_pairs)
    real, cplx = [], list(-beta / 100.0 + 1j * beta)
    for _ in range(iterations):
        phi = _basis(s, real, cplx)
        lhs = _stacked(np.concatenate([phi, -f[:, None] * phi], axis=1))
        sol = np.linalg.lstsq(lhs, _stacked(f), rcond=None)[0]
        sigma = sol[phi.shape[1]:]
        a_mat, b_vec = _realisation(real, cplx)
        real, cplx = _split(np.linalg.eigvals(a_mat - np.outer(b_vec, sigma)))
    phi = _basis(s, real, cplx)
    c = np.linalg.lstsq(_stacked(phi), _stacked(f), rcond=None)[0]
    a_mat, b_vec = _realisation(real, cplx)
    err = np.abs(phi @ c - f).max()
    return a_mat, b_vec, c * scale, float(err)


@dataclass(frozen=True)
class Radiation:
    """The radiation memory in state space: ``z' = A z + B v``, force ``-C z`` (3,).

    ``A`` is block diagonal (1 x 1 and 2 x 2 blocks), stored as its three diagonals
    ``diag`` (n,), ``upper`` and ``lower`` (n - 1,); ``inp`` (n,) the velocity each state
    is driven by with gain ``gain`` (n,); ``out`` (n,) the force each state feeds with
    gain ``coef`` (n,). ``a_inf`` (3, 3) and the fit's relative errors ``errors`` per entry.
    """

    diag: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    inp: np.ndarray
    gain: np.ndarray
    out: np.ndarray
    coef: np.ndarray
    a_inf: np.ndarray
    errors: dict

    def matrices(self):
        """Dense ``A`` (n, n), input ``B`` (n, 3) and output ``C`` (3, n) of the state space."""
        n = self.diag.size
        a = np.diag(self.diag) + np.diag(self.upper, 1) + np.diag(self.lower, -1)
        b, c = np.zeros((n, 3)), np.zeros((3, n))
        b[np.arange(n), self.inp] = self.gain
        c[self.out, np.arange(n)] = self.coef
        return a, b, c

    def transfer(self, omega) -> np.ndarray:
        """``K(iw) = C (iw I - A)^-1 B`` (n_w, 3, 3) of the state space."""
        w = np.asarray(omega, float)
        a, b, c = self.matrices()
        res = np.linalg.solve(1j * w[:, None, None] * np.eye(a.shape[0]) - a,
                              np.broadcast_to(b, (w.size,) + b.shape))
        return np.einsum("in,wnj->wij", c, res)

    @property
    def fastest_pole(self) -> float:
        """Largest modulus of the poles [rad/s] (the integrator's step must resolve it)."""
        a = self.matrices()[0]
        return float(np.abs(np.linalg.eigvals(a)).max()) if a.size else 0.0


def fit_state_space(omega, added_mass, damping, a_inf, tol=FIT_TOL) -> Radiation:
    """State-space fit of ``K(iw) = B + i w (A - A_inf)`` of each entry in :data:`ENTRIES`
    (module docstring), order raised from :data:`MIN_PAIRS` to :data:`MAX_PAIRS` pole pairs
    until within ``tol``; the best fit is kept (and logged) when none reaches it."""
    w = np.asarray(omega, float)
    kw = np.asarray(damping, float) + 1j * w[:, None, None] * (np.asarray(added_mass) - a_inf)
    parts, errors = [], {}
    for i, j in ENTRIES:
        best = None
        for pairs in range(MIN_PAIRS, MAX_PAIRS + 1):
            fit = vector_fit(w, kw[:, i, j], pairs)
            if best is None or fit[3] < best[3]:
                best = fit
            if fit[3] <= tol:
                break
        if best[3] > tol:
            logger.info("retardation fit of entry %s: %.2e of its peak (tolerance %.1e)",
                        (i, j), best[3], tol)
        parts.append((i, j, best))
        errors[(i, j)] = best[3]
    diag, upper, lower, inp, gain, out, coef = ([] for _ in range(7))
    for i, j, (a_mat, b_vec, c, _) in parts:
        n = a_mat.shape[0]
        diag += list(np.diag(a_mat))
        upper += list(np.diag(a_mat, 1)) + [0.0]
        lower += list(np.diag(a_mat, -1)) + [0.0]
        inp += [j] * n
        gain += list(b_vec)
        out += [i] * n
        coef += list(c)
    return Radiation(np.array(diag), np.array(upper[:-1]), np.array(lower[:-1]),
                     np.array(inp, np.int64), np.array(gain), np.array(out, np.int64),
                     np.array(coef), np.asarray(a_inf, float), errors)


@dataclass(frozen=True)
class Hydrodynamics:
    """What the time domain takes of the cylinder solver for one hull: the fit grid, its
    head-sea ``A``, ``B`` (n_w, 3, 3) and ``X`` (n_w, 3), ``A_inf`` and the state space."""

    omega: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    excitation: np.ndarray
    radiation: Radiation


def hull_hydrodynamics(radius, draft, depth) -> Hydrodynamics:
    """Solve the hull on :func:`fit_grid`, find ``A_inf`` and fit the memory (module docstring)."""
    w = fit_grid()
    a, b, x = _solve(radius, draft, depth, w)
    a_inf = added_mass_at_infinity(radius, draft, depth)
    return Hydrodynamics(w, a, b, x, fit_state_space(w, a, b, a_inf))


def impedance(omega, *, mass, added_mass, damping, stiffness):
    """``-w^2 (M + A) + i w B + C`` (n_w, 3, 3) of one design by
    :func:`fowt_mdo.physics.dynamics.impedance`; ``added_mass``, ``damping`` (n_w, 3, 3) or
    (3, 3), ``mass``, ``stiffness`` (3, 3)."""
    w = np.asarray(omega, float)

    def rows(v):
        return np.broadcast_to(np.asarray(v, float), (1, w.size, 3, 3))

    return dynamics.impedance(w, mass=np.asarray(mass, float)[None], added_mass=rows(added_mass),
                              damping=rows(damping), stiffness=np.asarray(stiffness, float)[None])[0]


def impedance_error(omega, hydro: Hydrodynamics, *, mass, stiffness, extra_damping):
    """Relative error (n_w,) of the impedance rebuilt from the state space against the
    frequency domain's, ``|Z_ss - Z_fd|_F / |Z_fd|_F`` with pitch scaled by the radius of
    gyration ``sqrt(M55 / M11)`` (so the three rows weigh alike), at ``omega`` within the
    fit grid (``A``, ``B`` interpolated linearly on it)."""
    w = np.asarray(omega, float)
    if w.min() < hydro.omega[0] or w.max() > hydro.omega[-1]:
        raise ValueError(f"omega must lie within the fit grid [{hydro.omega[0]:g}, "
                         f"{hydro.omega[-1]:g}] rad/s")

    def interp(values):
        flat = values.reshape(values.shape[0], -1)
        return np.stack([np.interp(w, hydro.omega, c) for c in flat.T], 1).reshape(w.shape + (3, 3))

    a, b = interp(hydro.added_mass), interp(hydro.damping)
    z_fd = impedance(w, mass=mass, added_mass=a, damping=b + extra_damping, stiffness=stiffness)
    k_ss = hydro.radiation.transfer(w)
    z_ss = (impedance(w, mass=mass, added_mass=hydro.radiation.a_inf, damping=extra_damping,
                      stiffness=stiffness) + 1j * w[:, None, None] * k_ss)
    gyr = np.sqrt(mass[2, 2] / mass[0, 0])
    scale = np.diag([1.0, 1.0, 1.0 / gyr])
    d = np.linalg.norm(scale @ (z_ss - z_fd) @ scale, axis=(1, 2))
    return d / np.linalg.norm(scale @ z_fd @ scale, axis=(1, 2))
