"""Capytaine BEM backend for the truncated vertical cylinder, cached in HDF5.

The independent reference for the analytic backend (:mod:`.analytic_batch`); each hull is
solved once per frequency grid and mesh, and kept in an HDF5 cache.

Method
------
Constant-panel BEM of Capytaine (Ancellin & Dias 2019, JOSS 4(36) 1341), Delhommeau's
finite-depth Green function, indirect (source) formulation. The hull (bottom at
``z = -draft``, side wall up to ``z = 0``) is a :class:`capytaine.RotationSymmetricMesh`
(one wedge repeated ``n_theta`` times: block-circulant matrices). An interior lid, a disk
of panels on the interior free surface ``z = 0`` with the same symmetry, is Capytaine's
``lid_mesh``: it removes the irregular frequencies (extended boundary condition, cf. the
WAMIT manual, ch. 10), the first of which, ``w^2/g = (j01/r) coth(j01 d/r)``,
``j01 = 2.405``, lies near 1.5-1.6 rad/s for r = 10-22 m, inside the study's band.
Rigid-body dofs about (0, 0, 0), the centre of the waterplane; one diffraction problem,
waves toward +x (Capytaine ``wave_direction = 0``).

Conventions and the conversion from Capytaine
---------------------------------------------
Capytaine uses ``Re[. exp(-i w t)]`` and the incident wave
``phi_I = -i g/w cosh k(z+h)/cosh kh exp(+i k x)``, elevation ``exp(+i k x)``: the real
wave ``cos(k x - w t)``, crest at x = 0 at t = 0 -- the same real wave as this project's
``Re[exp(i (w t - k x))]``. Since ``Re[c exp(-i w t)] = Re[conj(c) exp(+i w t)]``:

- ``X = conj(X_capytaine)``, ``X_capytaine`` = Froude-Krylov + diffraction force;
- A and B are unchanged: Capytaine's ``A = Re(F)/w^2``, ``B = Im(F)/w`` come from the
  radiation force ``F = (w^2 A + i w B) xi`` (unit displacement ``xi``), whose conjugate
  is this project's ``F = (w^2 A - i w B) xi``: ``[-w^2 (M + A) + i w B + C] xi = X``.

Verified in ``tests/test_hydro_bem.py``: X3 -> +rho g pi r^2 as w -> 0; at long waves X1
leads the crest by 90 deg (inertia) and X5 of the deep worked example lags by 90 deg; the
conjugated Froude-Krylov force equals the integral of this project's incident pressure
``rho g cosh k(z+h)/cosh kh exp(-i k x)`` over the mesh to 1e-9; and the Haskind relation
``B_jj = k/(8 pi rho g c_g) int |X_j|^2 d beta`` holds.

Mesh
----
Axisymmetric hull and lid meshes of a target panel size, presets ``"coarse"`` (tests),
``"fine"`` (default), ``"finer"`` (reference data) and ``"finest"`` (convergence checks), or
a panel size in metres: :mod:`.bem_mesh`.

Capytaine 3.0 particulars handled here
--------------------------------------
- ``import capytaine`` configures the root logger (Rich handler) if it has none: guarded;
  Capytaine's own messages are silenced (level ERROR) during a solve.
- The finite-depth Green function refuses ``k h <= 0.1`` and its Prony fit fails up to
  ``k h`` ~ 0.137: frequencies with ``k h <= MIN_KH`` are rejected with a clear message.
- The Prony fit uses an unseeded random generator (runs differ by ~1e-7): re-seeded
  before each hull, so results are bit-reproducible.
- ``BlockCirculantMatrix @ vector`` is an O(n^2) Python loop: the potential is computed
  by FFT over the sectors instead.

Cache
-----
One HDF5 group per result, named by the SHA-256 of (radius, draft, depth, frequency grid,
mesh layout, rho, g, Capytaine version, cache format), with the key values as attributes
(checked on reading). File: the ``cache`` argument, else ``$FOWT_MDO_BEM_CACHE``, else
``~/.cache/fowt_mdo/bem_cache.h5``; ``cache=False`` disables it. An unreadable file is
reported by a logging warning and bypassed; it never stops a computation.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import time
from pathlib import Path

import numpy as np

from fowt_mdo.constants import RHO_WATER, G
from fowt_mdo.physics.hydrodynamics.bem_cache import default_cache_path, read_cache, write_cache
from fowt_mdo.physics.hydrodynamics.bem_mesh import (
    WATERLINE_FRACTION,
    WATERLINE_GROWTH,
    mesh_layout,
    panel_nodes,
)
from fowt_mdo.physics.hydrodynamics.hull import check_hull
from fowt_mdo.physics.waves import wavenumber

LOG = logging.getLogger(__name__)

#: Capytaine dof names in this project's order
DOF_NAMES = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
#: version of the cached data's layout and of the mesh builder (part of the cache key)
CACHE_FORMAT = "fowt_mdo-bem-2"
#: smallest k h accepted: Capytaine 3.0's Prony decomposition of the finite-depth Green
#: function refuses k h <= 0.1 and fails to converge for k h up to about 0.137 (measured)
MIN_KH = 0.15

#: seed of Capytaine's randomised Prony fit (see _seed_prony_decomposition)
PRONY_SEED = 20070601

_SOLVER_CALLS = {"n": 0}


def solver_calls() -> int:
    """Number of Capytaine solves (one per hull and frequency grid) since import."""
    return _SOLVER_CALLS["n"]


@functools.cache
def _capytaine():
    """Import Capytaine; a temporary NullHandler on the root logger stops its
    ``logging.basicConfig`` (Rich handler) from configuring the application's logging."""
    root = logging.getLogger()
    guard = logging.NullHandler()
    root.addHandler(guard)
    try:
        import capytaine
    finally:
        root.removeHandler(guard)
    return capytaine


