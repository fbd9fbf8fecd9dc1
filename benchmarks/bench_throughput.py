"""Batched throughput and peak memory of the full physics.

1. Designs per second: ``evaluate_designs`` on random designs of each class across the
   thesis's design space (radius 4-22 m, volume 2000-15000 m^3, class pretension ranges),
   both sea states (each design evaluated at Hs 6 and 10 m, so a "design" here is two rows),
   in one process and with ``workers=2`` (two processes, :mod:`fowt_mdo.study.workers`), for
   the best-estimate and the thesis's physics alternated in the same run; median of
   ``--repeats`` runs after a warm-up.
2. Peak memory of a 10 000-design sweep: the thesis grid of the TLP at 200 m, Hs 6 and
   10 m (2 x 5439 = 10 878 rows) through ``evaluate_designs`` in a fresh process; peak
   resident set size from ``getrusage``.

Usage: ``python benchmarks/bench_throughput.py [--designs 1000] [--repeats 3] [--workers 1,2]
[--physics best,thesis] [--opt wall_wave=incident]``.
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


def throughput(n: int, repeats: int, workers: int, variants: dict) -> dict:
    """Designs per second of each class and model variant with ``workers`` processes:
    median of ``repeats`` runs, the variants alternated within each repeat so that they
    share the machine's noise. ``variants``: name -> options of ``evaluate_designs``."""
    from fowt_mdo.study.evaluate import evaluate_designs

    out = {name: {} for name in variants}
    for kind in ("tlp", "slack", "taut"):
        rows = random_designs(kind, n)
        times = {name: [] for name in variants}
        for opts in variants.values():
            evaluate_designs(rows, workers=workers, **opts)  # warm-up: set-up problems, pool
        for _ in range(repeats):
            for name, opts in variants.items():
                t = time.perf_counter()
                evaluate_designs(rows, workers=workers, **opts)
                times[name].append(time.perf_counter() - t)
        for name in variants:
            out[name][kind] = n / statistics.median(times[name])
    return out


def option_pair(text):
    """``key=value`` of a command line into (key, float or str)."""
    key, _, value = text.partition("=")
    try:
        return key, float(value)
    except ValueError:
        return key, value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", default="1,2", help="comma-separated process counts")
    parser.add_argument("--physics", default="best,thesis",
                        help="comma-separated variants: a preset, optionally with overrides "
                             "as preset+key=value+key=value")
    parser.add_argument("--opt", action="append", default=[], type=option_pair,
                        help="a physics option of every variant, key=value")
    parser.add_argument("--no-sweep", action="store_true", help="skip the memory measurement")
    args = parser.parse_args(argv)
    variants = {}
    for text in args.physics.split(","):
        preset, *extra = text.split("+")
        variants[text] = dict(args.opt, **dict(option_pair(e) for e in extra), physics=preset)
    print(f"load average {os.getloadavg()[0]:.1f}; {args.designs} designs per class, "
          f"both sea states, medians of {args.repeats}, options {dict(args.opt)}")
    for workers in (int(w) for w in args.workers.split(",")):
        rates = throughput(args.designs, args.repeats, workers, variants)
        for name, by_kind in rates.items():
            text = ", ".join(f"{k} {v:.0f}" for k, v in by_kind.items())
            print(f"  workers={workers} physics={name}: {text} designs/s "
                  f"(x2 rows/s); slowest {min(by_kind.values()):.0f}")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")
    if not args.no_sweep:
        proc = subprocess.run([sys.executable, "-c", SWEEP_CHILD], capture_output=True,
                              text=True, check=True)
        res = json.loads(proc.stdout.strip().splitlines()[-1])
        print(f"TLP 200 m sweep, Hs 6 and 10 m: {res['rows']} rows in {res['seconds']:.0f} s, "
              f"{res['acceptable']} acceptable, peak RSS {res['peak_rss_mb']:.0f} MB")


if __name__ == "__main__":
    main()
