"""Alternate one-process throughput of several checkouts in one run (A/B of a change).

Each variant is a checkout at ``/tmp/wt_NAME`` (``git worktree add /tmp/wt_NAME REV``); a
child process per variant and round imports it (``PYTHONPATH``), evaluates
``bench_throughput.random_designs`` of each class (N designs, both sea states) three times
after a warm-up and reports the best wall and CPU rates; rounds alternate the variants so
that the drifts of a shared machine hit all of them. Prints per-round rates and medians.

Usage: ``python benchmarks/bench_alternate.py head,new ROUNDS N``.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys

CHILD = r"""
import json, sys, time
sys.path.insert(0, "{wt}/benchmarks")
import bench_throughput as b
try:
    from fowt_mdo.study.evaluate import evaluate_designs
except ImportError:  # a checkout from before the layers
    from fowt_mdo.evaluate import evaluate_designs
out = {{}}
for kind in ("tlp", "slack", "taut"):
    rows = b.random_designs(kind, {n})
    evaluate_designs(rows)
    wall, cpu = [], []
    for _ in range(3):
        t0, c0 = time.perf_counter(), time.process_time()
        evaluate_designs(rows)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    out[kind] = ({n} / min(wall), {n} / min(cpu))
print(json.dumps(out))
"""


def child(variant: str, n: int) -> dict:
    """designs/s (wall, CPU) per class of one child process on checkout ``variant``."""
    wt = f"/tmp/wt_{variant}"
    env = dict(os.environ, PYTHONPATH=wt, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, "-c", CHILD.format(wt=wt, n=n)], env=env,
                          capture_output=True, text=True, check=False)
    if proc.returncode:
        sys.exit(f"{variant}: {proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    variants, rounds, n = argv[0].split(","), int(argv[1]), int(argv[2])
    results = {v: [] for v in variants}
    for r in range(rounds):
        for v in variants:
            rates = child(v, n)
            results[v].append(rates)
            shown = {k: round(x[0]) for k, x in rates.items()}
            print(f"{r} {v} {shown} load {os.getloadavg()[0]:.1f}", flush=True)
    for v in variants:
        med = {k: round(statistics.median(d[k][0] for d in results[v])) for k in results[v][0]}
        print(f"{v}: median designs/s {med}")


if __name__ == "__main__":
    main()
