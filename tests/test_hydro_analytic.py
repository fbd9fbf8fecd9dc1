"""Matched eigenfunction backend for the truncated cylinder (fowt_mdo.physics.hydrodynamics).

Order: the building blocks against scipy (dispersion roots, Bessel ratios, Gegenbauer
transforms); analytic limits (long waves); identities that an error of sign or factor
breaks (Haskind-Newman relation in finite depth, symmetry of A and B, rotation of surge and
pitch into sway and roll); the series convergence stated in ``series``; the independent heave
code OpenFLASH (optional); the stored Capytaine reference data; bad input; the product's
batched solver (analytic_batch) against the single-hull formulation
(``tests/oracles/cylinder_single_hull.py``); its compiled kernels against their numpy
formulations (``tests/oracles/hydro_numpy.py``).
"""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from oracles import cylinder_single_hull as single
from oracles import hydro_numpy
from oracles import modes_scipy as modes
from scipy import special
from ulp_twin import ulp_twin

from fowt_mdo.constants import RHO_WATER, G, default_omega
from fowt_mdo.physics.hydrodynamics import (
    analytic_batch,
    batch_coefficients,
    bessel_batch,
    bessel_tables,
    cylinder_coefficients,
    edge,
    inner_batch,
    series,
    series_kernels,
)
from fowt_mdo.physics.hydrodynamics.eigen import evanescent_wavenumbers
from fowt_mdo.physics.waves import dispersion_root

DATA = Path(__file__).resolve().parent / "data"
#: hulls spanning the study: barge, worked example, spar, shallow site
HULLS = [(22.0, 4.0, 200.0), (10.0, 29.125, 200.0), (4.5, 50.0, 200.0), (10.0, 20.0, 60.0)]
OMEGA = np.linspace(0.1, 2.0, 40)
#: coefficients compared with Capytaine (2 % of each one's largest value over the band)
CAPYTAINE_RTOL = 0.02


def solve(hull, omega=OMEGA, **kw):
    """The product's solver for one hull (a batch of one)."""
    a, b, x = analytic_batch.solve_batch(*hull, omega, rho=RHO_WATER, g=G, **kw)
    return a[0], b[0], x[0]


def group_velocity(omega, depth):
    """``c_g = (w / 2k)(1 + 2kh / sinh 2kh)`` [m/s]."""
    k = dispersion_root(omega**2 / G, depth)
    return omega / (2.0 * k) * (1.0 + 2.0 * k * depth / np.sinh(2.0 * k * depth)), k


@pytest.fixture(scope="module")
def results():
    return {hull: solve(hull) for hull in HULLS}


# ----------------------------------------------------------------------- building blocks
@pytest.mark.parametrize("depth", [30.0, 60.0, 200.0, 300.0])
def test_dispersion_roots_solve_their_equations_in_their_brackets(depth):
    nu = np.geomspace(0.01, 5.0, 200) ** 2 / G
    k0 = dispersion_root(nu, depth)
    assert np.allclose(k0 * np.tanh(k0 * depth), nu, rtol=1e-13, atol=0)
    kn = evanescent_wavenumbers(nu, depth, 500)
    n = np.arange(1, 501)
    x = kn * depth
    assert np.all((x > (n - 0.5) * np.pi) & (x < n * np.pi))
    # k tan(kh) = -nu, written as a residual of the bracketed form (n pi - x) = arctan(nu h / x)
    assert np.allclose(n * np.pi - x, np.arctan(nu[:, None] * depth / x), rtol=0, atol=1e-12)


def test_bessel_ratios_match_scipy():
    """The product's (compiled) ratios and the oracle's, against scipy's definitions."""
    x = np.geomspace(1e-5, 2e3, 400)
    for k1_k0, i1_i0 in ((bessel_batch.k1_over_k0, bessel_batch.i1_over_i0),
                         (modes.k1_over_k0, modes.i1_over_i0)):
        assert np.allclose(k1_k0(x), special.k1e(x) / special.k0e(x), rtol=1e-11)
        assert np.allclose(i1_i0(x), special.i1e(x) / special.i0e(x), rtol=1e-11)
    xh = x[(x < 50) & (x > 1e-3)]
    for m in (0, 1):
        dlog = xh * (special.jvp(m, xh) - 1j * special.yvp(m, xh)) / special.hankel2(m, xh)
        assert np.allclose(bessel_batch.outgoing_wave_functions(xh)[2][m], dlog, rtol=1e-10)
        assert np.allclose(modes.hankel_log_derivative(m, xh), dlog, rtol=1e-10)


