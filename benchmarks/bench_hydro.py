"""Time the two hydrodynamics backends on the worked example hull, and compare their numbers.

Hull r = 10 m, d = 29.125 m, h = 200 m; 200 frequencies evenly spaced over 0.1-2.0 rad/s.

- analytic (:mod:`fowt_mdo.physics.hydrodynamics.analytic_batch`, a batch of one hull):
  median wall and CPU time of
  ``--runs`` solves (after one warm-up call, which fills the hull-independent caches);
- bem (:mod:`fowt_mdo.physics.hydrodynamics.bem`, Capytaine, axisymmetric mesh with lid): one solve
  with the cache disabled, timed once (it takes minutes at the default ``"fine"`` mesh).

Prints both times, their ratio, the BEM time per frequency, and the largest difference of
each coefficient normalised by its largest BEM value over the band.

Usage: ``python benchmarks/bench_hydro.py [--runs 21] [--resolution fine] [--no-bem]``.
The machine's load matters: the CPU time of the analytic solve is reported next to its wall
time, since on a shared machine the wall time overstates the cost.

``--batch``: hulls per second of :func:`fowt_mdo.physics.hydrodynamics.batch_coefficients` for batches of 1, 10,
100 and 1000 random hulls (radius 4-22 m, draft 2-50 m, depth 60 or 200 m) on the model's
80-frequency grid, before (the hulls one by one, as ``batch_coefficients`` did) and after,
medians of ``--repeats`` fresh batches; then the designs per second of
:func:`fowt_mdo.study.evaluate.evaluate_designs` on ``--designs`` random TLP designs (default
frequency grid), before and after. Usage: ``python benchmarks/bench_hydro.py --batch
[--repeats 3] [--designs 500] [--sizes 1 10 100 1000]``.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import statistics
import time
from unittest import mock

import numpy as np
import pandas as pd

from fowt_mdo.constants import RHO_WATER, G, default_omega
from fowt_mdo.physics.hydrodynamics import batch_coefficients, cylinder_coefficients

logger = logging.getLogger(__name__)

HULL = dict(radius=10.0, draft=29.125, depth=200.0)
OMEGA = np.linspace(0.1, 2.0, 200)
COEFFICIENTS = {"A11": (0, 0), "A33": (2, 2), "A55": (4, 4), "A15": (0, 4), "B11": (0, 0),
                "B33": (2, 2), "B55": (4, 4), "B15": (0, 4), "|X1|": 0, "|X3|": 2, "|X5|": 4}


def time_analytic(runs):
    """Median wall and CPU seconds of one 200-frequency analytic solve, and its result."""
    result = cylinder_coefficients(**HULL, omega=OMEGA, backend="analytic")
    wall, cpu = [], []
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        result = cylinder_coefficients(**HULL, omega=OMEGA, backend="analytic")
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu), result


def time_bem(resolution):
    """Wall seconds of one uncached BEM solve over the same grid, and its result."""
    t0 = time.perf_counter()
    result = cylinder_coefficients(**HULL, omega=OMEGA, backend="bem", resolution=resolution,
                                   cache=False, rho=RHO_WATER, g=G)
    return time.perf_counter() - t0, result


def differences(ana, ref):
    """``max_w |analytic - bem| / max_w |bem|`` per coefficient, and the frequency of the max."""
    out = {}
    for name, idx in COEFFICIENTS.items():
        if name.startswith("|X"):
            a, b = np.abs(ana.excitation_force[:, idx]), np.abs(ref.excitation_force[:, idx])
        else:
            mat = "added_mass" if name[0] == "A" else "radiation_damping"
            a = getattr(ana, mat)[(slice(None),) + idx]
            b = getattr(ref, mat)[(slice(None),) + idx]
        err = np.abs(a - b) / np.abs(b).max()
        out[name] = (float(err.max()), float(OMEGA[err.argmax()]))
    return out


def per_hull_coefficients(radius, draft, depth, omega, **options):
    """``batch_coefficients`` before the batched solver: the unique hulls one by one."""
    r, d, h = (np.ravel(v) for v in np.broadcast_arrays(radius, draft, depth))
    hulls, inverse = np.unique(np.stack([r, d, h], axis=1), axis=0, return_inverse=True)
    out = [np.full((len(hulls), len(omega), 6, 6), np.nan), np.full((len(hulls), len(omega), 6, 6), np.nan),
           np.full((len(hulls), len(omega), 6), np.nan + 0j)]
    for i, hull in enumerate(hulls):
        try:
            c = cylinder_coefficients(*hull, omega, **options)
        except ValueError:
            continue
        out[0][i], out[1][i], out[2][i] = c.added_mass, c.radiation_damping, c.excitation_force
    return tuple(m[np.ravel(inverse)] for m in out)


def random_hulls(n, rng):
    """Radius 4-22 m, draft 2-50 m, depth 60 or 200 m."""
    return rng.uniform(4.0, 22.0, n), rng.uniform(2.0, 50.0, n), rng.choice([60.0, 200.0], n)


def _timed(fn, *args):
    t0, c0 = time.perf_counter(), time.process_time()
    fn(*args)
    return time.perf_counter() - t0, time.process_time() - c0


def time_batches(sizes, repeats, seed=0):
    """Median wall and CPU seconds per batch, before and after, for every batch size."""
    rng = np.random.default_rng(seed)
    omega = default_omega()
    batch_coefficients(*random_hulls(2, rng), omega)           # warm the caches
    rows = []
    for n in sizes:
        runs = {"before": [], "after": []}
        for _ in range(repeats):
            hulls = random_hulls(n, rng)
            runs["before"].append(_timed(per_hull_coefficients, *hulls, omega))
            runs["after"].append(_timed(batch_coefficients, *hulls, omega))
        rows.append((n, {k: tuple(statistics.median(t[i] for t in v) for i in (0, 1))
                         for k, v in runs.items()}))
    return rows


def random_tlp_designs(n, seed=0):
    """``evaluate_designs`` input: TLP, radius 4-22 m, draft 2-50 m, depth 60/200 m."""
    rng = np.random.default_rng(seed)
    r, d, h = random_hulls(n, rng)
    return pd.DataFrame(dict(radius_m=r, draft_m=d, water_depth_m=h, mooring="tlp",
                             line_tension_t=rng.uniform(100.0, 1400.0, n), line_angle_deg=90.0,
                             hs_m=6.0))


def time_evaluate(n_designs, repeats, baseline):
    """Median wall and CPU seconds of ``evaluate_designs`` on random TLP designs; ``baseline``
    swaps the batched hydrodynamics for the one-by-one loop."""
    from fowt_mdo.study.evaluate import evaluate_designs

    designs = random_tlp_designs(n_designs)
    patch = mock.patch("fowt_mdo.components.hydrodynamics.batch_coefficients",
                       per_hull_coefficients) if baseline else contextlib.nullcontext()
    with patch:
        evaluate_designs(designs.iloc[:5])
        times = [_timed(evaluate_designs, designs) for _ in range(repeats)]
    return statistics.median(t[0] for t in times), statistics.median(t[1] for t in times)


def report_batch(args):
    logger.info("batch_coefficients, analytic, %d frequencies %g-%g rad/s; medians of %d batches",
                default_omega().size, default_omega()[0], default_omega()[-1], args.repeats)
    logger.info("%6s | %22s | %22s | %8s", "hulls", "before: hulls/s (CPU)", "after: hulls/s (CPU)",
                "speed-up")
    for n, t in time_batches(args.sizes, args.repeats):
        (wb, cb), (wa, ca) = t["before"], t["after"]
        logger.info("%6d | %10.0f (%9.0f) | %10.0f (%9.0f) | %5.1f (%.1f CPU)", n, n / wb, n / cb,
                    n / wa, n / ca, wb / wa, cb / ca)
    if args.designs:
        for label, baseline in (("before", True), ("after", False)):
            wall, cpu = time_evaluate(args.designs, args.repeats, baseline)
            logger.info("evaluate_designs, %d random TLP designs, %s: %.1f designs/s "
                        "(%.1f per CPU second)", args.designs, label, args.designs / wall,
                        args.designs / cpu)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=21)
    parser.add_argument("--resolution", default="fine", help="BEM mesh preset or panel size [m]")
    parser.add_argument("--no-bem", action="store_true", help="time the analytic backend only")
    parser.add_argument("--save", help="write both results to this .npz file")
    parser.add_argument("--batch", action="store_true", help="time the batched analytic solver")
    parser.add_argument("--repeats", type=int, default=3, help="batches per size (--batch)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 10, 100, 1000])
    parser.add_argument("--designs", type=int, default=500,
                        help="random TLP designs for evaluate_designs (--batch; 0: skip)")
    args = parser.parse_args(argv)
    if args.batch:
        logging.basicConfig(level=logging.INFO, format="%(message)s")
        report_batch(args)
        return

    wall, cpu, ana = time_analytic(args.runs)
    print(f"hull r={HULL['radius']} m d={HULL['draft']} m h={HULL['depth']} m, "
          f"{OMEGA.size} frequencies {OMEGA[0]:g}-{OMEGA[-1]:g} rad/s")
    print(f"analytic: median of {args.runs}: wall {wall * 1e3:.1f} ms, CPU {cpu * 1e3:.1f} ms "
          f"({wall / OMEGA.size * 1e6:.0f} us per frequency)")
    if args.no_bem:
        return
    bem_s, ref = time_bem(args.resolution)
    print(f"bem ({args.resolution}): {bem_s:.1f} s ({bem_s / OMEGA.size:.3f} s per frequency)")
    print(f"ratio bem / analytic: {bem_s / wall:.0f} (wall), {bem_s / cpu:.0f} (analytic CPU)")
    diff = differences(ana, ref)
    print("max |analytic - bem| / max |bem| over the band (at omega [rad/s]):")
    for name, (err, at) in diff.items():
        print(f"  {name:<5} {err:6.2%}  ({at:.3f})")
    if args.save:
        np.savez(args.save, omega=OMEGA, **{f"{k}_{n}": getattr(r, n) for k, r in
                                            (("analytic", ana), ("bem", ref))
                                            for n in ("added_mass", "radiation_damping",
                                                      "excitation_force")})


if __name__ == "__main__":
    main()
