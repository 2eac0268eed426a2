"""cracklib.vision: synthetic shapes with exact geometry, properties, bad input."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapes import arm_mask, bar_mask, capsule_mask

# every front end, the learned one included
from cracklib.vision.graph import (
    METHODS,
    analyse,
    graph_from_mask,
    mask_growth_px,
    segment,
    segment_stages,
    to_grey,
)


def angle_diff_deg(a, b):
    """Difference of two orientations modulo pi, in degrees."""
    d = np.mod(a - b, np.pi)
    return np.degrees(min(d, np.pi - d))


def no_2x2(skel):
    return not np.any(skel[:-1, :-1] & skel[1:, :-1] & skel[:-1, 1:] & skel[1:, 1:])


# ---------------------------------------------------------------------------
# Known geometry
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("width", [3, 5, 9])
@pytest.mark.parametrize("angle_deg", [0, 17, 30, 45, 90, 118, 160])
def test_straight_bar(angle_deg, width):
    length = 150.0
    mask = bar_mask((200, 200), (100, 100), length, width, np.radians(angle_deg))
    g = graph_from_mask(mask)
    assert g.n_branches == 1
    b = g.branches[0]
    assert b.length_px == pytest.approx(length, rel=0.03)
    assert angle_diff_deg(b.orientation_rad, np.radians(angle_deg)) < 2.0
    assert np.hypot(*(b.midpoint_px - 100)) < 3.0
    # The normal is a unit vector across the bar.
    assert np.linalg.norm(b.normal) == pytest.approx(1.0)
    t = np.array([np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))])
    assert abs(b.normal @ t) < np.sin(np.radians(3))
    # Rasterised, an oblique bar is wider than its polygon: compare with area / length.
    assert b.width_px == pytest.approx(mask.sum() / length, abs=1.0)
    assert len(g.endpoints_px) == 2 and len(g.junctions_px) == 0


@pytest.mark.parametrize("rotation_deg", [0, 25, 70])
def test_y_shape(rotation_deg):
    arm = 80.0
    centre = (110, 110)
    angles = np.radians(rotation_deg + np.array([90.0, 210.0, 330.0]))
    mask = np.zeros((220, 220), bool)
    for a in angles:
        mask |= arm_mask(mask.shape, centre, arm, 5, a)
    g = graph_from_mask(mask)
    assert g.n_branches == 3
    assert len(g.junctions_px) == 1 and len(g.endpoints_px) == 3
    assert np.hypot(*(g.junctions_px[0] - centre)) < 3.0
    lengths = sorted(b.length_px for b in g.branches)
    assert lengths == pytest.approx([arm] * 3, rel=0.03)
    for a in angles:
        assert min(angle_diff_deg(b.orientation_rad, a) for b in g.branches) < 2.0


def _arc_mask(shape, centre, radius, start_deg, span_deg, width):
    """A thick arc, and its centre line's true length (the round caps add half a width each)."""
    a = np.radians(np.linspace(start_deg, start_deg + span_deg, 400))
    pts = np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)])
    mask = np.zeros(shape, np.uint8)
    cv2.polylines(mask, [np.round(pts * 16).astype(np.int32)], False, 1, thickness=width,
                  lineType=cv2.LINE_8, shift=4)  # fmt: skip
    return mask.astype(bool), radius * np.radians(span_deg) + width


@pytest.mark.parametrize("radius", [40, 80, 200])
@pytest.mark.parametrize("start_deg", [0, 30, 65])
def test_branch_length_over_curved_branches_of_known_length(radius, start_deg):
    """The length estimator (the simplified polyline, branch_polyline) against arcs of known
    length and curvature (radii of 8 widths and more; at 5 widths the ends read up to 7 %
    off): within 3 %; the dense 8-connected chain reads them long."""
    from cracklib.vision import branch_polyline

    span = min(120.0, np.degrees(160.0 / radius))  # arcs 160 px long or a third of a circle
    mask, true = _arc_mask((300, 300), (150 - radius * np.cos(np.radians(start_deg + span / 2)),
                                        150 - radius * np.sin(np.radians(start_deg + span / 2))),
                           radius, start_deg, span, 5)  # fmt: skip
    g = graph_from_mask(mask)
    assert g.n_branches == 1
    b = g.branches[0]
    poly = branch_polyline(b)
    assert float(np.sum(np.hypot(*np.diff(poly, axis=0).T))) == pytest.approx(b.length_px)
    assert b.length_px == pytest.approx(true, rel=0.03)
    chain = float(np.sum(np.hypot(*np.diff(b.points_px, axis=0).T)))
    assert chain > b.length_px  # the staircase only adds