def test_gegenbauer_transforms_match_quadrature_and_scipy():
    counts = series.N_EDGE
    lam, p = edge.family_orders(counts)
    # closed form against direct Gauss-Gegenbauer quadrature of the defining integral
    for x in (0.3, 5.0, 11.9, 12.1, 30.0):
        direct = []
        for lam_f, n_p in zip(edge.FAMILIES, counts):
            t, w = special.roots_gegenbauer(120, lam_f)
            direct += [0.5 * np.sum(w * special.eval_gegenbauer(2 * q, lam_f, t) * np.cos(x * t))
                       for q in range(n_p)]
        assert np.allclose(edge.cosine_transform(np.array([x]), counts)[0], direct, atol=1e-9)
    # the fast Bessel evaluation against scipy over the whole range used
    x = np.concatenate([np.linspace(0.01, 40.0, 800), np.geomspace(40.0, 3e4, 100)])
    ref = edge._prefactor(lam, p) * special.jv(lam + 2 * p, x[:, None]) / x[:, None] ** lam
    assert np.allclose(edge.cosine_transform(x, counts), ref, rtol=0, atol=1e-8)


# ---------------------------------------------------------------------- analytic limits
@pytest.mark.parametrize("hull", HULLS)
def test_long_wave_limits(hull):
    """As w -> 0: X3 -> rho g pi a^2 (Froude-Krylov, real); B33 -> rho pi^2 a^4 w / (4 h)
    (shallow-water radiation); X1 -> i g k (rho V + A11) and X5 -> i g k (M_FK + A51)
    (G. I. Taylor's long-wave force: the incident pressure gradient plus the added-mass
    reaction to the fluid acceleration i g k, a quarter period ahead of the crest)."""
    a, d, h = hull
    w = np.array([0.002, 0.005])
    A, B, X = solve(hull, w)
    k = dispersion_root(w**2 / G, h)
    assert np.allclose(X[:, 2] / (RHO_WATER * G * np.pi * a * a), 1.0, atol=2e-4)
    assert np.allclose(B[:, 2, 2] / (RHO_WATER * np.pi**2 * a**4 * w / (4 * h)), 1.0, atol=5e-4)
    taylor = 1j * G * k * (RHO_WATER * np.pi * a * a * d + A[:, 0, 0])
    assert np.allclose(X[:, 0] / taylor, 1.0, atol=1e-4)
    # pitch: Froude-Krylov moment i k rho g pi a^2 (a^2/4 - d^2/2) (bottom minus side wall)
    # plus the added-mass reaction i g k A51; positive for a barge, negative for a spar
    taylor5 = 1j * G * k * (RHO_WATER * np.pi * a * a * (a * a / 4 - d * d / 2) + A[:, 4, 0])
    assert np.allclose(X[:, 4] / taylor5, 1.0, atol=2e-4)
    # so the surge force vanishes like k d (1 + C_a) relative to the heave force, C_a < 2
    assert np.all(np.abs(X[:, 0]) < 3.0 * k * d * RHO_WATER * G * np.pi * a * a)


def test_no_overflow_in_short_waves_deep_water_and_small_gaps():
    w = np.geomspace(0.01, 5.0, 60)
    for hull in [(22.0, 50.0, 300.0), (4.0, 50.0, 60.0), (22.0, 2.0, 30.0), (4.0, 20.0, 30.0)]:
        A, B, X = solve(hull, w)
        assert np.all(np.isfinite(A)) and np.all(np.isfinite(B)) and np.all(np.isfinite(X))
        assert np.all(np.diagonal(B, axis1=1, axis2=2) >= 0.0)
        assert np.all(np.diagonal(A, axis1=1, axis2=2)[:, :5] > 0.0)


