"""fowt_mdo half of the peer benchmark: evaluate the designs and export what RAFT needs.

Runs in the product venv (``/work/venv``), never in the RAFT one (WISDEM pins an older
MoorPy). For each design of :data:`DESIGNS` it

1. evaluates it with :func:`fowt_mdo.study.evaluate.evaluate_designs` in the two physics of
   the comparison (:data:`PHYSICS`): ``matched`` is ``physics="thesis"`` with the rotor of the
   blade-element table (``rotor="bem"``, made from RAFT 2.0.4's own CCBlade rotor, so thrust
   and damping are RAFT's) and coupled natural frequencies (RAFT's eigen-analysis is
   coupled); ``best`` is ``physics="best"`` (drag, BEM rotor, resolved grid, total wall wave,
   falling back to ``wall_wave="incident"`` if that fails);
2. exports every quantity a RAFT input needs, read from the product's own functions and
   outputs, not re-derived: hull radius, draft, freeboard, shell thickness and densities,
   steel and concrete masses, concrete height and CG (``evaluate_designs``), the platform's
   mass matrix (:func:`fowt_mdo.physics.platform.mass_properties`), the turbine's mass,
   CG and 6x6 mass matrix and its data file (:mod:`fowt_mdo.physics.turbine`), the line type
   (:func:`fowt_mdo.physics.mooring.lines.line_type`), the unstretched line length and
   anchor radius at the pretension (:func:`fowt_mdo.physics.mooring.system.zero_offset`),
   the fairlead/anchor layout (``constants.GROUP_AZIMUTHS_DEG``), the drag coefficients of
   the best physics and the spectrum's peak period.

``python benchmarks/peers_fowt.py OUT.json [--repeats N]`` writes one JSON (list of designs).
Also imported by ``bench_peers.py`` (same venv).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

LOG = logging.getLogger("peers_fowt")

#: the designs of the earlier comparison: one of each class, plus a shallow TLP
DESIGNS = [
    dict(name="TLP 200 m", radius_m=16.5, draft_m=6.14, water_depth_m=200.0, mooring="tlp",
         line_tension_t=488.0, line_angle_deg=90.0),  # brief gave no tension: the worked example's
    dict(name="slack 200 m", radius_m=11.5, draft_m=22.97, water_depth_m=200.0, mooring="slack",
         line_tension_t=48.4, line_angle_deg=45.0),
    dict(name="taut 200 m", radius_m=22.0, draft_m=3.97, water_depth_m=200.0, mooring="taut",
         line_tension_t=782.6, line_angle_deg=45.0),
    dict(name="TLP 60 m", radius_m=12.5, draft_m=29.23, water_depth_m=60.0, mooring="tlp",
         line_tension_t=280.0, line_angle_deg=90.0),
]
#: physics of the comparison -> evaluate_designs keyword arguments
PHYSICS = {
    "matched": dict(physics="thesis", rotor="bem", natural_frequencies="coupled"),
    "best": dict(physics="best"),
}
OUTPUT_KEYS = ("wn_surge", "wn_heave", "wn_pitch", "surge_offset_m", "heave_offset_m",
               "pitch_offset_deg", "rms_surge_m", "rms_heave_m", "rms_pitch_deg",
               "nacelle_rms_acc_g", "windward_static_t", "leeward_static_t", "windward_rms_t",
               "leeward_rms_t", "displacement_t", "steel_mass_t", "concrete_mass_t",
               "concrete_height_m", "cg_z_m", "acceptable", "reason")


def design_rows(designs, hs):
    """evaluate_designs input table of ``designs`` at significant wave height ``hs`` [m]."""
    cols = ("radius_m", "draft_m", "water_depth_m", "mooring", "line_tension_t", "line_angle_deg")
    return pd.DataFrame([{**{c: d[c] for c in cols}, "hs_m": hs} for d in designs])


def evaluate(rows, options, repeats=0):
    """(outputs, first-call seconds, median warm seconds); falls back to the incident wall wave
    when the best physics' total wall wave fails (its function may still be being written)."""
    from fowt_mdo.study.evaluate import evaluate_designs

    opts = dict(options)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        try:
            out = evaluate_designs(rows, **opts)
        except Exception as err:  # noqa: BLE001 - the product is changing under this benchmark
            if opts.get("physics") != "best":
                raise
            LOG.warning("best physics failed (%s: %s); retrying with wall_wave='incident'",
                        type(err).__name__, err)
            opts["wall_wave"] = "incident"
            t0 = time.perf_counter()
            out = evaluate_designs(rows, **opts)
        cold = time.perf_counter() - t0
        warm = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            evaluate_designs(rows, **opts)
            warm.append(time.perf_counter() - t0)
    return out, opts, cold, (statistics.median(warm) if warm else float("nan"))


