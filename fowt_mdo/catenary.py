"""Vectorised quasi-static elastic catenary with a frictionless seabed.

The same physics as ``moorpy.Catenary.catenary`` with ``CB = 0`` ([J] chapter 2, the
quasi-static mooring line module; [MP]), solved for whole arrays of lines at once so that
the mooring statics of many designs cost a few numpy passes instead of one Python call
per line.

A line of unstretched length ``L``, axial stiffness ``EA`` and submerged weight ``w`` per
unit length runs from an anchor on a flat seabed (end A) to a fairlead (end B) a
horizontal span ``X`` and a height ``Z > 0`` away. The unknowns are the horizontal and
vertical fairlead tensions ``(H, V)``; ``V_A = V - w L`` is the vertical anchor tension.

Equations
---------
Suspended (``V >= w L``, no seabed contact) [J]::

    X = (H/w) [asinh(V/H) - asinh(V_A/H)] + H L/EA
    Z = (H/w) [sqrt(1 + (V/H)^2) - sqrt(1 + (V_A/H)^2)] + (V L - w L^2/2)/EA

Touchdown (``V < w L``, frictionless seabed: ``L_B = L - V/w`` lies on the seabed with
tension ``H``, the anchor tension is horizontal) [J]::

    X = L_B + (H/w) asinh(V/H) + H L/EA
    Z = (H/w) [sqrt(1 + (V/H)^2) - 1] + V^2/(2 EA w)

Both are one formula: the suspended equations for the hanging length
``L_s = min(L, V/w)`` with ``V_A = max(V - w L, 0)``, plus the laid length ``L - L_s``
stretched by ``H/EA``. With ``T_F = |(H, V)|``, ``T_A = |(H, V_A)|`` and ``S = T_F + T_A``
the code evaluates them in forms without cancellation or division by ``H`` or ``w``::

    X = L - L_s + H L/EA + H D,   D = (L_s r/(V_A + T_A)) log1p(x)/x,
                                  x = w L_s r/(V_A + T_A),  r = 1 + (V + V_A)/S
    Z = L_s (V + V_A) (1/S + 1/(2 EA))

(``w D = asinh(V/H) - asinh(V_A/H) = log1p(x)`` and ``T_F - T_A = w L_s (V + V_A)/S``).
The Jacobian is symmetric (the catenary is the gradient of its complementary energy)::

    dX/dH = D - Q + L/EA,   dX/dV = dZ/dH = -H P,   dZ/dV = Q + L_s/EA,
    P = L_s (V + V_A)/(S T_F T_A),   Q = H^2 L_s (V + V_A)/((V T_A + V_A T_F) T_F T_A)

and is continuous across touchdown (``V = w L``). The in-plane fairlead stiffness is its
inverse, ``k = d(H, V)/d(X, Z)`` [HH].

Solution
--------
Newton's method on ``(H, V)`` with this Jacobian, element by element (converged lines
leave the active set), the regime re-chosen at every iterate. A step that would take
``H`` or ``V`` below ``STEP_SHRINK`` times its value is shortened as a whole (same
direction), so ``H >= 0`` and ``V > 0``; clipping the components separately instead
makes nearly homogeneous slack lines (touchdown, ``X >> Z``) spiral to zero tension.
Start: a taut elastic string along the chord with a small parabolic sag,
``L (1 + T/EA) = chord + w_n^2 chord^3/(24 T^2)`` (``w_n = w X/chord``), plus half the
weight in ``V``, where that does not touch down; else the inelastic catenary touching
down, ``L - X = s - a acosh(1 + Z/a)``, ``s^2 = Z^2 + 2 a Z``, ``H = w a``, ``V = w s``
(MoorPy and FAST start from the guess of Peyrot & Goulois [PG]; these need about half
the iterations on slack lines). Converged when both closure errors are
below ``tol * max(L, chord)``; the Newton step of that iterate is still taken.

Hard cases
----------
(a) Nearly vertical taut lines (TLP tendons, ``X -> 0``): ``D`` and ``Z`` stay regular as
    ``H -> 0``, ``dX/dV -> 0`` and ``H = k_lat X + O(X^3)`` with the exact lateral
    stiffness ``1/k_lat = ln(V/V_A)/w + L/EA``; ``X = 0`` gives ``H = 0`` exactly. Smooth
    in ``X`` through zero (MoorPy switches to ``H = 0`` below ``X/Z = 1e-4``).
(b) Taut lines (``T >> w L``): the sagging-string start is close; 2-3 iterations.
(c) Slack lines with much length on the seabed: touchdown equations; ``H`` floored at
    ``H_FLOOR V`` where ``V_A = 0`` (0/0 in ``asinh(V/H)``; the shift in ``X`` is
    ~1e-13 L).
(d) Too short: fully taut, any strain (elastic equations hold). Too long, fully slack:
    ``X <= L - L_h`` with the hanging length ``L_h = 2Z/(1 + sqrt(1 + 2 w Z/EA))``
    (``Z = L_h + w L_h^2/(2 EA)``): the limit ``H = 0``, ``V = w L_h``, stiffness
    ``k = [[0, 0], [0, w/(1 + w L_h/EA)]]`` (MoorPy ``ProfileType`` 4 uses ``0.01 w``
    for ``dH/dX``; 0 is the limit of the touchdown solution, whose ``dX/dH`` grows as
    ``-ln H``).
``w = 0`` (neutral line) is exact: a straight bar, or slack with zero tension when
``L >= chord``. Infeasible or non-finite inputs (``L <= 0``, ``EA <= 0``, ``Z <= 0``,
``X < 0``, ``w < 0``) give ``ok = False`` and zeros.

Implementation
--------------
:func:`solve` and :func:`fairlead_force_and_stiffness` run the compiled per-line kernel
:mod:`fowt_mdo.catenary_kernel` (bit-identical to the numpy code kept as the reference,
:func:`_solve_numpy`, :func:`_fairlead_numpy`; figures there): ~30 us instead of ~1 ms for
the 4 lines of one design, 1.0 instead of 2.6 ms for 1024 lines.

References
----------
[J]  J. Jonkman, *Dynamics Modeling and Loads Analysis of an Offshore Floating Wind
     Turbine*, NREL/TP-500-41958, 2007, chapter 2 (quasi-static mooring line model).
[MP] M. Hall et al., MoorPy 1.3, ``moorpy/Catenary.py`` (``catenary``, ``eval_func_cat``).
[HH] M. Hall, S. Housner, S. Sirnivas, S. Wilson, Generalized quasi-static mooring system
     modeling with analytic Jacobians, *Energies* 17(13) 3155, 2024.
[PG] A. H. Peyrot, A. M. Goulois, Analysis of cable structures, *Computers & Structures*
     10, 805-813, 1979.
"""

