"""The Cummins equation of one design in head seas, integrated in time (issue 14, stage 1).

Surge, heave and pitch only: in head seas the hull's symmetry decouples them from sway,
roll and yaw, which the waves do not excite (:mod:`fowt_mdo.physics.response`). With ``x``
the displacement from zero offset (surge, heave [m], pitch [rad]) (Cummins 1962)::

    (M + A_inf) x'' + C_r z + B_rot x' + C_hs x = F_wave(t) + F_drag + F_moor + T e

with the radiation memory in state space ``z' = A_r z + B_r x'`` (:mod:`.retardation`),
``C_hs`` the hydrostatic and gravity restoring, ``B_rot`` and ``T e = T (1, 0, z_hub)``
the rotor's damping and mean thrust from the rotor table (the frequency domain's own
``turbine`` outputs: the force ``T + b (U_rel - U)`` on the relative wind at the hub,
``U_rel - U = -(x1' + z_hub x5')``, the thrust along x), and:

- ``F_drag``: Morison drag with the instantaneous relative velocity on the frequency
  domain's strips and keel (:mod:`fowt_mdo.physics.drag`, same coefficients and geometry),
  the wave's velocity at the undisplaced strips;
- ``F_moor``: ``"linear"``, the mooring stiffness at the static offset ``x_s``
  (``F_moor + T e - C_hs x = -(C_hs + K)(x - x_s)``), or ``"moordyn"``
  (:mod:`.moordyn_lines`) plus the net buoyancy ``F3`` of the ballast balance, coupled
  every step: MoorDyn's force at the step's start corrected inside the step by the linear
  stiffness, ``F_md(t_n) - K (x - x_n)`` (so the stiff part of the mooring is not lagged);
  MoorDyn is then stepped to ``t_n+1`` with the fairleads' kinematics at ``t_n`` (it moves
  them by position + velocity x time from what it is given: giving it the step's end made
  its force lead by one step, a numerical damping ``~ w dt / 2``, 0.05 of critical in a
  TLP's heave at dt = 0.05 s; with the start's, the free decays' damping no longer depends
  on dt, benchmarks/results_timedomain.md).

Fixed-step RK4 on the time grid of the wave record (the forcing at the half steps); a
step that leaves finite values or :data:`DIVERGED_MOTION` raises :class:`Diverged`
naming the time and the mode. Waves start on the linear system's periodic orbit
(:func:`periodic_state`): the linear system has no transient, any other starts with a
short one.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numba
import numpy as np
from scipy.interpolate import CubicSpline

from fowt_mdo.constants import LEEWARD_GROUP, RHO_WATER, WINDWARD_GROUP
from fowt_mdo.physics import drag
from fowt_mdo.timedomain import excitation, retardation

logger = logging.getLogger(__name__)

MOORINGS = ("linear", "moordyn")
#: default integration step [s] and the RK4 stability bound on |pole| dt
DEFAULT_DT = 0.05
RK4_LIMIT = 2.5
#: |surge|, |heave| [m] or |pitch| [rad] beyond which a simulation has diverged
DIVERGED_MOTION = (1.0e3, 1.0e3, 1.0)
MODE_NAMES = ("surge", "heave", "pitch")


class Diverged(RuntimeError):
    """A simulation that left finite or physical values (its message says when and where)."""


@dataclass(frozen=True)
class Design:
    """One design for the time domain (head-sea 3 x 3 blocks, SI): rigid-body ``mass``,
    ``c_hydro``, mooring ``stiffness`` at the static ``offset`` (3,), ``rotor_damping``,
    ``thrust``, ``hub_height``, static ``tension`` (2,) and ``tension_sensitivity`` (2, 3)
    of a windward and a leeward line, hull ``radius``, ``draft``, ``depth``, ``cd_side``,
    ``cd_keel``, the mooring ``kind``, ``line_length``, ``anchor_radius``, ``f3`` and the
    hull's :class:`.retardation.Hydrodynamics`."""

    mass: np.ndarray
    c_hydro: np.ndarray
    stiffness: np.ndarray
    offset: np.ndarray
    rotor_damping: np.ndarray
    thrust: float
    hub_height: float
    tension: np.ndarray
    tension_sensitivity: np.ndarray
    radius: float
    draft: float
    depth: float
    cd_side: float
    cd_keel: float
    kind: str
    line_length: float
    anchor_radius: float
    f3: float
    hydro: retardation.Hydrodynamics = field(repr=False)


