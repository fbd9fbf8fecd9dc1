"""Problem specification and the applications built on it: the :class:`Study` of a problem
script (:mod:`.spec`), table evaluation with worker processes (:mod:`.evaluate`,
:mod:`.workers`), the model builder (:mod:`.model`), the thesis's grid and sweeps
(:mod:`.grid`, :mod:`.sweep`), the thesis campaign and its report (:mod:`.campaign`,
:mod:`.campaign_report`, :mod:`.campaign_notes`), the comparison with the thesis
(:mod:`.thesis_comparison`), the run's tables and plots (:mod:`.report`)."""

from fowt_mdo.study.spec import Study

__all__ = ["Study"]