from __future__ import annotations

import logging

import numpy as np
from numpy.typing import ArrayLike

from fowt_mdo import catenary_kernel as ck

logger = logging.getLogger(__name__)

#: default closure tolerance, relative to max(L, chord)
DEFAULT_TOL = 1.0e-10
#: default Newton iteration limit
DEFAULT_MAXITER = 50
#: a Newton step is shortened so that H and V keep at least this fraction of their value
STEP_SHRINK = 0.1
#: floor of H / V where the anchor end carries no vertical load (touchdown)
H_FLOOR = 1.0e-15
#: below this argument log1p(x)/x is replaced by its series 1 - x/2 + x^2/3
SERIES_X = 1.0e-6
#: Newton steps of each of the two initial guesses (sagging string, touchdown)
GUESS_ITER = 3
#: names of the line states returned in ``regime``
REGIMES = ("suspended", "touchdown", "slack", "infeasible")
_REGIME_NAMES = np.array(REGIMES)  # indexed by the kernel's regime codes


def _log1p_over_x(x):
    """``log1p(x)/x`` for ``x >= 0``, 1 at ``x = 0`` (series below ``SERIES_X``)."""
    small = x < SERIES_X
    xs = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * (0.5 - x / 3.0), np.log1p(xs) / xs)


def profile(h: np.ndarray, v: np.ndarray, length: np.ndarray, ea: np.ndarray,
            w: np.ndarray) -> tuple[np.ndarray, ...]:
    """Fairlead offsets of the elastic catenary and their Jacobian at given tensions.

    Parameters
    ----------
    h, v : ndarray
        Horizontal (``>= 0``) and vertical (``> 0``) fairlead tension [N].
    length, ea, w : ndarray
        Unstretched length [m], axial stiffness [N], submerged weight (``>= 0``) [N/m].

    Returns
    -------
    x, z : ndarray
        Horizontal span and height of the fairlead above the anchor [m].
    jxh, jxv, jzv : ndarray
        ``dX/dH``, ``dX/dV = dZ/dH`` and ``dZ/dV`` [m/N] (module docstring).
    """
    w_safe = np.where(w > 0.0, w, 1.0)
    laid = np.maximum(w * length - v, 0.0) / w_safe
    ls = length - laid
    va = np.maximum(v - w * length, 0.0)
    h = np.where(va > 0.0, h, np.maximum(h, H_FLOOR * v))
    tf = np.hypot(h, v)
    ta = np.hypot(h, va)
    s = tf + ta
    vv = v + va
    den = va + ta
    lr = ls * (1.0 + vv / s) / den
    d = lr * _log1p_over_x(w * lr)
    tt = tf * ta
    p = ls * vv / (s * tt)
    q = h * h * ls * vv / ((v * ta + va * tf) * tt)
    l_ea = length / ea
    x = laid + h * (l_ea + d)
    z = ls * vv * (1.0 / s + 0.5 / ea)
    return x, z, d - q + l_ea, -h * p, q + ls / ea


