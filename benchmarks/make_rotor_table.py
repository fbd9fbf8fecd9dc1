"""Generate the NREL 5 MW rotor table ``fowt_mdo/data/nrel5mw_rotor.csv`` with CCBlade.

Run in the benchmark venv, never in the product's (WISDEM pins an old MoorPy)::

    python3 -m venv ../venv_bench                        # beside the repository
    ../venv_bench/bin/pip install openraft==2.0.4         # pulls wisdem (CCBlade)
    ../venv_bench/bin/python benchmarks/make_rotor_table.py

What it does, in one run (a few seconds):

1. Builds RAFT 2.0.4's ``Rotor`` (``raft.raft_rotor``) from the ``turbine`` block of
   ``benchmarks/raft/TracyTLP_strip.yaml``: the NREL 5 MW blade (28 geometry rows, eight
   airfoil stations, the DU/NACA64 polars), hub, precone, shaft tilt, overhang and the
   ``wt_ops`` operating-point table exactly as RAFT's own ``designs/OC3spar.yaml`` (NREL 5 MW
   on the OC3 spar) carries them. RAFT turns that into the CCBlade object it uses itself
   (20 equal blade elements, polars blended in relative thickness, tip and hub losses, wake
   rotation, 4 azimuth sectors, power-law shear with the site's exponent).
2. Sweeps that CCBlade object over 3-25 m/s every 0.5 m/s at the ``wt_ops`` rotor speed and
   pitch (linear in wind speed, as RAFT's ``runCCBlade`` does), writing thrust, power and
   the damping. The damping is RAFT 2.0.4's (``Rotor.calcAero`` with ``aeroServoMod: 1``,
   the setting of OC3spar.yaml and of our RAFT inputs): ``b = dT/dU`` from CCBlade's
   analytic derivative at frozen rotor speed and pitch, frequency independent, no added
   mass, acting along the shaft axis ``q`` (tilted 5 deg), so its along-wind (surge) entry
   is ``b q_x^2``. Beside it: dT/dU by central differences (independent of CCBlade's
   gradient) and the old quasi-steady ``2 T / U``.
3. Calls RAFT's own ``calcAero`` at 11 m/s and writes its thrust and damping to
   ``tests/data/rotor_raft_reference.csv`` (the CI test compares the shipped table with it),
   and logs the numbers ``benchmarks/results_rotor.md`` quotes: the controlled variant
   (``aeroServoMod: 2``) over 0.05-0.5 rad/s, the one-input-at-a-time study of the gap
   between the thesis's 800 kN and CCBlade's thrust at 11 m/s, and the added-mass sizing.
"""

from __future__ import annotations

import argparse
import copy
import logging
from importlib import metadata
from pathlib import Path

import numpy as np
import yaml
from raft.helpers import getFromDict
from raft.raft_rotor import Rotor

LOG = logging.getLogger("make_rotor_table")

REPO = Path(__file__).resolve().parents[1]
#: RAFT input whose ``turbine`` block is RAFT 2.0.4's designs/OC3spar.yaml turbine block
RAFT_INPUT = REPO / "benchmarks" / "raft" / "TracyTLP_strip.yaml"
TABLE = REPO / "fowt_mdo" / "data" / "nrel5mw_rotor.csv"
REFERENCE = REPO / "tests" / "data" / "rotor_raft_reference.csv"

#: wind speeds of the table [m/s]: cut-in to cut-out of [J] table 1-1, every 0.5 m/s
WIND_SPEEDS = np.arange(3.0, 25.0 + 1e-9, 0.5)
#: the operating point of Tracy's thesis and of the RAFT comparison [m/s]
REFERENCE_WIND_SPEED = 11.0
#: frequencies at which RAFT's (frequency-dependent, controlled) variant is reported [rad/s]
FREQUENCIES = np.array([0.05, 0.1, 0.2, 0.3, 0.5])
#: central-difference step of the frozen dT/dU [m/s]
FD_STEP = 0.01
#: rated rotor speed [rpm] and rated wind speed [m/s], [J] table 1-1
RATED_RPM = 12.1
RATED_WIND = 11.4
#: rotor mass [kg], [J] table 1-1 (hub 56 780 kg + three blades of 17 740 kg)
ROTOR_MASS = 110000.0
#: rotor inertia about the low-speed shaft [kg m^2], [J] section 2
ROTOR_POLAR_INERTIA = 38759236.0
G = 9.80665
#: thrust Tracy used at 11 m/s [N], [T] table 2
THESIS_THRUST = 800.0e3
#: sea water density [kg/m^3]
RHO_WATER = 1025.0


