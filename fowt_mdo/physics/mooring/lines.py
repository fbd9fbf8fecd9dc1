"""Single mooring lines over MoorPy: line properties and the quasi-static catenary.

This module is the line-level half of the MoorPy adapter (``fowt_mdo.physics.mooring.system`` assembles
the eight-line system on the rigid hull; ``fowt_mdo.physics.mooring.batch`` runs the line solves
of many designs at once, with these functions on its ``"moorpy"`` path and the vectorised
``fowt_mdo.physics.mooring.catenary`` on its ``"numpy"`` path). Everything that touches ``moorpy`` lives
in this module and ``fowt_mdo.physics.mooring.system``.

Line properties
---------------
Every line has the minimum breaking load of the thesis, 3050 t ([T] 2.4.4,
``constants.LINE_BREAKING_LOAD``). The nominal diameter is the one at which MoorPy's
property scaling (``moorpy.helpers.getLineProps`` with ``MoorProps_default.yaml``) gives
that MBL for the material; ``EA``, mass, volumetric diameter and submerged weight follow
from the same scaling (sea water ``RHO_WATER``, gravity ``G``). Materials
(``constants.MOORING_LINE_MATERIAL``) and the resulting properties (MoorPy 1.3.0):

======  =========  ======  ==========  =========  =============================
kind    material   d_nom   EA          w (wet)    why
======  =========  ======  ==========  =========  =============================
tlp     wire       171 mm  2.84e9 N    1197 N/m   steel tendon; MoorPy has no
                                                  tube tendon, wire rope is its
                                                  steel member (EA = 97.1e9 d^2)
slack   wire       171 mm  2.84e9 N    1197 N/m   light enough: hanging weight
                                                  over 171 m is 21 t, below the
                                                  thesis's 47-54 t pretensions
taut    polyester  312 mm  4.19e8 N    166 N/m    taut synthetic rope, quasi-
                                                  static EA = 14 MBL
======  =========  ======  ==========  =========  =============================

R4 studless chain of the same MBL (195 mm, about 6.5 kN/m submerged) would hang 113 t
from a keel fairlead at 29 m draft in 200 m of water, more than twice the thesis's slack
pretensions, so the slack catenary uses wire rope. (The thesis's TLP stiffness, 70.4e6 N/m
in heave for eight 171 m tendons, implies EA of about 1.5e9 N, half of the wire's.)

Catenary
--------
``solve_line`` calls ``moorpy.Catenary.catenary`` (Jonkman's elastic catenary with seabed
contact, frictionless seabed ``SEABED_FRICTION``) for one line from its anchor on the
seabed (end A) to its fairlead (end B) and returns the force of the line on the fairlead
and the analytic 3x3 stiffness ``K = -df/dx_fairlead``::

    K = [[k_hh u u^T + (H/X)(I - u u^T),  k_hz u],
         [k_vx u^T,                       k_vz ]]

with ``u`` the horizontal unit vector from anchor to fairlead, ``X`` the horizontal span,
``H`` the horizontal tension and ``[[k_hh, k_hz], [k_vx, k_vz]]`` MoorPy's in-plane
fairlead stiffness (the inverse of the catenary Jacobian; ``H/X`` is the exact
out-of-plane term).

Nearly vertical lines (``X < VERTICAL_RATIO Z``, the TLP at zero offset) are special in
MoorPy 1.3: its vertical branch returns zero horizontal force for any span below the
threshold and uses the fairlead tension over the height as lateral stiffness. Here the
vertical tension comes from that branch (it is exact), while the horizontal force is
``H = k_lat X`` with the exact small-span limit of the elastic catenary::

    1/k_lat = ln(V_F / V_A)/w + L/EA,    V_A = V_F - w L

(``X = H/w [asinh(V_F/H) - asinh(V_A/H)] + H L/EA`` as ``H -> 0``); for a weightless line
this is ``T/L_stretched``, for the wire TLP it is about 2 % below ``T/L`` since the tension
falls by ``w L`` along the tendon.

References
----------
[T]  C. Tracy, *Parametric Design of Floating Wind Turbines*, S.M. thesis, MIT, 2007.
[MP] M. Hall et al., MoorPy 1.3 (NREL), ``moorpy/Catenary.py``, ``moorpy/helpers.py``,
     ``moorpy/library/MoorProps_default.yaml``.
[J]  J. Jonkman, *Dynamics modeling and loads analysis of an offshore floating wind
     turbine*, NREL/TP-500-41958, 2007 (elastic catenary with seabed contact).
"""

