"""Does the model still give the same results? Stored "before" numbers against a fresh run.

"The same" is the thesis's physics (``physics="thesis"``) with the stability convention of
the whole system, the model as it was before the physics switch (issue 13); versions before
the switch are run as they are.

Three checks, for restructurings that must not change the physics (the house's rebuild):

1. **Design outputs**: every numeric output of :func:`evaluate_designs` for the thesis's
   named designs and a seeded sample of grid designs of each class (500 at 200 m and 500
   at 60 m per class, both sea states: 6000 rows and the named ones) within
   ``RTOL = 1e-9`` relative of before (plus ``1e-12`` of the column's largest magnitude,
   for values that are zero up to rounding); text and boolean columns equal.
2. **The thesis study's counts**: ``counts.csv`` of ``problems/thesis_study.py`` identical.
3. **NSGA-II fronts**: the ten problem scripts' seeded runs, hypervolume of each front
   within 0.5 % of before (:func:`fowt_mdo.optimise.pareto.hypervolume`; a genetic algorithm may
   branch on a last-bit difference, so the fronts themselves may differ).

Usage::

    python benchmarks/same_results.py --write [--only designs,counts,fronts]   # "before"
    python benchmarks/same_results.py [--only ...]                            # check

The stored numbers live in ``benchmarks/same_results/`` (``designs.npz``, ``counts.csv``,
``fronts.json``). Exit 0 when every check holds, 1 otherwise; one line per check.
"""

from __future__ import annotations

import argparse
import json
import logging
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
STORE = HERE / "same_results"
RTOL, ATOL_OF_MAX, HV_RTOL = 1e-9, 1e-12, 5e-3
PROBLEMS = ("tlp_6m", "tlp_10m", "slack_6m", "slack_10m", "taut_6m", "taut_10m",
            "tlp_6m_60m", "tlp_10m_60m", "slack_6m_60m", "slack_10m_60m")
logger = logging.getLogger("same_results")


def _api():
    """evaluate_designs, thesis_grid and reference_designs, wherever they live."""
    try:
        from fowt_mdo.study.spec.evaluate import evaluate_designs
        from fowt_mdo.study.spec.grid import thesis_grid
        from fowt_mdo.study.spec.thesis_comparison import reference_designs
    except ImportError:
        from fowt_mdo.study.evaluate import evaluate_designs
        from fowt_mdo.study.grid import thesis_grid
        from fowt_mdo.study.thesis_comparison import reference_designs
    return evaluate_designs, thesis_grid, reference_designs


def _hypervolume():
    try:
        from fowt_mdo.optimise.pareto import hypervolume
    except ImportError:
        from fowt_mdo.optimise.pareto import hypervolume
    return hypervolume


def design_table() -> pd.DataFrame:
    """The named designs and the seeded grid sample, as evaluate's input rows."""
    _, thesis_grid, reference_designs = _api()
    rng = np.random.default_rng(2026)
    parts = []
    for kind in ("tlp", "slack", "taut"):
        for depth in (200.0, 60.0):
            grid = thesis_grid(kind, water_depth=depth, hs=6.0).drop(columns="hs_m")
            pick = grid.iloc[np.sort(rng.choice(len(grid), 500, replace=False))]
            parts += [pick.assign(hs_m=hs) for hs in (6.0, 10.0)]
    named = reference_designs()
    named = pd.DataFrame({"radius_m": named.platform_radius_m, "draft_m": named.draft_m,
                          "water_depth_m": named.water_depth_m,
                          "mooring": named.mooring_type.str.lower().str.split().str[0],
                          "line_tension_t": named.line_tension_t,
                          "line_angle_deg": named.mooring_angle_deg})
    parts += [named.assign(hs_m=hs) for hs in (6.0, 10.0)]
    cols = list(named.columns) + ["hs_m"]
    return pd.concat([p[cols] for p in parts], ignore_index=True)


THESIS_PHYSICS = {"physics": "thesis", "stability_convention": "system"}


def evaluate_table() -> pd.DataFrame:
    evaluate_designs = _api()[0]
    try:
        return evaluate_designs(design_table(), **THESIS_PHYSICS)
    except TypeError:          # a version before the physics switch
        return evaluate_designs(design_table())


def _split(df: pd.DataFrame):
    numeric = df.select_dtypes(include=[np.number]).astype(float)
    other = df.drop(columns=numeric.columns).astype(str)
    return numeric, other


def write_designs():
    numeric, other = _split(evaluate_table())
    np.savez_compressed(STORE / "designs.npz", numeric=numeric.to_numpy(),
                        numeric_columns=np.array(numeric.columns, dtype=str),
                        other=other.to_numpy(dtype=str), other_columns=np.array(other.columns, dtype=str))
    return f"designs: stored {len(numeric)} rows x {numeric.shape[1]} numeric columns"


