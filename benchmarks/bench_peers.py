"""Peer benchmark: fowt_mdo against RAFT 2.0.4 on RAFT inputs built from fowt_mdo designs.

One design of each class (:data:`peers_fowt.DESIGNS`: TLP, slack and taut catenary at 200 m,
a TLP at 60 m), one sea state (``--hs``, default 10 m), two physics:

- ``matched``: fowt_mdo ``physics="thesis"`` with the blade-element rotor (``rotor="bem"``,
  the table made from RAFT's own CCBlade rotor: RAFT's thrust and damping) and coupled
  natural frequencies; RAFT with potential flow (HAMS, ``--hydro hams``, or strip theory),
  no drag, its CCBlade rotor at 11 m/s (``aeroServoMod 1``: the same thrust and damping);
- ``best``: fowt_mdo ``physics="best"``; RAFT the same with Morison drag Cd 0.8 side /
  0.6 end (fowt_mdo's defaults).

How (the two codes cannot share a venv, WISDEM pins MoorPy 1.2): this script runs in the
product venv, evaluates the designs and writes every RAFT-input quantity as fowt_mdo
computes it (``peers_fowt.py``), then runs ``peers_raft.py`` in the RAFT venv
(``--raft-python``, default ``$RAFT_PYTHON`` or ``../venv_bench/bin/python`` beside the
repository), which builds each RAFT input from
that JSON and runs RAFT, and finally writes the tables and the one-input attribution checks
(:data:`peers_report.CHECKS`: RAFT run again with one input changed) as markdown
(``--md``, default ``benchmarks/results_peers.md``). Timings: fowt_mdo's ``evaluate_designs``
on the four designs (first call and warm median) against RAFT's seconds per design.
The worked-example run and the Capytaine timing of the old version are gone: the first was
a hand-written hull that was not fowt_mdo's, the second is ``benchmarks/bench_hydro.py``'s job.

``python benchmarks/bench_peers.py [--hs 10] [--hydro hams|strip] [--skip-checks] [--keep]``
(about 10 min with HAMS on 2 cores, 1 min with strip theory).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import peers_fowt  # noqa: E402
import peers_report  # noqa: E402

LOG = logging.getLogger("bench_peers")
RAFT_PYTHON = os.environ.get("RAFT_PYTHON", str(Path(__file__).resolve().parents[2]
                                                 / "venv_bench" / "bin" / "python"))


def main_specs(n_designs, hydro):
    """The comparison runs: each design in both physics."""
    return [{"tag": f"d{d}_{phys}_{hydro}", "design": d, "physics": phys, "hydro": hydro}
            for phys in peers_fowt.PHYSICS for d in range(n_designs)]


def check_specs(hydro):
    """The attribution runs of :data:`peers_report.CHECKS` (one changed RAFT input each)."""
    other = {"hams": "strip", "strip": "hams"}
    out = []
    for i, c in enumerate(peers_report.CHECKS):
        h = other[hydro] if c["hydro"] == "other" else (c["hydro"] or hydro)
        out.append({"tag": f"check{i}_{h}", "design": c["design"], "physics": c["physics"],
                    "hydro": h, "edits": c["edits"]})
    return out


#: (design, physics) whose static tensions are re-evaluated at RAFT's mean offset
OFFSET_CHECKS = ((3, "matched"), (3, "best"))


def offset_checks(fowt, raft):
    """fowt_mdo's mooring (:func:`fowt_mdo.physics.mooring.system.at_offset`) at RAFT's mean
    offset: shows whether a static-tension gap is the offset's alone."""
    import numpy as np

    from fowt_mdo.constants import TONNE, G
    from fowt_mdo.physics.mooring import system

    runs = {(r["spec"]["design"], r["spec"]["physics"]): r for r in raft
            if not r["spec"]["tag"].startswith("check") and "error" not in r}
    out = []
    for i, phys in OFFSET_CHECKS:
        r = runs.get((i, phys))
        if r is None:
            continue
        e, ri = fowt["designs"][i], fowt["designs"][i]["raft_inputs"]
        xi = np.zeros(6)
        xi[0], xi[2], xi[4] = r["surge_offset_m"], r["heave_offset_m"], np.radians(r["pitch_offset_deg"])
        res = system.at_offset(ri["kind"], radius=ri["radius"], draft=ri["draft"], depth=ri["depth"],
                               angle_deg=e["design"]["line_angle_deg"], line_length=ri["line_length"],
                               offset=xi)
        t = res["tension"][0] / (TONNE * G)
        rows = [(q, e["fowt"][phys][q], r[q], t[j])
                for j, q in enumerate(("windward_static_t", "leeward_static_t"))]
        out.append({"name": e["design"]["name"], "physics": phys, "rows": rows,
                    "offset": f"{xi[0]:.3f} m, {xi[2]:.4f} m, {r['pitch_offset_deg']:.3f} deg"})
    return out


