"""Peer benchmark: fowt_mdo against RAFT and Capytaine on the thesis's worked example.

The worked example of Tracy (2007): TLP, radius 10 m, draft 29.125 m, depth 200 m, eight
tendons at 488 t, sea states Hs 6 and 10 m. One run

1. evaluates it with :func:`fowt_mdo.study.evaluate.evaluate_designs` (analytic hydrodynamics):
   first (cold) call in this process, then the median of ``--our-repeats`` calls;
2. evaluates it with RAFT (``openraft``, optional: ``pip install -e '.[bench]'``) on copies of
   ``benchmarks/raft/TracyTLP_strip.yaml`` (strip theory) and ``TracyTLP_hams.yaml``
   (HAMS BEM via pyHAMS) with our load cases -- turbine operating at 11 m/s, no turbulence,
   our Pierson-Moskowitz sea as RAFT's JONSWAP with gamma 1 at its peak period -- timed the
   same way (``--repeats``), plus one untimed strip run with our tendon EA;
3. times the hydrodynamic coefficients alone on our grid: analytic backend against
   Capytaine (``cylinder_coefficients(..., backend="bem", cache=False)``).

It prints time ratios, natural frequencies and RMS responses side by side and the modelling
differences, and writes them as markdown (``--md``, default ``benchmarks/results_peers.md``).
A benchmark, not a test: nothing is asserted; a missing RAFT or pyHAMS is reported and skipped.
The RAFT inputs in ``benchmarks/raft/`` are read-only; edited copies go to a temporary directory
(``--keep``).
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import ctypes
import io
import math
import os
import shutil
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from fowt_mdo.constants import HUB_HEIGHT, ROTOR_THRUST, TONNE, WIND_SPEED, G, default_omega
from fowt_mdo.physics.waves import PM_BETA

RADIUS, DRAFT, DEPTH, TENSION_T = 10.0, 29.125, 200.0, 488.0
HS = (6.0, 10.0)
HERE = Path(__file__).resolve().parent
RAFT_DIR = HERE / "raft"
VARIANTS = {"strip": "TracyTLP_strip.yaml", "hams": "TracyTLP_hams.yaml", "strip_ea": "TracyTLP_strip.yaml"}
TIMED = ("strip", "hams")  # strip_ea: one untimed sensitivity run, RAFT strip with our tendon EA
LABEL = {"ours": "fowt_mdo", "strip": "RAFT strip", "hams": "RAFT HAMS", "strip_ea": "RAFT strip, our EA",
         "ours_rotor": "fowt_mdo, RAFT rotor damping"}
INSTALL_HINT = "RAFT not installed: pip install openraft  (or pip install -e '.[bench]'); RAFT part skipped"


def pm_peak_period(hs):
    """Peak period [s] of this project's one-parameter Pierson-Moskowitz spectrum."""
    return 2.0 * math.pi / (4.0 * PM_BETA / (5.0 * hs**2)) ** 0.25


def timed(fn, repeats):
    """(first call's result, cold seconds, median seconds of ``repeats`` further calls)."""
    t0 = time.perf_counter()
    result = fn()
    cold = time.perf_counter() - t0
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - t0)
    return result, cold, (statistics.median(runs) if runs else float("nan"))


def flush_fortran():
    """Flush the Fortran runtime's buffers (HAMS prints through libgfortran, which would flush
    them at exit, after silenced() has given the console back)."""
    try:
        with open("/proc/self/maps") as f:
            libs = {line.split()[-1] for line in f if "libgfortran" in line}
        for lib in libs:
            ctypes.CDLL(lib)._gfortran_flush_i4(None)
    except (OSError, AttributeError):
        pass


