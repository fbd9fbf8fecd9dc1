"""What the Pareto explorer's design cards show, computed once at the end of a run and
kept in the run's ``record.h5`` (group ``/explorer``).

The page (:mod:`fowt_mdo.study.explorer`) draws arrays; it computes no physics. So after a
run :func:`record_card_data` evaluates the designs of its Pareto front once more, and the
thesis's named designs of the run's class and depth, through the study's own OpenMDAO
model (the same build as the run, one batch), and records per design:

- ``rao`` (m, 6, n_w): amplitudes per unit wave amplitude on the model's common frequency
  grid ``omega`` of surge [m/m], heave [m/m], pitch [rad/m] (the model's ``dynamics.rao_*``),
  nacelle acceleration [(m/s^2)/m] and windward and leeward line tension [N/m]
  (:func:`fowt_mdo.physics.dynamics.derived_raos` of those RAOs, as the model derives them);
- ``spectrum`` (m, n_w): the study's wave spectrum at its Hs [m^2 s]
  (:func:`fowt_mdo.physics.waves.spectrum`);
- ``lines`` (m, 2, k, 2): x, z of the nodes of the windward and leeward lines at the static
  offset [m] (:func:`fowt_mdo.physics.mooring.profile.line_shapes`, the model's catenary);
  ``hull``, ``ballast`` (m, 5, 2) and ``tower`` (m, 2, 2): the outlines of hull, concrete
  and tower at that offset, in the same frame (waterplane centre at rest at the origin);
- ``figures`` (m, F): :func:`fowt_mdo.study.evaluate.output_columns` (masses, offsets,
  natural frequencies, RMS responses, tensions in report units); ``objectives`` (m, 3) in
  SI, ``margins``, ``flags``, ``acceptable`` and ``reason``, and ``design`` (m, 3): radius,
  draft [m] and pretension [t], for the named designs, which the record's cases do not hold.

A later step may add ``time_domain`` (m, K) to the group, with the attribute
``time_domain`` naming its K ratios (the time-domain check against these frequency-domain
figures); the cards then show them, and say that the check has not run until it exists.

Why in the record and not beside it: the page is rebuilt from ``record.h5`` alone
(``run_problem X --explorer``), and a record copied elsewhere keeps its cards. The group
is written by :func:`fowt_mdo.recorders.write_group` (journaled in place, the recorder's own
mechanism: the old group or the whole new one, never a part) after the run's last commit, under the run folder's lock; it
names the front it describes (``case_id``) and the record's case count, so a resumed run
that moved the front writes it again, and a run that did not finds it current and leaves
the file alone (:func:`is_current`). A record without it (older ones) still gives a page,
whose cards say what is missing.
"""

from __future__ import annotations

import logging
from datetime import UTC, datetime

import numpy as np
import pandas as pd

from fowt_mdo.constants import FREEBOARD, TONNE, G

logger = logging.getLogger(__name__)

#: the record's group and the version of its layout (a page reads the versions it knows)
GROUP, VERSION = "explorer", 1
#: rows of ``rao``: name, label, unit of the record (SI per metre of wave amplitude)
SERIES = (("surge", "surge", "m/m"), ("heave", "heave", "m/m"), ("pitch", "pitch", "rad/m"),
          ("nacelle_acc", "nacelle acceleration", "m/s**2/m"),
          ("tension_windward", "windward line tension", "N/m"),
          ("tension_leeward", "leeward line tension", "N/m"))
#: columns of :func:`fowt_mdo.study.evaluate.output_columns` a card lists
FIGURES = ("concrete_mass_t", "concrete_height_m", "steel_mass_t", "cg_z_m", "surge_offset_m",
           "heave_offset_m", "pitch_offset_deg", "wn_surge", "wn_heave", "wn_pitch",
           "rms_surge_m", "rms_heave_m", "rms_pitch_deg", "windward_static_t",
           "leeward_static_t", "windward_rms_t", "leeward_rms_t", "free_surface_rms_m")
_MOORING = {"TLP": "tlp", "slack catenary": "slack", "taut catenary": "taut"}


def named_designs(study) -> pd.DataFrame:
    """The thesis's named designs of the study's class and water depth (``case``, radius,
    draft, line tension and angle in report units; the worked example's draft on the
    thesis's volume grid, :func:`fowt_mdo.study.thesis_comparison.design_table`)."""
    from fowt_mdo.study.thesis_comparison import design_table, reference_designs

    table = design_table(reference_designs()).drop_duplicates("case")
    keep = (table["mooring"] == study.mooring) & (table["water_depth_m"] == study.water_depth)
    return table[keep].reset_index(drop=True)