# ------------------------------------------------------------------------ identities
@pytest.mark.parametrize("hull", HULLS)
def test_haskind_newman_relation_in_finite_depth(results, hull):
    """``B_ij = k / (8 pi rho g c_g) int_0^2pi Re(X_i X_j^*)(beta) d beta`` (Newman 1962),
    with ``X(beta) = X(0) cos(m beta)``: ``k |X3|^2 / (4 rho g c_g)`` in heave and
    ``k Re(X_i X_j^*) / (8 rho g c_g)`` for surge and pitch. B comes from the radiation
    potentials on the hull, X from the separate diffraction solution."""
    A, B, X = results[hull]
    cg, k = group_velocity(OMEGA, hull[2])
    scale = k / (RHO_WATER * G * cg)
    pairs = {(2, 2): 0.25, (0, 0): 0.125, (4, 4): 0.125, (0, 4): 0.125}
    for (i, j), factor in pairs.items():
        haskind = factor * scale * np.real(X[:, i] * np.conj(X[:, j]))
        err = np.abs(B[:, i, j] - haskind).max() / np.abs(B[:, i, j]).max()
        assert err < 1e-4, f"B{i + 1}{j + 1}: Haskind mismatch {err:.1e}"


@pytest.mark.parametrize("hull", HULLS)
def test_symmetry_and_rotation_into_sway_roll(results, hull):
    A, B, X = results[hull]
    for M in (A, B):
        scale = np.abs(M[:, 0, 4]).max()
        assert np.abs(M[:, 0, 4] - M[:, 4, 0]).max() < 1e-4 * scale   # independent integrals
        assert np.array_equal(M[:, 1, 1], M[:, 0, 0]) and np.array_equal(M[:, 3, 3], M[:, 4, 4])
        assert np.array_equal(M[:, 1, 3], -M[:, 0, 4])  # roll about +x: sway-roll = -surge-pitch
        for i, j in [(0, 2), (2, 4), (5, 5), (0, 1), (2, 3)]:
            assert np.all(M[:, i, j] == 0.0)
    assert np.all(X[:, [1, 3, 5]] == 0.0)
    # the long-wave surge force leads the crest by a quarter period
    assert np.all(X[:2, 0].imag > 0) and np.all(np.abs(X[:2, 0].real) < 1e-2 * X[:2, 0].imag)


def test_public_interface_returns_the_same_numbers():
    """One hull is a batch of one."""
    c = cylinder_coefficients(10.0, 29.125, 200.0, OMEGA[:5])
    A, B, X = analytic_batch.solve_batch(10.0, 29.125, 200.0, OMEGA[:5], rho=RHO_WATER, g=G)
    assert c.added_mass.shape == (5, 6, 6) and c.excitation_force.shape == (5, 6)
    assert np.array_equal(c.added_mass, A[0]) and np.array_equal(c.radiation_damping, B[0])
    assert np.array_equal(c.excitation_force, X[0])


# ----------------------------------------------------------------------- convergence
@pytest.mark.parametrize("hull", [HULLS[0], HULLS[2]])
def test_doubling_the_series_changes_results_by_less_than_0p1_percent(results, hull):
    base = results[hull]
    doubled = solve(hull, n_series=2 * series.N_SERIES, n_modes=2 * series.N_MODES,
                    n_tail_nodes=series.N_TAIL_NODES + 2)
    richer_basis = solve(hull, n_edge=(series.N_EDGE[0] + 2, series.N_EDGE[1] + 1))
    for other in (doubled, richer_basis):
        for m0, m1 in zip(base, other):
            for idx in np.ndindex(m0.shape[1:]):
                col0, col1 = m0[(slice(None),) + idx], m1[(slice(None),) + idx]
                scale = np.abs(col0).max()
                if scale > 0:
                    assert np.abs(col1 - col0).max() < 1e-3 * scale, idx


