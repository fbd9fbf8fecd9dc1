"""Platform block: steel shell, concrete ballast, mass properties."""

import openmdao.api as om

from fowt_mdo.constants import RHO_WATER
from fowt_mdo.physics import platform


class PlatformComp(om.ExplicitComponent):
    """Shell and ballast of the concrete-ballasted steel cylinder (batched over designs)."""

    def initialize(self):
        self.options.declare("num_designs", types=int, default=1, desc="designs per evaluation")

    def setup(self):
        n = self.options["num_designs"]
        self.add_input("radius", shape=n, units="m", desc="hull radius")
        self.add_input("draft", shape=n, units="m", desc="hull draft below the waterline")
        self.add_input("f3", shape=n, units="N", desc="downward mooring force at zero offset")
        self.add_input("turbine_mass", val=0.0, units="kg", desc="turbine mass")
        for name, units, desc in (
            ("volume", "m**3", "displaced volume pi r^2 d"),
            ("displacement_mass", "kg", "displaced mass rho pi r^2 d"),
            ("steel_mass", "kg", "steel shell mass"),
            ("concrete_mass", "kg", "concrete ballast mass (negative: not buildable)"),
            ("concrete_height", "m", "concrete ballast height"),
            ("mass", "kg", "platform mass (steel + concrete)"),
            ("cg_z", "m", "platform centre of gravity, z"),
        ):
            self.add_output(name, shape=n, units=units, desc=desc)
        self.add_output("mass_matrix", shape=(n, 6, 6), units=None,
                        desc="platform 6x6 mass matrix about the waterplane centre [kg, kg m, kg m^2]")
        self.add_output("inertia_cg", shape=(n, 3), units="kg*m**2",
                        desc="roll, pitch, yaw inertia about the platform's own CG")

    def compute(self, inputs, outputs):
        r, d = inputs["radius"], inputs["draft"]
        m_c, h_c = platform.ballast(radius=r, draft=d, f3=inputs["f3"],
                                    turbine_mass=inputs["turbine_mass"][0])
        m, cg, mm, icg = platform.mass_properties(radius=r, draft=d, concrete_mass=m_c,
                                                  concrete_height=h_c)
        vol = platform.displaced_volume(radius=r, draft=d)
        outputs["volume"], outputs["displacement_mass"] = vol, RHO_WATER * vol
        outputs["steel_mass"] = platform.steel_mass(radius=r, draft=d)
        outputs["concrete_mass"], outputs["concrete_height"] = m_c, h_c
        outputs["mass"], outputs["cg_z"] = m, cg[:, 2]
        outputs["mass_matrix"], outputs["inertia_cg"] = mm, icg
