"""Regenerate the Capytaine reference data of the analytic hydrodynamics backend.

For each reference hull, solve with the BEM backend (:mod:`fowt_mdo.physics.hydrodynamics.bem`)
at successively refined meshes (each refinement halves the panel area), measure how much
each refinement changes the results, and store the finest level as
``tests/data/capytaine_reference_<name>.csv`` with the measured changes in a ``#`` header.
A summary goes to ``tests/data/capytaine_reference_README.md``.

Change metric, per coefficient c (A11, A15, A33, A55, B11, B15, B33, B55, X1, X3, X5)::

    max_w |c_coarse(w) - c_fine(w)| / max_w |c_fine(w)|

(the complex difference for X, so phase errors count), i.e. the change relative to the
coefficient's scale over the band, which stays meaningful where a coefficient crosses zero.

Usage::

    python benchmarks/make_capytaine_reference.py              # all hulls, ~30 min, 2 cores
    python benchmarks/make_capytaine_reference.py --hulls spar --levels coarse fine

Read the CSVs with ``pandas.read_csv(path, comment="#")``.
"""

from __future__ import annotations

import argparse
import itertools
import logging
import time
from pathlib import Path

import numpy as np

from fowt_mdo.constants import RHO_WATER, G
from fowt_mdo.physics.hydrodynamics import bem, bem_mesh

LOG = logging.getLogger("make_capytaine_reference")

#: reference hulls: name -> (radius, draft, depth) [m]
HULLS = {
    "barge": (22.0, 4.0, 200.0),
    "example": (10.0, 29.125, 200.0),
    "spar": (4.5, 50.0, 200.0),
    "depth60": (10.0, 20.0, 60.0),
}
#: frequency grid [rad/s]
OMEGA = np.linspace(0.1, 2.0, 20)
#: mesh levels, coarse to fine; the last one is stored ("finest" doubles the run time again)
LEVELS = ("fine", "finer")
#: (name, dof i, dof j) of the stored matrix entries, 0-based dofs
MATRIX_ENTRIES = (("11", 0, 0), ("15", 0, 4), ("33", 2, 2), ("55", 4, 4))
FORCE_ENTRIES = (("1", 0), ("3", 2), ("5", 4))
COLUMNS = (["radius", "draft", "depth", "omega"]
           + [f"A{n}" for n, _, _ in MATRIX_ENTRIES] + [f"B{n}" for n, _, _ in MATRIX_ENTRIES]
           + [f"X{n}_{part}" for n, _ in FORCE_ENTRIES for part in ("re", "im")])
DATA_DIR = Path(__file__).resolve().parents[1] / "tests" / "data"


def coefficients(a, b, x) -> dict:
    """The stored coefficients of one solution, name -> (n_w,) array (X complex)."""
    out = {f"A{n}": a[:, i, j] for n, i, j in MATRIX_ENTRIES}
    out.update({f"B{n}": b[:, i, j] for n, i, j in MATRIX_ENTRIES})
    out.update({f"X{n}": x[:, i] for n, i in FORCE_ENTRIES})
    return out


def refinement_change(coarse: dict, fine: dict) -> dict:
    """Per-coefficient change ``max|c_coarse - c_fine| / max|c_fine|`` (see module doc)."""
    return {k: float(np.max(np.abs(coarse[k] - fine[k])) / np.max(np.abs(fine[k])))
            for k in fine}


def solve_levels(radius, draft, depth, levels, omega):
    """Solve one hull at each mesh level; return a list of (level, layout, coeffs, seconds)."""
    runs = []
    for level in levels:
        layout = bem_mesh.mesh_layout(radius=radius, draft=draft, resolution=level)
        start = time.perf_counter()
        a, b, x = bem.solve(radius, draft, depth, omega, rho=RHO_WATER, g=G,
                            resolution=level, cache=False)
        seconds = time.perf_counter() - start
        LOG.info("  %-7s %6d hull + %6d lid panels: %7.1f s (%.2f s/frequency)", level,
                 layout["hull_panels"], layout["lid_panels"], seconds, seconds / omega.size)
        runs.append((level, layout, coefficients(a, b, x), seconds))
    return runs


