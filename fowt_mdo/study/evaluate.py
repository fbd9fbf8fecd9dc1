"""Evaluate a table of designs through the OpenMDAO model.

``python -m fowt_mdo.study.evaluate IN.csv --out OUT.csv`` (also ``fowt-evaluate``) and
:func:`evaluate_designs` run each row through :class:`fowt_mdo.components.group.FOWTGroup`.
Rows are grouped by mooring class, ordered design-major (the sea states of a design next to
each other, so its hydrodynamics, statics and RAOs are computed once) and evaluated in
batches (one ``run_model`` per batch), optionally in several worker processes
(``--workers``): the same physics as one-by-one.

Input columns: ``radius_m, draft_m, water_depth_m, mooring, line_tension_t, line_angle_deg,
hs_m``; any other column (e.g. ``case``) is passed through, first. A row with bad input
(non-positive or NaN number, draft >= depth, depth or radius beyond the model's range, unknown
mooring) is reported (one line naming the field and, from the command line, the row's line in
the file; the header is line 1), written with ``acceptable = False`` and the reason, and the
other rows are still evaluated; the command line ends with one line: rows, acceptable, output.
Units: ``_t`` columns are metric tonnes (tensions are tonnes-force, N / (1000 g));
``displacement_t`` is the displaced *mass* rho pi r^2 d (the thesis's Pareto
tables print pi r^2 d in m^3 under that name).
"""

from __future__ import annotations

import argparse
import logging
import sys
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pandas as pd

from fowt_mdo.constants import (
    DOFS,
    MAX_HULL_RADIUS,
    MAX_WATER_DEPTH,
    MOORING_TYPES,
    PITCH,
    TENSION_SIGMA,
    TONNE,
    WIND_SPEED,
    G,
)
from fowt_mdo.physics import criteria
from fowt_mdo.study import console

log = logging.getLogger(__name__)

INPUT_COLUMNS = ("radius_m", "draft_m", "water_depth_m", "mooring", "line_tension_t",
                 "line_angle_deg", "hs_m")
#: columns that identify a design apart from its sea state (batching order)
DESIGN_KEY = ("water_depth_m", "radius_m", "draft_m", "line_tension_t", "line_angle_deg")
_NUMERIC = ("radius_m", "draft_m", "water_depth_m", "line_tension_t", "line_angle_deg", "hs_m")
OUTPUT_COLUMNS = (
    "displacement_t", "steel_mass_t", "concrete_mass_t", "concrete_height_m", "cg_z_m",
    "c33_n_per_m", "c55_hydro_nm_per_rad", "c55_platform_nm_per_rad", "c55_total_nm_per_rad", "surge_offset_m",
    "heave_offset_m", "pitch_offset_deg", "windward_static_t", "leeward_static_t", "wn_surge",
    "wn_heave", "wn_pitch", "rms_surge_m", "rms_heave_m", "rms_pitch_deg", "nacelle_rms_acc_g",
    "windward_rms_t", "leeward_rms_t", "windward_max_t", "leeward_max_t", "windward_min_t",
    "leeward_min_t", "free_surface_rms_m",
) + tuple(f"margin_{c}" for c in criteria.CONSTRAINT_NAMES) + ("acceptable", "reason")
#: designs per run_model: bounds the memory of the (n, n_w, 6, 6) hydrodynamic arrays
BATCH_SIZE = 256
#: set-up OpenMDAO problems kept for reuse (setting a problem up costs more than running it
#: on a few designs)
PROBLEM_CACHE_SIZE = 8
_TF = TONNE * G  # newtons per tonne-force


@dataclass(frozen=True)
class RowError:
    """A bad input row: its index (0-based, as in the table), the field and the message."""

    row: int
    field: str
    message: str

    def __str__(self):
        return f"row {self.row}: {self.field}: {self.message}"


def check_rows(df: pd.DataFrame) -> list[RowError]:
    """One error per bad row (the first bad field found), in row order."""
    return _check(df, *_parsed(df))


def _check(df, kinds, numbers):
    suspect = np.flatnonzero(~_plainly_good(df, kinds, numbers))
    errors = []
    if suspect.size == 0:
        return errors
    for i, row in zip(suspect, df.iloc[suspect].itertuples(index=False)):
        err = _row_error(int(i), row._asdict())
        if err is not None:
            errors.append(err)
    return errors


def _parsed(df):
    """Normalised mooring names and the numeric columns as float arrays (NaN where not a number)."""
    kinds = np.array([str(k).strip().lower() for k in df["mooring"]], dtype=object)
    numbers = {c: (df[c].to_numpy(float) if _plain_numbers(df[c])
                   else pd.to_numeric(df[c], errors="coerce").to_numpy(float)) for c in _NUMERIC}
    return kinds, numbers


