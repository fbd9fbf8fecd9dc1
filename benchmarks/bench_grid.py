"""Convergence of the RMS responses in the frequency grid: band limit and spacing.

Random designs of every class (``bench_throughput.random_designs``, Hs 6 and 10 m) through
:func:`fowt_mdo.study.evaluate.evaluate_designs` on three grids: the default (80 points,
0.05-4 rad/s), the same spacing to 6 rad/s (what the band above 4 rad/s adds) and 600 points
0.01-6 rad/s (what the 0.05 rad/s spacing misses at lightly damped resonances). Prints the
median and 95th percentile of the relative differences of the RMS values over all rows and
over the rows acceptable on the finest grid, and how many rows change acceptability.

Usage: ``python benchmarks/bench_grid.py [--designs 200] [--workers 2]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_throughput import random_designs  # noqa: E402

from fowt_mdo.constants import default_omega  # noqa: E402
from fowt_mdo.study.evaluate import evaluate_designs  # noqa: E402

COLUMNS = ("rms_surge_m", "rms_heave_m", "rms_pitch_deg", "nacelle_rms_acc_g",
           "windward_rms_t", "free_surface_rms_m")
GRIDS = {"default": default_omega(), "to 6 rad/s": np.arange(1, 121) * 0.05,
         "fine": np.linspace(0.01, 6.0, 600)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=200, help="designs per class")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    rows = pd.concat([random_designs(k, args.designs, seed=5) for k in ("tlp", "slack", "taut")],
                     ignore_index=True)
    res = {name: evaluate_designs(rows, omega=w, workers=args.workers) for name, w in GRIDS.items()}
    ok = res["fine"].acceptable.to_numpy()
    for a, b in (("default", "to 6 rad/s"), ("to 6 rad/s", "fine"), ("default", "fine")):
        flips = int((res[a].acceptable != res[b].acceptable).sum())
        print(f"{a} against {b}: {len(rows)} rows, {ok.sum()} acceptable, {flips} change acceptability")
        for c in COLUMNS:
            e = (np.abs(res[a][c] - res[b][c]) / np.abs(res[b][c])).to_numpy()
            print(f"  {c:<20} all: median {np.nanmedian(e):.1e}, p95 {np.nanquantile(e, 0.95):.1e}; "
                  f"acceptable: median {np.nanmedian(e[ok]):.1e}, p95 {np.nanquantile(e[ok], 0.95):.1e}, "
                  f"max {np.nanmax(e[ok]):.1e}")


if __name__ == "__main__":
    main()