def write_csv(path, radius, draft, depth, omega, runs, changes):
    """CSV of the finest run, with a ``#`` header giving mesh, lid, version and changes."""
    level, layout, coeffs, seconds = runs[-1]
    header = [
        (f"Capytaine {bem._capytaine().__version__} reference, fowt_mdo bem backend "
         "(benchmarks/make_capytaine_reference.py)"),
        f"hull r={radius:g} m d={draft:g} m, depth {depth:g} m; rho={RHO_WATER:g} g={G:g}",
        (f"mesh '{level}': {layout['hull_panels']} hull panels (n_theta={layout['n_theta']}, "
         f"n_r={layout['n_r']}, n_z={layout['n_z']}), interior lid at z=0 with "
         f"{layout['lid_panels']} panels; run time {seconds:.0f} s"),
        ("conventions: z up, rotation centre (0,0,0), waves toward +x, exp(+i w t), phase "
         "relative to the incident crest at x=0 (X = conj of Capytaine's)"),
        "change per refinement = max_w|c_coarse - c_fine| / max_w|c_fine|, in %:",
    ]
    for ((coarse_level, *_), (fine_level, *_)), change in zip(itertools.pairwise(runs),
                                                                   changes):
        text = " ".join(f"{k}={100 * v:.2f}" for k, v in change.items())
        header.append(f"  {coarse_level}->{fine_level}: {text}")
    rows = [np.full(omega.size, radius), np.full(omega.size, draft), np.full(omega.size, depth),
            omega]
    rows += [coeffs[c] for c in COLUMNS[4:12]]
    for n, _ in FORCE_ENTRIES:
        rows += [coeffs[f"X{n}"].real, coeffs[f"X{n}"].imag]
    table = np.column_stack(rows)
    np.savetxt(path, table, delimiter=",", fmt="%.10e", comments="",
               header="\n".join("# " + line for line in header) + "\n" + ",".join(COLUMNS))


def readme_section(name, radius, draft, depth, runs, changes) -> str:
    """Markdown lines summarising one hull."""
    lines = [f"### {name}: r = {radius:g} m, d = {draft:g} m, depth = {depth:g} m", "",
             "| mesh | hull panels | lid panels | n_theta, n_r, n_z | run time [s] | s/frequency |",
             "|---|---|---|---|---|---|"]
    for level, lay, _, seconds in runs:
        lines.append(f"| {level} | {lay['hull_panels']} | {lay['lid_panels']} | "
                     f"{lay['n_theta']}, {lay['n_r']}, {lay['n_z']} | {seconds:.0f} | "
                     f"{seconds / OMEGA.size:.2f} |")
    keys = list(changes[0]) if changes else []
    lines += ["", "| refinement | " + " | ".join(keys) + " | max |",
              "|---" * (len(keys) + 2) + "|"]
    for ((c_level, *_), (f_level, *_)), change in zip(itertools.pairwise(runs), changes):
        values = " | ".join(f"{100 * change[k]:.2f}" for k in keys)
        lines.append(f"| {c_level} -> {f_level} | {values} | {100 * max(change.values()):.2f} |")
    return "\n".join(lines) + "\n"


