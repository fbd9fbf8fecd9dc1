"""The report of the ten-case thesis study: ``report.md``, ``counts.csv`` and figures.

:func:`write_report` reads what :mod:`fowt_mdo.study.campaign` left in its run folder (per
case a sweep and an NSGA-II record, and ``thesis_comparison.csv``) and writes, beside them:

- ``counts.csv``: per case, the thesis's designs, acceptable and Pareto counts
  (``fowt_mdo/data/thesis_counts.csv``, with their source) beside ours under both
  stability conventions;
- ``hypervolume.csv``: per case, the hypervolume of the sweep's and of NSGA-II's Pareto
  fronts (:func:`fowt_mdo.optimise.pareto.hypervolume`, its scales and reference point);
- ``class_comparison_hs<H>_<convention>.png``: every acceptable design of every class,
  acceleration against static + 3 sigma tension (the thesis's figures 9 and 10);
- ``fronts_<case>.png``: the sweep's front beside NSGA-II's;
- ``report.md``: all of it, the named thesis designs beside ours, the 60 m catenaries and
  the explanation of the differences (:mod:`fowt_mdo.study.campaign_notes`).
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from fowt_mdo.optimise.pareto import HV_REFERENCE, HV_SCALES, OBJECTIVE_COLUMNS, hypervolume
from fowt_mdo.physics.hydrostatics import CONVENTIONS
from fowt_mdo.study import campaign_notes as notes
from fowt_mdo.study.campaign_cases import COMPARISON_CSV, case_name, task_folder
from fowt_mdo.study.report import markdown, plot_class_comparison, report_table
from fowt_mdo.study.sweep import reason_tally

_CLASS = {"tlp": "TLP", "slack": "slack", "taut": "taut"}


def thesis_counts() -> pd.DataFrame:
    """The thesis's counts per case (shipped ``fowt_mdo/data/thesis_counts.csv``)."""
    with resources.files("fowt_mdo.data").joinpath("thesis_counts.csv").open() as fh:
        return pd.read_csv(fh)


def extremes_table(cases: dict) -> pd.DataFrame:
    """Smallest acceleration, volume and tension of the acceptable designs (thesis
    convention) beside the thesis's text (``fowt_mdo/data/thesis_extremes.csv``)."""
    with resources.files("fowt_mdo.data").joinpath("thesis_extremes.csv").open() as fh:
        ref = pd.read_csv(fh)
    rows = []
    for r in ref.itertuples():
        key = (r.mooring, float(r.water_depth_m), float(r.hs_m))
        if key not in cases:
            continue
        ok = acceptable_tables(cases[key], "thesis")
        ours = float(ok[r.quantity].min()) if len(ok) else np.nan
        rows.append({"case": case_name(*key), "quantity": f"min {r.quantity}",
                     "thesis": r.value, "ours": ours,
                     "diff %": (ours - r.value) / r.value * 100.0})
    return pd.DataFrame(rows)


def load_case(run_dir, case) -> dict:
    """Records and tables of one case: ``summary``, ``sweep``, ``conventions``, ``nsga2``."""
    from fowt_mdo.recorders import read_run

    sweep_dir, nsga_dir = (task_folder(run_dir, k, case) for k in ("sweep", "nsga2"))
    nsga = nsga_dir / "record.h5"
    return {"summary": json.loads((sweep_dir / "summary.json").read_text()),
            "sweep": read_run(sweep_dir / "record.h5"),
            "conventions": pd.read_csv(sweep_dir / "conventions.csv", index_col="case_id"),
            "nsga2": read_run(nsga) if nsga.is_file() else None}


def counts_table(cases: dict) -> pd.DataFrame:
    """Thesis beside ours per case (``cases``: :func:`load_case` by (class, depth, Hs))."""
    ref = thesis_counts()
    rows = []
    for (kind, depth, hs), data in cases.items():
        t = ref[(ref.mooring == kind) & (ref.water_depth_m == depth) & (ref.hs_m == hs)]
        t = t.iloc[0] if len(t) else pd.Series(dtype=object)
        row = {"case": case_name(kind, depth, hs), "class": _CLASS[kind], "depth_m": depth,
               "hs_m": hs, "thesis_designs": t.get("designs"),
               "designs": data["summary"]["designs"],
               "thesis_acceptable": t.get("acceptable"), "thesis_pareto": t.get("pareto")}
        for c in CONVENTIONS:
            got = data["summary"]["by_convention"][c]
            row[f"acceptable_{c}"], row[f"pareto_{c}"] = got["acceptable"], got["pareto"]
        row["thesis_note"] = t.get("note", "")
        rows.append(row)
    return pd.DataFrame(rows)


def hypervolume_table(cases: dict) -> pd.DataFrame:
    """Sweep front against NSGA-II front per case: sizes, hypervolumes and their ratio."""
    rows = []
    for (kind, depth, hs), data in cases.items():
        sweep = report_table(data["sweep"].pareto)
        nsga = data["nsga2"]
        front = report_table(nsga.pareto) if nsga is not None else sweep.iloc[:0]
        hv_s, hv_n = hypervolume(sweep), hypervolume(front)
        rows.append({"case": case_name(kind, depth, hs), "sweep_designs": len(data["sweep"].cases),
                     "sweep_front": len(sweep), "hv_sweep": hv_s,
                     "nsga2_evaluations": 0 if nsga is None else len(nsga.cases),
                     "nsga2_front": len(front), "hv_nsga2": hv_n,
                     "hv_ratio": hv_n / hv_s if hv_s > 0 else np.nan,
                     "sweep_front_dominated_by_nsga2": _dominated_share(sweep, front),
                     "nsga2_front_dominated_by_sweep": _dominated_share(front, sweep)})
    return pd.DataFrame(rows)


