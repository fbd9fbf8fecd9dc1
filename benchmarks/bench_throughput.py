"""Batched throughput and peak memory of the full physics.

1. Designs per second: ``evaluate_designs`` on random designs of each class across the
   thesis's design space (radius 4-22 m, volume 2000-15000 m^3, class pretension ranges),
   both sea states (each design evaluated at Hs 6 and 10 m, so a "design" here is two rows),
   in one process and with ``workers=2`` (two processes, :mod:`fowt_mdo.study.workers`); median
   of ``--repeats`` runs after a warm-up, both measured in the same run.
2. Peak memory of a 10 000-design sweep: the thesis grid of the TLP at 200 m, Hs 6 and
   10 m (2 x 5439 = 10 878 rows) through ``evaluate_designs`` in a fresh process; peak
   resident set size from ``getrusage``.

Usage: ``python benchmarks/bench_throughput.py [--designs 1000] [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np
import pandas as pd

RANGES_T = {"tlp": (50.0, 1000.0), "slack": (30.0, 150.0), "taut": (300.0, 1400.0)}
ANGLE = {"tlp": 90.0, "slack": 45.0, "taut": 45.0}

SWEEP_CHILD = r"""
import json, resource, time
import pandas as pd
from fowt_mdo.study.evaluate import evaluate_designs
from fowt_mdo.study.grid import thesis_grid
rows = pd.concat([thesis_grid("tlp", water_depth=200.0, hs=hs) for hs in (6.0, 10.0)])
t = time.perf_counter()
out = evaluate_designs(rows)
print(json.dumps({"rows": len(rows), "seconds": time.perf_counter() - t,
                  "acceptable": int(out.acceptable.sum()),
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def random_designs(kind: str, n: int, seed: int = 0) -> pd.DataFrame:
    """n random designs of one class, each at Hs 6 and 10 m (2 n rows)."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(4.0, 22.0, n)
    area = np.pi * r**2
    vol = rng.uniform(np.maximum(2000.0, 2 * area), np.minimum(15000.0, 50 * area))
    base = pd.DataFrame({"radius_m": r, "draft_m": vol / area, "water_depth_m": 200.0,
                         "mooring": kind, "line_tension_t": rng.uniform(*RANGES_T[kind], n),
                         "line_angle_deg": ANGLE[kind]})
    return pd.concat([base.assign(hs_m=hs) for hs in (6.0, 10.0)], ignore_index=True)


def throughput(n: int, repeats: int, workers: int) -> dict:
    """Designs per second of each class with ``workers`` processes (median of ``repeats``)."""
    from fowt_mdo.study.evaluate import evaluate_designs

    out = {}
    for kind in ("tlp", "slack", "taut"):
        rows = random_designs(kind, n)
        evaluate_designs(rows, workers=workers)  # warm-up: imports, set-up problems, pool
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            evaluate_designs(rows, workers=workers)
            times.append(time.perf_counter() - t)
        out[kind] = n / statistics.median(times)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-sweep", action="store_true", help="skip the memory measurement")
    args = parser.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.1f}; {args.designs} designs per class, "
          f"both sea states, medians of {args.repeats}")
    rates = {w: throughput(args.designs, args.repeats, w) for w in (1, 2)}
    for kind in rates[1]:
        one, two = rates[1][kind], rates[2][kind]
        print(f"  {kind:<6} one process {one:6.0f} designs/s ({2 * one:.0f} rows/s); "
              f"workers=2 {two:6.0f} designs/s ({2 * two:.0f} rows/s), {two / one:.2f}x")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")
    if not args.no_sweep:
        proc = subprocess.run([sys.executable, "-c", SWEEP_CHILD], capture_output=True,
                              text=True, check=True)
        res = json.loads(proc.stdout.strip().splitlines()[-1])
        print(f"TLP 200 m sweep, Hs 6 and 10 m: {res['rows']} rows in {res['seconds']:.0f} s, "
              f"{res['acceptable']} acceptable, peak RSS {res['peak_rss_mb']:.0f} MB")


if __name__ == "__main__":
    main()
