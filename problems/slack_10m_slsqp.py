"""SLSQP on the slack catenary in 10 m seas: the least nacelle acceleration under every
constraint, displacement <= the median displacement of the NSGA-II front and largest line
tension <= that front's median (issue 16).

The numbers below come from the NSGA-II record of ``problems/slack_10m.py`` as it stands
(population 100, 60 generations, seed 1: 6000 evaluations, 54 designs on the Pareto set),
read by ``python benchmarks/make_slsqp_bounds.py runs/slack_10m/record.h5``: the medians
10392.5 t and 174.1 t, and five starts from the Pareto set (the first 0.01 % beyond the
bounds, the last 118 %). No recorded design meets both bounds (on this front a lower
displacement comes with a higher tension), so ``BEST_NSGA2`` is None: SLSQP's designs
are the only ones there. Regenerate them the same way if the model or the study changes.

``run_problem problems/slack_10m_slsqp.py`` runs SLSQP from each start
(:class:`fowt_mdo.study.gradient.SLSQPStudy`) and writes ``slsqp.csv`` in
``runs/slack_10m_slsqp/``.
"""

from fowt_mdo.cli import run
from fowt_mdo.study.gradient import SLSQPStudy

DISPLACEMENT_T = 10392.522785621592  # median of the Pareto set's displacement [t]
TENSION_T = 174.1409887297363  # median of its largest static + 3 sigma tension [t]
STARTS = (  # (radius m, draft m, pretension t), nearest the bounds first
    (18.009538055791054, 9.951621077985395, 38.22862343529634),
    (17.988896745739375, 10.09406956947612, 37.71902781970888),
    (18.093395821383208, 10.093047644421459, 30.00132038825302),
    (17.974761441858256, 9.838807121419347, 42.40310484615958),
    (17.902778353404692, 9.773187440680019, 51.994063750827415),
)
BEST_NSGA2 = None  # no recorded design within both bounds

study = SLSQPStudy.beside(__file__, "slack_10m.py", DISPLACEMENT_T, TENSION_T, STARTS,
                           BEST_NSGA2)

if __name__ == "__main__":
    run(study)