def _dominated_share(a: pd.DataFrame, b: pd.DataFrame) -> float:
    """Fraction of the designs of ``a`` dominated by some design of ``b`` (NaN if a empty)."""
    if a.empty:
        return np.nan
    fa = a[list(OBJECTIVE_COLUMNS)].to_numpy(float)
    fb = b[list(OBJECTIVE_COLUMNS)].to_numpy(float)
    if fb.size == 0:
        return 0.0
    le = np.all(fb[None, :, :] <= fa[:, None, :], axis=2)
    lt = np.any(fb[None, :, :] < fa[:, None, :], axis=2)
    return float(np.mean(np.any(le & lt, axis=1)))


def acceptable_tables(data: dict, convention: str) -> pd.DataFrame:
    """Report table of the acceptable designs of a case's sweep under ``convention``."""
    ok = data["conventions"][f"acceptable_{convention}"].reindex(data["sweep"].cases.index)
    return report_table(data["sweep"].cases[ok.fillna(False).to_numpy(bool)])


def plot_figures(run_dir: Path, cases: dict) -> list:
    """Class comparisons (per Hs and convention) and per-case front comparisons."""
    written = []
    for hs in sorted({k[2] for k in cases}):
        for c in CONVENTIONS:
            tables = {f"{_CLASS[k]} {d:g} m": acceptable_tables(v, c)
                      for (k, d, h), v in cases.items() if h == hs}
            path = run_dir / f"class_comparison_hs{hs:g}_{c}.png"
            written.append(plot_class_comparison(
                tables, path, title=f"acceptable designs, Hs {hs:g} m ({c} convention)"))
    for key, data in cases.items():
        tables = {"sweep front": report_table(data["sweep"].pareto)}
        if data["nsga2"] is not None:
            tables["NSGA-II front"] = report_table(data["nsga2"].pareto)
        written.append(plot_class_comparison(tables, run_dir / f"fronts_{case_name(*key)}.png",
                                             title=f"{case_name(*key)}: Pareto fronts"))
    return written


def catenary_60m(cases: dict, *, top: int = 8) -> pd.DataFrame:
    """Why slack designs fail, 200 m beside 60 m: reason tallies per Hs and convention."""
    cols = {}
    for (kind, depth, hs), data in cases.items():
        if kind != "slack":
            continue
        for c in CONVENTIONS:
            reasons = _reasons(data, c)
            cols[f"{depth:g} m Hs {hs:g} ({c})"] = reason_tally(reasons)
    table = pd.DataFrame(cols).fillna(0).astype(int)
    if table.empty:
        return table
    return table.loc[table.sum(axis=1).sort_values(ascending=False).index[:top]]


def _reasons(data: dict, convention: str) -> list:
    conv = data["conventions"]
    key = f"reason_{convention}"
    if key in conv:
        return list(conv[key].fillna(""))
    return list(data["sweep"].cases["reason"])


def write_report(plan, run_dir, *, seconds: float, timings=()) -> Path:
    """Write ``report.md``, ``counts.csv``, ``hypervolume.csv`` and figures; return the path.

    Parameters
    ----------
    plan : fowt_mdo.study.campaign.ThesisStudy
    run_dir : str or pathlib.Path
        The study's run folder, holding every case's sweep (and NSGA-II) results.
    seconds : float
        Wall time of the study [s].
    timings : sequence of dict
        Per-task ``kind``, ``case``, ``seconds`` of this session.
    """
    run_dir = Path(run_dir)
    cases = {case: load_case(run_dir, case) for case in plan.cases}
    counts = counts_table(cases)
    counts.to_csv(run_dir / "counts.csv", index=False)
    hv = hypervolume_table(cases)
    hv.to_csv(run_dir / "hypervolume.csv", index=False)
    figures = plot_figures(run_dir, cases)
    comparison = pd.read_csv(run_dir / COMPARISON_CSV)
    tally = catenary_60m(cases)
    sections = [
        notes.header(plan, seconds),
        "## Design counts, thesis beside ours\n\n" + markdown(counts.drop(columns="thesis_note"))
        + "\n\n" + notes.counts_notes(counts, cases)
        + "\n\n" + notes.large_differences(counts, cases)
        + "\n\nExtremes of the acceptable designs (thesis convention) beside the thesis's "
        "text:\n\n" + markdown(extremes_table(cases)),
        notes.class_comparison([f.name for f in figures if "class_" in f.name]),
        "## NSGA-II against the sweep\n\n" + notes.hv_preamble(HV_SCALES, HV_REFERENCE, plan)
        + "\n\n" + markdown(hv) + "\n\n" + notes.hv_notes(hv, cases),
        "## 60 m catenaries\n\n" + notes.catenary_notes(counts, tally) + "\n\n"
        + markdown(tally.rename_axis("reason"), index=True),
        "## Named thesis designs, thesis beside ours\n\n" + notes.comparison_section(comparison),
        notes.differences(),
        notes.timing_section(seconds, timings),
    ]
    path = run_dir / "report.md"
    path.write_text("\n\n".join(sections) + "\n")
    return path