@dataclass(frozen=True)
class Result:
    """Time series on ``t`` (n,): ``motion`` (n, 3) from zero offset, ``acceleration``
    (n, 3), ``nacelle_acc`` (n,), ``tension`` (n, 2) windward and leeward line [N],
    ``elevation`` (n,) at x = 0; ``wall_time`` [s] of the integration."""

    t: np.ndarray
    motion: np.ndarray
    acceleration: np.ndarray
    nacelle_acc: np.ndarray
    tension: np.ndarray
    elevation: np.ndarray
    wall_time: float


@numba.njit(cache=True, nogil=True)
def _derivative(y, fw, uq, wk, minv, stiff, fconst, blin, rd, ru, rl, rin, rgain, rout, rcoef,
                cq, zq, ck, dy):
    """``dy/dt`` of the state ``y = (x, x', z)`` (module docstring) into ``dy``."""
    f0 = fw[0] + fconst[0]
    f1 = fw[1] + fconst[1]
    f2 = fw[2] + fconst[2]
    for i in range(3):
        sx = stiff[i, 0] * y[0] + stiff[i, 1] * y[1] + stiff[i, 2] * y[2]
        sv = blin[i, 0] * y[3] + blin[i, 1] * y[4] + blin[i, 2] * y[5]
        if i == 0:
            f0 -= sx + sv
        elif i == 1:
            f1 -= sx + sv
        else:
            f2 -= sx + sv
    n = rd.size
    for s in range(n):
        zs = y[6 + s]
        val = rd[s] * zs + rgain[s] * y[3 + rin[s]]
        if s + 1 < n:
            val += ru[s] * y[7 + s]
        if s > 0:
            val += rl[s - 1] * y[5 + s]
        dy[6 + s] = val
        o = rout[s]
        if o == 0:
            f0 -= rcoef[s] * zs
        elif o == 1:
            f1 -= rcoef[s] * zs
        else:
            f2 -= rcoef[s] * zs
    for q in range(zq.size):
        ur = uq[q] - y[3] - zq[q] * y[5]
        fd = cq[q] * abs(ur) * ur
        f0 += fd
        f2 += zq[q] * fd
    wr = wk - y[4]
    f1 += ck * abs(wr) * wr
    for i in range(3):
        dy[i] = y[3 + i]
        dy[3 + i] = minv[i, 0] * f0 + minv[i, 1] * f1 + minv[i, 2] * f2