def raft_inputs(design, row):
    """The RAFT-input quantities of one design, as fowt_mdo computes them (module docstring)."""
    from fowt_mdo import constants as K
    from fowt_mdo.physics import platform, turbine
    from fowt_mdo.physics.mooring import lines, system

    kind, r, d, h = design["mooring"], design["radius_m"], design["draft_m"], design["water_depth_m"]
    lt = lines.line_type(kind)
    zo = system.zero_offset(kind, radius=r, draft=d, depth=h,
                            pretension=design["line_tension_t"] * K.TONNE * K.G,
                            angle_deg=design["line_angle_deg"])
    mass, cg, mmat, _ = platform.mass_properties(radius=r, draft=d, concrete_mass=row.concrete_mass_t * K.TONNE,
                                                 concrete_height=row.concrete_height_m)
    tp = turbine.properties("bem")
    return {
        "radius": r, "draft": d, "depth": h, "kind": kind, "freeboard": K.FREEBOARD,
        "shell_thickness": K.SHELL_THICKNESS, "rho_steel": K.RHO_STEEL, "rho_concrete": K.RHO_CONCRETE,
        "rho_water": K.RHO_WATER, "g": K.G,
        "steel_mass": row.steel_mass_t * K.TONNE, "concrete_mass": row.concrete_mass_t * K.TONNE,
        "concrete_height": row.concrete_height_m, "platform_mass": float(mass[0]),
        "platform_cg_z": float(cg[0, 2]), "platform_mass_matrix": mmat[0].tolist(),
        "turbine_data": turbine.data(), "turbine_mass": tp["mass"], "turbine_cg": np.asarray(tp["cg"]).tolist(),
        "turbine_mass_matrix": np.asarray(tp["mass_matrix"]).tolist(),
        "line": {k: lt[k] for k in ("EA", "w", "mass", "d_vol", "d_nom", "mbl", "material")},
        "line_length": float(zo["line_length"][0]), "anchor_radius": float(zo["anchor_radius"][0]),
        "zero_offset_ok": bool(zo["ok"][0]), "zero_offset_reason": zo["reason"][0],
        "pretension": design["line_tension_t"] * K.TONNE * K.G,
        "group_azimuths_deg": list(K.GROUP_AZIMUTHS_DEG), "lines_per_group": K.LINES_PER_GROUP,
        "windward_group": K.WINDWARD_GROUP, "leeward_group": K.LEEWARD_GROUP,
        "cd_side": K.DRAG_CD_SIDE, "cd_keel": K.DRAG_CD_KEEL, "wind_speed": K.WIND_SPEED,
        "rotor_bem": dict(zip(("thrust", "damping"), turbine.rotor_loads("bem"))),
    }


def pm_peak_period(hs):
    """Peak period [s] of the project's one-parameter Pierson-Moskowitz spectrum."""
    from fowt_mdo.physics.waves import PM_BETA

    return 2.0 * math.pi / (4.0 * PM_BETA / (5.0 * hs**2)) ** 0.25


def tlp_tension(design):
    """A TLP design given without pretension gets the thesis's choice for it: none here; the
    caller must set ``line_tension_t`` (kept as a guard)."""
    if design["line_tension_t"] is None:
        raise ValueError(f"{design['name']}: line_tension_t missing")
    return design


def run(designs=None, hs=10.0, repeats=3):
    """Evaluate ``designs`` in both physics; a JSON-ready dict of designs and timings."""
    designs = [tlp_tension(dict(d)) for d in (designs or DESIGNS)]
    rows = design_rows(designs, hs)
    out = {"hs": hs, "tp": pm_peak_period(hs), "designs": []}
    results, timing = {}, {}
    for name, options in PHYSICS.items():
        df, used, cold, warm = evaluate(rows, options, repeats)
        results[name] = (df, used)
        timing[name] = {"cold_s": cold, "warm_s": warm, "rows": len(rows)}
    for i, d in enumerate(designs):
        entry = {"design": d, "fowt": {}}
        for name, (df, used) in results.items():
            row = df.iloc[i]
            entry["fowt"][name] = {k: (row[k].item() if hasattr(row[k], "item") else row[k])
                                   for k in OUTPUT_KEYS}
            entry["fowt"][name]["options"] = used
        entry["raft_inputs"] = raft_inputs(d, results["matched"][0].iloc[i])
        out["designs"].append(entry)
    out["timing"] = timing
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--hs", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    data = run(hs=args.hs, repeats=args.repeats)
    args.out.write_text(json.dumps(data, indent=1, default=float))
    LOG.info("wrote %s", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
