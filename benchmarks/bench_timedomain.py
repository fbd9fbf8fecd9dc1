"""Speed and MoorDyn checks of the time-domain simulator (fowt_mdo.timedomain), one design per class.

For each class (the designs of tests/test_timedomain.py): one hour at Hs 6 m with
nonlinear drag and the linear spring (simulated / wall time), then one hour at Hs 1 m
without drag with MoorDyn at 10 segments / 2 ms (the speed) and, on the first
:data:`CONVERGENCE_DURATION` seconds, 20 segments / 1 ms (the discretisation: RMS tension
and motions against the finer lines), and the MoorDyn run's RMS values against the
linear spring's (the 5 % criterion of issue 14). Results to the log (INFO);
benchmarks/results_timedomain.md holds a run's numbers.

    python benchmarks/bench_timedomain.py [--classes tlp slack taut] [--duration 3600]
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_timedomain import DESIGNS, _case, _td_rms  # noqa: E402

from fowt_mdo.timedomain import simulate as sim  # noqa: E402

logger = logging.getLogger("bench_timedomain")
#: seconds of the segment-convergence comparison (the finer lines cost ~4 times as much)
CONVERGENCE_DURATION = 600.0
COARSE = {"segments": 10, "dt": 0.002}
FINE = {"segments": 20, "dt": 0.001}
NAMES = ("surge", "heave", "pitch", "nacelle_acc", "T_windward", "T_leeward")


def _fmt(v):
    return " ".join(f"{n}={x:.4f}" for n, x in zip(NAMES, v))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--classes", nargs="+", default=list(DESIGNS))
    parser.add_argument("--duration", type=float, default=3600.0)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    for kind in args.classes:
        design, fd, _ = _case(kind)
        drag_design = sim.Design(**{**design.__dict__, "cd_side": 0.8, "cd_keel": 0.6})
        t0 = time.perf_counter()
        res = sim.simulate(drag_design, duration=args.duration, hs=6.0, seed=1)
        wall = time.perf_counter() - t0
        logger.info("%s linear spring, drag, Hs 6 m: %.0f s in %.2f s (%.0fx real time; "
                    "integration alone %.3f s)", kind, args.duration, wall, args.duration / wall,
                    res.wall_time)
        lin = sim.simulate(design, duration=args.duration, hs=1.0, seed=1, use_drag=False)
        t0 = time.perf_counter()
        md = sim.simulate(design, duration=args.duration, hs=1.0, seed=1, use_drag=False,
                          mooring="moordyn", moordyn_options=COARSE)
        wall = time.perf_counter() - t0
        logger.info("%s MoorDyn %s: %.0f s in %.1f s (%.0fx real time)", kind, COARSE,
                    args.duration, wall, args.duration / wall)
        logger.info("%s MoorDyn / linear spring RMS: %s", kind, _fmt(_td_rms(md) / _td_rms(lin)))
        logger.info("%s linear spring / FD RMS: %s", kind, _fmt(_td_rms(lin) / fd))
        coarse, fine = (sim.simulate(design, duration=CONVERGENCE_DURATION, hs=1.0, seed=1,
                                     use_drag=False, mooring="moordyn", moordyn_options=o)
                        for o in (COARSE, FINE))
        ratio = _td_rms(coarse) / _td_rms(fine)
        mean = coarse.tension.mean(0) / fine.tension.mean(0)
        logger.info("%s %s / %s over %.0f s: RMS %s; mean tension %s", kind, COARSE, FINE,
                    CONVERGENCE_DURATION, _fmt(ratio), np.round(mean, 5))


if __name__ == "__main__":
    main()