# ---------------------------------------------------------------- independent codes
def test_heave_against_openflash():
    """OpenFLASH (PyPI ``open-flash`` 1.0.41): matched eigenfunctions, heave only. Its own
    mode truncation converges slowly (0.1-0.2 % between 100 and 200 harmonics), hence 1 %."""
    of = pytest.importorskip("openflash")
    from openflash import multi_constants

    a, d, h = 10.0, 29.125, 200.0
    w = np.array([0.3, 0.8, 1.2])
    geo = of.BasicRegionGeometry.from_vectors(a=np.array([a]), d=np.array([d]), h=h,
                                              NMK=[100, 100], heaving_map=[True], body_map=[0])
    problem = of.MEEMProblem(geo)
    engine = of.MEEMEngine([problem])
    A, B, _ = single.solve(a, d, h, w, rho=RHO_WATER, g=multi_constants.g)
    for i, wi in enumerate(w):
        m0 = dispersion_root(np.array([wi * wi / multi_constants.g]), h)[0]
        sol = engine.solve_linear_system_multi(problem, m0)
        res = engine.compute_hydrodynamic_coefficients(problem, sol, m0, rho=RHO_WATER)[0]
        assert res["real"] == pytest.approx(A[i, 2, 2], rel=0.01)
        assert res["imag"] == pytest.approx(B[i, 2, 2], rel=0.01, abs=0.01 * B[:, 2, 2].max())


#: The BEM reference converges to first order in the panel size; its header states the change
#: of its last refinement, which must be below 1 % for the comparison to count (issue 3). On
#: the spar, the Richardson extrapolation of Capytaine's fine/finer/finest meshes agrees with
#: this solver within 0.1 % in A11, A55, A15, B11, B55 (0.2-0.4 % in A33, B33; see the module
#: docstring of analytic). Measured on the stored references: at most 1.13 % (spar B55).
REFINEMENT_MAX = 0.01
CAPYTAINE_FILES = sorted(DATA.glob("capytaine_reference_*.csv"))
COMPARED = ["A11", "A33", "A55", "A15", "B11", "B33", "B55", "X1", "X3", "X5"]
INDEX = {"A11": (0, 0), "A33": (2, 2), "A55": (4, 4), "A15": (0, 4), "B11": (0, 0),
         "B33": (2, 2), "B55": (4, 4), "B15": (0, 4), "X1": 0, "X3": 2, "X5": 4}


def last_refinement_change(path):
    """The reference's own change between its last two meshes, per coefficient (fractions).

    Read from the ``#`` header line ``finer->finest: A11=0.73 ...`` (in %) written by
    ``benchmarks/make_capytaine_reference.py``; empty if the file has none.
    """
    change = {}
    with open(path) as f:
        for line in f:
            if not line.startswith("#"):
                break
            if "->" in line and "=" in line:
                pairs = line.split(":", 1)[1].split()
                change = {k: float(v) / 100.0 for k, v in (p.split("=") for p in pairs)}
    return change


def capytaine_errors(path):
    """Max over the band of ``|analytic - Capytaine|`` / max |Capytaine|, per coefficient."""
    ref = pd.read_csv(path, comment="#")
    hull = tuple(float(ref[c].iloc[0]) for c in ("radius", "draft", "depth"))
    rho = float(ref["rho"].iloc[0]) if "rho" in ref else RHO_WATER
    g = float(ref["g"].iloc[0]) if "g" in ref else G
    w = ref["omega"].to_numpy(float)
    c = cylinder_coefficients(*hull, w, rho=rho, g=g)
    A, B, X = c.added_mass, c.radiation_damping, c.excitation_force
    errors = {}
    for name in COMPARED:
        if name.startswith("X"):
            ours = np.abs(X[:, INDEX[name]])
            theirs = np.hypot(ref[f"{name}_re"], ref[f"{name}_im"]).to_numpy()
        else:
            ours = (A if name[0] == "A" else B)[(slice(None),) + INDEX[name]]
            theirs = ref[name].to_numpy(float)
        errors[name] = np.abs(ours - theirs).max() / np.abs(theirs).max()
    return hull, errors


@pytest.mark.parametrize("path", CAPYTAINE_FILES or [None],
                         ids=[p.stem for p in CAPYTAINE_FILES] or ["no-data"])