def _plain_numbers(col) -> bool:
    """A numeric, non-boolean column: its values are what ``float`` makes of them."""
    return pd.api.types.is_numeric_dtype(col) and not pd.api.types.is_bool_dtype(col)


def _plainly_good(df, kinds, numbers):
    """Rows that pass every check of :func:`_row_error`, found column-wise; only numeric
    columns are trusted (elsewhere every row is checked one by one, which names the field)."""
    ok = np.isin(kinds, MOORING_TYPES)
    for c in _NUMERIC:
        if not _plain_numbers(df[c]):
            return np.zeros(len(df), bool)
        v = numbers[c]
        ok &= np.isfinite(v) & (v > 0.0)
    with np.errstate(invalid="ignore"):
        ok &= (numbers["water_depth_m"] <= MAX_WATER_DEPTH) & (numbers["radius_m"] <= MAX_HULL_RADIUS)
        ok &= (numbers["draft_m"] < numbers["water_depth_m"]) & (numbers["line_angle_deg"] <= 90.0)
    return ok


def _row_error(i, rec) -> RowError | None:
    if str(rec.get("mooring", "")).strip().lower() not in MOORING_TYPES:
        return RowError(i, "mooring", f"unknown mooring {rec.get('mooring')!r}, expected one of "
                        f"{', '.join(MOORING_TYPES)}")
    for f in _NUMERIC:
        try:
            v = float(rec[f])
        except (TypeError, ValueError):
            return RowError(i, f, f"not a number: {rec[f]!r}")
        if not np.isfinite(v):
            return RowError(i, f, f"must be finite, got {rec[f]}")
        if v <= 0.0:
            return RowError(i, f, f"must be positive, got {v:g}")
    for f, name in (("water_depth_m", "water_depth"), ("radius_m", "radius")):
        beyond = criteria.range_error(name, rec[f])
        if beyond:
            return RowError(i, f, beyond)
    if float(rec["draft_m"]) >= float(rec["water_depth_m"]):
        return RowError(i, "draft_m", f"draft {float(rec['draft_m']):g} m must be less than "
                        f"water depth {float(rec['water_depth_m']):g} m")
    if float(rec["line_angle_deg"]) > 90.0:
        return RowError(i, "line_angle_deg", f"must be at most 90, got {rec['line_angle_deg']}")
    return None


def _options_key(kind, n, model_options):
    items = []
    for k, v in sorted(model_options.items()):
        items.append((k, tuple(np.asarray(v, float).ravel()) if isinstance(v, np.ndarray) else v))
    return (kind, n, tuple(items))


@lru_cache(maxsize=PROBLEM_CACHE_SIZE)
def _set_up_problem(key):
    """A set-up problem per (class, batch size, model options), reused across calls: the model
    holds no state between runs (the statics starts from its own guess every time)."""
    from fowt_mdo.study.model import build_problem

    kind, n, items = key
    opts = {k: (np.array(v) if k == "omega" else v) for k, v in items}
    prob = build_problem(mooring=kind, num_designs=n, **opts)
    prob.setup(check=False)
    return prob


def _run_batch(kind, rows: dict, model_options) -> dict:
    """Output columns of one batch: ``rows`` maps the numeric input columns to arrays."""
    n = len(rows["radius_m"])
    prob = _set_up_problem(_options_key(kind, n, model_options))
    prob.set_val("radius", rows["radius_m"], units="m")
    prob.set_val("draft", rows["draft_m"], units="m")
    prob.set_val("water_depth", rows["water_depth_m"], units="m")
    prob.set_val("line_tension", rows["line_tension_t"] * _TF, units="N")
    prob.set_val("line_angle", rows["line_angle_deg"], units="deg")
    prob.set_val("hs", rows["hs_m"], units="m")
    prob.run_model()
    notes = [" ; ".join(t for t in pair if t) for pair in
             zip(prob.get_val("mooring0.notes"), prob.get_val("mooring.notes"))]
    return output_columns(prob, notes=notes)


