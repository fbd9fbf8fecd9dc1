"""Hydrodynamics block: added mass, radiation damping and exciting force of the cylinder."""

import numpy as np
import openmdao.api as om

from fowt_mdo.physics.hydrodynamics import BACKENDS, batch_coefficients

from .derivatives import DirectionalFD


class HydrodynamicsComp(DirectionalFD, om.ExplicitComponent):
    """Frequency-domain coefficients on the model's frequency grid (analytic backend by default)."""

    SHARED_INPUTS = ()
    CONSTANT_OUTPUTS = ("failed",)

    def initialize(self):
        self.options.declare("num_designs", types=int, default=1, desc="designs per evaluation")
        self.options.declare("omega", types=np.ndarray, desc="frequency grid [rad/s]")
        self.options.declare("backend", default="analytic", values=BACKENDS,
                             desc="'analytic' (matched eigenfunctions) or 'bem' (Capytaine)")
        self.options.declare("wall", default=False, types=bool,
                             desc="also the wave elevation at the upwave wall (analytic)")
        self.options.declare("wall_nodes", default="band", values=("band", "every"),
                             desc="frequencies the wall solver solves: 'band' (29 nodes, the "
                                  "rest interpolated; wall.band_nodes) or 'every' grid frequency")

    def setup(self):
        n, nw = self.options["num_designs"], len(self.options["omega"])
        self.add_input("radius", shape=n, units="m", desc="hull radius")
        self.add_input("draft", shape=n, units="m", desc="hull draft")
        self.add_input("water_depth", shape=n, units="m", desc="water depth")
        self.add_output("added_mass", shape=(n, nw, 6, 6), units=None,
                        desc="added mass A(w) about the waterplane centre [kg, kg m, kg m^2]")
        self.add_output("damping", shape=(n, nw, 6, 6), units=None,
                        desc="radiation damping B(w) [N s/m, N s, N m s]")
        self.add_output("excitation_re", shape=(n, nw, 6), units=None,
                        desc="real part of the exciting force per unit wave amplitude [N/m, N]")
        self.add_output("excitation_im", shape=(n, nw, 6), units=None,
                        desc="imaginary part of the exciting force per unit wave amplitude")
        if self.options["wall"]:
            self.add_output("wall_wave_re", shape=(n, nw), units=None,
                            desc="total (incident + diffracted) elevation at the upwave wall, real")
            self.add_output("wall_wave_im", shape=(n, nw), units=None, desc="its imaginary part")
            self.add_output("wall_rad_re", shape=(n, nw, 6), units=None,
                            desc="elevation there radiated per unit amplitude of each mode, real")
            self.add_output("wall_rad_im", shape=(n, nw, 6), units=None, desc="its imaginary part")
        self.add_output("failed", shape=n, units=None,
                        desc="1 where the coefficients could not be computed (set to 0)")

    def compute(self, inputs, outputs):
        a, b, x = batch_coefficients(inputs["radius"], inputs["draft"], inputs["water_depth"],
                                     self.options["omega"], backend=self.options["backend"])
        bad = ~(np.isfinite(a).reshape(len(a), -1).all(1) & np.isfinite(b).reshape(len(b), -1).all(1)
                & np.isfinite(x).reshape(len(x), -1).all(1))
        if self.options["wall"]:
            from fowt_mdo.physics.hydrodynamics import batch_wall_elevation

            eta, rad = batch_wall_elevation(inputs["radius"], inputs["draft"],
                                            inputs["water_depth"], self.options["omega"],
                                            n_nodes=None if self.options["wall_nodes"] == "every"
                                            else "band")
            bad |= ~(np.isfinite(eta).all(1) & np.isfinite(rad).reshape(len(rad), -1).all(1))
            eta[bad], rad[bad] = 0.0, 0.0
            outputs["wall_wave_re"], outputs["wall_wave_im"] = eta.real, eta.imag
            outputs["wall_rad_re"], outputs["wall_rad_im"] = rad.real, rad.imag
        a[bad], b[bad], x[bad] = 0.0, 0.0, 0.0
        outputs["added_mass"], outputs["damping"] = a, b
        outputs["excitation_re"], outputs["excitation_im"] = x.real, x.imag
        outputs["failed"] = bad.astype(float)