@contextlib.contextmanager
def silenced():
    """Swallow Python and native (C/Fortran, file descriptor 1 and 2) output and warnings."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = (os.dup(1), os.dup(2))
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()), \
                warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        flush_fortran()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, null):
            os.close(fd)


# ---------------------------------------------------------------------------- this project
def design_table(hs_values):
    return pd.DataFrame([dict(radius_m=RADIUS, draft_m=DRAFT, water_depth_m=DEPTH, mooring="tlp",
                              line_tension_t=TENSION_T, line_angle_deg=90.0, hs_m=hs)
                         for hs in hs_values])


def set_up_model(rows):
    """``run_model`` of an already set-up problem for ``rows``: one optimiser evaluation."""
    from fowt_mdo.study.model import build_problem

    prob = build_problem(mooring="tlp", num_designs=len(rows))
    prob.setup(check=False)

    cols = dict(radius=("radius_m", 1.0, "m"), draft=("draft_m", 1.0, "m"), hs=("hs_m", 1.0, "m"),
                water_depth=("water_depth_m", 1.0, "m"), line_angle=("line_angle_deg", 1.0, "deg"),
                line_tension=("line_tension_t", TONNE * G, "N"))

    def run():
        for name, (col, scale, unit) in cols.items():
            prob.set_val(name, rows[col].to_numpy(float) * scale, units=unit)
        prob.run_model()
        return prob

    return run


def run_ours(repeats):
    from fowt_mdo.physics import turbine
    from fowt_mdo.physics.mooring import lines as mooring_lines
    from fowt_mdo.study.evaluate import evaluate_designs

    one, both = design_table(HS[:1]), design_table(HS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _, cold1, warm1 = timed(lambda: evaluate_designs(one), repeats)
        out, cold2, warm2 = timed(lambda: evaluate_designs(both), repeats)
        prob, cold3, warm3 = timed(set_up_model(both), repeats)
    wn = out[["wn_surge", "wn_heave", "wn_pitch"]].iloc[0].to_numpy(float)
    cases = [dict(surge=r.rms_surge_m, pitch=r.rms_pitch_deg, acc=r.nacelle_rms_acc_g,
                  surge0=r.surge_offset_m, pitch0=r.pitch_offset_deg) for r in out.itertuples()]
    r0 = out.iloc[0]
    mass = r0.displacement_t - 8 * TENSION_T  # buoyancy = weight + vertical pretension
    g = prob.get_val
    m6 = g("dynamics.platform_mass_matrix")[0] + g("dynamics.turbine_mass_matrix")
    c6 = g("dynamics.c_hydro")[0] + g("dynamics.stiffness")[0]
    a6, grid = g("dynamics.added_mass")[0], default_omega()
    a_of_w = lambda om: np.array([[np.interp(om, grid, a6[:, i, j]) for j in range(6)]  # noqa: E731
                                  for i in range(6)])
    diag = dict(mass_t=mass, steel_t=r0.steel_mass_t, ballast_t=r0.concrete_mass_t, m15=m6[0, 4], c15=c6[0, 4],
                thrust_kn=ROTOR_THRUST / 1e3, b_aero=turbine.properties()["damping"][0, 0] / 1e3,
                ea=mooring_lines.line_type("tlp")["EA"], draft=DRAFT)
    times = {"one": (cold1, warm1), "both": (cold2, warm2), "run_model": (cold3, warm3)}
    return dict(wn=wn, wn_coupled=coupled_natural_frequencies(m6, a_of_w, c6), cases=cases, diag=diag,
                times=times, prob=prob)


def ours_with_rotor_damping(ours, b_aero):
    """Our responses again, with RAFT's 6x6 rotor damping in place of our 2T/U (attribution)."""
    from fowt_mdo.physics import dynamics, waves

    g, w = ours["prob"].get_val, default_omega()
    xi, _ = dynamics.raos(w, mass=g("dynamics.platform_mass_matrix") + g("dynamics.turbine_mass_matrix")[None],
                          added_mass=g("dynamics.added_mass"), damping=g("dynamics.damping") + b_aero,
                          stiffness=g("dynamics.c_hydro") + g("dynamics.stiffness"),
                          excitation=g("dynamics.excitation_re") + 1j * g("dynamics.excitation_im"))
    s = waves.spectrum("pm", w[None, :], hs=np.asarray(HS)[:, None])
    rms = dynamics.rms(w, xi, s)
    acc = dynamics.rms(w, -w**2 * (xi[..., 0] + HUB_HEIGHT * xi[..., 4]), s) / G
    cases = [dict(c, surge=rms[i, 0], pitch=np.degrees(rms[i, 4]), acc=acc[i])
             for i, c in enumerate(ours["cases"])]
    return dict(ours, cases=cases, diag=dict(ours["diag"], b_aero=b_aero[0, 0] / 1e3))


