"""The Pareto explorer: one self-contained ``explorer.html`` per run folder.

The page opens from disk with no server and no network: plotly.js (shipped by plotly's
Python package) is inlined, and so are the data, as gzip-compressed JSON in base64, which
the browser inflates itself (``DecompressionStream``). It shows the front in the thesis's
views (each pair of objectives coloured by the third, :data:`fowt_mdo.study.report.VIEWS`,
and the 3-D view coloured by the hull radius, no axis repeated), the acceptable designs off
the front faint behind it and the unacceptable ones on request, the thesis's named designs
and, on a study's page, each case's sweep and NSGA-II fronts together; a card per design on
click (:mod:`fowt_mdo.study.explorer_data` recorded what it draws), sliders per objective
and design variable, and a table of the visible front that sorts and downloads as CSV.
The page's JavaScript is ``explorer_app.js`` (views, filters), ``explorer_card.js`` (the
card) and ``explorer_table.js`` (table, CSV, start-up) beside this module, filled into the
template ``explorer_template.html``.

Decisions:

- Everything drawn comes from ``record.h5`` (cases, front, the ``/explorer`` group); a
  record without that group gives cards that say so. The front's values are those of
  ``pareto.csv`` (:func:`fowt_mdo.study.report.report_table`) at full precision.
- The faint background is decimated, never the front nor the named designs: at most
  :data:`BACKGROUND_MAX` acceptable and :data:`UNACCEPTABLE_MAX` unacceptable designs per
  page, shared among its runs by their sizes, chosen by :func:`decimate` so that the
  cloud keeps its extent; the page says how many it draws of how many.
- Background values are rounded to :data:`DIGITS` significant digits, card curves too
  (what a plot can show); the front and the named designs keep every digit.
- A run without an acceptable design gets a page that says so, with the reasons, instead
  of empty axes.
"""

from __future__ import annotations

import base64
import gzip
import json
import logging
import re
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from fowt_mdo.constants import TONNE, G
from fowt_mdo.physics.criteria import CONSTRAINT_NAMES, FLAG_NAMES
from fowt_mdo.study import report

logger = logging.getLogger(__name__)

PAGE = "explorer.html"
RECORD = "record.h5"
#: the most faint points a page draws: acceptable designs off the front, unacceptable ones
BACKGROUND_MAX, UNACCEPTABLE_MAX = 20000, 10000
#: rows of a source held while its record is read, in multiples of those limits
#: (:func:`_bounded`)
HELD = 5
#: significant digits of the background's values and the cards' curves
DIGITS = 5
#: filters of the page: objectives and design variables (report columns)
QUANTITIES = (report.ACC, report.DISP, report.TENSION, "radius_m", "draft_m", "line_tension_t")
#: the record's card series in the page's units: (label, unit, factor from the record's SI)
SERIES_UNITS = {"surge": ("surge", "m/m", 1.0), "heave": ("heave", "m/m", 1.0),
                "pitch": ("pitch", "deg/m", 180.0 / np.pi),
                "nacelle_acc": ("nacelle acceleration", "g/m", 1.0 / G),
                "tension_windward": ("windward line tension", "t/m", 1.0 / (TONNE * G)),
                "tension_leeward": ("leeward line tension", "t/m", 1.0 / (TONNE * G))}
#: the quantities' names in the views' titles
SHORT = {report.ACC: "acceleration", report.DISP: "displacement", report.TENSION: "max tension",
         "radius_m": "radius", "draft_m": "draft", "line_tension_t": "pretension"}
_MARGINS = [f"margin_{c}" for c in CONSTRAINT_NAMES]
_FLAGS = [f"flag_{c}" for c in FLAG_NAMES]
#: the page's template and scripts, package data beside this module (the last one starts it)
_TEMPLATE = "explorer_template.html"
_SCRIPTS = ("explorer_app.js", "explorer_card.js", "explorer_table.js")


@dataclass(frozen=True)
class Source:
    """One run shown on a page: its record, a label, and (on a study's page) its case."""

    record: Path
    label: str
    case: str = ""
    physics: str = ""


def kind_of(metadata: dict) -> str:
    """``"nsga2"`` or ``"sweep"``: which driver wrote the record (NSGA-II has a population)."""
    return "nsga2" if "pop_size" in metadata.get("driver", {}) else "sweep"


def write_explorer(run_dir, *, title: str | None = None) -> dict:
    """``explorer.html`` of the run folder ``run_dir`` (its ``record.h5``); return
    :func:`build_page`'s summary."""
    from fowt_mdo.recorders import read_metadata

    run_dir = Path(run_dir)
    name = read_metadata(run_dir / RECORD)["problem"]
    return build_page([Source(run_dir / RECORD, name)], run_dir / PAGE, title=title or name)


