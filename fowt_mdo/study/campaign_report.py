"""The report of the ten-case thesis study: ``report.md``, ``counts.csv`` and figures.

:func:`write_report` reads what :mod:`fowt_mdo.study.campaign` left in its run folder (per
case and physics a sweep and an NSGA-II record, per physics ``thesis_comparison.csv``) and
writes, beside them:

- ``counts.csv``: per case, the thesis's designs, acceptable and Pareto counts
  (``fowt_mdo/data/thesis_counts.csv``, with their source) beside ours under both
  stability conventions. Its first 13 columns are those of before the physics switch, with
  the same numbers: the thesis physics (``acceptable_system``, ``pareto_system``,
  ``acceptable_thesis``, ``pareto_thesis``, then ``thesis_note``); the best estimate's
  counts follow under the same names with ``_best`` (``acceptable_system_best``, ...);
- ``hypervolume.csv``: per case, the hypervolume of the sweep's and of NSGA-II's Pareto
  fronts (:func:`fowt_mdo.optimise.pareto.hypervolume`, its scales and reference point),
  the thesis physics' columns as before, the best estimate's with ``_best``;
- ``physics_change.csv`` and ``figures_of_merit.csv`` (both physics run): how the counts,
  fronts and each figure of merit moved from the thesis physics to the best estimate
  (:mod:`fowt_mdo.study.campaign_physics`);
- ``class_comparison_hs<H>_<convention>[_best].png``: every acceptable design of every
  class, acceleration against static + 3 sigma tension (the thesis's figures 9 and 10);
- ``fronts_<case>.png``: the sweep's front beside NSGA-II's, under each physics;
- ``report.md``: all of it, the named thesis designs beside ours under each physics, the
  60 m catenaries and the explanation of the differences (:mod:`fowt_mdo.study.campaign_notes`).

The sections that compare with the thesis's own numbers use the thesis physics (the best
estimate when the study ran that alone), the physics that reproduces Tracy's model.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from fowt_mdo.optimise.pareto import HV_REFERENCE, HV_SCALES, dominated_share, hypervolume
from fowt_mdo.physics.hydrostatics import CONVENTIONS
from fowt_mdo.study import campaign_notes as notes
from fowt_mdo.study import campaign_physics as physics_report
from fowt_mdo.study.campaign_cases import (
    COMPARISON,
    COMPARISON_CSV,
    NSGA2,
    REFERENCE_PHYSICS,
    SWEEP,
    case_name,
    suffix,
    task_folder,
    task_kind,
)
from fowt_mdo.study.report import markdown, plot_class_comparison, report_table
from fowt_mdo.study.sweep import reason_tally

_CLASS = {"tlp": "TLP", "slack": "slack", "taut": "taut"}
#: counts.csv's columns of one physics (before the physics switch: the thesis physics')
_COUNT_COLUMNS = tuple(f"{k}_{c}" for c in CONVENTIONS for k in ("acceptable", "pareto"))


def thesis_counts() -> pd.DataFrame:
    """The thesis's counts per case (shipped ``fowt_mdo/data/thesis_counts.csv``)."""
    with resources.files("fowt_mdo.data").joinpath("thesis_counts.csv").open() as fh:
        return pd.read_csv(fh)


def reference_physics(runs: dict) -> str:
    """The physics compared with the thesis's own numbers: the thesis physics if run."""
    return REFERENCE_PHYSICS if REFERENCE_PHYSICS in runs else next(iter(runs))


def extremes_table(runs: dict) -> pd.DataFrame:
    """Smallest acceleration, volume and tension of the acceptable designs (thesis
    convention) under each physics beside the thesis's text
    (``fowt_mdo/data/thesis_extremes.csv``); ``runs``: :func:`load_runs`."""
    with resources.files("fowt_mdo.data").joinpath("thesis_extremes.csv").open() as fh:
        ref = pd.read_csv(fh)
    rows = []
    for r in ref.itertuples():
        key = (r.mooring, float(r.water_depth_m), float(r.hs_m))
        if key not in next(iter(runs.values())):
            continue
        row = {"case": case_name(*key), "quantity": f"min {r.quantity}", "thesis": r.value}
        for physics, cases in runs.items():
            ok = acceptable_tables(cases[key], "thesis")
            ours = float(ok[r.quantity].min()) if len(ok) else np.nan
            row[f"ours{suffix(physics)}"] = ours
            row[f"diff %{suffix(physics)}"] = (ours - r.value) / r.value * 100.0
        rows.append(row)
    return pd.DataFrame(rows)


