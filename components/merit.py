"""Figures of merit block: the three objectives, constraint margins and failure flags.

Two sets of margins, from the same numbers (:mod:`fowt_mdo.physics.criteria`): ``margins``,
NSGA-II's constraints and the records' columns (``|static pitch|`` in three of them, and
``solved`` from the flags), and ``smooth_margins``, a gradient driver's: each ``|pitch|``
margin as its two one-sided margins, no ``solved`` (the flags are a constraint of their
own), so every one is smooth where the design is sound. ``line_tensions`` are the two lines'
static + 3 sigma tensions, the per-line form of the ``max_tension`` objective.

Partials analytic (:func:`fowt_mdo.physics.partials.margin_partials`), per design; a margin
of ``margins`` takes those of its active smooth side; the flags, ``acceptable`` and the
``solved`` margin are piecewise constant (zero partials: the flags' declared with respect
to the hull, whose invalid-input flag is a step function of it), the largest tension is
that of the line that is largest (its partials are that line's).
"""

import numpy as np
import openmdao.api as om

from fowt_mdo.constants import DYNAMIC_PITCH_SIGMA, MOORING_TYPES, PITCH, TENSION_SIGMA
from fowt_mdo.physics import criteria
from fowt_mdo.physics.hydrostatics import CONVENTIONS
from fowt_mdo.physics.partials import margin_partials

_FLAG_INPUTS = {  # flag name -> input carrying it
    "mooring_zero_offset": "mooring_zero_failed", "static_equilibrium": "no_equilibrium",
    "mooring_offset": "mooring_offset_failed", "hydrodynamics": "hydro_failed",
    "dynamics": "singular",
}


