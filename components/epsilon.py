"""Epsilon-constraint block of a gradient refinement: displacement and per-line tension
bounds as dimensionless margins (:func:`fowt_mdo.physics.criteria.epsilon_margins`).

The bounds are inputs, not constraint options, so one set-up problem serves every bound
of a front (:mod:`fowt_mdo.study.gradient` sets them per point), and the margins are
relative to the bound, so SLSQP sees them on the same scale as the other margins.
Partials analytic, per design.
"""

import numpy as np
import openmdao.api as om

from fowt_mdo.physics import criteria


class EpsilonComp(om.ExplicitComponent):
    """``(bound - value) / bound`` of displacement and of each line's tension."""

    def initialize(self):
        self.options.declare("num_designs", types=int, default=1, desc="designs per evaluation")

    def setup(self):
        n = self.options["num_designs"]
        self.add_input("displacement", shape=n, units="kg", desc="displaced mass")
        self.add_input("line_tensions", shape=(n, 2), units="N",
                       desc="static + 3 sigma tension of each line")
        self.add_input("displacement_max", val=np.ones(n), units="kg", desc="displacement bound")
        self.add_input("tension_max", val=np.ones(n), units="N", desc="line tension bound")
        self.add_output("margins", shape=(n, len(criteria.EPSILON_NAMES)), units=None,
                        desc="bound margins, >= 0 holds (criteria.EPSILON_NAMES)")
        ar = np.arange(n)
        self.declare_partials("margins", ["displacement", "displacement_max"], rows=3 * ar,
                              cols=ar)
        self.declare_partials("margins", "line_tensions",
                              rows=(3 * ar[:, None] + [1, 2]).ravel(), cols=np.arange(2 * n))
        self.declare_partials("margins", "tension_max", rows=(3 * ar[:, None] + [1, 2]).ravel(),
                              cols=np.repeat(ar, 2))

    def compute(self, inputs, outputs):
        outputs["margins"] = criteria.epsilon_margins(
            displacement=inputs["displacement"], line_tensions=inputs["line_tensions"],
            displacement_max=inputs["displacement_max"], tension_max=inputs["tension_max"])

    def compute_partials(self, inputs, partials):
        d, t = inputs["displacement"], inputs["line_tensions"]
        dmax, tmax = inputs["displacement_max"], inputs["tension_max"]
        partials["margins", "displacement"] = -1.0 / dmax
        partials["margins", "displacement_max"] = d / dmax**2
        partials["margins", "line_tensions"] = np.repeat(-1.0 / tmax, 2)
        partials["margins", "tension_max"] = (t / tmax[:, None] ** 2).ravel()