def study_sources(plan, run_dir) -> list:
    """``(Source, Study)`` of every record of the thesis study ``plan``
    (:class:`fowt_mdo.study.campaign.ThesisStudy`) in ``run_dir``: each case's sweep and
    NSGA-II run under each physics, labelled ``case · search · physics``."""
    from fowt_mdo.study.campaign_cases import NSGA2, SWEEP, case_name, task_folder, task_kind

    out = []
    for physics in plan.physics:
        for case in plan.cases:
            for base, what in ((SWEEP, "sweep"), (NSGA2, "NSGA-II")):
                record = task_folder(run_dir, task_kind(base, physics), case) / RECORD
                if record.is_file():
                    name = case_name(*case)
                    out.append((Source(record, f"{name} · {what} · {physics}", case=name,
                                       physics=physics), plan.case_study(*case, physics)))
    return out


def write_study_explorer(plan, run_dir, *, record_cards: bool = False) -> dict:
    """The thesis study's one page, ``<run_dir>/explorer.html``: every case's sweep and
    NSGA-II fronts, with filters by mooring class, case, physics and search (decision: one
    page for the study rather than one per case folder, so that classes and the two
    searches compare on one page, and plotly.js is not copied forty times). With
    ``record_cards`` the complete records get their card data first
    (:func:`fowt_mdo.study.explorer_data.record_card_data`; the campaign's NSGA-II runs do
    not write it themselves). Raises :class:`fowt_mdo.recorders.RecordError` when the
    folder holds no record of the study."""
    from fowt_mdo.recorders import RecordError, read_metadata
    from fowt_mdo.study.explorer_data import record_card_data

    pairs = study_sources(plan, run_dir)
    if not pairs:
        raise RecordError(f"{run_dir} holds no record of the study {plan.name}")
    if record_cards:
        for source, study in pairs:
            if read_metadata(source.record)["status"] == "complete":
                record_card_data(source.record, study)
    return build_page([s for s, _ in pairs], Path(run_dir) / PAGE, title=plan.name)


def build_page(sources, path, *, title: str) -> dict:
    """Write the page of ``sources`` (:class:`Source`) to ``path``.

    Returns
    -------
    dict
        ``path``, ``bytes`` (page size), ``seconds`` (build time), ``front`` (designs on the
        fronts), ``cases`` (evaluations in the records).
    """
    t0 = time.perf_counter()
    data = page_data(sources, title=title)
    blob = json.dumps(data, separators=(",", ":"), allow_nan=False).encode()
    packed = base64.b64encode(gzip.compress(blob, compresslevel=6, mtime=0)).decode()
    html = _fill(_read(_TEMPLATE), {"TITLE": _escape(title), "PLOTLY": _plotly_js(),
                                    "APP": "\n".join(_read(name) for name in _SCRIPTS),
                                    "DATA": packed})
    path = Path(path)
    path.write_text(html, encoding="utf-8")
    info = {"path": path, "bytes": path.stat().st_size, "seconds": time.perf_counter() - t0,
            "front": sum(len(s["front"]["case_id"]) for s in data["sources"]),
            "cases": sum(s["n_cases"] for s in data["sources"])}
    logger.debug("wrote %s (%.1f MB, %d front designs of %d evaluations, %.1f s)", path,
                info["bytes"] / 1e6, info["front"], info["cases"], info["seconds"])
    return info


def page_data(sources, *, title: str) -> dict:
    """The JSON the page reads: labels, views, filters and one entry per source."""
    from fowt_mdo.recorders import read_run

    runs = [read_run(s.record, cases=False) for s in sources]
    scans = [_scan(s.record, run) for s, run in zip(sources, runs)]
    sizes = [scan["n_acceptable"] - len(run.pareto) for scan, run in zip(scans, runs)]
    bad = [scan["n"] - scan["n_acceptable"] for scan in scans]
    entries = [_source(s, run, scan, _share(BACKGROUND_MAX, sizes, k),
                       _share(UNACCEPTABLE_MAX, bad, k))
               for k, (s, run, scan) in enumerate(zip(sources, runs, scans))]
    labels = {**report._LABELS, "line_tension_t": "pretension per line [t]"}
    return {"title": title, "sources": entries, "quantities": list(QUANTITIES),
            "labels": {q: labels[q] for q in QUANTITIES}, "short": SHORT,
            "views": [{"x": x, "y": y, "colour": report.colour_of(x, y)}
                      for x, y in report.VIEWS.values()],
            "view3d": {"x": report.DISP, "y": report.TENSION, "z": report.ACC,
                       "colour": "radius_m"},
            "margins": _MARGINS, "flags": _FLAGS, "nothing": report.NOTHING}


