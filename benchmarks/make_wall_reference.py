"""Capytaine reference of the free-surface elevation next to the upwave wall of a cylinder.

For each reference hull, solve with Capytaine (the project's BEM mesh and solver set-up,
:mod:`fowt_mdo.physics.hydrodynamics.bem`) the diffraction problem (waves toward +x) and
the surge, heave and pitch radiation problems at successively refined meshes, evaluate
the free-surface elevation at points just off the upwave wall (``x = -ratio a``, ``y = 0``,
``z = 0``; the waterline itself is singular for constant panels), and store the finest
level as ``tests/data/wall_reference_<name>.csv`` with the measured changes per
refinement in a ``#`` header. The analytic counterpart is
:func:`fowt_mdo.physics.hydrodynamics.wall.wall_elevation_reference`.

Conventions of the stored values (this project's: ``Re[. exp(+i w t)]``, phase of the
incident crest at x = 0):

- ``eta_wave``: total elevation per unit incident amplitude, Capytaine's scattered
  elevation plus its Airy incident wave, conjugated (Capytaine uses ``exp(-i w t)``);
- ``eta_surge``, ``eta_heave``, ``eta_pitch``: radiated elevation per unit displacement
  (Capytaine's radiation problems are per unit displacement, velocity ``-i w xi``),
  conjugated; pitch about +y through (0, 0, 0).

Change metric per refinement, per quantity: ``max_w |q_coarse - q_fine|`` (absolute, the
elevations are of order one; radiated ones per metre or radian of motion).

Usage::

    python benchmarks/make_wall_reference.py                  # all hulls, ~15 min, 2 cores
    python benchmarks/make_wall_reference.py --hulls barge --levels coarse fine
"""

from __future__ import annotations

import itertools
import logging
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from make_capytaine_reference import reference_arguments  # noqa: E402

from fowt_mdo.constants import RHO_WATER, G
from fowt_mdo.physics.hydrodynamics import bem, bem_mesh

LOG = logging.getLogger("make_wall_reference")

#: reference hulls: name -> (radius, draft, depth) [m]
HULLS = {
    "barge": (22.0, 4.0, 200.0),
    "example": (10.0, 29.125, 200.0),
    "depth60": (10.0, 20.0, 60.0),
}
OMEGA = np.array([0.3, 0.5, 0.7, 0.9, 1.1, 1.3, 1.5])
#: evaluation radii as multiples of the hull radius (theta = pi, z = 0)
RATIOS = (1.02, 1.05)
LEVELS = ("coarse", "fine", "finer")
QUANTITIES = ("wave", "surge", "heave", "pitch")
COLUMNS = (["omega", "ratio"] + [f"eta_{q}_{part}" for q in QUANTITIES for part in ("re", "im")])


def elevations(radius, draft, depth, omega, level):
    """(n_w, n_ratio, 4) complex elevations of one mesh level, this project's convention."""
    cpt = bem._capytaine()
    from capytaine.bem.airy_waves import airy_waves_free_surface_elevation

    body = bem.build_body(radius=radius, draft=draft, resolution=level)
    points = np.array([[-ratio * radius, 0.0] for ratio in RATIOS])
    bem._seed_prony_decomposition()
    out = np.zeros((omega.size, len(RATIOS), len(QUANTITIES)), complex)
    with bem._quiet_capytaine():
        solver = cpt.BEMSolver(engine=bem._engine_class()())
        for i, w in enumerate(omega):
            env = {"omega": float(w), "water_depth": float(depth), "rho": RHO_WATER, "g": G}
            problem = cpt.DiffractionProblem(body=body, wave_direction=0.0, **env)
            result = solver.solve(problem, keep_details=True)
            total = (solver.compute_free_surface_elevation(points, result)
                     + airy_waves_free_surface_elevation(points, problem))
            out[i, :, 0] = np.conj(total)
            for j, dof in enumerate(("Surge", "Heave", "Pitch"), start=1):
                result = solver.solve(cpt.RadiationProblem(body=body, radiating_dof=dof, **env),
                                      keep_details=True)
                out[i, :, j] = np.conj(solver.compute_free_surface_elevation(points, result))
    return out


def write_csv(path, radius, draft, depth, runs, changes):
    """CSV of the finest run with a ``#`` header (mesh, version, changes per refinement)."""
    level, layout, values, seconds = runs[-1]
    header = [
        (f"Capytaine {bem._capytaine().__version__} wall-elevation reference, fowt_mdo bem "
         "mesh (benchmarks/make_wall_reference.py)"),
        f"hull r={radius:g} m d={draft:g} m, depth {depth:g} m; rho={RHO_WATER:g} g={G:g}",
        (f"mesh '{level}': {layout['hull_panels']} hull panels (n_theta={layout['n_theta']}, "
         f"n_r={layout['n_r']}, n_z={layout['n_z']}), interior lid with "
         f"{layout['lid_panels']} panels; run time {seconds:.0f} s"),
        ("points x=-ratio*r, y=0, z=0; exp(+i w t), crest at x=0; eta_wave total per unit "
         "incident amplitude, eta_<dof> radiated per unit displacement (pitch about +y)"),
        "change per refinement = max_w |q_coarse - q_fine| (absolute), per ratio:",
    ]
    for ((c_level, *_), (f_level, *_)), change in zip(itertools.pairwise(runs), changes):
        for k, ratio in enumerate(RATIOS):
            text = " ".join(f"{q}={change[k, j]:.4f}" for j, q in enumerate(QUANTITIES))
            header.append(f"  {c_level}->{f_level} ratio {ratio:g}: {text}")
    rows = []
    for i, w in enumerate(OMEGA):
        for k, ratio in enumerate(RATIOS):
            rows.append([w, ratio] + [part for q in values[i, k] for part in (q.real, q.imag)])
    np.savetxt(path, np.array(rows), delimiter=",", fmt="%.10e", comments="",
               header="\n".join("# " + line for line in header) + "\n" + ",".join(COLUMNS))


def main(argv=None):
    """Command-line entry point; see the module docstring."""
    args = reference_arguments(argv, __doc__.splitlines()[0], HULLS, LEVELS)
    for name in args.hulls:
        radius, draft, depth = HULLS[name]
        runs = []
        for level in args.levels:
            layout = bem_mesh.mesh_layout(radius=radius, draft=draft, resolution=level)
            start = time.perf_counter()
            values = elevations(radius, draft, depth, OMEGA, level)
            seconds = time.perf_counter() - start
            LOG.info("%s %-7s %6d + %6d panels: %6.1f s", name, level, layout["hull_panels"],
                     layout["lid_panels"], seconds)
            runs.append((level, layout, values, seconds))
        changes = [np.max(np.abs(c[2] - f[2]), axis=0) for c, f in itertools.pairwise(runs)]
        for (c, f), change in zip(itertools.pairwise(runs), changes):
            LOG.info("%s %s->%s max change per ratio and quantity:\n%s", name, c[0], f[0],
                     np.array2string(change, precision=4))
        write_csv(args.out_dir / f"wall_reference_{name}.csv", radius, draft, depth, runs,
                  changes)


if __name__ == "__main__":
    main()
