"""Shapes of the mooring lines at a body offset: node positions along each line.

What the Pareto explorer's hull-and-mooring sketch draws (:mod:`fowt_mdo.study.explorer_data`
records them, the page only plots them). Nothing is solved or derived anew here:

- the geometry (fairleads on the keel rim, anchors on the seabed, the rigid-body rotation)
  is that of :mod:`.system` (its ``layout`` and ``_anchor_radius``);
- each line's fairlead tensions ``(H, V)`` come from the catenary the model uses,
  :func:`.catenary.solve`;
- the part of a line from its anchor to the unstretched arc length ``s`` is itself a
  catenary between the same anchor and the node, with the same horizontal tension ``H`` and
  the vertical tension ``V - w (L - s)`` at its upper end (the rest of the line hangs from
  it), so the node's offset from the anchor is that shorter line's fairlead offset,
  :func:`.catenary_kernel.profile`, the very equations the solver closes. A node on the
  seabed carries no vertical tension (``max(V - w (L - s), 0)``), and the same function
  then gives the laid length stretched by ``H/EA`` on the seabed (MoorPy's profile draws
  it unstretched). A fully slack line (``H = 0``: its hanging length is fixed, the span its
  laid part covers is not) is drawn along the seabed to below the fairlead, then hanging.

At ``s = L`` the node is the fairlead, to the catenary's closure tolerance (tested against
the fairlead and against MoorPy's own line profile in ``tests/test_explorer_profile.py``).
"""

from __future__ import annotations

import numpy as np

from fowt_mdo.constants import LEEWARD_GROUP, WINDWARD_GROUP
from fowt_mdo.physics.mooring import catenary
from fowt_mdo.physics.mooring import catenary_kernel as ck
from fowt_mdo.physics.mooring.lines import line_type
from fowt_mdo.physics.mooring.system import _anchor_radius, layout
from fowt_mdo.physics.rigid_body import rotation_matrix

#: nodes per line (anchor to fairlead, equal steps of unstretched length)
NODES = 33
#: the groups drawn in a side view: windward and leeward (the x-z plane of wind and waves)
SIDE_GROUPS = (WINDWARD_GROUP, LEEWARD_GROUP)
#: horizontal tension floor [N] of the seabed nodes of a fully slack line (H = 0 and no
#: vertical tension there, 0/0 in the profile); shifts a node by 1e-6 s/EA, nothing visible
_H_TINY = 1.0e-6
_profile = np.vectorize(ck.profile, otypes=[float] * 5)


def line_shapes(kind: str, *, radius, draft, depth, angle_deg, line_length, offset,
                n_nodes: int = NODES, groups=SIDE_GROUPS) -> dict:
    """Node positions of the lines of ``groups`` with the body at ``offset``.

    Parameters
    ----------
    kind : {'tlp', 'slack', 'taut'}
    radius, draft, depth, angle_deg, line_length : (n,) or scalar [m, deg]
        As for :func:`.system.at_offset` (``line_length``: the unstretched length of the
        zero-offset pretension, the model's ``mooring0.line_length``).
    offset : (n, 6) or (6,)
        ``(x, y, z, roll, pitch, yaw)`` of the body reference point [m, rad], e.g. the
        static offset under the rotor's thrust.
    n_nodes : int
        Nodes per line, anchor first.
    groups : sequence of int
        Line groups (indices into ``GROUP_AZIMUTHS_DEG``); default windward and leeward.

    Returns
    -------
    dict
        ``nodes`` (n, g, n_nodes, 3) global positions, z up from the still water line [m];
        ``arc`` (n, n_nodes) unstretched arc length of the nodes from the anchor [m];
        ``tension`` (n, g) fairlead tension [N]; ``laid_length`` (n, g) on the seabed [m];
        ``ok`` (n, g) where the catenary converged (elsewhere the nodes are NaN).
    """
    lt = line_type(kind)
    xi = np.atleast_2d(np.asarray(offset, float))
    r, d, h, a, length = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float)) for v in
                                               (radius, draft, depth, angle_deg, line_length)))
    xi = np.broadcast_to(xi, (r.size, 6))
    fair, anchor = layout(r, d, h, _anchor_radius(kind, r, d, h, a))
    groups = list(groups)
    arm = np.einsum("nij,ngj->ngi", rotation_matrix(xi[:, 3], xi[:, 4], xi[:, 5]),
                    fair[:, groups])
    anchor = anchor[:, groups]
    rel = xi[:, None, :3] + arm - anchor
    span = np.hypot(rel[..., 0], rel[..., 1])
    ell = length[:, None]
    sol = catenary.solve(span=span, height=rel[..., 2], length=ell, ea=lt["EA"], w=lt["w"])
    arc = length[:, None] * np.linspace(0.0, 1.0, n_nodes)[None, :]       # (n, k)
    s = arc[:, None, :]                                                   # (n, 1, k)
    v_node = np.maximum(sol["v"][..., None] - lt["w"] * (ell[..., None] - s), 0.0)
    h_node = np.maximum(sol["h"], _H_TINY)[..., None]
    with np.errstate(invalid="ignore", divide="ignore"):  # the unused Jacobian at V_s = 0
        x, z = _profile(np.broadcast_to(h_node, v_node.shape), v_node,
                        np.broadcast_to(s, v_node.shape), lt["EA"], lt["w"])[:2]
    # a fully slack line (H = 0) fixes its hanging length, not the span its laid part
    # covers: drawn along the seabed up to below the fairlead, then hanging from it
    x = np.where(sol["slack"][..., None], np.minimum(x, span[..., None]), x)
    unit = np.divide(rel[..., :2], span[..., None], out=np.zeros(rel.shape[:-1] + (2,)),
                     where=span[..., None] > 0.0)
    nodes = np.empty(v_node.shape + (3,))
    nodes[..., :2] = anchor[..., None, :2] + x[..., None] * unit[..., None, :]
    nodes[..., 2] = anchor[..., None, 2] + z
    nodes[~sol["ok"]] = np.nan
    return {"nodes": nodes, "arc": arc, "tension": sol["tension"],
            "laid_length": sol["laid_length"], "ok": sol["ok"]}
