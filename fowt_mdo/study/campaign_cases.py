"""The thesis campaign's cases, physics and where their results lie: the names that the
campaign (:mod:`fowt_mdo.study.campaign`) and its report (:mod:`fowt_mdo.study.campaign_report`,
:mod:`fowt_mdo.study.campaign_physics`, :mod:`fowt_mdo.study.campaign_notes`) share.

The ten (class, depth, Hs) cases are those of Tracy (2007) listed in
``fowt_mdo/data/README.md``. Every case is run under each physics of the study
(:mod:`fowt_mdo.physics.conventions`: ``"thesis"``, Tracy's model, and ``"best"``, the best
estimate). Layout of a run folder:

- thesis physics, today's layout unchanged (so a run folder made before the physics switch,
  which was the thesis's model, resumes): ``<case>/sweep/`` (the full-factorial sweep,
  :mod:`fowt_mdo.study.sweep`), ``<case>/nsga2/`` (an NSGA-II run) and
  ``thesis_comparison.csv`` (the named thesis designs,
  :mod:`fowt_mdo.study.thesis_comparison`);
- any other physics ``P`` beside it, under ``P/``: ``<case>/P/sweep/``, ``<case>/P/nsga2/``
  and ``P/thesis_comparison.csv``.

A task's kind says both: ``"sweep"`` (thesis physics) or ``"best/sweep"`` (:func:`task_kind`,
:func:`split_kind`), so a task is still ``(kind, case, units)`` and its folder is the kind's
path under the case (:func:`task_folder`). The columns of the report's tables follow the
same rule: a name as before is the thesis physics', the same name with ``_best`` the best
estimate's (:func:`suffix`).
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
#: the physics whose results keep the folder layout and column names of before the switch
REFERENCE_PHYSICS = "thesis"
#: the stability convention of the sweeps' records and the NSGA-II runs under every
#: physics (the fronts and hypervolumes): the whole system's, as before the physics switch,
#: so that the fronts of the two physics are compared under one convention (the counts come
#: under both conventions from each sweep)
FRONT_CONVENTION = "system"


def case_name(mooring: str, depth: float, hs: float) -> str:
    """Name of a case, as the problem scripts name it: ``tlp_6m``, ``slack_10m_60m``."""
    return f"{mooring}_{hs:g}m" + ("" if depth == 200.0 else f"_{depth:g}m")


def task_kind(base: str, physics: str = REFERENCE_PHYSICS) -> str:
    """The kind of a task of ``base`` kind (:data:`SWEEP`, ...) under ``physics``."""
    return base if physics == REFERENCE_PHYSICS else f"{physics}/{base}"


def split_kind(kind: str) -> tuple:
    """``(base, physics)`` of a task's kind (inverse of :func:`task_kind`)."""
    physics, _, base = kind.rpartition("/")
    return base, physics or REFERENCE_PHYSICS


def suffix(physics: str) -> str:
    """Suffix of a physics' columns: ``""`` for the thesis physics, ``"_best"``."""
    return "" if physics == REFERENCE_PHYSICS else f"_{physics}"


def task_folder(run_dir: Path, kind: str, case) -> Path:
    """Where a task writes: ``<run_dir>/<case>/sweep``, ``<run_dir>/<case>/best/nsga2``,
    ``<run_dir>`` or ``<run_dir>/best`` (the named designs)."""
    base, physics = split_kind(kind)
    folder = Path(run_dir) if case is None else Path(run_dir) / case_name(*case)
    if physics != REFERENCE_PHYSICS:
        folder = folder / physics
    return folder if case is None else folder / base


def task_done(run_dir: Path, kind: str, case) -> bool:
    """True when the task's outputs exist (a resumed campaign skips it)."""
    folder = task_folder(run_dir, kind, case)
    base, _ = split_kind(kind)
    if base == SWEEP:
        return (folder / "summary.json").is_file()
    if base == NSGA2:
        from fowt_mdo.recorders import RecordError, read_metadata

        try:
            return read_metadata(folder / "record.h5")["status"] == "complete"
        except RecordError:
            return False
    return (folder / COMPARISON_CSV).is_file()
