"""Slack catenary moorings, 200 m depth, open-ocean sea state Hs = 10 m.

Design space of Tracy (2007): radius 4-22 m, draft 2-50 m (the 2000-15000 m^3 volume range
is a constraint); pretension 30-150 t per line; line angle 45 deg (the class default).
"""

from fowt_mdo.cli import run
from fowt_mdo.study import Study

study = Study(
    "slack_10m", mooring="slack", water_depth=200.0, hs=10.0,
    radius=(4.0, 22.0), draft=(2.0, 50.0), line_tension_t=(30.0, 150.0),
    pop_size=100, generations=60, seed=1,
)

if __name__ == "__main__":
    run(study)
