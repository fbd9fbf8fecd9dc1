"""Compiled (numba) kernel of :mod:`fowt_mdo.physics.mooring.catenary`: the whole solve, one line at a time.

The numpy formulation (``tests/oracles/catenary_numpy.py``) costs ~50 numpy calls per solve whatever the
number of lines (~1 ms for the 3-4 lines of one design), while the mooring statics call it
at every Newton iterate. :func:`solve_lines` does, per line in one compiled loop, what the
numpy code does over arrays: the classification (:func:`.catenary._feasible`,
:func:`.catenary._fully_slack`), the start (:func:`.catenary._chord_tension`,
:func:`.catenary._touchdown_guess`), the Newton iteration (:func:`.catenary._newton`,
:func:`.catenary._step_limit`, :func:`.catenary.profile`) and the outputs
(:func:`.catenary._outputs`). :func:`fairlead_lines` adds the 3-D force and stiffness of
:func:`.catenary.fairlead_force_and_stiffness`.

Decisions
---------
* The same formulas in the same operation order, no fast-math (no FMA contraction, no
  reassociation); ``np.maximum``/``np.minimum``/``np.clip`` by :func:`_max`, :func:`_min`
  with numpy's NaN propagation; ``t**3`` as ``t ** 3.0`` (``pow``, as numpy's ``power``),
  ``t**2`` as ``t * t`` (numpy's ``square``). numba calls the C library's ``log``, ``exp``,
  ``log1p``, ``pow``; numpy calls the same functions on CPUs without AVX-512, where the
  two paths give the same bits, but its own SIMD versions on AVX-512 CPUs, which differ
  in the last bit. ``tests/test_catenary.py`` therefore compares them to stated bounds in
  ulp of each output's scale (forces: of ``T + EA``), and checks that the bounds hold
  against a numpy formulation whose transcendentals are one ulp off.
* Each line is iterated alone, so a line's result does not depend on the others.
* The outputs are allocated in the kernel and returned as a tuple; the regime is an int8
  code, turned into strings by the caller.

* Inputs packed into one (7, n) array and outputs grouped into five arrays (the rows of
  ``real`` and ``flags`` are the dict's arrays): numba's dispatch costs ~1 us per argument
  and per returned array, ``np.broadcast_to``/``np.broadcast_shapes`` ~5 us each; the first
  version (7 input and 11 output arrays, ``np.broadcast_to``) took 100 us for 4 lines.
* ``error_model="numpy"``: a division by zero gives inf/NaN as in numpy (the Newton step
  falls back as there) instead of raising ``ZeroDivisionError``.

Measured (2-core AMD EPYC, znver1, numba 0.68; medians, numpy path -> kernel):
``catenary.solve`` 4 lines 1.03 ms -> 31 us, 1024 lines 2.63 -> 1.03 ms;
``fairlead_force_and_stiffness`` 4 lines 1.16 ms -> 42 us, 1024 lines 2.95 -> 1.06 ms;
``mooring.at_offset`` one design 2.70 -> 0.61 ms ('tlp'), 1.88 -> 0.61 ms ('slack'),
256 designs 6.5 -> 3.7 ms ('tlp'), 5.2 -> 3.3 ms ('slack'). Over 100 000 random lines of
all regimes (cold, warm-started, ``maxiter = 3``) every output was identical to the
numpy path on that CPU (AVX2). ``cache=True`` stores the compiled code in
``__pycache__``: the first call in a new environment compiles it (6.4 s, ``solve`` and
``fairlead_force_and_stiffness``), later processes load it (0.46 s at the first call).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# the constants of fowt_mdo.physics.mooring.catenary (imported from there would be circular; the tests
# check that they agree)
STEP_SHRINK = 0.1
H_FLOOR = 1.0e-15
SERIES_X = 1.0e-6
GUESS_ITER = 3
#: regime codes (indices into fowt_mdo.physics.mooring.catenary.REGIMES)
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
    """:func:`.catenary.profile` of one line: ``x, z, dX/dH, dX/dV, dZ/dV``."""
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
    """:func:`.catenary._initial_guess` of one line (sagging string, else touchdown)."""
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
    """:func:`.catenary._newton` of one line: ``h, v, converged, iterations``."""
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
def fairlead_lines(rel, inp, tol, maxiter):
    """:func:`solve_lines` from fairlead-minus-anchor vectors ``rel`` (n, 3) and ``inp``
    (5, n): length, EA, w, h0, v0. ``real`` gets a 7th row ``taut_excess``; also returns
    the 3-D ``force`` (n, 3) and ``stiffness`` (n, 3, 3) of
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
        u = (u0, u1)
        for a in range(2):
            for b in range(2):
                uu = u[a] * u[b]
                stiff[i, a, b] = k[i, 0, 0] * uu + hox * ((1.0 if a == b else 0.0) - uu)
            stiff[i, a, 2] = k[i, 0, 1] * u[a]
            stiff[i, 2, a] = k[i, 1, 0] * u[a]
        stiff[i, 2, 2] = k[i, 1, 1]
        force[i, 0], force[i, 1], force[i, 2] = -h * u0, -h * u1, -v
        real[6, i] = v - inp[2, i] * inp[0, i]
    return out, failed, force, stiff
