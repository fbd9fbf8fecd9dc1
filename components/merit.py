"""Figures of merit block: the three objectives, constraint margins and failure flags."""

import numpy as np
import openmdao.api as om

from fowt_mdo.constants import DYNAMIC_PITCH_SIGMA, MOORING_TYPES, PITCH
from fowt_mdo.physics import criteria
from fowt_mdo.physics.hydrostatics import CONVENTIONS

_FLAG_INPUTS = {  # flag name -> input carrying it
    "mooring_zero_offset": "mooring_zero_failed", "static_equilibrium": "no_equilibrium",
    "mooring_offset": "mooring_offset_failed", "hydrodynamics": "hydro_failed",
    "dynamics": "singular",
}


class MeritComp(om.ExplicitComponent):
    """Objectives (minimised), signed margins (>= 0 holds) and flags (1 = failure)."""

    def initialize(self):
        self.options.declare("num_designs", types=int, default=1, desc="designs per evaluation")
        self.options.declare("mooring", values=MOORING_TYPES, desc="mooring system class")
        self.options.declare("stability_convention", default="system", values=CONVENTIONS,
                             desc="C55 of the whole system (default) or of the platform (thesis)")
        self.options.declare("pitch_sigma", default=DYNAMIC_PITCH_SIGMA, types=float,
                             desc="sigma multiplier of the dynamic pitch constraint")
        self.options.declare("static_pitch_classes", default=("slack",), types=tuple,
                             desc="mooring classes the static pitch limit applies to")

    def setup(self):
        n = self.options["num_designs"]
        for name, units, desc in (
            ("radius", "m", "hull radius"), ("draft", "m", "hull draft"),
            ("water_depth", "m", "water depth"), ("line_tension", "N", "pretension per line"),
            ("hs", "m", "significant wave height"),
            ("c55_system", "N*m/rad", "system pitch restoring"),
            ("c55_platform", "N*m/rad", "platform-only pitch restoring"),
            ("pitch_static", "rad", "static pitch"), ("free_surface_rms", "m", "RMS rel. surface"),
            ("concrete_mass", "kg", "ballast mass"), ("concrete_height", "m", "ballast height"),
            ("displacement_mass", "kg", "displaced mass"), ("volume", "m**3", "displaced volume"),
            ("nacelle_rms_acc_in", "m/s**2", "RMS nacelle acceleration"),
        ):
            self.add_input(name, shape=n, units=units, desc=desc)
        self.add_input("stiffness", shape=(n, 6, 6), units=None, desc="mooring stiffness")
        self.add_input("rms_motion", shape=(n, 6), units=None, desc="RMS motions [m, rad]")
        self.add_input("tension_static", shape=(n, 2), units="N", desc="static line tensions")
        self.add_input("tension_rms", shape=(n, 2), units="N", desc="RMS line tensions")
        for inp in _FLAG_INPUTS.values():
            self.add_input(inp, shape=n, units=None, desc="failure flag of an upstream block")
        self.add_input("drag_failed", shape=n, units=None,
                       desc="1 where the drag linearisation did not converge (dynamics flag)")
        self.add_output("nacelle_rms_acc", shape=n, units="m/s**2",
                        desc="objective 1: RMS nacelle acceleration")
        self.add_output("displacement", shape=n, units="kg", desc="objective 2: displaced mass")
        self.add_output("max_tension", shape=n, units="N",
                        desc="objective 3: largest static + 3 sigma line tension")
        self.add_output("margins", shape=(n, len(criteria.CONSTRAINT_NAMES)), units=None,
                        desc="signed constraint margins, >= 0 holds (criteria.CONSTRAINT_NAMES)")
        self.add_output("flags", shape=(n, len(criteria.FLAG_NAMES)), units=None,
                        desc="failure flags, 1 = failed (criteria.FLAG_NAMES)")
        self.add_output("acceptable", shape=n, units=None, desc="1 where all constraints hold")

    def compute(self, inputs, outputs):
        opt = self.options
        c55 = inputs["c55_system" if opt["stability_convention"] == "system" else "c55_platform"]
        m = criteria.margins(
            mooring=opt["mooring"], radius=inputs["radius"], draft=inputs["draft"],
            c55_hydro=c55, c55_mooring=inputs["stiffness"][:, PITCH, PITCH],
            pitch_static=inputs["pitch_static"], pitch_rms=inputs["rms_motion"][:, PITCH],
            tension_static=inputs["tension_static"], tension_rms=inputs["tension_rms"],
            free_surface_rms=inputs["free_surface_rms"], concrete_mass=inputs["concrete_mass"],
            concrete_height=inputs["concrete_height"],
            displacement_mass=inputs["displacement_mass"], volume=inputs["volume"],
            pitch_sigma=opt["pitch_sigma"], static_pitch_classes=opt["static_pitch_classes"])
        flags = np.zeros((m.shape[0], len(criteria.FLAG_NAMES)))
        flags[:, 0] = criteria.invalid_input(
            radius=inputs["radius"], draft=inputs["draft"], depth=inputs["water_depth"],
            tension=inputs["line_tension"], hs=inputs["hs"])
        for col, name in enumerate(criteria.FLAG_NAMES[1:], start=1):
            flags[:, col] = inputs[_FLAG_INPUTS[name]] > 0.5
        # the drag linearisation's failure shares the dynamics flag (the constraints, and so
        # the records and checkpoints of runs before the drag existed, keep their shape)
        flags[inputs["drag_failed"] > 0.5, criteria.FLAG_NAMES.index("dynamics")] = 1.0
        acc, disp, tmax = criteria.figures_of_merit(
            nacelle_acc_rms=inputs["nacelle_rms_acc_in"],
            displacement_mass=inputs["displacement_mass"],
            tension_static=inputs["tension_static"], tension_rms=inputs["tension_rms"])
        finite = np.isfinite(acc) & np.isfinite(tmax) & np.all(np.isfinite(m), axis=1)
        flags[~finite, criteria.FLAG_NAMES.index("dynamics")] = 1.0
        outputs["nacelle_rms_acc"] = np.where(finite, acc, 0.0)
        outputs["displacement"] = disp
        outputs["max_tension"] = np.where(finite, tmax, 0.0)
        m = np.where(np.isfinite(m), m, -1.0)
        m[:, criteria.CONSTRAINT_NAMES.index("solved")] = np.where(flags.any(axis=1), -1.0, 1.0)
        outputs["margins"] = m
        outputs["flags"] = flags
        outputs["acceptable"] = criteria.is_acceptable(outputs["margins"], flags).astype(float)
