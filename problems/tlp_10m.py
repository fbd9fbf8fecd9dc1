"""Tension-leg platform (vertical tendons), 200 m depth, open-ocean sea state Hs = 10 m.

Design space of Tracy (2007): radius 4-22 m, draft 2-50 m (the 2000-15000 m^3 volume range
is a constraint); pretension 20-1400 t per line (the sweep's Pareto TLPs reach down to 70 t); line angle 90 deg.
"""

from fowt_mdo.cli import run
from fowt_mdo.study import Study

study = Study(
    "tlp_10m", mooring="tlp", water_depth=200.0, hs=10.0,
    radius=(4.0, 22.0), draft=(2.0, 50.0), line_tension_t=(20.0, 1400.0),
    pop_size=100, generations=60, seed=1,
)

if __name__ == "__main__":
    run(study)