def coupled_natural_frequencies(mass, added_mass, stiffness, iterations=50):
    """Coupled surge, heave, pitch natural frequencies [rad/s] of the x-z plane dofs, each with
    ``A(w)`` at its own frequency (fixed point); eigenvectors matched to dofs as RAFT does."""
    sub = np.ix_([0, 2, 4], [0, 2, 4])
    out = []
    for mode in range(3):
        om = 1.0
        for _ in range(iterations):
            val, vec = np.linalg.eig(np.linalg.solve(mass[sub] + added_mass(om)[sub], stiffness[sub]))
            claimed = []
            for row in (2, 1, 0):  # rotations first, then the largest entry not yet claimed
                amp = np.abs(vec[row]).copy()
                amp[claimed] = -1.0
                claimed.append(int(np.argmax(amp)))
            om = float(np.sqrt(abs(val[claimed[2 - mode]].real)))
        out.append(om)
    return np.array(out)


# ---------------------------------------------------------------------------- RAFT
def raft_design(path):
    """The RAFT input with its load cases replaced by this project's two cases."""
    with open(path) as f:
        design = yaml.safe_load(f)
    keys = ["wind_speed", "wind_heading", "turbulence", "turbine_status", "yaw_misalign",
            "wave_spectrum", "wave_period", "wave_height", "wave_heading", "wave_gamma"]
    shipped = [dict(zip(design["cases"]["keys"], row)) for row in design["cases"]["data"]]
    design["cases"] = {"keys": keys, "data": [
        [WIND_SPEED, 0, 0.0, "operating", 0, "JONSWAP", round(pm_peak_period(hs), 4), hs, 0, 1.0]
        for hs in HS]}
    return design, shipped


def raft_once(raft, design, mesh_dir):
    model = raft.Model(copy.deepcopy(design))
    model.analyzeUnloaded()
    model.analyzeCases(meshDir=str(mesh_dir))
    model.solveEigen()
    return model


def raft_results(model, design):
    fowt = model.fowtList[0]
    fns = 2.0 * np.pi * np.asarray(model.results["eigen"]["frequencies"])  # Hz -> rad/s
    cases = []
    for i in range(len(HS)):
        m = model.results["case_metrics"][i][0]
        cases.append(dict(surge=m["surge_std"], pitch=m["pitch_std"], acc=m["AxRNA_std"][0] / G,
                          surge0=m["surge_avg"], pitch0=m["pitch_avg"]))
    member = design["platform"]["members"][0]
    c6 = fowt.C_struc + fowt.C_hydro + fowt.C_moor
    diag = dict(mass_t=fowt.M_struc[0, 0] / TONNE, steel_t=fowt.m_shell / TONNE, m15=fowt.M_struc[0, 4],
                c15=c6[0, 4], ballast_t=float(np.sum(fowt.m_ballast)) / TONNE,
                thrust_kn=fowt.f_aero0[0, 0] / 1e3, b_aero=fowt.B_aero[0, 0, 0, 0] / 1e3,
                ea=float(design["mooring"]["line_types"][0]["stiffness"]),
                draft=-float(member["rA"][2]))
    return dict(wn=fns[[0, 2, 4]], wn_coupled=fns[[0, 2, 4]], cases=cases, diag=diag,
                b_aero=fowt.B_aero[:, :, 0, 0])


def with_tendon_ea(design, ea):
    """The design with every tendon's EA set to ``ea`` and its length cut to keep its tension."""
    lt = design["mooring"]["line_types"][0]
    span = DEPTH + float(design["platform"]["members"][0]["rA"][2])  # anchor to keel fairlead
    for line in design["mooring"]["lines"]:
        tension = lt["stiffness"] * (span / line["length"] - 1.0)  # elastic, weight neglected
        line["length"] = span * ea / (ea + tension)
    lt["stiffness"] = ea
    return design


