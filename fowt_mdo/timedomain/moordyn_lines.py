"""MoorDyn model of a design's mooring: the quasi-static lines as lumped masses, coupled at the fairleads.

MoorDyn v2 (Hall & Goupee 2015; the C library on PyPI as ``moordyn``, input format of
https://moordyn.readthedocs.io, "Inputs") with, from the quasi-static model
(:mod:`fowt_mdo.physics.mooring`): the line type (:func:`.lines.line_type`: volumetric
diameter, mass per metre, EA; hydrodynamic coefficients from MoorPy's line table), the
unstretched length and the anchor radius of the design, and the fairleads and anchors of
:func:`.system.layout`. One MoorDyn line per group (``GROUP_AZIMUTHS_DEG``); each group's
``LINES_PER_GROUP`` coincident lines are identical, so its force is counted that many
times, as in the quasi-static assembly. Anchors are fixed points, fairleads coupled points
(3 dofs each) moved rigidly with the hull's surge, heave and pitch; the force and moment of
the lines about the displaced reference point are ``n sum f_i`` and ``n sum s_i x f_i``.

Seabed: MoorDyn's spring-damper contact (``kBot``, ``cBot`` its defaults) without
friction, as the quasi-static frictionless seabed (``SEABED_FRICTION = 0``). The internal
damping is a fraction :data:`LINE_DAMPING_RATIO` of the critical damping of a segment
(MoorDyn's negative ``BA``). The initial line shapes are MoorDyn's own stationary solver
(``Init``), to :data:`IC_THRESHOLD` in the tensions.
"""

from __future__ import annotations

import contextlib
import logging
import os
import tempfile
from pathlib import Path

import numpy as np

from fowt_mdo.constants import LINES_PER_GROUP, RHO_WATER, SEABED_FRICTION, G
from fowt_mdo.physics.mooring.lines import line_type
from fowt_mdo.physics.mooring.system import layout
from fowt_mdo.physics.rigid_body import rotation_matrix

logger = logging.getLogger(__name__)

#: segments per line and MoorDyn's internal step [s] by default (converged: the tensions
#: within 2 % of twice the segments, benchmarks/results_timedomain.md)
DEFAULT_SEGMENTS = 10
DEFAULT_DT = 0.002
#: internal damping of the lines as a fraction of a segment's critical damping (MoorDyn's
#: negative BA input; its documentation's usual value)
LINE_DAMPING_RATIO = 0.8
#: MoorDyn's stationary initial-condition solver: tension threshold, maximum time [s]
IC_THRESHOLD = 1.0e-5
IC_MAX_TIME = 300.0


