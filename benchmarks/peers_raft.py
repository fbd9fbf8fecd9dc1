"""RAFT half of the peer benchmark: build RAFT inputs from fowt_mdo designs and run them.

Runs in the RAFT venv (``../venv_bench`` beside the repository, ``pip install
openraft==2.0.4``), which cannot import fowt_mdo: everything about a design comes from the
JSON that ``peers_fowt.py`` wrote in the product venv. The RAFT input of a design (:func:`build_design`):

- hull: one rigid circular member from the keel (``-draft``) to the freeboard, diameter
  ``2 r``, fowt_mdo's shell thickness with end caps of the same plate, ballast filled
  ``concrete_height`` from the keel; shell and ballast densities start at fowt_mdo's and are
  rescaled once (:func:`calibrate`) so RAFT's shell and ballast masses equal fowt_mdo's
  steel and concrete masses (RAFT takes the ballast inside the shell's inner diameter);
- turbine: the ``turbine`` block of ``benchmarks/raft/TracyTLP_strip.yaml`` (RAFT 2.0.4's
  NREL 5 MW blade, the source of fowt_mdo's rotor table) with fowt_mdo's tower (base at the
  still water line, its diameters and thicknesses, density rescaled to its mass) and RNA
  (rotor + nacelle mass, the rotor's inertias, CG offset along the shaft);
- mooring: eight lines in fowt_mdo's four groups, fairleads at the keel edge, anchors at
  fowt_mdo's anchor radius on the seabed, fowt_mdo's unstretched length, and its line type
  (MoorPy diameter, mass per length, EA);
- one load case: operating at fowt_mdo's wind speed, no turbulence, fowt_mdo's sea as
  JONSWAP with gamma 1 at its peak period, head seas;
- physics: ``matched`` no drag; ``best`` Cd/CdEnd of fowt_mdo's best physics; hydrodynamics
  ``hams`` (potential flow, BEM) or ``strip`` (Morison inertia, Ca 1 side / 0.9 end).

A run spec (:func:`run_spec`) may carry one-input edits (``edits``) for the attribution
checks. ``python peers_raft.py FOWT.json SPECS.json OUT.json [--work DIR]``.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import io
import json
import logging
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import yaml

LOG = logging.getLogger("peers_raft")
HERE = Path(__file__).resolve().parent
TEMPLATE = HERE / "raft" / "TracyTLP_strip.yaml"
#: RAFT's frequency grid [Hz]: 0.0025 Hz steps up to 0.65 Hz (4.08 rad/s, fowt_mdo's 4.0)
MIN_FREQ, MAX_FREQ = 0.0025, 0.65
#: lowest tower base RAFT accepts [m]: fowt_mdo's is at the still water line, which RAFT
#: refuses for a member end; 1 cm up moves the tower's CG by 1 cm
TOWER_BASE_MIN = 0.01
#: HAMS frequency step [Hz] (0.126 rad/s; RAFT interpolates onto its grid; coarser than the
#: shipped input's 0.0095 Hz to cut the BEM time on a shared machine) and panel sizes [m]
HAMS = {"min_freq_BEM": 0.02, "dz_BEM": 2.0, "da_BEM": 2.0}


@contextlib.contextmanager
def silenced():
    """Swallow Python and native (file descriptor 1 and 2) output and warnings of RAFT/HAMS."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = (os.dup(1), os.dup(2))
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, null):
            os.close(fd)


def _tower(ri):
    """fowt_mdo's tower as a RAFT rigid member (density rescaled later to its mass)."""
    t = ri["turbine_data"]["tower"]
    z0, z1 = t["base_elevation_m"], t["base_elevation_m"] + t["height_m"]
    z0 = max(z0, TOWER_BASE_MIN)  # RAFT refuses a member ending on the waterplane
    st = np.linspace(z0, z1, 11)
    return {"name": "tower", "type": "rigid", "rA": [0, 0, z0], "rB": [0, 0, z1], "shape": "circ",
            "gamma": 0.0, "stations": st.tolist(),
            "d": np.interp(st, [z0, z1], [t["base_diameter_m"], t["top_diameter_m"]]).tolist(),
            "t": np.interp(st, [z0, z1], [t["base_thickness_m"], t["top_thickness_m"]]).tolist(),
            "Cd": 0.0, "Ca": 0.0, "CdEnd": 0.0, "CaEnd": 0.0, "rho_shell": 8500.0}


def _rna(ri):
    """mRNA, inertias and CG offset of rotor + nacelle from fowt_mdo's turbine data file; the
    drivetrain inertia of RAFT's gyroscopic term is the rotor's polar inertia (the template's
    3.19e8 kg m^2 is 8.2 times the NREL 5 MW rotor's and inflated RAFT's pitch RMS by up to
    39 %, results_peers.md; the generator adds ~5e4 kg m^2 at the shaft's speed)."""
    rot, nac = ri["turbine_data"]["rotor"], ri["turbine_data"]["nacelle"]
    m = rot["mass_kg"] + nac["mass_kg"]
    x_cg = (rot["mass_kg"] * rot["overhang_m"] + nac["mass_kg"] * nac["cm_downwind_of_yaw_axis_m"]) / m
    return {"mRNA": m, "IxRNA": rot["polar_inertia_kg_m2"], "IrRNA": rot["polar_inertia_kg_m2"] / 2.0,
            "xCG_RNA": x_cg, "hHub": rot["hub_height_m"], "Zhub": rot["hub_height_m"],
            "overhang": rot["overhang_m"], "I_drivetrain": rot["polar_inertia_kg_m2"]}


