"""Markdown report of the peer benchmark (``bench_peers.py``) and its attribution checks.

Per design, a table of fowt_mdo against RAFT in the matched and the best-estimate physics;
every difference above :data:`THRESHOLD` is marked, and :data:`CHECKS` lists the one-input
RAFT runs that name a cause: each runs RAFT again with one input changed, and the report
shows the difference to fowt_mdo before and after.
"""

from __future__ import annotations

import os

import numpy as np

#: relative difference above which a row is marked (and wants a named cause)
THRESHOLD = 0.10
QUANTITIES = (
    ("wn_surge", "natural frequency surge [rad/s]"), ("wn_heave", "natural frequency heave [rad/s]"),
    ("wn_pitch", "natural frequency pitch [rad/s]"), ("surge_offset_m", "static surge offset [m]"),
    ("heave_offset_m", "static heave offset [m]"), ("pitch_offset_deg", "static pitch [deg]"),
    ("windward_static_t", "windward line tension, static [t]"),
    ("leeward_static_t", "leeward line tension, static [t]"),
    ("rms_surge_m", "RMS surge [m]"), ("rms_heave_m", "RMS heave [m]"),
    ("rms_pitch_deg", "RMS pitch [deg]"), ("nacelle_rms_acc_g", "RMS nacelle acceleration [g]"),
    ("windward_rms_t", "windward line tension RMS [t]"), ("leeward_rms_t", "leeward line tension RMS [t]"),
)
#: one-input RAFT runs: design index, physics, hydro (None: the comparison's; "other": the
#: other of strip/hams), RAFT-input
#: edits, the quantities it should move, and the cause it tests
CHECKS = [
    {"design": 2, "physics": "matched", "hydro": "other", "edits": {},
     "quantities": ["rms_surge_m", "rms_pitch_deg", "nacelle_rms_acc_g", "windward_rms_t"],
     "cause": "RAFT's strip theory (Morison inertia, Froude-Krylov excitation, no radiation "
              "damping, no diffraction) against its HAMS potential flow: without wave radiation "
              "damping the broad, shallow taut hull's surge-pitch resonance is undamped but for "
              "the rotor; fowt_mdo is potential flow, so HAMS is the like-for-like run"},
]


def fmt(x):
    """Three significant digits (integers above 1000); '-' for missing."""
    if x is None or not np.isfinite(x):
        return "-"
    return f"{x:.3g}" if abs(x) < 1000 else f"{x:.0f}"


def pct(a, b):
    """RAFT vs fowt_mdo in percent, '!' above the threshold ('-' when fowt_mdo's is 0)."""
    if a is None or b is None or not np.isfinite(a) or not np.isfinite(b) or a == 0:
        return "-", False
    rel = b / a - 1.0
    big = abs(rel) > THRESHOLD
    return f"{100 * rel:+.0f} %" + (" !" if big else ""), big


def _raft_index(raft):
    """{(design, physics): result} of the comparison runs (no edits)."""
    return {(r["spec"]["design"], r["spec"]["physics"]): r for r in raft
            if not r["spec"].get("edits") and not r["spec"]["tag"].startswith("check")}


def design_table(i, entry, runs):
    """Markdown lines of one design's table and the list of its marked differences."""
    d = entry["design"]
    lines = [f"### {d['name']}: r {d['radius_m']:g} m, draft {d['draft_m']:g} m, depth "
             f"{d['water_depth_m']:g} m, {d['mooring']}, {d['line_tension_t']:g} t per line, "
             f"{d['line_angle_deg']:g} deg", ""]
    header = ["quantity"]
    for phys in ("matched", "best"):
        header += [f"{phys}: fowt_mdo", f"{phys}: RAFT", f"{phys}: RAFT vs ours"]
    lines += ["| " + " | ".join(header) + " |", "|---" + "|--:" * (len(header) - 1) + "|"]
    marked = []
    for key, label in QUANTITIES:
        row = [label]
        for phys in ("matched", "best"):
            ours = entry["fowt"][phys].get(key)
            r = runs.get((i, phys))
            theirs = r.get(key) if r and "error" not in r else None
            p, big = pct(ours, theirs)
            row += [fmt(ours), fmt(theirs), p]
            if big:
                marked.append((d["name"], phys, label, ours, theirs, p))
        lines.append("| " + " | ".join(row) + " |")
    for phys in ("matched", "best"):
        r = runs.get((i, phys))
        if r and "error" in r:
            lines += ["", f"RAFT {phys} failed: {r['error']}"]
    return lines + [""], marked


