"""Capytaine BEM backend: physics checks on a coarse mesh, the HDF5 cache, reference data.

Analytic limits first (long-wave heave force, Froude-Krylov force in this project's
convention, Haskind relation), then invariances (symmetry of A and B, axisymmetry, head
seas), then the cache, then the self-consistency of the stored reference CSVs.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fowt_mdo.constants import RHO_WATER, G
from fowt_mdo.physics.hydrodynamics import bem, bem_cache, bem_mesh, cylinder_coefficients
from fowt_mdo.physics.waves import wavenumber

DATA = Path(__file__).resolve().parent / "data"
REFERENCE_HULLS = {"barge": (22.0, 4.0, 200.0), "example": (10.0, 29.125, 200.0),
                   "spar": (4.5, 50.0, 200.0), "depth60": (10.0, 20.0, 60.0)}
#: worked example hull, and a small quick hull for the cache tests
EXAMPLE = (10.0, 29.125, 200.0)
QUICK = (4.5, 50.0, 200.0)
OMEGA = np.array([0.05, 0.5, 1.0, 1.5])


def group_velocity(omega, depth):
    """Group velocity ``(w/2k)(1 + 2kh/sinh 2kh)`` of finite-depth waves [m/s]."""
    kh = wavenumber(omega, depth, G) * depth
    return omega / (2.0 * kh / depth) * (1.0 + 2.0 * kh / np.sinh(2.0 * kh))


def haskind_damping(omega, depth, x_i, x_j, m):
    """Radiation damping from exciting forces (Haskind / Newman 1962), axisymmetric body.

    ``B_ij = k/(8 pi rho g c_g) int Re(X_i X_j^*) d beta`` with ``X(beta) = X(0) cos(m beta)``:
    ``int = 2 pi`` for m = 0 (heave), ``pi`` for m = 1 (surge, pitch).
    """
    k = wavenumber(omega, depth, G)
    angular = 2.0 * np.pi if m == 0 else np.pi
    return k * angular * np.real(x_i * np.conj(x_j)) / (8 * np.pi * RHO_WATER * G
                                                        * group_velocity(omega, depth))


@pytest.fixture(scope="module")
def example_coarse(tmp_path_factory):
    """The worked example hull, coarse mesh, through the public interface."""
    cache = tmp_path_factory.mktemp("bem") / "cache.h5"
    return cylinder_coefficients(*EXAMPLE, OMEGA, backend="bem", resolution="coarse",
                                 cache=cache)


# --- (a) physics on a coarse mesh -------------------------------------------------------

def test_long_wave_heave_force(example_coarse):
    """X3 -> +rho g pi r^2 as w -> 0; at 0.05 rad/s the Froude-Krylov deficit
    1 - cosh k(h-d)/cosh kh is 0.7 %, so 3 % covers it and the coarse mesh."""
    r = EXAMPLE[0]
    x3 = example_coarse.excitation_force[0, 2]
    assert x3.real == pytest.approx(RHO_WATER * G * np.pi * r**2, rel=0.03)
    assert abs(x3.imag) < 0.01 * abs(x3)


def test_long_wave_phases(example_coarse):
    """exp(+i w t) convention: surge force leads the crest by 90 deg (inertia), pitch
    moment lags by 90 deg for this deep hull (side-wall lever arm beats the waterplane)."""
    x = example_coarse.excitation_force[0]
    assert np.degrees(np.angle(x[0])) == pytest.approx(90.0, abs=1.0)
    assert np.degrees(np.angle(x[4])) == pytest.approx(-90.0, abs=1.0)


def test_matrices_symmetric(example_coarse):
    """Reciprocity A_ij = A_ji, B_ij = B_ji (Newman 1977, 6.15), to 1e-3 of the largest."""
    for m in (example_coarse.added_mass, example_coarse.radiation_damping):
        scale = np.abs(m).max(axis=(1, 2), keepdims=True)
        assert np.all(np.abs(m - m.transpose(0, 2, 1)) <= 1e-3 * scale)


def test_axisymmetry(example_coarse):
    """A22 = A11, A44 = A55, A24 = -A15 (and B alike); yaw has no radiation at all."""
    for m in (example_coarse.added_mass, example_coarse.radiation_damping):
        np.testing.assert_allclose(m[:, 1, 1], m[:, 0, 0], rtol=1e-6)
        np.testing.assert_allclose(m[:, 3, 3], m[:, 4, 4], rtol=1e-6)
        np.testing.assert_allclose(m[:, 1, 3], -m[:, 0, 4], rtol=1e-6)
        assert np.all(np.abs(m[:, 5, :]) <= 1e-9 * np.abs(m).max())


def test_head_seas_no_transverse_force(example_coarse):
    """Waves toward +x: sway, roll and yaw exciting forces vanish (to 1e-9)."""
    x = example_coarse.excitation_force
    assert np.abs(x[:, 1]).max() < 1e-9 * np.abs(x[:, 0]).max()
    assert np.abs(x[:, 3]).max() < 1e-9 * np.abs(x[:, 4]).max()
    assert np.abs(x[:, 5]).max() < 1e-9 * np.abs(x[:, 4]).max()


def test_positive_damping_and_added_mass(example_coarse):
    a, b = example_coarse.added_mass, example_coarse.radiation_damping
    for i in (0, 2, 4):
        assert np.all(a[:, i, i] > 0)
        assert np.all(b[:, i, i] > -1e-6 * np.abs(b[:, i, i]).max())


def test_haskind_coarse(example_coarse):
    """Damping from the exciting forces (Haskind) matches the radiation damping to 5 % of
    the damping's largest value (coarse mesh)."""
    w, b, x = OMEGA, example_coarse.radiation_damping, example_coarse.excitation_force
    for i, m in ((0, 1), (2, 0), (4, 1)):
        expected = haskind_damping(w, EXAMPLE[2], x[:, i], x[:, i], m)
        assert np.abs(b[:, i, i] - expected).max() < 0.05 * np.abs(b[:, i, i]).max()


