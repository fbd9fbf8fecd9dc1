"""The time-domain simulator of one design (fowt_mdo.timedomain) against the frequency domain.

- the impedance rebuilt from the state-space retardation model within 2 % of
  ``-w^2 (M + A(w)) + i w B(w) + C`` over the band (measured 3e-4 to 5e-4); A_inf from the
  solver converged (two frequency pairs agree to 1e-4; measured 3e-5) and Ogilvie's relation constant
  over the band and within 2e-3 of it (the B tail beyond 25 rad/s, left out, is the gap);
- linear limit (drag off, linear spring, Hs 1 m): the record's variance over its full
  period has no sampling variance for random phases with deterministic amplitudes
  (:mod:`fowt_mdo.timedomain.excitation`), so the time domain must equal the frequency
  domain's sum on the record's own frequencies within 0.5 % (integrator and fit: measured
  <= 2e-4); that sum differs from the model's integral by the record's quadrature, the
  uncertainty of the record (2 h: <= 0.8 %, the TLP's lightly damped heave at 3.6 rad/s;
  the others <= 2e-4), so against the model's RMS values the tolerance is 3 %;
- free decay with the rotor parked (the natural frequencies do not depend on damping): the
  period of each modal coordinate within 3 % of the model's coupled natural frequency
  (measured <= 0.4 %), except modes with a radiation damping ratio above
  :data:`OVERDAMPED`, which have no clean period (the taut barge's surge: asserted so);
- MoorDyn's statics (10 segments) against the quasi-static catenary within 1 % at zero and at
  the static offset (measured <= 0.4 %, the slack catenary's seabed contact).
"""

import dataclasses

import numpy as np
import pytest

from fowt_mdo.physics.hydrodynamics import batch_coefficients
from fowt_mdo.physics.mooring import system
from fowt_mdo.physics.response import block
from fowt_mdo.study.model import build_problem
from fowt_mdo.timedomain import excitation, moordyn_lines, retardation
from fowt_mdo.timedomain import simulate as sim

DESIGNS = {  # class -> radius, draft, tension [t], angle, depth (tests/test_coupled_modes.py)
    "tlp": (16.5, 6.14, 400.0, 90.0, 200.0),
    "slack": (11.5, 22.97, 48.4, 45.0, 200.0),
    "taut": (22.0, 3.97, 782.6, 45.0, 200.0),
}
HS = 1.0
RECORD = 7200.0
SEEDS = (1, 2)
#: radiation damping ratio above which a mode's free decay has no clean period
OVERDAMPED = 0.2
_CACHE = {}


def _case(kind):
    """The model (best estimate, drag off, Hs 1 m) and the time-domain design of a class."""
    if kind not in _CACHE:
        r, d, t, angle, depth = DESIGNS[kind]
        prob = build_problem(mooring=kind, num_designs=1, physics="best", wall_wave="incident",
                             cd_side=0.0, cd_keel=0.0)
        prob.setup()
        for key, value in (("radius", r), ("draft", d), ("line_tension", t * 9806.65),
                           ("line_angle", angle), ("water_depth", depth), ("hs", HS)):
            prob.set_val(key, [value])
        prob.run_model()

        def g(key):
            return prob.get_val(key)

        design = sim.design_from_arrays(
            kind=kind, radius=r, draft=d, depth=depth,
            mass=g("dynamics.platform_mass_matrix")[0] + g("dynamics.turbine_mass_matrix"),
            c_hydro=g("dynamics.c_hydro")[0], stiffness=g("dynamics.stiffness")[0],
            offset=np.array([g("statics.surge")[0], g("statics.heave")[0], g("statics.pitch")[0]]),
            rotor_damping=g("dynamics.turbine_damping"), thrust=g("turbine.thrust")[0],
            hub_height=g("turbine.hub_height")[0], tension=g("mooring.tension")[0],
            tension_sensitivity=g("mooring.tension_sensitivity")[0],
            cd_side=g("design.cd_side")[0], cd_keel=g("design.cd_keel")[0],
            line_length=g("mooring0.line_length")[0],
            anchor_radius=g("mooring0.anchor_radius")[0], f3=g("mooring0.f3")[0])
        motion = g("dynamics.rms_motion")[0]
        fd = np.array([motion[0], motion[2], motion[4], g("dynamics.nacelle_rms_acc")[0],
                       *g("dynamics.tension_rms")[0]])
        _CACHE[kind] = (design, fd, g("dynamics.natural_frequencies")[0])
    return _CACHE[kind]