def run_raft(variant, repeats, work):
    """RAFT on one input of ``RAFT_DIR`` (edited copy); a dict of results, or a string saying why not."""
    try:
        import raft
    except ImportError:
        return INSTALL_HINT
    if variant == "hams":
        try:
            import pyhams.pyhams  # noqa: F401
        except ImportError as e:
            return f"pyHAMS not importable ({e}): pip install pyhams; RAFT HAMS variant skipped"
    src = RAFT_DIR / VARIANTS[variant]
    if not src.is_file():
        return f"RAFT input {src} not found; variant skipped"
    design, shipped = raft_design(src)
    if variant == "strip_ea":
        from fowt_mdo.physics.mooring import lines as mooring_lines

        design = with_tendon_ea(design, mooring_lines.line_type("tlp")["EA"])
        repeats = 0
    with open(work / f"{variant}_{VARIANTS[variant]}", "w") as f:
        yaml.safe_dump(design, f, sort_keys=False)
    cwd = os.getcwd()
    try:
        os.chdir(work)  # RAFT and HAMS write their files under the working directory
        with silenced():
            model, cold, warm = timed(lambda: raft_once(raft, design, work / f"BEM_{variant}"),
                                      repeats)
    except Exception as e:  # a benchmark reports a peer's failure instead of crashing
        return f"RAFT {variant} failed: {type(e).__name__}: {e}"
    finally:
        os.chdir(cwd)
    res = raft_results(model, design)
    res["times"] = {"both": (cold, warm)}
    res["shipped"] = shipped
    return res


# ---------------------------------------------------------------------------- hydrodynamics
def run_hydro(repeats, bem_repeats, skip_bem):
    from fowt_mdo.physics.hydrodynamics import cylinder_coefficients

    w = default_omega()
    out = {"omega": w}
    ana, c_a, w_a = timed(lambda: cylinder_coefficients(RADIUS, DRAFT, DEPTH, w), repeats)
    out["analytic"] = (c_a, w_a)
    if skip_bem:
        out["bem"] = "Capytaine skipped (--skip-bem)"
        return out
    try:  # an ImportError here is the BEM backend or Capytaine missing
        with silenced():
            ref, c_b, w_b = timed(lambda: cylinder_coefficients(RADIUS, DRAFT, DEPTH, w, backend="bem",
                                                                cache=False), bem_repeats)
    except Exception as e:
        out["bem"] = f"Capytaine failed: {type(e).__name__}: {e}; Capytaine part skipped"
        return out
    out["bem"] = (c_b, w_b)
    dev = {}
    for name, i in (("11", 0), ("33", 2), ("55", 4)):
        for key, a, b in (("A", ana.added_mass, ref.added_mass), ("B", ana.radiation_damping,
                                                                    ref.radiation_damping)):
            dev[key + name] = np.max(np.abs(a[:, i, i] - b[:, i, i])) / np.max(np.abs(b[:, i, i]))
        xa, xb = np.abs(ana.excitation_force[:, i]), np.abs(ref.excitation_force[:, i])
        dev["|X" + name[0] + "|"] = np.max(np.abs(xa - xb)) / np.max(xb)
    out["deviation"] = dev
    return out


# ---------------------------------------------------------------------------- report
def fmt(x):
    if x is None or not np.isfinite(x):
        return "-"
    return f"{x:.3g}" if abs(x) < 1000 or abs(x) >= 1e5 else f"{x:.0f}"


def table(header, rows):
    """A list of text lines and a markdown table for the same header and rows of strings."""
    widths = [max(len(str(r[j])) for r in [header, *rows]) for j in range(len(header))]
    line = lambda r: "  ".join(str(c).ljust(w) if j == 0 else str(c).rjust(w)  # noqa: E731
                               for j, (c, w) in enumerate(zip(r, widths)))
    text = [line(header), "  ".join("-" * w for w in widths)] + [line(r) for r in rows]
    md = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] + ["--:"] * (len(header) - 1)) + "|"]
    md += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return text, md


