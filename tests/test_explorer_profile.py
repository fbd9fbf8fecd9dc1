"""The mooring line shapes the explorer's sketch draws (fowt_mdo/physics/mooring/profile.py):
the model's own catenary, node by node, checked against the fairleads, the model's tensions
and MoorPy's line profile."""

import moorpy.Catenary as moorpy_catenary
import numpy as np
import pytest

from fowt_mdo.constants import TONNE, G
from fowt_mdo.physics.mooring import system
from fowt_mdo.physics.mooring.lines import line_type
from fowt_mdo.physics.mooring.profile import line_shapes
from fowt_mdo.physics.rigid_body import rotation_matrix

#: (class, angle [deg], pretension [t]): nearly taut, touching down, taut and TLP tendons
CASES = (("slack", 45.0, 50.0), ("slack", 30.0, 30.0), ("taut", 45.0, 600.0), ("tlp", 90.0, 500.0))


def _designs(kind, angle, t0, n=5, seed=3):
    rng = np.random.default_rng(seed)
    radius, draft = rng.uniform(8.0, 14.0, n), rng.uniform(25.0, 45.0, n)
    zero = system.zero_offset(kind, radius=radius, draft=draft, depth=200.0,
                              pretension=t0 * TONNE * G, angle_deg=angle)
    offset = np.zeros((n, 6))
    offset[:, 0], offset[:, 2], offset[:, 4] = rng.uniform(-3, 6, n), rng.uniform(-0.5, 0.5, n), \
        rng.uniform(-0.03, 0.06, n)
    geo = dict(radius=radius, draft=draft, depth=200.0, angle_deg=angle,
               line_length=zero["line_length"], offset=offset)
    assert zero["ok"].all()
    return geo


@pytest.mark.parametrize(("kind", "angle", "t0"), CASES)
def test_lines_run_from_the_anchor_on_the_seabed_to_the_moved_fairlead(kind, angle, t0):
    geo = _designs(kind, angle, t0)
    res = line_shapes(kind, **geo)
    nodes = res["nodes"]
    assert res["ok"].all() and nodes.shape == (5, 2, 33, 3)
    np.testing.assert_allclose(nodes[:, :, 0, 2], -200.0, atol=1e-9)  # anchors on the seabed
    r, d, xi = geo["radius"], geo["draft"], geo["offset"]
    for g, x_body in ((0, -r), (1, r)):  # windward fairlead at x = -r, leeward at +r
        body = np.stack([x_body, np.zeros_like(r), -d], axis=-1)
        fair = xi[:, :3] + np.einsum("nij,nj->ni", rotation_matrix(xi[:, 3], xi[:, 4], xi[:, 5]), body)
        np.testing.assert_allclose(nodes[:, g, -1], fair, atol=1e-6 * geo["line_length"].max())
    assert np.all(np.diff(nodes[..., 2], axis=-1) >= -1e-9)  # a line never dips on its way up


@pytest.mark.parametrize(("kind", "angle", "t0"), CASES)
def test_tensions_are_the_mooring_blocks_at_the_same_offset(kind, angle, t0):
    geo = _designs(kind, angle, t0)
    ours = line_shapes(kind, **geo)["tension"]
    model = system.at_offset(kind, **geo)["tension"]
    np.testing.assert_allclose(ours, model, rtol=1e-10)


@pytest.mark.parametrize(("kind", "angle", "t0"), CASES)
def test_nodes_are_moorpys_line_profile(kind, angle, t0):
    """MoorPy's catenary with ``plots=2`` returns its nodes at the same arc lengths: the same
    line, to MoorPy's closure tolerance, except that MoorPy draws the length laid on the
    seabed unstretched (``X = s``), where the catenary's equations, ours and MoorPy's own
    closure, stretch it by ``H/EA``."""
    geo = _designs(kind, angle, t0, n=2)
    res = line_shapes(kind, **geo)
    lt = line_type(kind)
    for i in range(2):
        for g in range(2):
            line = res["nodes"][i, g]
            rel = line - line[0]
            horizontal = np.hypot(rel[:, 0], rel[:, 1])
            *_, info = moorpy_catenary.catenary(horizontal[-1], rel[-1, 2], geo["line_length"][i],
                                                lt["EA"], lt["w"], CB=0, nNodes=33, plots=2)
            scale = geo["line_length"][i]
            np.testing.assert_allclose(info["s"], res["arc"][i], atol=1e-9 * scale)
            laid = res["arc"][i] < res["laid_length"][i, g]
            unstretched = np.where(laid, horizontal / (1.0 + info["HF"] / lt["EA"]), horizontal)
            np.testing.assert_allclose(info["X"], unstretched, atol=1e-6 * scale)
            np.testing.assert_allclose(info["Z"], rel[:, 2], atol=1e-6 * scale)


def test_the_laid_length_lies_on_the_seabed():
    geo = _designs("slack", 30.0, 30.0)
    res = line_shapes("slack", **geo)
    laid = res["laid_length"]
    assert (laid > 10.0).all()  # this case touches down
    on_bed = res["arc"][:, None, :] < laid[..., None] - 1e-6
    np.testing.assert_allclose(res["nodes"][..., 2][on_bed], -200.0, atol=1e-9)
    assert (res["nodes"][..., 2][~on_bed & (res["arc"][:, None, :] > laid[..., None] + 1.0)]
            > -200.0).all()