@contextlib.contextmanager
def _quiet_capytaine():
    """Silence Capytaine's logging (mesh-quality, wavelength and depth advice) for a block."""
    logger = logging.getLogger("capytaine")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


def _wedge(profile, n_theta):
    """One azimuthal sector: the profile (points in the y = 0 half-plane x >= 0) swept by
    2 pi/n_theta about +z, quads ordered so that normals point out of the body."""
    cpt = _capytaine()
    c, s = np.cos(2.0 * np.pi / n_theta), np.sin(2.0 * np.pi / n_theta)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    p = np.asarray(profile, dtype=float)
    m = len(p)
    faces = np.array([(i, i + m, i + m + 1, i + 1) for i in range(m - 1)])
    return cpt.Mesh(vertices=np.concatenate([p, p @ rot.T]), faces=faces)


def build_body(*, radius, draft, resolution="fine"):
    """Capytaine floating body: axisymmetric hull mesh, interior lid at z = 0, six rigid dofs.

    Returns
    -------
    capytaine.FloatingBody
        hull ``mesh`` and ``lid_mesh`` both :class:`capytaine.RotationSymmetricMesh` with
        ``n_theta`` sectors; dofs about (0, 0, 0).
    """
    cpt = _capytaine()
    lay = mesh_layout(radius=radius, draft=draft, resolution=resolution)
    r_nodes, z_nodes = panel_nodes(radius=radius, draft=draft, layout=lay)
    profile = ([(x, 0.0, -draft) for x in r_nodes]
               + [(radius, 0.0, z) for z in z_nodes[1:]])
    with _quiet_capytaine():
        hull = cpt.RotationSymmetricMesh(_wedge(profile, lay["n_theta"]), n=lay["n_theta"],
                                         name="hull")
        lid = cpt.RotationSymmetricMesh(_wedge([(x, 0.0, 0.0) for x in r_nodes],
                                               lay["n_theta"]), n=lay["n_theta"], name="lid")
        dofs = cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0))
        return cpt.FloatingBody(mesh=hull, lid_mesh=lid, dofs=dofs, name="cylinder")