def check_designs():
    stored = np.load(STORE / "designs.npz", allow_pickle=False)
    numeric, other = _split(evaluate_table())
    ok, worst, where = True, 0.0, ""
    for j, col in enumerate(stored["numeric_columns"]):
        before = stored["numeric"][:, j]
        if col not in numeric:
            return False, f"designs: column {col} missing"
        now = numeric[col].to_numpy()
        if not np.array_equal(np.isnan(now), np.isnan(before)):
            return False, f"designs: NaN pattern of {col} changed"
        fin = np.isfinite(before)
        if not np.array_equal(now[~fin & ~np.isnan(before)], before[~fin & ~np.isnan(before)]):
            return False, f"designs: infinities of {col} changed"
        scale = np.abs(before[fin]).max(initial=0.0)
        excess = np.abs(now[fin] - before[fin]) / (RTOL * np.abs(before[fin]) + ATOL_OF_MAX * scale + 1e-300)
        rel = np.abs(now[fin] - before[fin]) / np.maximum(np.abs(before[fin]), 1e-300)
        if excess.size and excess.max() > 1.0:
            ok = False
            where = f"{col} row {int(np.flatnonzero(fin)[excess.argmax()])}"
        if rel.size and np.nanmax(np.where(excess > 0, rel, 0.0)) > worst:
            worst = float(np.nanmax(np.where(excess > 0, rel, 0.0)))
    for j, col in enumerate(stored["other_columns"]):
        if col not in other or not np.array_equal(other[col].to_numpy(dtype=str), stored["other"][:, j]):
            return False, f"designs: column {col} changed"
    line = (f"designs: {len(numeric)} rows, {len(stored['numeric_columns'])} numeric columns, "
            f"largest relative change {worst:.2e}")
    return ok, line + ("" if ok else f" (beyond {RTOL:g} at {where})")


def _run(args, cwd):
    proc = subprocess.run([sys.executable, *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, check=False)
    if proc.returncode:
        raise RuntimeError(f"{' '.join(map(str, args))} failed: {proc.stderr[-2000:]}")


#: a problem script that runs another one's study with the thesis's physics
THESIS_SCRIPT = """
import dataclasses, runpy, sys
from fowt_mdo.cli import run
study = runpy.run_path({path!r})["study"]
fields = {{f.name for f in dataclasses.fields(study)}}
if "physics" in fields and hasattr(study, "criteria"):      # a Study after the switch
    study = study.replace(physics="thesis",
                          criteria={{**study.criteria, "stability_convention": "system"}})
elif "physics" in fields:                                    # the ThesisStudy
    study = dataclasses.replace(study, physics=("thesis",))
if __name__ == "__main__":
    run(study)
"""


def _thesis_script(tmp: Path, name: str) -> Path:
    path = tmp / f"thesis_{name}.py"
    path.write_text(THESIS_SCRIPT.format(path=str(REPO / "problems" / f"{name}.py")))
    return path


def _counts(tmp: Path) -> pd.DataFrame:
    _run([_thesis_script(tmp, "thesis_study"), "--run-dir", tmp / "study"], cwd=tmp)
    return pd.read_csv(tmp / "study" / "counts.csv")


def write_counts(tmp):
    _counts(tmp).to_csv(STORE / "counts.csv", index=False)
    return "counts: stored"


def check_counts(tmp):
    now, before = _counts(tmp), pd.read_csv(STORE / "counts.csv")
    same = list(before.columns) == list(now.columns[:before.shape[1]]) and \
        now[before.columns].equals(before)
    return same, "counts: identical" if same else "counts: counts.csv differs"


def _front_volumes(tmp: Path) -> dict:
    hypervolume = _hypervolume()
    out = {}
    for name in PROBLEMS:
        run_dir = tmp / name
        _run([_thesis_script(tmp, name), "--run-dir", run_dir], cwd=tmp)
        front = pd.read_csv(run_dir / "pareto.csv")
        out[name] = {"hypervolume": hypervolume(front) if len(front) else 0.0, "size": len(front)}
    return out


def write_fronts(tmp):
    (STORE / "fronts.json").write_text(json.dumps(_front_volumes(tmp), indent=1) + "\n")
    return "fronts: stored"


def check_fronts(tmp):
    before = json.loads((STORE / "fronts.json").read_text())
    now = _front_volumes(tmp)
    lines, ok = [], True
    for name, b in before.items():
        n = now[name]
        rel = abs(n["hypervolume"] - b["hypervolume"]) / max(b["hypervolume"], 1e-300)
        ok &= rel <= HV_RTOL
        size = "" if n["size"] == b["size"] else f" (front size {b['size']} -> {n['size']})"
        lines.append(f"{name} {rel:.1e}{size}")
    return ok, "fronts: hypervolume change " + ", ".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="store the 'before' numbers")
    parser.add_argument("--only", default="designs,counts,fronts")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    STORE.mkdir(exist_ok=True)
    failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for what in args.only.split(","):
            if what == "designs":
                result = write_designs() if args.write else check_designs()
            else:
                step = {"counts": (write_counts, check_counts),
                        "fronts": (write_fronts, check_fronts)}[what][0 if args.write else 1]
                result = step(Path(tmp))
            ok, line = (True, result) if isinstance(result, str) else result
            failed += not ok
            print(("" if ok else "FAILED ") + line, flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