def test_against_stored_capytaine_reference(path):
    if path is None:
        pytest.skip(f"no tests/data/capytaine_reference_*.csv in {DATA} (produced by the "
                    "BEM reference run); nothing to compare with")
    hull, errors = capytaine_errors(path)
    change = last_refinement_change(path)
    assert change, f"{path.name}: no refinement change in its header"
    assert max(change.values()) < REFINEMENT_MAX, f"reference mesh not converged: {change}"
    bad = {k: f"{v:.2%}" for k, v in errors.items() if v > CAPYTAINE_RTOL}
    assert not bad, f"hull {hull}: analytic vs Capytaine beyond 2 %: {bad}"


# ---------------------------------------------------------------------------- bad input
GOOD = dict(radius=10.0, draft=29.125, depth=200.0, omega=OMEGA[:3])


@pytest.mark.parametrize("name, value", [
    ("radius", 0.0), ("radius", -1.0), ("radius", np.nan),
    ("draft", 0.0), ("draft", -5.0), ("draft", np.nan),
    ("depth", 0.0), ("depth", -200.0), ("depth", np.nan),
    ("draft", 200.0), ("draft", 250.0),
    ("omega", np.array([0.5, 0.0])), ("omega", np.array([-0.5])),
    ("omega", np.array([0.5, np.nan])),
])
def test_bad_input_raises_value_error_naming_the_argument(name, value):
    kwargs = dict(GOOD, **{name: value})
    with pytest.raises(ValueError, match=name):
        cylinder_coefficients(kwargs.pop("radius"), kwargs.pop("draft"), kwargs.pop("depth"),
                              kwargs.pop("omega"))


# ---------------------------------------------------------------------- batched solver
#: batched against single-hull solver, per coefficient: max over the band of the difference
#: over the coefficient's largest value. Not ~1e-10: the Galerkin systems have condition
#: numbers ~1e12, and either solver moves by up to ~8e-9 (depth 200 m; ~1e-11 at 60 m)
#: when the radius or draft changes by one ulp. Measured on 120 random hulls: worst 8e-9,
#: median ratio to that 1-ulp sensitivity 1.1.
BATCH_RTOL = 3e-8
#: the hulls of the tests above (analytic limits, overflow) and their frequency grids
EDGE_CASES = [(HULLS, np.array([0.002, 0.005])),
              ([(22.0, 50.0, 300.0), (4.0, 50.0, 60.0), (22.0, 2.0, 30.0), (4.0, 20.0, 30.0)],
               np.geomspace(0.01, 5.0, 60))]


def batch_deviation(hulls, omega, batch):
    """Largest relative deviation of every hull's batched coefficients from the single-hull
    formulation."""
    worst = []
    for i, hull in enumerate(hulls):
        ref = single.solve(*hull, omega, rho=RHO_WATER, g=G)
        dev = 0.0
        for r, b in zip(ref, (m[i] for m in batch)):
            scale = np.abs(r).max(axis=0)
            nonzero = scale > 0
            assert np.all(b[:, ~nonzero] == 0.0)        # structural zeros stay exact
            dev = max(dev, (np.abs(b - r)[:, nonzero] / scale[nonzero]).max())
        worst.append(dev)
    return np.array(worst)


def random_hulls(n, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(4.0, 22.0, n), rng.uniform(2.0, 50.0, n),
                            rng.choice([60.0, 200.0], n)])