class _CirculantProduct:
    """Block-circulant matrix times vector by FFT over the block index.

    ``y_i = sum_j a_{(i-j) mod n} x_j`` is a circular convolution, so
    ``Y_k = fft(a)_k @ X_k`` with ``X = fft(x)`` over blocks: O(n m^2) instead of the
    O(n^2 m^2) Python loop of Capytaine 3.0's ``BlockCirculantMatrix.__matmul__``.
    """

    def __init__(self, matrix):
        self.matrix = matrix
        self.n = matrix.nb_blocks
        self.blocks_fft = np.fft.fft(np.asarray(matrix.blocks), axis=0)
        self.shape, self.dtype = matrix.shape, matrix.dtype

    def __matmul__(self, x):
        x = np.asarray(x)
        if x.ndim != 1:
            return self.matrix @ x
        x_fft = np.fft.fft(x.reshape(self.n, -1), axis=0)
        y_fft = np.einsum("kab,kb->ka", self.blocks_fft, x_fft)
        return np.fft.ifft(y_fft, axis=0).reshape(-1)


@functools.cache
def _engine_class():
    """Capytaine's default engine with an FFT product for the block-circulant S matrix."""
    _capytaine()
    from capytaine.bem.engines import DefaultMatrixEngine
    from capytaine.tools.block_circulant_matrices import BlockCirculantMatrix

    class CirculantEngine(DefaultMatrixEngine):
        """Same matrices and LU solver; ``S @ x`` (the potential) by FFT."""

        _product = None

        def build_matrices(self, mesh1, mesh2, **gf_params):
            s_matrix, k_matrix = super().build_matrices(mesh1, mesh2, **gf_params)
            if isinstance(s_matrix, BlockCirculantMatrix) and s_matrix.ndim == 2:
                if self._product is None or self._product.matrix is not s_matrix:
                    self._product = _CirculantProduct(s_matrix)
                s_matrix = self._product
            return s_matrix, k_matrix

    return CirculantEngine


def _seed_prony_decomposition(seed=PRONY_SEED):
    """Re-seed ``capytaine.tools.prony_decomposition.RNG`` (unseeded in Capytaine 3.0: the
    Prony fit's jittered points made identical solves differ by up to ~4e-7)."""
    _capytaine()
    from capytaine.tools import prony_decomposition

    prony_decomposition.RNG = np.random.default_rng(seed)


def _solve_one_frequency(solver, body, w, *, depth, rho, g):
    """Radiation (six dofs) and diffraction at one frequency, Capytaine's convention.

    Returns (A (6, 6), B (6, 6), X (6,) complex in exp(-i w t)); A[i, j] is the force in dof
    i due to motion in dof j.
    """
    cpt = _capytaine()
    from capytaine.bem.airy_waves import froude_krylov_force

    env = {"omega": float(w), "water_depth": float(depth), "rho": float(rho), "g": float(g)}
    a, b = np.zeros((6, 6)), np.zeros((6, 6))
    for j, dof in enumerate(DOF_NAMES):
        res = solver.solve(cpt.RadiationProblem(body=body, radiating_dof=dof, **env),
                           keep_details=False)
        a[:, j] = [res.added_mass[name] for name in DOF_NAMES]
        b[:, j] = [res.radiation_damping[name] for name in DOF_NAMES]
    problem = cpt.DiffractionProblem(body=body, wave_direction=0.0, **env)
    res = solver.solve(problem, keep_details=False)
    fk = froude_krylov_force(problem)
    x = np.array([res.forces[name] + fk[name] for name in DOF_NAMES], dtype=complex)
    return a, b, x


def run_capytaine(radius, draft, depth, omega, *, rho, g, resolution="fine"):
    """Solve the hull with Capytaine (no cache) and convert to this project's convention.

    Returns
    -------
    A, B : (n_w, 6, 6) ndarray
        added mass and radiation damping about (0, 0, 0).
    X : (n_w, 6) complex ndarray
        exciting force per unit wave amplitude, ``conj`` of Capytaine's (see module doc).
    """
    cpt = _capytaine()
    w = np.asarray(omega, dtype=float)
    lay = mesh_layout(radius=radius, draft=draft, resolution=resolution)
    body = build_body(radius=radius, draft=draft, resolution=resolution)
    _SOLVER_CALLS["n"] += 1
    _seed_prony_decomposition()
    a = np.zeros((w.size, 6, 6))
    b = np.zeros((w.size, 6, 6))
    x = np.zeros((w.size, 6), dtype=complex)
    start = time.perf_counter()
    with _quiet_capytaine():
        solver = cpt.BEMSolver(engine=_engine_class()())
        for i, wi in enumerate(w):
            a[i], b[i], x_cpt = _solve_one_frequency(solver, body, wi, depth=depth, rho=rho,
                                                     g=g)
            x[i] = np.conj(x_cpt)
    LOG.info("Capytaine: r=%g d=%g h=%g, %d hull + %d lid panels, %d frequencies in %.1f s",
             radius, draft, depth, lay["hull_panels"], lay["lid_panels"], w.size,
             time.perf_counter() - start)
    return a, b, x