def _hanging_length(height, ea, w):
    """Unstretched length hanging vertically from the fairlead to the seabed [m].

    ``Z = L_h + w L_h^2/(2 EA)``, i.e. ``L_h = 2 Z/(1 + sqrt(1 + 2 w Z/EA))``.
    """
    return 2.0 * height / (1.0 + np.sqrt(1.0 + 2.0 * w * height / ea))


def _chord_tension(span, chord, length, ea, w):
    """Tension of a taut elastic string with a small parabolic sag (start of Newton).

    Root of ``L (1 + T/EA) = chord + w_n^2 chord^3/(24 T^2)``, ``w_n = w X/chord`` the
    weight normal to the chord, by ``GUESS_ITER`` safeguarded Newton steps (the left side
    is the stretched length, the right the arc length of the sagging string).
    """
    c = (w * span) ** 2 * chord / 24.0
    t_bar = ea * (chord / length - 1.0)
    gap = np.maximum(length - chord, 1.0e-3 * length)
    t = np.maximum(np.maximum(t_bar, np.sqrt(c / gap)), 1.0e-9 * (ea + w * length))
    for _ in range(GUESS_ITER):
        f = length * (1.0 + t / ea) - chord - c / t**2
        t = np.maximum(t - f / (length / ea + 2.0 * c / t**3), STEP_SHRINK * t)
    return t


def _touchdown_guess(span, height, length):
    """Inelastic catenary touching down: ``(H, V)/w`` (start of Newton for slack lines).

    The catenary parameter ``a = H/w`` solves ``L - X = s - a acosh(1 + Z/a)`` with the
    hanging length ``s = sqrt(Z^2 + 2 a Z)``; ``GUESS_ITER`` Newton steps in ``ln a``
    (at most a factor ``e^2`` each) from the flat-line limit ``a = 2 Z^3/(9 (L - X)^2)``.
    Returns ``a`` and ``min(s, L)``.
    """
    d = np.maximum(length - span, 1.0e-3 * height)
    u = np.log(2.0 * height**3 / (9.0 * d * d))
    for _ in range(GUESS_ITER):
        a = np.exp(u)
        s = np.sqrt(height * (height + 2.0 * a))
        e = height / a
        acosh = np.log1p(e + np.sqrt(e * (2.0 + e)))
        u -= np.clip((s - a * acosh - d) / (a * (2.0 * height / s - acosh)), -2.0, 2.0)
    a = np.exp(u)
    return a, np.minimum(np.sqrt(height * (height + 2.0 * a)), length)