def load_turbine() -> tuple[dict, dict]:
    """The RAFT input's turbine block, completed with the site data the way RAFT's FOWT does."""
    with RAFT_INPUT.open() as fh:
        design = yaml.safe_load(fh)
    turbine = design["turbine"]
    turbine["nrotors"] = 1
    turbine["tower"] = [turbine["tower"]]
    site = design["site"]
    for key, default in (("rho_air", 1.225), ("mu_air", 1.81e-05), ("shearExp_air", 0.12),
                         ("rho_water", 1025.0), ("mu_water", 1.0e-03), ("shearExp_water", 0.12)):
        turbine[key] = getFromDict(site, key, shape=0, default=default)
    return turbine, design


def make_rotor(turbine: dict, aero_servo_mode: int = 1) -> Rotor:
    """RAFT's Rotor at zero platform offset (hub at the RAFT input's hub height)."""
    turb = copy.deepcopy(turbine)
    turb["aeroServoMod"] = aero_servo_mode
    rotor = Rotor(turb, FREQUENCIES, 0)
    rotor.setPosition()
    return rotor


def schedule(turbine: dict, wind: float) -> tuple[float, float]:
    """Rotor speed [rpm] and blade pitch [deg] of RAFT's ``wt_ops`` table at ``wind``.

    Linear between its 1 m/s points, as RAFT's runCCBlade. Beyond its last point (24 m/s)
    the last segment is extended linearly (RAFT would interpolate towards the parked point
    it appends at 1.4 x 24 m/s, which is no operating state of the turbine).
    """
    ops = turbine["wt_ops"]
    v, rpm, pitch = (np.asarray(ops[k], float) for k in ("v", "omega_op", "pitch_op"))
    if wind <= v[-1]:
        return float(np.interp(wind, v, rpm)), float(np.interp(wind, v, pitch))
    def extend(y):
        return float(y[-1] + (y[-1] - y[-2]) / (v[-1] - v[-2]) * (wind - v[-1]))

    return extend(rpm), extend(pitch)


def shaft_tilt_rad(rotor: Rotor) -> float:
    """Tilt of the rotor axis for CCBlade [rad], from the axis vector as RAFT computes it."""
    return float(-np.arctan2(rotor.q[2], np.hypot(rotor.q[0], rotor.q[1])))


def evaluate(rotor: Rotor, wind: float, rpm: float, pitch: float) -> dict:
    """Thrust, power, torque and dT/dU of RAFT's CCBlade object at one operating point.

    ``thrust`` is along the wind (global x at zero platform pitch), ``thrust_shaft`` along
    the shaft; ``damping`` is RAFT's aeroServoMod-1 surge entry ``q_x^2 dT/dU``.
    """
    cc = rotor.ccblade
    cc.tilt, cc.yaw = shaft_tilt_rad(rotor), 0.0

    def run(u):
        return cc.evaluate(np.array([u]), np.array([rpm]), np.array([pitch]), coefficients=True)

    loads, derivs = run(wind)
    t_shaft = loads["T"][0]
    force = rotor.R_q @ np.array([loads["T"][0], loads["Y"][0], loads["Z"][0]])
    dtdu = float(np.diag(derivs["dT"]["dUinf"])[0])
    fd = (run(wind + FD_STEP)[0]["T"][0] - run(wind - FD_STEP)[0]["T"][0]) / (2 * FD_STEP)
    qx = rotor.R_q[0, 0]
    return {"thrust": float(force[0]), "thrust_shaft": float(t_shaft),
            "power": float(loads["P"][0]), "torque": float(loads["Q"][0]),
            "ct": float(loads["CT"][0]), "cp": float(loads["CP"][0]),
            "damping": qx**2 * dtdu, "dtdu_frozen_fd": float(fd),
            "two_t_over_u": 2.0 * float(force[0]) / wind}


