"""The application layer: the problem specification and what is run from it.

The :class:`Study` of a problem script (:mod:`.spec`, its checks :mod:`.spec_checks`) and
the model builder (:mod:`.model`);
what ``run_problem`` runs in a run folder (:mod:`.run`): NSGA-II, the thesis's grid
(:mod:`.grid`, :mod:`.sweep`) or the ten-case thesis campaign (:mod:`.campaign`, its cases
:mod:`.campaign_cases`, its report :mod:`.campaign_report`, :mod:`.campaign_notes` and
:mod:`.campaign_physics`, the thesis physics beside the best estimate);
table evaluation (:mod:`.evaluate`, ``fowt-evaluate``) and the comparison with the thesis
(:mod:`.thesis_comparison`, ``fowt-thesis``); the run's tables and plots (:mod:`.report`),
worker processes (:mod:`.workers`), logging and one-line errors (:mod:`.console`).

May import the layers below (optimise, components, recorders, physics), never
:mod:`fowt_mdo.cli`.
"""

from fowt_mdo.study.spec import Study

__all__ = ["Study"]
