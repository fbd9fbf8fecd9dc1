"""The thesis's whole full-factorial study: ten (class, depth, Hs) cases, one command.

``run_problem problems/thesis_study.py`` sweeps the thesis's grid for TLP, slack and taut
moorings at 200 m and Hs 6 and 10 m, and TLP and slack at 60 m, runs NSGA-II on
each case (population 100 x 40 generations, for the hypervolume comparison), evaluates the
thesis's named designs, all under both physics, the thesis's model (``physics="thesis"``)
and the best estimate (``"best"``), and writes ``report.md`` and ``counts.csv`` (the two
side by side) to ``runs/thesis_study/`` (see :mod:`fowt_mdo.study.campaign`).
``--radii 8,12 --volumes 3`` gives a quick look.

The best estimate runs with the incident wave at the hull's wall (``wall_wave="incident"``)
for now: the total wave's solve takes about a second a design, some ten hours for the
study's 71 000 evaluations on two cores; remove the override once it is fast (the report
names every override it ran with).
"""

from fowt_mdo.cli import run
from fowt_mdo.study.campaign import ThesisStudy

study = ThesisStudy("thesis_study", seed=1, workers=2, physics=("thesis", "best"),
                    physics_options={"wall_wave": "incident"})

if __name__ == "__main__":
    run(study)