def _td_rms(res):
    return np.array([*res.motion.std(0), res.nacelle_acc.std(), *res.tension.std(0)])


def _discrete_rms(design, seed):
    """The frequency domain's RMS values on the record's own frequencies (A, B, X of the
    fit grid, spline-interpolated; not the state space)."""
    from scipy.interpolate import CubicSpline

    _, w, amp, _ = excitation.components(duration=RECORD, hs=HS, seed=seed)
    h = design.hydro
    a, b, x = (CubicSpline(h.omega, v, axis=0)(w) for v in (h.added_mass, h.damping, h.excitation))
    z = retardation.impedance(w, mass=design.mass, added_mass=a, damping=b + design.rotor_damping,
                              stiffness=design.c_hydro + design.stiffness)
    xi = np.linalg.solve(z, x[..., None])[..., 0]
    nac = -(w**2) * (xi[:, 0] + design.hub_height * xi[:, 2])
    raos = np.column_stack([xi, nac, xi @ design.tension_sensitivity.T])
    return np.sqrt((np.abs(raos) ** 2 * amp[:, None] ** 2 / 2.0).sum(0))


@pytest.mark.parametrize("kind", list(DESIGNS))
def test_impedance_rebuilt_from_the_state_space(kind):
    design, _, _ = _case(kind)
    w = np.linspace(0.05, 4.0, 400)
    err = retardation.impedance_error(w, design.hydro, mass=design.mass,
                                      stiffness=design.c_hydro + design.stiffness,
                                      extra_damping=design.rotor_damping)
    assert err.max() <= 0.02
    r, d, _, _, depth = DESIGNS[kind]
    a_inf = design.hydro.radiation.a_inf
    check = retardation.added_mass_at_infinity(r, d, depth, retardation.INF_CHECK_OMEGA)
    assert np.abs(np.diag(check) / np.diag(a_inf) - 1).max() <= 1e-4
    t = np.arange(0.0, retardation.KERNEL_DURATION, retardation.KERNEL_DT)
    kern = retardation.kernel(design.hydro.omega, design.hydro.damping, t)
    band = (design.hydro.omega >= 0.3) & (design.hydro.omega <= 4.0)
    ogilvie = design.hydro.added_mass[band] + retardation.ogilvie_added_mass(
        design.hydro.omega[band], kern, t)
    for i in range(3):
        assert np.abs(ogilvie[:, i, i] / a_inf[i, i] - 1).max() <= 2e-3


@pytest.mark.parametrize("kind", list(DESIGNS))
def test_linear_limit_equals_the_frequency_domain(kind):
    design, fd, _ = _case(kind)
    for seed in SEEDS:
        res = sim.simulate(design, duration=RECORD, hs=HS, seed=seed, use_drag=False)
        td = _td_rms(res)
        np.testing.assert_allclose(td, _discrete_rms(design, seed), rtol=5e-3)
        np.testing.assert_allclose(td, fd, rtol=0.03)


def test_the_same_seed_gives_the_same_record():
    design, _, _ = _case("slack")
    runs = [sim.simulate(design, duration=600.0, hs=6.0, seed=s, use_drag=True) for s in (7, 7, 8)]
    for name in ("motion", "tension", "elevation", "nacelle_acc"):
        assert np.array_equal(getattr(runs[0], name), getattr(runs[1], name))
        assert not np.array_equal(getattr(runs[0], name), getattr(runs[2], name))