def build_table(turbine: dict) -> list[dict]:
    """One row per wind speed of WIND_SPEEDS."""
    rotor = make_rotor(turbine)
    rows = []
    for wind in WIND_SPEEDS:
        rpm, pitch = schedule(turbine, wind)
        rows.append({"wind": float(wind), "rpm": rpm, "pitch": pitch,
                     **evaluate(rotor, wind, rpm, pitch)})
    return rows


COLUMNS = (("wind_speed_m_s", "wind", "{:.2f}"), ("rotor_speed_rpm", "rpm", "{:.4f}"),
           ("blade_pitch_deg", "pitch", "{:.4f}"), ("thrust_N", "thrust", "{:.1f}"),
           ("thrust_shaft_N", "thrust_shaft", "{:.1f}"), ("power_W", "power", "{:.1f}"),
           ("torque_N_m", "torque", "{:.1f}"), ("thrust_coefficient", "ct", "{:.5f}"),
           ("power_coefficient", "cp", "{:.5f}"), ("damping_N_s_m", "damping", "{:.1f}"),
           ("dthrust_dwind_frozen_N_s_m", "dtdu_frozen_fd", "{:.1f}"),
           ("quasi_steady_2T_over_U_N_s_m", "two_t_over_u", "{:.1f}"))


def write_table(rows: list[dict], turbine: dict, rotor: Rotor) -> None:
    """The CSV with a '#' header stating sources, versions and definitions."""
    tilt = np.degrees(shaft_tilt_rad(rotor))
    header = [
        "NREL 5 MW rotor: steady BEM operating points and linearised aerodynamic damping",
        f"generated by benchmarks/make_rotor_table.py with CCBlade of wisdem "
        f"{metadata.version('wisdem')}, RAFT (openraft) {metadata.version('openraft')}, "
        f"numpy {np.__version__}",
        "blade, airfoil polars, hub and control schedule: the turbine block of RAFT 2.0.4's "
        "designs/OC3spar.yaml (NREL 5 MW), as copied in benchmarks/raft/TracyTLP_strip.yaml,",
        "  discretised by RAFT's Rotor (20 blade elements, polars blended in thickness, "
        "tip+hub loss, wake rotation, 4 azimuth sectors)",
        "schedule: RAFT's wt_ops (rotor speed, pitch at 3..24 m/s) linear in wind speed; "
        "25 m/s extends its last segment",
        f"air density {turbine['rho_air']} kg/m^3, viscosity {turbine['mu_air']} Pa s, "
        f"shear exponent {turbine['shearExp_air']}, hub height {rotor.r3[2]:.1f} m, "
        f"shaft tilt {tilt:.1f} deg, precone {-np.degrees(rotor.precone):.1f} deg, "
        f"hub radius {rotor.Rhub} m, tip radius {turbine['blade']['Rtip']} m",
        "thrust_N: rotor force along the wind (global x, platform level), thrust_shaft_N: "
        "along the tilted shaft; power_W, torque_N_m: aerodynamic (no generator losses)",
        "damping_N_s_m: RAFT 2.0.4 Rotor.calcAero, aeroServoMod 1 (OC3spar.yaml's setting): "
        "b = dT/dU from CCBlade's analytic derivative at frozen rotor speed and pitch,",
        "  frequency independent, zero aerodynamic added mass, applied as b q q^T with q the "
        "shaft axis; the column is the surge (along-wind) entry b q_x^2, at the hub",
        "dthrust_dwind_frozen_N_s_m: dT/dU along the shaft, frozen rotor speed and pitch, by "
        f"central differences (step {FD_STEP} m/s); quasi_steady_2T_over_U: the old 2T/U",
        ",".join(name for name, _, _ in COLUMNS),
    ]
    lines = ["# " + h for h in header[:-1]] + [header[-1]]
    for row in rows:
        lines.append(",".join(fmt.format(row[key]) for _, key, fmt in COLUMNS))
    TABLE.write_text("\n".join(lines) + "\n")
    LOG.info("wrote %s (%d rows)", TABLE, len(rows))


