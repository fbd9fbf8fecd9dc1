"""Large sweeps end to end: ``run_problem X --sweep`` on a finer thesis grid, one process and
``mpirun -n N``.

::

    python benchmarks/bench_sweep_scale.py [--problem problems/tlp_10m.py] [--volumes 400]
        [--radii 4,4.5,...] [--ranks 2] [--skip-single] [--skip-mpi] [--keep DIR]

``--volumes V`` volumes per radius on the thesis's 37 radii (TLP: 7 pretension levels, so
``37 x V x 7`` designs: 400 -> 103 600, 3900 -> 1 010 100). Each run is the real command in
a fresh run folder; measured: the whole command's wall time and the sweep's own (the
record's last ``generations.elapsed``), rows per second on the sweep's time, the peak
resident set size of every ``run_problem`` process (``VmHWM`` of ``/proc/PID/status``,
polled every 0.2 s; for ``mpirun`` one value per rank), the record's size, and, when both
ran, whether the MPI record holds the one-process record's cases (every input and output
by case id to 1e-12) and the same counts in ``summary.json``. Prints one markdown table.

Under ``root`` OpenMPI needs ``OMPI_ALLOW_RUN_AS_ROOT(_CONFIRM)``; set here, with
``--oversubscribe --bind-to none``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RUN_PROBLEM = Path(sys.executable).with_name("run_problem")
MPIRUN = Path(sys.executable).with_name("mpirun")
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_btl_vader_single_copy_mechanism": "none"}


def _peaks(root: int, seen: dict) -> None:
    """Record the VmHWM (kB) of every run_problem process descending from ``root``."""
    info = {}
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            text = status.read_text()
            cmd = (status.parent / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        fields = dict(line.split(":", 1) for line in text.splitlines() if ":" in line)
        info[int(status.parent.name)] = (int(fields.get("PPid", "0").split()[0]),
                                         any(b"run_problem" in part for part in cmd[:3]),
                                         fields.get("VmHWM"))
    for pid, (_, is_run, hwm) in info.items():
        up, hops = pid, 0
        while up not in (0, 1, root) and up in info and hops < 20:
            up, hops = info[up][0], hops + 1
        if is_run and hwm and up == root:
            seen[pid] = max(seen.get(pid, 0), int(hwm.split()[0]))


def run(cmd: list, env: dict, log: Path) -> dict:
    """Run ``cmd`` (its output to ``log``: a pipe nobody reads while polling would fill and
    stop it); wall time and the peak RSS (MB) of each run_problem process."""
    t = time.perf_counter()
    with open(log, "w") as out:
        proc = subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT, text=True)
        seen = {}
        while proc.poll() is None:
            _peaks(proc.pid, seen)
            time.sleep(0.2)
    if proc.returncode != 0:
        tail = log.read_text()[-2000:]
        raise SystemExit(f"{' '.join(map(str, cmd))} failed ({proc.returncode}):\n{tail}")
    return {"wall_s": time.perf_counter() - t, "peak_rss_mb": sorted(v / 1024 for v in seen.values())}


def sweep_facts(run_dir: Path) -> dict:
    from fowt_mdo.recorders import read_run

    run = read_run(run_dir / "record.h5")
    summary = json.loads((run_dir / "summary.json").read_text())
    return {"designs": len(run.cases), "sweep_s": float(run.generations["elapsed"].iloc[-1]),
            "record_mb": (run_dir / "record.h5").stat().st_size / 2**20, "summary": summary,
            "run": run}


def same_cases(a, b) -> bool:
    ca, cb = a.cases.sort_index(), b.cases.sort_index()
    if not ca.index.equals(cb.index):
        return False
    for column in ca.columns:
        if column in ("eval_seconds", "time"):   # wall times of the evaluations
            continue
        x, y = ca[column], cb[column]
        if x.dtype.kind == "f":
            if not np.allclose(y.to_numpy(), x.to_numpy(), rtol=1e-12, atol=0, equal_nan=True):
                return False
        elif not x.equals(y):
            return False
    return True


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default=str(ROOT / "problems" / "tlp_10m.py"))
    parser.add_argument("--volumes", type=int, default=400)
    parser.add_argument("--radii", default=None)
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--skip-single", action="store_true")
    parser.add_argument("--skip-mpi", action="store_true")
    parser.add_argument("--keep", default=None, help="keep the run folders here")
    args = parser.parse_args(argv)
    base = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="sweep_scale_"))
    base.mkdir(parents=True, exist_ok=True)
    sweep = ["--sweep", "--volumes", str(args.volumes)] + (["--radii", args.radii] if args.radii else [])
    env = {k: v for k, v in os.environ.items() if k != "OPENMDAO_USE_MPI"}
    rows, facts = [], {}
    plan = [] if args.skip_single else [("1 process", [str(RUN_PROBLEM)], env)]
    if not args.skip_mpi:
        plan.append((f"mpirun -n {args.ranks}",
                     [str(MPIRUN), "-n", str(args.ranks), "--oversubscribe", "--bind-to", "none",
                      str(RUN_PROBLEM)], {**env, **MPI_ENV}))
    for name, prefix, run_env in plan:
        run_dir = base / name.replace(" ", "_")
        shutil.rmtree(run_dir, ignore_errors=True)
        res = run([*prefix, args.problem, *sweep, "--run-dir", str(run_dir)], run_env,
                  base / f"{name.replace(' ', '_')}.out")
        f = facts[name] = sweep_facts(run_dir)
        rows.append(f"| {name} | {f['designs']} | {res['wall_s']:.0f} | {f['sweep_s']:.0f} | "
                    f"{f['designs'] / f['sweep_s']:.0f} | "
                    f"{', '.join(f'{m:.0f}' for m in res['peak_rss_mb'])} | {f['record_mb']:.0f} |")
    print("| run | designs | command wall s | sweep s | rows/s | peak RSS per process MB | record MB |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    print("\n".join(rows))
    if len(facts) == 2:
        (a, b) = facts.values()
        sa, sb = (dict(f["summary"]) for f in (a, b))
        for s in (sa, sb):
            s.pop("seconds", None)
        print(f"\nMPI record = one-process record (cases by id, 1e-12): "
              f"{same_cases(a['run'], b['run'])}; summary.json counts equal: {sa == sb}")
    if not args.keep:
        shutil.rmtree(base, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
