"""Time and peak memory of one full evaluation of the worked example.

Each measurement runs in a fresh Python process (so "cold" really is cold) and reports the
wall time of ``evaluate_designs`` (imports excluded; they are reported apart) and the peak
resident memory of that process:

- analytic: the default hydrodynamics backend;
- bem cold: Capytaine, with an empty BEM cache (the BEM solve included);
- bem warm: Capytaine again, the same cache now holding this hull.

Usage: ``python benchmarks/bench_evaluate.py [--repeats 5] [--cold-repeats 1] [--analytic-only]``;
prints medians.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

CHILD = r"""
import json, resource, sys, time
t0 = time.perf_counter()
import pandas as pd
from fowt_mdo.study.evaluate import evaluate_designs
t1 = time.perf_counter()
df = pd.DataFrame([dict(radius_m=10.0, draft_m=29.125, water_depth_m=200.0, mooring="tlp",
                        line_tension_t=488.0, line_angle_deg=90.0, hs_m=6.0)])
out = evaluate_designs(df, hydro_backend=sys.argv[1])
t2 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "evaluate_s": t2 - t1,
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "acc_g": float(out.nacelle_rms_acc_g[0])}))
"""


def _child(backend, cache):
    env = dict(os.environ, FOWT_MDO_BEM_CACHE=cache)
    proc = subprocess.run([sys.executable, "-c", CHILD, backend], capture_output=True,
                          text=True, env=env, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs of the fast cases")
    parser.add_argument("--cold-repeats", type=int, default=1,
                        help="cold BEM runs (each solves 80 frequencies, minutes)")
    parser.add_argument("--analytic-only", action="store_true", help="skip the BEM cases")
    args = parser.parse_args(argv)
    runs = {"analytic": []} if args.analytic_only else {"analytic": [], "bem cold": [], "bem warm": []}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(0 if args.analytic_only else args.cold_repeats):
            runs["bem cold"].append(_child("bem", os.path.join(tmp, f"cache{i}.h5")))
        for _ in range(args.repeats):
            runs["analytic"].append(_child("analytic", os.path.join(tmp, "unused.h5")))
            if not args.analytic_only:
                runs["bem warm"].append(_child("bem", os.path.join(tmp, "cache0.h5")))
    print(f"worked example (r 10 m, d 29.125 m, TLP): medians of {args.repeats} runs "
          f"({args.cold_repeats} for bem cold); load average {os.getloadavg()[0]:.1f}")
    print(f"{'case':<10} {'evaluate [s]':>13} {'imports [s]':>12} {'peak RSS [MB]':>14} {'acc [g]':>8}")
    for name, rs in runs.items():
        med = {k: statistics.median(r[k] for r in rs) for k in rs[0]}
        print(f"{name:<10} {med['evaluate_s']:>13.3f} {med['import_s']:>12.2f} "
              f"{med['peak_rss_mb']:>14.0f} {med['acc_g']:>8.4f}")


if __name__ == "__main__":
    main()