#: RAFT's eigen-analysis takes the BEM added mass at HAMS's lowest frequency [rad/s]
#: (``A_BEM[:, :, 0]``, peers_raft.HAMS["min_freq_BEM"] in Hz)
def heave_checks(fowt, raft):
    """fowt_mdo's heave natural frequency with its own A33 taken where RAFT takes it (the lowest
    HAMS frequency) instead of at the resonance: heave is uncoupled on a cylinder, so
    ``wn' = wn sqrt((m + A33(wn)) / (m + A33(w0)))`` with fowt_mdo's cylinder coefficients."""
    import numpy as np

    from fowt_mdo.physics.hydrodynamics import cylinder_coefficients

    sys.path.insert(0, str(HERE))
    import peers_raft

    w0 = 2.0 * np.pi * peers_raft.HAMS["min_freq_BEM"]
    out = []
    for r in raft:
        sp = r["spec"]
        if (sp["tag"].startswith("check") or "error" in r or sp["hydro"] != "hams"
                or sp["physics"] != "matched"):
            continue
        e = fowt["designs"][sp["design"]]
        ri, wn = e["raft_inputs"], e["fowt"]["matched"]["wn_heave"]
        coeffs = cylinder_coefficients(ri["radius"], ri["draft"], ri["depth"], np.array([w0, wn]))
        a33 = coeffs.added_mass[:, 2, 2]
        m = ri["platform_mass"] + ri["turbine_mass"]
        out.append((e["design"]["name"], wn, r["wn_heave"], wn * np.sqrt((m + a33[1]) / (m + a33[0])), a33))
    return out


GRID_QUANTITIES = ("rms_surge_m", "rms_heave_m", "rms_pitch_deg", "nacelle_rms_acc_g",
                   "windward_rms_t", "leeward_rms_t")


def grid_checks(fowt, raft):
    """fowt_mdo's matched physics again with ``grid="resolved"`` (the best physics' grid,
    resolving each design's resonances) instead of the uniform 80 points: the RMS rows whose
    matched gap to RAFT exceeds the threshold, before and after."""
    rows = peers_fowt.design_rows([e["design"] for e in fowt["designs"]], fowt["hs"])
    df, _, _, _ = peers_fowt.evaluate(rows, dict(peers_fowt.PHYSICS["matched"], grid="resolved"))
    runs = {r["spec"]["design"]: r for r in raft if r["spec"]["physics"] == "matched"
            and not r["spec"]["tag"].startswith("check") and "error" not in r}
    out = []
    for i, e in enumerate(fowt["designs"]):
        r = runs.get(i)
        for q in GRID_QUANTITIES if r else ():
            ours = e["fowt"]["matched"][q]
            if ours and abs(r[q] / ours - 1.0) > peers_report.THRESHOLD:
                out.append((e["design"]["name"], q, ours, r[q], float(df[q].iloc[i])))
    return out


def run_raft(python, fowt_json, specs, work):
    """Run ``peers_raft.py`` on ``specs`` in the RAFT venv; its list of results."""
    spec_file, out_file = work / "specs.json", work / "raft.json"
    spec_file.write_text(json.dumps(specs))
    cmd = [python, str(HERE / "peers_raft.py"), str(fowt_json), str(spec_file), str(out_file),
           "--work", str(work / "raft")]
    LOG.info("running %s", " ".join(cmd))
    proc = subprocess.run(cmd, check=False)
    if proc.returncode != 0:
        LOG.error("peers_raft.py exited %d", proc.returncode)
    return json.loads(out_file.read_text()) if out_file.is_file() else []


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hs", type=float, default=10.0, help="significant wave height [m]")
    parser.add_argument("--hydro", choices=("hams", "strip"), default="hams",
                        help="RAFT hydrodynamics of the comparison runs")
    parser.add_argument("--repeats", type=int, default=5, help="warm evaluate_designs calls timed")
    parser.add_argument("--raft-python", default=RAFT_PYTHON, help="python of the RAFT venv")
    parser.add_argument("--skip-checks", action="store_true", help="no attribution runs")
    parser.add_argument("--raft-json", type=Path, help="reuse the RAFT results of an earlier run")
    parser.add_argument("--md", type=Path, default=HERE / "results_peers.md",
                        help="markdown to write ('-' for none)")
    parser.add_argument("--keep", action="store_true", help="keep the work directory (RAFT inputs)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")

    work = Path(tempfile.mkdtemp(prefix="bench_peers_"))
    LOG.info("fowt_mdo: evaluating %d designs in both physics ...", len(peers_fowt.DESIGNS))
    fowt = peers_fowt.run(hs=args.hs, repeats=args.repeats)
    fowt_json = work / "fowt.json"
    fowt_json.write_text(json.dumps(fowt, indent=1, default=float))
    if args.raft_json:
        raft = json.loads(args.raft_json.read_text())
    else:
        specs = main_specs(len(fowt["designs"]), args.hydro)
        specs += [] if args.skip_checks else check_specs(args.hydro)
        raft = run_raft(args.raft_python, fowt_json, specs, work)
    md = peers_report.report(fowt, raft, args, offset_checks(fowt, raft), heave_checks(fowt, raft),
                              grid_checks(fowt, raft))
    print(md)
    if str(args.md) != "-":
        args.md.write_text(md)
        LOG.info("markdown written to %s", args.md)
    if args.keep:
        LOG.info("RAFT inputs, BEM files and JSON kept in %s", work)
    else:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