def load_case(run_dir, case, physics: str = REFERENCE_PHYSICS) -> dict:
    """Records and tables of one case under ``physics``: ``summary``, ``sweep``,
    ``conventions``, ``nsga2``."""
    from fowt_mdo.recorders import read_run

    sweep_dir, nsga_dir = (task_folder(run_dir, task_kind(k, physics), case)
                           for k in (SWEEP, NSGA2))
    nsga = nsga_dir / "record.h5"
    return {"summary": json.loads((sweep_dir / "summary.json").read_text()),
            "sweep": read_run(sweep_dir / "record.h5"),
            "conventions": pd.read_csv(sweep_dir / "conventions.csv", index_col="case_id"),
            "nsga2": read_run(nsga) if nsga.is_file() else None}


def load_runs(plan, run_dir) -> dict:
    """``{physics: {case: load_case(...)}}`` of every physics and case of ``plan``."""
    return {p: {case: load_case(run_dir, case, p) for case in plan.cases} for p in plan.physics}


def counts_table(runs: dict) -> pd.DataFrame:
    """Thesis beside ours per case, under every physics of ``runs`` (:func:`load_runs`):
    the columns of before the physics switch (the thesis physics), then ``<name>_best``."""
    ref = thesis_counts()
    first = runs[reference_physics(runs)]
    rows = []
    for (kind, depth, hs), data in first.items():
        t = ref[(ref.mooring == kind) & (ref.water_depth_m == depth) & (ref.hs_m == hs)]
        t = t.iloc[0] if len(t) else pd.Series(dtype=object)
        designs = {p: cases[(kind, depth, hs)]["summary"]["designs"] for p, cases in runs.items()}
        if len(set(designs.values())) != 1:
            raise ValueError(f"{case_name(kind, depth, hs)}: the physics' sweeps differ in "
                             f"size ({designs}); rerun the study in a fresh folder")
        row = {"case": case_name(kind, depth, hs), "class": _CLASS[kind], "depth_m": depth,
               "hs_m": hs, "thesis_designs": t.get("designs"),
               "designs": data["summary"]["designs"],
               "thesis_acceptable": t.get("acceptable"), "thesis_pareto": t.get("pareto")}
        ordered = sorted(runs, key=lambda p: p != REFERENCE_PHYSICS)
        for p in ordered:
            if p == REFERENCE_PHYSICS:
                row.update(_counts_of(runs[p][(kind, depth, hs)], ""))
        row["thesis_note"] = t.get("note", "")
        for p in ordered:
            if p != REFERENCE_PHYSICS:
                row.update(_counts_of(runs[p][(kind, depth, hs)], suffix(p)))
        rows.append(row)
    return pd.DataFrame(rows)


def _counts_of(data: dict, sfx: str) -> dict:
    by = data["summary"]["by_convention"]
    return {f"{k}_{c}{sfx}": by[c][k] for c in CONVENTIONS for k in ("acceptable", "pareto")}


def counts_shown(counts: pd.DataFrame) -> pd.DataFrame:
    """The counts of ``counts.csv`` for the report, the physics side by side per count."""
    sfxs = [""] + sorted({c[len(b):] for c in counts for b in _COUNT_COLUMNS
                          if c.startswith(b) and c != b})
    cols = ["case", "thesis_designs", "designs", "thesis_acceptable"]
    cols += [f"acceptable_{c}{s}" for c in ("thesis", "system") for s in sfxs]
    cols += ["thesis_pareto"] + [f"pareto_{c}{s}" for c in ("thesis", "system") for s in sfxs]
    return counts[[c for c in cols if c in counts]]


def hypervolume_table(runs: dict) -> pd.DataFrame:
    """Sweep front against NSGA-II front per case and physics: sizes, hypervolumes and
    their ratio (the thesis physics' columns as before the switch, then ``<name>_best``)."""
    parts = [_hypervolumes(runs[p]).add_suffix(suffix(p))
             for p in sorted(runs, key=lambda p: p != REFERENCE_PHYSICS)]
    return pd.concat(parts, axis=1).rename_axis("case").reset_index()


def _hypervolumes(cases: dict) -> pd.DataFrame:
    rows = {}
    for key, data in cases.items():
        sweep = report_table(data["sweep"].pareto)
        nsga = data["nsga2"]
        front = report_table(nsga.pareto) if nsga is not None else sweep.iloc[:0]
        hv_s, hv_n = hypervolume(sweep), hypervolume(front)
        rows[case_name(*key)] = {
            "sweep_designs": len(data["sweep"].cases), "sweep_front": len(sweep),
            "hv_sweep": hv_s, "nsga2_evaluations": 0 if nsga is None else len(nsga.cases),
            "nsga2_front": len(front), "hv_nsga2": hv_n,
            "hv_ratio": hv_n / hv_s if hv_s > 0 else np.nan,
            "sweep_front_dominated_by_nsga2": dominated_share(sweep, front),
            "nsga2_front_dominated_by_sweep": dominated_share(front, sweep)}
    return pd.DataFrame.from_dict(rows, orient="index")


