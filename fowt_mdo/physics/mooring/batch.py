"""Batched line solves of the mooring block: every line of every design in one call.

:mod:`.system` hands this module flat arrays of lines (all designs x all groups) and gets
back flat arrays of fairlead forces, 3x3 stiffnesses and tensions, or of unstretched
lengths for a pretension. Two engines, chosen by ``line_solver``, solve the catenary:

``"numpy"``
    :mod:`.catenary`, the compiled elastic catenary (one call for all lines; agrees with
    MoorPy to ~1e-10 of the tension).
``"moorpy"``
    MoorPy's catenary one line at a time (:func:`.lines.solve_line`,
    :func:`.lines.moorpy_catenaries`): the reference the tests compare the other with, and
    the lines of :func:`.moorpy_system.build_system`.

Length for a pretension (both engines)
--------------------------------------
Vertical lines (``X < VERTICAL_RATIO Z``) use the closed form :func:`.lines.tendon_length`
and need ``T_0 > w L``; other lines need ``T_0`` above the hanging weight ``w L_hang``
(:func:`.lines.hanging_length`). Then, for all unfinished lines at once, Newton on
``g(L) = ln T_F(L) - ln T_0`` inside the bracket ``[0, X + L_hang]`` narrowed by the signs
of ``g`` seen so far (a step leaving it is replaced by bisection), each iterate one
warm-started catenary solve of the engine, until ``|g| < LENGTH_RTOL``. The slope is
analytic: at fixed ends, ``d(H, V)/dL = -k d(X, Z)/dL`` with the in-plane stiffness ``k``
and, at fixed tensions, ``dX/dL = H/T_A + H/EA``, ``dZ/dL = V_A/T_A + V_A/EA``
(``V_A = max(V - w L, 0)``, ``T_A = |(H, V_A)|``; touchdown: ``dX/dL = 1 + H/EA``,
``dZ/dL = 0``), so ``d ln T_F/dL = (H dH/dL + V dV/dL)/T_F^2``. Start: the inverse
catenary touching down [J 2-38, closed form] where it is consistent (``V <= w L``), else a
taut string with parabolic sag carrying the mean tension ``T_0 - w Z/2``.

References
----------
[J]  J. Jonkman, *Dynamics modeling and loads analysis of an offshore floating wind
     turbine*, NREL/TP-500-41958, 2007 (elastic catenary with seabed contact).
"""

from __future__ import annotations

import logging
from typing import NamedTuple

import numpy as np

from fowt_mdo.physics.mooring import catenary
from fowt_mdo.physics.mooring.lines import (
    VERTICAL_RATIO,
    hanging_length,
    hanging_weight_reason,
    moorpy_catenaries,
    slack_tendon_reason,
    solve_line,
    straight_spring,
    tendon_length,
)

logger = logging.getLogger(__name__)

#: names of the line solvers (engines) of the mooring block
LINE_SOLVERS = ("numpy", "moorpy")
#: tolerance on ln(T_F/T_0) of the unstretched length that gives the pretension, and the
#: iteration limit
LENGTH_RTOL = 1.0e-9
MAX_LENGTH_ITER = 60
#: relative margin of the pretension above the hanging weight for a catenary to exist
HANGING_MARGIN = 1.0e-9


def _numpy_catenaries(span, height, length, lt, h0, v0) -> dict:
    """The compiled catenary of ``m`` lines (``"numpy"`` engine of the length iteration)."""
    return catenary.solve(span=span, height=height, length=length, ea=lt["EA"], w=lt["w"],
                          h0=h0, v0=v0)


#: the catenary of each engine for the length iteration: (span, height, length, lt, h0, v0)
#: -> dict with h, v, tension, k, ok, slack
_CATENARIES = {"numpy": _numpy_catenaries, "moorpy": moorpy_catenaries}


class LineBatch(NamedTuple):
    """Static solutions of ``m`` lines (global axes), as :class:`.lines.LineSolution`."""

    force: np.ndarray        #: (m, 3) force of each line on its fairlead [N]
    stiffness: np.ndarray    #: (m, 3, 3) -d force / d fairlead position [N/m]
    tension: np.ndarray      #: (m,) fairlead tension [N]
    taut_excess: np.ndarray  #: (m,) V_fairlead - w L [N]
    error: np.ndarray        #: (m,) object array of str, '' where the catenary converged


def check_line_solver(line_solver: str) -> None:
    """Raise ``ValueError`` unless ``line_solver`` is one of ``LINE_SOLVERS``."""
    if line_solver not in LINE_SOLVERS:
        raise ValueError(f"line_solver {line_solver!r} is not one of {LINE_SOLVERS}")