def input_check(entry, runs, i):
    """One line: RAFT's masses and stiffnesses of the input against fowt_mdo's."""
    r = runs.get((i, "matched"))
    if not r or "error" in r:
        return ""
    ri, dg = entry["raft_inputs"], r["diag"]
    m = ri["platform_mass"] + ri["turbine_mass"]
    i55 = ri["platform_mass_matrix"][4][4] + ri["turbine_mass_matrix"][4][4]
    return (f"RAFT input built from fowt_mdo: mass {dg['mass_t']:.1f} t (fowt_mdo {m / 1e3:.1f}), "
            f"steel {dg['steel_t']:.1f} t, ballast {dg['ballast_t']:.1f} t, tower {dg['tower_t']:.1f} t, "
            f"I55 about the waterline {dg['I55']:.4g} (fowt_mdo {i55:.4g}) kg m^2; line "
            f"{ri['line']['material']} EA {ri['line']['EA']:.3g} N, {ri['line']['mass']:.1f} kg/m, "
            f"length {ri['line_length']:.2f} m, anchor radius {ri['anchor_radius']:.2f} m; RAFT rotor "
            f"thrust {dg['thrust_kn']:.0f} kN, surge damping {dg['b_aero11_kns']:.1f} kN s/m "
            f"(fowt_mdo {ri['rotor_bem']['thrust'] / 1e3:.0f} kN, {ri['rotor_bem']['damping'] / 1e3:.1f}).")


def checks_section(fowt, raft, runs, args):
    """Markdown of the attribution checks: the gap to fowt_mdo before and after the change."""
    lines = ["## One-input checks", "",
             "Each runs RAFT again with one input changed; the gap to fowt_mdo before and after. The "
             "hydrodynamics run shows why the comparison uses HAMS: on strip theory the gap opens.",
             "",
             "| design | physics | change | quantity | fowt_mdo | RAFT | RAFT changed | gap before | "
             "gap after |",
             "|---|---|---|---|--:|--:|--:|--:|--:|"]
    checks = [r for r in raft if r["spec"]["tag"].startswith("check")]
    for r, c in zip(checks, CHECKS):
        entry = fowt["designs"][c["design"]]
        base = runs.get((c["design"], c["physics"]))
        change = ", ".join(f"`{k}` = {v}" for k, v in c["edits"].items()) or f"hydro {r['spec']['hydro']}"
        if "error" in r or not base or "error" in base:
            lines.append(f"| {entry['design']['name']} | {c['physics']} | {change} | failed: "
                         f"{r.get('error', 'no baseline')} | | | | | |")
            continue
        for q in c["quantities"]:
            ours = entry["fowt"][c["physics"]][q]
            label = dict(QUANTITIES)[q]
            lines.append(f"| {entry['design']['name']} | {c['physics']} | {change} | {label} | "
                         f"{fmt(ours)} | {fmt(base[q])} | {fmt(r[q])} | {pct(ours, base[q])[0]} | "
                         f"{pct(ours, r[q])[0]} |")
    lines += [""] + [f"- {CHECKS[k]['cause']}" for k in range(len(checks))] + [""]
    return lines