def timing_rows(ours, peers, hydro):
    rows = []
    o1, o2 = ours["times"]["one"], ours["times"]["both"]
    rows.append(["fowt_mdo evaluate_designs, 1 row (Hs 6 m), first call", fmt(o1[0]), fmt(o1[1]), ""])
    rows.append(["fowt_mdo evaluate_designs, 2 rows (Hs 6, 10 m)", fmt(o2[0]), fmt(o2[1]), ""])
    o3 = ours["times"]["run_model"]
    rows.append(["fowt_mdo run_model of a set-up problem, 2 rows", fmt(o3[0]), fmt(o3[1]), ""])
    ratios = {}
    for v, res in peers.items():
        if isinstance(res, dict) and v in TIMED:
            c, w = res["times"]["both"]
            w = w if np.isfinite(w) else c
            ratios[v] = (w / o2[1], w / o3[1])
            rows.append([f"{LABEL[v]}, 2 operating cases (Hs 6, 10 m)", fmt(c), fmt(w),
                         f"{ratios[v][0]:.0f}x (vs run_model: {ratios[v][1]:.0f}x)"])
    n = hydro["omega"].size
    ca, wa = hydro["analytic"]
    rows.append([f"hydrodynamics only, analytic, {n} frequencies", fmt(ca), fmt(wa), ""])
    if isinstance(hydro["bem"], tuple):
        cb, wb = hydro["bem"]
        ref = wb if np.isfinite(wb) else cb
        rows.append([f"hydrodynamics only, Capytaine BEM (fine mesh, no cache), {n} frequencies",
                     fmt(cb), fmt(wb), f"{ref / wa:.0f}x ({ref / n:.2f} s per frequency)"])
    return rows, ratios


def response_rows(ours, peers):
    cols = [v for v, r in peers.items() if isinstance(r, dict)]
    rows = []
    pct = [j for j, v in enumerate(cols) if v in TIMED]

    def add(name, a, bs):
        row = [name, fmt(a)] + [fmt(b) for b in bs]
        row += [f"{100 * (bs[j] / a - 1):+.0f} %" + (" !" if abs(bs[j] / a - 1) > 0.2 else "")
                if a else "-" for j in pct]
        rows.append(row)

    for j, dof in enumerate(("surge", "heave", "pitch")):
        add(f"natural frequency {dof} [rad/s] (ours: wn_{dof})", ours["wn"][j],
            [peers[v]["wn"][j] for v in cols])
    for j, dof in enumerate(("surge", "heave", "pitch")):
        add(f"  coupled eigen-analysis, {dof} [rad/s]", ours["wn_coupled"][j],
            [peers[v]["wn_coupled"][j] for v in cols])
    for i, hs in enumerate(HS):
        for key, name in (("surge", "RMS surge [m]"), ("pitch", "RMS pitch [deg]"),
                          ("acc", "RMS nacelle acceleration [g]"), ("surge0", "mean surge offset [m]"),
                          ("pitch0", "mean pitch [deg]")):
            add(f"Hs {hs:g} m: {name}", ours["cases"][i][key], [peers[v]["cases"][i][key] for v in cols])
    for key, name in (("mass_t", "floating mass (hull + ballast + turbine) [t]"),
                      ("steel_t", "hull steel [t]"), ("ballast_t", "ballast [t]"),
                      ("draft", "draft [m]"), ("m15", "surge-pitch mass coupling M15 [kg m]"),
                      ("c15", "surge-pitch stiffness C15 at the offset [N]"), ("ea", "tendon EA per line [N]"),
                      ("thrust_kn", "mean rotor thrust [kN]"),
                      ("b_aero", "aerodynamic surge damping at the hub [kN s/m]")):
        add(name, ours["diag"][key], [peers[v]["diag"][key] for v in cols])
    header = (["quantity", LABEL["ours"]] + [LABEL[v] for v in cols]
              + [f"{LABEL[cols[j]]} vs ours" for j in pct])
    return header, rows