@contextlib.contextmanager
def _quiet():
    """Send the C library's console output (file descriptor 1) to the debug log."""
    with tempfile.TemporaryFile(mode="w+b") as sink:
        saved = os.dup(1)
        os.dup2(sink.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(saved, 1)
            os.close(saved)
            sink.seek(0)
            text = sink.read().decode(errors="replace")
            if text:
                logger.debug("MoorDyn said: %s", text[-2000:])


def input_file(kind, *, radius, draft, depth, line_length, anchor_radius,
               segments=DEFAULT_SEGMENTS, dt=DEFAULT_DT) -> str:
    """The MoorDyn input file (text) of one design (module docstring)."""
    for name, value in (("radius", radius), ("draft", draft), ("depth", depth),
                        ("line_length", line_length), ("dt", dt)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    if int(segments) < 1:
        raise ValueError(f"segments must be at least 1, got {segments!r}")
    lt = line_type(kind)
    mp = lt["moorpy"]
    fair, anchor = layout(radius, draft, depth, anchor_radius)
    rows = [f"MoorDyn v2 input of a {kind} design (fowt_mdo.timedomain.moordyn_lines)",
            "---------------------- LINE TYPES ----------------------",
            "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
            "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)",
            f"line {lt['d_vol']:.12g} {lt['mass']:.12g} {lt['EA']:.12g} {-LINE_DAMPING_RATIO:g} 0 "
            f"{mp['Cd']:.6g} {mp['Ca']:.6g} {mp['CdAx']:.6g} {mp['CaAx']:.6g}",
            "---------------------- POINTS ----------------------",
            "ID Attachment X Y Z Mass Volume CdA Ca",
            "(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)"]
    for g in range(fair.shape[0]):
        rows.append(f"{2 * g + 1} Fixed {anchor[g, 0]:.12g} {anchor[g, 1]:.12g} {anchor[g, 2]:.12g} 0 0 0 0")
        rows.append(f"{2 * g + 2} Coupled {fair[g, 0]:.12g} {fair[g, 1]:.12g} {fair[g, 2]:.12g} 0 0 0 0")
    rows += ["---------------------- LINES ----------------------",
             "ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs",
             "(#) (name) (#) (#) (m) (-) (-)"]
    rows += [f"{g + 1} line {2 * g + 1} {2 * g + 2} {line_length:.12g} {int(segments)} -"
             for g in range(fair.shape[0])]
    rows += ["---------------------- OPTIONS ----------------------",
             "0 writeLog", f"{dt:.6g} dtM", f"{depth:.12g} WtrDpth", f"{RHO_WATER:.12g} rho",
             f"{G:.12g} g", f"{SEABED_FRICTION:g} FrictionCoefficient",
             f"{IC_THRESHOLD:g} threshIC", f"{IC_MAX_TIME:g} TmaxIC", "1 disableOutput",
             "---------------------- OUTPUTS ----------------------", "END",
             "---------------------- need this line ----------------------"]
    return "\n".join(rows) + "\n"


class MoorDynMooring:
    """A running MoorDyn system of one design, driven by the hull's surge, heave, pitch.

    ``start(offset, velocity)`` computes the initial line shapes; ``step(offset, velocity,
    t, dt)`` advances the lines from ``t`` to ``t + dt`` toward the fairleads of the given
    state; both return the force and moment (3,) of the mooring on the hull in (surge,
    heave, pitch) and the fairlead tension (4,) of one line of each group.
    """

    def __init__(self, kind, *, radius, draft, depth, line_length, anchor_radius,
                 segments=DEFAULT_SEGMENTS, dt=DEFAULT_DT):
        import moordyn

        self._md = moordyn
        self.fair, _ = layout(radius, draft, depth, anchor_radius)
        self._dir = tempfile.TemporaryDirectory(prefix="fowt_moordyn_")
        path = Path(self._dir.name) / "lines.txt"
        path.write_text(input_file(kind, radius=radius, draft=draft, depth=depth,
                                   line_length=line_length, anchor_radius=anchor_radius,
                                   segments=segments, dt=dt))
        with _quiet():
            self._system = moordyn.Create(str(path))
        if self._system is None:
            raise ValueError(f"MoorDyn could not read the input file of the {kind} design")

    def _kinematics(self, offset, velocity):
        """Fairlead positions and velocities (flat, 3 per group) and the rotated arms."""
        rot = rotation_matrix(0.0, offset[2], 0.0)
        arm = self.fair @ rot.T
        pos = arm + np.array([offset[0], 0.0, offset[1]])
        omega = np.array([0.0, velocity[2], 0.0])
        vel = np.array([velocity[0], 0.0, velocity[1]]) + np.cross(omega, arm)
        return pos.ravel().tolist(), vel.ravel().tolist(), arm

    def _loads(self, forces, arm):
        f = np.asarray(forces, float).reshape(-1, 3)
        if not np.isfinite(f).all():
            raise FloatingPointError("MoorDyn returned non-finite fairlead forces")
        moment = arm[:, 2] * f[:, 0] - arm[:, 0] * f[:, 2]
        load = LINES_PER_GROUP * np.array([f[:, 0].sum(), f[:, 2].sum(), moment.sum()])
        return load, np.linalg.norm(f, axis=1)

    def start(self, offset, velocity=(0.0, 0.0, 0.0)):
        """Initial line shapes at the hull state (MoorDyn's stationary solver)."""
        pos, vel, arm = self._kinematics(np.asarray(offset, float), np.asarray(velocity, float))
        with _quiet():
            err = self._md.Init(self._system, pos, vel)
        if err:
            raise FloatingPointError(f"MoorDyn's initial condition failed (error code {err})")
        self._time = 0.0
        forces = [self._md.GetPointForce(self._md.GetPoint(self._system, 2 * g + 2))
                  for g in range(self.fair.shape[0])]
        return self._loads(np.concatenate(forces), arm)

    def step(self, offset, velocity, t, dt):
        """Advance the lines from ``t`` to ``t + dt``; loads at ``t + dt``."""
        pos, vel, arm = self._kinematics(np.asarray(offset, float), np.asarray(velocity, float))
        return self._loads(self._md.Step(self._system, pos, vel, t, dt), arm)

    def close(self):
        if self._system is not None:
            with _quiet():
                self._md.Close(self._system)
            self._system = None
            self._dir.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def static_tensions(kind, *, offset, **geometry):
    """Fairlead tensions (4,) of MoorDyn's statics at a hull offset (surge, heave, pitch)."""
    with MoorDynMooring(kind, **geometry) as md:
        return md.start(offset)[1]
