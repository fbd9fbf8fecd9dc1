"""Mooring block: the eight-line system at zero offset and at the static offset
(:mod:`fowt_mdo.physics.mooring.system`)."""

import numpy as np
import openmdao.api as om

from fowt_mdo.constants import MOORING_TYPES
from fowt_mdo.physics import statics
from fowt_mdo.physics.mooring import system as mooring

from .derivatives import DirectionalFD


def _declare(comp):
    comp.options.declare("num_designs", types=int, default=1, desc="designs per evaluation")
    comp.options.declare("mooring", values=MOORING_TYPES, desc="mooring system class")


def _geometry_inputs(comp, n):
    comp.add_input("radius", shape=n, units="m", desc="hull radius (fairleads on the rim)")
    comp.add_input("draft", shape=n, units="m", desc="hull draft (fairleads at the keel)")
    comp.add_input("water_depth", shape=n, units="m", desc="water depth")
    comp.add_input("line_angle", shape=n, units="deg",
                   desc="angle between free surface and fairlead-anchor chord")


class MooringZeroComp(DirectionalFD, om.ExplicitComponent):
    """Zero offset: unstretched line length giving the pretension, and the vertical force F3."""

    SHARED_INPUTS = ()
    CONSTANT_OUTPUTS = ("failed",)

    def initialize(self):
        _declare(self)

    def setup(self):
        n = self.options["num_designs"]
        _geometry_inputs(self, n)
        self.add_input("line_tension", shape=n, units="N", desc="fairlead pretension per line")
        self.add_output("f3", shape=n, units="N",
                        desc="total downward vertical mooring force at zero offset")
        self.add_output("line_length", shape=n, units="m", desc="unstretched line length")
        self.add_output("anchor_radius", shape=n, units="m", desc="anchor radius from hull axis")
        self.add_output("failed", shape=n, units=None, desc="1 where no line solution exists")
        self.add_discrete_output("notes", val=[""] * n, desc="why the line solution failed")

    def compute(self, inputs, outputs, discrete_inputs, discrete_outputs):
        res = mooring.zero_offset(
            self.options["mooring"], radius=inputs["radius"], draft=inputs["draft"],
            depth=inputs["water_depth"], pretension=inputs["line_tension"],
            angle_deg=inputs["line_angle"])
        outputs["f3"], outputs["line_length"] = res["f3"], res["line_length"]
        outputs["anchor_radius"] = res["anchor_radius"]
        outputs["failed"] = (~np.asarray(res["ok"], bool)).astype(float)
        discrete_outputs["notes"] = list(res["reason"])


class MooringOffsetComp(DirectionalFD, om.ExplicitComponent):
    """At the static offset: stiffness, static tensions, tension sensitivities, equilibrium check."""

    SHARED_INPUTS = ("thrust", "moment")
    CONSTANT_OUTPUTS = ("failed", "no_equilibrium")

    def initialize(self):
        _declare(self)

    def setup(self):
        n = self.options["num_designs"]
        _geometry_inputs(self, n)
        self.add_input("line_length", shape=n, units="m", desc="unstretched line length")
        self.add_input("surge", shape=n, units="m", desc="static surge offset")
        self.add_input("heave", shape=n, units="m", desc="static heave offset")
        self.add_input("pitch", shape=n, units="rad", desc="static pitch offset")
        self.add_input("f3", shape=n, units="N", desc="vertical mooring force at zero offset")
        self.add_input("c_hydro", shape=(n, 6, 6), units=None, desc="hydrostatic restoring")
        self.add_input("thrust", val=0.0, units="N", desc="rotor thrust")
        self.add_input("moment", val=0.0, units="N*m", desc="thrust moment about the waterline")
        self.add_output("stiffness", shape=(n, 6, 6), units=None,
                        desc="6x6 mooring stiffness at the offset [N/m, N, N m/rad]")
        self.add_output("tension", shape=(n, 2), units="N",
                        desc="static fairlead tension of a windward and a leeward line")
        self.add_output("tension_sensitivity", shape=(n, 2, 6), units=None,
                        desc="dT/dxi of windward and leeward line [N/m, N/rad]")
        self.add_output("failed", shape=n, units=None, desc="1 where the mooring failed at offset")
        self.add_output("no_equilibrium", shape=n, units=None,
                        desc="1 where the static residual did not vanish")
        self.add_discrete_output("notes", val=[""] * n, desc="why the mooring failed at offset")

    def compute(self, inputs, outputs, discrete_inputs, discrete_outputs):
        xi = statics.offset6(inputs["surge"], inputs["heave"], inputs["pitch"])
        res = mooring.at_offset(
            self.options["mooring"], radius=inputs["radius"], draft=inputs["draft"],
            depth=inputs["water_depth"], angle_deg=inputs["line_angle"],
            line_length=inputs["line_length"], offset=xi)
        ok = np.asarray(res["ok"], bool)
        outputs["stiffness"] = np.where(ok[:, None, None], res["stiffness"], 0.0)
        outputs["tension"] = np.where(ok[:, None], res["tension"], 0.0)
        outputs["tension_sensitivity"] = np.where(ok[:, None, None], res["tension_sensitivity"], 0.0)
        outputs["failed"] = (~ok).astype(float)
        discrete_outputs["notes"] = list(res["reason"])
        r = statics.residual(offset=xi, mooring_force=res["force"], f3=inputs["f3"],
                             c_hydro=inputs["c_hydro"], thrust=inputs["thrust"][0],
                             moment=inputs["moment"][0])
        done = statics.converged(r, thrust=inputs["thrust"][0], moment=inputs["moment"][0])
        outputs["no_equilibrium"] = (~done).astype(float)
