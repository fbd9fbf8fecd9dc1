"""The prose of the thesis-study report (:mod:`fowt_mdo.study.campaign_report`).

Sentences that quote numbers are built from the study's own results; the explanation of
the differences from the thesis (:func:`differences`) states the mechanisms, which do not
depend on one run: different solvers, line properties, turbine and platform matrices,
the stability convention, the unprinted pretension levels, and the thesis's misprints
(``fowt_mdo/data/README.md``). The sentences that compare with the thesis's numbers take
the columns of one physics (``sfx``: ``""`` for the thesis physics' columns, ``"_best"``
for the best estimate's, :func:`fowt_mdo.study.campaign_cases.suffix`), the thesis physics
whenever it was run.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from fowt_mdo.study.campaign_cases import TENSION_BOUNDS_T, case_name
from fowt_mdo.study.grid import LEVELS, SLACK_LEVEL_T, TAUT_LEVELS_T, TLP_FRACTIONS
from fowt_mdo.study.report import markdown, report_table
from fowt_mdo.study.sweep import reason_tally


def header(plan, seconds: float) -> str:
    """Title, what was run and how long it took."""
    grid = ("the thesis's grid: 37 radii x 21 volumes = 777 hulls" if plan.radii is None
            and plan.n_volumes == 21 else
            f"a restricted grid ({len(plan.radii) if plan.radii else 37} radii x "
            f"{plan.n_volumes} volumes)")
    return (
        "# The thesis study (Tracy 2007) reproduced\n\n"
        f"Ten (class, depth, Hs) cases, each swept over {grid}, times the pretension "
        f"levels of `fowt_mdo/study/grid.py`: TLP 7 levels, T0 = f (rho V - m_steel - m_turbine) "
        f"g / 8 with f = {', '.join(f'{f:g}' for f in TLP_FRACTIONS)}; taut 4 levels, "
        f"{', '.join(f'{t:.0f}' for t in TAUT_LEVELS_T)} t per line; slack 1 level, "
        f"{SLACK_LEVEL_T:g} t per line (the thesis does not print its levels). Every "
        f"design is recorded (`<case>/sweep/record.h5`). NSGA-II per case: population "
        f"{plan.pop_size} x {plan.generations} generations, seed {plan.seed} "
        f"(`<case>/nsga2/record.h5`). Wall time of this session: {seconds:.0f} s on "
        f"{plan.workers} process(es).\n\n"
        + _physics_text(plan) + "\n\n"
        "Counts are given under both stability conventions (`fowt_mdo/physics/hydrostatics.py`): `system` "
        "(the turbine's weight counted in the C55 of the towing and operating "
        "stability constraints) and `thesis` (the platform's own C55, as Tracy evaluated "
        "them), from one evaluation of each design. The thesis's counts can only be compared "
        "with ours under its own convention. The sweeps' records, their fronts and the "
        "NSGA-II runs use the system convention under both physics.")


def _physics_text(plan) -> str:
    """Which physics the study ran and where their results are."""
    names = {"thesis": "`thesis` (Tracy's model as first reproduced: 800 kN rotor with 2T/U "
                       "damping, no drag, uniform 80-point grid, uncoupled natural frequencies, "
                       "incident wave at the wall)",
             "best": "`best` (the best estimate: blade-element rotor table, linearised Morison "
                     "drag, resolved frequency grid, coupled natural frequencies, total wave at "
                     "the wall)"}
    ran = " and ".join(names[p] for p in plan.physics)
    text = (f"Physics (`fowt_mdo/physics/conventions.py`): {ran}. The thesis physics' results "
            "are in `<case>/sweep/`, `<case>/nsga2/` and `thesis_comparison.csv`, the best "
            "estimate's under `<case>/best/` and `best/`.")
    if plan.physics_options and "best" in plan.physics:
        text += (" The best estimate ran with these overrides: " + ", ".join(
            f"`{k}={v!r}`" for k, v in sorted(plan.physics_options.items())) + ".")
    return text


def counts_legend(physics) -> str:
    """What the count columns mean."""
    text = ("`thesis_*`: the thesis's own counts; `acceptable_<convention>`, "
            "`pareto_<convention>`: ours under the thesis physics and that stability convention")
    if "best" in physics:
        text += ", the same with `_best`: under the best estimate"
    if "thesis" not in physics:
        text = text.replace("ours under the thesis physics and", "ours under")
    return text + " (`counts.csv`, whose first 13 columns are those of before the physics switch)."


def counts_notes(counts: pd.DataFrame, cases: dict, *, sfx: str = "", physics: str = "thesis",
                 top: int = 3) -> str:
    """Per case: our count against the thesis's, the dominant rejections, the levels
    (``cases`` and the ``sfx`` columns of ``counts``: under ``physics``)."""
    lines = [f"Per case ({physics} physics; ours under the thesis convention against the thesis; the most "
             "frequent reasons for rejecting a design under that convention; for the classes "
             "with several pretension levels, the acceptable designs per level, lowest "
             "pretension first):", ""]
    for row, (key, data) in zip(counts.to_dict("records"), cases.items()):
        ours, theirs = row[f"acceptable_thesis{sfx}"], row["thesis_acceptable"]
        ratio = (f"{ours / theirs:.2g} x the thesis's" if theirs and np.isfinite(theirs)
                 else "the thesis accepts none")
        conv = data["conventions"]
        tally = reason_tally(conv["reason_thesis"].fillna("") if "reason_thesis" in conv
                             else data["sweep"].cases["reason"])
        share = ", ".join(f"{reason} ({n})" for reason, n in tally.iloc[:top].items())
        text = (f"- **{row['case']}**: {ours} acceptable ({ratio}; "
                f"{row[f'acceptable_system{sfx}']} under the system convention); rejected "
                f"mostly for: {share}.")
        n_levels = LEVELS[key[0]]
        if n_levels > 1:
            per = conv["acceptable_thesis"].groupby(conv.index % n_levels).sum()
            text += f" Per level: {', '.join(str(int(v)) for v in per)}."
        lines.append(text)
    return "\n".join(lines)


#: why a class's count differs, by (class, depth); numbers are filled in from the study
_WHY = {
    "taut": ("the count depends on the unprinted pretension levels and on the line's "
             "elasticity: {low} of our {ours} acceptable designs sit at the lowest level "
             "(300 t per line), where our polyester line (EA 4.19e8 N) keeps the dynamic "
             "tension low; the thesis's levels and taut line are not known"),
    "taut0": ("none of our taut designs is acceptable; most break the windward line "
              "(static + 3 sigma tension times 2 above 3050 t) or exceed the pitch limit at "
              "every level; the count depends on the unprinted pretension levels and on the "
              "line's elasticity (ours: polyester, EA 4.19e8 N), neither known for the thesis"),
    "tlp": ("the slack-tendon constraints decide most rejections, and they depend directly "
            "on the tendon stiffness (ours, wire rope of EA 2.84e9 N, about twice the "
            "thesis's implied 1.5e9 N) and on the pretension levels, ours a documented choice "
            "(acceptable per level: {levels})"),
    "slack60": ("the thesis replaced the windward line by a straight elastic member at 60 m "
                "because its catenary solver failed there, so its 60 m slack count reflects "
                "that substitute line; ours is the elastic catenary with seabed contact, "
                "whose short line gives the operating stability the 200 m line lacks (see "
                "the 60 m section)"),
    "slack": ("one pretension level (50 t) for both; the remaining differences are the "
              "solvers and matrices (items 4, 5 below)"),
}


def large_differences(counts: pd.DataFrame, cases: dict, *, sfx: str = "",
                      factor: float = 2.0) -> str:
    """One explanation per case whose count (thesis convention) is off by ``factor``."""
    lines = []
    for row, (key, data) in zip(counts.to_dict("records"), cases.items()):
        ours, theirs = int(row[f"acceptable_thesis{sfx}"]), row["thesis_acceptable"]
        if not np.isfinite(theirs) or max(ours, theirs) <= factor * max(min(ours, theirs), 1):
            continue
        conv = data["conventions"]
        per = conv["acceptable_thesis"].groupby(conv.index % LEVELS[key[0]]).sum()
        kind = "slack60" if key[0] == "slack" and key[1] < 200.0 else key[0]
        why = _WHY["taut0" if kind == "taut" and ours == 0 else kind]
        lines.append(f"- **{row['case']}** ({ours} against {theirs:g}): " + why.format(
            low=int(per.iloc[0]), ours=ours, levels=", ".join(str(int(v)) for v in per)) + ".")
    if not lines:
        return ""
    return ("Large differences (a factor above 2 under the thesis convention), and what "
            "explains them:\n\n" + "\n".join(lines))


def class_comparison(names) -> str:
    """The figures 9 and 10 section."""
    pics = "\n".join(f"![{n}]({n})" for n in sorted(names))
    return ("## Classes compared (the thesis's figures 9 and 10)\n\n"
            "Every acceptable design of every class (both depths), nacelle RMS acceleration "
            "against the largest static + 3 sigma line tension, one plot per sea state, "
            "stability convention and physics (`_best`: the best estimate).\n\n" + pics)


def hv_preamble(scales: dict, reference, plan) -> str:
    """How the hypervolumes are computed."""
    sc = ", ".join(f"{k} / {v:.4g}" for k, v in scales.items())
    return (f"Hypervolume (pymoo `HV`) of each Pareto front (non-dominated acceptable designs, "
            f"system convention, under each physics: the columns with `_best` are the best "
            f"estimate's) in scaled objectives ({sc}) against the reference point "
            f"{tuple(reference)}: larger is better; `hv_ratio` = NSGA-II / sweep. The NSGA-II "
            f"front is the record's final Pareto set (population {plan.pop_size} x "
            f"{plan.generations} generations, continuous radius, draft and pretension within "
            f"the bounds of `problems/*.py`, but TLP pretension from 10 t so that the design "
            f"space contains the grid); the sweep's is over the whole grid "
            f"({plan.n_volumes} volumes per radius), the same under both physics. The "
            f"`dominated` columns give the share of one front's designs that the other front "
            f"dominates.")


def hv_notes(hv: pd.DataFrame, cases: dict | None = None, *, sfx: str = "",
             physics: str = "thesis") -> str:
    """Which fronts NSGA-II matched or beat under ``physics`` (its ``sfx`` columns of
    ``hv``), and why not where it did not."""
    ratio, front = hv[f"hv_ratio{sfx}"], hv[f"sweep_front{sfx}"]
    beat = hv[ratio >= 1.0].case.tolist()
    short = hv[ratio < 1.0].case.tolist()
    empty = hv[front == 0].case.tolist()
    parts = [f"**{physics.capitalize()} physics.** NSGA-II matches or beats the grid's "
             f"hypervolume in {len(beat)} of {len(hv) - len(empty)} cases with a front "
             f"({', '.join(beat) or 'none'})."]
    if short:
        parts.append(f"It falls short in {', '.join(short)}: with "
                     f"{hv[f'nsga2_evaluations{sfx}'].max()} evaluations against the sweep's thousands, a "
                     "small population has not converged to the ends of the front, which the "
                     "grid samples by construction (the TLP fronts have two branches, deep "
                     "slender spar-like hulls and wide shallow ones, see the radius-draft "
                     "panel of each sweep, and a short run settles on one); the problem "
                     "scripts' own settings (population 100 x 60 generations) are the ones to "
                     "use for a front.")
    outside = []
    for key, data in (cases or {}).items():
        lo, hi = TENSION_BOUNDS_T[key[0]]
        t = report_table(data["sweep"].pareto)["line_tension_t"]
        n = int(((t < lo) | (t > hi)).sum())
        if n:
            outside.append(f"{case_name(*key)} ({n} of {len(t)}, down to {t.min():.0f} t)")
    if outside:
        parts.append("Some of the sweep's Pareto designs have a pretension outside NSGA-II's "
                     "bounds, where NSGA-II cannot go: "
                     + ", ".join(outside) + ".")
    if empty:
        parts.append(f"No acceptable design on the grid in: {', '.join(empty)}.")
    return " ".join(parts)


def catenary_notes(counts: pd.DataFrame, tally: pd.DataFrame | None = None, *, sfx: str = "",
                   physics: str = "thesis") -> str:
    """What the real catenary at 60 m changes: counts (under ``physics``, its ``sfx``
    columns), and the reasons that move most."""
    slack = counts[counts["class"] == "slack"]
    rows = [f"{r['case']}: {r[f'acceptable_thesis{sfx}']} acceptable under the thesis "
            f"convention ({r[f'acceptable_system{sfx}']} system; thesis "
            f"{r['thesis_acceptable']:g})" for r in slack.to_dict("records")]
    text = ("The thesis's mooring code failed for the short, highly loaded 60 m catenaries "
            "and replaced the windward line by a straight elastic member; it found 1 and 0 "
            "acceptable slack designs at 60 m. Ours solve every line as an elastic catenary "
            "with seabed contact (`fowt_mdo.physics.mooring.catenary`, the model's default line solver), so "
            f"the 60 m counts come from the same physics as the 200 m ones ({physics} "
            "physics): " + "; ".join(rows) + ".")
    if tally is not None and not tally.empty:
        text += " " + _catenary_shifts(tally)
    return text + (" The table counts how often each reason rejects a slack design (a design "
                   f"may fail several), 200 m beside 60 m ({physics} physics).")


def _catenary_shifts(tally: pd.DataFrame, *, top: int = 3) -> str:
    """The reasons whose counts change most from 200 m to 60 m (thesis convention)."""
    parts = []
    for hs in ("6", "10"):
        a, b = f"200 m Hs {hs} (thesis)", f"60 m Hs {hs} (thesis)"
        if a not in tally or b not in tally:
            continue
        change = (tally[b] - tally[a]).sort_values(key=abs, ascending=False)
        moved = [f"{reason}: {tally.at[reason, a]} -> {tally.at[reason, b]}"
                 for reason in change.index[:top] if change[reason]]
        if moved:
            parts.append(f"At Hs {hs} m, from 200 to 60 m: " + "; ".join(moved) + ".")
    return (" ".join(parts) + " A catenary of the same pretension is much shorter at 60 m, "
            "so its restoring is stiffer (operating stability is reached by the mooring) and "
            "its dynamic tension larger (the windward line breaks in the larger sea).")


def comparison_section(comparisons: dict) -> str:
    """One table per named design: quantity, the thesis's number, ours under each physics
    and the differences (``comparisons``: ``thesis_comparison.csv`` by physics)."""
    sfxs = {p: ("" if p == "thesis" else f"_{p}") for p in comparisons}
    out = ["Our evaluation of each named design of `fowt_mdo/data/thesis_designs.csv` "
           "(`fowt_mdo.study.thesis_comparison`, system convention; the acceptability rows "
           "under both conventions) under " + " and ".join(
               f"the {p} physics (`ours{s}`)" for p, s in sfxs.items())
           + ". `diff %` = (ours - thesis) / thesis.", ""]
    tables = {p: _named_rows(t) for p, t in comparisons.items()}
    first = next(iter(tables.values()))
    for design in first.design.unique():
        merged, medians = None, []
        for p, rows in tables.items():
            rows = rows[rows.design == design]
            part = rows[["quantity", "thesis", "ours", "diff_pct"]].rename(
                columns={"ours": f"ours{sfxs[p]}", "diff_pct": f"diff %{sfxs[p]}"})
            merged = part if merged is None else merged.merge(
                part.drop(columns="thesis"), on="quantity", how="left")
            num = rows[~rows.quantity.str.startswith("acceptable")]
            stat = num[~num.quantity.str.contains("_hs")].diff_pct.abs().median()
            dyn = num[num.quantity.str.contains("_hs")].diff_pct.abs().median()
            medians.append(f"{stat:.3g} % on the static quantities, {dyn:.3g} % on the "
                           f"dynamic ones ({p} physics)")
        out += [f"### {design}", "", "Median |diff|: " + "; ".join(medians) + ".", "",
                markdown(merged), ""]
    return "\n".join(out)


def _named_rows(comparison: pd.DataFrame) -> pd.DataFrame:
    """The system convention's rows, with the acceptability rows of both conventions."""
    system = comparison[comparison.convention == "system"].copy()
    acc = system.quantity.str.startswith("acceptable")
    system.loc[acc, "quantity"] = system.loc[acc, "quantity"] + " (system)"
    thesis = comparison[(comparison.convention == "thesis")
                        & comparison.quantity.str.startswith("acceptable")]
    thesis = thesis.assign(quantity=thesis.quantity + " (thesis)")
    return pd.concat([system, thesis], ignore_index=True)