def test_ring_is_one_branch():
    mask = np.zeros((120, 120), np.uint8)
    cv2.circle(mask, (60, 60), 40, 1, thickness=5)
    g = graph_from_mask(mask.astype(bool))
    assert g.n_branches == 1
    b = g.branches[0]
    assert b.start_node == b.end_node
    assert b.length_px == pytest.approx(2 * np.pi * 40, rel=0.03)


@pytest.mark.parametrize("arms", [(60, 90), (100, 40)])
def test_l_shape(arms):
    a, b = arms
    corner = (30, 120)
    mask = arm_mask((160, 160), corner, a, 5, 0.0) | arm_mask((160, 160), corner, b, 5, -np.pi / 2)
    # The corner square is shared; a 90 degree corner has no junction.
    g = graph_from_mask(mask)
    assert g.n_branches == 1
    assert len(g.junctions_px) == 0
    # Arms are measured from the corner's centre line, so each loses half a width.
    assert g.branches[0].length_px == pytest.approx(a + b - 2.5, rel=0.03)


def test_two_parallel_edges_survive():
    """A loop between two junctions gives two edges between the same vertices."""
    mask = np.zeros((100, 200), np.uint8)
    cv2.ellipse(mask, (100, 50), (50, 25), 0, 0, 360, 1, thickness=3)
    cv2.line(mask, (10, 50), (50, 50), 1, thickness=3)
    cv2.line(mask, (150, 50), (190, 50), 1, thickness=3)
    g = graph_from_mask(mask.astype(bool))
    assert g.n_branches == 4
    pairs = [tuple(sorted((b.start_node, b.end_node))) for b in g.branches]
    assert max(pairs.count(p) for p in set(pairs)) == 2


def test_prune_removes_short_spur():
    mask = bar_mask((100, 200), (100, 50), 160, 3, 0.0)
    mask |= arm_mask(mask.shape, (100, 50), 6, 3, np.pi / 2)  # a 6 px barb
    assert graph_from_mask(mask, prune_px=0).n_branches == 3
    assert graph_from_mask(mask, prune_px=10).n_branches == 1


def test_junction_of_wide_strokes_is_where_their_centre_lines_meet():
    """A 16 px stroke with a 16 px arm leaving it at 60 degrees: the graph's junction is the
    point where the centre lines meet, and each arm's length runs from there (the flat ends:
    no cap to add). Without the refinement the junction is the medial axis's, off that point,
    and length moves from one arm to another."""
    c = np.array([120.0, 120.0])
    mask = np.zeros((260, 260), bool)
    arms = {0.0: 90, np.pi: 90, np.radians(240): 80}  # angle -> centre-line length, px
    for a, length in arms.items():
        mask |= arm_mask(mask.shape, tuple(c), length, 16, a)
    g = graph_from_mask(mask)
    j = np.flatnonzero(g.node_degree >= 3)
    assert len(j) == 1 and g.n_branches == 3
    assert np.hypot(*(g.nodes_px[j[0]] - c)) < 1.0
    for b in g.branches:
        tip = b.points_px[-1] if b.start_node == j[0] else b.points_px[0]
        a = np.arctan2(*(tip - c)[::-1]) % (2 * np.pi)
        true = next(n for k, n in arms.items() if abs((a - k + np.pi) % (2 * np.pi) - np.pi) < 0.3)
        assert abs(b.length_px - true) < 0.03 * true, (b.length_px, true)


