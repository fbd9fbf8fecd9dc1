"""The thesis campaign's cases and where their results lie: the names that the campaign
(:mod:`fowt_mdo.study.campaign`) and its report (:mod:`fowt_mdo.study.campaign_report`,
:mod:`fowt_mdo.study.campaign_notes`) share.

The ten (class, depth, Hs) cases are those of Tracy (2007) listed in
``fowt_mdo/data/README.md``. A run folder holds, per case, ``<case>/sweep/`` (the
full-factorial sweep, :mod:`fowt_mdo.study.sweep`) and ``<case>/nsga2/`` (an NSGA-II run),
and once ``thesis_comparison.csv`` (the named thesis designs,
:mod:`fowt_mdo.study.thesis_comparison`).
"""

from __future__ import annotations

from pathlib import Path

#: the ten cases of the thesis's full-factorial study: (class, depth [m], Hs [m])
CASES = (("tlp", 200.0, 6.0), ("tlp", 200.0, 10.0), ("slack", 200.0, 6.0),
         ("slack", 200.0, 10.0), ("taut", 200.0, 6.0), ("taut", 200.0, 10.0),
         ("tlp", 60.0, 6.0), ("tlp", 60.0, 10.0), ("slack", 60.0, 6.0), ("slack", 60.0, 10.0))
#: pretension bounds of NSGA-II per class [t per line]: problems/*.py's, but TLP from 10 t
#: (not 100 t) so that the design space contains the sweep's grid (TLP levels from 12.9 t)
TENSION_BOUNDS_T = {"tlp": (10.0, 1400.0), "slack": (30.0, 150.0), "taut": (300.0, 1400.0)}
#: the task kinds: a case's sweep, a case's NSGA-II run, the named designs (no case)
SWEEP, NSGA2, COMPARISON = "sweep", "nsga2", "thesis_comparison"
#: the named designs' table in the run folder
COMPARISON_CSV = "thesis_comparison.csv"


def case_name(mooring: str, depth: float, hs: float) -> str:
    """Name of a case, as the problem scripts name it: ``tlp_6m``, ``slack_10m_60m``."""
    return f"{mooring}_{hs:g}m" + ("" if depth == 200.0 else f"_{depth:g}m")


def task_folder(run_dir: Path, kind: str, case) -> Path:
    """Where a task writes: ``<run_dir>/<case>/sweep``, ``.../nsga2`` or ``<run_dir>``."""
    return Path(run_dir) if case is None else Path(run_dir) / case_name(*case) / kind


def task_done(run_dir: Path, kind: str, case) -> bool:
    """True when the task's outputs exist (a resumed campaign skips it)."""
    folder = task_folder(run_dir, kind, case)
    if kind == SWEEP:
        return (folder / "summary.json").is_file()
    if kind == NSGA2:
        from fowt_mdo.recorders import RecordError, read_metadata

        try:
            return read_metadata(folder / "record.h5")["status"] == "complete"
        except RecordError:
            return False
    return (folder / COMPARISON_CSV).is_file()