def differences(ours, peers, hydro):
    """The modelling differences, with the numbers of this run."""
    d, w = ours["diag"], hydro["omega"]
    raft = next((r for r in peers.values() if isinstance(r, dict)), None)
    tp = ", ".join(f"Tp {pm_peak_period(h):.3f} s at Hs {h:g} m" for h in HS)
    lines = [f"Sea state: ours the one-parameter Pierson-Moskowitz (ITTC) spectrum in Hs; RAFT "
             f"JONSWAP with gamma 1 (= Bretschneider) at our peak period ({tp}; the shipped inputs' "
             f"values too): same shape, ITTC's constants give 0.2 % more variance. Head seas, +x.",
             f"Frequency grid: ours {w.size} points {w[0]:g}-{w[-1]:g} rad/s; RAFT its input's "
             f"0.0025 Hz steps to 0.6 Hz (0.0157-3.77 rad/s, 240 points)."]
    if raft is None:
        return lines
    r = raft["diag"]
    shipped = "; ".join(f"{c['turbine_status']} {c['wind_speed']:g} m/s Hs {c['wave_height']:g} m"
                        for c in raft["shipped"])
    return lines + [
        f"Load cases: the shipped RAFT inputs hold four ({shipped}); the copies run here hold "
        f"two: operating at {WIND_SPEED:g} m/s (ours), no turbulence (no wind excitation, as "
        f"ours), Hs 6 and 10 m.",
        f"Rotor: ours a fixed {d['thrust_kn']:.0f} kN thrust at {HUB_HEIGHT:g} m and quasi-steady "
        f"damping 2T/U = {d['b_aero']:.0f} kN s/m at the hub; RAFT CCBlade on the NREL 5 MW "
        f"blade (aeroServoMod 1, no control): {r['thrust_kn']:.0f} kN and {r['b_aero']:.0f} kN s/m. "
        "Column 'fowt_mdo, RAFT rotor damping': our model with RAFT's 6x6 rotor damping matrix.",
        f"Tendons: both MoorPy; ours EA {d['ea']:.3g} N per line (MoorPy wire rope at the "
        f"thesis's 3050 t MBL), stiffness at the static offset; RAFT EA {r['ea']:.3g} N (the "
        f"thesis's 70.4e6 N/m heave stiffness), fixed lengths, stiffness at its mean offset. "
        "Column 'RAFT strip, our EA': one untimed strip run with our EA, lengths cut to keep "
        "the pretension.",
        f"Hull: ours draft {d['draft']:g} m, 15 mm shell ({d['steel_t']:.0f} t), concrete "
        f"2562.5 kg/m^3 ({d['ballast_t']:.0f} t), tower base at the waterline; RAFT draft "
        f"{r['draft']:g} m, 30 mm shell, 50/30 mm caps ({r['steel_t']:.0f} t), ballast 2400 kg/m^3 "
        f"({r['ballast_t']:.0f} t), tower base at +5 m; total mass within 1 %.",
        "Hydrodynamics: ours linear potential flow (exact cylinder, finite depth), no viscous "
        "drag. RAFT strip: Morison inertia (Ca 1.0, end 0.9) and Froude-Krylov excitation, no "
        "radiation damping; RAFT HAMS: BEM on its own panel mesh. Both RAFT variants add "
        "linearised quadratic drag (Cd 0.8, end 0.6).",
        "Natural frequencies: ours (wn_*) uncoupled, sqrt(C_jj / (M_jj + A_jj(w_j))); the "
        "'coupled eigen-analysis' rows solve our surge-heave-pitch eigenproblem with A(w) at "
        "each mode's frequency, like RAFT's (Morison or lowest-frequency BEM added mass).",
        "Pitch below resonance is the small remainder of the wave moment less the surge-"
        "coupling moments (mass M15, tendons C15, rotor damping b z_hub times the surge "
        "velocity), so the rotor damping model moves it a lot; at resonance strip theory "
        "lacks radiation damping.",
    ]


