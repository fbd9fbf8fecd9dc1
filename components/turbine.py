"""Turbine block: NREL 5 MW mass matrix, aerodynamic damping, thrust and moment."""

import openmdao.api as om

from fowt_mdo.constants import WIND_SPEED
from fowt_mdo.physics import turbine


class TurbineComp(om.ExplicitComponent):
    """Turbine properties at the operating wind speed (no inputs: both are options)."""

    def initialize(self):
        self.options.declare("rotor", default="thesis", values=turbine.ROTORS,
                             desc="'thesis' (800 kN, 2T/U at 11 m/s) or 'bem' (NREL 5 MW table)")
        self.options.declare("wind_speed", default=WIND_SPEED, types=float,
                             desc="hub-height wind speed of the operating point [m/s]")

    def _properties(self):
        return turbine.properties(self.options["rotor"], self.options["wind_speed"])

    def setup(self):
        p = self._properties()
        self.add_output("mass", val=p["mass"], units="kg", desc="rotor + nacelle + tower mass")
        self.add_output("cg_z", val=p["cg"][2], units="m", desc="turbine CG above the waterline")
        self.add_output("mass_matrix", val=p["mass_matrix"], shape=(6, 6), units=None,
                        desc="6x6 turbine mass matrix about the waterplane centre [kg, kg m, kg m^2]")
        self.add_output("damping", val=p["damping"], shape=(6, 6), units=None,
                        desc="6x6 linearised aerodynamic damping [N s/m, N s, N m s]")
        self.add_output("thrust", val=p["thrust"], units="N", desc="rotor thrust")
        self.add_output("moment", val=p["moment"], units="N*m",
                        desc="thrust moment about the waterline (thrust x hub height)")
        self.add_output("hub_height", val=p["hub_height"], units="m", desc="hub height above SWL")

    def compute(self, inputs, outputs):
        p = self._properties()
        outputs["mass"], outputs["cg_z"] = p["mass"], p["cg"][2]
        outputs["mass_matrix"], outputs["damping"] = p["mass_matrix"], p["damping"]
        outputs["thrust"], outputs["moment"] = p["thrust"], p["moment"]
        outputs["hub_height"] = p["hub_height"]
