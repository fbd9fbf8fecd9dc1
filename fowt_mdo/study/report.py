"""Pareto tables, CSV and plots of a run record, in the thesis's units (g, t).

The record keeps SI units; here accelerations become g, masses tonnes and tensions
tonnes-force (N / (1000 g)), with the unit in the column name as in
:mod:`fowt_mdo.study.evaluate` (``nacelle_rms_acc_g``, ``displacement_t``, ...).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from fowt_mdo.constants import TONNE, G

logger = logging.getLogger(__name__)

#: record column -> (report column, factor from SI to the report unit)
REPORT_UNITS = {
    "radius": ("radius_m", 1.0),
    "draft": ("draft_m", 1.0),
    "line_tension": ("line_tension_t", 1.0 / (TONNE * G)),
    "nacelle_rms_acc": ("nacelle_rms_acc_g", 1.0 / G),
    "displacement": ("displacement_t", 1.0 / TONNE),
    "max_tension": ("max_tension_t", 1.0 / (TONNE * G)),
}
ACC, DISP, TENSION = "nacelle_rms_acc_g", "displacement_t", "max_tension_t"
_LABELS = {ACC: "nacelle RMS acceleration [g]", DISP: "displacement [t]",
           TENSION: "max line tension (static + 3\u03c3) [t]"}
#: file name -> (x, y) of the 2-D views of the front (Tracy 2007, chapter 5); the colour
#: is the third objective (:func:`colour_of`)
VIEWS = {"pareto_acc_vs_tension.png": (TENSION, ACC),
         "pareto_acc_vs_displacement.png": (DISP, ACC),
         "pareto_tension_vs_displacement.png": (DISP, TENSION)}
#: the text of a view with nothing to show
NOTHING = "no acceptable design: no Pareto front to show"


def report_table(cases: pd.DataFrame) -> pd.DataFrame:
    """Design variables and objectives of ``cases`` in report units.

    Parameters
    ----------
    cases : pandas.DataFrame
        Rows of :attr:`RunRecord.cases` (or ``.pareto``).

    Returns
    -------
    pandas.DataFrame
        ``case_id`` index, ``generation``, the :data:`REPORT_UNITS` columns and
        ``volume_m3``.
    """
    out = pd.DataFrame(index=cases.index)
    out["generation"] = cases["generation"]
    for col, (name, factor) in REPORT_UNITS.items():
        if col in cases:
            out[name] = cases[col] * factor
    if {"radius", "draft"} <= set(cases):
        out.insert(out.columns.get_loc("draft_m") + 1, "volume_m3",
                   np.pi * cases["radius"] ** 2 * cases["draft"])
    return out


def format_table(table: pd.DataFrame, *, digits: int = 4) -> str:
    """Fixed-width text of a report table, for the terminal.

    Every row of a float column prints with the same number of decimals: enough for
    ``digits`` significant digits of the column's largest value, and more (up to 4 more)
    where that would print two different values alike.
    """
    if table.empty:
        return "(no acceptable design on the front)"
    formats = {c: _fixed_decimals(table[c].to_numpy(float), digits) for c in table.columns
               if pd.api.types.is_float_dtype(table[c])}
    return table.to_string(formatters=formats)


def _fixed_decimals(values: np.ndarray, digits: int):
    finite = values[np.isfinite(values)]
    top = float(np.abs(finite).max()) if finite.size else 0.0
    decimals = max(0, digits - 1 - int(np.floor(np.log10(top)))) if top > 0 else digits - 1
    distinct = np.unique(finite).size
    for _ in range(4):
        if len({f"{v:.{decimals}f}" for v in finite}) == distinct:
            break
        decimals += 1
    return lambda v: f"{v:.{decimals}f}"


def markdown(table: pd.DataFrame, *, index: bool = False, digits: int = 4) -> str:
    """A GitHub markdown table (no extra dependency)."""
    t = table.reset_index() if index else table
    head = "| " + " | ".join(str(c) for c in t.columns) + " |"
    rule = "|" + "|".join("---" for _ in t.columns) + "|"
    body = ["| " + " | ".join(_cell(v, digits) for v in row) + " |"
            for row in t.itertuples(index=False)]
    return "\n".join([head, rule] + body)


def _cell(value, digits) -> str:
    if isinstance(value, (float, np.floating)):
        if not np.isfinite(value):
            return "–"
        return f"{value:.{digits}g}" if abs(value) < 1e5 else f"{value:.3e}"
    if value is None or (isinstance(value, str) and value == ""):
        return ""
    return str(value)


def colour_of(x: str, y: str) -> str:
    """The report column coloured in the view of ``y`` against ``x``: the objective on
    neither axis (the nacelle acceleration when both axes are design variables)."""
    rest = [c for c in (ACC, DISP, TENSION) if c not in (x, y)]
    return rest[0] if len(rest) == 1 else ACC


def plot_front(cases: pd.DataFrame, pareto: pd.DataFrame, folder, *, title: str = "") -> list:
    """PNG views of the Pareto front (:func:`front_figures`).

    Parameters
    ----------
    cases : pandas.DataFrame
        All evaluations (acceptable ones are drawn in grey behind the front).
    pareto : pandas.DataFrame
        The Pareto set.
    folder : str or pathlib.Path
        Where the PNGs go.
    title : str
        Figure title (problem name).

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    folder = Path(folder)
    return [_save(fig, folder / fname)
            for fname, fig in front_figures(cases, pareto, title=title).items()]