@pytest.mark.parametrize("angle", [0.0, 0.5, 1.2])
@pytest.mark.parametrize(("stick_out", "branches"), [(0.0, 1), (0.25, 1), (0.8, 3), (1.2, 3)])
def test_a_bulge_of_the_hosts_rim_is_not_a_branch(angle, stick_out, branches):
    """A 24 px groove with a 24 px spur (rounded ends): a spur whose centre line sticks out
    beyond the host's rim by a quarter of its width or less is a bulge of the rim (its lobe,
    up to 0.75 widths, is shorter than it is wide), as the true graph has it (emulator.truth);
    by 0.8 widths it is a branch. The bulge's skeleton is longer than the pruning length (10
    px): before the rule the graph kept it as two extra branches."""
    c = np.array([130.0, 130.0])
    t = np.array([np.cos(angle), np.sin(angle)])
    n = np.array([-t[1], t[0]])
    w = 24.0
    mask = capsule_mask((260, 260), c - 90 * t, c + 90 * t, w)
    mask |= capsule_mask(mask.shape, c, c + (w / 2 + stick_out * w) * n, w)
    assert graph_from_mask(mask).n_branches == branches


def test_mask_growth_is_what_the_paper_chain_adds_to_a_bar():
    """The paper front end's mask growth, taken off a spur's own width by the bulge rule, is the
    widening of a dark bar's branch by its chain (dilations), at any width; the front ends that
    trace a stroke's edge add none."""
    growth = mask_growth_px("paper")
    assert 4.0 <= growth <= 7.0
    for w in (4, 7, 12):
        img = np.full((80, 200), 210, np.uint8)
        img[30 : 30 + w, 20:180] = 30
        assert abs(analyse(img, method="paper").branches[0].width_px - w - growth) <= 1.0, w
    assert mask_growth_px("robust") == mask_growth_px("learned") == 0.0
    with pytest.raises(ValueError, match="method"):
        mask_growth_px("canny")


def test_refined_junction_leaves_the_scan_points(monkeypatch):
    """The refined junction lengthens the arms but leaves each one's midpoint and normal (the
    scan node, so the plan) where the skeleton chain puts them; without the refinement the
    lengths differ, the scan points do not."""
    from cracklib.vision import graph as graph_mod

    c = np.array([120.0, 120.0])
    mask = np.zeros((260, 260), bool)
    for a, length in {0.0: 90, np.pi: 90, np.radians(240): 80}.items():
        mask |= arm_mask(mask.shape, tuple(c), length, 16, a)
    refined = graph_from_mask(mask)
    monkeypatch.setattr(graph_mod, "_refine_junctions", lambda *args: {})
    chain = graph_from_mask(mask)
    assert refined.n_branches == chain.n_branches == 3
    moved = 0
    for b, b0 in zip(refined.branches, chain.branches, strict=True):
        np.testing.assert_allclose(b.midpoint_px, b0.midpoint_px)
        np.testing.assert_allclose(b.normal, b0.normal)
        moved += abs(b.length_px - b0.length_px) > 1.0
    assert moved >= 2


def test_midpoint_graph_is_complete():
    mask = np.zeros((220, 220), bool)
    for a in np.radians([90.0, 210.0, 330.0]):
        mask |= arm_mask(mask.shape, (110, 110), 80, 5, a)
    g = graph_from_mask(mask).midpoint_graph()
    assert g.number_of_nodes() == 3 and g.number_of_edges() == 3
    assert all(d["weight"] > 0 for *_, d in g.edges(data=True))


# ---------------------------------------------------------------------------
# Images through both front ends
# ---------------------------------------------------------------------------
def synthetic_image(mask, *, dark=40, light=200):
    img = np.where(mask, dark, light).astype(np.uint8)
    return np.repeat(img[..., None], 3, axis=2)


@pytest.mark.parametrize("method", METHODS)
def test_dark_bar_image(method):
    mask = bar_mask((120, 200), (100, 60), 160, 5, np.radians(10))
    g = analyse(synthetic_image(mask), method=method)
    assert g.n_branches == 1
    assert g.branches[0].length_px == pytest.approx(160, rel=0.1)
    assert angle_diff_deg(g.branches[0].orientation_rad, np.radians(10)) < 2.0
    assert g.method == method


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("value", [0, 128, 255])
def test_blank_image_is_no_crack(method, value):
    g = analyse(np.full((60, 80, 3), value, np.uint8), method=method)
    assert g.is_empty and not g.mask.any() and not g.skeleton.any()
    assert g.midpoints_px.shape == (0, 2)