def output_columns(prob, *, notes=None) -> dict:
    """The output columns of a run problem as a dict of arrays (``reason`` a list)."""
    g = prob.get_val
    conv = prob.model.options["stability_convention"]
    c55 = g("hydrostatics.c55_system" if conv == "system" else "hydrostatics.c55_platform")
    k55 = g("mooring.stiffness")[:, PITCH, PITCH]
    rms = g("dynamics.rms_motion")
    t_s, t_r = g("mooring.tension") / _TF, g("dynamics.tension_rms") / _TF
    wn = g("dynamics.natural_frequencies")
    cols = {
        "displacement_t": g("platform.displacement_mass") / TONNE,
        "steel_mass_t": g("platform.steel_mass") / TONNE,
        "concrete_mass_t": g("platform.concrete_mass") / TONNE,
        "concrete_height_m": g("platform.concrete_height"), "cg_z_m": g("platform.cg_z"),
        "c33_n_per_m": g("hydrostatics.c33"), "c55_hydro_nm_per_rad": c55,
        "c55_platform_nm_per_rad": g("hydrostatics.c55_platform"),
        "c55_total_nm_per_rad": c55 + k55, "surge_offset_m": g("statics.surge"),
        "heave_offset_m": g("statics.heave"), "pitch_offset_deg": np.degrees(g("statics.pitch")),
        "windward_static_t": t_s[:, 0], "leeward_static_t": t_s[:, 1],
        "wn_surge": wn[:, 0], "wn_heave": wn[:, 1], "wn_pitch": wn[:, 2],
        "rms_surge_m": rms[:, DOFS.index("surge")], "rms_heave_m": rms[:, DOFS.index("heave")],
        "rms_pitch_deg": np.degrees(rms[:, PITCH]),
        "nacelle_rms_acc_g": g("merit.nacelle_rms_acc") / G,
        "windward_rms_t": t_r[:, 0], "leeward_rms_t": t_r[:, 1],
        "windward_max_t": t_s[:, 0] + TENSION_SIGMA * t_r[:, 0],
        "leeward_max_t": t_s[:, 1] + TENSION_SIGMA * t_r[:, 1],
        "windward_min_t": t_s[:, 0] - TENSION_SIGMA * t_r[:, 0],
        "leeward_min_t": t_s[:, 1] - TENSION_SIGMA * t_r[:, 1],
        "free_surface_rms_m": g("dynamics.free_surface_rms"),
    }
    margins, flags = g("merit.margins"), g("merit.flags")
    for j, c in enumerate(criteria.CONSTRAINT_NAMES):
        cols[f"margin_{c}"] = margins[:, j]
    notes = notes if notes is not None else [""] * len(margins)
    cols["acceptable"] = criteria.is_acceptable(margins, flags)
    cols["reason"] = [criteria.reason_text(m, f, details=[s] if s else ())
                      for m, f, s in zip(margins, flags, notes)]
    return cols


def evaluate_designs(df: pd.DataFrame, *, batch_size=BATCH_SIZE, workers=1,
                     **model_options) -> pd.DataFrame:
    """Evaluate every row of ``df``; returns pass-through columns, inputs and outputs.

    ``model_options`` go to :func:`fowt_mdo.study.model.build_problem` (``omega``,
    ``hydro_backend``, ``spectrum``, ``stability_convention``, ...). Bad rows are logged as
    warnings and returned with ``acceptable = False`` and ``reason = 'invalid input: ...'``.

    Rows are batched design-major: within a mooring class they are ordered by hull and
    mooring (stable), so the sea states of one design share a batch and its hydrodynamics
    and statics are computed once (the model solves identical hulls and identical
    Hs-independent rows once). The output keeps the input order. ``workers > 1`` spreads
    the batches over that many processes (:mod:`fowt_mdo.study.workers`); the numbers are the
    same as with one process.
    """
    missing = [c for c in INPUT_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"missing input column(s): {', '.join(missing)}")
    df = df.reset_index(drop=True)
    kinds, numbers = _parsed(df)
    errors = {e.row: e for e in _check(df, kinds, numbers)}
    for e in errors.values():
        log.warning("%s", e)
    n = len(df)
    out = {c: np.full(n, np.nan) for c in OUTPUT_COLUMNS if c not in ("acceptable", "reason")}
    out["acceptable"], out["reason"] = np.zeros(n, bool), np.full(n, "", dtype=object)
    for i, e in errors.items():
        out["reason"][i] = f"invalid input: {e.field}: {e.message}"
    bad = np.zeros(n, bool)
    bad[list(errors)] = True
    tasks = []
    for kind in MOORING_TYPES:
        rows = np.flatnonzero((kinds == kind) & ~bad)
        rows = rows[np.lexsort([numbers[c][rows] for c in reversed(DESIGN_KEY)])]
        for start in range(0, rows.size, batch_size):
            idx = rows[start:start + batch_size]
            tasks.append((kind, {c: v[idx] for c, v in numbers.items()}, idx))
    if workers > 1 and len(tasks) > 1:
        from fowt_mdo.study.workers import map_in_order

        results = map_in_order(_run_batch, [(kind, chunk, model_options)
                                            for kind, chunk, _ in tasks], workers)
    else:
        results = (_run_batch(kind, chunk, model_options) for kind, chunk, _ in tasks)
    for (_, _, idx), res in zip(tasks, results):
        for c, v in res.items():
            out[c][idx] = v
    extra = [c for c in df.columns if c not in INPUT_COLUMNS]
    return pd.DataFrame({**{c: df[c] for c in extra + list(INPUT_COLUMNS)}, **out}, index=df.index)