def _check_frequencies(omega, depth, g):
    """Raise a ValueError for frequencies below Capytaine's finite-depth range (kh <= MIN_KH)."""
    kh = wavenumber(omega, depth, g) * depth
    if np.any(kh <= MIN_KH):
        low = float(np.asarray(omega)[np.argmin(kh)])
        raise ValueError(f"omega {low:g} rad/s is too low for the BEM backend at depth "
                         f"{depth:g} m: k h = {kh.min():.3g} <= {MIN_KH} (Capytaine's "
                         f"finite-depth Green function)")


def cache_key(radius, draft, depth, omega, *, rho, g, resolution) -> dict:
    """Everything the result depends on, as JSON-able values (floats as exact reprs)."""
    lay = mesh_layout(radius=radius, draft=draft, resolution=resolution)
    return {"radius": float(radius), "draft": float(draft), "depth": float(depth),
            "omega": [float(v) for v in np.asarray(omega, dtype=float)],
            "rho": float(rho), "g": float(g), "panel_size": lay["panel_size"],
            "n_theta": lay["n_theta"], "n_r": lay["n_r"], "n_z": lay["n_z"],
            "waterline_fraction": WATERLINE_FRACTION, "waterline_growth": WATERLINE_GROWTH,
            "capytaine_version": _capytaine().__version__, "format": CACHE_FORMAT}


def solve(radius, draft, depth, omega, *, rho=RHO_WATER, g=G, resolution="fine",
          cache=None):
    """Added mass, radiation damping and exciting force of a truncated vertical cylinder (BEM).

    Capytaine on an axisymmetric mesh with an interior lid (see the module docstring for the
    method, the presets and the exp(-i w t) -> exp(+i w t) conversion), cached in HDF5.

    Parameters
    ----------
    radius, draft, depth : float
        hull radius, draft and water depth [m].
    omega : array_like
        wave frequencies [rad/s], with ``k h > 0.15`` (the lower limit of Capytaine's
        finite-depth Green function: 0.034 rad/s at 200 m, 0.061 rad/s at 60 m).
    rho, g : float
        water density [kg/m^3] and gravity [m/s^2].
    resolution : {"coarse", "fine", "finer", "finest"} or float
        mesh preset, or target panel size [m].
    cache : path-like, None or False
        HDF5 cache file; None for :func:`.bem_cache.default_cache_path`, False for no cache.

    Returns
    -------
    A, B : (n_w, 6, 6) ndarray
        added mass [kg, kg m, kg m^2] and radiation damping [N s/m, N s, N m s] about the
        centre of the waterplane, dofs surge, sway, heave, roll, pitch, yaw.
    X : (n_w, 6) complex ndarray
        exciting force per unit wave amplitude [N/m, N m/m], waves toward +x, time
        dependence exp(+i w t), phase relative to the incident crest at x = 0.

    Raises
    ------
    ValueError
        invalid hull or frequencies (:func:`.hull.check_hull`), a frequency
        with ``k h <= 0.15``, or an unknown resolution.
    """
    w = check_hull(radius=radius, draft=draft, depth=depth, omega=omega)
    radius, draft, depth = float(radius), float(draft), float(depth)
    _check_frequencies(w, depth, g)
    if cache is False:
        return run_capytaine(radius, draft, depth, w, rho=rho, g=g, resolution=resolution)
    path = default_cache_path() if cache is None else Path(cache)
    key = cache_key(radius, draft, depth, w, rho=rho, g=g, resolution=resolution)
    hit = read_cache(path, key)
    if hit is not None:
        LOG.debug("BEM cache hit in %s for r=%g d=%g h=%g", path, radius, draft, depth)
        return hit
    a, b, x = run_capytaine(radius, draft, depth, w, rho=rho, g=g, resolution=resolution)
    write_cache(path, key, a, b, x)
    return a, b, x