def _mooring(ri):
    """fowt_mdo's eight lines: groups at its azimuths, two lines each, fairleads at the keel edge."""
    r, d, h, ra = ri["radius"], ri["draft"], ri["depth"], ri["anchor_radius"]
    lt = ri["line"]
    points, lines = [], []
    for g, az in enumerate(np.radians(ri["group_azimuths_deg"])):
        c, s = float(np.cos(az)), float(np.sin(az))
        for k in range(ri["lines_per_group"]):
            i = g * ri["lines_per_group"] + k + 1
            points += [{"name": f"anchor{i}", "type": "fixed", "location": [ra * c, ra * s, -h],
                        "anchor_type": "drag"},
                       {"name": f"fair{i}", "type": "vessel", "location": [r * c, r * s, -d]}]
            lines.append({"name": f"line{i}", "endA": f"anchor{i}", "endB": f"fair{i}",
                          "type": "fowt_line", "length": ri["line_length"]})
    line_type = {"name": "fowt_line", "diameter": lt["d_vol"], "mass_density": lt["mass"],
                 "stiffness": lt["EA"], "breaking_load": lt["mbl"], "cost": 0.0,
                 "transverse_added_mass": 1.0, "tangential_added_mass": 0.0,
                 "transverse_drag": 1.2, "tangential_drag": 0.0}
    return {"water_depth": h, "points": points, "lines": lines, "line_types": [line_type],
            "anchor_types": [{"name": "drag", "mass": 0.0, "cost": 0.0, "max_vertical_load": 0.0,
                              "max_lateral_load": 0.0}]}


def build_design(entry, hs, tp, physics, hydro):
    """The RAFT input dict of one fowt_mdo design (module docstring)."""
    ri = entry["raft_inputs"]
    with open(TEMPLATE) as f:
        template = yaml.safe_load(f)
    turbine = copy.deepcopy(template["turbine"])
    turbine.update(_rna(ri))
    turbine["tower"] = _tower(ri)
    drag = physics == "best"
    r, d, fb, t = ri["radius"], ri["draft"], ri["freeboard"], ri["shell_thickness"]
    hull = {"name": "hull", "type": "rigid", "rA": [0, 0, -d], "rB": [0, 0, fb], "shape": "circ",
            "gamma": 0.0, "potMod": hydro == "hams", "stations": [-d, fb], "d": 2.0 * r, "t": t,
            "Cd": ri["cd_side"] if drag else 0.0, "Ca": 1.0,
            "CdEnd": ri["cd_keel"] if drag else 0.0, "CaEnd": 0.9,
            "rho_shell": ri["rho_steel"], "l_fill": [ri["concrete_height"]],
            "rho_fill": [ri["rho_concrete"]], "cap_stations": [-d, fb], "cap_t": [t, t],
            "cap_d_in": [0, 0]}
    platform = {"potModMaster": 2 if hydro == "hams" else 1, "dlsMax": 5.0, "members": [hull]}
    if hydro == "hams":
        platform.update(HAMS)
    return {
        "type": "input file for RAFT",
        "name": f"fowt_mdo {entry['design']['name']} ({physics}, {hydro})",
        "settings": {"min_freq": MIN_FREQ, "max_freq": MAX_FREQ, "XiStart": 0, "nIter": 15},
        "site": {"water_depth": ri["depth"], "rho_water": ri["rho_water"], "rho_air": 1.225,
                 "mu_air": 1.81e-05, "shearExp": template["site"]["shearExp"]},
        "cases": {"keys": ["wind_speed", "wind_heading", "turbulence", "turbine_status", "yaw_misalign",
                           "wave_spectrum", "wave_period", "wave_height", "wave_heading", "wave_gamma"],
                  "data": [[ri["wind_speed"], 0, 0.0, "operating", 0, "JONSWAP", round(tp, 4), hs, 0, 1.0]]},
        "turbine": turbine, "platform": platform, "mooring": _mooring(ri),
    }


def calibrate(raft, design, ri):
    """Rescale shell, ballast and tower densities so RAFT's masses equal fowt_mdo's."""
    with silenced():
        model = raft.Model(copy.deepcopy(design))
        fowt = model.fowtList[0]
        fowt.setPosition(np.zeros(fowt.nDOF))
        fowt.calcStatics()
    hull = design["platform"]["members"][0]
    hull["rho_shell"] = float(hull["rho_shell"] * ri["steel_mass"] / fowt.m_shell)
    hull["rho_fill"] = [float(hull["rho_fill"][0] * ri["concrete_mass"] / np.sum(fowt.m_ballast))]
    tower = design["turbine"]["tower"]
    tower["rho_shell"] = float(tower["rho_shell"] * ri["turbine_data"]["tower"]["mass_kg"] / fowt.mtower[0])
    return design