def test_froude_krylov_convention():
    """conj(Capytaine's Froude-Krylov force) = -int p n dS of this project's incident
    pressure p = rho g cosh k(z+h)/cosh kh exp(-i k x) (waves toward +x, exp(+i w t))."""
    from capytaine.bem.airy_waves import froude_krylov_force

    cpt = bem._capytaine()
    r, d, h = EXAMPLE
    w = 0.8
    body = bem.build_body(radius=r, draft=d, resolution="coarse")
    with bem._quiet_capytaine():
        problem = cpt.DiffractionProblem(body=body, omega=w, water_depth=h, rho=RHO_WATER,
                                         g=G, wave_direction=0.0)
        fk = froude_krylov_force(problem)
    mesh = body.mesh
    c, n, area = mesh.faces_centers, mesh.faces_normals, mesh.faces_areas
    k = wavenumber(w, h, G)
    p = RHO_WATER * G * np.cosh(k * (c[:, 2] + h)) / np.cosh(k * h) * np.exp(-1j * k * c[:, 0])
    moments = np.cross(c, n)  # rotations about (0, 0, 0)
    generalised = np.concatenate([n, moments], axis=1)
    ours = -(p[:, None] * generalised * area[:, None]).sum(axis=0)
    converted = np.conj([fk[name] for name in bem.DOF_NAMES])
    np.testing.assert_allclose(converted, ours, rtol=1e-9, atol=1e-9 * np.abs(ours).max())


def test_errors_speak_the_users_language():
    with pytest.raises(ValueError, match="too low for the BEM backend"):
        bem.solve(*QUICK, [0.02, 0.5], resolution="coarse", cache=False)
    with pytest.raises(ValueError, match="resolution must be one of"):
        bem.solve(*QUICK, [0.5], resolution="medium", cache=False)
    with pytest.raises(ValueError, match="draft"):
        bem.solve(10.0, 70.0, 60.0, [0.5], resolution="coarse", cache=False)


def test_presets_documented_panel_counts():
    """The presets give the documented panel counts on the worked example hull."""
    r, d, _ = EXAMPLE
    counts = {name: bem_mesh.mesh_layout(radius=r, draft=d, resolution=name)
              for name in bem_mesh.RESOLUTIONS}
    assert [counts[n]["hull_panels"] for n in bem_mesh.RESOLUTIONS] == [760, 7128, 13984, 27300]
    assert [counts[n]["lid_panels"] for n in bem_mesh.RESOLUTIONS] == [160, 1716, 3496, 6760]


# --- (b) cache ---------------------------------------------------------------------------

#: panel size [m] of the cache tests: accuracy is not the point there, speed is
QUICK_PANEL = 4.0


def quick_solve(cache, omega=(0.4, 1.2), hull=QUICK):
    return bem.solve(*hull, np.asarray(omega), resolution=QUICK_PANEL, cache=cache)


def test_cache_hit_and_misses(tmp_path):
    path = tmp_path / "cache.h5"
    calls = bem.solver_calls()
    first = quick_solve(path)
    assert bem.solver_calls() == calls + 1 and path.exists()
    second = quick_solve(path)
    assert bem.solver_calls() == calls + 1, "second call must be served by the cache"
    for u, v in zip(first, second, strict=True):
        np.testing.assert_array_equal(u, v)
    quick_solve(path, omega=(0.4, 1.3))
    assert bem.solver_calls() == calls + 2, "another frequency grid must miss"
    quick_solve(path, hull=(4.5, 49.0, 200.0))
    assert bem.solver_calls() == calls + 3, "another geometry must miss"
    quick_solve(path)
    assert bem.solver_calls() == calls + 3


def test_cache_stores_key_as_attributes(tmp_path):
    import h5py

    path = tmp_path / "cache.h5"
    quick_solve(path)
    key = bem.cache_key(*QUICK, np.array([0.4, 1.2]), rho=RHO_WATER, g=G,
                        resolution=QUICK_PANEL)
    with h5py.File(path, "r") as f:
        grp = f[bem_cache.cache_group_name(key)]
        assert grp.attrs["radius"] == QUICK[0] and grp.attrs["depth"] == QUICK[2]
        assert grp.attrs["capytaine_version"] == bem._capytaine().__version__
        assert bool(grp.attrs["complete"])
        np.testing.assert_array_equal(grp["omega"][()], [0.4, 1.2])
        assert grp["excitation_force"].dtype == np.complex128


