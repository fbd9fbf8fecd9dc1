"""Single mooring lines over MoorPy: line properties and MoorPy's catenary per line.

The line-level half of the MoorPy adapter (:mod:`.system` assembles the eight-line system on
the rigid hull; :mod:`.batch` runs the line solves of many designs at once, with MoorPy's
catenary from here on its ``"moorpy"`` engine and the compiled :mod:`.catenary` on its
``"numpy"`` engine). Everything that touches ``moorpy`` lives in this module and
:mod:`.system`.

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
and the 3x3 stiffness ``K = -df/dx_fairlead`` of
:func:`.catenary_kernel.fairlead_stiffness` from MoorPy's in-plane fairlead stiffness
``[[k_hh, k_hz], [k_vx, k_vz]]`` (the inverse of the catenary Jacobian).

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
from scipy.optimize import brentq

from fowt_mdo.constants import (
    LINE_BREAKING_LOAD,
    MOORING_LINE_MATERIAL,
    MOORING_TYPES,
    RHO_WATER,
    SEABED_FRICTION,
    TONNE,
    G,
)
from fowt_mdo.physics.mooring.catenary_kernel import fairlead_stiffness

logger = logging.getLogger(__name__)

#: catenary convergence tolerance [m] (absolute error of the end-point distances), and the
#: tighter one of the length iteration: a closure error of 1e-8 m moves the tension of a
#: stiff wire by ~1e-9 of itself, the iteration's own tolerance on ln T
CATENARY_TOL = 1.0e-8
LENGTH_CATENARY_TOL = 1.0e-11
#: horizontal/vertical span ratio below which a line is treated as vertical (MoorPy's value)
VERTICAL_RATIO = 1.0e-4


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
    fairlead_stiffness(u[0], u[1], h / xf, k2, k)
    force = np.array([-h * u[0], -h * u[1], -v])
    return LineSolution(force, k, float(np.hypot(h, v)), v - lt["w"] * length, "")


def _vertical_line(rel, xf, zf, length, lt) -> LineSolution:
    """Nearly vertical line: MoorPy's vertical tension, exact small-span lateral force."""
    _, v, k2, _ = _catenary(0.0, zf, length, lt)
    excess = v - lt["w"] * length
    k_lat = vertical_lateral_stiffness(v, length, lt) if excess > 0.0 else k2[0, 0]
    force = np.array([-k_lat * rel[0], -k_lat * rel[1], -v])
    k = np.zeros((3, 3))
    fairlead_stiffness(1.0, 0.0, k_lat, np.array([[k_lat, 0.0], [0.0, k2[1, 1]]]), k)
    return LineSolution(force, k, float(np.hypot(k_lat * xf, v)), excess, "")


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

    Root of ``Z = L + w L^2/(2 EA)`` in the cancellation-free form
    ``L = 2 Z/(1 + sqrt(1 + 2 w Z/EA))`` (as the catenary kernel's fully slack limit);
    ``w L_hang`` is the least fairlead tension of a line whose anchor lies on the seabed.
    Broadcasts.
    """
    ea, w = lt["EA"], lt["w"]
    return 2.0 * zf / (1.0 + np.sqrt(1.0 + 2.0 * w * zf / ea))


def slack_tendon_reason(pretension, weight) -> str:
    """Why a vertical tendon of submerged weight ``weight`` cannot carry ``pretension``."""
    return (f"pretension {pretension / G / TONNE:.1f} t does not exceed the submerged weight"
            f" of the tendon {weight / G / TONNE:.1f} t (slack tendon)")


def hanging_weight_reason(pretension, t_min, lt) -> str:
    """Why a catenary cannot carry ``pretension`` below its hanging weight ``t_min``."""
    return (f"pretension {pretension / G / TONNE:.1f} t below the hanging weight of the line"
            f" ({lt['material']}) {t_min / G / TONNE:.1f} t")


def moorpy_catenaries(span, height, length, lt, h0, v0) -> dict:
    """MoorPy's catenary for ``m`` lines (``"moorpy"`` engine of the length iteration).

    ``span, height, length, h0, v0`` (m,): spans, heights and unstretched lengths [m] and a
    warm start ``(H, V)`` [N] where finite. Returns the fields of
    :func:`.catenary.solve` that :func:`.batch.lengths_for_pretension` reads: ``h``, ``v``,
    ``tension``, ``k`` (m, 2, 2) MoorPy's in-plane stiffness, ``ok`` (converged, finite, not
    one of MoorPy's last-resort approximations) and ``slack`` (no positive ``H`` and ``V`` to
    start the next solve from).
    """
    m = np.size(span)
    h, v, k, ok = np.zeros(m), np.zeros(m), np.zeros((m, 2, 2)), np.zeros(m, bool)
    for i in range(m):
        guess = (h0[i], v0[i]) if np.isfinite(h0[i]) and np.isfinite(v0[i]) else None
        try:
            h[i], v[i], k[i], info = _catenary(span[i], height[i], length[i], lt, guess=guess,
                                               tol=LENGTH_CATENARY_TOL)
        except (CatenaryError, ValueError, ZeroDivisionError, FloatingPointError):
            continue
        ok[i] = (np.isfinite(h[i] + v[i]) and np.all(np.isfinite(k[i]))
                 and info.get("ProfileType") not in (-1, -2))
    return {"h": h, "v": v, "tension": np.hypot(h, v), "k": k, "ok": ok,
            "slack": ~((h > 0.0) & (v > 0.0))}