def test_batch_kernels_match_the_reference_functions():
    """The batched formulation of the edge transforms (the numpy oracle of the kernels) and
    the product's cosh transform and ratios against the definitions (edge, scipy)."""
    counts = series.N_EDGE
    x = np.concatenate([np.geomspace(1e-3, 12.0, 2000), np.linspace(12.0, 60.0, 2000),
                        np.geomspace(60.0, 3e3, 2000)])
    ref = edge.cosine_transform(x, counts).T
    got = np.empty_like(ref)
    hydro_numpy.cosine_transform(x, counts, (np.sin(x), np.cos(x)), 1.0 / x,
                                 hydro_numpy.hankel_amplitudes(x), np.ones_like(x), got)
    # power series near x = 12 cancel to ~1e-12 of their terms; elsewhere rounding
    for band, tol in (((0.0, 12.0), 3e-12), ((12.0, 1e9), 1e-13)):
        sel = (x >= band[0]) & (x < band[1])
        assert np.all(np.abs(got - ref)[:, sel] <= tol * np.abs(ref[:, sel]).max(axis=1, keepdims=True))
    x_ref = 1.3 * x[x < 500]
    ref = modes.cosh_transform(x[x < 500], x_ref, counts).T
    assert np.allclose(bessel_batch.cosh_transform(x[x < 500], x_ref, counts), ref, rtol=1e-12, atol=0)
    xx = np.geomspace(1e-5, 3e3, 20000).reshape(100, 200)
    for ratios in (bessel_batch, hydro_numpy):
        assert np.allclose(ratios.k1_over_k0(xx), modes.k1_over_k0(xx.ravel()).reshape(xx.shape),
                           rtol=1e-14, atol=0)
        assert np.allclose(ratios.i1_over_i0(xx), modes.i1_over_i0(xx.ravel()).reshape(xx.shape),
                           rtol=1e-14, atol=0)
    xh = x[x < 200]
    _, _, dlog = bessel_batch.outgoing_wave_functions(xh)
    for m in (0, 1):
        assert np.allclose(dlog[m], modes.hankel_log_derivative(m, xh), rtol=1e-13, atol=0)


def test_batched_solver_equals_single_hull_solver():
    """A random batch over radius 4-22 m, draft 2-50 m, depths 60 and 200 m (the reference
    hulls among them) on the model's grid; the edge cases of the tests above on theirs."""
    hulls = np.vstack([np.array(HULLS), random_hulls(20, seed=7)])
    batch = analytic_batch.solve_batch(*hulls.T, default_omega(), rho=RHO_WATER, g=G)
    deviation = batch_deviation([tuple(h) for h in hulls], default_omega(), batch)
    assert deviation.max() < BATCH_RTOL, deviation
    shallow = hulls[:, 2] == 60.0                    # well-conditioned: tighter
    assert deviation[shallow].max() < 1e-9
    for edge_hulls, omega in EDGE_CASES:
        batch = analytic_batch.solve_batch(*np.array(edge_hulls).T, omega, rho=RHO_WATER, g=G)
        assert batch_deviation(edge_hulls, omega, batch).max() < BATCH_RTOL


def test_batched_solver_chunking_and_order_do_not_change_the_numbers():
    hulls = random_hulls(12, seed=3)
    w = default_omega()[::4]
    base = analytic_batch.solve_batch(*hulls.T, w, rho=RHO_WATER, g=G)
    one_by_one = analytic_batch.solve_batch(*hulls.T, w, rho=RHO_WATER, g=G, chunk_points=1)
    reverse = analytic_batch.solve_batch(*hulls[::-1].T, w, rho=RHO_WATER, g=G)
    for m, m1, mr in zip(base, one_by_one, reverse):
        assert np.array_equal(m, m1) and np.array_equal(m, mr[::-1])


def test_batched_solver_shapes_and_memory_for_1000_hulls():
    """1000 hulls x 80 frequencies: the work arrays are per chunk (~25 MB), so the peak is
    the outputs (54 MB) plus that; measured 78 MB."""
    hulls = random_hulls(1000, seed=11)
    w = default_omega()
    tracemalloc.start()
    try:
        A, B, X = analytic_batch.solve_batch(*hulls.T, w, rho=RHO_WATER, g=G)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert A.shape == B.shape == (1000, w.size, 6, 6) and X.shape == (1000, w.size, 6)
    assert X.dtype == complex and np.all(np.isfinite(A)) and np.all(np.isfinite(X))
    assert peak < 150e6, f"peak {peak / 1e6:.0f} MB"


def test_batch_coefficients_uses_the_batched_solver_and_keeps_validation():
    w = default_omega()[::8]
    radius = [10.0, 10.0, -1.0, 22.0, np.nan, 4.5]
    draft = [29.125, 29.125, 10.0, 4.0, 5.0, 250.0]            # last: draft > depth
    A, B, X = batch_coefficients(radius, draft, 200.0, w)
    bad = ~np.isfinite(A).reshape(6, -1).all(axis=1)
    assert list(bad) == [False, False, True, False, True, True]
    assert np.array_equal(A[0], A[1]) and np.array_equal(X[0], X[1])   # deduplicated
    for i in (0, 3):
        c = cylinder_coefficients(radius[i], draft[i], 200.0, w)
        for ref, got in ((c.added_mass, A[i]), (c.radiation_damping, B[i]),
                         (c.excitation_force, X[i])):
            assert np.all(np.abs(got - ref) <= BATCH_RTOL * np.abs(ref).max(axis=0))