def test_incomplete_group_is_recomputed(tmp_path):
    import h5py

    path = tmp_path / "cache.h5"
    quick_solve(path)
    with h5py.File(path, "a") as f:
        for grp in f.values():
            del grp.attrs["complete"]
    calls = bem.solver_calls()
    quick_solve(path)
    assert bem.solver_calls() == calls + 1


def test_corrupt_cache_is_bypassed_with_warning(tmp_path, caplog):
    path = tmp_path / "cache.h5"
    path.write_bytes(b"this is not an HDF5 file \x00\xff" * 64)
    reference = quick_solve(False)
    calls = bem.solver_calls()
    with caplog.at_level(logging.WARNING, logger=bem.__name__):
        result = quick_solve(path)
    assert bem.solver_calls() == calls + 1
    assert any("unreadable" in rec.getMessage() for rec in caplog.records)
    for u, v in zip(reference, result, strict=True):
        np.testing.assert_array_equal(u, v)


def test_default_cache_path_from_environment(tmp_path, monkeypatch):
    path = tmp_path / "sub" / "env_cache.h5"
    monkeypatch.setenv(bem_cache.CACHE_ENV_VAR, str(path))
    assert bem_cache.default_cache_path() == path
    quick_solve(None)
    assert path.exists()


# --- (c) stored reference data -----------------------------------------------------------

def load_reference(name):
    path = DATA / f"capytaine_reference_{name}.csv"
    if not path.exists():
        pytest.skip(f"reference data {path.name} not generated yet")
    header = [line for line in path.read_text().splitlines() if line.startswith("#")]
    return pd.read_csv(path, comment="#"), header


@pytest.mark.parametrize("name", list(REFERENCE_HULLS))
def test_reference_columns_and_grid(name):
    table, _ = load_reference(name)
    assert list(table.columns[:4]) == ["radius", "draft", "depth", "omega"]
    assert {"A11", "A15", "A33", "A55", "B11", "B15", "B33", "B55", "X1_re", "X1_im",
            "X3_re", "X3_im", "X5_re", "X5_im"} <= set(table.columns)
    np.testing.assert_allclose(table[["radius", "draft", "depth"]].to_numpy(),
                               np.tile(REFERENCE_HULLS[name], (len(table), 1)))
    np.testing.assert_allclose(table["omega"], np.linspace(0.1, 2.0, 20))


@pytest.mark.parametrize("name", list(REFERENCE_HULLS))
def test_reference_haskind(name):
    """Haskind damping from the stored exciting forces matches the stored damping to 2 % of
    the damping's largest value over the band (B11, B33, B55 and the coupling B15; measured
    0.3-0.5 %, spar heave 1.2 %: its small bottom converges slowly in the keel corner)."""
    t, _ = load_reference(name)
    w, depth = t["omega"].to_numpy(), REFERENCE_HULLS[name][2]
    x = {i: t[f"X{i}_re"].to_numpy() + 1j * t[f"X{i}_im"].to_numpy() for i in (1, 3, 5)}
    for label, i, j, m in (("B11", 1, 1, 1), ("B33", 3, 3, 0), ("B55", 5, 5, 1),
                           ("B15", 1, 5, 1)):
        b = t[label].to_numpy()
        error = np.abs(b - haskind_damping(w, depth, x[i], x[j], m)).max() / np.abs(b).max()
        assert error < 0.02, f"{name} {label}: Haskind mismatch {100 * error:.2f} %"


@pytest.mark.parametrize("name", list(REFERENCE_HULLS))
def test_reference_limits_and_signs(name):
    """Positive diagonal A, non-negative damping, X3 near rho g pi r^2 at 0.1 rad/s."""
    t, _ = load_reference(name)
    r = REFERENCE_HULLS[name][0]
    for col in ("A11", "A33", "A55"):
        assert np.all(t[col] > 0), col
    for col in ("B11", "B33", "B55"):
        assert np.all(t[col] > -1e-4 * t[col].abs().max()), col
    x3 = t["X3_re"].iloc[0] + 1j * t["X3_im"].iloc[0]
    assert x3.real == pytest.approx(RHO_WATER * G * np.pi * r**2, rel=0.06)
    assert abs(x3.imag) < 0.02 * abs(x3)


@pytest.mark.parametrize("name", list(REFERENCE_HULLS))
def test_reference_refinement_below_one_percent(name):
    """The header records the last refinement's change; it is below 1 % everywhere."""
    _, header = load_reference(name)
    changes = [line for line in header if "->" in line]
    assert changes, "refinement changes missing from the header"
    values = [float(v) for v in re.findall(r"=([0-9.]+)", changes[-1])]
    assert len(values) == 11 and max(values) < 1.0