def front_figures(cases: pd.DataFrame, pareto: pd.DataFrame, *, title: str = "") -> dict:
    """The views of :func:`plot_front` as matplotlib figures, by file name.

    Each 2-D view (:data:`VIEWS`) plots two objectives, the Pareto set coloured by the
    third, over every acceptable design in grey; ``pareto_3d.png`` plots all three. With
    no acceptable design every figure holds only the text :data:`NOTHING`.
    """
    plt = _pyplot()
    front = report_table(pareto)
    cloud = report_table(cases[cases["acceptable"]]) if "acceptable" in cases else front
    figures = {}
    for fname, (x, y) in VIEWS.items():
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        figures[fname] = fig
        if front.empty:
            _nothing(ax, title)
            continue
        colour = colour_of(x, y)
        ax.scatter(cloud[x], cloud[y], s=8, c="0.8", label="acceptable designs")
        sc = ax.scatter(front[x], front[y], s=28, c=front[colour], cmap="viridis",
                        edgecolors="k", linewidths=0.4, label="Pareto set")
        fig.colorbar(sc, ax=ax, label=_LABELS[colour])
        ax.set(xlabel=_LABELS[x], ylabel=_LABELS[y], title=title)
        ax.legend(loc="best", fontsize="small")
    fig = plt.figure(figsize=(7.0, 5.6))
    figures["pareto_3d.png"] = fig
    if front.empty:
        _nothing(fig.add_subplot(), title)
        return figures
    ax = fig.add_subplot(projection="3d")
    sc = ax.scatter(front[DISP], front[TENSION], front[ACC], c=front[ACC], cmap="viridis",
                    s=24, depthshade=False)
    ax.set(xlabel=_LABELS[DISP], ylabel=_LABELS[TENSION], zlabel=_LABELS[ACC], title=title)
    fig.colorbar(sc, ax=ax, label=_LABELS[ACC], shrink=0.7)
    return figures


def _nothing(ax, title: str) -> None:
    """An empty view: the text :data:`NOTHING` instead of axes with made-up ranges."""
    ax.set_axis_off()
    ax.text(0.5, 0.5, NOTHING, ha="center", va="center", transform=ax.transAxes)
    ax.set_title(title)


def _pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (imported when first plotting)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    logger.debug("wrote %s", path)
    return path


#: the four views of a sweep (Tracy 2007, chapter 5): (x, y) report columns of each panel
PANELS = ((DISP, ACC), (TENSION, ACC), (DISP, TENSION), ("radius_m", "draft_m"))
_LABELS.update({"radius_m": "radius [m]", "draft_m": "draft [m]"})


def plot_panels(table: pd.DataFrame, path, *, title: str = "") -> Path:
    """Four panels of designs (report units), each coloured by :func:`colour_of` its axes.

    Parameters
    ----------
    table : pandas.DataFrame
        A report table (:func:`report_table`): e.g. every acceptable design of a sweep,
        or its Pareto set alone.
    path : str or pathlib.Path
        PNG to write.
    title : str
        Figure title.

    Returns
    -------
    pathlib.Path
    """
    plt = _pyplot()

    fig, axes = plt.subplots(2, 2, figsize=(10.0, 8.0), layout="constrained")
    for ax, (x, y) in zip(axes.ravel(), PANELS):
        if table.empty:
            _nothing(ax, "")
            continue
        colour = colour_of(x, y)
        sc = ax.scatter(table[x], table[y], s=12, c=table[colour], cmap="viridis",
                        edgecolors="k", linewidths=0.2)
        ax.set(xlabel=_LABELS[x], ylabel=_LABELS[y])
        fig.colorbar(sc, ax=ax, label=_LABELS[colour])
    fig.suptitle(f"{title} ({len(table)} designs)" if title else f"{len(table)} designs")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    logger.debug("wrote %s", path)
    return Path(path)


def plot_class_comparison(tables: dict, path, *, title: str = "") -> Path:
    """Acceleration against static + 3 sigma tension of several classes in one plot.

    The class comparison of Tracy's figures 9 and 10: every acceptable design of each
    class, one colour per class.

    Parameters
    ----------
    tables : dict
        ``{label: report table}``, e.g. ``{"TLP 200 m": ..., "slack 200 m": ...}``.
    path : str or pathlib.Path
        PNG to write.
    title : str
        Figure title.

    Returns
    -------
    pathlib.Path
    """
    plt = _pyplot()

    fig, ax = plt.subplots(figsize=(7.0, 5.0))
    markers = "os^Dvx+*"
    for k, (label, table) in enumerate(tables.items()):
        ax.scatter(table[TENSION], table[ACC], s=10, marker=markers[k % len(markers)],
                   label=f"{label} ({len(table)})", alpha=0.7)
    ax.set(xlabel=_LABELS[TENSION], ylabel=_LABELS[ACC], title=title)
    ax.legend(loc="best", fontsize="small")
    return _save(fig, Path(path))