from __future__ import annotations

import contextlib
import functools
import io
import logging
import sys
from typing import NamedTuple

import numpy as np
from moorpy.Catenary import catenary
from moorpy.helpers import CatenaryError, getLineProps, loadLineProps
from scipy.optimize import brentq, root

from fowt_mdo.constants import (
    LINE_BREAKING_LOAD,
    MOORING_LINE_MATERIAL,
    MOORING_TYPES,
    RHO_WATER,
    SEABED_FRICTION,
    TONNE,
    G,
)

logger = logging.getLogger(__name__)

#: catenary convergence tolerance [m] (absolute error of the end-point distances)
CATENARY_TOL = 1.0e-8
#: horizontal/vertical span ratio below which a line is treated as vertical (MoorPy's value)
VERTICAL_RATIO = 1.0e-4
#: tolerance on ln(T_F/T_0) of the unstretched length that gives the pretension
LENGTH_RTOL = 1.0e-9
#: relative length step of the finite-difference slope dT/dL, and iteration limit
NEWTON_DL = 1.0e-7
MAX_LENGTH_ITER = 60
#: relative margin of the pretension above the hanging weight for a catenary to exist
HANGING_MARGIN = 1.0e-9


class LineSolution(NamedTuple):
    """Static solution of one line at given end positions (global axes)."""

    force: np.ndarray       #: (3,) force of the line on the fairlead [N]
    stiffness: np.ndarray   #: (3, 3) -d force / d fairlead position [N/m]
    tension: float          #: fairlead tension [N]
    taut_excess: float      #: V_fairlead - w L [N]; > 0 when the anchor pulls down (taut)
    error: str              #: '' when MoorPy's catenary converged


@functools.cache
def _moorpy_line_type(kind: str) -> tuple:
    """MoorPy lineType of a mooring kind at MBL = LINE_BREAKING_LOAD (cached, as items)."""
    if kind not in MOORING_TYPES:
        raise ValueError(f"mooring type {kind!r} is not one of {MOORING_TYPES}")
    material = MOORING_LINE_MATERIAL[kind]
    props = loadLineProps("default")

    def mbl_gap(d_mm):
        lt = getLineProps(d_mm, material, lineProps=props, rho=RHO_WATER, g=G)
        return lt["MBL"] - LINE_BREAKING_LOAD

    d_mm = brentq(mbl_gap, 1.0, 2000.0, xtol=1e-10)
    lt = getLineProps(d_mm, material, lineProps=props, rho=RHO_WATER, g=G, name=f"{kind}_line")
    return tuple(lt.items())


def line_type(kind: str) -> dict:
    """Line properties of a mooring kind (one line), from MoorPy's property scaling.

    Parameters
    ----------
    kind : {'tlp', 'slack', 'taut'}

    Returns
    -------
    dict
        ``EA`` axial stiffness [N], ``w`` submerged weight per length [N/m], ``mbl`` minimum
        breaking load [N] (= ``LINE_BREAKING_LOAD``), ``d_nom`` nominal diameter [m],
        ``material`` (MoorPy material name), ``mass`` [kg/m], ``d_vol`` volumetric diameter
        [m] and ``moorpy`` (the full MoorPy lineType dict, for building a ``System``).
        ``w = (m - rho pi d_vol^2/4) g`` [MP ``getLineProps``].
    """
    lt = dict(_moorpy_line_type(kind))
    return {"EA": float(lt["EA"]), "w": float(lt["w"]), "mbl": float(lt["MBL"]),
            "d_nom": float(lt["d_nom"]), "material": lt["material"], "mass": float(lt["m"]),
            "d_vol": float(lt["d_vol"]), "moorpy": lt}


def _ignore_breakpoint(*args, **kwargs):
    return None


@contextlib.contextmanager
def quiet_moorpy():
    """Silence MoorPy's ``print`` and disarm its ``breakpoint()`` calls (Catenary.py)."""
    hook = sys.breakpointhook
    sys.breakpointhook = _ignore_breakpoint
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            yield out
    finally:
        sys.breakpointhook = hook
        if out.getvalue():
            logger.debug("MoorPy said: %s", out.getvalue()[:2000])