class MeritComp(om.ExplicitComponent):
    """Objectives (minimised), signed margins (>= 0 holds) and flags (1 = failure)."""

    def initialize(self):
        self.options.declare("num_designs", types=int, default=1, desc="designs per evaluation")
        self.options.declare("mooring", values=MOORING_TYPES, desc="mooring system class")
        self.options.declare("stability_convention", default="system", values=CONVENTIONS,
                             desc="C55 of the whole system (default) or of the platform (thesis)")
        self.options.declare("pitch_sigma", default=DYNAMIC_PITCH_SIGMA, types=float,
                             desc="sigma multiplier of the dynamic pitch constraint")
        self.options.declare("static_pitch_classes", default=("slack",), types=tuple,
                             desc="mooring classes the static pitch limit applies to")

    def setup(self):
        n = self.options["num_designs"]
        for name, units, desc in (
            ("radius", "m", "hull radius"), ("draft", "m", "hull draft"),
            ("water_depth", "m", "water depth"), ("line_tension", "N", "pretension per line"),
            ("hs", "m", "significant wave height"),
            ("c55_system", "N*m/rad", "system pitch restoring"),
            ("c55_platform", "N*m/rad", "platform-only pitch restoring"),
            ("pitch_static", "rad", "static pitch"), ("free_surface_rms", "m", "RMS rel. surface"),
            ("concrete_mass", "kg", "ballast mass"), ("concrete_height", "m", "ballast height"),
            ("displacement_mass", "kg", "displaced mass"), ("volume", "m**3", "displaced volume"),
            ("nacelle_rms_acc_in", "m/s**2", "RMS nacelle acceleration"),
        ):
            self.add_input(name, shape=n, units=units, desc=desc)
        self.add_input("stiffness", shape=(n, 6, 6), units=None, desc="mooring stiffness")
        self.add_input("rms_motion", shape=(n, 6), units=None, desc="RMS motions [m, rad]")
        self.add_input("tension_static", shape=(n, 2), units="N", desc="static line tensions")
        self.add_input("tension_rms", shape=(n, 2), units="N", desc="RMS line tensions")
        for inp in _FLAG_INPUTS.values():
            self.add_input(inp, shape=n, units=None, desc="failure flag of an upstream block")
        self.add_input("drag_failed", shape=n, units=None,
                       desc="1 where the drag linearisation did not converge (dynamics flag)")
        self.add_output("nacelle_rms_acc", shape=n, units="m/s**2",
                        desc="objective 1: RMS nacelle acceleration")
        self.add_output("displacement", shape=n, units="kg", desc="objective 2: displaced mass")
        self.add_output("max_tension", shape=n, units="N",
                        desc="objective 3: largest static + 3 sigma line tension")
        self.add_output("margins", shape=(n, len(criteria.CONSTRAINT_NAMES)), units=None,
                        desc="signed constraint margins, >= 0 holds (criteria.CONSTRAINT_NAMES)")
        self.add_output("smooth_margins", shape=(n, len(criteria.SMOOTH_NAMES)), units=None,
                        desc="signed margins smooth where sound, >= 0 holds "
                             "(criteria.SMOOTH_NAMES): a gradient driver's constraints")
        self.add_output("line_tensions", shape=(n, 2), units="N",
                        desc="static + 3 sigma tension of the windward and leeward line")
        self.add_output("flags", shape=(n, len(criteria.FLAG_NAMES)), units=None,
                        desc="failure flags, 1 = failed (criteria.FLAG_NAMES)")
        self.add_output("acceptable", shape=n, units=None, desc="1 where all constraints hold")
        self._declare_partials(n)

    def _inputs_of(self):
        """margin_partials' argument name -> (input, flat entry within a design, entries)."""
        c55 = "c55_system" if self.options["stability_convention"] == "system" else "c55_platform"
        names = {"c55": (c55, 0, 1), "c55_mooring": ("stiffness", 6 * PITCH + PITCH, 36),
                 "pitch_rms": ("rms_motion", PITCH, 6)}
        for j in (0, 1):
            names[f"tension_static_{j}"] = ("tension_static", j, 2)
            names[f"tension_rms_{j}"] = ("tension_rms", j, 2)
        return names

    def _smooth_partials(self, inputs):
        """{input: [(smooth margin column, entry, values (n,))]} of the smooth margins."""
        o = self.options
        g = margin_partials(
            mooring=o["mooring"], radius=inputs["radius"], draft=inputs["draft"],
            pitch_static=inputs["pitch_static"], pitch_rms=inputs["rms_motion"][:, PITCH],
            tension_static=inputs["tension_static"], tension_rms=inputs["tension_rms"],
            free_surface_rms=inputs["free_surface_rms"], concrete_mass=inputs["concrete_mass"],
            concrete_height=inputs["concrete_height"],
            displacement_mass=inputs["displacement_mass"], pitch_sigma=o["pitch_sigma"],
            static_pitch_classes=o["static_pitch_classes"])
        names, out = self._inputs_of(), {}
        for (margin, arg), val in g.items():
            name, entry, _ = names.get(arg, (arg, 0, 1))
            out.setdefault(name, []).append((criteria.SMOOTH_NAMES.index(margin), entry, val))
        return out

    @staticmethod
    def _margin_partials(smooth_partials, active):
        """{input: [(margin column, entry, values (n,))]} of ``margins``: each the sum over
        its smooth sources of their partials where that source is ``active`` (n, 16)."""
        column = {criteria.SMOOTH_NAMES.index(src): criteria.CONSTRAINT_NAMES.index(c)
                  for c, sources in criteria.MARGIN_SOURCES.items() for src in sources}
        out = {}
        for name, entries in smooth_partials.items():
            summed = {}
            for col, entry, val in entries:
                key = (column[col], entry)
                summed[key] = summed.get(key, 0.0) + val * active[:, col]
            out[name] = [(c, e, v) for (c, e), v in summed.items()]
        return out

    def _declare_partials(self, n):
        ar = np.arange(n)
        sizes = {name: size for name, _, size in self._inputs_of().values()}
        one = {k: np.ones(1) if k not in ("tension_static", "tension_rms", "rms_motion")
               else np.ones((1, 6)) for k in ("radius", "draft", "pitch_static", "rms_motion",
                                              "tension_static", "tension_rms", "free_surface_rms",
                                              "concrete_mass", "concrete_height",
                                              "displacement_mass")}
        smooth = self._smooth_partials(one)
        for out, nc, parts in (
                ("smooth_margins", len(criteria.SMOOTH_NAMES), smooth),
                ("margins", len(criteria.CONSTRAINT_NAMES),
                 self._margin_partials(smooth, np.ones((1, len(criteria.SMOOTH_NAMES)))))):
            for name, entries in parts.items():
                size = sizes.get(name, 1)
                self.declare_partials(out, name,
                                      rows=(nc * ar[:, None] + [c for c, _, _ in entries]).ravel(),
                                      cols=(size * ar[:, None] + [e for _, e, _ in entries]).ravel())
        self.declare_partials("nacelle_rms_acc", "nacelle_rms_acc_in", rows=ar, cols=ar, val=1.0)
        self.declare_partials("displacement", "displacement_mass", rows=ar, cols=ar, val=1.0)
        for name, val in (("tension_static", 1.0), ("tension_rms", TENSION_SIGMA)):
            self.declare_partials("max_tension", name, rows=np.repeat(ar, 2), cols=np.arange(2 * n))
            self.declare_partials("line_tensions", name, rows=np.arange(2 * n),
                                  cols=np.arange(2 * n), val=val)
        # inputs that only raise flags (or the C55 of the convention not chosen): no partials
        unused = "c55_platform" if self.options["stability_convention"] == "system" else "c55_system"
        self.declare_partials("*", ["water_depth", "line_tension", "hs", "drag_failed", unused,
                                    *_FLAG_INPUTS.values()], dependent=False)
        # the invalid-input flag is a step function of the hull: zero derivative wherever it
        # has one, declared as such (a flag that the design variables cannot move would be
        # a constraint no driver can act on, and OpenMDAO says so)
        nf = len(criteria.FLAG_NAMES)
        for name in ("radius", "draft"):   # values set in compute_partials (all zero)
            self.declare_partials("flags", name, rows=nf * ar, cols=ar)

    def compute_partials(self, inputs, partials):
        for name in ("radius", "draft"):
            partials["flags", name] = 0.0
        smooth = self._smooth_partials(inputs)
        values = self._smooth_values(inputs)
        finite = np.isfinite(values)
        for name, entries in smooth.items():
            partials["smooth_margins", name] = np.stack(
                [np.where(finite[:, c], v, 0.0) for c, _, v in entries], axis=1).ravel()
        # the active side of each margin of |pitch|: the smallest source; at a tie (zero
        # pitch) the mean of the sides, the central difference's value at the kink
        active = np.zeros_like(values)
        for sources in criteria.MARGIN_SOURCES.values():
            idx = [criteria.SMOOTH_NAMES.index(s) for s in sources]
            v = values[:, idx]
            low = (v == np.min(v, axis=1, keepdims=True)) & np.all(finite[:, idx], axis=1)[:, None]
            active[:, idx] = low / np.maximum(low.sum(axis=1, keepdims=True), 1)
        for name, entries in self._margin_partials(smooth, active).items():
            partials["margins", name] = np.stack([v for _, _, v in entries], axis=1).ravel()
        t = criteria.line_tensions(tension_static=inputs["tension_static"],
                                   tension_rms=inputs["tension_rms"])
        largest = (np.arange(2)[None, :] == np.argmax(t, axis=1)[:, None]).astype(float)
        partials["max_tension", "tension_static"] = largest.ravel()
        partials["max_tension", "tension_rms"] = (TENSION_SIGMA * largest).ravel()

    def _smooth_values(self, inputs):
        """:func:`criteria.smooth_margins` of the inputs (non-finite where the block failed)."""
        opt = self.options
        c55 = inputs["c55_system" if opt["stability_convention"] == "system" else "c55_platform"]
        return criteria.smooth_margins(
            mooring=opt["mooring"], radius=inputs["radius"], draft=inputs["draft"],
            c55_hydro=c55, c55_mooring=inputs["stiffness"][:, PITCH, PITCH],
            pitch_static=inputs["pitch_static"], pitch_rms=inputs["rms_motion"][:, PITCH],
            tension_static=inputs["tension_static"], tension_rms=inputs["tension_rms"],
            free_surface_rms=inputs["free_surface_rms"], concrete_mass=inputs["concrete_mass"],
            concrete_height=inputs["concrete_height"],
            displacement_mass=inputs["displacement_mass"], volume=inputs["volume"],
            pitch_sigma=opt["pitch_sigma"], static_pitch_classes=opt["static_pitch_classes"])

    def compute(self, inputs, outputs):
        smooth = self._smooth_values(inputs)
        m = criteria.margins_of(smooth)
        flags = np.zeros((m.shape[0], len(criteria.FLAG_NAMES)))
        flags[:, 0] = criteria.invalid_input(
            radius=inputs["radius"], draft=inputs["draft"], depth=inputs["water_depth"],
            tension=inputs["line_tension"], hs=inputs["hs"])
        for col, name in enumerate(criteria.FLAG_NAMES[1:], start=1):
            flags[:, col] = inputs[_FLAG_INPUTS[name]] > 0.5
        # the drag linearisation's failure shares the dynamics flag (the constraints, and so
        # the records and checkpoints of runs before the drag existed, keep their shape)
        flags[inputs["drag_failed"] > 0.5, criteria.FLAG_NAMES.index("dynamics")] = 1.0
        acc, disp, tmax = criteria.figures_of_merit(
            nacelle_acc_rms=inputs["nacelle_rms_acc_in"],
            displacement_mass=inputs["displacement_mass"],
            tension_static=inputs["tension_static"], tension_rms=inputs["tension_rms"])
        finite = np.isfinite(acc) & np.isfinite(tmax) & np.all(np.isfinite(m), axis=1)
        flags[~finite, criteria.FLAG_NAMES.index("dynamics")] = 1.0
        outputs["nacelle_rms_acc"] = np.where(finite, acc, 0.0)
        outputs["displacement"] = disp
        outputs["max_tension"] = np.where(finite, tmax, 0.0)
        m = np.where(np.isfinite(m), m, -1.0)
        m[:, criteria.CONSTRAINT_NAMES.index("solved")] = np.where(flags.any(axis=1), -1.0, 1.0)
        outputs["margins"] = m
        outputs["smooth_margins"] = np.where(np.isfinite(smooth), smooth, -1.0)
        outputs["line_tensions"] = np.where(finite[:, None], criteria.line_tensions(
            tension_static=inputs["tension_static"], tension_rms=inputs["tension_rms"]), 0.0)
        outputs["flags"] = flags
        outputs["acceptable"] = criteria.is_acceptable(outputs["margins"], flags).astype(float)