def _initial_guess(span, height, length, ea, w):
    """Start of the Newton iteration: a sagging taut string, else a touching-down line.

    String: ``T`` from :func:`_chord_tension`, ``H = T X/chord``,
    ``V = T Z/chord + w L/2``, used when that leaves ``V >= w L`` (no touchdown); exact
    for the vertical line (``X = 0``). Otherwise :func:`_touchdown_guess`.
    """
    chord = np.hypot(span, height)
    t = _chord_tension(span, chord, length, ea, w)
    h = t * span / chord
    v = t * height / chord + 0.5 * w * length
    down = np.flatnonzero(v < w * length)
    if down.size:
        a, s = _touchdown_guess(span[down], height[down], length[down])
        h[down], v[down] = w[down] * a, w[down] * s
    return h, v


def _step_limit(value, step):
    """Largest fraction (<= 1) of ``step`` that keeps ``value >= STEP_SHRINK value``."""
    cut = value + step < STEP_SHRINK * value
    return np.where(cut, (1.0 - STEP_SHRINK) * value / np.where(cut, -step, 1.0), 1.0)


def _newton(span, height, length, ea, w, h, v, tol, maxiter):
    """Element-wise Newton iteration on ``(H, V)`` (flat arrays; ``h``, ``v`` updated).

    Returns the converged mask and the number of iterations of each element.
    """
    n = h.size
    scale = tol * np.maximum(length, np.hypot(span, height))
    done = np.zeros(n, bool)
    iters = np.zeros(n, np.int64)
    idx = np.flatnonzero(np.isfinite(h) & np.isfinite(v))
    for it in range(maxiter):
        if idx.size == 0:
            break
        part = slice(None) if idx.size == n else idx
        hi, vi, sc = h[part], v[part], scale[part]
        x, z, jxh, jxv, jzv = profile(hi, vi, length[part], ea[part], w[part])
        ex, ez = x - span[part], z - height[part]
        det = jxh * jzv - jxv * jxv
        dh, dv = (jxv * ez - jzv * ex) / det, (jxv * ex - jxh * ez) / det
        bad = ~(np.isfinite(dh) & np.isfinite(dv))
        alpha = np.minimum(_step_limit(hi, dh), _step_limit(vi, dv))
        h[idx] = np.where(bad, STEP_SHRINK * hi, hi + alpha * dh)
        v[idx] = np.where(bad, vi, vi + alpha * dv)
        conv = (np.abs(ex) <= sc) & (np.abs(ez) <= sc) & ~bad
        done[idx[conv]] = True
        iters[idx] = it + 1
        idx = idx[~conv]
    return done, iters


def _as_flat(span, height, length, ea, w, h0, v0):
    """Broadcast the inputs to one shape; flat float copies and that shape."""
    arrays = [np.asarray(a, dtype=float) for a in (span, height, length, ea, w)]
    guesses = [np.nan if g is None else np.asarray(g, dtype=float) for g in (h0, v0)]
    out = np.broadcast_arrays(*arrays, *guesses)
    shape = out[0].shape
    return [np.array(a, dtype=float).ravel() for a in out], shape


def _feasible(span, height, length, ea, w):
    """Inputs for which the line is defined (finite, ``L, EA, Z > 0``, ``X, w >= 0``)."""
    finite = np.isfinite(span + height + length + ea + w)
    return finite & (length > 0.0) & (ea > 0.0) & (height > 0.0) & (span >= 0.0) & (w >= 0.0)


def _fully_slack(span, height, length, ea, w):
    """Lines with zero horizontal tension: ``X <= L - L_h`` (or ``w = 0``, ``L >= chord``)."""
    heavy = (w > 0.0) & (span <= length - _hanging_length(height, ea, w))
    neutral = (w == 0.0) & (np.hypot(span, height) <= length)
    return heavy | neutral


def _classify(span, height, length, ea, w):
    """Feasible and fully slack masks, and the lines to iterate (indices or all)."""
    feasible = _feasible(span, height, length, ea, w)
    if feasible.all():
        slack = _fully_slack(span, height, length, ea, w)
    else:
        slack = np.zeros(span.shape, bool)
        slack[feasible] = _fully_slack(*(a[feasible] for a in (span, height, length, ea, w)))
    iterated = feasible & ~slack
    return feasible, slack, slice(None) if iterated.all() else np.flatnonzero(iterated)