#: designs per model run of the card evaluation (a design's figures do not depend on the
#: batch it shares)
CARD_BATCH = 256


def evaluate_cards(study, designs: pd.DataFrame) -> dict:
    """Card arrays (module docstring) of ``designs`` under ``study``'s model and sea state.

    Parameters
    ----------
    study : fowt_mdo.study.spec.Study
    designs : pandas.DataFrame
        ``radius_m``, ``draft_m``, ``line_tension_t``, optionally ``line_angle_deg``
        (default the study's).

    Returns
    -------
    dict of numpy arrays, one row per design.
    """
    n = len(designs)
    if n == 0:
        return {}
    # at most CARD_BATCH designs a model run: the 1639-design front of a 10^6-design sweep
    # in one run peaked at 1438 MB, in runs of 256 at 555 MB (benchmarks/results_scale.md)
    prob = study.replace(pop_size=max(4, min(n, CARD_BATCH)), batch=True).build()
    prob.setup(check=False)
    prob.final_setup()
    study.set_fixed_inputs(prob)
    size = prob.driver.options["num_designs"]  # under mpirun: this rank's share of a batch
    angle = designs.get("line_angle_deg", pd.Series(np.nan, index=designs.index))
    angle = angle.fillna(study.line_angle_deg)
    inputs = np.column_stack([designs["radius_m"], designs["draft_m"],
                              designs["line_tension_t"] * TONNE * G, angle]).astype(float)
    chunks = [_one_batch(prob, study, inputs[i:i + size], size) for i in range(0, n, size)]
    return {key: np.concatenate([c[key] for c in chunks]) for key in chunks[0]}


def _one_batch(prob, study, rows: np.ndarray, size: int) -> dict:
    """Run the model on up to ``size`` rows (the last one repeated to fill the batch)."""
    from fowt_mdo.physics import dynamics, waves
    from fowt_mdo.physics.mooring.profile import line_shapes
    from fowt_mdo.physics.statics import offset6
    from fowt_mdo.study.evaluate import output_columns
    from fowt_mdo.study.spec import FLAGS, MARGINS, OBJECTIVES

    m = len(rows)
    full = np.vstack([rows, np.repeat(rows[-1:], size - m, axis=0)])
    for j, name in enumerate(("radius", "draft", "line_tension", "line_angle")):
        prob.set_val(name, full[:, j], units=("deg" if j == 3 else "N" if j == 2 else "m"))
    prob.run_model()
    g = prob.get_val
    w = np.asarray(prob.model.dynamics.options["omega"], float)
    radius, depth, hs = g("radius")[:m], g("water_depth")[:m], g("hs")[:m]
    xi = (g("dynamics.rao_re") + 1j * g("dynamics.rao_im"))[:m]
    hub = float(g("dynamics.hub_height")[0])
    der = dynamics.derived_raos(w, xi, hub_height=hub, radius=radius,
                                wavenumber=waves.wavenumber(w[None, :], depth[:, None]),
                                tension_sensitivity=g("mooring.tension_sensitivity")[:m])
    rao = np.stack([np.abs(xi[..., 0]), np.abs(xi[..., 2]), np.abs(xi[..., 4]),
                    np.abs(der["nacelle_acc"]), np.abs(der["tension"][..., 0]),
                    np.abs(der["tension"][..., 1])], axis=1)
    offset = offset6(g("statics.surge")[:m], g("statics.heave")[:m], g("statics.pitch")[:m])
    shapes = line_shapes(study.mooring, radius=radius, draft=g("draft")[:m], depth=depth,
                         angle_deg=g("line_angle")[:m], line_length=g("mooring0.line_length")[:m],
                         offset=offset)
    cols = output_columns(prob)
    outline = outlines(radius, g("draft")[:m], g("platform.concrete_height")[:m], offset, hub)
    return {
        "rao": rao, "spectrum": waves.spectrum(study.spectrum, w[None, :], hs=hs[:, None],
                                               tp=study.tp),
        "omega": np.broadcast_to(w, (m, w.size)), "lines": shapes["nodes"][..., [0, 2]],
        **outline, "figures": np.column_stack([cols[c][:m] for c in FIGURES]),
        "objectives": np.column_stack([g(name)[:m] for name in OBJECTIVES]),
        "margins": g(MARGINS)[:m], "flags": g(FLAGS)[:m],
        "acceptable": np.asarray(cols["acceptable"][:m], bool),
        "reason": np.array(cols["reason"][:m], dtype=object),
    }