def raft_reference(turbine: dict) -> dict:
    """RAFT's own calcAero at REFERENCE_WIND_SPEED: thrust, damping, and their frequency use."""
    case = {"wind_speed": REFERENCE_WIND_SPEED, "wind_heading": 0.0, "turbulence": 0.0,
            "turbine_status": "operating", "yaw_misalign": 0.0}
    rotor = make_rotor(turbine, aero_servo_mode=1)
    f0, _, a, b = rotor.calcAero(case)
    if np.ptp(b[0, 0, :]) > 1e-9 * abs(b[0, 0, 0]) or np.any(a != 0.0):
        raise RuntimeError("RAFT aeroServoMod 1 damping is not frequency independent")
    ref = {"thrust": float(f0[0]), "damping": float(b[0, 0, 0]),
           "b_full": b[:, :, 0], "r_hub": rotor.r3.copy()}
    for wind in (REFERENCE_WIND_SPEED, 15.0):
        servo = make_rotor(turbine, aero_servo_mode=2)
        _, _, a2, b2 = servo.calcAero({**case, "wind_speed": wind})
        ref[f"servo_{wind:g}"] = (b2[0, 0, :].copy(), a2[0, 0, :].copy())
    return ref


def write_reference(ref: dict) -> None:
    """The small CSV the CI test reads (no WISDEM in CI)."""
    REFERENCE.write_text(
        f"# RAFT {metadata.version('openraft')} Rotor.calcAero (aeroServoMod 1) on the NREL 5 MW "
        "turbine block of designs/OC3spar.yaml, zero platform offset\n"
        "# thrust: f0[0] (along the wind); damping: b[0,0] (surge, frequency independent)\n"
        "# written by benchmarks/make_rotor_table.py\n"
        "wind_speed_m_s,raft_thrust_N,raft_damping_N_s_m,raft_version\n"
        f"{REFERENCE_WIND_SPEED:.2f},{ref['thrust']:.1f},{ref['damping']:.1f},"
        f"{metadata.version('openraft')}\n")
    LOG.info("wrote %s", REFERENCE)


def one_at_a_time(turbine: dict) -> list[tuple[str, dict]]:
    """Thrust and damping at 11 m/s changing one input at a time from the table's setting."""
    out = []
    rpm, pitch = schedule(turbine, REFERENCE_WIND_SPEED)
    base = make_rotor(turbine)
    out.append((f"table: 11 m/s, {rpm:.2f} rpm, {pitch:.2f} deg (RAFT wt_ops)",
                evaluate(base, REFERENCE_WIND_SPEED, rpm, pitch)))
    out.append((f"rotor speed {RATED_RPM} rpm (rated) at 11 m/s",
                evaluate(base, REFERENCE_WIND_SPEED, RATED_RPM, pitch)))
    out.append((f"rated point: {RATED_WIND} m/s, {RATED_RPM} rpm, 0 deg",
                evaluate(base, RATED_WIND, RATED_RPM, 0.0)))
    for option in ("tiploss", "hubloss"):
        rotor = make_rotor(turbine)
        rotor.ccblade.bemoptions[option] = False
        out.append((f"no {option[:3]} loss", evaluate(rotor, REFERENCE_WIND_SPEED, rpm, pitch)))
    rotor = make_rotor(turbine)
    rotor.ccblade.bemoptions.update(tiploss=False, hubloss=False)
    out.append(("no tip and no hub loss", evaluate(rotor, REFERENCE_WIND_SPEED, rpm, pitch)))
    flat = copy.deepcopy(turbine)
    flat.update(shaft_tilt=0.0, precone=0.0, shearExp_air=0.0)
    out.append(("no tilt, no precone, no shear", evaluate(make_rotor(flat),
                                                          REFERENCE_WIND_SPEED, rpm, pitch)))
    return out


