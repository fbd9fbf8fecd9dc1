"""Dynamics block: equations of motion, RAOs, natural frequencies and RMS responses."""

import logging

import numpy as np
import openmdao.api as om

from fowt_mdo.constants import N_RESOLVED
from fowt_mdo.physics import conventions, dynamics, response, waves
from fowt_mdo.physics.batching import repeated_rows

from .derivatives import DirectionalFD

#: every per-design input but the wave height: rows equal in these have the same RAOs
#: (when nothing depends on the sea state, i.e. without drag)
_DESIGN_INPUTS = ("platform_mass_matrix", "added_mass", "damping", "excitation_re",
                  "excitation_im", "c_hydro", "stiffness", "tension_sensitivity", "radius",
                  "water_depth")
logger = logging.getLogger(__name__)
_WALL_INPUTS = ("wall_wave_re", "wall_wave_im", "wall_rad_re", "wall_rad_im")
_THESIS = conventions.PRESETS["thesis"]


class DynamicsComp(DirectionalFD, om.ExplicitComponent):
    """Solves the equations of motion on the frequency grid and integrates a spectrum.

    With the thesis's options (uniform grid, no drag, uncoupled frequencies, incident wave
    at the wall) the 6-dof equations on the common grid, as Tracy; otherwise the head-sea
    response of :func:`fowt_mdo.physics.response.head_sea_response` (resolved grid per row,
    linearised drag, coupled frequencies), the RAO outputs on the common grid.
    """

    SHARED_INPUTS = ("turbine_mass_matrix", "turbine_damping", "hub_height", "cd_side", "cd_keel")
    CONSTANT_OUTPUTS = ("singular", "drag_failed")

    def initialize(self):
        o = self.options
        o.declare("num_designs", types=int, default=1, desc="designs per evaluation")
        o.declare("omega", types=np.ndarray, desc="frequency grid [rad/s]")
        o.declare("spectrum", default="pm", values=waves.SPECTRA, desc="wave spectrum")
        o.declare("tp", default=None, types=(float, type(None)),
                  desc="peak period [s] for the two-parameter spectra")
        for key in ("grid", "natural_frequencies", "wall_wave"):
            o.declare(key, default=_THESIS[key], values=conventions.CHOICES[key],
                      desc=f"physics option {key} (fowt_mdo.physics.conventions)")
        o.declare("grid_points", default=N_RESOLVED, types=int, desc="nodes of a resolved grid")
        o.declare("cd_side", default=0.0, types=float, desc="default drag coefficient, side")
        o.declare("cd_keel", default=0.0, types=float, desc="default drag coefficient, keel")

    def setup(self):
        o = self.options
        n, nw = o["num_designs"], len(o["omega"])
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
        if o["wall_wave"] == "total":
            for name, shape in zip(_WALL_INPUTS, ((n, nw),) * 2 + ((n, nw, 6),) * 2):
                self.add_input(name, shape=shape, units=None,
                               desc="wave elevation at the upwave wall (hydrodynamics)")
        self.add_input("radius", shape=n, units="m", desc="hull radius")
        self.add_input("draft", shape=n, units="m", desc="hull draft")
        self.add_input("water_depth", shape=n, units="m", desc="water depth")
        self.add_input("hs", shape=n, units="m", desc="significant wave height")
        self.add_input("hub_height", val=90.0, units="m", desc="hub height above SWL")
        self.add_input("cd_side", val=o["cd_side"], units=None, desc="Morison Cd of the side")
        self.add_input("cd_keel", val=o["cd_keel"], units=None, desc="Morison Cd of the keel")
        self.add_output("rms_motion", shape=(n, 6), units=None,
                        desc="RMS of surge, sway, heave [m], roll, pitch, yaw [rad]")
        self.add_output("nacelle_rms", shape=n, units="m", desc="RMS nacelle displacement")
        self.add_output("nacelle_rms_acc", shape=n, units="m/s**2", desc="RMS nacelle acceleration")
        self.add_output("tension_rms", shape=(n, 2), units="N",
                        desc="RMS tension of a windward and a leeward line")
        self.add_output("free_surface_rms", shape=n, units="m",
                        desc="RMS relative free surface at the windward edge")
        self.add_output("natural_frequencies", shape=(n, 3), units="rad/s",
                        desc=f"{o['natural_frequencies']} natural frequencies in surge, heave, pitch")
        self.add_output("rao_re", shape=(n, nw, 6), units=None, desc="motion RAOs, real part")
        self.add_output("rao_im", shape=(n, nw, 6), units=None, desc="motion RAOs, imaginary part")
        self.add_output("singular", shape=n, units=None, desc="1 where the EoM were singular")
        self.add_output("drag_failed", shape=n, units=None,
                        desc="1 where the drag linearisation did not converge")

    def _thesis_model(self, inputs):
        o = self.options
        return (o["grid"] == "uniform" and o["natural_frequencies"] == "uncoupled"
                and o["wall_wave"] == "incident" and not inputs["cd_side"][0]
                and not inputs["cd_keel"][0])

    def compute(self, inputs, outputs):
        """RAOs and natural frequencies once per distinct row (rows differing only in the
        wave height share them in the thesis's model), spectra and RMS values per row."""
        w = self.options["omega"]
        thesis = self._thesis_model(inputs)
        keys = _DESIGN_INPUTS + (() if thesis else ("draft", "hs"))
        keys += _WALL_INPUTS if self.options["wall_wave"] == "total" else ()
        first, inverse = repeated_rows(*(inputs[k] for k in keys))
        u = {k: inputs[k][first] for k in keys}
        mass = u["platform_mass_matrix"] + inputs["turbine_mass_matrix"][None]
        stiff = u["c_hydro"] + u["stiffness"]
        damp = u["damping"] + inputs["turbine_damping"][None, None]
        exc = u["excitation_re"] + 1j * u["excitation_im"]
        wn = dynamics.natural_frequencies(w, mass=mass, added_mass=u["added_mass"], stiffness=stiff)
        common = dict(hub_height=inputs["hub_height"][0], radius=u["radius"],
                      tension_sensitivity=u["tension_sensitivity"])
        if thesis:
            xi, singular = dynamics.raos(w, mass=mass, added_mass=u["added_mass"], damping=damp,
                                         stiffness=stiff, excitation=exc)
            k = waves.wavenumber(w[None, :], u["water_depth"][:, None])
            der = dynamics.derived_raos(w, xi, wavenumber=k, **common)
            grid, xi_grid, failed, weights = w, xi, np.zeros(len(first), bool), None
        else:
            xi, xi_grid, grid, weights, der, singular, failed, wn = self._head_sea(
                inputs, u, mass, stiff, damp, exc, wn, common)
            weights = weights[inverse]
        xi, der = xi[inverse], {name: rao[inverse] for name, rao in der.items()}
        xi_grid = xi_grid[inverse]
        grid = grid if grid.ndim == 1 else grid[inverse]
        s = waves.spectrum(self.options["spectrum"], grid if grid.ndim == 2 else grid[None, :],
                           hs=inputs["hs"][:, None], tp=self.options["tp"])
        outputs["rms_motion"] = dynamics.rms(grid, xi_grid, s, weights)
        for out, name in (("nacelle_rms", "nacelle"), ("nacelle_rms_acc", "nacelle_acc"),
                          ("tension_rms", "tension"), ("free_surface_rms", "free_surface")):
            outputs[out] = dynamics.rms(grid, der[name], s, weights)
        outputs["natural_frequencies"] = wn[inverse]
        outputs["rao_re"], outputs["rao_im"] = xi.real, xi.imag
        outputs["singular"] = singular[inverse].astype(float)
        outputs["drag_failed"] = failed[inverse].astype(float)
        if failed.any():
            logger.warning("drag linearisation not converged in %d of %d rows (flagged: "
                           "dynamics)", int(failed[inverse].sum()), len(inverse))

    def _head_sea(self, inputs, u, mass, stiff, damp, exc, wn, common):
        """The best-estimate path: RAOs on the common grid and on each row's grid (6 dofs,
        zeros outside the head-sea modes), the derived RAOs on the rows' grids, flags."""
        o = self.options
        w = o["omega"]
        n = len(u["radius"])
        res = response.head_sea_response(
            w, mass=mass, added_mass=u["added_mass"], damping=damp, stiffness=stiff, force=exc,
            radius=u["radius"], draft=u["draft"], depth=u["water_depth"], hs=u["hs"],
            spectrum=o["spectrum"], tp=o["tp"], cd_side=inputs["cd_side"][0],
            cd_keel=inputs["cd_keel"][0], n_points=o["grid_points"], start=wn, grid=o["grid"])
        head = list(response.HEAD)
        xi_grid = np.zeros(res["xi"].shape[:2] + (6,), complex)
        xi_grid[..., head] = res["xi"]
        xi = np.zeros((n, len(w), 6), complex)
        xi[..., head] = res["base_xi"]
        wall = None
        if o["wall_wave"] == "total":
            radius, depth = u["radius"][:, None], u["water_depth"][:, None]

            def phase(ww):
                return waves.wavenumber(ww, depth) * radius

            wall = (response.on_rows(w, u["wall_wave_re"] + 1j * u["wall_wave_im"], res,
                                     phase=phase),
                    response.on_rows(w, u["wall_rad_re"] + 1j * u["wall_rad_im"], res))
        der = dynamics.derived_raos(res["omega"], xi_grid, wavenumber=res["wavenumber"],
                                    wall=wall, **common)
        if o["natural_frequencies"] == "coupled":
            wn = res["frequencies"]
        return (xi, xi_grid, res["omega"], res["weights"], der, res["singular"],
                ~res["converged"], wn)