def report(ours, peers, hydro, args):
    title = (f"Peer benchmark: worked example (TLP, r {RADIUS:g} m, d {DRAFT:g} m, h {DEPTH:g} m, "
             f"8 x {TENSION_T:g} t, Hs 6 and 10 m)")
    how = (f"`benchmarks/bench_peers.py`, {os.cpu_count()} cores, load average {args.load[0]:.1f} at "
           f"the start, {os.getloadavg()[0]:.1f} at the end. Cold = first call in the process; warm = "
           f"median of {args.our_repeats} (ours), {args.repeats} (RAFT), {args.bem_repeats} (Capytaine) "
           "further calls.")
    out, md = [title, how, ""], [f"### {title}", "", how, ""]
    rows, ratios = timing_rows(ours, peers, hydro)
    text, mdt = table(["timing", "cold [s]", "warm [s]", "peer / ours (warm)"], rows)
    out += text
    md += mdt + [""]
    notes = [r for r in peers.values() if isinstance(r, str)]
    notes += [hydro["bem"]] if isinstance(hydro["bem"], str) else []
    for v, (ratio, ratio_rm) in ratios.items():
        verdict = "meets" if ratio >= 300 else "misses"
        notes.append(f"{LABEL[v]} / fowt_mdo, one design, both sea states, warm: {ratio:.0f}x with "
                     f"evaluate_designs ({verdict} the 300x target), {ratio_rm:.0f}x with run_model "
                     "of a set-up problem")
    out += [""] + notes + [""]
    md += [f"- {n}" for n in notes] + [""]
    if "deviation" in hydro:
        dev = ", ".join(f"{k} {100 * v:.1f} %" for k, v in hydro["deviation"].items())
        s = f"analytic vs Capytaine, max |difference| over the grid / max |Capytaine|: {dev}"
        out += [s, ""]
        md += [f"- {s}", ""]
    header, rows = response_rows(ours, peers)
    text, mdt = table(header, rows)
    out += text + ["", "('!' marks a difference above 20 %)", "", "Modelling differences:"]
    md += mdt + ["", "`!` marks a difference above 20 %.", "", "Modelling differences:", ""]
    for line in differences(ours, peers, hydro):
        out.append(f"- {line}")
        md.append(f"- {line}")
    return "\n".join(out), "\n".join(md) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="warm RAFT runs (after the cold one)")
    parser.add_argument("--our-repeats", type=int, default=20, help="warm runs of ours and analytic")
    parser.add_argument("--bem-repeats", type=int, default=1, help="warm Capytaine runs")
    parser.add_argument("--skip-bem", action="store_true", help="do not run Capytaine")
    parser.add_argument("--skip-raft", action="store_true", help="do not run RAFT")
    parser.add_argument("--skip-hams", action="store_true", help="do not run RAFT's HAMS variant")
    parser.add_argument("--md", type=Path, default=HERE / "results_peers.md",
                        help="markdown snippet to write ('-' for none)")
    parser.add_argument("--keep", action="store_true", help="keep the RAFT work directory")
    args = parser.parse_args(argv)
    args.load = os.getloadavg()

    print("fowt_mdo ...", flush=True)
    ours = run_ours(args.our_repeats)
    print("hydrodynamics (analytic, Capytaine) ...", flush=True)
    hydro = run_hydro(args.our_repeats, args.bem_repeats, args.skip_bem)
    peers = {}
    work = Path(tempfile.mkdtemp(prefix="bench_peers_"))
    if not args.skip_raft:
        for v in VARIANTS:
            if v == "hams" and args.skip_hams:
                peers[v] = "RAFT HAMS variant skipped (--skip-hams)"
                continue
            print(f"{LABEL[v]} ...", flush=True)
            peers[v] = run_raft(v, args.repeats, work)
            if peers[v] == INSTALL_HINT:
                break
        if isinstance(peers.get("strip"), dict):
            peers["ours_rotor"] = ours_with_rotor_damping(ours, peers["strip"]["b_aero"])
    if args.keep:
        print(f"RAFT inputs and BEM files kept in {work}")
    else:
        shutil.rmtree(work, ignore_errors=True)
    text, md = report(ours, peers, hydro, args)
    print("\n" + text)
    if str(args.md) != "-":
        args.md.write_text(md)
        print(f"\nmarkdown written to {args.md}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
