"""Hydrostatics block: restoring of the floating system (platform + turbine).

Partials analytic (:func:`fowt_mdo.physics.partials.hydrostatics_partials`), per design.
"""

import numpy as np
import openmdao.api as om

from fowt_mdo.constants import HEAVE, PITCH, ROLL
from fowt_mdo.physics import hydrostatics
from fowt_mdo.physics.partials import hydrostatics_partials

#: c_hydro entries (flat, within a design's 6x6) and the scalar output each one copies
_MATRIX = ((6 * HEAVE + HEAVE, "c33"), (6 * ROLL + ROLL, "c55_system"),
           (6 * PITCH + PITCH, "c55_system"))
_SHARED = ("turbine_mass", "turbine_cg_z")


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
        ar = np.arange(n)
        one = np.ones(1)
        pairs = hydrostatics_partials(radius=one, draft=one, platform_mass=one, platform_zg=one,
                                      turbine_mass=1.0, turbine_zg=1.0)
        for out, wrt in pairs:
            cols = np.zeros(n, int) if wrt in _SHARED else ar
            self.declare_partials(out, wrt, rows=ar, cols=cols)
        for wrt in {w for _, w in pairs}:
            entries = [k for k, src in _MATRIX if (src, wrt) in pairs]
            cols = np.zeros(n, int) if wrt in _SHARED else ar
            self.declare_partials("c_hydro", wrt, cols=np.repeat(cols, len(entries)),
                                  rows=(36 * ar[:, None] + np.array(entries)).ravel())

    def compute(self, inputs, outputs):
        c, c55s, c55p = hydrostatics.restoring(
            radius=inputs["radius"], draft=inputs["draft"], platform_mass=inputs["platform_mass"],
            platform_zg=inputs["platform_cg_z"], turbine_mass=inputs["turbine_mass"][0],
            turbine_zg=inputs["turbine_cg_z"][0])
        outputs["c_hydro"], outputs["c33"] = c, c[:, 2, 2]
        outputs["c55_system"], outputs["c55_platform"] = c55s, c55p

    def compute_partials(self, inputs, partials):
        g = hydrostatics_partials(
            radius=inputs["radius"], draft=inputs["draft"], platform_mass=inputs["platform_mass"],
            platform_zg=inputs["platform_cg_z"], turbine_mass=inputs["turbine_mass"][0],
            turbine_zg=inputs["turbine_cg_z"][0])
        for (out, wrt), val in g.items():
            partials[out, wrt] = val
        for wrt in {w for _, w in g}:
            partials["c_hydro", wrt] = np.stack(
                [g[src, wrt] for _, src in _MATRIX if (src, wrt) in g], axis=1).ravel()