def _share(total: int, sizes: list, k: int) -> int:
    """Source ``k``'s part of ``total`` points, in proportion to ``sizes``."""
    return int(np.ceil(total * sizes[k] / max(1, sum(sizes))))


def _scan(record, run) -> dict:
    """One pass over the record's slices (:func:`fowt_mdo.recorders.iter_cases`): the
    cases counted, the page's columns of the acceptable designs off the front and of the
    unacceptable ones (finite rows, ~80 bytes a design, not every output of every case),
    and the tally of the reasons."""
    from fowt_mdo.recorders import iter_cases
    from fowt_mdo.study.sweep import reason_tally

    n, n_ok, off, unacceptable, tallies = 0, 0, [], [], []
    for part in iter_cases(record):
        n += len(part)
        ok = part["acceptable"].to_numpy(bool)
        n_ok += int(ok.sum())
        off = _bounded(off + [_finite(part[ok & ~part.index.isin(run.pareto.index)])],
                       BACKGROUND_MAX)
        unacceptable = _bounded(unacceptable + [_finite(part[~ok])], UNACCEPTABLE_MAX)
        tallies.append(reason_tally(part["reason"]))
    reasons = tallies[0] if len(tallies) == 1 else (
        pd.concat(tallies).groupby(level=0, sort=False).sum()
        .sort_values(ascending=False, kind="stable"))
    return {"n": n, "n_acceptable": n_ok, "off": pd.concat(off), "reasons": reasons,
            "unacceptable": pd.concat(unacceptable)}


def _bounded(tables: list, limit: int) -> list:
    """``tables`` as they are while they hold at most ``HELD`` x ``limit`` rows; past that,
    decimated (:func:`decimate`) to ``limit`` rows: the page draws at most ``limit`` of a
    source, so a record of any size is read with bounded memory. A run of fewer rows (every
    NSGA-II run, the thesis's sweeps) is never decimated here: its page is as before."""
    if sum(len(t) for t in tables) <= HELD * limit:
        return tables
    table = pd.concat(tables)
    keep = decimate(table[[report.ACC, report.DISP, report.TENSION]].to_numpy(float), limit)
    return [table.iloc[keep]]


def _finite(cases: pd.DataFrame) -> pd.DataFrame:
    """The page's report columns of ``cases``, rows with every value finite."""
    table = report.report_table(cases)[list(QUANTITIES)]
    return table[np.isfinite(table.to_numpy(float)).all(axis=1)]


def _source(source: Source, run, scan: dict, n_background: int, n_unacceptable: int) -> dict:
    from fowt_mdo.study.explorer_data import read_cards

    front = report.report_table(run.pareto)
    for col in _MARGINS + _FLAGS:
        front[col] = run.pareto[col] if col in run.pareto else np.nan
    spec = run.metadata["specification"]
    return {
        "label": source.label, "kind": kind_of(run.metadata),
        "case": source.case or run.metadata["problem"],
        "physics": source.physics or spec.get("physics", "thesis"),
        "mooring": spec.get("mooring", ""), "depth_m": spec.get("water_depth"),
        "hs_m": spec.get("hs"), "n_cases": scan["n"],
        "n_acceptable": scan["n_acceptable"],
        "front": _columns(front.reset_index(), digits=None),
        "background": _cloud(scan["off"], n_background),
        "n_background": scan["n_acceptable"] - len(run.pareto),
        "unacceptable": _cloud(scan["unacceptable"], n_unacceptable),
        "n_unacceptable": scan["n"] - scan["n_acceptable"],
        "reasons": {k: int(v) for k, v in scan["reasons"].head(6).items()} if front.empty else {},
        "cards": _cards(read_cards(source.record)),
    }


def _cloud(table: pd.DataFrame, limit: int) -> dict:
    """A decimated set of designs (:func:`_finite` rows, rounded): the faint background."""
    keep = decimate(table[[report.ACC, report.DISP, report.TENSION]].to_numpy(float), limit)
    return _columns(table.iloc[keep].reset_index(), digits=DIGITS)