def induction_limits(turbine: dict, wind: float) -> dict:
    """dT/dU with the induced velocity in equilibrium and frozen, on the flat rotor.

    RAFT's damping (and the table's) keeps the BEM induction in equilibrium with the wind:
    the quasi-static limit of dynamic inflow. For hub motions much faster than the wake's
    time constant (of order R/U) the induced velocity ``a U`` stays put; the high-frequency
    limit is then the blade-element derivative at frozen ``a U`` and ``a' Omega r``. Both are
    computed here from CCBlade's element state (no tilt, cone or shear, one azimuth), with
    the same trapezoid sum, so their ratio is what matters.
    """
    flat = copy.deepcopy(turbine)
    flat.update(shaft_tilt=0.0, precone=0.0, shearExp_air=0.0)
    rotor = make_rotor(flat)
    cc = rotor.ccblade
    rpm, pitch = schedule(turbine, wind)
    omega = rpm * np.pi / 30.0
    r = rotor.blade_r

    def thrust(u, frozen=None):
        loads, _ = cc.distributedAeroLoads(u, rpm, pitch, 0.0)
        if frozen is None:
            return rotor.nBlades * np.trapezoid(loads["Np"], r), loads
        a_u, ap = frozen
        vx, vy = u - a_u, omega * r * (1.0 + ap)
        phi = np.arctan2(vx, vy)
        w2 = vx**2 + vy**2
        alpha = phi - np.radians(rotor.blade_theta + pitch)
        cn = np.empty_like(r)
        for i, af in enumerate(cc.af):
            cl, cd = af.evaluate(alpha[i], np.sqrt(w2[i]) * rotor.blade_chord[i] * cc.rho / cc.mu)
            cn[i] = cl * np.cos(phi[i]) + cd * np.sin(phi[i])
        return rotor.nBlades * np.trapezoid(0.5 * cc.rho * w2 * rotor.blade_chord * cn, r), None

    t0, loads = thrust(wind)
    frozen = (loads["a"] * wind, loads["ap"])
    t_check, _ = thrust(wind, frozen)
    eq = (thrust(wind + FD_STEP)[0] - thrust(wind - FD_STEP)[0]) / (2 * FD_STEP)
    fr = (thrust(wind + FD_STEP, frozen)[0] - thrust(wind - FD_STEP, frozen)[0]) / (2 * FD_STEP)
    a_mean = float(np.trapezoid(loads["a"] * r, r) / np.trapezoid(r, r))
    return {"thrust": t0, "thrust_check": t_check, "equilibrium": eq, "frozen": fr,
            "a_mean": a_mean}