def solve_lines(fairlead, anchor, length, lt, line_solver) -> LineBatch:
    """Force, stiffness and tension of ``m`` lines between anchors and fairleads.

    Parameters
    ----------
    fairlead, anchor : (m, 3) global positions [m]; the anchors lie on the seabed.
    length : (m,) unstretched lengths [m].
    lt : dict
        Line properties, :func:`fowt_mdo.physics.mooring.lines.line_type`.
    line_solver : {'numpy', 'moorpy'}

    Returns
    -------
    LineBatch
        Never raises: a line without a catenary solution gets the finite straight elastic
        member of :func:`fowt_mdo.physics.mooring.lines.straight_spring` and an error string.
    """
    check_line_solver(line_solver)
    fairlead, anchor = np.asarray(fairlead, float), np.asarray(anchor, float)
    length = np.asarray(length, float)
    if line_solver == "moorpy":
        return _stack([solve_line(f, a, ell, lt) for f, a, ell in zip(fairlead, anchor, length)])
    sol = catenary.fairlead_force_and_stiffness(anchor=anchor, fairlead=fairlead,
                                                length=length, ea=lt["EA"], w=lt["w"])
    out = LineBatch(sol["force"], sol["stiffness"], sol["tension"], sol["taut_excess"],
                    np.full(length.shape, "", dtype=object))
    for i in np.flatnonzero(~sol["ok"]):
        rel = fairlead[i] - anchor[i]
        if rel[2] > 0.0 and length[i] > 0.0:
            line = straight_spring(rel, length[i], lt, "catenary did not converge (numpy "
                                   f"catenary, {catenary.DEFAULT_MAXITER} Newton iterations)")
        else:
            line = straight_spring(rel, max(length[i], 1e-6), lt, "fairlead not above the anchor")
        for field, val in zip(LineBatch._fields, line):
            getattr(out, field)[i] = val
    return out


def _stack(lines) -> LineBatch:
    """One :class:`LineBatch` from a list of ``LineSolution`` (possibly empty)."""
    m = len(lines)
    return LineBatch(np.reshape(np.array([s.force for s in lines], float), (m, 3)),
                     np.reshape(np.array([s.stiffness for s in lines], float), (m, 3, 3)),
                     np.array([s.tension for s in lines], float),
                     np.array([s.taut_excess for s in lines], float),
                     np.array([s.error for s in lines], dtype=object))


def lengths_for_pretension(xf, zf, pretension, lt, line_solver):
    """Unstretched lengths whose fairlead tension is ``pretension`` (``m`` lines).

    Parameters
    ----------
    xf, zf : (m,) horizontal span and height of the fairlead above the anchor [m].
    pretension : (m,) fairlead tension [N] (positive).
    lt : dict
        Line properties, :func:`fowt_mdo.physics.mooring.lines.line_type`.
    line_solver : {'numpy', 'moorpy'}

    Returns
    -------
    length : (m,) [m]; the fallback ``chord/(1 + T_0/EA)`` where impossible.
    v_fair : (m,) vertical fairlead tension [N] (``T_0`` for a tendon, ``T_0 Z/chord`` on
        a catenary's fallback).
    reason : list of str
        '' where a solution exists, else why not (the same words on both paths).
    """
    check_line_solver(line_solver)
    xf, zf, t0 = (np.asarray(a, float) for a in (xf, zf, pretension))
    ea, w = lt["EA"], lt["w"]
    chord = np.hypot(xf, zf)
    length, v_fair = chord / (1.0 + t0 / ea), t0 * zf / chord
    reason = [""] * xf.size
    vertical = xf < VERTICAL_RATIO * zf
    tendon = tendon_length(zf, t0, lt)
    v_fair[vertical] = t0[vertical]
    hold = vertical & (t0 > w * tendon)
    length[hold] = tendon[hold]
    for i in np.flatnonzero(vertical & ~hold):
        reason[i] = slack_tendon_reason(t0[i], w * tendon[i])
    hang = hanging_length(zf, lt)
    too_low = ~vertical & (t0 <= w * hang * (1.0 + HANGING_MARGIN))
    for i in np.flatnonzero(too_low):
        reason[i] = hanging_weight_reason(t0[i], w * hang[i], lt)
    todo = np.flatnonzero(~vertical & ~too_low)
    if todo.size:
        ell, v, fail = _length_newton(xf[todo], zf[todo], t0[todo], lt, xf[todo] + hang[todo],
                                      _CATENARIES[line_solver])
        ok = fail == ""
        length[todo[ok]], v_fair[todo[ok]] = ell[ok], v[ok]
        for j in np.flatnonzero(~ok):
            reason[todo[j]] = fail[j]
    return length, v_fair, reason


