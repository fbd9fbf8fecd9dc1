"""The thesis physics beside the best estimate, for the thesis study's report.

The campaign (:mod:`fowt_mdo.study.campaign`) sweeps the same grid under both physics
(:mod:`fowt_mdo.physics.conventions`), so every design of a case is evaluated twice. How a
figure of merit (the three objectives: nacelle RMS acceleration, displacement, static + 3
sigma line tension) moved is therefore measured two ways: design by design (the median
relative change over the grid's designs evaluated under both physics: what the physics does
to a given hull) and at the front (the best acceptable value under each physics: what it
does to the answer of the design study). Counts, hypervolumes and fronts move with both;
:func:`change_table` puts them per case, :func:`merit_table` per figure of merit, and
:func:`section` writes both tables (``physics_change.csv``, ``figures_of_merit.csv``) and
the report's section on them. The fronts are compared under one stability convention, the
records' (:data:`fowt_mdo.study.campaign_cases.FRONT_CONVENTION`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from fowt_mdo.optimise.pareto import dominated_share
from fowt_mdo.physics.hydrostatics import CONVENTIONS
from fowt_mdo.study.campaign_cases import FRONT_CONVENTION, REFERENCE_PHYSICS, case_name, suffix
from fowt_mdo.study.report import markdown, report_table

#: the figures of merit by report column, as the report names them
MERITS = {"nacelle_rms_acc_g": "nacelle RMS acceleration [g]",
          "displacement_t": "displacement [t]",
          "max_tension_t": "static + 3 sigma tension [t]"}


#: how the report names a physics in a heading
_NAMES = {"best": "best estimate"}


def _pair(runs: dict) -> tuple:
    """(thesis physics, the other physics) of ``runs``."""
    other = next(p for p in runs if p != REFERENCE_PHYSICS)
    return REFERENCE_PHYSICS, other


def _pct(new, old) -> float:
    return (new / old - 1.0) * 100.0 if np.isfinite(old) and old else np.nan


def change_table(runs: dict, counts: pd.DataFrame, hv: pd.DataFrame) -> pd.DataFrame:
    """Per case, from the thesis physics to the best estimate: the change of the acceptable
    and Pareto counts under each convention, of the hypervolumes, and how much of one
    physics' sweep front the other's dominates."""
    ref, other = _pair(runs)
    sfx = suffix(other)
    counts, hv = counts.set_index("case"), hv.set_index("case")
    rows = []
    for key in runs[ref]:
        name = case_name(*key)
        c, h = counts.loc[name], hv.loc[name]
        row = {"case": name}
        for conv in CONVENTIONS:
            for k in ("acceptable", "pareto"):
                row[f"{k}_{conv} change"] = int(c[f"{k}_{conv}{sfx}"]) - int(c[f"{k}_{conv}"])
        row["hv_sweep change %"] = _pct(h[f"hv_sweep{sfx}"], h["hv_sweep"])
        row["hv_nsga2 change %"] = _pct(h[f"hv_nsga2{sfx}"], h["hv_nsga2"])
        a, b = (report_table(runs[p][key]["sweep"].pareto) for p in (ref, other))
        row[f"{ref} front dominated by {other}"] = dominated_share(a, b)
        row[f"{other} front dominated by {ref}"] = dominated_share(b, a)
        rows.append(row)
    return pd.DataFrame(rows)


def merit_table(runs: dict) -> pd.DataFrame:
    """Per case and figure of merit: the median change over the grid's designs evaluated
    under both physics, and the best (smallest) value among the acceptable designs
    (:data:`FRONT_CONVENTION`) under each physics."""
    ref, other = _pair(runs)
    rows = []
    for key in runs[ref]:
        a, b = (runs[p][key]["sweep"].cases for p in (ref, other))
        b = b.reindex(a.index)
        ta, tb = report_table(a), report_table(b)
        ok_a = a["acceptable"].to_numpy(bool)
        ok_b = b["acceptable"].fillna(False).to_numpy(bool)
        for col, label in MERITS.items():
            x, y = ta[col].to_numpy(float), tb[col].to_numpy(float)
            both = np.isfinite(x) & np.isfinite(y) & (x != 0.0)
            best_a = float(x[ok_a].min()) if ok_a.any() else np.nan
            best_b = float(y[ok_b].min()) if ok_b.any() else np.nan
            rows.append({
                "case": case_name(*key), "figure of merit": label,
                "designs compared": int(both.sum()),
                "median change %": (float(np.median(y[both] / x[both] - 1.0) * 100.0)
                                    if both.any() else np.nan),
                f"best acceptable, {ref}": best_a, f"best acceptable, {other}": best_b,
                "best acceptable change %": _pct(best_b, best_a)})
    return pd.DataFrame(rows)


def moved_text(change: pd.DataFrame, merit: pd.DataFrame, counts: pd.DataFrame,
               other: str) -> str:
    """A few sentences: how the counts, the fronts and each figure of merit moved."""
    sfx = suffix(other)
    parts = []
    for conv in CONVENTIONS:
        a0, a1 = int(counts[f"acceptable_{conv}"].sum()), int(counts[f"acceptable_{conv}{sfx}"].sum())
        p0, p1 = int(counts[f"pareto_{conv}"].sum()), int(counts[f"pareto_{conv}{sfx}"].sum())
        up = int((change[f"acceptable_{conv} change"] > 0).sum())
        down = int((change[f"acceptable_{conv} change"] < 0).sum())
        parts.append(f"Under the {conv} convention the cases together have {a0} acceptable "
                     f"designs with the thesis physics and {a1} with the {other} physics "
                     f"(more in {up} case(s), fewer in {down}), and {p0} against {p1} Pareto "
                     "designs.")
    hv = change["hv_sweep change %"].dropna()
    if len(hv):
        parts.append(f"The hypervolume of the sweep's front ({FRONT_CONVENTION} convention) "
                     f"grows in {int((hv > 0).sum())} of {len(hv)} cases with a front under "
                     f"both physics (median change {hv.median():+.0f} %).")
    for label in MERITS.values():
        m = merit[merit["figure of merit"] == label]
        design = m["median change %"].dropna()
        front = m["best acceptable change %"].dropna()
        text = f"**{label}**: "
        text += (f"design by design, a median change of {design.median():+.1f} % (the median "
                 f"of the cases' medians; from {design.min():+.1f} % to {design.max():+.1f} %)"
                 if len(design) else "no design evaluated under both physics")
        text += (f"; the best acceptable value changes by {front.median():+.1f} % (median "
                 f"over {len(front)} cases)." if len(front) else
                 "; no case has an acceptable design under both physics.")
        parts.append(text)
    return "\n\n".join(parts)


def section(runs: dict, counts: pd.DataFrame, hv: pd.DataFrame, run_dir,
            options: dict | None = None) -> str:
    """The report's section "Thesis physics beside the best estimate"; writes
    ``physics_change.csv`` and ``figures_of_merit.csv`` to ``run_dir``. ``options``: the
    overrides of the best estimate's choices the study ran with (said in the text)."""
    ref, other = _pair(runs)
    overrides = (" Overridden for this run: " + ", ".join(f"`{k}={v!r}`" for k, v in
                                                         sorted(options.items())) + "."
                 if options else "")
    change = change_table(runs, counts, hv)
    merit = merit_table(runs)
    change.to_csv(Path(run_dir) / "physics_change.csv", index=False)
    merit.to_csv(Path(run_dir) / "figures_of_merit.csv", index=False)
    return (
        f"## Thesis physics beside the {_NAMES.get(other, other + ' physics')}\n\n"
        f"Every case was swept over the same grid under the thesis physics (Tracy's model: "
        f"800 kN rotor with 2T/U damping, no drag, uniform 80-point grid, uncoupled natural "
        f"frequencies, incident wave at the wall) and under the {_NAMES.get(other, other)} "
        "(`fowt_mdo/physics/conventions.py`: blade-element rotor table, linearised Morison "
        "drag, a frequency grid that resolves each design's resonances, coupled natural "
        "frequencies, the total wave at the wall), each design's counts under both stability "
        f"conventions.{overrides} Changes are {other} minus thesis (`physics_change.csv`); a front "
        f"dominated by the other physics' front means that physics finds better designs.\n\n"
        + markdown(change) + "\n\n"
        + moved_text(change, merit, counts, other) + "\n\n"
        "Per figure of merit (`figures_of_merit.csv`): the median change over the designs "
        "evaluated under both physics, and the best (smallest) value among the acceptable "
        f"designs ({FRONT_CONVENTION} convention) under each:\n\n" + markdown(merit))