def _solve_numpy(span, height, length, ea, w, h0=None, v0=None, tol=DEFAULT_TOL,
                 maxiter=DEFAULT_MAXITER) -> dict:
    """:func:`solve` in numpy over whole arrays (the reference of the compiled kernel)."""
    flat, shape = _as_flat(span, height, length, ea, w, h0, v0)
    span, height, length, ea, w, h0, v0 = flat
    feasible, slack, todo = _classify(span, height, length, ea, w)
    sub = [a[todo] for a in (span, height, length, ea, w)]
    h, v = h0[todo], v0[todo]
    cold = np.flatnonzero(~((h >= 0.0) & (v > 0.0)))
    if cold.size:
        h[cold], v[cold] = _initial_guess(*(a[cold] for a in sub))
    done, iters = _newton(*sub, h, v, tol, maxiter)
    done &= np.isfinite(h) & np.isfinite(v)
    if not np.all(done):
        logger.warning("catenary: %d of %d lines did not converge in %d iterations",
                       done.size - int(done.sum()), span.size, maxiter)
    out = _outputs(todo, np.where(done, h, 0.0), np.where(done, v, 1.0), done, slack,
                   (height, length, ea, w))
    out["ok"] &= feasible
    out["regime"][~feasible] = REGIMES[3]
    out["iterations"][todo] = iters
    return {key: val.reshape(shape + val.shape[1:]) for key, val in out.items()}




def solve(*, span: ArrayLike, height: ArrayLike, length: ArrayLike, ea: ArrayLike,
          w: ArrayLike, h0: ArrayLike | None = None, v0: ArrayLike | None = None,
          tol: float = DEFAULT_TOL, maxiter: int = DEFAULT_MAXITER) -> dict:
    """Static solution of elastic catenaries from an anchor on a frictionless seabed.

    All arguments broadcast against each other (any shape); see the module docstring
    for the equations, the iteration and the limiting cases.

    Parameters
    ----------
    span : array_like
        Horizontal distance ``X >= 0`` from the anchor to the fairlead [m].
    height : array_like
        Height ``Z > 0`` of the fairlead above the anchor (on the seabed) [m].
    length : array_like
        Unstretched line length ``L > 0`` [m].
    ea : array_like
        Axial stiffness ``EA > 0`` [N].
    w : array_like
        Submerged weight per unit length ``w >= 0`` [N/m].
    h0, v0 : array_like, optional
        Warm start (e.g. the previous solution); used where ``h0 >= 0`` and ``v0 > 0``.
    tol : float
        Closure tolerance on ``X`` and ``Z`` relative to ``max(L, chord)``.
    maxiter : int
        Newton iteration limit.

    Returns
    -------
    dict
        Arrays of the broadcast shape: ``h``, ``v`` fairlead tensions ``H``, ``V`` [N];
        ``tension`` ``|(H, V)|`` [N]; ``anchor_h``, ``anchor_v`` anchor tensions (pulling
        the anchor towards the fairlead and up) [N]; ``laid_length`` unstretched length
        on the seabed [m]; ``k`` (..., 2, 2) in-plane fairlead stiffness
        ``[[dH/dX, dH/dZ], [dV/dX, dV/dZ]]`` [N/m]; ``touchdown`` (line on the seabed,
        ``V < w L``) and ``slack`` (fully slack, ``H = 0``) booleans; ``regime`` one of
        ``REGIMES`` per line; ``ok`` (feasible and converged); ``iterations``.
    """
    shape, inp = _pack(span, height, length, ea, w, np.nan if h0 is None else h0,
                       np.nan if v0 is None else v0)
    out, failed = ck.solve_lines(inp, float(tol), int(maxiter))
    _warn(failed, inp.shape[1], maxiter)
    return _solution(out, shape)