@pytest.mark.parametrize("method", METHODS)
def test_float_and_grey_inputs_agree(method):
    mask = bar_mask((80, 120), (60, 40), 90, 5, 0.3)
    rgb = synthetic_image(mask)
    a = segment(rgb, method=method)
    b = segment(rgb[..., 0], method=method)
    c = segment(rgb.astype(float) / 255.0, method=method)
    assert np.array_equal(a, b) and np.array_equal(a, c)


def test_paper_stages_in_order():
    mask = bar_mask((80, 120), (60, 40), 90, 5, 0.3)
    stages = segment_stages(synthetic_image(mask), method="paper")
    assert list(stages) == [
        "padded", "grey", "blur", "binary", "dilated", "canny", "canny_dilated",
        "contours", "mask",
    ]  # fmt: skip
    assert stages["mask"].shape == mask.shape and stages["mask"].dtype == bool


def test_to_grey_does_not_modify():
    img = np.random.default_rng(0).integers(0, 255, (5, 6, 3)).astype(np.uint8)
    before = img.copy()
    grey = to_grey(img)
    assert grey.shape == (5, 6) and np.array_equal(img, before)


# ---------------------------------------------------------------------------
# Properties
# ---------------------------------------------------------------------------
@st.composite
def blob_masks(draw):
    h = draw(st.integers(8, 64))
    w = draw(st.integers(8, 64))
    mask = np.zeros((h, w), np.uint8)
    for _ in range(draw(st.integers(0, 6))):
        kind = draw(st.sampled_from(["line", "circle", "rect"]))
        x0, x1 = draw(st.integers(0, w - 1)), draw(st.integers(0, w - 1))
        y0, y1 = draw(st.integers(0, h - 1)), draw(st.integers(0, h - 1))
        t = draw(st.integers(1, 6))
        if kind == "line":
            cv2.line(mask, (x0, y0), (x1, y1), 1, t)
        elif kind == "circle":
            cv2.circle(mask, (x0, y0), draw(st.integers(1, 20)), 1, draw(st.sampled_from([-1, t])))
        else:
            cv2.rectangle(mask, (x0, y0), (x1, y1), 1, draw(st.sampled_from([-1, t])))
    return mask.astype(bool)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mask=blob_masks(), prune=st.sampled_from([0, 5, 10]))
def test_random_blobs_graph_properties(mask, prune):
    before = mask.copy()
    g = graph_from_mask(mask, prune_px=prune)
    assert np.array_equal(mask, before)
    assert no_2x2(g.skeleton)
    assert not (g.skeleton & ~mask).any()
    for b in g.branches:
        assert b.length_px >= 0 and 0 <= b.orientation_rad < np.pi
        assert np.linalg.norm(b.normal) == pytest.approx(1.0)
        assert b.points_px.ndim == 2 and b.points_px.shape[1] == 2


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mask=blob_masks(), method=st.sampled_from(METHODS), seed=st.integers(0, 2**16))
def test_random_images_never_crash(mask, method, seed):
    rng = np.random.default_rng(seed)
    img = synthetic_image(mask).astype(float) + rng.normal(0, 8, mask.shape + (3,))
    img = np.clip(img, 0, 255).astype(np.uint8)
    before = img.copy()
    g = analyse(img, method=method)
    assert np.array_equal(img, before)
    assert g.mask.shape == mask.shape and g.skeleton.dtype == bool
    assert no_2x2(g.skeleton)


# ---------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    ("image", "error", "match"),
    [
        (np.zeros((0, 5)), ValueError, "empty"),
        (np.zeros(10), ValueError, "2D grey"),
        (np.zeros((4, 4, 4, 3)), ValueError, "2D grey"),
        (np.zeros((4, 4, 2)), ValueError, "2D grey"),
        (np.zeros((1, 1), np.uint8), ValueError, "at least 2 x 2"),
        (np.array([[0.1, np.nan], [0.2, 0.3]]), ValueError, "NaN"),
        (np.array([[0.1, np.inf], [0.2, 0.3]]), ValueError, "NaN or infinite"),
        (np.zeros((4, 4), bool), TypeError, "dtype"),
        (np.array([["a", "b"], ["c", "d"]]), TypeError, "dtype"),
        ([[1, 2], [3, 4]], TypeError, "ndarray"),
        (np.full((4, 4), 200.0), ValueError, r"float64 image with values 200 to 200; a float "
         r"image must be 0-1 \(0-255 values\? divide by 255"),
        (np.full((4, 4), -0.5), ValueError, "float image must be 0-1"),
        (np.full((4, 4), 8000, np.int32), ValueError, r"values 8000 to 8000; an integer image "
         r"must be 0-255 \(a 16-bit image\? pass it as uint16\)"),
        (np.full((4, 4), -3, np.int16), ValueError, "integer image must be 0-255"),
    ],
)  # fmt: skip
def test_bad_images(image, error, match, method):
    with pytest.raises(error, match=match):
        analyse(image, method=method)


