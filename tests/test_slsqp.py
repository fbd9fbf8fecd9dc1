"""SLSQP on the model (issue 16): ``problems/tlp_10m_slsqp.py`` and ``slack_10m_slsqp.py``
from their five starts each, and the pieces they stand on.

The claim: from every start SLSQP converges (its own exit) to a design that is acceptable
(every NSGA-II margin >= 0, no flag), within both bounds, and no higher in acceleration
than the best recorded NSGA-II design within the same bounds, re-evaluated here with
today's model (the slack front has none: there every start must still converge, and to
the same design). The five starts of a script end within 1e-4 of each other in
acceleration: one optimum, reached from starts up to 118 % outside the bounds.
"""

from __future__ import annotations

import runpy
from pathlib import Path

import numpy as np
import pytest

from fowt_mdo.physics import criteria

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
SAME_OPTIMUM = 1e-4


def slsqp_study(name):
    return runpy.run_path(str(PROBLEMS / f"{name}.py"), run_name="__fowt_problem__")["study"]


@pytest.mark.parametrize("name", ["tlp_10m_slsqp", "slack_10m_slsqp"])
def test_five_starts_converge_no_worse_than_nsga2(name):
    problem = slsqp_study(name)
    assert len(problem.starts) == 5
    table = problem.run()
    assert table["converged"].all(), table
    assert table["acceptable"].all() and table["within"].all(), table
    acc = table["nacelle_rms_acc_g"]
    assert acc.max() - acc.min() <= SAME_OPTIMUM * acc.min(), acc
    if problem.best_nsga2 is not None:
        best = table["best_nsga2_acc_g"].iloc[0]
        assert np.isfinite(best), "the recorded best NSGA-II design no longer meets the bounds"
        assert (acc <= best).all(), (acc, best)
    assert table["beats"].all()
    # the bounds hold (with the inset) and SLSQP's design is not a start of the table
    assert (table["displacement_t"] <= problem.displacement_t).all()
    assert (table["max_tension_t"] <= problem.tension_t).all()


def test_a_start_that_cannot_converge_is_reported_not_beaten():
    """Two iterations from the farthest start: SLSQP has not converged, and the table says
    so (the claim's check can fail)."""
    from fowt_mdo.study.gradient import gradient_problem

    problem = slsqp_study("tlp_10m_slsqp")
    short = type(problem)(problem.study, displacement_t=problem.displacement_t,
                          tension_t=problem.tension_t, starts=problem.starts[-1:],
                          best_nsga2=problem.best_nsga2, source="test")
    table = short.run(gradient_problem(problem.study, maxiter=2))
    assert not table["converged"].iloc[0] and not table["beats"].iloc[0]


def test_epsilon_partials_and_the_constant_margins_left_out():
    """The epsilon block's analytic partials against central differences (1e-5), and the
    gradient problem's constraints: no margin that is constant for the class."""
    from fowt_mdo.study.gradient import SMOOTH, gradient_problem

    problem = slsqp_study("tlp_10m_slsqp")
    prob = gradient_problem(problem.study)
    r, d, t = problem.starts[0]
    prob.set_val("radius", [r])
    prob.set_val("draft", [d])
    prob.set_val("line_tension", [t * 9806.65])
    prob.set_val("bounds.displacement_max", [9e6])
    prob.set_val("bounds.tension_max", [1.2e7])
    prob.run_model()
    data = prob.check_partials(includes=["epsilon"], method="fd", form="central", step=1e-6,
                               step_calc="rel_avg", out_stream=None)
    for (of, wrt), v in data["epsilon"].items():
        fd, an = np.asarray(v["J_fd"]), np.asarray(v["J_fwd"])
        assert np.max(np.abs(an - fd)) <= 1e-5 * max(np.max(np.abs(fd)), 1e-300), (of, wrt)
    cons = prob.model.get_constraints()
    used = {criteria.SMOOTH_NAMES[i] for i in cons[SMOOTH]["indices"].as_array()}
    assert not any(n.startswith("static_pitch") for n in used)   # a TLP's: +1 always
    assert {"windward_slack", "leeward_slack", "dynamic_pitch_down"} <= used
