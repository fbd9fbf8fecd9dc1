"""Timing of the wall elevation against ``batch_coefficients`` in the same run.

What: 1000 random hulls (radius 4-25 m, draft 3-40 m, depth 60 or 200 m, seed 0) at
``omega = linspace(0.05, 4, 80)``; medians of ``--repeat`` runs of both calls, alternated so
that the load of the shared machine affects both alike. Why: the product budget is a wall
elevation of at most ~1/3 of ``batch_coefficients`` (benchmarks/results_wall.md).
``--model``: as the model calls them, on the resolved physics' 60-point base grid
(``constants.resolved_base_omega``) with the wall at its 29 band nodes (``n_nodes="band"``).
Usage: ``python benchmarks/bench_wall.py [--n 1000] [--repeat 5] [--n-nodes 27] [--model]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fowt_mdo.constants import resolved_base_omega
from fowt_mdo.physics.hydrodynamics import batch_coefficients, batch_wall_elevation


def hulls(n, seed=0):
    rng = np.random.default_rng(seed)
    return (rng.uniform(4.0, 25.0, n), rng.uniform(3.0, 40.0, n),
            rng.choice([60.0, 200.0], n))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--n-nodes", type=int, default=None,
                        help="frequencies solved before interpolation (default: all)")
    parser.add_argument("--model", action="store_true",
                        help="the model's grids: 60-point base, wall at the band nodes")
    args = parser.parse_args()
    opts = {} if args.n_nodes is None else {"n_nodes": args.n_nodes}
    r, d, h = hulls(args.n)
    omega = np.linspace(0.05, 4.0, 80)
    if args.model:
        omega, opts = resolved_base_omega(), {"n_nodes": "band"}
    batch_coefficients(r[:10], d[:10], h[:10], omega)            # compile / warm
    batch_wall_elevation(r[:10], d[:10], h[:10], omega, **opts)
    times = {"batch_coefficients": [], "batch_wall_elevation": []}
    for _ in range(args.repeat):
        for name, fn, kw in (("batch_coefficients", batch_coefficients, {}),
                             ("batch_wall_elevation", batch_wall_elevation, opts)):
            t0 = time.perf_counter()
            fn(r, d, h, omega, **kw)
            times[name].append(time.perf_counter() - t0)
    med = {k: float(np.median(v)) for k, v in times.items()}
    for k, v in times.items():
        print(f"{k:22s} median {med[k]:.3f} s  runs {np.round(v, 3).tolist()}")
    print(f"ratio wall / coefficients: {med['batch_wall_elevation'] / med['batch_coefficients']:.3f}")


if __name__ == "__main__":
    main()
