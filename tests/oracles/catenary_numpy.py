"""The numpy formulation of :mod:`fowt_mdo.physics.mooring.catenary`: the reference of its compiled kernel.

The equations, the Newton iteration, the initial guesses and the limiting cases are those
of the :mod:`fowt_mdo.physics.mooring.catenary` module docstring, evaluated over whole arrays with numpy.
:mod:`fowt_mdo.physics.mooring.catenary_kernel` repeats these formulas line by line in the same operation
order; ``tests/test_catenary.py`` checks that the two agree over random lines of every
regime to bounds of a few ulp of the force scale (not bit for bit: numpy's SIMD
transcendentals on AVX-512 CPUs differ from the C library's in the last bit). Nothing in the model calls
this module: it is kept so that the compiled code has an independent, readable reference.
"""

from __future__ import annotations

import logging

import numpy as np

from fowt_mdo.physics.mooring.catenary import DEFAULT_MAXITER, DEFAULT_TOL
from fowt_mdo.physics.mooring.catenary_kernel import (
    GUESS_ITER,
    H_FLOOR,
    REGIMES,
    SERIES_X,
    STEP_SHRINK,
)

logger = logging.getLogger(__name__)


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


def hanging_length(height, ea, w):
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
    heavy = (w > 0.0) & (span <= length - hanging_length(height, ea, w))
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


def solve(span, height, length, ea, w, h0=None, v0=None, tol=DEFAULT_TOL,
                 maxiter=DEFAULT_MAXITER) -> dict:
    """:func:`fowt_mdo.physics.mooring.catenary.solve` in numpy over whole arrays (the kernel's reference)."""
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
    lh = hanging_length(z_s, ea_s, w_s)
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

def fairlead_force_and_stiffness(anchor, fairlead, length, ea, w, h0=None, v0=None, tol=DEFAULT_TOL,
                    maxiter=DEFAULT_MAXITER) -> dict:
    """:func:`.catenary.fairlead_force_and_stiffness` in numpy (the kernel's reference)."""
    rel = np.asarray(fairlead, dtype=float) - np.asarray(anchor, dtype=float)
    span = np.hypot(rel[..., 0], rel[..., 1])
    sol = solve(span, rel[..., 2], length, ea, w, h0, v0, tol, maxiter)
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