def _help_epilog() -> str:
    from fowt_mdo.study.spec import LINE_ANGLE_DEG

    angles = ", ".join(f"{v:g} {k}" for k, v in LINE_ANGLE_DEG.items())
    return "\n".join((
        "required columns (one row per design and sea state; other columns pass through):",
        f"  radius_m        hull radius [m], at most {MAX_HULL_RADIUS:g}",
        "  draft_m         draft [m], less than water_depth_m",
        f"  water_depth_m   water depth [m], at most {MAX_WATER_DEPTH:g}",
        f"  mooring         one of: {', '.join(MOORING_TYPES)}",
        "  line_tension_t  pretension per line at zero offset [t] (tonnes-force)",
        f"  line_angle_deg  line angle to the surface [deg], at most 90 (thesis: {angles})",
        "  hs_m            significant wave height [m]",
        "exit code: 0 every row evaluated, 1 some rows had bad input (each named by its line",
        "in the file, written with acceptable=False and the reason), 2 unusable input"))


def csv_line_numbers(path, n_rows: int) -> list[int]:
    """The line of the file on which each of the ``n_rows`` data rows starts (the header is
    line 1), skipping blank lines as ``pandas.read_csv`` does; ``row + 2`` if the file
    cannot be matched row for row."""
    import csv

    lines = []
    try:
        with open(path, newline="") as fh:
            reader = csv.reader(fh)
            next(reader, None)
            start = reader.line_num + 1
            for record in reader:
                if record and (len(record) > 1 or record[0].strip()):
                    lines.append(start)
                start = reader.line_num + 1
    except (OSError, UnicodeDecodeError, csv.Error):
        pass
    return lines if len(lines) == n_rows else [i + 2 for i in range(n_rows)]


def main(argv=None) -> int:
    """Command line: evaluate IN.csv, write OUT.csv; exit 1 if any row was bad, 2 on usage."""
    parser = console.OneLineParser(prog="fowt-evaluate", description=__doc__.splitlines()[0],
                           epilog=_help_epilog(), formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("input", help="CSV of designs (columns below)")
    parser.add_argument("--out", required=True, help="CSV to write")
    parser.add_argument("--backend", default="analytic", choices=("analytic", "bem"),
                        help="hydrodynamics backend")
    parser.add_argument("--workers", type=int, default=1,
                        help="processes to spread the batches over (default 1)")
    parser.add_argument("--physics", default="best", choices=("best", "thesis"),
                        help="physics convention (default best; thesis: Tracy's model)")
    parser.add_argument("--wind-speed", type=float, default=WIND_SPEED,
                        help=f"hub wind speed of the rotor's operating point [m/s] "
                             f"(default {WIND_SPEED:g})")
    args = parser.parse_args(argv)
    if args.workers < 1:
        print(f"error: --workers must be at least 1, got {args.workers}", file=sys.stderr)
        return 2
    try:
        from fowt_mdo.physics import conventions, turbine

        turbine.rotor_loads(conventions.resolve(args.physics)["rotor"], args.wind_speed)
    except ValueError as exc:
        print(f"error: --wind-speed: {exc}", file=sys.stderr)
        return 2
    console.log_to_terminal()
    log.setLevel(logging.ERROR)  # bad rows are reported below, once, as errors
    try:
        df = pd.read_csv(args.input)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        print(f"error: cannot read {args.input}: {exc}".splitlines()[0], file=sys.stderr)
        return 2
    missing = [c for c in INPUT_COLUMNS if c not in df.columns]
    if missing:
        print(f"error: {args.input}: missing column(s): {', '.join(missing)}", file=sys.stderr)
        return 2
    errors = check_rows(df)
    lines = csv_line_numbers(args.input, len(df)) if errors else []
    for e in errors:
        print(f"error: {args.input}: line {lines[e.row]}: {e.field}: {e.message}",
              file=sys.stderr)
    result = evaluate_designs(df, hydro_backend=args.backend, workers=args.workers,
                              physics=args.physics, wind_speed=args.wind_speed)
    try:
        result.to_csv(args.out, index=False)
    except OSError as exc:
        print(f"error: cannot write {args.out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    bad = f", {len(errors)} with bad input" if errors else ""
    print(f"{len(result)} rows evaluated, {int(result['acceptable'].sum())} acceptable{bad}: "
          f"wrote {args.out}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