def report(rows: list[dict], ref: dict, study: list[tuple[str, dict]], turbine: dict,
           design: dict) -> None:
    """Log the numbers that benchmarks/results_rotor.md quotes."""
    by_wind = {r["wind"]: r for r in rows}
    for wind in (5.0, 8.0, 11.0, 15.0, 20.0, 25.0):
        r = by_wind[wind]
        LOG.info("U %4.1f  rpm %6.3f  pitch %6.3f  T %8.1f kN  P %7.1f kW  b %6.2f kN s/m  "
                 "fd %6.2f  2T/U %6.2f", wind, r["rpm"], r["pitch"], r["thrust"] / 1e3,
                 r["power"] / 1e3, r["damping"] / 1e3, r["dtdu_frozen_fd"] / 1e3,
                 r["two_t_over_u"] / 1e3)
    peak = max(rows, key=lambda r: r["thrust"])
    LOG.info("thrust peak %.1f kN at %.1f m/s; power at 11.5, 12 m/s: %.1f, %.1f kW",
             peak["thrust"] / 1e3, peak["wind"], by_wind[11.5]["power"] / 1e3,
             by_wind[12.0]["power"] / 1e3)
    table = by_wind[REFERENCE_WIND_SPEED]
    LOG.info("RAFT calcAero 11 m/s: thrust %.1f kN, damping %.2f kN s/m; table %.1f kN, "
             "%.2f kN s/m (diff %.2e, %.2e)", ref["thrust"] / 1e3, ref["damping"] / 1e3,
             table["thrust"] / 1e3, table["damping"] / 1e3,
             table["thrust"] / ref["thrust"] - 1, table["damping"] / ref["damping"] - 1)
    b = ref["b_full"]
    LOG.info("RAFT B at the hub node %s: B11 %.1f B13 %.1f B33 %.1f kN s/m; hub at %s",
             "(translated to the hub)", b[0, 0] / 1e3, b[0, 2] / 1e3, b[2, 2] / 1e3, ref["r_hub"])
    # damping about the still-water-line origin: force b q (q . v_hub), v_hub = v0 + w x r_hub
    q = np.array([np.cos(shaft_tilt_rad(make_rotor(turbine))), 0.0,
                  -np.sin(shaft_tilt_rad(make_rotor(turbine)))])
    r_hub = ref["r_hub"]
    lever = np.concatenate([q, np.cross(r_hub, q)])
    b_axis = table["damping"] / q[0] ** 2
    full = b_axis * np.outer(lever, lever)
    LOG.info("about the waterline: B11 %.4g B15 %.4g B55 %.4g B13 %.4g; "
             "hub-lever model b*z_hub, b*z_hub^2: %.4g %.4g", full[0, 0], full[0, 4],
             full[4, 4], full[0, 2], table["damping"] * r_hub[2], table["damping"] * r_hub[2] ** 2)
    for wind in (REFERENCE_WIND_SPEED, 15.0):
        b2, a2 = ref[f"servo_{wind:g}"]
        LOG.info("aeroServoMod 2 at %g m/s, w = %s rad/s: B11 %s kN s/m, A11 %s t", wind,
                 FREQUENCIES, np.round(b2 / 1e3, 1), np.round(a2 / 1e3, 1))
    for label, r in study:
        LOG.info("%-48s T_x %6.1f kN  T_shaft %6.1f kN  P %6.0f kW  b %5.1f kN s/m", label,
                 r["thrust"] / 1e3, r["thrust_shaft"] / 1e3, r["power"] / 1e3,
                 r["damping"] / 1e3)
    for wind in (8.0, REFERENCE_WIND_SPEED, 15.0):
        lim = induction_limits(turbine, wind)
        LOG.info("flat rotor %g m/s: T %.1f kN (rebuilt from elements %.1f), dT/dU equilibrium "
                 "induction %.1f, frozen induction %.1f kN s/m (x%.2f); area-mean a %.3f, "
                 "R/U %.1f s", wind, lim["thrust"] / 1e3, lim["thrust_check"] / 1e3,
                 lim["equilibrium"] / 1e3, lim["frozen"] / 1e3,
                 lim["frozen"] / lim["equilibrium"], lim["a_mean"],
                 turbine["blade"]["Rtip"] / wind)
    weight = ROTOR_MASS * G * np.sin(shaft_tilt_rad(make_rotor(turbine)))
    LOG.info("rotor weight along the 5 deg shaft (in OpenFAST's RotThrust): %.1f kN; "
             "thesis %.0f kN", weight / 1e3, THESIS_THRUST / 1e3)
    # sizing of added masses against the platform's (Tracy's cylinder of the RAFT input)
    member = design["platform"]["members"][0]
    radius, draft = 0.5 * float(np.atleast_1d(member["d"])[0]), -float(member["rA"][2])
    a11_platform = RHO_WATER * np.pi * radius**2 * draft * float(member["Ca"])
    elements = make_rotor(turbine)
    blade_air = (3 * turbine["rho_air"] * np.sum(np.pi / 4 * elements.blade_chord**2)
                 * elements.dr)
    disc = 8.0 / 3.0 * turbine["rho_air"] * turbine["blade"]["Rtip"] ** 3
    LOG.info("added mass: platform surge %.0f t; blades' air (flapwise strip) %.1f t; "
             "solid disc 8/3 rho R^3 %.0f t; rotor mass %.0f t", a11_platform / 1e3,
             blade_air / 1e3, disc / 1e3, ROTOR_MASS / 1e3)
    omega_rated = RATED_RPM * 2 * np.pi / 60
    LOG.info("gyroscopic coupling I_rotor Omega = %.3g N m s (rotor inertia %.4g kg m^2)",
             ROTOR_POLAR_INERTIA * omega_rated, ROTOR_POLAR_INERTIA)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    turbine, design = load_turbine()
    rows = build_table(turbine)
    write_table(rows, turbine, make_rotor(turbine))
    ref = raft_reference(turbine)
    write_reference(ref)
    report(rows, ref, one_at_a_time(turbine), turbine, design)


if __name__ == "__main__":
    main()