def hypervolume_shown(hv: pd.DataFrame) -> pd.DataFrame:
    """The hypervolume table for the report, the physics side by side per quantity (the
    design and evaluation counts, the same for both physics, are in the preamble)."""
    sfxs = [""] + sorted({c[len("hv_sweep"):] for c in hv if c.startswith("hv_sweep_")})
    names = ("sweep_front", "hv_sweep", "nsga2_front", "hv_nsga2", "hv_ratio",
             "sweep_front_dominated_by_nsga2", "nsga2_front_dominated_by_sweep")
    cols = ["case"] + [f"{n}{s}" for n in names for s in sfxs]
    return hv[[c for c in cols if c in hv]]


def acceptable_tables(data: dict, convention: str) -> pd.DataFrame:
    """Report table of the acceptable designs of a case's sweep under ``convention``."""
    ok = data["conventions"][f"acceptable_{convention}"].reindex(data["sweep"].cases.index)
    return report_table(data["sweep"].cases[ok.fillna(False).to_numpy(bool)])


def plot_figures(run_dir: Path, runs: dict) -> list:
    """Class comparisons (per Hs, convention and physics) and per-case front comparisons
    (both physics' sweep and NSGA-II fronts in one plot)."""
    written = []
    for physics, cases in runs.items():
        for hs in sorted({k[2] for k in cases}):
            for c in CONVENTIONS:
                tables = {f"{_CLASS[k]} {d:g} m": acceptable_tables(v, c)
                          for (k, d, h), v in cases.items() if h == hs}
                path = run_dir / f"class_comparison_hs{hs:g}_{c}{suffix(physics)}.png"
                written.append(plot_class_comparison(
                    tables, path, title=f"acceptable designs, Hs {hs:g} m ({c} convention, "
                    f"{physics} physics)"))
    for key in next(iter(runs.values())):
        tables = {}
        for physics, cases in runs.items():
            data = cases[key]
            tables[f"sweep front, {physics}"] = report_table(data["sweep"].pareto)
            if data["nsga2"] is not None:
                tables[f"NSGA-II front, {physics}"] = report_table(data["nsga2"].pareto)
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
    runs = load_runs(plan, run_dir)
    ref = reference_physics(runs)
    sfx = suffix(ref)
    counts = counts_table(runs)
    counts.to_csv(run_dir / "counts.csv", index=False)
    hv = hypervolume_table(runs)
    hv.to_csv(run_dir / "hypervolume.csv", index=False)
    figures = plot_figures(run_dir, runs)
    comparisons = {p: pd.read_csv(task_folder(run_dir, task_kind(COMPARISON, p), None)
                                  / COMPARISON_CSV) for p in plan.physics}
    tally = catenary_60m(runs[ref])
    sections = [
        notes.header(plan, seconds),
        "## Design counts, thesis beside ours\n\n" + notes.counts_legend(plan.physics)
        + "\n\n" + markdown(counts_shown(counts))
        + "\n\n" + notes.counts_notes(counts, runs[ref], sfx=sfx, physics=ref)
        + "\n\n" + notes.large_differences(counts, runs[ref], sfx=sfx)
        + "\n\nExtremes of the acceptable designs (thesis convention) beside the thesis's "
        "text:\n\n" + markdown(extremes_table(runs)),
    ]
    if len(runs) > 1:
        sections.append(physics_report.section(runs, counts, hv, run_dir,
                                                options=plan.physics_options))
    sections += [
        notes.class_comparison([f.name for f in figures if "class_" in f.name]),
        "## NSGA-II against the sweep\n\n" + notes.hv_preamble(HV_SCALES, HV_REFERENCE, plan)
        + "\n\n" + markdown(hypervolume_shown(hv)) + "\n\n"
        + "\n\n".join(notes.hv_notes(hv, runs[p], sfx=suffix(p), physics=p) for p in runs),
        "## 60 m catenaries\n\n" + notes.catenary_notes(counts, tally, sfx=sfx, physics=ref)
        + "\n\n" + markdown(tally.rename_axis("reason"), index=True),
        "## Named thesis designs, thesis beside ours\n\n" + notes.comparison_section(comparisons),
        notes.differences(),
        notes.timing_section(seconds, timings),
    ]
    path = run_dir / "report.md"
    path.write_text("\n\n".join(sections) + "\n")
    return path
