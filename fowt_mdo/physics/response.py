"""Best-estimate head-sea response: coupled modes, a grid that resolves them, linearised drag.

For waves and wind along +x the hull's symmetry about the x-z plane decouples surge, heave
and pitch (:data:`HEAD`) from sway, roll and yaw (no mass, added mass, damping, restoring
or mooring stiffness couples the two groups, and the wave excites only the first), so the
equations of motion are the 3 x 3 system of those three modes (:func:`solve3`, Cramer's rule
on every frequency at once). Per design and sea state (:func:`head_sea_response`):

1. coupled natural frequencies (:mod:`.modes`): the eigenvalues of
   ``C v = w^2 (M + A(w)) v``, each mode with the added mass at its own frequency;
2. a first linearisation of the hull's viscous drag (:mod:`.drag`) on the uniform base grid
   (a fixed number of steps, so that it is a smooth function of the design), which gives
   each mode's damping ``gamma_j = v^T B v / (2 v^T (M + A) v)``: radiation, rotor and drag;
3. the resolved grid of the design (:func:`.spectral_grid.resolved_grid`) with the
   coefficients interpolated onto it;
4. the drag linearisation iterated to its fixed point on that grid (Anderson mixing of the
   relative-velocity sigmas), to :data:`DRAG_TOL` relative; rows that do not converge in
   :data:`DRAG_MAX_ITER` steps are flagged, never accepted silently.
"""

from __future__ import annotations

import logging

import numba
import numpy as np

from fowt_mdo.constants import HEAVE, PITCH, SURGE
from fowt_mdo.physics import drag, modes, spectral_grid, waves

logger = logging.getLogger(__name__)

#: the head-sea modes, in the order of every 3-vector and 3 x 3 block here
HEAD = (SURGE, HEAVE, PITCH)
#: relative change of the drag sigmas at which the linearisation has converged: tight
#: enough that finite differences of the figures of merit (steps ~1e-6) stay smooth
DRAG_TOL = 1e-10
DRAG_MAX_ITER = 60
#: fixed-point steps of the first linearisation, on the base grid (step 2)
PRELIMINARY_STEPS = 4
#: Anderson mixing: history length and damping of the plain step
ANDERSON_DEPTH = 3
ANDERSON_BETA = 0.5


def block(matrix):
    """The head-sea 3 x 3 block of (..., 6, 6) matrices."""
    idx = np.asarray(HEAD)
    return matrix[..., idx[:, None], idx[None, :]]


@numba.njit(cache=True, nogil=True)
def _solve3_one(z, y0, y1, y2):
    """``z x = y`` of one complex 3 x 3 system by Cramer's rule; ``ok`` False where ``z`` is
    singular or the solution not finite (then x = 0)."""
    c0 = z[1, 1] * z[2, 2] - z[1, 2] * z[2, 1]
    c1 = z[1, 2] * z[2, 0] - z[1, 0] * z[2, 2]
    c2 = z[1, 0] * z[2, 1] - z[1, 1] * z[2, 0]
    det = z[0, 0] * c0 + z[0, 1] * c1 + z[0, 2] * c2
    zero = 0.0 + 0.0j
    if det == 0:
        return zero, zero, zero, False
    x0 = (c0 * y0 + (z[0, 2] * z[2, 1] - z[0, 1] * z[2, 2]) * y1
          + (z[0, 1] * z[1, 2] - z[0, 2] * z[1, 1]) * y2) / det
    x1 = (c1 * y0 + (z[0, 0] * z[2, 2] - z[0, 2] * z[2, 0]) * y1
          + (z[0, 2] * z[1, 0] - z[0, 0] * z[1, 2]) * y2) / det
    x2 = (c2 * y0 + (z[0, 1] * z[2, 0] - z[0, 0] * z[2, 1]) * y1
          + (z[0, 0] * z[1, 1] - z[0, 1] * z[1, 0]) * y2) / det
    ok = (np.isfinite(x0.real) and np.isfinite(x0.imag) and np.isfinite(x1.real)
          and np.isfinite(x1.imag) and np.isfinite(x2.real) and np.isfinite(x2.imag))
    if not ok:
        return zero, zero, zero, False
    return x0, x1, x2, True


@numba.njit(cache=True, nogil=True)
def _solve3_kernel(z0, w, b, rhs, x, bad):
    """``(z0 + i w b) x = rhs`` by Cramer's rule for every row and frequency."""
    n, nf = w.shape
    for r in range(n):
        for f in range(nf):
            z = z0[r, f] + 1j * w[r, f] * b[r]
            x0, x1, x2, ok = _solve3_one(z, rhs[r, f, 0], rhs[r, f, 1], rhs[r, f, 2])
            bad[r, f] = not ok
            x[r, f, 0], x[r, f, 1], x[r, f, 2] = x0, x1, x2


