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
:mod:`fowt_mdo.physics.mooring.catenary_kernel` (which defines the iteration's constants
``STEP_SHRINK``, ``H_FLOOR``, ``SERIES_X``, ``GUESS_ITER``); its numpy formulation is the tests' oracle
(``tests/oracles/catenary_numpy.py``).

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

from fowt_mdo.physics.mooring import catenary_kernel as ck
from fowt_mdo.physics.mooring.catenary_kernel import REGIMES

logger = logging.getLogger(__name__)

#: default closure tolerance, relative to max(L, chord)
DEFAULT_TOL = 1.0e-10
#: default Newton iteration limit
DEFAULT_MAXITER = 50
_REGIME_NAMES = np.array(REGIMES)  # indexed by the kernel's regime codes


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


def fairlead_force_and_stiffness(*, anchor: ArrayLike, fairlead: ArrayLike,
                                 length: ArrayLike, ea: ArrayLike, w: ArrayLike,
                                 h0: ArrayLike | None = None, v0: ArrayLike | None = None,
                                 tol: float = DEFAULT_TOL,
                                 maxiter: int = DEFAULT_MAXITER) -> dict:
    """Force of each line on its fairlead and the 3x3 stiffness, from 3-D end positions.

    With ``u`` the horizontal unit vector from anchor to fairlead, ``X`` the horizontal
    span and ``k`` the in-plane stiffness of :func:`solve`, the force on the fairlead is
    ``f = -(H u, V)`` and the stiffness ``K = -df/dx_fairlead`` is that of
    :func:`.catenary_kernel.fairlead_stiffness` [MP] (``H/X`` the exact out-of-plane term).
    At ``X = 0`` the line is vertical, ``H = 0``, the cross terms vanish and ``H/X`` is
    replaced by its limit ``k_hh`` (the lateral stiffness ``1/k_lat = ln(V/V_A)/w + L/EA``),
    so ``K`` is continuous.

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


