"""Named constants of the study, each with its source.

Every physical constant of the project lives here once. A study may override the
ones that are model inputs (they are exposed as OpenMDAO inputs or options).

Sources
-------
[T]  C. Tracy, *Parametric Design of Floating Wind Turbines*, S.M. thesis, MIT, 2007.
[J]  J. Jonkman et al., *Definition of a 5-MW Reference Wind Turbine for Offshore System
     Development*, NREL/TP-500-38060, 2009.
[R]  ``fowt_mdo/data/README.md`` (the constants that reproduce [T]'s closed-form numbers;
     evidence in ``fowt_mdo/data/thesis_example.yaml``, ``inferred_constants``).
"""

from __future__ import annotations

import numpy as np

#: gravitational acceleration [m/s^2] (standard gravity)
G = 9.80665
#: sea water density [kg/m^3]; [R]: probable value of [T]
RHO_WATER = 1025.0
#: air density [kg/m^3]; [J] section 2 (used for the aerodynamic damping estimate)
RHO_AIR = 1.225
#: steel density [kg/m^3]
RHO_STEEL = 7850.0
#: steel shell plate thickness [m]; 15 mm x 7850 kg/m^3 = 117.75 kg/m^2 reproduces [T]'s 326 t
SHELL_THICKNESS = 0.015
#: steel shell areal density [kg/m^2]
STEEL_AREAL_DENSITY = RHO_STEEL * SHELL_THICKNESS
#: concrete ballast density [kg/m^3]; 2.5 x 1025 reproduces every tabulated ballast height [R]
RHO_CONCRETE = 2562.5
#: platform freeboard [m], [T] table 2
FREEBOARD = 5.0

#: metric tonne [kg]
TONNE = 1000.0

#: number of mooring lines [T]: eight identical lines in four pairs, 90 deg apart
N_LINES = 8
#: lines per pair (the two lines of a pair share fairlead and anchor azimuth)
LINES_PER_GROUP = 2
#: azimuths of the four groups [deg]; 180 = windward (upwind, wind and waves along +x)
GROUP_AZIMUTHS_DEG = (180.0, 0.0, 90.0, 270.0)
#: index of the windward and leeward group in GROUP_AZIMUTHS_DEG
WINDWARD_GROUP = 0
LEEWARD_GROUP = 1
#: minimum breaking load of every line [N]: 3050 t, [T] section 2.4.4
LINE_BREAKING_LOAD = 3050.0 * TONNE * G

#: turbine rotor thrust at 11 m/s [N], [T] table 2
ROTOR_THRUST = 800.0e3
#: hub height above the still water line [m], [T] and [J]
HUB_HEIGHT = 90.0
#: wind speed of the operating point [m/s], [T] table 2 (maximum thrust)
WIND_SPEED = 11.0

#: constraint limits, [T] section 2.4
TOWING_C55_MIN = 7.0e7          # N m/rad
OPERATING_C55_MIN = 4.2e8       # N m/rad
MAX_DYNAMIC_PITCH_DEG = 10.0    # static + k sigma
DYNAMIC_PITCH_SIGMA = 1.0       # k: [T] writes 3 but evaluates 1 everywhere
MAX_STATIC_PITCH_DEG = 5.0      # [T] section 5.2.1 (slack designs)
LINE_SAFETY_FACTOR = 2.0
TENSION_SIGMA = 3.0             # static + 3 sigma
SLAMMING_SIGMA = 3.0
VOLUME_MIN = 2000.0             # m^3, [T] design space
VOLUME_MAX = 15000.0            # m^3

#: default frequency grid of the dynamics [rad/s]: covers the wave spectra of Hs 6 and 10 m
#: (99.9 % of their variance) and the heave/pitch resonances of the stiffest TLPs
OMEGA_MIN = 0.05
OMEGA_MAX = 4.0
N_OMEGA = 80


#: points of each design's resolved frequency grid in the best-estimate physics
#: (:mod:`fowt_mdo.physics.spectral_grid`; 40 % uniform on the base grid's band, the rest at
#: the three coupled resonances): every RMS value of 1200 random rows within 5e-4 of an
#: 8000-point reference (160 points: the same to 1e-5; 96: 5e-4), benchmarks/results_grid.md
N_RESOLVED = 120
#: the base grid of the resolved physics, the frequencies the coefficients are solved at
#: before they are interpolated onto each design's resolved grid: (upper end [rad/s], step)
#: of each band from OMEGA_MIN. Steps of 0.05 rad/s to 2 rad/s, where the coefficients
#: turn with the transition from deep to finite depth (k h ~ 1 near 0.2 rad/s in 200 m)
#: and with k a, 0.1 above, where they are smooth or the spectra carry ~1e-3 of the
#: variance: 60 points give the 80-point grid's RMS values to 1e-5 (49 points: pitch 3e-3),
#: benchmarks/results_grid.md
RESOLVED_BASE_STEPS = ((2.0, 0.05), (OMEGA_MAX, 0.1))

#: Morison drag coefficients of the hull in the best-estimate physics: side (transverse
#: flow past the cylinder) and keel (axial flow on the flat end disc). The values of the
#: independent RAFT comparison (issue 13; RAFT's NREL 5 MW spar examples use Cd 0.8 on
#: the column and 0.6 on its end); DNV-RP-C205 (2019) figure 6-6 gives 0.65-1.05 for a
#: circular cylinder at post-critical Reynolds numbers, smooth to rough (marine growth)
DRAG_CD_SIDE = 0.8
DRAG_CD_KEEL = 0.6


def default_omega(n: int = N_OMEGA, lo: float = OMEGA_MIN, hi: float = OMEGA_MAX) -> np.ndarray:
    """Return the default frequency grid [rad/s] (uniform, ``n`` points)."""
    return np.linspace(lo, hi, n)


def resolved_base_omega() -> np.ndarray:
    """The base grid of the resolved physics [rad/s] (:data:`RESOLVED_BASE_STEPS`, 60 points)."""
    parts, lo = [], OMEGA_MIN
    for hi, step in RESOLVED_BASE_STEPS:
        parts.append(np.linspace(lo, hi, int(round((hi - lo) / step)) + 1)[:-1])
        lo = hi
    return np.append(np.concatenate(parts), OMEGA_MAX)


#: degrees of freedom, in the order of every 6-vector and 6x6 matrix
DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
SURGE, SWAY, HEAVE, ROLL, PITCH, YAW = range(6)

MOORING_TYPES = ("tlp", "slack", "taut")

#: range the model accepts (beyond it inputs are rejected as invalid, with a message):
#: the finite-depth hydrodynamics grows its number of modes with depth/radius, and a
#: 1e9 m depth would ask for tens of GB; floating wind sites reach about 1500 m
MAX_WATER_DEPTH = 3000.0  # m
MAX_HULL_RADIUS = 100.0   # m

#: line material of each mooring type: names in MoorPy 1.3's MoorProps_default.yaml
#: (``moorpy.helpers.getLineProps``); choice and resulting EA / weight in fowt_mdo.physics.mooring.lines.
#: Wire rope for the TLP tendons and the slack catenary (a chain of 3050 t MBL hangs ~113 t
#: from the keel in 200 m of water, far above [T]'s 47-54 t slack pretensions), polyester
#: for the taut catenary.
MOORING_LINE_MATERIAL = {"tlp": "wire", "slack": "wire", "taut": "polyester"}
#: seabed friction coefficient of the catenaries (MoorPy ``CB``); 0 = frictionless seabed,
#: the usual quasi-static assumption (friction would make the response path dependent)
SEABED_FRICTION = 0.0