def _period(t, q, cycles=6):
    up = np.flatnonzero((q[:-1] < 0) & (q[1:] >= 0))
    crossing = t[up] - q[up] * (t[up + 1] - t[up]) / (q[up + 1] - q[up])
    assert crossing.size >= 3, "fewer than two cycles in the decay"
    return np.diff(crossing[:cycles + 1]).mean()


@pytest.mark.parametrize("kind", list(DESIGNS))
def test_free_decay_periods_are_the_coupled_natural_frequencies(kind):
    design, _, wn = _case(kind)
    parked = dataclasses.replace(design, rotor_damping=np.zeros((3, 3)))
    r, d, _, _, depth = DESIGNS[kind]
    stiff = design.c_hydro + design.stiffness
    for j, w in enumerate(wn):
        a, b, _ = batch_coefficients([r], [d], [depth], np.array([w]))
        a, b = block(a)[0, 0], block(b)[0, 0]
        lam, vec = np.linalg.eig(np.linalg.solve(design.mass + a, stiff))
        mode = int(np.argmin(np.abs(lam - w * w)))
        v = vec[:, mode].real
        zeta = v @ b @ v / (2.0 * w * (v @ (design.mass + a) @ v))
        if zeta > OVERDAMPED:
            assert (kind, j) == ("taut", 0), f"{kind} mode {j}: damping ratio {zeta:.2f}"
            continue
        dt = min(sim.DEFAULT_DT, 2 * np.pi / w / 60)
        steps = int(np.ceil(8 * 2 * np.pi / w / dt))
        start = design.offset + v / v[j] * (1.0 if j < 2 else 0.01)
        res = sim.simulate(parked, duration=steps * dt, hs=0.0, seed=0, dt=dt, use_drag=False,
                           initial=(start, np.zeros(3)))
        q = np.linalg.solve(vec.real, (res.motion - design.offset).T)[mode]
        assert _period(res.t, q) * w / (2 * np.pi) == pytest.approx(1.0, abs=0.03)


@pytest.mark.parametrize("kind", list(DESIGNS))
def test_moordyn_statics_reproduce_the_catenary(kind):
    pytest.importorskip("moordyn")
    design, _, _ = _case(kind)
    r, d, _, angle, depth = DESIGNS[kind]
    geometry = dict(radius=r, draft=d, depth=depth, line_length=design.line_length,
                    anchor_radius=design.anchor_radius)
    for offset in (np.zeros(3), design.offset):
        qs = system.at_offset(kind, radius=r, draft=d, depth=depth, angle_deg=angle,
                              line_length=design.line_length,
                              offset=[offset[0], 0, offset[1], 0, offset[2], 0])
        md = moordyn_lines.static_tensions(kind, offset=offset, **geometry)
        np.testing.assert_allclose(md, qs["group_tension"][0], rtol=0.01)


def test_bad_input_and_divergence_are_reported():
    design, _, _ = _case("slack")
    with pytest.raises(ValueError, match="mooring must be one of"):
        sim.simulate(design, duration=100.0, hs=1.0, seed=0, mooring="spring")
    with pytest.raises(ValueError, match="dt"):
        sim.simulate(design, duration=100.0, hs=1.0, seed=0, dt=0.3)
    with pytest.raises(ValueError, match="duration"):
        excitation.components(duration=-1.0, hs=1.0, seed=0)
    unstable = dataclasses.replace(design, c_hydro=design.c_hydro - 2 * np.diag([0, 1, 0]) *
                                   (design.c_hydro + design.stiffness)[1, 1])
    with pytest.raises(sim.Diverged, match="diverged at t = "):
        sim.simulate(unstable, duration=600.0, hs=0.0, seed=0, use_drag=False,
                     initial=(design.offset + [0, 0.01, 0], np.zeros(3)))