def offset_section(offset_checks):
    """Markdown of the fowt_mdo-side checks: fowt_mdo's mooring at RAFT's mean offset."""
    if not offset_checks:
        return []
    lines = ["Static tensions with fowt_mdo's own mooring (`system.at_offset`, the product's function) "
             "evaluated at RAFT's mean offset instead of fowt_mdo's (one input changed: the offset):", "",
             "| design | physics | RAFT offset (surge, heave, pitch) | quantity | fowt_mdo | RAFT | "
             "fowt_mdo at RAFT's offset | gap before | gap after |", "|---|---|---|---|--:|--:|--:|--:|--:|"]
    for c in offset_checks:
        for q, ours, theirs, moved in c["rows"]:
            lines.append(f"| {c['name']} | {c['physics']} | {c['offset']} | {dict(QUANTITIES)[q]} | "
                         f"{fmt(ours)} | {fmt(theirs)} | {fmt(moved)} | {pct(ours, theirs)[0]} | "
                         f"{pct(moved, theirs)[0]} |")
    return lines + ["", "- " + OFFSET_CAUSE, ""]


OFFSET_CAUSE = ("RAFT's static solver (`Model.solveStatics`) stops when every translation is within "
                "its hard-coded tolerance of 0.05 m (0.005 rad for rotations), not an input: on the "
                "60 m TLP the tendons' set-down at the 1 m surge offset is 1.5 cm, so RAFT stays at "
                "heave ~0 with the 31 m tendons (EA/L 9400 t/m per line) stretched by 1.5 cm, 137 t "
                "each; fowt_mdo's mooring at RAFT's offset gives RAFT's tensions. The same stop explains the "
                "heave offset row of that design (RAFT -0.07 mm against fowt_mdo's -14.6 mm).")


def heave_section(heave_checks):
    """Markdown of the heave natural-frequency check (fowt_mdo's A33 where RAFT takes it)."""
    if not heave_checks:
        return []
    lines = ["Heave natural frequency with fowt_mdo's own added mass A33 taken at HAMS's lowest "
             "frequency (where RAFT's `solveEigen` takes `A_BEM[:, :, 0]`) instead of at the "
             "resonance (one input changed: the frequency of A33):", "",
             "| design | fowt_mdo wn_heave | RAFT | fowt_mdo, A33 at RAFT's frequency | "
             "A33(w0) / A33(wn) | gap before | gap after |",
             "|---|--:|--:|--:|--:|--:|--:|"]
    for name, ours, theirs, moved, a33 in heave_checks:
        lines.append(f"| {name} | {fmt(ours)} | {fmt(theirs)} | {fmt(moved)} | {a33[0] / a33[1]:.2f} | "
                     f"{pct(ours, theirs)[0]} | {pct(moved, theirs)[0]} |")
    return lines + ["", "- " + HEAVE_CAUSE, ""]


HEAVE_CAUSE = ("RAFT's eigen-analysis uses the BEM added mass at its lowest frequency for every "
               "mode; fowt_mdo's coupled frequencies take A(w) at each mode's own frequency. Heave "
               "added mass of a shallow, wide disc falls steeply with frequency, so the stiff TLP "
               "heave modes (3-7 rad/s) come out lower in RAFT. The responses are not affected "
               "(both use A(w) at every frequency in the RAOs).")


def grid_section(grid_checks):
    """Markdown of the frequency-grid check (fowt_mdo matched on the resolved grid)."""
    if not grid_checks:
        return []
    lines = ["Matched RMS rows above the threshold, fowt_mdo again on its resolved grid "
             "(`grid='resolved'`) instead of the uniform 80 points (one input changed):", "",
             "| design | quantity | fowt_mdo | RAFT | fowt_mdo, resolved grid | gap before | gap after |",
             "|---|---|--:|--:|--:|--:|--:|"]
    for name, q, ours, theirs, moved in grid_checks:
        lines.append(f"| {name} | {dict(QUANTITIES)[q]} | {fmt(ours)} | {fmt(theirs)} | {fmt(moved)} | "
                     f"{pct(ours, theirs)[0]} | {pct(moved, theirs)[0]} |")
    return lines + ["", "- " + GRID_CAUSE, ""]


GRID_CAUSE = ("Where the gap closes: the uniform 80-point grid (0.05 rad/s steps) of the thesis "
              "physics under-resolves a lightly damped resonance inside the wave band (the slack "
              "design's heave at 0.62 rad/s); RAFT's grid has 0.0157 rad/s steps. Where it does "
              "not close, the cause is elsewhere (see the notes).")