def test_compiled_section_grams_equal_the_numpy_path():
    """The numba kernel (analytic_batch.section_grams) against the numpy blocks, every
    section at both depths, extreme hulls and one below the fitted K_1/K_0 octaves (radius
    1e-5 of the depth: scipy's ratios passed in): the same sums to rounding (measured 1.6e-15
    of each matrix's largest entry, the far tail's 592-mode sums)."""
    nu = np.linspace(0.05, 4.0, 80) ** 2 / G
    for h, hulls in ((200.0, [(22.0, 4.0), (4.5, 50.0), (4.0, 2.0), (22.0, 50.0), (0.002, 5.0)]),
                     (60.0, [(22.0, 2.0), (10.0, 20.0), (4.0, 50.0)])):
        opts = series.series_options(nu.max(), h)
        tab = series.depth_tables(nu, h, opts)
        a, s = np.array(hulls).T
        s = h - s
        for i, sec in enumerate(tab.sections):
            got = analytic_batch.section_grams(tab, sec, a, s, tail=i == 2)
            ref = hydro_numpy.section_grams(tab, sec, a, s, tail=i == 2)
            for g, r in zip(got, ref):
                scale = np.abs(r).max(axis=(-1, -2), keepdims=True)
                assert np.all(np.abs(g - r) <= 1e-14 * scale)


def test_galerkin_solves_equal_direct_complex_solves():
    """linalg_batch.solve_galerkin (real solves and the Sherman-Morrison update) against
    numpy's complex LAPACK solve of the whole matrix ``R + i gamma u u^T``, on random
    negative definite systems of the solver's shape (broadcast right-hand sides); a NaN
    system gives NaN. Tolerance: 1e-12 of the largest solution entry (the systems are
    conditioned to ~1e2, so the two orders of operations differ by ~1e-14)."""
    from fowt_mdo.physics.hydrodynamics import linalg_batch

    rng = np.random.default_rng(1)
    nc, nw, n, k = 3, 5, 10, 12
    m = rng.standard_normal((nc, nw, k, k))
    outer = -(m @ np.swapaxes(m, -1, -2)) - k * np.eye(k)
    e = rng.standard_normal((nc, k + 1, k + 1))
    inner = 0.1 * e @ np.swapaxes(e, -1, -2)
    u = rng.standard_normal((nc, nw, n + 2))[..., :n]
    coef, gamma = -rng.random((nc, nw)), -rng.random((nc, nw))
    cols = rng.standard_normal((nc, 1, n, 2))
    outer[1, 2, 0, 0] = np.nan
    with np.errstate(invalid="ignore"):
        x, x_u = linalg_batch.solve_galerkin(outer, inner, coef, gamma, u, cols)
    uu = u[..., :, None] * u[..., None, :]
    full = (outer[..., :n, :n] + coef[..., None, None] * uu) - inner[:, None, :n, :n] \
        + 1j * gamma[..., None, None] * uu
    bad = np.zeros((nc, nw), bool)
    bad[1, 2] = True
    assert np.all(np.isnan(x[bad])) and np.all(np.isnan(x_u[bad]))
    rhs = np.concatenate([np.broadcast_to(cols, (nc, nw, n, 2)), u[..., None]], axis=-1)
    ref = np.linalg.solve(full[~bad], rhs[~bad].astype(complex))
    assert np.allclose(x[~bad], ref[..., :2], rtol=0, atol=1e-12 * np.abs(ref[..., :2]).max())
    assert np.allclose(x_u[~bad], ref[..., 2], rtol=0, atol=1e-12 * np.abs(ref[..., 2]).max())