def _pack(*arrays, shape=()):
    """The broadcast shape (also against ``shape``) and a (len(arrays), n) float array of
    the broadcast inputs: one array for the kernel (~1 us of dispatch per argument;
    ``np.broadcast_to``, ``np.broadcast_shapes`` cost ~5 us each, an assignment ~0.5 us)."""
    shape = np.broadcast(np.empty(shape, bool), *arrays).shape
    inp = np.empty((len(arrays),) + shape)
    for j, a in enumerate(arrays):
        inp[j] = a
    return shape, inp.reshape(len(arrays), -1)


def _warn(failed, n, maxiter):
    if failed:
        logger.warning("catenary: %d of %d lines did not converge in %d iterations",
                       failed, n, maxiter)


def _solution(out, shape):
    """The dict of :func:`solve` (shape ``shape``) from the outputs of the kernel."""
    real, k, flags, code, iters = out
    sol = {"h": real[0], "v": real[1], "tension": real[2], "anchor_h": real[3],
           "anchor_v": real[4], "laid_length": real[5], "k": k, "touchdown": flags[0],
           "slack": flags[1], "regime": _REGIME_NAMES[code], "ok": flags[2],
           "iterations": iters}
    if shape == iters.shape:
        return sol
    return {key: val.reshape(shape + val.shape[1:]) for key, val in sol.items()}


def _outputs(todo, h, v, done, slack, full):
    """Flat output arrays of :func:`solve` from the iterated lines and the slack ones.

    ``todo`` indexes (or slices) the iterated lines (solution ``h``, ``v``, ``done``);
    ``full`` = (Z, L, EA, w) of all lines. ``k`` is the inverse of the Jacobian at the
    returned ``(H, V)``.
    """
    n = slack.size
    length, ea, w = (a[todo] for a in full[1:])
    _, _, jxh, jxv, jzv = profile(h, v, length, ea, w)
    det = jxh * jzv - jxv * jxv
    k = np.zeros((n, 2, 2))
    k[todo] = (np.stack([jzv, -jxv, -jxv, jxh], axis=-1) * (done / det)[:, None]
               ).reshape(-1, 2, 2)
    hh, vv, laid = np.zeros(n), np.zeros(n), np.zeros(n)
    hh[todo], vv[todo] = h, v * done
    laid[todo] = np.maximum(w * length - v, 0.0) / np.where(w > 0.0, w, 1.0) * done
    ok = slack.copy()
    ok[todo] = done
    touchdown = slack.copy()
    touchdown[todo] = done & (v < w * length)
    # fully slack: H = 0, V = w L_h (module docstring, case d)
    z_s, l_s, ea_s, w_s = (a[slack] for a in full)
    lh = _hanging_length(z_s, ea_s, w_s)
    vv[slack] = w_s * lh
    k[slack, 1, 1] = w_s / (1.0 + w_s * lh / ea_s)
    laid[slack] = np.where(w_s > 0.0, l_s - lh, 0.0)
    regime = np.full(n, REGIMES[0], dtype=f"<U{max(map(len, REGIMES))}")
    regime[touchdown] = REGIMES[1]
    regime[slack] = REGIMES[2]
    anchor_v = np.maximum(vv - full[3] * full[1], 0.0) * (ok & ~slack)
    return {"h": hh, "v": vv, "tension": np.hypot(hh, vv), "anchor_h": hh.copy(),
            "anchor_v": anchor_v, "laid_length": laid, "k": k, "touchdown": touchdown,
            "slack": slack, "regime": regime, "ok": ok, "iterations": np.zeros(n, np.int64)}


