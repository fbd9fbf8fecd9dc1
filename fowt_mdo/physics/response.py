"""Best-estimate head-sea response: coupled modes, a grid that resolves them, linearised drag.

For waves and wind along +x the hull's symmetry about the x-z plane decouples surge, heave
and pitch (:data:`HEAD`) from sway, roll and yaw (no mass, added mass, damping, restoring
or mooring stiffness couples the two groups, and the wave excites only the first), so the
equations of motion are the 3 x 3 system of those three modes (:func:`solve3`, Cramer's rule
on every frequency at once). Per design and sea state (:func:`head_sea_response`):

1. coupled natural frequencies (:func:`coupled_frequencies`): the eigenvalues of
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
from fowt_mdo.physics import drag, spectral_grid, waves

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
#: fixed-point iterations of the coupled natural frequencies
MODE_ITER = 50
MODE_TOL = 1e-10


def block(matrix):
    """The head-sea 3 x 3 block of (..., 6, 6) matrices."""
    idx = np.asarray(HEAD)
    return matrix[..., idx[:, None], idx[None, :]]


@numba.njit(cache=True, nogil=True)
def _solve3_kernel(z0, w, b, rhs, x, bad):
    """``(z0 + i w b) x = rhs`` by Cramer's rule for every row and frequency."""
    n, nf = w.shape
    for r in range(n):
        for f in range(nf):
            z = z0[r, f] + 1j * w[r, f] * b[r]
            c0 = z[1, 1] * z[2, 2] - z[1, 2] * z[2, 1]
            c1 = z[1, 2] * z[2, 0] - z[1, 0] * z[2, 2]
            c2 = z[1, 0] * z[2, 1] - z[1, 1] * z[2, 0]
            det = z[0, 0] * c0 + z[0, 1] * c1 + z[0, 2] * c2
            y0, y1, y2 = rhs[r, f, 0], rhs[r, f, 1], rhs[r, f, 2]
            if det == 0:
                bad[r, f] = True
                x[r, f, 0] = x[r, f, 1] = x[r, f, 2] = 0.0
                continue
            x0 = (c0 * y0 + (z[0, 2] * z[2, 1] - z[0, 1] * z[2, 2]) * y1
                  + (z[0, 1] * z[1, 2] - z[0, 2] * z[1, 1]) * y2) / det
            x1 = (c1 * y0 + (z[0, 0] * z[2, 2] - z[0, 2] * z[2, 0]) * y1
                  + (z[0, 2] * z[1, 0] - z[0, 0] * z[1, 2]) * y2) / det
            x2 = (c2 * y0 + (z[0, 1] * z[2, 0] - z[0, 0] * z[2, 1]) * y1
                  + (z[0, 0] * z[1, 1] - z[0, 1] * z[1, 0]) * y2) / det
            ok = (np.isfinite(x0.real) and np.isfinite(x0.imag) and np.isfinite(x1.real)
                  and np.isfinite(x1.imag) and np.isfinite(x2.real) and np.isfinite(x2.imag))
            bad[r, f] = not ok
            x[r, f, 0], x[r, f, 1], x[r, f, 2] = (x0, x1, x2) if ok else (0.0, 0.0, 0.0)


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
    """Coupled natural frequencies (n, 3) [rad/s] and mode shapes (n, 3, 3) (columns).

    ``mass``, ``stiffness`` (n, 3, 3); ``added_mass`` (n, n_base, 3, 3) on ``base`` (or its
    :class:`.spectral_grid.RowSpline`);
    ``start`` (n, 3) the uncoupled estimates, which also label the modes: the k-th lowest
    coupled frequency belongs to the mode with the k-th lowest uncoupled one. Each mode's
    frequency iterates ``w_j = sqrt(lambda_j(C, M + A(w_j)))`` to :data:`MODE_TOL`; a mode
    without a positive eigenvalue has frequency 0 (as the uncoupled estimate). On designs
    without heave restoring (unacceptable anyway) the labels of the other two modes can
    alternate from one iteration to the next; the iterate after :data:`MODE_ITER` steps is
    kept for them (only the grid's clustering uses it there).
    """
    n = mass.shape[0]
    base = np.asarray(base, float)
    rank = np.argsort(np.argsort(start, axis=1, kind="stable"), axis=1)   # (n, 3)
    w = np.clip(np.asarray(start, float), base[0], base[-1])
    active = np.arange(n)
    lam = np.zeros((n, 3))
    vec = np.tile(np.eye(3), (n, 1, 1))
    spline = (added_mass if isinstance(added_mass, spectral_grid.RowSpline)
              else spectral_grid.RowSpline(base, added_mass))
    for _ in range(MODE_ITER):
        a = spline.at(w[active], active)                                   # (m, 3, 3, 3)
        mat = np.linalg.solve(mass[active, None] + a, np.broadcast_to(
            stiffness[active, None], a.shape))                             # (m, 3 modes, 3, 3)
        val, v = np.linalg.eig(mat)
        order = np.argsort(val.real, axis=-1)
        pick = np.take_along_axis(order, rank[active][..., None], axis=-1)[..., 0]  # (m, 3)
        lam_a = np.take_along_axis(val.real, pick[..., None], axis=-1)[..., 0]
        new = np.clip(np.sqrt(np.maximum(lam_a, 0.0)), base[0], base[-1])
        moving = np.any(np.abs(new - w[active]) > MODE_TOL * np.maximum(new, 1.0), axis=1)
        lam[active] = lam_a
        vec[active] = np.take_along_axis(v.real, pick[:, :, None, None], axis=-1)[..., 0] \
            .transpose(0, 2, 1)
        w[active] = new
        active = active[moving]
        if active.size == 0:
            break
    return np.sqrt(np.maximum(lam, 0.0)), vec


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
        self.radius, self.cd_side, self.cd_keel = radius, cd_side, cd_keel

    def take(self, idx):
        new = object.__new__(_Rows)
        for key, val in vars(self).items():
            arr = np.asarray(val)
            new.__dict__[key] = arr[idx] if arr.ndim and arr.shape[0] == self.w.shape[0] else val
        return new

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
        sub = rows if active.size == n else rows.take(active)
        g = sub.sigmas(sub.response(x[active])[0]) - x[active]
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