@numba.njit(cache=True, nogil=True)
def _drag_step_kernel(rows, z0, w, weighted, force, u, wz, zq, cl, c_keel, side, keel):
    """One step of the drag fixed point for the rows ``rows``, fused (no (n, N, q)
    temporaries): the linearised drag's damping and force (:func:`.drag.drag_terms`) from
    the strips' coefficients ``cl`` (m, q) (``c_side x length``) and ``c_keel`` (m,), the
    RAOs (:func:`_solve3_one`) and the integrals of the squared relative velocities
    (:func:`.drag.relative_sigmas`) into ``side`` (m, q) and ``keel`` (m,)."""
    nf, nq = w.shape[1], zq.shape[1]
    z = np.empty((3, 3), np.complex128)
    for i in range(rows.size):
        r = rows[i]
        b00, b02, b22 = 0.0, 0.0, 0.0
        for q in range(nq):
            b00 += cl[i, q]
            b02 += cl[i, q] * zq[r, q]
            b22 += cl[i, q] * zq[r, q] * zq[r, q]
        for f in range(nf):
            iw = 1j * w[r, f]
            z[:, :] = z0[r, f]
            z[0, 0] += iw * b00
            z[0, 2] += iw * b02
            z[2, 0] += iw * b02
            z[2, 2] += iw * b22
            z[1, 1] += iw * c_keel[i]
            xs, xp = 0.0 + 0.0j, 0.0 + 0.0j
            for q in range(nq):
                xs += u[r, f, q] * cl[i, q]
                xp += u[r, f, q] * (cl[i, q] * zq[r, q])
            x0, x1, x2, _ = _solve3_one(z, force[r, f, 0] + xs, force[r, f, 1] + c_keel[i] * wz[r, f],
                                        force[r, f, 2] + xp)
            weight = weighted[r, f]
            for q in range(nq):
                ur = u[r, f, q] - iw * (x0 + zq[r, q] * x2)
                side[i, q] += (ur.real * ur.real + ur.imag * ur.imag) * weight
            wr = wz[r, f] - iw * x1
            keel[i] += (wr.real * wr.real + wr.imag * wr.imag) * weight


def solve3(z0, w, b, rhs):
    """Solutions (n, N, 3) of the 3 x 3 complex systems ``(z0 + i w b) x = rhs`` (``z0``
    (n, N, 3, 3), ``w`` (n, N), ``b`` (n, 3, 3) real, ``rhs`` (n, N, 3)) and a flag (n, N)
    where a system is singular or its solution not finite (those solutions set to 0)."""
    x = np.empty(rhs.shape, complex)
    bad = np.zeros(w.shape, bool)
    _solve3_kernel(np.ascontiguousarray(z0, complex), np.ascontiguousarray(w, float),
                   np.ascontiguousarray(b, float), np.ascontiguousarray(rhs, complex), x, bad)
    return x, bad


def coupled_frequencies(base, *, mass, added_mass, stiffness, start):
    """Coupled natural frequencies (n, 3) [rad/s] and mode shapes (n, 3, 3) (columns) of
    :func:`.modes.coupled_frequencies`; ``added_mass`` (n, n_base, 3, 3) on ``base`` or its
    :class:`.spectral_grid.RowSpline`."""
    spline = (added_mass if isinstance(added_mass, spectral_grid.RowSpline)
              else spectral_grid.RowSpline(base, added_mass))
    return modes.coupled_frequencies(spline, mass=mass, stiffness=stiffness, start=start)


def _modal_widths(freq, vec, mass, a_at, b_at):
    """Half-power half-widths ``v^T B v / (2 v^T (M + A) v)`` (n, 3) of the modes."""
    num = np.einsum("nim,nmij,njm->nm", vec, b_at, vec)
    den = np.einsum("nim,nmij,njm->nm", vec, mass[:, None] + a_at, vec)
    return np.abs(num) / (2.0 * np.maximum(np.abs(den), 1e-30))


