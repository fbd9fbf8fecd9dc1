"""SLSQP on the TLP in 10 m seas: the least nacelle acceleration under every constraint,
displacement <= the median displacement of the NSGA-II front and largest line tension <=
that front's median (issue 16).

The numbers below come from the NSGA-II record of ``problems/tlp_10m.py`` as it stands
(population 100, 60 generations, seed 1: 6000 evaluations, 100 designs on the Pareto set),
read by ``python benchmarks/make_slsqp_bounds.py runs/tlp_10m/record.h5``: the medians
9465.3 t and 1211.2 t, five starts from the Pareto set (the first within the bounds, the
others up to 62 % beyond them in displacement plus tension), and the one recorded design
within both bounds of least acceleration, 0.0937 g (re-evaluated when the script runs).
Regenerate them the same way if the model or the study changes.

``run_problem problems/tlp_10m_slsqp.py`` runs SLSQP from each start
(:class:`fowt_mdo.study.gradient.SLSQPStudy`) and writes ``slsqp.csv`` in
``runs/tlp_10m_slsqp/``.
"""

from fowt_mdo.cli import run
from fowt_mdo.study.gradient import SLSQPStudy

DISPLACEMENT_T = 9465.29840925193  # median of the Pareto set's displacement [t]
TENSION_T = 1211.2293973125325  # median of its largest static + 3 sigma tension [t]
STARTS = (  # (radius m, draft m, pretension t), nearest the bounds first
    (17.192280949674533, 9.903886072098896, 654.3393078641511),
    (16.898693102415855, 10.982566426241755, 623.3375974276182),
    (17.482953147315833, 7.46059741525123, 705.1392117155459),
    (16.35204016421579, 13.853614705898751, 569.1303986189646),
    (14.850890157848962, 21.636606361637387, 525.3622518052844),
)
BEST_NSGA2 = (17.192280949674533, 9.903886072098896, 654.3393078641511)

study = SLSQPStudy.beside(__file__, "tlp_10m.py", DISPLACEMENT_T, TENSION_T, STARTS,
                           BEST_NSGA2)

if __name__ == "__main__":
    run(study)
