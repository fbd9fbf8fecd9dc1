"""The thesis beside ours: the thesis's worked example and named designs through our model.

``fowt-thesis [--physics thesis|best|both] [--full] [--out PATH]`` (also ``python -m
fowt_mdo.study.thesis_comparison``) evaluates the designs of ``thesis_designs.csv`` (shipped
in ``fowt_mdo/data``, described in its README.md) at both sea states with the OpenMDAO model
and prints a summary of a few lines (:func:`summary`);
``--full`` prints, per quantity, the thesis's number, ours and the relative difference, and
``--out PATH`` writes that table as CSV (nothing is written without it). Extra rows for
the worked example come from ``thesis_example.yaml`` (steel mass, restoring, natural
frequencies, free surface).

The physics is always named (:mod:`fowt_mdo.physics.conventions`): the comparison with the
thesis is made with ``physics="thesis"`` (Tracy's model) unless asked otherwise, because the
model's default is now the best estimate, whose differences from the thesis are physics
and not reproduction errors. ``--physics best`` compares the best estimate instead,
``--physics both`` gives both summaries and a table with a leading ``physics`` column.

The worked example's draft is taken on the thesis's volume grid (29.125 m, printed 29).
"Displacement" is compared as pi r^2 d in m^3, which is what the thesis's tables print.
"""

from __future__ import annotations

import logging
import sys
from importlib import resources

import numpy as np
import pandas as pd
import yaml

from fowt_mdo.study.evaluate import evaluate_designs

log = logging.getLogger(__name__)

_MOORING = {"TLP": "tlp", "slack catenary": "slack", "taut catenary": "taut"}
#: (our column, thesis column) compared for every named design; static quantities
STATIC = (("concrete_mass_t", "concrete_mass_t"), ("concrete_height_m", "concrete_height_m"),
          ("volume_m3", "displacement_t"), ("windward_static_t", "windward_static_tension_t"),
          ("leeward_static_t", "leeward_static_tension_t"),
          ("surge_offset_m", "surge_offset_m"), ("pitch_offset_deg", "pitch_offset_deg"))
#: dynamic quantities, thesis columns with suffix _hs6 / _hs10
DYNAMIC = (("nacelle_rms_acc_g", "nacelle_rms_acc_g"), ("rms_surge_m", "rms_surge_m"),
           ("rms_heave_m", "rms_heave_m"), ("rms_pitch_deg", "rms_pitch_deg"),
           ("windward_rms_t", "windward_rms_tension_t"),
           ("leeward_rms_t", "leeward_rms_tension_t"), ("windward_max_t", "windward_max_t"),
           ("leeward_max_t", "leeward_max_t"))


def reference_designs() -> pd.DataFrame:
    """The thesis's named designs (``fowt_mdo/data/thesis_designs.csv``)."""
    with resources.files("fowt_mdo.data").joinpath("thesis_designs.csv").open() as fh:
        return pd.read_csv(fh)


def reference_example() -> dict:
    """The thesis's worked example (``fowt_mdo/data/thesis_example.yaml``)."""
    text = resources.files("fowt_mdo.data").joinpath("thesis_example.yaml").read_text()
    return yaml.safe_load(text)


def design_table(ref: pd.DataFrame) -> pd.DataFrame:
    """Model input rows: every named design at Hs 6 and 10 m."""
    rows = []
    for r in ref.itertuples():
        draft = 29.125 if r.id == "example_d200" else r.draft_m
        for hs in (6.0, 10.0):
            rows.append({"case": r.id, "radius_m": r.platform_radius_m, "draft_m": draft,
                         "water_depth_m": r.water_depth_m, "mooring": _MOORING[r.mooring_type],
                         "line_tension_t": r.line_tension_t,
                         "line_angle_deg": r.mooring_angle_deg, "hs_m": hs})
    return pd.DataFrame(rows)


def _row(case, quantity, thesis, ours):
    thesis, ours = float(thesis), float(ours)
    diff = (ours - thesis) / abs(thesis) * 100.0 if np.isfinite(thesis) and thesis else np.nan
    return {"design": case, "quantity": quantity, "thesis": thesis, "ours": ours,
            "diff_pct": diff}


def _example_rows(ex: pd.Series, y: dict):
    t7, t8 = y["natural_frequencies_table_7_rad_s"], y["rms_values_table_8"]
    yield _row("example_d200", "steel_mass_t", y["structural_properties_table_3"]["steel_mass_t"],
               ex["steel_mass_t"])
    yield _row("example_d200", "c33_n_per_m", y["restoring_coefficients_table_5"]["C33_N_per_m"],
               ex["c33_n_per_m"])
    yield _row("example_d200", "c55_platform_nm_per_rad",
               y["restoring_coefficients_table_5"]["C55_N_m_per_rad"], ex["c55_platform"])
    yield _row("example_d200", "cg_z_m", y["mass_properties_table_4"]["center_of_gravity_m"]["z"],
               ex["cg_z_m"])
    for mode in ("surge", "heave", "pitch"):
        yield _row("example_d200", f"wn_{mode}", t7[mode], ex[f"wn_{mode}"])
    yield _row("example_d200", "free_surface_rms_m_hs6", t8["Hs_6m"]["free_surface_height_m"],
               ex["free_surface_rms_m"])