def _catenary(xf, zf, length, lt, guess=None, tol=CATENARY_TOL):
    """MoorPy catenary from an anchor on the seabed: (H, V, in-plane K, info) at the fairlead.

    ``guess`` = (H, V) starts MoorPy's Newton iteration; without it a line longer than its
    chord starts from MoorPy's own guess and a shorter (taut) one from the straight elastic
    member, ``T = EA (chord/L - 1)`` along the chord plus half the weight (MoorPy's taut
    guess needs ~12 iterations where this needs 1-2).
    """
    chord = np.hypot(xf, zf)
    if guess is None and length < chord:
        t_el = lt["EA"] * (chord / length - 1.0)
        guess = (t_el * xf / chord, t_el * zf / chord + 0.5 * lt["w"] * length)
    h0, v0 = (0.0, 0.0) if guess is None else guess
    with quiet_moorpy():
        _, _, fbh, fbv, info = catenary(xf, zf, length, lt["EA"], lt["w"], CB=SEABED_FRICTION,
                                        HF0=h0, VF0=v0, Tol=tol, MaxIter=200)
    return -fbh, -fbv, np.asarray(info["stiffnessB"], float), info


def vertical_lateral_stiffness(v_fair, length, lt):
    """Exact lateral stiffness ``dH/dX`` of a vertical taut elastic line at zero span [N/m].

    ``1/k = ln(V_F/V_A)/w + L/EA`` with ``V_A = V_F - w L > 0`` (module docstring).
    """
    w, ea = lt["w"], lt["EA"]
    ratio = w * length / v_fair
    return 1.0 / (-np.log1p(-ratio) / w + length / ea)


def straight_spring(rel, length, lt, error) -> LineSolution:
    """Fallback: weightless straight elastic member (finite, flagged by ``error``)."""
    dist = max(float(np.linalg.norm(rel)), 1e-9)
    n = rel / dist
    ea = lt["EA"]
    tension = ea * max(dist / length - 1.0, 0.0)
    k = ea / length * np.outer(n, n) + tension / dist * (np.eye(3) - np.outer(n, n))
    return LineSolution(-tension * n, k, tension, tension * n[2], error)


def solve_line(fairlead, anchor, length, lt) -> LineSolution:
    """Static solution of one line between an anchor on the seabed and a fairlead.

    Parameters
    ----------
    fairlead, anchor : (3,) global positions [m]; the anchor lies on the seabed.
    length : float
        Unstretched length [m].
    lt : dict
        Line properties from :func:`line_type`.

    Returns
    -------
    LineSolution
        Force on the fairlead, 3x3 analytic stiffness (module docstring), fairlead tension,
        ``V_F - w L`` and an error string ('' when converged). Never raises: a failed
        catenary falls back to a straight elastic member and reports why.
    """
    rel = np.asarray(fairlead, float) - np.asarray(anchor, float)
    xf, zf = float(np.hypot(rel[0], rel[1])), float(rel[2])
    if not zf > 0.0 or not length > 0.0:
        return straight_spring(rel, max(length, 1e-6), lt, "fairlead not above the anchor")
    try:
        if xf < VERTICAL_RATIO * zf:
            return _vertical_line(rel, xf, zf, length, lt)
        h, v, k2, info = _catenary(xf, zf, length, lt)
    except (CatenaryError, ValueError, ZeroDivisionError, FloatingPointError) as err:
        return straight_spring(rel, length, lt, f"catenary did not converge ({err})")
    if not np.all(np.isfinite(k2)) or not np.isfinite(h + v):
        return straight_spring(rel, length, lt, "catenary did not converge (non-finite)")
    if info.get("ProfileType") in (-1, -2):  # MoorPy's last-resort approximations
        error = f"catenary did not converge ({info.get('message', '')})"
        return straight_spring(rel, length, lt, error)
    u = np.array([rel[0] / xf, rel[1] / xf])
    k = np.zeros((3, 3))
    k[:2, :2] = k2[0, 0] * np.outer(u, u) + h / xf * (np.eye(2) - np.outer(u, u))
    k[:2, 2], k[2, :2], k[2, 2] = k2[0, 1] * u, k2[1, 0] * u, k2[1, 1]
    force = np.array([-h * u[0], -h * u[1], -v])
    return LineSolution(force, k, float(np.hypot(h, v)), v - lt["w"] * length, "")


