"""NREL 5 MW turbine: mass matrix, thrust and linearised aerodynamic damping.

Two rotors (:func:`properties`): ``"thesis"``, Tracy's 800 kN at 11 m/s with the
quasi-steady damping ``2T/U`` (the data file's operating point), and ``"bem"``, the
blade-element-momentum table of the NREL 5 MW rotor and its control schedule at any wind
speed of 3-25 m/s (:mod:`fowt_mdo.physics.rotor`).

All numbers come from ``fowt_mdo/data/nrel5mw.yaml``, which cites its source for each
(Jonkman et al., NREL/TP-500-38060, 2009). The turbine is three rigid parts — rotor (point
mass at the hub with its diametral inertia), nacelle (point mass with its yaw inertia) and
tower (a linearly tapered thin-walled tube, mass scaled to the published value) — stacked on
the platform with the tower base at the still water line, so the hub is 90 m above it.
Quantities are about the centre of the waterplane, axes x downwind, z up.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources

import numpy as np
import yaml

from fowt_mdo.constants import HUB_HEIGHT, PITCH, SURGE, WIND_SPEED
from fowt_mdo.physics.rigid_body import combine, diag_inertia


@lru_cache(maxsize=1)
def data() -> dict:
    """The turbine data file as a dictionary."""
    text = resources.files("fowt_mdo.data").joinpath("nrel5mw.yaml").read_text()
    return yaml.safe_load(text)


def _tower_part(t: dict):
    """Mass, CG and inertia about its CG of a tapered thin-walled tube tower.

    The wall area ``pi D(s) t(s)`` varies linearly in diameter and thickness along the
    height; the density is whatever gives the published mass (NREL uses 8500 kg/m^3 for
    steel plus paint, bolts and flanges).
    """
    s = np.linspace(0.0, t["height_m"], 401)
    dia = np.interp(s, [0, t["height_m"]], [t["base_diameter_m"], t["top_diameter_m"]])
    thk = np.interp(s, [0, t["height_m"]], [t["base_thickness_m"], t["top_thickness_m"]])
    area = np.pi * dia * thk
    lin = area / np.trapezoid(area, s) * t["mass_kg"]  # kg/m
    m = np.trapezoid(lin, s)
    zc = np.trapezoid(lin * s, s) / m
    # thin ring: diametral inertia per unit length (D/2)^2/2
    ixx = np.trapezoid(lin * ((s - zc) ** 2 + (dia / 2) ** 2 / 2), s)
    izz = np.trapezoid(lin * (dia / 2) ** 2, s)
    cg = np.array([0.0, 0.0, t["base_elevation_m"] + zc])
    return m, cg, diag_inertia(ixx, ixx, izz)


ROTORS = ("thesis", "bem")


def rotor_loads(rotor: str = "thesis", wind_speed: float = WIND_SPEED):
    """Thrust [N] and linearised aerodynamic damping along the wind [N s/m] of the rotor.

    ``"thesis"`` exists only at its 11 m/s operating point (ValueError elsewhere).
    """
    if rotor == "thesis":
        op = data()["operating_point"]
        if abs(float(wind_speed) - op["wind_speed_m_s"]) > 1e-12:
            raise ValueError(f"wind_speed: the thesis rotor is the {op['wind_speed_m_s']:g} m/s "
                             f"operating point only, got {wind_speed!r} (use rotor='bem')")
        return op["thrust_N"], 2.0 * op["thrust_N"] / op["wind_speed_m_s"]
    if rotor == "bem":
        from fowt_mdo.physics import rotor as bem_rotor

        point = bem_rotor.operating_point(float(wind_speed))
        return float(point["thrust"]), float(point["damping"])
    raise ValueError(f"rotor: must be one of {', '.join(ROTORS)}, got {rotor!r}")


@lru_cache(maxsize=16)
def properties(rotor: str = "thesis", wind_speed: float = WIND_SPEED) -> dict:
    """Mass properties, thrust and damping of the turbine with the rotor ``rotor`` at
    ``wind_speed`` [m/s] (:func:`rotor_loads`).

    Returns
    -------
    dict with ``mass`` [kg], ``cg`` (3,) [m], ``mass_matrix`` (6, 6) about the origin,
    ``damping`` (6, 6) aerodynamic damping [SI], ``thrust`` [N], ``hub_height`` [m],
    ``moment`` = thrust x hub height [N m], ``tower_cm_height`` [m] (check against [J]).
    """
    d = data()
    rot, nac, tow = d["rotor"], d["nacelle"], d["tower"]
    hub = rot["hub_height_m"]
    if abs(hub - HUB_HEIGHT) > 1e-9:
        raise ValueError("hub height of the data file differs from constants.HUB_HEIGHT")
    i_diam = rot["polar_inertia_kg_m2"] / 2.0  # three-bladed rotor: any diametral axis
    hub_part = (rot["mass_kg"], np.array([rot["overhang_m"], 0.0, hub]),
             diag_inertia(rot["polar_inertia_kg_m2"], i_diam, i_diam))
    z_nac = tow["base_elevation_m"] + tow["height_m"] + nac["cm_above_yaw_bearing_m"]
    nacelle = (nac["mass_kg"], np.array([nac["cm_downwind_of_yaw_axis_m"], 0.0, z_nac]),
               diag_inertia(0.0, 0.0, nac["yaw_inertia_kg_m2"]))
    tower = _tower_part(tow)
    mass, cg, mmat = combine([hub_part, nacelle, tower])
    thrust, b = rotor_loads(rotor, wind_speed)
    lever = np.zeros(6)
    lever[SURGE], lever[PITCH] = 1.0, hub
    return {
        "mass": float(mass), "cg": cg, "mass_matrix": mmat,
        "damping": b * np.outer(lever, lever), "thrust": thrust, "hub_height": hub,
        "moment": thrust * hub, "tower_cm_height": float(tower[1][2] - tow["base_elevation_m"]),
    }
