"""The model's total derivatives against an independent central difference of ``run_model``.

``compute_totals`` (forward mode: analytic partials of the closed-form blocks, the implicit
function theorem through the statics, directional differences in the heavy blocks) of the
three objectives and every margin with respect to radius, draft and pretension, for one
sound design of each class in the default (best-estimate) physics and one in the thesis's,
against ``(f(x + h) - f(x - h)) / 2h`` of whole ``run_model`` calls with ``h = 1e-4 x``
(the statics' Newton converges far below its 1e-6 tolerance by then, the drag to 1e-10):
within 1e-4 relative per entry (entries below 1e-9 of their sub-Jacobian's largest count
against that floor). And the guard: a model in which one block on the path declares no
partials refuses derivatives in one line.
"""

from __future__ import annotations

import numpy as np
import openmdao.api as om
import pytest
from test_partials import DESIGNS, model_at

from fowt_mdo.components.derivatives import MissingPartialsError

OF = ["merit.nacelle_rms_acc", "merit.displacement", "merit.max_tension", "merit.margins",
      "merit.smooth_margins", "merit.line_tensions"]
WRT = ["radius", "draft", "line_tension"]
STEP = 1e-4
RTOL = 1e-4


def central_difference(prob, design, name):
    """d(OF)/d(name) by central differences of run_model, relative step STEP."""
    x0, h = design[name], STEP * abs(design[name])
    vals = []
    for sign in (1.0, -1.0):
        prob.set_val(name, x0 + sign * h)
        prob.run_model()
        vals.append({o: prob.get_val(o).copy() for o in OF})
    prob.set_val(name, x0)
    prob.run_model()
    return {o: ((vals[0][o] - vals[1][o]) / (2.0 * h)).ravel() for o in OF}


@pytest.mark.parametrize("mooring,physics", [("tlp", "best"), ("slack", "best"),
                                             ("taut", "best"), ("tlp", "thesis")])
def test_totals_match_central_differences_of_run_model(mooring, physics):
    design = DESIGNS[mooring]
    prob = model_at(mooring, design, physics)
    totals = prob.compute_totals(of=OF, wrt=WRT)
    worst = {}
    for name in WRT:
        fd = central_difference(prob, design, name)
        for o in OF:
            an, ref = totals[o, name].ravel(), fd[o]
            floor = max(1e-9 * np.max(np.abs(ref)), 1e-300)
            worst[o, name] = np.max(np.abs(an - ref) / np.maximum(np.abs(ref), floor))
    assert max(worst.values()) < RTOL, max(worst.items(), key=lambda kv: kv[1])
    # not trivially zero: the derivatives of the report are there
    assert abs(totals["merit.nacelle_rms_acc", "radius"][0, 0]) > 0.01


def test_a_block_without_partials_is_one_line(monkeypatch):
    """The platform's partials removed: compute_totals and a gradient driver refuse, in one
    line naming the block and its inputs on the path (not the turbine's mass: a constant)."""
    from fowt_mdo.components import group, platform

    class Bare(platform.PlatformComp):
        def setup(self):
            self._declare = self.declare_partials
            self.declare_partials = lambda *a, **k: None
            super().setup()

        def compute_partials(self, inputs, partials):
            pass

    monkeypatch.setattr(group, "PlatformComp", Bare)
    prob = model_at("tlp", DESIGNS["tlp"])
    with pytest.raises(MissingPartialsError) as err:
        prob.compute_totals(of=OF, wrt=WRT)
    message = str(err.value)
    assert "\n" not in message and message.endswith("platform: draft, f3, radius")
    # and through a gradient driver, the same error
    prob.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", maxiter=2, disp=False)
    prob.model.add_design_var("radius", lower=7.0, upper=15.0)
    prob.model.add_objective("merit.nacelle_rms_acc")
    prob.setup(mode="fwd")
    for name, val in DESIGNS["tlp"].items():
        prob.set_val(name, val)
    with pytest.raises(MissingPartialsError, match="platform: f3, radius$"):
        prob.run_driver()


def test_the_full_model_declares_every_partial():
    from fowt_mdo.components.derivatives import undeclared_partials

    for mooring in DESIGNS:
        prob = model_at(mooring, DESIGNS[mooring])
        assert undeclared_partials(prob.model) == []
