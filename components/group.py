"""The analysis of one batch of designs, hull to figures of merit, as one OpenMDAO group.

Blocks in the data-flow order of the thesis's N-squared diagram, wired with explicit
connections (no ``promotes=["*"]``) so the N2 diagram shows who feeds whom::

    design -> turbine -> mooring0 -> platform -> hydrostatics -> hydrodynamics
           -> statics (implicit, batched Newton) -> mooring -> dynamics -> merit

Design inputs are the promoted outputs of the ``design`` component: ``radius``, ``draft``,
``water_depth``, ``line_tension``, ``line_angle``, ``hs``, each of shape (num_designs,), and
the drag coefficients ``cd_side``, ``cd_keel`` (scalars; their defaults are the physics
preset's, :mod:`fowt_mdo.physics.conventions`).

Derivatives (issue 16), decided and measured: the closed-form blocks (platform,
hydrostatics, merit) declare analytic partials, sparse per design; the turbine has no
inputs. The statics declares its residual's partials (exact, or differences of the mooring
force with every design moved at once) and solves its own 3x3 linear systems, so the
implicit function theorem needs no DirectSolver. The heavy blocks (mooring at zero offset
and at the offset, hydrodynamics, dynamics) are matrix-free: forward Jacobian-vector
products by one central difference along the seed with a step per design
(:mod:`.derivatives`). Not per-component Jacobians: the coefficients are (n, n_w, 6, 6)
and dynamics reads them all, so a Jacobian would be millions of entries for a population,
allocated at set-up, and dynamics's columns (n_w x 84 per design) could not be differenced
in reasonable time. Not a semi-total subgroup either: it would rename every path
(``dynamics.rao_re`` becomes ``sub.dynamics.rao_re``), which the study, the records and the
tests read. Matrix-free allocates nothing and ``run_model`` never calls it (throughput and
set-up unchanged, ``benchmarks/results_derivatives.md``). Forward mode only; one total
derivative column costs two evaluations of each heavy block, and a seed that spans all
designs (a total coloring over the design axis) serves the whole batch. Derivatives through
a component that declares none are refused in one line (:meth:`FOWTGroup._linearize`).
"""

import numpy as np
import openmdao.api as om

from fowt_mdo.constants import DYNAMIC_PITCH_SIGMA, MOORING_TYPES, N_RESOLVED, WIND_SPEED, default_omega
from fowt_mdo.physics import conventions
from fowt_mdo.physics.hydrodynamics import BACKENDS
from fowt_mdo.physics.hydrostatics import CONVENTIONS
from fowt_mdo.physics.waves import SPECTRA

from .derivatives import require_partials
from .dynamics import DynamicsComp
from .hydrodynamics import HydrodynamicsComp
from .hydrostatics import HydrostaticsComp
from .merit import MeritComp
from .mooring import MooringOffsetComp, MooringZeroComp
from .platform import PlatformComp
from .statics import StaticsComp
from .turbine import TurbineComp

DESIGN_INPUTS = (  # name, units, default, description
    ("radius", "m", 10.0, "hull radius"),
    ("draft", "m", 29.125, "hull draft below the still water line"),
    ("water_depth", "m", 200.0, "water depth"),
    ("line_tension", "N", 488.0e3 * 9.80665, "pretension per line at zero offset"),
    ("line_angle", "deg", 90.0, "angle between free surface and fairlead-anchor chord"),
    ("hs", "m", 6.0, "significant wave height"),
)


def _connect(group, src, targets):
    for t in targets:
        group.connect(src, t)