def outlines(radius, draft, ballast_height, offset, hub_height) -> dict:
    """Side-view outlines at ``offset`` (n, 6): ``hull`` and ``ballast`` (n, 5, 2) closed
    rectangles (the cylinder from the keel to the freeboard, the concrete from the keel up
    to its height), ``tower`` (n, 2, 2) from the deck to the hub; x, z [m], the body moved
    and rotated as the mooring's fairleads are (:func:`fowt_mdo.physics.rigid_body.rotation_matrix`)."""
    from fowt_mdo.physics.rigid_body import rotation_matrix

    r, d = np.asarray(radius, float), np.asarray(draft, float)
    top = np.minimum(-d + np.maximum(np.asarray(ballast_height, float), 0.0), FREEBOARD)
    rect = np.array([[-1, 0], [1, 0], [1, 1], [-1, 1], [-1, 0]], float)

    def box(z0, z1):
        return np.stack([rect[:, 0] * r[:, None],
                         z0[:, None] + rect[:, 1] * (z1 - z0)[:, None]], axis=-1)

    body = {"hull": box(-d, np.full_like(d, FREEBOARD)), "ballast": box(-d, top),
            "tower": np.stack([np.zeros((r.size, 2)),
                               np.column_stack([np.full_like(r, FREEBOARD),
                                                np.full_like(r, hub_height)])], axis=-1)}
    rot = rotation_matrix(offset[:, 3], offset[:, 4], offset[:, 5])[:, [0, 2]][:, :, [0, 2]]
    return {key: np.einsum("nij,nkj->nki", rot, pts) + offset[:, None, [0, 2]]
            for key, pts in body.items()}


def is_current(group, run) -> bool:
    """Whether a record's ``/explorer`` group (:func:`fowt_mdo.recorders.read_group`)
    describes the run's present front and case count."""
    if group is None or group["attrs"].get("version") != VERSION:
        return False
    ids = group["arrays"]["case_id"]
    return (group["attrs"].get("n_cases") == int(run.metadata["n_cases"])
            and sorted(int(i) for i in ids[ids >= 0]) == sorted(int(i) for i in run.pareto.index))


def record_card_data(record, study=None, *, fsync: bool = True) -> bool:
    """Evaluate the card data of a complete record's front and named designs and write it
    to its ``/explorer`` group, unless the group is current already; return True when
    written. ``study``: the run's (default: rebuilt from the record's specification).
    Call it holding the run folder's lock (the record is rewritten)."""
    from fowt_mdo.recorders import read_group, read_run, write_group
    from fowt_mdo.study.spec import Study, current_specification

    run = read_run(record, cases=False)  # the front and the metadata: not every case
    if is_current(read_group(record, GROUP), run):
        logger.debug("%s: the explorer's card data is current", record)
        return False
    study = study or Study.from_dict(current_specification(run.metadata["specification"]))
    front = pd.DataFrame({"radius_m": run.pareto["radius"], "draft_m": run.pareto["draft"],
                          "line_tension_t": run.pareto["line_tension"] / (TONNE * G)})
    named = named_designs(study)
    designs = pd.concat([front.reset_index(drop=True),
                         named[["radius_m", "draft_m", "line_tension_t", "line_angle_deg"]]],
                        ignore_index=True)
    cards = evaluate_cards(study, designs)
    ids = np.concatenate([run.pareto.index.to_numpy(np.int64), np.full(len(named), -1)])
    names = [""] * len(front) + list(named["case"])
    attrs = {"version": VERSION, "n_cases": int(run.metadata["n_cases"]), "physics": study.physics,
             "mooring": study.mooring, "water_depth_m": study.water_depth, "hs_m": study.hs,
             "series": [list(s) for s in SERIES], "figures": list(FIGURES),
             "created": datetime.now(UTC).isoformat(timespec="seconds")}
    arrays = {"case_id": ids, "name": np.array(names, dtype=object), **cards,
              "design": designs[["radius_m", "draft_m", "line_tension_t"]].to_numpy(float)}
    if "omega" in cards:  # the model's common grid, the same for every row
        arrays["omega"] = cards["omega"][0]
    write_group(record, GROUP, arrays, attrs, fsync=fsync)
    logger.info("recorded the explorer's cards of %d front and %d named designs in %s",
                len(front), len(named), record)
    return True


def read_cards(record) -> dict | None:
    """The ``/explorer`` group of a record (:func:`fowt_mdo.recorders.read_group`) if its
    version is one this code reads, else None."""
    from fowt_mdo.recorders import read_group

    group = read_group(record, GROUP)
    if group is None or group["attrs"].get("version") != VERSION:
        return None
    return group