def readme_text(sections, total_seconds) -> str:
    """The companion README: method, conventions, columns, then one section per hull."""
    cpt_version = bem._capytaine().__version__
    intro = f"""# Capytaine reference data for the analytic hydrodynamics backend

Generated by `benchmarks/make_capytaine_reference.py` with Capytaine {cpt_version}
(fowt_mdo BEM backend `fowt_mdo.physics.hydrodynamics.bem`), total run time {total_seconds / 60:.0f} min
on 2 cores.

- Truncated vertical cylinder, flat bottom at z = -d, finite water depth, rho = {RHO_WATER:g}
  kg/m^3, g = {G:g} m/s^2; frequencies {OMEGA.size} points, np.linspace(0.1, 2.0, 20) rad/s.
- Axisymmetric mesh (`capytaine.RotationSymmetricMesh`, one wedge repeated n_theta times),
  panels of target size dx (uniform on the bottom, refined toward the waterline on the
  side wall, n_theta = max(2 pi r, 100 m)/dx); **interior lid** (`lid_mesh`) on the
  interior free surface z = 0 with the same symmetry, against irregular frequencies.
- Six rigid-body dofs about (0, 0, 0) (centre of the waterplane), waves toward +x.
- Conventions: z up, time dependence exp(+i w t), phase relative to the incident crest at
  x = 0: X = conj(Capytaine's Froude-Krylov + diffraction force), A and B as Capytaine's.
- Columns (SI): radius, draft, depth, omega, A11, A15, A33, A55, B11, B15, B33, B55
  (kg, kg m, kg m^2; N s/m, N s, N m s), X1_re, X1_im, X3_re, X3_im, X5_re, X5_im
  (N/m, N m/m per unit wave amplitude). Read with `pandas.read_csv(path, comment="#")`.
- Stored values: the last (finest) mesh level run. Each refinement halves the panel area
  (dx -> dx/sqrt 2, n_theta -> ~sqrt 2 n_theta). Change per refinement, per coefficient c:
  `max_w |c_coarse - c_fine| / max_w |c_fine|` in %, complex difference for X.
  The changes shrink slowly (roughly first order in dx), so the stored values may still
  differ from the converged solution by about as much as the last change again, or more
  where refinement directions pull opposite ways. Measured separately on the spar
  (0.5 and 0.9 rad/s, dx = 0.77 m, 40 sectors): doubling the sectors changed A11 by -1.5 %
  and B11 by -2 % (surge/pitch error ~1.25/n_theta, hence the 100 m floor on
  n_theta dx), doubling the side-wall panels changed A33 by -1.9 % and doubling the
  radial panels changed A33 by +0.7 %; spar heave is the least certain coefficient.

"""
    return intro + "\n".join(sections)


def reference_arguments(argv, description, hulls, levels):
    """Parsed ``--hulls --levels --out-dir`` of a reference-generating script (this one and
    ``make_wall_reference.py``), logging set up and the output folder made."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--hulls", nargs="+", default=list(hulls), choices=list(hulls))
    parser.add_argument("--levels", nargs="+", default=list(levels))
    parser.add_argument("--out-dir", type=Path, default=DATA_DIR)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    args.out_dir.mkdir(parents=True, exist_ok=True)
    return args


def main(argv=None):
    """Command-line entry point; see the module docstring."""
    args = reference_arguments(argv, __doc__.splitlines()[0], HULLS, LEVELS)
    sections, start = [], time.perf_counter()
    for name in args.hulls:
        radius, draft, depth = HULLS[name]
        LOG.info("%s: r=%g d=%g h=%g", name, radius, draft, depth)
        runs = solve_levels(radius, draft, depth, args.levels, OMEGA)
        changes = [refinement_change(c[2], f[2]) for c, f in itertools.pairwise(runs)]
        write_csv(args.out_dir / f"capytaine_reference_{name}.csv", radius, draft, depth,
                  OMEGA, runs, changes)
        sections.append(readme_section(name, radius, draft, depth, runs, changes))
        LOG.info("summary:\n%s", sections[-1])
    if set(args.hulls) == set(HULLS):
        readme = readme_text(sections, time.perf_counter() - start)
        (args.out_dir / "capytaine_reference_README.md").write_text(readme)
    else:
        LOG.info("subset of hulls: README not rewritten")


if __name__ == "__main__":
    main()