def decimate(points: np.ndarray, limit: int, *, bins: int = 48, seed: int = 0) -> np.ndarray:
    """Indices (sorted) of at most ``limit`` rows of ``points`` (n, k) that keep the cloud's
    extent: one row of every occupied cell of a ``bins``-per-axis grid over the rows'
    range first (the outliers and the edges), then rows drawn at random (seeded) to fill up
    to ``limit``; every row when there are no more than ``limit``."""
    n = len(points)
    if n <= limit:
        return np.arange(n)
    lo, hi = points.min(axis=0), points.max(axis=0)
    cell = np.floor((points - lo) / np.where(hi > lo, hi - lo, 1.0) * (bins - 1e-9))
    key = np.ravel_multi_index(cell.astype(np.int64).T, (bins,) * points.shape[1])
    rng = np.random.default_rng(seed)
    first = np.unique(key, return_index=True)[1]
    if first.size >= limit:
        return np.sort(rng.choice(first, limit, replace=False))
    rest = np.setdiff1d(np.arange(n), first)
    return np.sort(np.concatenate([first, rng.choice(rest, limit - first.size, replace=False)]))


def _cards(group) -> dict:
    """Card data by case id (the front) and the named designs, in the page's units; or the
    text of what is missing."""
    if group is None:
        return {"missing": "this record holds no card data (it was written before the explorer "
                           "existed, or its end-of-run step did not run): RAOs, wave spectrum, "
                           "line shapes and the named designs are missing"}
    a, attrs = group["arrays"], group["attrs"]
    ids = a["case_id"]
    if "rao" not in a:  # an empty front and no named design of the class
        return {"by_case": {}, "named": [], "omega": [], "series": [], "figures": []}
    series = [name for name, _, _ in attrs["series"]]
    rao = a["rao"] * np.array([SERIES_UNITS[name][2] for name in series])[None, :, None]
    cards = [{"rao": _round(rao[i], DIGITS), "spectrum": _round(a["spectrum"][i], DIGITS),
              "lines": _round(np.moveaxis(a["lines"][i], -1, -2), DIGITS),
              "hull": _round(a["hull"][i].T, DIGITS), "ballast": _round(a["ballast"][i].T, DIGITS),
              "tower": _round(a["tower"][i].T, DIGITS), "figures": _round(a["figures"][i], None)}
             for i in range(len(ids))]
    if "time_domain" in a:  # a later step's ratios, named by the group's attribute
        for card, row in zip(cards, a["time_domain"]):
            card["time_domain"] = dict(zip(attrs["time_domain"], _round(row, None)))
    named = []
    for i in np.flatnonzero(ids < 0):
        r, d, t0 = (float(v) for v in a["design"][i])
        acc, disp, tension = a["objectives"][i] / np.array([G, TONNE, TONNE * G])
        values = {"radius_m": r, "draft_m": d, "volume_m3": np.pi * r**2 * d,
                  "line_tension_t": t0, report.ACC: acc, report.DISP: disp,
                  report.TENSION: tension}
        named.append({"name": str(a["name"][i]), "card": cards[i],
                      "values": dict(zip(values, _round(list(values.values()), None))),
                      "margins": _round(a["margins"][i], None), "flags": _round(a["flags"][i], None),
                      "acceptable": bool(a["acceptable"][i]), "reason": str(a["reason"][i])})
    return {"by_case": {str(int(c)): cards[i] for i, c in enumerate(ids) if c >= 0},
            "named": named, "omega": _round(a["omega"], None),
            "series": [list(SERIES_UNITS[name][:2]) for name in series],
            "figures": attrs["figures"]}


def _columns(table: pd.DataFrame, *, digits) -> dict:
    """Column name -> list of values (numbers rounded to ``digits``, None where not finite)."""
    out = {}
    for col in table.columns:
        values = table[col].to_numpy()
        out[col] = (_round(values, digits) if values.dtype.kind == "f"
                    else [v.item() if hasattr(v, "item") else v for v in values])
    return out


def _round(values, digits):
    """Nested lists of ``values`` with ``digits`` significant digits (None: all), None for
    values that are not finite (JSON has no NaN)."""
    a = np.array(values, dtype=float)
    if digits is not None:
        nonzero = np.isfinite(a) & (a != 0.0)
        scale = 10.0 ** (digits - 1 - np.floor(np.log10(np.abs(a[nonzero]))))
        a[nonzero] = np.round(a[nonzero] * scale) / scale
    return np.where(np.isfinite(a), a, None).tolist()


def _read(name: str) -> str:
    return resources.files("fowt_mdo.study").joinpath(name).read_text(encoding="utf-8")


def _plotly_js() -> str:
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def _fill(template: str, values: dict) -> str:
    """``template`` with every ``{{KEY}}`` of ``values`` replaced, in one pass (the inserted
    text, plotly.js and the data, is not scanned again)."""
    pattern = re.compile(r"\{\{(" + "|".join(map(re.escape, values)) + r")\}\}")
    return pattern.sub(lambda m: values[m.group(1)], template)


def _escape(text: str) -> str:
    return (text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;"))