class FOWTGroup(om.Group):
    """Floating wind turbine analysis, batched over ``num_designs`` designs of one class."""

    def initialize(self):
        o = self.options
        o.declare("num_designs", types=int, default=1, desc="designs per evaluation")
        o.declare("mooring", values=MOORING_TYPES, desc="mooring system class")
        o.declare("omega", types=np.ndarray, default=default_omega(), desc="frequency grid")
        o.declare("hydro_backend", default="analytic", values=BACKENDS, desc="hydrodynamics")
        o.declare("spectrum", default="pm", values=SPECTRA, desc="wave spectrum")
        o.declare("tp", default=None, types=(float, type(None)), desc="peak period [s]")
        o.declare("stability_convention", default="system", values=CONVENTIONS,
                  desc="C55 for the stability constraints: whole system or platform (thesis)")
        thesis = conventions.PRESETS["thesis"]
        for key in ("rotor", "grid", "natural_frequencies", "wall_wave"):
            o.declare(key, default=thesis[key], values=conventions.CHOICES[key],
                      desc=f"physics option {key} (fowt_mdo.physics.conventions)")
        o.declare("cd_side", default=0.0, types=float, desc="Morison drag coefficient, side")
        o.declare("cd_keel", default=0.0, types=float, desc="Morison drag coefficient, keel")
        o.declare("grid_points", default=N_RESOLVED, types=int, desc="nodes of a resolved grid")
        o.declare("wind_speed", default=WIND_SPEED, types=float, desc="hub wind speed [m/s]")
        o.declare("pitch_sigma", default=DYNAMIC_PITCH_SIGMA, types=float,
                  desc="sigma multiplier of the dynamic pitch constraint")
        o.declare("static_pitch_classes", default=("slack",), types=tuple,
                  desc="mooring classes the 5 deg static pitch limit applies to")

    def setup(self):
        o = self.options
        n, kind = o["num_designs"], o["mooring"]
        nd = {"num_designs": n}
        ivc = om.IndepVarComp()
        for name, units, val, desc in DESIGN_INPUTS:
            ivc.add_output(name, val=np.full(n, val), units=units, desc=desc)
        ivc.add_output("cd_side", val=o["cd_side"], units=None, desc="Morison Cd of the hull's side")
        ivc.add_output("cd_keel", val=o["cd_keel"], units=None, desc="Morison Cd of the keel")
        self.add_subsystem("design", ivc, promotes_outputs=[d[0] for d in DESIGN_INPUTS]
                           + ["cd_side", "cd_keel"])
        self.add_subsystem("turbine", TurbineComp(rotor=o["rotor"], wind_speed=o["wind_speed"]))
        self.add_subsystem("mooring0", MooringZeroComp(mooring=kind, **nd))
        self.add_subsystem("platform", PlatformComp(**nd))
        self.add_subsystem("hydrostatics", HydrostaticsComp(**nd))
        self.add_subsystem("hydrodynamics", HydrodynamicsComp(
            omega=o["omega"], backend=o["hydro_backend"], wall=o["wall_wave"] == "total", **nd))
        self.add_subsystem("statics", StaticsComp(mooring=kind, **nd))
        self.add_subsystem("mooring", MooringOffsetComp(mooring=kind, **nd))
        self.add_subsystem("dynamics", DynamicsComp(
            omega=o["omega"], spectrum=o["spectrum"], tp=o["tp"], grid=o["grid"],
            natural_frequencies=o["natural_frequencies"], wall_wave=o["wall_wave"],
            grid_points=o["grid_points"], cd_side=o["cd_side"], cd_keel=o["cd_keel"], **nd))
        self.add_subsystem("merit", MeritComp(
            mooring=kind, stability_convention=o["stability_convention"],
            pitch_sigma=o["pitch_sigma"], static_pitch_classes=o["static_pitch_classes"], **nd))
        self._wire()

    def _linearize(self, *args, **kwargs):
        """Refuse, in one line, derivatives through a component that declares none
        (:func:`.derivatives.require_partials`): a gradient driver would otherwise get zeros."""
        require_partials(self)
        super()._linearize(*args, **kwargs)

    def _wire(self):
        geo = ("mooring0", "statics", "mooring")
        _connect(self, "radius", [f"{b}.radius" for b in geo + (
            "platform", "hydrostatics", "hydrodynamics", "dynamics", "merit")])
        _connect(self, "draft", [f"{b}.draft" for b in geo + (
            "platform", "hydrostatics", "hydrodynamics", "dynamics", "merit")])
        _connect(self, "water_depth", [f"{b}.water_depth" for b in geo + (
            "hydrodynamics", "dynamics", "merit")])
        _connect(self, "line_angle", [f"{b}.line_angle" for b in geo])
        _connect(self, "line_tension", ["mooring0.line_tension", "merit.line_tension"])
        _connect(self, "hs", ["dynamics.hs", "merit.hs"])
        self.connect("cd_side", "dynamics.cd_side")
        self.connect("cd_keel", "dynamics.cd_keel")
        _connect(self, "turbine.mass", ["platform.turbine_mass", "hydrostatics.turbine_mass"])
        self.connect("turbine.cg_z", "hydrostatics.turbine_cg_z")
        _connect(self, "turbine.thrust", ["statics.thrust", "mooring.thrust"])
        _connect(self, "turbine.moment", ["statics.moment", "mooring.moment"])
        self.connect("turbine.mass_matrix", "dynamics.turbine_mass_matrix")
        self.connect("turbine.damping", "dynamics.turbine_damping")
        self.connect("turbine.hub_height", "dynamics.hub_height")
        _connect(self, "mooring0.f3", ["platform.f3", "statics.f3", "mooring.f3"])
        _connect(self, "mooring0.line_length", ["statics.line_length", "mooring.line_length"])
        self.connect("mooring0.failed", "merit.mooring_zero_failed")
        self.connect("platform.mass", "hydrostatics.platform_mass")
        self.connect("platform.cg_z", "hydrostatics.platform_cg_z")
        self.connect("platform.mass_matrix", "dynamics.platform_mass_matrix")
        for v in ("concrete_mass", "concrete_height", "displacement_mass", "volume"):
            self.connect(f"platform.{v}", f"merit.{v}")
        _connect(self, "hydrostatics.c_hydro", ["statics.c_hydro", "mooring.c_hydro",
                                                "dynamics.c_hydro"])
        self.connect("hydrostatics.c55_system", "merit.c55_system")
        self.connect("hydrostatics.c55_platform", "merit.c55_platform")
        for v in ("added_mass", "damping", "excitation_re", "excitation_im"):
            self.connect(f"hydrodynamics.{v}", f"dynamics.{v}")
        self.connect("hydrodynamics.failed", "merit.hydro_failed")
        if self.options["wall_wave"] == "total":
            for v in ("wall_wave_re", "wall_wave_im", "wall_rad_re", "wall_rad_im"):
                self.connect(f"hydrodynamics.{v}", f"dynamics.{v}")
        for v in ("surge", "heave", "pitch"):
            self.connect(f"statics.{v}", f"mooring.{v}")
        self.connect("statics.pitch", "merit.pitch_static")
        _connect(self, "mooring.stiffness", ["dynamics.stiffness", "merit.stiffness"])
        self.connect("mooring.tension_sensitivity", "dynamics.tension_sensitivity")
        self.connect("mooring.tension", "merit.tension_static")
        self.connect("mooring.failed", "merit.mooring_offset_failed")
        self.connect("mooring.no_equilibrium", "merit.no_equilibrium")
        for v in ("rms_motion", "tension_rms", "free_surface_rms"):
            self.connect(f"dynamics.{v}", f"merit.{v}")
        self.connect("dynamics.nacelle_rms_acc", "merit.nacelle_rms_acc_in")
        self.connect("dynamics.singular", "merit.singular")
        self.connect("dynamics.drag_failed", "merit.drag_failed")