def _vertical_line(rel, xf, zf, length, lt) -> LineSolution:
    """Nearly vertical line: MoorPy's vertical tension, exact small-span lateral force."""
    _, v, k2, _ = _catenary(0.0, zf, length, lt)
    excess = v - lt["w"] * length
    k_lat = vertical_lateral_stiffness(v, length, lt) if excess > 0.0 else k2[0, 0]
    force = np.array([-k_lat * rel[0], -k_lat * rel[1], -v])
    k = np.diag([k_lat, k_lat, k2[1, 1]])
    return LineSolution(force, k, float(np.hypot(k_lat * xf, v)), excess, "")


def length_for_pretension(xf, zf, pretension, lt):
    """Unstretched length whose fairlead tension is ``pretension`` for spans (xf, zf).

    Vertical lines use MoorPy's closed-form vertical elastic line,
    ``V_F = EA (Z - L - w L^2/(2 EA))/L + w L``, solved for ``L``. Other lines need
    ``T_0`` above the fully slack minimum ``w L_hang`` (line hanging vertically to the
    seabed); their length starts from the inverse elastic catenary
    (:func:`inverse_catenary_length`) and is then made exact for MoorPy's catenary by a
    safeguarded Newton iteration on ``ln T_F(L) = ln T_0``.

    Returns
    -------
    length : float
        [m] (finite fallback ``chord/(1 + T_0/EA)`` when impossible)
    v_fair : float
        Vertical fairlead tension at that length [N] (``T_0`` on fallback).
    reason : str
        '' when a solution exists, else why not (in tonnes).
    """
    ea, w = lt["EA"], lt["w"]
    chord = float(np.hypot(xf, zf))
    fallback = chord / (1.0 + pretension / ea)
    if xf < VERTICAL_RATIO * zf:
        length = tendon_length(zf, pretension, lt)
        if pretension <= w * length:
            return fallback, pretension, slack_tendon_reason(pretension, w * length)
        return length, pretension, ""
    hang = hanging_length(zf, lt)
    t_min = w * hang
    if pretension <= t_min * (1.0 + HANGING_MARGIN):
        return fallback, pretension * zf / chord, hanging_weight_reason(pretension, t_min, lt)
    guess = inverse_catenary_length(xf, zf, pretension, lt)
    return _length_by_root(xf, zf, pretension, lt, chord, xf + hang, fallback, guess)


def tendon_length(zf, pretension, lt):
    """Unstretched length of a vertical elastic line with fairlead tension ``T_0`` [m].

    Root of ``T_0 = EA (Z - L - w L^2/(2 EA))/L + w L`` [MP], in the cancellation-free
    form ``L = 2 EA Z/(b + sqrt(b^2 - 2 w EA Z))``, ``b = T_0 + EA``. Broadcasts.
    """
    ea, w = lt["EA"], lt["w"]
    b = pretension + ea
    return 2.0 * ea * zf / (b + np.sqrt(b * b - 2.0 * w * ea * zf))


def hanging_length(zf, lt):
    """Unstretched length hanging vertically from a fairlead ``Z`` above the seabed [m].

    Root of ``Z = L + w L^2/(2 EA)``; ``w L_hang`` is the least fairlead tension of a
    line whose anchor lies on the seabed. Broadcasts.
    """
    ea, w = lt["EA"], lt["w"]
    return np.sqrt(2.0 * zf * ea / w + (ea / w) ** 2) - ea / w


def slack_tendon_reason(pretension, weight) -> str:
    """Why a vertical tendon of submerged weight ``weight`` cannot carry ``pretension``."""
    return (f"pretension {pretension / G / TONNE:.1f} t does not exceed the submerged weight"
            f" of the tendon {weight / G / TONNE:.1f} t (slack tendon)")


def hanging_weight_reason(pretension, t_min, lt) -> str:
    """Why a catenary cannot carry ``pretension`` below its hanging weight ``t_min``."""
    return (f"pretension {pretension / G / TONNE:.1f} t below the hanging weight of the line"
            f" ({lt['material']}) {t_min / G / TONNE:.1f} t")