def compare(ours: pd.DataFrame, ref: pd.DataFrame, example_yaml: dict) -> pd.DataFrame:
    """Long table: design, quantity, thesis, ours, diff_pct."""
    rows = []
    for r in ref.itertuples():
        mine = ours[ours["case"] == r.id]
        hs6, hs10 = mine[mine.hs_m == 6.0].iloc[0], mine[mine.hs_m == 10.0].iloc[0]
        for col, tcol in STATIC:
            rows.append(_row(r.id, col, getattr(r, tcol), hs6[col]))
        for suffix, res in (("_hs6", hs6), ("_hs10", hs10)):
            for col, tcol in DYNAMIC:
                rows.append(_row(r.id, col + suffix, getattr(r, tcol + suffix), res[col]))
            rows.append(_row(r.id, "acceptable" + suffix, 1.0, float(res["acceptable"])))
        if r.id == "example_d200":
            rows.extend(_example_rows(hs6, example_yaml))
    return pd.DataFrame(rows)


def run(stability_convention="system", *, physics="thesis", **physics_options) -> pd.DataFrame:
    """Evaluate the named designs under ``physics`` (``"thesis"``, Tracy's model, or
    ``"best"``, with ``physics_options`` its overrides) and return the comparison table."""
    ref = reference_designs()
    ours = evaluate_designs(design_table(ref), physics=physics,
                            stability_convention=stability_convention, **physics_options)
    ours["volume_m3"] = np.pi * ours.radius_m**2 * ours.draft_m
    ours["c55_platform"] = ours["c55_platform_nm_per_rad"]  # the thesis's own C55
    return compare(ours, ref, reference_example())


#: quantities fixed by the hull, the ballast and the static mooring (the rest are dynamic)
_STATIC_QUANTITIES = {c for c, _ in STATIC} | {"steel_mass_t", "c33_n_per_m",
                                                "c55_platform_nm_per_rad", "cg_z_m"}
#: the worked example's headline quantities in the summary: quantity -> label
_HEADLINE = {"steel_mass_t": "steel mass", "c33_n_per_m": "C33",
             "surge_offset_m": "surge offset", "pitch_offset_deg": "pitch offset",
             "nacelle_rms_acc_g_hs6": "nacelle RMS acceleration Hs 6 m"}


def summary(table: pd.DataFrame, convention: str, physics: str = "thesis") -> list[str]:
    """A few lines on a :func:`run` table: agreement of static and dynamic quantities,
    the worked example's headline numbers, acceptability."""
    acceptable = table["quantity"].str.startswith("acceptable")
    numbers = table[~acceptable]
    lines = [f"thesis beside ours: {table['design'].nunique()} named designs at Hs 6 and 10 m, "
             f"{len(numbers)} quantities ({physics} physics, stability convention "
             f"{convention!r})"]
    static = numbers["quantity"].isin(_STATIC_QUANTITIES)
    for name, part in (("static", numbers[static]), ("dynamic", numbers[~static])):
        diff = part["diff_pct"].abs().dropna()
        lines.append(f"  {name + ' quantities':<19} {len(diff):3d} compared: median |difference| "
                     f"{diff.median():.0f} %, {int((diff <= 5.0).sum())} within 5 %")
    example = numbers[numbers["design"] == "example_d200"].set_index("quantity")["diff_pct"]
    lines.append("  worked example: " + ", ".join(
        f"{label} {example[q]:+.1f} %" for q, label in _HEADLINE.items() if q in example))
    ok = table[acceptable]
    lines.append(f"  acceptable here: {int(ok['ours'].sum())} of {len(ok)} design-sea states "
                 f"(the thesis: {int(ok['thesis'].sum())})")
    return lines


def main(argv=None) -> int:
    from fowt_mdo.study import console

    parser = console.OneLineParser(prog="fowt-thesis",
                                   description="thesis beside ours for the named designs: a "
                                   "summary, the full table with --full, the CSV with --out")
    parser.add_argument("--full", action="store_true",
                        help="also print the full table (design, quantity, thesis, ours, diff_pct)")
    parser.add_argument("--out", metavar="PATH", help="write the full table as CSV to PATH")
    parser.add_argument("--convention", default="thesis", choices=("system", "thesis"),
                        help="stability convention for the 'acceptable' rows (default: thesis)")
    parser.add_argument("--physics", default="thesis", choices=("thesis", "best", "both"),
                        help="the model compared: the thesis's (default), the best estimate, "
                        "or both (the table then starts with a 'physics' column)")
    args = parser.parse_args(argv)
    console.log_to_terminal()
    chosen = ("thesis", "best") if args.physics == "both" else (args.physics,)
    tables = []
    for physics in chosen:
        table = run(args.convention, physics=physics)
        print("\n".join(summary(table, args.convention, physics)))
        tables.append(table.assign(physics=physics) if len(chosen) > 1 else table)
    table = pd.concat(tables, ignore_index=True)
    if len(chosen) > 1:
        table = table[["physics"] + [c for c in table.columns if c != "physics"]]
    if args.full:
        with pd.option_context("display.width", 120, "display.max_rows", 1000):
            print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    if args.out is None:
        print("full table: --full; as CSV: --out PATH")
        return 0
    try:
        table.to_csv(args.out, index=False)
    except OSError as exc:
        print(f"error: cannot write {args.out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
