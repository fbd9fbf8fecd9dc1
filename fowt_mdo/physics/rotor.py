"""NREL 5 MW rotor: steady operating point and aerodynamic damping against wind speed.

A table lookup, so that the product never needs WISDEM at run time. The table
``fowt_mdo/data/nrel5mw_rotor.csv`` is written by ``benchmarks/make_rotor_table.py`` with
WISDEM's CCBlade (blade-element momentum with tip and hub losses) on the NREL 5 MW blade,
polars and control schedule as RAFT 2.0.4 ships them in its NREL 5 MW / OC3 spar input;
its ``#`` header states the sources, versions and settings (air density 1.225 kg/m^3,
hub height 90 m, shaft tilt 5 deg, precone 2.5 deg), and ``benchmarks/results_rotor.md``
compares it with NREL's published thrust curve.

``damping`` is the linearised aerodynamic damping along the wind [N s/m] as RAFT 2.0.4 uses
it in its frequency-domain solve (``Rotor.calcAero``, ``aeroServoMod: 1``): dT/dU at frozen
rotor speed and blade pitch, frequency independent, with no aerodynamic added mass, acting
at the hub along the tilted shaft (the table holds its surge entry, cos^2(tilt) dT/dU). It
is about 55-65 % of the old quasi-steady estimate 2T/U near rated, which assumed a frozen
thrust coefficient.

Sources: [J] Jonkman et al., NREL/TP-500-38060, 2009 (the turbine); [R] RAFT 2.0.4,
``raft/raft_rotor.py`` (the damping definition); [C] CCBlade in WISDEM 4.2.9 (the BEM).
"""

from __future__ import annotations

import math
import numbers
from functools import lru_cache
from importlib import resources

import numpy as np

#: the table in the package data of ``fowt_mdo.data``
TABLE_FILE = "nrel5mw_rotor.csv"
#: the key of each quantity :func:`operating_point` returns -> its CSV column
COLUMNS = {
    "wind_speed": "wind_speed_m_s",             # [m/s] hub-height free wind
    "rotor_speed_rpm": "rotor_speed_rpm",       # [rpm] scheduled rotor speed
    "blade_pitch_deg": "blade_pitch_deg",       # [deg] scheduled collective pitch
    "thrust": "thrust_N",                       # [N] rotor force along the wind
    "thrust_shaft": "thrust_shaft_N",           # [N] rotor force along the tilted shaft
    "power": "power_W",                         # [W] aerodynamic power
    "torque": "torque_N_m",                     # [N m] aerodynamic low-speed-shaft torque
    "thrust_coefficient": "thrust_coefficient",  # [-] C_T along the shaft
    "power_coefficient": "power_coefficient",   # [-] C_P
    "damping": "damping_N_s_m",                 # [N s/m] RAFT's surge damping (see module)
    "dthrust_dwind_frozen": "dthrust_dwind_frozen_N_s_m",  # [N s/m] dT/dU along the shaft
    "quasi_steady_2t_over_u": "quasi_steady_2T_over_U_N_s_m",  # [N s/m] the old 2T/U
}


def _read_text() -> str:
    return resources.files("fowt_mdo.data").joinpath(TABLE_FILE).read_text()


@lru_cache(maxsize=1)
def table() -> dict[str, np.ndarray]:
    """The table's columns by CSV name, read-only, wind speed strictly increasing."""
    lines = [ln for ln in _read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    names = [n.strip() for n in lines[0].split(",")]
    missing = sorted(set(COLUMNS.values()) - set(names))
    if missing:
        raise ValueError(f"{TABLE_FILE} lacks the columns {missing}")
    values = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    if values.ndim != 2 or values.shape[1] != len(names) or not np.all(np.isfinite(values)):
        raise ValueError(f"{TABLE_FILE} is not a full table of finite numbers")
    columns = {}
    for j, name in enumerate(names):
        col = values[:, j].copy()
        col.setflags(write=False)
        columns[name] = col
    if np.any(np.diff(columns[COLUMNS["wind_speed"]]) <= 0.0):
        raise ValueError(f"{TABLE_FILE}: wind speeds are not strictly increasing")
    return columns


@lru_cache(maxsize=1)
def sources() -> tuple[str, ...]:
    """The ``#`` header lines of the table: sources, versions, settings and definitions."""
    return tuple(ln[1:].strip() for ln in _read_text().splitlines() if ln.startswith("#"))


def wind_range() -> tuple[float, float]:
    """Smallest and largest wind speed of the table [m/s] (cut-in to cut-out of [J])."""
    wind = table()[COLUMNS["wind_speed"]]
    return float(wind[0]), float(wind[-1])


def operating_point(wind_speed: float) -> dict[str, float]:
    """The rotor's steady operating point at a hub-height wind speed [m/s].

    Linear interpolation in wind speed between the table's rows (every 0.5 m/s), so a row's
    wind speed returns that row exactly.

    Returns
    -------
    dict with the keys of :data:`COLUMNS`, among them ``thrust`` [N] (along the wind),
    ``damping`` [N s/m] (RAFT's definition, see the module), ``rotor_speed_rpm``,
    ``blade_pitch_deg`` and ``power`` [W].

    Raises
    ------
    TypeError if ``wind_speed`` is not a real number; ValueError if it is not finite or
    lies outside the table's range.
    """
    if isinstance(wind_speed, bool) or not isinstance(wind_speed, numbers.Real):
        raise TypeError(f"wind speed must be a real number, not {wind_speed!r}")
    u = float(wind_speed)
    lo, hi = wind_range()
    if not (math.isfinite(u) and lo <= u <= hi):
        raise ValueError(f"wind speed {u!r} m/s is outside the rotor table's range "
                         f"[{lo:g}, {hi:g}] m/s")
    cols = table()
    wind = cols[COLUMNS["wind_speed"]]
    return {key: float(np.interp(u, wind, cols[name])) for key, name in COLUMNS.items()}