def inverse_catenary_length(xf, zf, pretension, lt) -> float:
    """Unstretched length of an elastic catenary with fairlead tension ``T_0`` [J, 2-38].

    The unknowns are the fairlead angle ``phi`` (``H = T_0 cos phi``, ``V = T_0 sin phi``)
    and ``L``. With seabed contact (no friction) the height equation
    ``Z = (T_0/w)(1 - cos phi) + V^2/(2 EA w)`` is a quadratic in ``cos phi`` and then
    ``L = (X + V/w - (H/w) asinh(V/H))/(1 + H/EA)``; the contact holds if ``V <= w L``.
    Otherwise the fully suspended equations
    ``X = (H/w)[asinh(V/H) - asinh(V_A/H)] + H L/EA`` and
    ``Z = (H/w)[sqrt(1 + (V/H)^2) - sqrt(1 + (V_A/H)^2)] + (V L - w L^2/2)/EA``,
    ``V_A = V - w L``, are solved for (phi, L) by MINPACK's hybrid method. Used as the
    starting point of the length iteration; NaN if no solution was found.
    """
    ea, w, t0 = lt["EA"], lt["w"], pretension
    alpha, beta = t0 * t0 / (2.0 * ea * w), t0 / w
    gamma = beta + alpha - zf
    cos_phi = 2.0 * gamma / (beta + np.sqrt(beta * beta + 4.0 * alpha * gamma))
    h, v = t0 * cos_phi, t0 * np.sqrt(max(1.0 - cos_phi**2, 0.0))
    length = (xf + v / w - h / w * np.arcsinh(v / h)) / (1.0 + h / ea)
    if v <= w * length:
        return float(length)

    def residual(x):
        phi, ell = x
        h, v = t0 * np.cos(phi), t0 * np.sin(phi)
        va = v - w * ell
        ex = h / w * (np.arcsinh(v / h) - np.arcsinh(va / h)) + h * ell / ea - xf
        ez = (h / w * (np.hypot(1.0, v / h) - np.hypot(1.0, va / h))
              + (v * ell - 0.5 * w * ell**2) / ea - zf)
        return [ex, ez]

    sol = root(residual, [np.arcsin(min(v / t0, 1.0)), length], method="hybr")
    return float(sol.x[1]) if sol.success else np.nan


def _length_by_root(xf, zf, pretension, lt, chord, l_slack, fallback, guess):
    """Safeguarded Newton on ``ln T_F(L) = ln T_0`` with MoorPy's catenary, bracket kept.

    Starts at ``guess`` (else the straight elastic length ``chord/(1 + T_0/EA)``); the slope
    comes from a warm-started catenary at ``L (1 + 1e-7)``; steps leaving the bracket
    ``[0, L_slack]`` narrowed by the signs seen so far are replaced by bisection.
    """
    state = {"hv": None}  # warm start of each catenary from the previous solution

    def log_gap(length):
        h, v, _, _ = _catenary(xf, zf, length, lt, guess=state["hv"])
        state["hv"] = (h, v) if h > 0.0 and v > 0.0 else None
        return np.log(np.hypot(h, v) / pretension), v

    lo, hi = 0.0, l_slack
    length = guess if 0.0 < guess < l_slack else min(chord / (1.0 + pretension / lt["EA"]),
                                                      0.5 * (chord + l_slack))
    try:
        for _ in range(MAX_LENGTH_ITER):
            gap, v = log_gap(length)
            if abs(gap) < LENGTH_RTOL:
                return length, v, ""
            lo, hi = (length, hi) if gap > 0.0 else (lo, length)
            dl = NEWTON_DL * length
            slope = (log_gap(length + dl)[0] - gap) / dl
            step = length - gap / slope if slope < 0.0 else np.nan
            length = step if lo < step < hi else 0.5 * (max(lo, 0.5 * chord) + hi)
    except (CatenaryError, ValueError, ZeroDivisionError, FloatingPointError) as err:
        return fallback, pretension * zf / chord, f"no catenary solution ({err})"
    return fallback, pretension * zf / chord, "no catenary solution (length iteration)"