def _length_guess(xf, zf, t0, lt):
    """Start of the length iteration (module docstring): touching down, else a taut string."""
    ea, w = lt["EA"], lt["w"]
    alpha, beta = t0 * t0 / (2.0 * ea * w), t0 / w
    gamma = np.maximum(beta + alpha - zf, 0.0)
    cos_phi = np.clip(2.0 * gamma / (beta + np.sqrt(beta * beta + 4.0 * alpha * gamma)),
                      1e-12, 1.0)
    h, v = t0 * cos_phi, t0 * np.sqrt(1.0 - cos_phi**2)
    touching = (xf + v / w - h / w * np.arcsinh(v / h)) / (1.0 + h / ea)
    chord = np.hypot(xf, zf)
    t_mid = np.maximum(t0 - 0.5 * w * zf, 0.5 * t0)
    string = (chord + (w * xf) ** 2 * chord / (24.0 * t_mid**2)) / (1.0 + t_mid / ea)
    return np.where(v <= w * touching, touching, string)


def _log_tension_slope(sol, length, lt):
    """``d ln T_F / dL`` at fixed ends from a catenary solution (module docstring)."""
    ea, w = lt["EA"], lt["w"]
    h, v, k = sol["h"], sol["v"], sol["k"]
    v_a = np.maximum(v - w * length, 0.0)
    t_a = np.hypot(h, v_a)
    suspended_part = np.where(t_a > 0.0, 1.0 / np.where(t_a > 0.0, t_a, 1.0), 0.0)
    dx = np.where(v_a > 0.0, h * suspended_part, 1.0) + h / ea
    dz = v_a * suspended_part + v_a / ea
    dh = -(k[:, 0, 0] * dx + k[:, 0, 1] * dz)
    dv = -(k[:, 1, 0] * dx + k[:, 1, 1] * dz)
    return (h * dh + v * dv) / (h * h + v * v)


def _length_newton(xf, zf, t0, lt, l_slack, catenaries):
    """Vectorised safeguarded Newton on ``ln T_F(L) = ln T_0`` (module docstring), each
    iterate one call of ``catenaries`` (an engine of :data:`_CATENARIES`).

    Returns the lengths, the vertical fairlead tensions and an error string per line
    ('' where converged).
    """
    ea = lt["EA"]
    m = xf.size
    chord = np.hypot(xf, zf)
    length = _length_guess(xf, zf, t0, lt)
    inside = (length > 0.0) & (length < l_slack)
    length = np.where(inside, length, np.minimum(chord / (1.0 + t0 / ea), 0.5 * (chord + l_slack)))
    lo, hi = np.zeros(m), l_slack.copy()
    h0, v0, v_out = np.full(m, np.nan), np.full(m, np.nan), np.full(m, np.nan)
    error = np.full(m, "no catenary solution (length iteration)", dtype=object)
    active = np.arange(m)
    for _ in range(MAX_LENGTH_ITER):
        if active.size == 0:
            break
        a = active
        sol = catenaries(xf[a], zf[a], length[a], lt, h0[a], v0[a])
        with np.errstate(divide="ignore", invalid="ignore"):
            gap = np.log(sol["tension"] / t0[a])
        done = sol["ok"] & (np.abs(gap) < LENGTH_RTOL)
        error[a[done]], v_out[a[done]] = "", sol["v"][done]
        error[a[~sol["ok"]]] = "no catenary solution (catenary did not converge)"
        go = sol["ok"] & ~done
        a, gap, ell = a[go], gap[go], length[a[go]]
        tight = gap > 0.0
        lo[a] = np.where(tight, ell, lo[a])
        hi[a] = np.where(tight, hi[a], ell)
        slope = _log_tension_slope({key: sol[key][go] for key in ("h", "v", "k")}, ell, lt)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(slope < 0.0, ell - gap / slope, np.nan)
        ok_step = (lo[a] < step) & (step < hi[a])
        length[a] = np.where(ok_step, step, 0.5 * (np.maximum(lo[a], 0.5 * chord[a]) + hi[a]))
        warm = ~sol["slack"][go]
        h0[a], v0[a] = np.where(warm, sol["h"][go], np.nan), np.where(warm, sol["v"][go], np.nan)
        active = a
    return length, v_out, error