def differences() -> str:
    """The mechanisms behind the differences from the thesis."""
    return """## Why our numbers differ from the thesis's

1. **Stability convention.** By default (`stability_convention="system"`) the towing and
   operating stability constraints use the C55 of the whole floating system, the turbine's
   weight included: `-m_wt g z_wt` is about -4.4e8 N m/rad, as large as the operating limit
   4.2e8 itself, so towing stability (C55 >= 7.0e7 without mooring) rejects every hull whose
   platform alone is not very stiff. The thesis used the platform's own C55
   (`stability_convention="thesis"`), which is the only convention under which its counts can
   be compared with ours; the system convention is the physically correct one.
2. **Pretension levels.** The thesis does not print its 7 TLP and 4 taut levels; ours
   (`fowt_mdo/study/grid.py`) are a documented choice, and the TLP and taut counts depend on
   it directly (a TLP tendon goes slack below some pretension, a taut line breaks above
   another). The slack class has a single level, 50 t, within the thesis's 47.6-53.6 t.
3. **Line properties.** Ours follow MoorPy's property scaling for the thesis's 3050 t
   breaking load (`fowt_mdo/physics/mooring/lines.py`): wire rope of EA 2.84e9 N for the TLP tendons
   and the slack line, polyester of EA 4.19e8 N for the taut line. The thesis's TLP heave
   stiffness implies EA of about 1.5e9 N, half of ours: our tendons are stiffer, carry more
   dynamic tension and put the heave and pitch resonances higher.
4. **Solvers.** Our cylinder hydrodynamics is an exact matched-eigenfunction solution
   (checked against Capytaine), the thesis used WAMIT; our mooring is a quasi-static elastic
   catenary with seabed contact solved at the static offset, the thesis used LINES (and a
   straight elastic member where LINES failed, at 60 m). Differences on the coefficients are
   small, but the designs near a constraint boundary flip.
5. **Turbine and platform matrices.** Our turbine mass matrix and linearised aerodynamic
   damping come from the NREL 5 MW data (`fowt_mdo/data/nrel5mw.yaml`), the thesis's from
   FAST; our platform mass matrix is taken consistently about the waterplane centre, whereas
   the thesis's mixes an inertia about the centre of gravity with couplings about the
   waterline (misprint 7: its pitch natural frequency 1.67 rad/s against about 0.84 with
   RAFT, about 0.95 here). Our TLP pitch resonance therefore sits in the tail of the wave
   spectrum instead of above it: on the named TLPs our RMS pitch, tendon tension and nacelle
   acceleration are several times the thesis's while surge and heave agree within about
   30 % (tables below), and the smallest acceleration of an acceptable design is about
   twice the thesis's. Closed-form quantities (ballast, volume, steel) agree within a few
   percent.
6. **Misprints of the thesis** (`fowt_mdo/data/README.md`): 382 and 328 acceptable printed for
   the same 60 m TLP set, 5436 beside 5439 designs; the dynamic pitch constraint written
   with 3 sigma but evaluated with 1 sigma (we use 1); the slamming arithmetic without the
   pitch factor (we keep it); table 9's tensions multiplied by the safety factor; the worked
   example's mass balance does not close (its concrete mass is not comparable).
7. **Grid vs continuous fronts.** A Pareto count depends on how densely the front is
   sampled; with different physics the front moves, so Pareto counts are compared only in
   order of magnitude.
8. **Physics.** Items 1-7 compare the thesis physics, Tracy's model reproduced, with the
   thesis. The best estimate (`physics="best"`, the model's default) changes the model
   itself, where the thesis's simplifications are known to matter: the rotor's thrust and
   aerodynamic damping from blade-element momentum instead of 800 kN and 2T/U, viscous
   (Morison) drag damping the resonances the thesis left undamped, a frequency grid that
   resolves each design's resonance peaks instead of sampling them on 80 uniform points,
   coupled natural frequencies, and the waves the hull diffracts and radiates added to the
   incident one at its wall in the slamming check. Its numbers are not a reproduction of the thesis; the
   section on the two physics says how far each count and figure of merit moved."""


def timing_section(seconds: float, timings) -> str:
    """Wall time of the study and of each task."""
    rows = sorted(timings, key=lambda t: -t["seconds"])
    lines = [f"## Run time\n\nWhole study: {seconds:.0f} s wall time.", "",
             "| task | case | seconds |", "|---|---|---|"]
    for t in rows:
        case = "" if t["case"] is None else "{} {:g} m Hs {:g}".format(*t["case"])
        lines.append(f"| {t['kind']} | {case} | {t['seconds']:.1f} |")
    if not rows:
        lines.append("| (every task's results were already there) | | |")
    return "\n".join(lines)