# Compiled kernels against their numpy formulations, in machine epsilons ``EPS`` of a
# stated scale. numpy may run its own SIMD exp/pow (AVX-512 CPUs) where the kernels call
# the C library, so equality is not promised. Measured against numpy formulations one ulp
# off (``tests/ulp_twin.py``, four seeds): power series <= 14 EPS of the point's largest
# transform (single entries cancel to 1e4 EPS of themselves near x = 12), cosh transforms
# <= 626 EPS per entry, I_1/I_0 <= 8 EPS, inner Gram matrices <= 19 EPS of their largest
# entry (their bottom-row sums cancel to ~1e-7 of their terms: 1e7-1e8 EPS of
# themselves), e_0 <= 2 EPS of its largest entry. The bounds leave a factor of >= 8.
SERIES_BOUND, COSH_BOUND, RATIO_BOUND, GRAM_BOUND, E0_BOUND = 128, 8192, 64, 256, 32


def _within(got, ref, bound, axis=None):
    """``|got - ref| <= bound EPS scale``, scale = ``|ref|`` or its maximum over ``axis``."""
    scale = np.abs(ref) if axis is None else np.abs(ref).max(axis=axis, keepdims=True)
    return bool(np.all(np.abs(got - ref) <= bound * np.finfo(float).eps * scale))


def _numpy_reference(seed):
    """The numpy oracle of the kernels as it is, and (with ``seed``) its code and edge's with
    every transcendental and ``**`` one ulp off (:func:`ulp_twin.ulp_twin`)."""
    if seed is None:
        return hydro_numpy
    return ulp_twin(hydro_numpy, seed + 1, edge=ulp_twin(edge, seed))


def _compiled_series_transform(x, counts, scale):
    """:func:`.series_kernels.series_transform` of 1-D ``0 < x < 12`` (the kernel's entry)."""
    table, lams, n_per, two_pow = bessel_tables.series_constants(counts, edge._N_SERIES)
    out = np.empty((sum(counts), x.size))
    series_kernels.series_transform(np.ascontiguousarray(x, dtype=float), table, lams, n_per,
                                    two_pow, edge._family_constants(counts)[2],
                                    np.ascontiguousarray(scale, dtype=float), out)
    return out


@pytest.mark.parametrize("seed", [None, 0, 1])
def test_compiled_series_ratios_and_inner_vectors_match_numpy(seed):
    """series_kernels (power series of J and I, asymptotic I e^-x), kernels.bessel_ratio and
    kernels.inner_vectors against the numpy operations they repeat (``seed``: numpy one ulp
    off, as another CPU's libm may be)."""
    ref = _numpy_reference(seed)
    rng = np.random.default_rng(3)
    with np.errstate(all="ignore"):
        for counts in (series.N_EDGE, (3, 3), (1, 1), (2, 1)):
            x = np.concatenate([rng.uniform(0.0, 12.0, 3000), np.geomspace(1e-6, 12.0, 500)])
            scale = rng.uniform(0.1, 10.0, x.size)
            assert _within(_compiled_series_transform(x, counts, scale),
                           ref.series_transform(x, counts, scale), SERIES_BOUND, 0)
            x = np.concatenate([rng.uniform(0.0, 60.0, 3000), np.geomspace(1e-6, 500.0, 500)])
            x_ref = x * rng.uniform(1.0, 3.0, x.size)
            assert _within(bessel_batch.cosh_transform(x, x_ref, counts),
                           ref.cosh_transform(x, x_ref, counts), COSH_BOUND)
        xx = np.geomspace(1e-5, 3e3, 20000).reshape(100, 200)
        assert _within(bessel_batch.i1_over_i0(xx), ref.i1_over_i0(xx), RATIO_BOUND)
        nu = np.linspace(0.05, 4.0, 80) ** 2 / G
        for h in (200.0, 60.0):
            opts = series.series_options(nu.max(), h)
            tab = series.depth_tables(nu, h, opts)
            a = np.array([22.0, 4.5, 4.0, 10.0])
            s = h - np.array([4.0, 50.0, 2.0, 20.0])
            for (gram, e0), (gram_ref, e0_ref) in zip(inner_batch.inner_grams(tab, a, s),
                                                      ref.inner_grams(tab, a, s)):
                assert _within(gram, gram_ref, GRAM_BOUND, (-1, -2))
                assert _within(e0, e0_ref, E0_BOUND, -1)
