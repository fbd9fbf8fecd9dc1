"""Cost of the total derivatives against run_model, one design and a batch (issue 16).

``compute_totals`` of the three objectives and the margins with respect to radius, draft
and pretension (forward mode), with the design-axis coloring of
:func:`fowt_mdo.components.derivatives.design_coloring` and, for comparison, without
(one solve per design and variable). Writes nothing; prints one line per case.
``python benchmarks/bench_derivatives.py [--designs 1,100] [--physics best]``.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_partials import DESIGNS, model_at, random_designs  # noqa: E402

from fowt_mdo.components.derivatives import design_coloring  # noqa: E402

OF = ["merit.nacelle_rms_acc", "merit.displacement", "merit.max_tension", "merit.margins"]
WRT = ["radius", "draft", "line_tension"]
log = logging.getLogger("bench_derivatives")


def best_of(fn, repeats=3):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", default="1,100")
    ap.add_argument("--physics", default="best")
    ap.add_argument("--mooring", default="tlp")
    ap.add_argument("--uncolored", action="store_true", help="also time without the coloring")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    for n in (int(v) for v in args.designs.split(",")):
        design = DESIGNS[args.mooring] if n == 1 else random_designs(args.mooring, n)
        prob = model_at(args.mooring, design, args.physics)
        t_run, _ = best_of(prob.run_model)
        meta = design_coloring(prob, OF, WRT)
        solves = meta.coloring.total_solves() if meta.coloring is not None else len(WRT) * n
        t_tot, jac = best_of(lambda: prob.compute_totals(of=OF, wrt=WRT, coloring_info=meta))
        line = (f"{args.mooring} {args.physics} n={n}: run_model {t_run:.3f} s, totals "
                f"{t_tot:.3f} s = {t_tot / t_run:.1f} x run_model, {solves} "
                f"solves, {1e3 * t_tot / n:.1f} ms per design")
        if args.uncolored:
            t_unc, plain = best_of(lambda: prob.compute_totals(of=OF, wrt=WRT), repeats=1)
            same = max(np.max(np.abs(jac[k] - plain[k])) for k in plain)
            line += f"; uncolored {t_unc:.2f} s = {t_unc / t_run:.0f} x (largest difference {same:.1e})"
        log.info(line)


if __name__ == "__main__":
    main()