@numba.njit(cache=True, nogil=True)
def _integrate(y, first, steps, dt, force, strips, keel, minv, stiff, fconst, blin, rd, ru, rl,
               rin, rgain, rout, rcoef, cq, zq, ck, limit, motion, accel):
    """RK4 steps ``first .. first + steps - 1`` from ``y`` (in place); the forcing at half
    steps (index ``2 n`` at ``t_n``, periodic). Returns the first bad step or -1."""
    m = y.size
    k1, k2, k3, k4, tmp = (np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m))
    nh = force.shape[0]
    for n in range(first, first + steps):
        i0, i1, i2 = (2 * n) % nh, (2 * n + 1) % nh, (2 * n + 2) % nh
        _derivative(y, force[i0], strips[i0], keel[i0], minv, stiff, fconst, blin, rd, ru, rl,
                    rin, rgain, rout, rcoef, cq, zq, ck, k1)
        for j in range(3):
            motion[n, j] = y[j]
            accel[n, j] = k1[3 + j]
        for j in range(m):
            tmp[j] = y[j] + 0.5 * dt * k1[j]
        _derivative(tmp, force[i1], strips[i1], keel[i1], minv, stiff, fconst, blin, rd, ru, rl,
                    rin, rgain, rout, rcoef, cq, zq, ck, k2)
        for j in range(m):
            tmp[j] = y[j] + 0.5 * dt * k2[j]
        _derivative(tmp, force[i1], strips[i1], keel[i1], minv, stiff, fconst, blin, rd, ru, rl,
                    rin, rgain, rout, rcoef, cq, zq, ck, k3)
        for j in range(m):
            tmp[j] = y[j] + dt * k3[j]
        _derivative(tmp, force[i2], strips[i2], keel[i2], minv, stiff, fconst, blin, rd, ru, rl,
                    rin, rgain, rout, rcoef, cq, zq, ck, k4)
        for j in range(m):
            y[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        for j in range(3):
            if not (abs(y[j]) < limit[j]):
                return n
    return -1


def _drag_terms(design, use_drag):
    """Strip heights, Morison factors ``1/2 rho Cd D dz`` (q,) and the keel's ``1/2 rho Cd pi r^2``."""
    zq, lq = drag.side_strips(np.array([design.draft]))
    on = 1.0 if use_drag else 0.0
    cq = on * 0.5 * RHO_WATER * design.cd_side * 2.0 * design.radius * lq[0]
    ck = on * 0.5 * RHO_WATER * design.cd_keel * np.pi * design.radius**2
    return zq[0], cq, float(ck)


def periodic_state(design, record, stiffness):
    """State (3 + 3 + n_r,) on the periodic orbit of the linear system (no drag) driven by
    ``record`` about the static offset, at ``t = 0``."""
    rad = design.hydro.radiation
    a_r, b_r, _ = rad.matrices()
    w = record.omega
    k_ss = rad.transfer(w)
    z = retardation.impedance(w, mass=design.mass, added_mass=rad.a_inf,
                              damping=design.rotor_damping, stiffness=stiffness)
    z = z + 1j * w[:, None, None] * k_ss
    x = CubicSpline(design.hydro.omega, design.hydro.excitation, axis=0)(w)
    c = x * (record.amplitude * np.exp(1j * record.phase))[:, None]
    xi = np.linalg.solve(z, c[..., None])[..., 0]
    vel = 1j * w[:, None] * xi
    states = np.linalg.solve(1j * w[:, None, None] * np.eye(a_r.shape[0]) - a_r,
                             (b_r @ vel.T).T[..., None])[..., 0]
    return np.concatenate([design.offset + xi.real.sum(0), vel.real.sum(0), states.real.sum(0)])


def simulate(design: Design, *, duration, hs, seed, dt=DEFAULT_DT, spectrum="pm", tp=None,
             use_drag=True, mooring="linear", initial=None, moordyn_options=None) -> Result:
    """Simulate ``duration`` [s] (the wave record's period) of one design (module docstring).

    ``hs`` 0 for no waves; ``initial``: the state (x (3,), x' (3,)) to start from, with the
    radiation states at rest (default: the linear periodic orbit, or the static offset
    without waves); ``moordyn_options``: ``segments`` and ``dt`` of :mod:`.moordyn_lines`.
    """
    if mooring not in MOORINGS:
        raise ValueError(f"mooring must be one of {MOORINGS}, got {mooring!r}")
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive time step [s], got {dt!r}")
    rad = design.hydro.radiation
    if rad.fastest_pole * dt > RK4_LIMIT:
        raise ValueError(f"dt {dt:g} s is too long for the radiation states (fastest pole "
                         f"{rad.fastest_pole:.3g} rad/s; RK4 needs |pole| dt <= {RK4_LIMIT})")
    record = excitation.wave_record(duration=duration, dt=dt / 2.0, hydro_omega=design.hydro.omega,
                                    excitation=design.hydro.excitation, draft=design.draft,
                                    depth=design.depth, hs=hs, spectrum=spectrum, tp=tp, seed=seed)
    n = int(round(duration / dt))
    stiff_lin = design.c_hydro + design.stiffness
    if initial is None:
        y = (periodic_state(design, record, stiff_lin) if hs > 0
             else np.concatenate([design.offset, np.zeros(3 + rad.diag.size)]))
    else:
        y = np.concatenate([np.asarray(initial[0], float), np.asarray(initial[1], float),
                            np.zeros(rad.diag.size)])
    zq, cq, ck = _drag_terms(design, use_drag)
    minv = np.linalg.inv(design.mass + rad.a_inf)
    c = np.ascontiguousarray
    forcing = (c(record.force), c(record.strip_velocity), c(record.keel_velocity))
    memory = (rad.diag, rad.upper, rad.lower, rad.inp, rad.gain, rad.out, rad.coef)
    motion, accel = np.zeros((n, 3)), np.zeros((n, 3))
    limit = np.array(DIVERGED_MOTION)
    start = time.perf_counter()
    if mooring == "linear":
        fconst = stiff_lin @ design.offset
        bad = _integrate(y, 0, n, dt, *forcing, minv, stiff_lin, fconst, design.rotor_damping,
                         *memory, cq, zq, ck, limit, motion, accel)
        tension = design.tension + (motion - design.offset) @ design.tension_sensitivity.T
    else:
        bad, tension = _with_moordyn(design, y, n, dt, forcing, minv, memory, (cq, zq, ck),
                                     limit, motion, accel, moordyn_options or {})
    wall = time.perf_counter() - start
    if bad >= 0:
        mode = MODE_NAMES[int(np.argmax(~(np.abs(y[:3]) < limit)))]
        raise Diverged(f"simulation diverged at t = {bad * dt:.2f} s: {mode} left "
                       f"{DIVERGED_MOTION[MODE_NAMES.index(mode)]:g} (or became non-finite)")
    t = np.arange(n) * dt
    nac = accel[:, 0] + design.hub_height * accel[:, 2]
    return Result(t, motion, accel, nac, tension, record.elevation[::2], wall)


def _with_moordyn(design, y, n, dt, forcing, minv, memory, drag_terms, limit, motion, accel,
                  options):
    """The coupled loop with MoorDyn (module docstring); returns (bad step, tensions (n, 2))."""
    from fowt_mdo.timedomain.moordyn_lines import MoorDynMooring

    cq, zq, ck = drag_terms
    k_lin = design.stiffness
    stiff = design.c_hydro + k_lin
    ext = np.array([design.thrust, design.f3, design.thrust * design.hub_height])
    tension = np.zeros((n, 2))
    with MoorDynMooring(design.kind, radius=design.radius, draft=design.draft, depth=design.depth,
                        line_length=design.line_length, anchor_radius=design.anchor_radius,
                        **options) as md:
        load, ten = md.start(y[:3], y[3:6])
        for step in range(n):
            tension[step] = ten[[WINDWARD_GROUP, LEEWARD_GROUP]]
            fconst = ext + load + k_lin @ y[:3]
            start = y[:6].copy()
            bad = _integrate(y, step, 1, dt, *forcing, minv, stiff, fconst, design.rotor_damping,
                             *memory, cq, zq, ck, limit, motion, accel)
            if bad >= 0:
                return bad, tension
            # MoorDyn moves the fairleads from the kinematics it is given at the step's start
            # (position + velocity x time): the start's, not the end's (which led by a step)
            load, ten = md.step(start[:3], start[3:6], step * dt, dt)
    return -1, tension


def design_from_arrays(*, kind, radius, draft, depth, mass, c_hydro, stiffness, offset,
                       rotor_damping, thrust, hub_height, tension, tension_sensitivity,
                       cd_side, cd_keel, line_length, anchor_radius, f3) -> Design:
    """A :class:`Design` from the frequency domain's 6 x 6 arrays (the model's outputs:
    platform + turbine mass, ``c_hydro``, mooring ``stiffness``, turbine damping,
    ``tension_sensitivity`` (2, 6)); the hull solved and fitted by
    :func:`.retardation.hull_hydrodynamics`."""
    from fowt_mdo.physics.response import HEAD, block

    head = list(HEAD)
    return Design(block(np.asarray(mass, float)), block(np.asarray(c_hydro, float)),
                  block(np.asarray(stiffness, float)), np.asarray(offset, float),
                  block(np.asarray(rotor_damping, float)), float(thrust), float(hub_height),
                  np.asarray(tension, float), np.asarray(tension_sensitivity, float)[:, head],
                  float(radius), float(draft), float(depth), float(cd_side), float(cd_keel),
                  kind, float(line_length), float(anchor_radius), float(f3),
                  retardation.hull_hydrodynamics(float(radius), float(draft), float(depth)))
