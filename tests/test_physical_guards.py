"""Physical guards on real NSGA-II runs: impossible designs are unacceptable with a reason,
and the optimiser keeps going.

Each test runs a short study of the real model through ``run_problem``'s main, with bounds
that reach impossible designs, and reads the record back. Two guards cannot be reached by
any bounds of a valid study, so they are provoked inside the real model:

- ballast taller than the draft: with concrete denser than water the ballast height is at
  most ``rho_w / rho_c`` times the draft; a light ballast (600 kg/m^3) makes it reachable;
- singular equations of motion: the impedance of the heaviest hulls is zeroed, so that the
  real solve raises ``LinAlgError`` for them as it would for an exactly singular system.
"""

import contextlib
import functools
import io

import numpy as np
import pytest

from fowt_mdo import cli
from fowt_mdo.physics import dynamics, platform
from fowt_mdo.recorders import read_run

OMEGA = "np.linspace(0.1, 3.5, 16)"
SCRIPT = '''import numpy as np
from fowt_mdo.study.spec import Study
study = Study("{name}", mooring="{mooring}", water_depth=200.0, hs=6.0, radius=(4.0, 22.0),
              draft=(2.0, 50.0), line_tension_t={tension}, pop_size={pop}, generations=2,
              seed={seed}, omega={omega}, physics="{physics}")
'''


def _run(tmp_path, *, mooring, tension, pop=40, seed=2, physics="best"):
    """Run the study through run_problem's main; return its record, read back."""
    script = tmp_path / f"{mooring}_guards.py"
    script.write_text(SCRIPT.format(name=f"{mooring}_guards", mooring=mooring, tension=tension,
                                    pop=pop, seed=seed, omega=OMEGA, physics=physics))
    with contextlib.redirect_stdout(io.StringIO()):
        code = cli.main([str(script), "--run-dir", str(tmp_path / "run")])
    assert code == 0
    return read_run(tmp_path / "run" / "record.h5")


def _check_the_run_went_on(run, pop):
    """All generations ran and were recorded; unacceptable designs say why; no failed
    design reached the Pareto set."""
    cases = run.cases
    assert run.metadata["status"] == "complete" and run.metadata["last_generation"] == 2
    assert len(cases) == run.generations["n_eval"].iloc[-1] >= pop + 1
    assert (cases["reason"] == "").equals(cases["acceptable"])
    assert (cases["error"] == "").all()  # guards, not crashes
    assert run.pareto["acceptable"].all()
    merit = cases[["nacelle_rms_acc", "displacement", "max_tension"]].to_numpy()
    assert np.isfinite(merit).all()


def _with(cases, text):
    return cases[cases["reason"].str.contains(text, regex=False)]


def test_tlp_bounds_with_slack_tendons_and_negative_ballast(tmp_path):
    """Pretensions down to 1 t and hulls up to 22 m x 50 m: tendons slack at the static
    offset, no static equilibrium, negative ballast, slack under the waves. The thesis's
    physics: with its larger rotor damping two generations of 40 reach acceptable TLPs,
    which the last assertion needs (the best estimate's 79 kN s/m leaves none this early)."""
    run = _run(tmp_path, mooring="tlp", tension=(1.0, 800.0), physics="thesis")
    _check_the_run_went_on(run, 40)
    cases = run.cases
    for text in ("mooring failed at the static offset", "no static equilibrium under thrust",
                 "not buildable: ballast mass negative",
                 "tendon goes slack (static - 3 sigma < 0)"):
        found = _with(cases, text)
        assert len(found) > 0, text
        assert not found["acceptable"].any()
    negative = _with(cases, "ballast mass negative")
    assert (negative["margin_concrete_mass"] < 0).all()
    assert len(run.pareto) > 0  # and NSGA-II still found acceptable designs


def test_catenary_bounds_where_the_mooring_solve_fails(tmp_path):
    """Pretensions below the hanging weight of the line: no catenary solution."""
    run = _run(tmp_path, mooring="slack", tension=(1.0, 100.0), pop=20)
    _check_the_run_went_on(run, 20)
    failed = _with(run.cases, "no mooring solution at zero offset")
    assert len(failed) >= 3 and (failed["flag_mooring_zero_offset"] == 1).all()
    assert not failed["acceptable"].any()


HEAVY_KG = 9.0e6  # total mass above which the impedance is zeroed


@pytest.fixture
def singular_heavy_hulls_and_light_ballast(monkeypatch):
    real_impedance = dynamics.impedance

    def impedance(omega, *, mass, **kwargs):
        z = real_impedance(omega, mass=mass, **kwargs)
        z[mass[:, 0, 0] > HEAVY_KG] = 0.0
        return z

    monkeypatch.setattr(dynamics, "impedance", impedance)
    monkeypatch.setattr(platform, "ballast",
                        functools.partial(platform.ballast, rho_concrete=600.0))


def test_singular_equations_of_motion_and_too_tall_ballast(
        tmp_path, singular_heavy_hulls_and_light_ballast):
    """The thesis's physics, whose 6-dof impedance the fixture zeroes (the best estimate's
    3 x 3 head-sea systems carry the drag's damping; their singular flag:
    ``tests/test_drag.py``)."""
    run = _run(tmp_path, mooring="slack", tension=(30.0, 150.0), physics="thesis")
    _check_the_run_went_on(run, 40)
    cases = run.cases
    singular = _with(cases, "equations of motion singular")
    tall = _with(cases, "not buildable: ballast taller than the draft")
    for found in (singular, tall):
        assert len(found) > 0 and not found["acceptable"].any()
    assert (singular["flag_dynamics"] == 1).all()
    assert (tall["margin_ballast_height"] < 0).all()
    assert (cases.loc[cases["flag_dynamics"] == 1].index == singular.index).all()
    assert len(cases) - len(singular) > 0  # the others were evaluated as usual