#: causes named without a closing one-input run, and differences still open (this run's numbers)
NOTES = [
    "Static heave offset of the slack design (RAFT -0.138 m, ours -0.125 m, +11 %) and of the "
    "taut design (-2.1 mm against -1.4 mm): both inside RAFT's 0.05 m static tolerance (above), "
    "not checked by a run.",
    "Surge natural frequency of the 60 m TLP (+23 %): fowt_mdo's own mooring at RAFT's offset has "
    "K11 1.760e6 N/m (RAFT's C_moor: 1.7606e6) against 1.418e6 at ours, +24 % stiffness, which "
    "accounts for about +11 % of the frequency; the rest is open.",
    "Tension RMS of the 60 m TLP (RAFT 6x ours): not from the linearisation point (fowt_mdo's dT/dx "
    "is 291 t/m at both offsets); open. Suspect RAFT's mooring tension transfer without the "
    "surge-heave set-down coupling that cancels most of dT/dx in ours.",
    "RMS pitch of the slack design (+35-39 %, both physics, not closed by the resolved grid) and "
    "of the 200 m TLP (+15 %): open. Candidates not yet run: RAFT evaluates the rotor at the 13 deg "
    "mean pitch (tilted damping axis and lever), fowt_mdo at zero.",
    "The RAFT inputs were built from the JSON of the fowt_mdo run they are compared with; the "
    "`--raft-json` reuse (benchmarks/raft/peers_raft_results.json) assumes the product's masses, "
    "line lengths and rotor have not changed since.",
]


def report(fowt, raft, args, offset_checks=(), heave_checks=(), grid_checks=()):
    """The whole markdown page."""
    runs = _raft_index(raft)
    hydro = getattr(args, "hydro", "hams")
    t = fowt["timing"]
    raft_s = [r["seconds"] for r in runs.values() if "seconds" in r]
    md = ["# Peer benchmark: fowt_mdo against RAFT 2.0.4 on fowt_mdo's designs", "",
          f"`benchmarks/bench_peers.py` (helpers `peers_fowt.py`, `peers_raft.py`, `peers_report.py`), "
          f"{os.cpu_count()} cores. Hs {fowt['hs']:g} m (RAFT: JONSWAP gamma 1 at Tp "
          f"{fowt['tp']:.3f} s, ours Pierson-Moskowitz), operating at 11 m/s, head seas and wind. "
          f"RAFT hydrodynamics: {hydro}. Marked `!`: differences above {100 * THRESHOLD:.0f} %.", "",
          "- matched: fowt_mdo `physics='thesis', rotor='bem', natural_frequencies='coupled'`; RAFT "
          "no drag, CCBlade rotor (aeroServoMod 1: the same thrust and damping as ours).",
          "- best: fowt_mdo `physics='best'`; RAFT with Morison drag Cd 0.8 side, 0.6 end.", "",
          f"Timing: fowt_mdo `evaluate_designs` on the {t['matched']['rows']} designs: first call "
          f"{t['matched']['cold_s']:.2f} s, warm {t['matched']['warm_s']:.3f} s (matched), "
          f"{t['best']['warm_s']:.3f} s (best); RAFT {np.mean(raft_s) if raft_s else float('nan'):.1f} s "
          f"per design and physics (mean of {len(raft_s)} runs, {hydro}).", ""]
    marked = []
    for i, entry in enumerate(fowt["designs"]):
        lines, m = design_table(i, entry, runs)
        md += lines + [input_check(entry, runs, i), ""]
        marked += m
    md += ["## Differences above 10 %", "",
           "| design | physics | quantity | fowt_mdo | RAFT | RAFT vs ours |", "|---|---|---|--:|--:|--:|"]
    md += [f"| {n} | {p} | {q} | {fmt(a)} | {fmt(b)} | {s} |" for n, p, q, a, b, s in marked]
    md += [""] + checks_section(fowt, raft, runs, args) + offset_section(offset_checks)
    md += heave_section(heave_checks) + grid_section(grid_checks)
    md += ["## Notes and open differences", ""] + [f"- {n}" for n in NOTES] + [""]
    return "\n".join(md) + "\n"