def fairlead_force_and_stiffness(*, anchor: ArrayLike, fairlead: ArrayLike,
                                 length: ArrayLike, ea: ArrayLike, w: ArrayLike,
                                 h0: ArrayLike | None = None, v0: ArrayLike | None = None,
                                 tol: float = DEFAULT_TOL,
                                 maxiter: int = DEFAULT_MAXITER) -> dict:
    """Force of each line on its fairlead and the 3x3 stiffness, from 3-D end positions.

    With ``u`` the horizontal unit vector from anchor to fairlead, ``X`` the horizontal
    span and ``k`` the in-plane stiffness of :func:`solve`, the force on the fairlead is
    ``f = -(H u, V)`` and the stiffness ``K = -df/dx_fairlead`` is [MP]::

        K = [[k_hh u u^T + (H/X)(I - u u^T),  k_hz u],
             [k_vx u^T,                       k_vz ]]

    (``H/X`` is the exact out-of-plane term). At ``X = 0`` the line is vertical,
    ``H = 0``, the cross terms vanish and ``H/X`` is replaced by its limit ``k_hh``
    (the lateral stiffness ``1/k_lat = ln(V/V_A)/w + L/EA``), so ``K`` is continuous.

    Parameters
    ----------
    anchor, fairlead : array_like, (..., 3)
        End positions in global axes, z up [m]; the anchor lies on the (flat) seabed.
    length, ea, w : array_like
        Unstretched length [m], axial stiffness [N], submerged weight [N/m], broadcast
        against the leading axes of the positions.
    h0, v0, tol, maxiter
        Passed to :func:`solve`.

    Returns
    -------
    dict
        ``force`` (..., 3) [N]; ``stiffness`` (..., 3, 3) [N/m]; ``taut_excess``
        ``V - w L`` [N] (> 0 when the anchor is pulled up); and every output of
        :func:`solve` (``h``, ``v``, ``tension``, ``k``, ``ok``, ...). Lines with
        ``ok = False`` get zero force and stiffness.
    """
    rel = np.asarray(fairlead, dtype=float) - np.asarray(anchor, dtype=float)
    shape, inp = _pack(length, ea, w, np.nan if h0 is None else h0,
                       np.nan if v0 is None else v0, shape=rel.shape[:-1])
    rel_b = np.empty(shape + (3,))
    rel_b[...] = rel
    out, failed, force, stiffness = ck.fairlead_lines(rel_b.reshape(-1, 3), inp, float(tol),
                                                      int(maxiter))
    _warn(failed, inp.shape[1], maxiter)
    sol = _solution(out, shape)
    return {**sol, "force": force.reshape(shape + (3,)),
            "stiffness": stiffness.reshape(shape + (3, 3)),
            "taut_excess": out[0][6].reshape(shape)}


def _fairlead_numpy(anchor, fairlead, length, ea, w, h0=None, v0=None, tol=DEFAULT_TOL,
                    maxiter=DEFAULT_MAXITER) -> dict:
    """:func:`fairlead_force_and_stiffness` in numpy (the reference of the kernel)."""
    rel = np.asarray(fairlead, dtype=float) - np.asarray(anchor, dtype=float)
    span = np.hypot(rel[..., 0], rel[..., 1])
    sol = _solve_numpy(span, rel[..., 2], length, ea, w, h0, v0, tol, maxiter)
    span = np.broadcast_to(span, sol["h"].shape)
    rel = np.broadcast_to(rel, sol["h"].shape + (3,))
    vertical = span <= 0.0
    x_safe = np.where(vertical, 1.0, span)
    u = np.where(vertical[..., None], np.array([1.0, 0.0]), rel[..., :2] / x_safe[..., None])
    k = sol["k"]
    h_over_x = np.where(vertical, k[..., 0, 0], sol["h"] / x_safe)
    uu = u[..., :, None] * u[..., None, :]
    stiffness = np.zeros(sol["h"].shape + (3, 3))
    stiffness[..., :2, :2] = (k[..., 0, 0, None, None] * uu
                              + h_over_x[..., None, None] * (np.eye(2) - uu))
    stiffness[..., :2, 2] = k[..., 0, 1, None] * u
    stiffness[..., 2, :2] = k[..., 1, 0, None] * u
    stiffness[..., 2, 2] = k[..., 1, 1]
    force = np.concatenate([-sol["h"][..., None] * u, -sol["v"][..., None]], axis=-1)
    w_b = np.broadcast_to(np.asarray(w, dtype=float), span.shape)
    l_b = np.broadcast_to(np.asarray(length, dtype=float), span.shape)
    ok = sol["ok"][..., None]
    return {**sol, "force": np.where(ok, force, 0.0),
            "stiffness": np.where(ok[..., None], stiffness, 0.0),
            "taut_excess": np.where(sol["ok"], sol["v"] - w_b * l_b, 0.0)}
