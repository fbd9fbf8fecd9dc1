"""Compiled (numba) kernel of :mod:`fowt_mdo.physics.mooring.catenary`: the whole solve, one
line at a time, and the 3x3 fairlead stiffness.

:func:`solve_lines` does, per line in one compiled loop, the classification (infeasible,
fully slack), the start (sagging string, else touchdown), the Newton iteration on
``(H, V)`` with the step limit and the outputs of :func:`.catenary.solve`;
:func:`fairlead_lines` adds the 3-D force and stiffness of
:func:`.catenary.fairlead_force_and_stiffness` (:func:`fairlead_stiffness`, also the
stiffness of MoorPy's lines in :mod:`.lines`). The equations are those of the
:mod:`.catenary` module docstring; this module defines the iteration's constants.

* No fast-math (no FMA contraction, no reassociation); ``max``/``min`` by :func:`_max`,
  :func:`_min` with numpy's NaN propagation; ``t**3`` as ``t ** 3.0`` (``pow``), ``t**2`` as
  ``t * t``. The C library's ``log``, ``exp``, ``log1p``, ``pow``. The numpy formulation of
  the same operations is the tests' oracle (``tests/oracles/catenary_numpy.py``):
  ``tests/test_catenary.py`` compares them to stated bounds in ulp of each output's scale
  (forces: of ``T + EA``), also against a numpy formulation whose transcendentals are one
  ulp off (numpy's SIMD transcendentals on AVX-512 CPUs differ from the C library's in the
  last bit).
* Each line is iterated alone, so a line's result does not depend on the others.
* Inputs packed into one (7, n) array and outputs grouped into five arrays (the rows of
  ``real`` and ``flags`` are the dict's arrays; the regime an int8 code): numba's dispatch
  costs ~1 us per argument and per returned array.
* ``error_model="numpy"``: a division by zero gives inf/NaN as in numpy (the Newton step
  falls back) instead of raising ``ZeroDivisionError``.
* ``cache=True`` stores the compiled code in ``__pycache__``: the first call in a new
  environment compiles it, later processes load it (``benchmarks/history_physics.md``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: a Newton step is shortened so that H and V keep at least this fraction of their value
STEP_SHRINK = 0.1
#: floor of H / V where the anchor end carries no vertical load (touchdown)
H_FLOOR = 1.0e-15
#: below this argument log1p(x)/x is replaced by its series 1 - x/2 + x^2/3
SERIES_X = 1.0e-6
#: Newton steps of each of the two initial guesses (sagging string, touchdown)
GUESS_ITER = 3
#: names of the line states, indexed by the regime codes below
REGIMES = ("suspended", "touchdown", "slack", "infeasible")
SUSPENDED, TOUCHDOWN, SLACK, INFEASIBLE = 0, 1, 2, 3


@njit(cache=True, inline="always", error_model="numpy")
def _max(a, b):
    """``np.maximum`` of two floats (NaN propagates)."""
    return a if (a >= b or a != a) else b


@njit(cache=True, inline="always", error_model="numpy")
def _min(a, b):
    """``np.minimum`` of two floats (NaN propagates)."""
    return a if (a <= b or a != a) else b


@njit(cache=True, inline="always", error_model="numpy")
def _finite(a):
    return not (math.isinf(a) or math.isnan(a))


@njit(cache=True, inline="always", error_model="numpy")
def _log1p_over_x(x):
    if x < SERIES_X:
        return 1.0 - x * (0.5 - x / 3.0)
    return math.log1p(x) / x


@njit(cache=True, error_model="numpy")
def profile(h, v, length, ea, w):
    """Fairlead offsets of one line at tensions ``(h, v)`` and their Jacobian (the
    :mod:`.catenary` module docstring): ``x, z, dX/dH, dX/dV = dZ/dH, dZ/dV``."""
    w_safe = w if w > 0.0 else 1.0
    laid = _max(w * length - v, 0.0) / w_safe
    ls = length - laid
    va = _max(v - w * length, 0.0)
    if not va > 0.0:
        h = _max(h, H_FLOOR * v)
    tf = math.hypot(h, v)
    ta = math.hypot(h, va)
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


@njit(cache=True, inline="always", error_model="numpy")
def _hanging_length(height, ea, w):
    return 2.0 * height / (1.0 + math.sqrt(1.0 + 2.0 * w * height / ea))


@njit(cache=True, error_model="numpy")
def _initial_guess(span, height, length, ea, w):
    """Start of the iteration (the :mod:`.catenary` module docstring): a taut string along
    the chord with a parabolic sag, else the inelastic catenary touching down."""
    chord = math.hypot(span, height)
    ws = w * span
    c = ws * ws * chord / 24.0
    t_bar = ea * (chord / length - 1.0)
    gap = _max(length - chord, 1.0e-3 * length)
    t = _max(_max(t_bar, math.sqrt(c / gap)), 1.0e-9 * (ea + w * length))
    for _ in range(GUESS_ITER):
        f = length * (1.0 + t / ea) - chord - c / (t * t)
        t = _max(t - f / (length / ea + 2.0 * c / t ** 3.0), STEP_SHRINK * t)
    h = t * span / chord
    v = t * height / chord + 0.5 * w * length
    if v < w * length:
        d = _max(length - span, 1.0e-3 * height)
        u = math.log(2.0 * height ** 3.0 / (9.0 * d * d))
        for _ in range(GUESS_ITER):
            a = math.exp(u)
            s = math.sqrt(height * (height + 2.0 * a))
            e = height / a
            acosh = math.log1p(e + math.sqrt(e * (2.0 + e)))
            u -= _min(_max((s - a * acosh - d) / (a * (2.0 * height / s - acosh)), -2.0), 2.0)
        a = math.exp(u)
        h, v = w * a, w * _min(math.sqrt(height * (height + 2.0 * a)), length)
    return h, v


@njit(cache=True, inline="always", error_model="numpy")
def _step_limit(value, step):
    if value + step < STEP_SHRINK * value:
        return (1.0 - STEP_SHRINK) * value / -step
    return 1.0


@njit(cache=True, error_model="numpy")
def _newton(span, height, length, ea, w, h, v, tol, maxiter):
    """Newton's method on ``(H, V)`` of one line with the step limit: ``h, v, converged,
    iterations``."""
    sc = tol * _max(length, math.hypot(span, height))
    if not (_finite(h) and _finite(v)):
        return h, v, False, 0
    for it in range(maxiter):
        x, z, jxh, jxv, jzv = profile(h, v, length, ea, w)
        ex, ez = x - span, z - height
        det = jxh * jzv - jxv * jxv
        dh, dv = (jxv * ez - jzv * ex) / det, (jxv * ex - jxh * ez) / det
        bad = not (_finite(dh) and _finite(dv))
        alpha = _min(_step_limit(h, dh), _step_limit(v, dv))
        if bad:
            h = STEP_SHRINK * h
        else:
            h, v = h + alpha * dh, v + alpha * dv
        if abs(ex) <= sc and abs(ez) <= sc and not bad:
            return h, v, True, it + 1
    return h, v, False, maxiter


@njit(cache=True, inline="always", error_model="numpy")
def _line(i, x, z, ell, e, wi, h, v, tol, maxiter, out):
    """Solve line ``i`` (span, height, length, EA, w, warm start), write its outputs into
    ``out`` (:func:`_allocate`); returns 1 if iterated and not converged."""
    real, k, flags, code, iters = out
    feasible = (_finite(x + z + ell + e + wi) and ell > 0.0 and e > 0.0 and z > 0.0
                and x >= 0.0 and wi >= 0.0)
    for a in range(2):
        for b in range(2):
            k[i, a, b] = 0.0
    failed = 0
    hh, vv, ld, good, down, is_slack, c, n_it = 0.0, 0.0, 0.0, False, False, False, 0, 0
    if not feasible:
        c = INFEASIBLE
    elif ((wi > 0.0 and x <= ell - _hanging_length(z, e, wi))
          or (wi == 0.0 and math.hypot(x, z) <= ell)):
        lh = _hanging_length(z, e, wi)
        vv = wi * lh
        k[i, 1, 1] = wi / (1.0 + wi * lh / e)
        ld = ell - lh if wi > 0.0 else 0.0
        good, down, is_slack, c = True, True, True, SLACK
    else:
        if not (h >= 0.0 and v > 0.0):
            h, v = _initial_guess(x, z, ell, e, wi)
        h, v, done, n_it = _newton(x, z, ell, e, wi, h, v, tol, maxiter)
        done = done and _finite(h) and _finite(v)
        failed = 0 if done else 1
        fd = 1.0 if done else 0.0
        hh, vd = (h, v) if done else (0.0, 1.0)
        _, _, jxh, jxv, jzv = profile(hh, vd, ell, e, wi)
        f = fd / (jxh * jzv - jxv * jxv)
        k[i, 0, 0], k[i, 0, 1], k[i, 1, 0], k[i, 1, 1] = jzv * f, -jxv * f, -jxv * f, jxh * f
        vv = vd * fd
        ld = _max(wi * ell - vd, 0.0) / (wi if wi > 0.0 else 1.0) * fd
        good, down = done, done and vd < wi * ell
        c = TOUCHDOWN if down else SUSPENDED
    real[0, i], real[1, i], real[2, i] = hh, vv, math.hypot(hh, vv)
    real[3, i], real[5, i] = hh, ld
    real[4, i] = _max(vv - wi * ell, 0.0) * (1.0 if (good and not is_slack) else 0.0)
    flags[0, i], flags[1, i], flags[2, i] = down, is_slack, good
    code[i], iters[i] = c, n_it
    return failed


@njit(cache=True, inline="always", error_model="numpy")
def _allocate(n, rows):
    return (np.empty((rows, n)), np.empty((n, 2, 2)), np.empty((3, n), np.bool_),
            np.empty(n, np.int8), np.empty(n, np.int64))


@njit(cache=True, error_model="numpy")
def solve_lines(inp, tol, maxiter):
    """All lines of ``inp`` (7, n): span, height, length, EA, w, h0, v0 (NaN: cold start).

    Returns ``(real, k, flags, code, iterations)`` and the number of iterated lines that
    did not converge: ``real`` (6, n) rows ``h, v, tension, anchor_h, anchor_v,
    laid_length``; ``k`` (n, 2, 2); ``flags`` (3, n) rows ``touchdown, slack, ok``; the
    regime ``code`` (n,) int8; ``iterations`` (n,). One array per group: each returned
    array costs ~1 us of boxing.
    """
    n = inp.shape[1]
    out = _allocate(n, 6)
    failed = 0
    for i in range(n):
        failed += _line(i, inp[0, i], inp[1, i], inp[2, i], inp[3, i], inp[4, i], inp[5, i],
                        inp[6, i], tol, maxiter, out)
    return out, failed


@njit(cache=True, error_model="numpy")
def fairlead_stiffness(u0, u1, h_over_x, k, out):
    """The 3x3 stiffness ``K = -df/dx_fairlead`` of a line into ``out`` [N/m]::

        K = [[k_hh u u^T + (H/X)(I - u u^T),  k_hz u],
             [k_vx u^T,                       k_vz ]]

    ``u = (u0, u1)`` the horizontal unit vector from anchor to fairlead, ``h_over_x`` the
    out-of-plane term ``H/X`` (exact; its limit ``k_hh`` for a vertical line, ``u = (1, 0)``),
    ``k`` (2, 2) the in-plane stiffness ``[[dH/dX, dH/dZ], [dV/dX, dV/dZ]]`` (MoorPy 1.3,
    ``moorpy/Catenary.py``).
    """
    u = (u0, u1)
    for a in range(2):
        for b in range(2):
            uu = u[a] * u[b]
            out[a, b] = k[0, 0] * uu + h_over_x * ((1.0 if a == b else 0.0) - uu)
        out[a, 2] = k[0, 1] * u[a]
        out[2, a] = k[1, 0] * u[a]
    out[2, 2] = k[1, 1]


@njit(cache=True, error_model="numpy")
def fairlead_lines(rel, inp, tol, maxiter):
    """:func:`solve_lines` from fairlead-minus-anchor vectors ``rel`` (n, 3) and ``inp``
    (5, n): length, EA, w, h0, v0. ``real`` gets a 7th row ``taut_excess``; also returns
    the 3-D ``force`` (n, 3) and ``stiffness`` (n, 3, 3) (:func:`fairlead_stiffness`) of
    :func:`.catenary.fairlead_force_and_stiffness` (zero where not ok)."""
    n = rel.shape[0]
    out = _allocate(n, 7)
    real, k, ok = out[0], out[1], out[2][2]
    force, stiff = np.zeros((n, 3)), np.zeros((n, 3, 3))
    failed = 0
    for i in range(n):
        x = math.hypot(rel[i, 0], rel[i, 1])
        failed += _line(i, x, rel[i, 2], inp[0, i], inp[1, i], inp[2, i], inp[3, i],
                        inp[4, i], tol, maxiter, out)
        real[6, i] = 0.0
        if not ok[i]:
            continue
        h, v = real[0, i], real[1, i]
        if x <= 0.0:
            u0, u1, hox = 1.0, 0.0, k[i, 0, 0]
        else:
            u0, u1, hox = rel[i, 0] / x, rel[i, 1] / x, h / x
        fairlead_stiffness(u0, u1, hox, k[i], stiff[i])
        force[i, 0], force[i, 1], force[i, 2] = -h * u0, -h * u1, -v
        real[6, i] = v - inp[2, i] * inp[0, i]
    return out, failed, force, stiff
