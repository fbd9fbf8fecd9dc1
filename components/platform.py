"""Platform block: steel shell, concrete ballast, mass properties.

Partials analytic (:func:`fowt_mdo.physics.partials.platform_partials`), declared per design
(each output of design k depends on the inputs of design k and the shared turbine mass).
"""

import numpy as np
import openmdao.api as om

from fowt_mdo.constants import RHO_WATER
from fowt_mdo.physics import platform
from fowt_mdo.physics.partials import MASS_MATRIX_ENTRIES, PLATFORM_WRT, platform_partials

#: scalar outputs (n,) whose gradient has their own name in platform_partials
_SCALARS = ("volume", "displacement_mass", "steel_mass", "concrete_mass", "concrete_height",
            "mass", "cg_z")


def _outputs_of(wrt):
    """The scalar outputs that depend on input ``wrt`` (the geometry alone: the first three)."""
    return _SCALARS if wrt in ("radius", "draft") else _SCALARS[3:]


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
        ar = np.arange(n)
        mm_cols = [6 * i + j for i, j, _, _ in MASS_MATRIX_ENTRIES]
        for wrt in PLATFORM_WRT:
            cols = np.zeros(n, int) if wrt == "turbine_mass" else ar
            for out in _outputs_of(wrt):
                self.declare_partials(out, wrt, rows=ar, cols=cols)
            self.declare_partials("mass_matrix", wrt, cols=np.repeat(cols, len(mm_cols)),
                                  rows=(36 * ar[:, None] + np.array(mm_cols)).ravel())
            self.declare_partials("inertia_cg", wrt, rows=np.arange(3 * n),
                                  cols=np.repeat(cols, 3))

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

    def compute_partials(self, inputs, partials):
        g = platform_partials(radius=inputs["radius"], draft=inputs["draft"], f3=inputs["f3"],
                              turbine_mass=inputs["turbine_mass"][0])
        for k, wrt in enumerate(PLATFORM_WRT):
            for out in _outputs_of(wrt):
                partials[out, wrt] = g[out][:, k]
            partials["mass_matrix", wrt] = np.stack(
                [sign * g[agg][:, k] for _, _, sign, agg in MASS_MATRIX_ENTRIES], axis=1).ravel()
            partials["inertia_cg", wrt] = np.stack(
                [g["inertia_cg_xy"][:, k], g["inertia_cg_xy"][:, k], g["inertia_z"][:, k]],
                axis=1).ravel()
