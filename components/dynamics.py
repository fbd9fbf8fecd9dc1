"""Dynamics block: equations of motion, RAOs, natural frequencies and RMS responses."""

import numpy as np
import openmdao.api as om

from fowt_mdo.physics import dynamics, waves
from fowt_mdo.physics.batching import repeated_rows

#: every per-design input but the wave height: rows equal in these have the same RAOs
_DESIGN_INPUTS = ("platform_mass_matrix", "added_mass", "damping", "excitation_re",
                  "excitation_im", "c_hydro", "stiffness", "tension_sensitivity", "radius",
                  "water_depth")


class DynamicsComp(om.ExplicitComponent):
    """Solves the 6-dof equations of motion on the frequency grid and integrates a spectrum."""

    def initialize(self):
        self.options.declare("num_designs", types=int, default=1, desc="designs per evaluation")
        self.options.declare("omega", types=np.ndarray, desc="frequency grid [rad/s]")
        self.options.declare("spectrum", default="pm", values=waves.SPECTRA, desc="wave spectrum")
        self.options.declare("tp", default=None, types=(float, type(None)),
                             desc="peak period [s] for the two-parameter spectra")

    def setup(self):
        n, nw = self.options["num_designs"], len(self.options["omega"])
        six, six_w = (n, 6, 6), (n, nw, 6, 6)
        for name, shape, desc in (
            ("platform_mass_matrix", six, "platform mass matrix"),
            ("turbine_mass_matrix", (6, 6), "turbine mass matrix"),
            ("turbine_damping", (6, 6), "aerodynamic damping"),
            ("added_mass", six_w, "added mass A(w)"), ("damping", six_w, "radiation damping B(w)"),
            ("excitation_re", (n, nw, 6), "exciting force, real part"),
            ("excitation_im", (n, nw, 6), "exciting force, imaginary part"),
            ("c_hydro", six, "hydrostatic restoring"), ("stiffness", six, "mooring stiffness"),
            ("tension_sensitivity", (n, 2, 6), "dT/dxi, windward and leeward line"),
        ):
            self.add_input(name, shape=shape, units=None, desc=f"{desc} [SI]")
        self.add_input("radius", shape=n, units="m", desc="hull radius")
        self.add_input("water_depth", shape=n, units="m", desc="water depth")
        self.add_input("hs", shape=n, units="m", desc="significant wave height")
        self.add_input("hub_height", val=90.0, units="m", desc="hub height above SWL")
        self.add_output("rms_motion", shape=(n, 6), units=None,
                        desc="RMS of surge, sway, heave [m], roll, pitch, yaw [rad]")
        self.add_output("nacelle_rms", shape=n, units="m", desc="RMS nacelle displacement")
        self.add_output("nacelle_rms_acc", shape=n, units="m/s**2", desc="RMS nacelle acceleration")
        self.add_output("tension_rms", shape=(n, 2), units="N",
                        desc="RMS tension of a windward and a leeward line")
        self.add_output("free_surface_rms", shape=n, units="m",
                        desc="RMS relative free surface at the windward edge")
        self.add_output("natural_frequencies", shape=(n, 3), units="rad/s",
                        desc="uncoupled natural frequencies in surge, heave, pitch")
        self.add_output("rao_re", shape=(n, nw, 6), units=None, desc="motion RAOs, real part")
        self.add_output("rao_im", shape=(n, nw, 6), units=None, desc="motion RAOs, imaginary part")
        self.add_output("singular", shape=n, units=None, desc="1 where the EoM were singular")

    def compute(self, inputs, outputs):
        """RAOs and natural frequencies once per distinct design (rows differing only in the
        wave height share them), spectra and RMS values per row."""
        w = self.options["omega"]
        first, inverse = repeated_rows(*(inputs[k] for k in _DESIGN_INPUTS))
        u = {k: inputs[k][first] for k in _DESIGN_INPUTS}
        mass = u["platform_mass_matrix"] + inputs["turbine_mass_matrix"][None]
        stiff = u["c_hydro"] + u["stiffness"]
        damp = u["damping"] + inputs["turbine_damping"][None, None]
        exc = u["excitation_re"] + 1j * u["excitation_im"]
        xi, singular = dynamics.raos(w, mass=mass, added_mass=u["added_mass"], damping=damp,
                                     stiffness=stiff, excitation=exc)
        k = waves.wavenumber(w[None, :], u["water_depth"][:, None])
        der = dynamics.derived_raos(w, xi, hub_height=inputs["hub_height"][0],
                                    radius=u["radius"], wavenumber=k,
                                    tension_sensitivity=u["tension_sensitivity"])
        xi, der = xi[inverse], {name: rao[inverse] for name, rao in der.items()}
        s = waves.spectrum(self.options["spectrum"], w[None, :], hs=inputs["hs"][:, None],
                           tp=self.options["tp"])
        outputs["rms_motion"] = dynamics.rms(w, xi, s)
        outputs["nacelle_rms"] = dynamics.rms(w, der["nacelle"], s)
        outputs["nacelle_rms_acc"] = dynamics.rms(w, der["nacelle_acc"], s)
        outputs["tension_rms"] = dynamics.rms(w, der["tension"], s)
        outputs["free_surface_rms"] = dynamics.rms(w, der["free_surface"], s)
        outputs["natural_frequencies"] = dynamics.natural_frequencies(
            w, mass=mass, added_mass=u["added_mass"], stiffness=stiff)[inverse]
        outputs["rao_re"], outputs["rao_im"] = xi.real, xi.imag
        outputs["singular"] = singular[inverse].astype(float)
