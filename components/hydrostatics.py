"""Hydrostatics block: restoring of the floating system (platform + turbine)."""

import openmdao.api as om

from fowt_mdo.physics import hydrostatics


class HydrostaticsComp(om.ExplicitComponent):
    """C33 and C44 = C55 of the system, and the platform-only C55 of the thesis."""

    def initialize(self):
        self.options.declare("num_designs", types=int, default=1, desc="designs per evaluation")

    def setup(self):
        n = self.options["num_designs"]
        self.add_input("radius", shape=n, units="m", desc="hull radius")
        self.add_input("draft", shape=n, units="m", desc="hull draft")
        self.add_input("platform_mass", shape=n, units="kg", desc="platform mass")
        self.add_input("platform_cg_z", shape=n, units="m", desc="platform CG, z")
        self.add_input("turbine_mass", val=0.0, units="kg", desc="turbine mass")
        self.add_input("turbine_cg_z", val=0.0, units="m", desc="turbine CG, z")
        self.add_output("c_hydro", shape=(n, 6, 6), units=None,
                        desc="6x6 hydrostatic + gravity restoring of the system [N/m, N m/rad]")
        self.add_output("c33", shape=n, units="N/m", desc="heave restoring")
        self.add_output("c55_system", shape=n, units="N*m/rad",
                        desc="pitch restoring, platform and turbine weight")
        self.add_output("c55_platform", shape=n, units="N*m/rad",
                        desc="pitch restoring with the platform's weight only (thesis)")

    def compute(self, inputs, outputs):
        c, c55s, c55p = hydrostatics.restoring(
            radius=inputs["radius"], draft=inputs["draft"], platform_mass=inputs["platform_mass"],
            platform_zg=inputs["platform_cg_z"], turbine_mass=inputs["turbine_mass"][0],
            turbine_zg=inputs["turbine_cg_z"][0])
        outputs["c_hydro"], outputs["c33"] = c, c[:, 2, 2]
        outputs["c55_system"], outputs["c55_platform"] = c55s, c55p