class _Rows:
    """What the drag iteration needs of a set of rows on their grids (n, N)."""

    def __init__(self, w, weights, spectrum, *, mass, added, damping, stiffness, force, k, depth,
                 radius, draft, cd_side, cd_keel):
        self.w, self.weights, self.s = w, weights, spectrum
        z0 = -(w**2)[..., None, None] * (mass[:, None] + added) + stiffness[:, None]
        self.z0, self.iw, self.force = z0 + 1j * w[..., None, None] * damping, 1j * w, force
        self.zq, self.lq = drag.side_strips(draft)
        self.u, self.wz = drag.wave_velocities(w, k, depth, self.zq, draft)
        self.radius, self.cd_side, self.cd_keel = np.asarray(radius, float), cd_side, cd_keel
        c = np.ascontiguousarray
        self._fused = (c(self.z0, complex), c(w, float), c(weights * spectrum, float),
                       c(force, complex), c(self.u, complex), c(self.wz, complex), c(self.zq, float))

    def step(self, sig, idx):
        """The sigmas (m, q + 1) that one fixed-point step gives from ``sig`` (m, q + 1) on
        the rows ``idx`` (m,): :meth:`sigmas` of :meth:`response`, fused in one kernel."""
        def pick(v):
            return np.asarray(v, float)[idx] if np.ndim(v) else v

        c_side, c_keel = drag.linear_coefficients(sig[:, :-1], sig[:, -1], radius=self.radius[idx],
                                                  cd_side=pick(self.cd_side),
                                                  cd_keel=pick(self.cd_keel))
        side, keel = np.zeros(c_side.shape), np.zeros(idx.size)
        _drag_step_kernel(np.asarray(idx, np.int64), *self._fused[:6], self._fused[6],
                          np.ascontiguousarray(c_side * self.lq[idx]),
                          np.ascontiguousarray(np.broadcast_to(c_keel, idx.shape), float), side, keel)
        return np.concatenate([np.sqrt(side), np.sqrt(keel)[:, None]], axis=1)

    def response(self, sig):
        """RAOs (n, N, 3), singular flags and the drag damping for sigmas (n, q + 1)."""
        c_side, c_keel = drag.linear_coefficients(sig[:, :-1], sig[:, -1], radius=self.radius,
                                                  cd_side=self.cd_side, cd_keel=self.cd_keel)
        b, x = drag.drag_terms(c_side, c_keel, self.zq, self.lq, self.u, self.wz)
        xi, bad = solve3(self.z0, self.w, b, self.force + x)
        return xi, bad, b

    def sigmas(self, xi):
        side, keel = drag.relative_sigmas(self.w, self.weights * self.s, xi, self.u, self.wz,
                                          self.zq)
        return np.concatenate([side, keel[:, None]], axis=1)


def iterate_drag(rows: _Rows, start, *, steps=None, tol=DRAG_TOL, max_iter=DRAG_MAX_ITER):
    """Fixed point of the drag sigmas (Anderson mixing), from ``start`` (n, q + 1).

    ``steps``: a fixed number of steps (no convergence test). Returns the sigmas, the RAOs
    at them, the singular flags, the drag damping (n, 3, 3) and a converged flag (n,).
    """
    n = start.shape[0]
    x = np.array(start, float)
    done = np.zeros(n, bool)
    hist_x, hist_g = [], []
    active = np.arange(n)
    count = steps if steps is not None else max_iter
    for it in range(count):
        g = rows.step(x[active], active) - x[active]
        if steps is None:
            scale = np.maximum(np.abs(x[active]).max(axis=1), 1e-30)
            ok = np.abs(g).max(axis=1) <= tol * scale
            done[active[ok]] = True
        step = x[active] + ANDERSON_BETA * g
        if hist_g:
            dg = np.stack([g - h for h in hist_g], -1)                     # (m, q+1, k)
            dx = np.stack([x[active] - h for h in hist_x], -1)
            gram = np.einsum("nik,nil->nkl", dg, dg)
            gram += 1e-14 * np.trace(gram, axis1=1, axis2=2)[:, None, None] * np.eye(gram.shape[-1])
            with np.errstate(all="ignore"):
                coef = np.linalg.solve(gram, np.einsum("nik,ni->nk", dg, g)[..., None])[..., 0]
            mixed = step - np.einsum("nik,nk->ni", dx + ANDERSON_BETA * dg, coef)
            step = np.where(np.isfinite(mixed).all(1, keepdims=True), mixed, step)
        hist_x = ([x[active].copy()] + hist_x)[:ANDERSON_DEPTH]
        hist_g = ([g] + hist_g)[:ANDERSON_DEPTH]
        x[active] = np.maximum(step, 0.0)
        if steps is None:
            keep = ~done[active]
            active = active[keep]
            hist_x = [h[keep] for h in hist_x]
            hist_g = [h[keep] for h in hist_g]
            if active.size == 0:
                break
    logger.debug("drag linearisation: %d rows, %d steps, %d not converged", n, it + 1,
                 0 if steps is not None else int((~done).sum()))
    xi, bad, b = rows.response(x)
    return x, xi, bad, b, done if steps is None else np.ones(n, bool)