def apply_edits(design, edits):
    """One-input changes of an attribution run: ``{"path.to.key": value}`` in the RAFT input
    (members and lists by index, e.g. ``platform.members.0.Cd``)."""
    for path, value in (edits or {}).items():
        node, keys = design, path.split(".")
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node[k]
        last = keys[-1]
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
    return design


def results(model, ri):
    """Natural frequencies, offsets, RMS, tensions and system diagnostics of one RAFT run."""
    fowt = model.fowtList[0]
    m = model.results["case_metrics"][0][0]
    fns = 2.0 * np.pi * np.asarray(model.results["eigen"]["frequencies"], float)
    n_lines = len(ri["group_azimuths_deg"]) * ri["lines_per_group"]
    t_avg, t_std = np.asarray(m["Tmoor_avg"]), np.asarray(m["Tmoor_std"])
    tf, npg = 1000.0 * ri["g"], ri["lines_per_group"]
    fair = lambda arr, g: float(np.mean(arr[n_lines + g * npg: n_lines + (g + 1) * npg])) / tf  # noqa: E731
    ww, lw = ri["windward_group"], ri["leeward_group"]
    c_moor = np.asarray(fowt.C_moor)
    m_tot = np.asarray(fowt.M_struc)
    return {
        "wn_surge": fns[0], "wn_heave": fns[2], "wn_pitch": fns[4],
        "surge_offset_m": float(m["surge_avg"]), "heave_offset_m": float(m["heave_avg"]),
        "pitch_offset_deg": float(m["pitch_avg"]), "rms_surge_m": float(m["surge_std"]),
        "rms_heave_m": float(m["heave_std"]), "rms_pitch_deg": float(m["pitch_std"]),
        "nacelle_rms_acc_g": float(np.asarray(m["AxRNA_std"]).ravel()[0]) / ri["g"],
        "windward_static_t": fair(t_avg, ww), "leeward_static_t": fair(t_avg, lw),
        "windward_rms_t": fair(t_std, ww), "leeward_rms_t": fair(t_std, lw),
        "diag": {"mass_t": m_tot[0, 0] / 1e3, "zg_m": -m_tot[0, 4] / m_tot[0, 0], "I55": m_tot[4, 4],
                 "steel_t": fowt.m_shell / 1e3, "ballast_t": float(np.sum(fowt.m_ballast)) / 1e3,
                 "tower_t": float(fowt.mtower[0]) / 1e3, "c33_hydro": float(fowt.C_hydro[2, 2]),
                 "c55_hydro_struc": float(fowt.C_hydro[4, 4] + fowt.C_struc[4, 4]),
                 "k11_moor": float(c_moor[0, 0]), "k33_moor": float(c_moor[2, 2]),
                 "k55_moor": float(c_moor[4, 4]), "thrust_kn": float(fowt.f_aero0[0, 0]) / 1e3,
                 "b_aero11_kns": float(fowt.B_aero[0, 0, 0, 0]) / 1e3},
    }


def run_spec(raft, fowt_data, spec, work):
    """One RAFT run: ``spec`` names the design index, physics, hydro and optional edits."""
    entry = fowt_data["designs"][spec["design"]]
    ri = entry["raft_inputs"]
    design = build_design(entry, fowt_data["hs"], fowt_data["tp"], spec["physics"], spec["hydro"])
    design = calibrate(raft, design, ri)
    design = apply_edits(design, spec.get("edits"))
    tag = spec["tag"]
    with open(work / f"{tag}.yaml", "w") as f:
        yaml.safe_dump(design, f, sort_keys=False)
    cwd = os.getcwd()
    t0 = time.perf_counter()
    try:
        os.chdir(work)
        with silenced():
            model = raft.Model(copy.deepcopy(design))
            model.analyzeUnloaded()
            model.analyzeCases(meshDir=str(work / f"BEM_{tag}"))
            model.solveEigen()
    except Exception as err:  # noqa: BLE001 - a benchmark reports a peer's failure
        return {"spec": spec, "error": f"{type(err).__name__}: {err}"}
    finally:
        os.chdir(cwd)
    out = results(model, ri)
    out["seconds"] = time.perf_counter() - t0
    out["spec"] = spec
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("fowt_json", type=Path)
    parser.add_argument("specs_json", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--work", type=Path, default=Path("/tmp/peers_raft"))
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    import raft

    args.work.mkdir(parents=True, exist_ok=True)
    fowt_data = json.loads(args.fowt_json.read_text())
    specs = json.loads(args.specs_json.read_text())
    done = []
    for spec in specs:
        LOG.info("RAFT %s ...", spec["tag"])
        res = run_spec(raft, fowt_data, spec, args.work)
        LOG.info("  %s", res.get("error") or f"{res['seconds']:.1f} s")
        done.append(res)
        args.out.write_text(json.dumps(done, indent=1, default=float))  # partial results survive
    return 0


if __name__ == "__main__":
    sys.exit(main())
