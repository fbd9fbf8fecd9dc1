"""Lines per second of the vectorised catenary against MoorPy's per-line catenary.

The lines are the project's three mooring kinds in equal parts (``fowt_mdo.physics.mooring.lines``
properties): wire TLP tendons (L 150-200 m, 100-1000 t, span 0-5 % of the height), slack
wire at 45 deg in 60-200 m of water (including lines resting on the seabed) and taut
polyester at 45 deg (300-1400 t). Timed:

- ``fowt_mdo.physics.mooring.catenary.solve`` on ``--lines`` lines at once, cold (own initial guess) and
  warm (started from the solution at spans 0.1 % shorter, as in an equilibrium
  iteration), median of ``--repeats`` runs;
- the same on batches of 8, 80 and 800 lines (fixed per-call cost of numpy);
- ``moorpy.Catenary.catenary`` (``CB = 0``, default tolerance) one line at a time on
  ``--moorpy-lines`` of the lines, median of ``--repeats`` sweeps.

Usage: ``python benchmarks/bench_catenary.py [--lines 100000] [--moorpy-lines 600]``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import logging
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from moorpy.Catenary import catenary as moorpy_catenary

from fowt_mdo.physics.mooring import catenary as cat

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from oracles import catenary_numpy as numpy_ref  # noqa: E402  (the tests' numpy oracle)

logger = logging.getLogger("bench_catenary")

WIRE = (2.84e9, 1197.0)        # EA [N], w [N/m] (fowt_mdo.physics.mooring.lines, MBL 3050 t)
POLYESTER = (4.19e8, 166.0)
TONNE_FORCE = 9806.65


def _string_length(x, z, tension, ea, w):
    """Length at which a taut string with parabolic sag carries ``tension``."""
    chord = np.hypot(x, z)
    return (chord + (w * x) ** 2 * chord / (24.0 * tension**2)) / (1.0 + tension / ea)


def make_lines(n, seed=0):
    """(span, height, length, ea, w) of ``n`` lines, a third of each mooring kind."""
    rng = np.random.default_rng(seed)
    m = n // 3
    # TLP tendons: exact vertical relation for the height, then a small span
    lt = rng.uniform(150.0, 200.0, m)
    vt = rng.uniform(100.0, 1000.0, m) * TONNE_FORCE
    zt = lt + WIRE[1] * lt**2 / (2 * WIRE[0]) + (vt - WIRE[1] * lt) * lt / WIRE[0]
    xt = zt * rng.uniform(0.0, 0.05, m)
    # slack wire at 45 deg: from the sagging string up to lines resting on the seabed
    zs = rng.uniform(60.0, 200.0, m) - rng.uniform(0.0, 30.0, m)
    xs = zs * rng.uniform(1.0, 3.0, m)
    taut = _string_length(xs, zs, rng.uniform(20.0, 150.0, m) * TONNE_FORCE, *WIRE)
    loose = xs + numpy_ref.hanging_length(zs, *WIRE) - 1.0
    ls = taut + rng.uniform(0.0, 1.0, m) ** 2 * (loose - taut)
    # taut polyester at 45 deg
    k = n - 2 * m
    zp = rng.uniform(60.0, 200.0, k)
    lp = _string_length(zp, zp, rng.uniform(300.0, 1400.0, k) * TONNE_FORCE, *POLYESTER)
    ea = np.concatenate([np.full(2 * m, WIRE[0]), np.full(k, POLYESTER[0])])
    w = np.concatenate([np.full(2 * m, WIRE[1]), np.full(k, POLYESTER[1])])
    return (np.concatenate([xt, xs, zp]), np.concatenate([zt, zs, zp]),
            np.concatenate([lt, ls, lp]), ea, w)


def _median_time(func, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def time_vectorised(lines, repeats):
    """Seconds per call of solve: cold and warm started."""
    x, z, length, ea, w = lines
    sol = cat.solve(span=0.999 * x, height=z, length=length, ea=ea, w=w)
    cold = _median_time(lambda: cat.solve(span=x, height=z, length=length, ea=ea, w=w),
                        repeats)
    warm = _median_time(lambda: cat.solve(span=x, height=z, length=length, ea=ea, w=w,
                                          h0=sol["h"], v0=sol["v"]), repeats)
    out = cat.solve(span=x, height=z, length=length, ea=ea, w=w)
    return cold, warm, out


def time_moorpy(lines, n, repeats):
    """Seconds per line of moorpy.Catenary.catenary on the first ``n`` of each kind."""
    x, z, length, ea, w = lines
    third = x.size // 3
    pick = np.concatenate([np.arange(i * third, i * third + n // 3) for i in range(3)])
    hook = sys.breakpointhook
    sys.breakpointhook = lambda *a, **k: None

    def sweep():
        with contextlib.redirect_stdout(io.StringIO()):
            for i in pick:
                moorpy_catenary(x[i], z[i], length[i], ea[i], w[i], CB=0)

    try:
        return _median_time(sweep, repeats) / pick.size
    finally:
        sys.breakpointhook = hook


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lines", type=int, default=100_000)
    parser.add_argument("--moorpy-lines", type=int, default=600)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    lines = make_lines(args.lines)
    cold, warm, sol = time_vectorised(lines, args.repeats)
    kinds = ", ".join(f"{kind} {count}" for kind, count
                      in zip(*np.unique(sol["regime"], return_counts=True)))
    logger.info("lines: %d (%s), all converged: %s, iterations mean %.2f max %d",
                args.lines, kinds, bool(sol["ok"].all()), sol["iterations"].mean(),
                sol["iterations"].max())
    logger.info("vectorised cold: %8.1f ms  %10.3g lines/s", 1e3 * cold, args.lines / cold)
    logger.info("vectorised warm: %8.1f ms  %10.3g lines/s", 1e3 * warm, args.lines / warm)
    for batch in (8, 80, 800):
        small = tuple(a[:: args.lines // batch][:batch] for a in lines)
        c_small, w_small, _ = time_vectorised(small, max(args.repeats, 200))
        logger.info("batch %4d: cold %7.3f ms/call (%9.3g lines/s), warm %7.3f ms/call",
                    batch, 1e3 * c_small, batch / c_small, 1e3 * w_small)
    per_line = time_moorpy(lines, args.moorpy_lines, args.repeats)
    logger.info("moorpy per line: %.3f ms  %10.3g lines/s", 1e3 * per_line, 1.0 / per_line)
    logger.info("speed-up at %d lines: cold x%.0f, warm x%.0f", args.lines,
                args.lines / cold * per_line, args.lines / warm * per_line)


if __name__ == "__main__":
    main()