def head_sea_response(base, *, mass, added_mass, damping, stiffness, force, radius, draft, depth,
                      hs, spectrum, tp=None, cd_side, cd_keel, n_points, start,
                      grid="resolved"):
    """Head-sea RAOs of each row on its own resolved grid, drag linearised (module docstring).

    Parameters
    ----------
    base : (n_base,) the uniform grid [rad/s] the coefficients are given on; its ends are
        the band of the resolved grids.
    mass, stiffness : (n, 6, 6) rigid-body mass and total restoring (hydrostatics + mooring).
    added_mass, damping : (n, n_base, 6, 6) added mass and linear damping (radiation plus
        the rotor's); force : (n, n_base, 6) complex wave exciting force.
    radius, draft, depth, hs : (n,) [m]; spectrum, tp : the wave spectrum's name and peak
        period; cd_side, cd_keel : drag coefficients (scalars or (n,)).
    n_points : nodes of each row's grid; start : (n, 3) uncoupled natural frequencies.
    grid : ``"resolved"`` (steps 2-3) or ``"uniform"`` (the base grid for every row).

    Returns
    -------
    dict: ``omega`` (n, N), ``weights`` (n, N) of the quadrature on them, ``spectrum``
    (n, N), ``xi`` (n, N, 3) RAOs of surge, heave, pitch, ``singular`` (n,), ``converged``
    (n,), ``frequencies`` (n, 3) coupled natural frequencies, ``drag_damping`` (n, 3, 3),
    ``wavenumber`` (n, N), ``base_xi`` (n, n_base, 3) the RAOs on the base grid with the
    converged drag.
    """
    base = np.asarray(base, float)
    n, nb = force.shape[0], base.size
    m3, c3 = block(mass), block(stiffness)
    a3, b3, x3 = block(added_mass), block(damping), force[..., list(HEAD)]
    a_spline, b_spline = spectral_grid.RowSpline(base, a3), spectral_grid.RowSpline(base, b3)
    freq, vec = coupled_frequencies(base, mass=m3, added_mass=a_spline, stiffness=c3, start=start)
    depth_col = np.asarray(depth, float)[:, None]
    hs_col = np.asarray(hs, float)[:, None]
    common = dict(mass=m3, stiffness=c3, depth=depth, radius=radius, draft=draft,
                  cd_side=cd_side, cd_keel=cd_keel)
    wb = np.broadcast_to(base, (n, nb))
    kb = waves.wavenumber(wb, depth_col)
    sb = waves.spectrum(spectrum, wb, hs=hs_col, tp=tp)
    tb = np.broadcast_to(trapezoid_weights(base), (n, nb))
    rows_b = _Rows(wb, tb, sb, added=a3, damping=b3, force=x3, k=kb, **common)
    sig = rows_b.sigmas(np.zeros((n, nb, 3), complex))
    if grid == "uniform":
        sig, xi, bad, b_drag, converged = iterate_drag(rows_b, sig)
        return {"omega": wb, "weights": tb, "spectrum": sb, "xi": xi, "singular": bad.any(1),
                "converged": converged, "frequencies": freq, "drag_damping": b_drag,
                "wavenumber": kb, "base_xi": xi}
    sig, _, _, b_drag, _ = iterate_drag(rows_b, sig, steps=PRELIMINARY_STEPS)
    a_at = a_spline.at(freq)
    b_at = b_spline.at(freq) + b_drag[:, None]
    widths = _modal_widths(freq, vec, m3, a_at, b_at)
    w, weights = spectral_grid.resolved_grid(n_points, base[0], base[-1], freq, widths)
    k = waves.wavenumber(w, depth_col)
    s = waves.spectrum(spectrum, w, hs=hs_col, tp=tp)
    rows = _Rows(w, weights, s, added=a_spline.at(w), damping=b_spline.at(w),
                 force=spectral_grid.interpolate_rows(base, x3, w), k=k, **common)
    sig, xi, bad, b_drag, converged = iterate_drag(rows, sig)
    base_xi, base_bad, _ = rows_b.response(sig)
    return {"omega": w, "weights": weights, "spectrum": s, "xi": xi, "singular": bad.any(1) | base_bad.any(1),
            "converged": converged, "frequencies": freq, "drag_damping": b_drag,
            "wavenumber": k, "base_xi": base_xi}


def trapezoid_weights(w):
    """Weights (n_w,) of the trapezoidal rule on the grid ``w``: ``sum weights f = trapezoid``."""
    w = np.asarray(w, float)
    d = np.diff(w)
    out = np.zeros(w.size)
    out[:-1] += 0.5 * d
    out[1:] += 0.5 * d
    return out


def on_rows(base, values, result, *, phase=None):
    """``values`` (n, n_base, ...) given on the base grid, on the rows' grids of ``result``
    (a :func:`head_sea_response` result): the values themselves on the uniform grid."""
    w = result["omega"]
    if w.shape[1] == len(base) and np.array_equal(w[0], base) and np.all(w == w[0]):
        return values
    return spectral_grid.interpolate_rows(base, values, w, phase=phase)
