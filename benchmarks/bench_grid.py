"""Convergence of the RMS responses in the frequency grid: the model's grid against a reference.

Random designs of every class across the thesis's design space
(``bench_throughput.random_designs``, each at Hs 6 and 10 m) through
:func:`fowt_mdo.study.evaluate.evaluate_designs` twice with the same physics: on the
model's grid (by default the best estimate's resolved grid: 160 nodes per design on the
80-point base band 0.05-4 rad/s, coefficients interpolated) and on the reference, a uniform
grid of ``--ref-points`` (8000) on 0.01-6 rad/s with every coefficient solved at every
frequency and the drag linearised on it. Prints, for every RMS output, the median, 95th
percentile and maximum of the relative difference over all rows and over the rows
acceptable on the reference, and how many rows change acceptability; ``--json`` writes them.

Usage::

    python benchmarks/bench_grid.py [--designs 200] [--workers 2] [--physics best]
        [--grid resolved|uniform] [--ref-points 8000] [--json out.json] [--opt wall_wave=incident]
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_throughput import option_pair, random_designs  # noqa: E402

from fowt_mdo.study.evaluate import evaluate_designs  # noqa: E402

LOG = logging.getLogger("bench_grid")
COLUMNS = ("rms_surge_m", "rms_heave_m", "rms_pitch_deg", "nacelle_rms_acc_g",
           "windward_rms_t", "leeward_rms_t", "free_surface_rms_m")
#: reference band [rad/s]
REF_BAND = (0.01, 6.0)
#: rows per model run of the reference (its arrays are 100 times those of the model's)
REF_BATCH = 16


def compare(model: pd.DataFrame, ref: pd.DataFrame) -> dict:
    """Statistics of the relative differences of every RMS column, all and acceptable rows."""
    ok = ref.acceptable.to_numpy(bool)
    out = {"rows": len(ref), "acceptable": int(ok.sum()),
           "acceptability_changes": int((model.acceptable.to_numpy(bool) != ok).sum())}
    for c in COLUMNS:
        e = (np.abs(model[c] - ref[c]) / np.abs(ref[c])).to_numpy(float)
        out[c] = {}
        for name, sel in (("all", np.isfinite(e)), ("acceptable", ok & np.isfinite(e))):
            v = e[sel]
            out[c][name] = ({"median": float(np.median(v)), "p95": float(np.quantile(v, 0.95)),
                             "max": float(v.max()), "n": int(v.size)} if v.size else {})
    return out


def _cached_reference(path, rows, ref_points):
    """The reference's rows from ``path`` when it holds the same designs on the same grid
    (a cache that lets model variants be compared with one expensive reference run)."""
    if not path or not Path(path).exists():
        return None
    ref = pd.read_csv(path)
    same = (len(ref) == len(rows) and (ref.pop("ref_points") == ref_points).all()
            and all(np.allclose(ref[c].to_numpy(float), rows[c].to_numpy(float), rtol=1e-12, atol=0)
                    for c in ("radius_m", "draft_m", "line_tension_t", "hs_m")))
    if not same:
        raise SystemExit(f"{path}: not the reference of these designs and grid")
    LOG.info("reference read from %s", path)
    return ref


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=200, help="designs per class")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--physics", default="best")
    parser.add_argument("--grid", default=None, help="the model's grid option (default: preset)")
    parser.add_argument("--ref-points", type=int, default=8000)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--opt", action="append", default=[], type=option_pair,
                        help="another physics option, key=value")
    parser.add_argument("--json", default=None)
    parser.add_argument("--ref-cache", default=None,
                        help="CSV of the reference's rows: read if it exists (same designs, "
                             "seed and reference grid), else written after the reference run")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    rows = pd.concat([random_designs(k, args.designs, seed=args.seed)
                      for k in ("tlp", "slack", "taut")], ignore_index=True)
    opts = dict(args.opt, physics=args.physics)
    if args.grid:
        opts["grid"] = args.grid
    t = time.perf_counter()
    model = evaluate_designs(rows, workers=args.workers, **opts)
    t_model = time.perf_counter() - t
    ref_opts = dict(opts, grid="uniform", omega=np.linspace(*REF_BAND, args.ref_points))
    t = time.perf_counter()
    ref = _cached_reference(args.ref_cache, rows, args.ref_points)
    if ref is None:
        ref = evaluate_designs(rows, workers=args.workers, batch_size=REF_BATCH, **ref_opts)
        if args.ref_cache:
            ref.assign(ref_points=args.ref_points).to_csv(args.ref_cache, index=False,
                                                          float_format="%.17g")
    t_ref = time.perf_counter() - t
    res = compare(model, ref)
    res.update(options={k: v for k, v in opts.items()}, ref_points=args.ref_points,
               designs=len(rows) // 2, model_seconds=t_model, reference_seconds=t_ref)
    LOG.info("%d designs (%d rows), %d acceptable on the reference, %d change acceptability; "
             "model %.1f s, reference %.0f s", res["designs"], res["rows"], res["acceptable"],
             res["acceptability_changes"], t_model, t_ref)
    for c in COLUMNS:
        a, o = res[c]["all"], res[c]["acceptable"]
        LOG.info("  %-20s all: median %.1e p95 %.1e max %.1e | acceptable: median %.1e "
                 "p95 %.1e max %.1e", c, a["median"], a["p95"], a["max"],
                 o.get("median", np.nan), o.get("p95", np.nan), o.get("max", np.nan))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