@pytest.mark.parametrize("method", METHODS)
def test_a_16_bit_image_is_read_as_16_bit(method):
    """A uint16 bar of 8000 on 50000 is the uint8 bar of 31 on 195, not a white page."""
    img = np.full((60, 120), 50000, np.uint16)
    img[28:33, 10:110] = 8000
    g16 = analyse(img, method=method)
    g8 = analyse(np.full((60, 120), 195, np.uint8) - (img < 10000).astype(np.uint8) * 164,
                 method=method)  # fmt: skip
    assert g16.n_branches == g8.n_branches == 1
    np.testing.assert_array_equal(g16.skeleton, g8.skeleton)
    np.testing.assert_array_equal(to_grey(img), to_grey(img.astype(float) / 65535))


def test_bad_options():
    img = np.zeros((10, 10), np.uint8)
    with pytest.raises(ValueError, match="'method' parameter.*'paper', 'robust'.*'fast'"):
        analyse(img, method="fast")
    with pytest.raises(ValueError, match="prune_px"):
        analyse(img, prune_px=-1)
    with pytest.raises(TypeError, match="boolean"):
        graph_from_mask(img)


# ---------------------------------------------------------------------------
# Real photographs
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("method", METHODS)
def test_real_images_run(real_cracks, method):
    for image, truth in real_cracks.values():
        g = analyse(image, method=method)
        assert g.mask.shape == truth.shape
        assert no_2x2(g.skeleton)


def test_robust_beats_paper_on_real_images(real_cracks):
    from cracklib.metrics import skeleton_prf

    f1 = {m: [] for m in METHODS}
    for image, truth in real_cracks.values():
        for m in METHODS:
            f1[m].append(skeleton_prf(analyse(image, method=m).skeleton, truth)[2])
    # The target for the robust front end, and the paper chain's collapse.
    assert np.mean(f1["robust"]) >= 0.80
    assert np.mean(f1["robust"]) > np.mean(f1["paper"]) + 0.3


def test_as_uint8_rounds_every_convention_to_the_nearest_8_bit_level():
    from cracklib.check import as_uint8, image_white

    x16 = np.arange(65536, dtype=np.uint16)  # every 16-bit level
    ref16 = np.rint(x16 / (image_white(np.uint16) / image_white(np.uint8)))  # no ties: 257 odd
    assert np.array_equal(as_uint8(x16), ref16.astype(np.uint8))
    xf = np.linspace(-0.1, 1.1, 100001)
    assert np.array_equal(as_uint8(xf), np.floor(np.clip(xf, 0, 1) * 255 + 0.5).astype(np.uint8))
    x8 = np.arange(256, dtype=np.uint8)
    assert as_uint8(x8) is x8
    assert np.array_equal(as_uint8(np.arange(-5, 300)), np.clip(np.arange(-5, 300), 0, 255))


def test_sknw_compiles_once_per_environment(tmp_path):
    """A second process reads sknw's compiled helpers from numba's file cache."""
    import os
    import subprocess
    import sys

    code = (
        "import numpy as np\n"
        "from cracklib.vision.graph import _skeleton_graph, _sknw\n"
        "sk = np.zeros((20, 20), bool); sk[5:15, 10] = True; sk[10, 5:15] = True\n"
        "nodes, edges = _skeleton_graph(sk)\n"
        "print(len(edges), sum(_sknw().sknw.parse_struc.stats.cache_hits.values()))\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                           cwd=tmp_path, check=True).stdout.split() for _ in range(2)]  # fmt: skip
    assert runs[0][0] == runs[1][0] == "4"  # the cross: four branches, both times
    assert (runs[0][1], runs[1][1]) == ("0", "1")  # compiled by the first, read by the second
    assert any(tmp_path.rglob("*.nbi"))
