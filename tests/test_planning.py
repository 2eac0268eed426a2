"""Tests of cracklib.planning: scan nodes, least-cost paths, exploration plans, raster."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cracklib.planning.exploration import ExplorationPlan, plan_exploration
from cracklib.planning.nodes import DEFAULT_OFFSET_PX, ScanNode, scan_nodes
from cracklib.planning.raster import raster_plan
from cracklib.planning.route import BRUTE_FORCE_MAX_N, EXACT_MAX_N, mst_length, plan_path
from cracklib.planning.timing import TimeModel
from cracklib.types import Branch, CrackGraph

SETTINGS = settings(max_examples=40, deadline=None)


# ---------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------
def make_branch(p0, p1, *, n_points=11):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    pts = np.linspace(p0, p1, n_points)
    tangent = (p1 - p0) / np.hypot(*(p1 - p0))
    normal = np.array([-tangent[1], tangent[0]])
    angle = float(np.arctan2(*(p1 - p0)[::-1]) % np.pi)
    return Branch(
        points_px=pts,
        length_px=float(np.hypot(*(p1 - p0))),
        orientation_rad=angle,
        midpoint_px=(p0 + p1) / 2,
        normal=normal,
        start_node=0,
        end_node=1,
    )


def make_graph(branches):
    return CrackGraph(
        mask=np.zeros((20, 20), bool),
        skeleton=np.zeros((20, 20), bool),
        branches=tuple(branches),
        nodes_px=np.zeros((0, 2)),
        node_degree=np.zeros(0, int),
    )


def mm_to_world(px):
    """1 px = 1 mm, z = 0: a pure 2D affine map."""
    px = np.asarray(px, float)
    return np.column_stack([px * 1e-3, np.zeros(len(px))])


def affine_world(px):
    """A rotated, scaled and shifted plane at z = 0.02 m."""
    a = np.array([[0.8e-3, -0.6e-3], [0.6e-3, 0.8e-3]])
    xy = np.asarray(px, float) @ a.T + [0.3, -0.1]
    return np.column_stack([xy, np.full(len(xy), 0.02)])


def node(i, mid, normal, offset=15.0):
    mid, normal = np.asarray(mid, float), np.asarray(normal, float)
    return ScanNode(i, mid, mid - offset * normal, mid + offset * normal, normal, offset)


unique_points = st.lists(
    st.tuples(st.integers(0, 60), st.integers(0, 60)), min_size=1, max_size=9, unique=True
).map(lambda pts: np.array(pts, float))


# ---------------------------------------------------------------------------
# scan_nodes
# ---------------------------------------------------------------------------
def test_horizontal_branch_left_right_differ_only_in_y():
    graph = make_graph([make_branch([2, 5], [12, 5])])
    (nd,) = scan_nodes(graph, offset_px=4)
    np.testing.assert_allclose(nd.midpoint_px, [7, 5])
    np.testing.assert_allclose(nd.left_px, [7, 1])
    np.testing.assert_allclose(nd.right_px, [7, 9])
    assert nd.branch_index == 0
    assert nd.scan_length_px == pytest.approx(8.0)
    assert nd.length_px == pytest.approx(10.0)


def test_vertical_branch_left_right_differ_only_in_x():
    (nd,) = scan_nodes(make_graph([make_branch([5, 0], [5, 10])]), offset_px=3)
    assert nd.left_px[1] == nd.right_px[1] == 5
    assert abs(nd.right_px[0] - nd.left_px[0]) == pytest.approx(6)


@pytest.mark.parametrize(
    ("kwargs", "offset"),
    [
        ({}, DEFAULT_OFFSET_PX),
        ({"offset_px": 7.5}, 7.5),
        ({"offset_m": 0.01, "px_per_m": 400.0}, 4.0),
    ],
)
def test_offsets(kwargs, offset):
    graph = make_graph([make_branch([0, 0], [10, 10]), make_branch([10, 10], [20, 0])])
    nodes = scan_nodes(graph, **kwargs)
    assert [n.branch_index for n in nodes] == [0, 1]
    for nd in nodes:
        assert nd.offset_px == pytest.approx(offset)
        np.testing.assert_allclose(np.hypot(*(nd.right_px - nd.midpoint_px)), offset)
        np.testing.assert_allclose((nd.left_px + nd.right_px) / 2, nd.midpoint_px)


def test_non_unit_normal_is_normalised_and_input_not_modified():
    b = make_branch([0, 0], [10, 0])
    b = Branch(b.points_px, b.length_px, 0.0, b.midpoint_px, np.array([0.0, 2.0]), 0, 1)
    before = b.normal.copy(), b.midpoint_px.copy()
    (nd,) = scan_nodes(make_graph([b]), offset_px=5)
    np.testing.assert_allclose(nd.normal, [0, 1])
    np.testing.assert_allclose(nd.right_px, [5, 5])
    np.testing.assert_array_equal(b.normal, before[0])
    np.testing.assert_array_equal(b.midpoint_px, before[1])
    with pytest.raises(ValueError, match="read-only"):
        nd.left_px[0] = 1.0


def test_empty_graph_gives_no_node():
    assert scan_nodes(make_graph([])) == []


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"offset_px": 5, "offset_m": 0.01}, "at most one of 'offset_px' and 'offset_m'"),
        ({"offset_m": 0.01}, "'offset_m' needs 'px_per_m'"),
        ({"px_per_m": 100.0}, "'px_per_m' is only used with 'offset_m'"),
        ({"offset_px": -1}, "'offset_px' must be a finite number > 0"),
        ({"offset_m": 0.01, "px_per_m": 0}, "'px_per_m' must be a finite number > 0"),
    ],
)
def test_scan_nodes_bad_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        scan_nodes(make_graph([make_branch([0, 0], [10, 0])]), **kwargs)


def test_scan_nodes_bad_graph():
    with pytest.raises(TypeError, match="'graph' must be a CrackGraph"):
        scan_nodes([make_branch([0, 0], [1, 0])])
    b = make_branch([0, 0], [10, 0])
    zero = Branch(b.points_px, b.length_px, 0.0, b.midpoint_px, np.zeros(2), 0, 1)
    with pytest.raises(ValueError, match=r"branches\[0\]\.normal"):
        scan_nodes(make_graph([zero]))
    nan = Branch(b.points_px, b.length_px, 0.0, np.array([np.nan, 0.0]), b.normal, 0, 1)
    with pytest.raises(ValueError, match=r"branches\[0\]\.midpoint_px"):
        scan_nodes(make_graph([nan]))


def test_scan_node_validates_its_fields():
    with pytest.raises(ValueError, match="'left_px' must have shape"):
        ScanNode(0, [0.0, 0.0], [0.0], [1.0, 0.0], [1.0, 0.0], 1.0)
    with pytest.raises(ValueError, match="'midpoint_px' must be finite"):
        ScanNode(0, [np.nan, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 0.0], 1.0)


# ---------------------------------------------------------------------------
# plan_path
# ---------------------------------------------------------------------------
def path_length(points, order):
    pts = np.asarray(points, float)[list(order)]
    return float(np.hypot(*np.diff(pts, axis=0).T).sum()) if len(pts) > 1 else 0.0


def brute_force_reference(points):
    """Independent reference: min over all permutations with itertools."""
    n = len(points)
    return min(path_length(points, p) for p in itertools.permutations(range(n)))


@SETTINGS
@given(unique_points)
def test_exact_matches_brute_force(points):
    exact = plan_path(points, method="exact")
    brute = plan_path(points, method="brute_force")
    assert sorted(exact.order) == list(range(len(points)))
    assert exact.cost == pytest.approx(brute.cost, rel=1e-9, abs=1e-9)
    assert exact.cost == pytest.approx(path_length(points, exact.order), abs=1e-9)
    if len(points) <= 7:
        assert exact.cost == pytest.approx(brute_force_reference(points), abs=1e-9)


@settings(max_examples=25, deadline=None)
@given(unique_points, st.integers(0, 2**32 - 1))
def test_heuristic_is_a_valid_path_never_below_exact(points, seed):
    heur = plan_path(points, method="heuristic", rng=seed)
    assert sorted(heur.order) == list(range(len(points)))
    assert heur.cost == pytest.approx(path_length(points, heur.order), abs=1e-9)
    assert heur.cost >= plan_path(points, method="exact").cost - 1e-9
    assert heur.cost >= mst_length(points) - 1e-9


@pytest.mark.parametrize("method", ["auto", "exact", "heuristic", "brute_force"])
def test_collinear_shuffled_points_cost_their_extent(method):
    xs = np.array([3.0, -1.0, 7.5, 0.0, 2.0, 5.0, 6.0, 1.0])
    pts = np.column_stack([xs, 2 * xs + 1])  # on a line, shuffled
    plan = plan_path(pts, method=method, rng=0)
    extent = np.hypot(xs.max() - xs.min(), 2 * (xs.max() - xs.min()))
    assert plan.cost == pytest.approx(extent)
    assert list(xs[list(plan.order)]) in (sorted(xs), sorted(xs, reverse=True))


@pytest.mark.parametrize("method", ["auto", "exact", "heuristic", "brute_force"])
def test_unit_square_costs_three(method):
    plan = plan_path([[0, 0], [1, 1], [0, 1], [1, 0]], method=method, rng=0)
    assert plan.cost == pytest.approx(3.0)


def test_y_crack_midpoints():
    """A Y: three branches from a junction at 120 degrees; midpoints on a circle."""
    angles = np.deg2rad([90, 210, 330])
    graph = make_graph([make_branch([0, 0], [2 * np.cos(a), 2 * np.sin(a)]) for a in angles])
    plan = plan_path(graph.midpoints_px, method="exact")
    assert plan.cost == pytest.approx(2 * np.sqrt(3))
    assert plan_path(graph.midpoints_px, method="brute_force").cost == pytest.approx(plan.cost)


@pytest.mark.parametrize(
    ("points", "order", "cost"),
    [
        (np.zeros((0, 2)), (), 0.0),
        ([], (), 0.0),
        ([[3.0, 4.0]], (0,), 0.0),
        ([[0.0, 0.0], [3.0, 4.0]], (0, 1), 5.0),
    ],
)
@pytest.mark.parametrize("method", ["auto", "exact", "heuristic", "brute_force"])
def test_tiny_inputs(points, order, cost, method):
    plan = plan_path(points, method=method)
    assert plan.order == order
    assert plan.cost == cost


def test_heuristic_within_15_percent_of_mst_on_200_points():
    pts = np.random.default_rng(2024).random((200, 2))
    plan = plan_path(pts, rng=0)
    assert plan.method == "heuristic"
    assert sorted(plan.order) == list(range(200))
    assert plan.cost <= 1.15 * mst_length(pts)


def test_auto_picks_exact_up_to_12():
    rng = np.random.default_rng(1)
    assert plan_path(rng.random((12, 2))).method == "exact"
    assert plan_path(rng.random((13, 2))).method == "heuristic"


def test_same_rng_same_plan_and_input_untouched():
    pts = np.random.default_rng(5).random((60, 2))
    before = pts.copy()
    a = plan_path(pts, method="heuristic", rng=11)
    b = plan_path(pts, method="heuristic", rng=np.random.default_rng(11))
    assert a == b
    np.testing.assert_array_equal(pts, before)


def test_mst_length():
    assert mst_length([[0, 0], [0, 1], [1, 1], [1, 0]]) == pytest.approx(3.0)
    assert mst_length(np.zeros((0, 2))) == 0.0
    assert mst_length([[1, 2]]) == 0.0
    # Duplicate points join at zero length (csgraph's dense input would drop that edge).
    assert mst_length([[0, 0], [0, 0], [3, 4]]) == 5.0
    assert mst_length(np.ones((5, 2))) == 0.0


def _prim_length(points) -> float:
    """The former O(N^2) Prim's algorithm of ``mst_length``, kept as the reference."""
    pts = np.asarray(points, float)
    n = len(pts)
    if n < 2:
        return 0.0
    dist = np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1))
    in_tree = np.zeros(n, dtype=bool)
    in_tree[0] = True
    best = dist[0].copy()
    best[0] = np.inf
    total = 0.0
    for _ in range(n - 1):
        k = int(np.argmin(best))
        total += float(best[k])
        in_tree[k] = True
        best = np.minimum(best, dist[k])
        best[in_tree] = np.inf
    return total


def test_mst_length_is_prims_up_to_summation_order():
    # scipy's tree, summed exactly (math.fsum); Prim's summed in its joining
    # order: the two differ in the last bits only (at most 1.2e-15 relative on
    # random sets and on the scan nodes of the 12 real cracks).
    rng = np.random.default_rng(0)
    for t in range(150):
        n = int(rng.integers(0, 60))
        pts = rng.uniform(0, 100, (n, 2))
        if t % 3 == 0 and n > 2:
            pts[rng.integers(0, n, n // 3)] = pts[rng.integers(0, n, n // 3)]  # duplicates
        if t % 5 == 0:
            pts = np.round(pts / 10) * 10  # a grid: ties and duplicates
        ref = _prim_length(pts)
        assert mst_length(pts) == pytest.approx(ref, rel=4e-15, abs=0)


@pytest.mark.parametrize(
    ("points", "kwargs", "match"),
    [
        ([[0, 0], [1, np.nan]], {}, "'points' contains NaN"),
        ([[0, 0, 0], [1, 1, 1]], {}, r"'points' must have shape \(N, 2\)"),
        ([0, 1, 2], {}, r"'points' must have shape \(N, 2\)"),
        ([[0, 0], [1, 1], [0, 0]], {}, "'points' must hold distinct points.*rows 0 and 2"),
        ([[0, 0], [1, 1]], {"method": "fast"}, "Invalid value for the 'method' parameter"),
        (np.arange(20.0).reshape(10, 2), {"method": "brute_force"}, "at most 9 points, got 10"),
        (
            np.arange(2.0 * (EXACT_MAX_N + 1)).reshape(-1, 2),
            {"method": "exact"},
            f"at most {EXACT_MAX_N} points, got {EXACT_MAX_N + 1}",
        ),
    ],
)
def test_plan_path_bad_input(points, kwargs, match):
    with pytest.raises(ValueError, match=match):
        plan_path(points, **kwargs)


@pytest.mark.parametrize("method", ["exact", "heuristic"])
@pytest.mark.parametrize(
    ("points", "error", "match"),
    [
        ([[1e160, 0], [0, 1e160], [1, 1]], ValueError, r"coordinates up to 1e\+160; plan_path "
         r"accepts \|x\| <= 1e\+150"),
        ([["0", "1"], ["2", "3"]], TypeError, r"'points' must hold numbers .* got <U1"),
        ([[0, 1], [2]], ValueError, r"'points' must be an \(N, 2\) array of numbers; its rows "
         r"differ in length"),
        ([[True, False], [False, True]], TypeError, "got booleans"),
    ],
)  # fmt: skip
def test_plan_path_refuses_what_it_cannot_plan(points, error, match, method):
    """Before: order (0, 0) for 1e160 (exact), a hang past 60 s (heuristic), raw numpy errors."""
    with pytest.raises(error, match=match):
        plan_path(points, method=method, rng=0)


def test_plan_path_near_the_coordinate_limit():
    plan = plan_path([[0, 0], [1e149, 0], [0, 1e149]])
    assert sorted(plan.order) == [0, 1, 2] and plan.cost == pytest.approx(2e149)


def test_plan_path_bad_rng():
    with pytest.raises(TypeError, match="'rng' must be None, an int seed"):
        plan_path([[0, 0], [1, 1]], rng="seed")


def test_brute_force_limit_constant():
    assert BRUTE_FORCE_MAX_N == 9


# ---------------------------------------------------------------------------
# TimeModel and plan_exploration
# ---------------------------------------------------------------------------
def two_nodes():
    # Two vertical branches 40 px apart; the scan runs along x.
    return [node(0, [0, 0], [1, 0]), node(1, [40, 0], [1, 0])]


def test_hand_computed_durations():
    tm = TimeModel(
        travel_speed_m_s=0.1,
        scan_speed_m_s=0.01,
        vertical_speed_m_s=0.02,
        approach_height_m=0.02,
        dwell_s=1.0,
    )
    # each scan: 30 mm; 2 x (0.02 / 0.02) s vertical + 1 s dwell + 2 x 3 s sliding = 9 s
    plan = plan_exploration(two_nodes(), to_world=mm_to_world, time_model=tm)
    assert [s.duration_s for s in plan.scans] == pytest.approx([9.0, 9.0])
    assert [s.from_left for s in plan.scans] == [False, True]
    assert plan.travel_m == pytest.approx(0.010)  # right of node 0 (15) -> left of node 1 (25)
    assert plan.direction_saving_m == pytest.approx(0.030)  # always left: -15 -> 25 mm
    assert plan.scan_m == pytest.approx(0.120)
    assert plan.travel_s == pytest.approx(0.1)
    assert plan.duration_s == pytest.approx(18.1)

    fixed = plan_exploration(
        two_nodes(), to_world=mm_to_world, time_model=tm, choose_direction=False
    )
    assert all(s.from_left for s in fixed.scans)
    assert fixed.travel_m == pytest.approx(0.040)
    assert fixed.direction_saving_m == 0.0
    assert fixed.duration_s == pytest.approx(18.4)


def test_default_time_model_matches_paper_figures():
    tm = TimeModel()
    assert tm.scan_duration_s(0.030) == pytest.approx(30.0)  # one branch, ~30 s
    plan = plan_exploration([node(0, [0, 0], [0, 1])], to_world=mm_to_world)
    assert plan.duration_s == pytest.approx(30.0)
    assert raster_plan(0.125).duration_s == pytest.approx(290.5)  # ~5 min


def test_geometry_in_pixels_and_world():
    nodes = [node(0, [0, 0], [1, 0]), node(1, [40, 0], [1, 0]), node(2, [40, 60], [0, 1])]
    plan = plan_exploration(nodes, to_world=affine_world)
    h = plan.time_model.approach_height_m
    assert plan.n_scans == 3 and sorted(plan.order) == [0, 1, 2]
    for sc in plan.scans:
        nd = nodes[sc.node_index]
        expect_start = nd.left_px if sc.from_left else nd.right_px
        expect_end = nd.right_px if sc.from_left else nd.left_px
        np.testing.assert_allclose(sc.start_px, expect_start)
        np.testing.assert_allclose(sc.end_px, expect_end)
        np.testing.assert_allclose(sc.start_m, affine_world(sc.start_px[None])[0])
        np.testing.assert_allclose(sc.end_m, affine_world(sc.end_px[None])[0])
        np.testing.assert_allclose(sc.approach_m, sc.start_m + [0, 0, h])
        assert sc.length_m == pytest.approx(0.030)  # the affine map scales by 1e-3
    assert plan.legs_px.shape == (2, 2, 2) and plan.legs_m.shape == (2, 2, 3)
    np.testing.assert_allclose(plan.legs_px[0], [plan.scans[0].start_px, plan.scans[1].start_px])
    np.testing.assert_allclose(plan.legs_m[1, 1], plan.scans[2].approach_m)
    assert plan.travel_m == pytest.approx(
        np.linalg.norm(np.diff(plan.legs_m, axis=1), axis=2).sum()
    )
    assert plan.waypoints_m.shape == (15, 3)
    assert plan.waypoint_labels[:5] == ("approach", "start", "end", "start", "retract")
    np.testing.assert_allclose(plan.waypoints_m[2], plan.scans[0].end_m)


node_sets = st.lists(
    st.tuples(
        st.integers(0, 80),
        st.integers(0, 80),
        st.floats(0, 2 * np.pi, allow_nan=False),
        st.floats(2.0, 30.0, allow_nan=False),
    ),
    min_size=1,
    max_size=7,
    unique_by=lambda t: (t[0], t[1]),
)


@SETTINGS
@given(node_sets)
def test_direction_choice_never_increases_travel_and_is_optimal(spec):
    nodes = [node(i, [x, y], [np.cos(a), np.sin(a)], off) for i, (x, y, a, off) in enumerate(spec)]
    chosen = plan_exploration(nodes, to_world=affine_world)
    fixed = plan_exploration(nodes, to_world=affine_world, choose_direction=False)
    assert chosen.order == fixed.order
    assert chosen.travel_m <= fixed.travel_m + 1e-12
    assert chosen.duration_s <= fixed.duration_s + 1e-9
    assert chosen.direction_saving_m == pytest.approx(fixed.travel_m - chosen.travel_m, abs=1e-12)
    # the DP is exact: no assignment of sides along this order travels less
    starts = np.array([[nodes[i].left_px, nodes[i].right_px] for i in chosen.order])  # (S, 2, 2)
    best = min(
        np.linalg.norm(
            np.diff(affine_world(starts[np.arange(len(starts)), list(sides)]), axis=0), axis=1
        ).sum()
        for sides in itertools.product((0, 1), repeat=len(starts))
    )
    assert chosen.travel_m == pytest.approx(best, abs=1e-12)


def test_order_is_plan_path_over_midpoints():
    rng = np.random.default_rng(3)
    mids = rng.random((8, 2)) * 100
    nodes = [node(i, m, [0, 1]) for i, m in enumerate(mids)]
    plan = plan_exploration(nodes, to_world=mm_to_world)
    ref = plan_path(mids, method="exact")
    assert plan.order == ref.order
    assert plan.path.cost == pytest.approx(ref.cost)


def test_empty_plan_has_zero_duration():
    plan = plan_exploration([], to_world=mm_to_world)
    assert isinstance(plan, ExplorationPlan)
    assert plan.n_scans == 0 and plan.order == ()
    assert plan.duration_s == 0.0 and plan.travel_m == 0.0 and plan.direction_saving_m == 0.0
    assert plan.legs_px.shape == (0, 2, 2) and plan.legs_m.shape == (0, 2, 3)
    assert plan.waypoints_m.shape == (0, 3)
    empty_graph_plan = plan_exploration(scan_nodes(make_graph([])), to_world=mm_to_world)
    assert empty_graph_plan.duration_s == 0.0


def test_same_rng_same_exploration():
    rng = np.random.default_rng(9)
    nodes = [node(i, m, [1, 0]) for i, m in enumerate(rng.random((30, 2)) * 500)]
    a = plan_exploration(nodes, to_world=mm_to_world, rng=4)
    b = plan_exploration(nodes, to_world=mm_to_world, rng=4)
    assert a.order == b.order and a.duration_s == b.duration_s
    assert [s.from_left for s in a.scans] == [s.from_left for s in b.scans]


def test_plan_exploration_bad_input():
    nodes = two_nodes()
    with pytest.raises(ValueError, match="'nodes' must hold distinct points"):
        plan_exploration([nodes[0], node(5, [0, 0], [0, 1])], to_world=mm_to_world)
    with pytest.raises(TypeError, match=r"'nodes\[1\]' must be a ScanNode"):
        plan_exploration([nodes[0], (40, 0)], to_world=mm_to_world)
    with pytest.raises(TypeError, match="'to_world' must be callable"):
        plan_exploration(nodes, to_world=np.eye(3))
    with pytest.raises(ValueError, match=r"'to_world' must map \(N, 2\) pixels to \(N, 3\)"):
        plan_exploration(nodes, to_world=lambda px: px * 1e-3)
    with pytest.raises(ValueError, match="'to_world' returned NaN"):
        plan_exploration(nodes, to_world=lambda px: np.full((len(px), 3), np.nan))
    with pytest.raises(TypeError, match="'time_model' must be a TimeModel"):
        plan_exploration(nodes, to_world=mm_to_world, time_model={"scan_speed_m_s": 1})
    with pytest.raises(ValueError, match="Invalid value for the 'method' parameter"):
        plan_exploration(nodes, to_world=mm_to_world, method="greedy")


def test_to_world_cannot_modify_nodes():
    nodes = two_nodes()

    def vandal(px):
        px[:] = 0.0
        return mm_to_world(px)

    plan_exploration(nodes, to_world=vandal)
    np.testing.assert_array_equal(nodes[1].left_px, [25, 0])


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("scan_speed_m_s", 0.0, "'scan_speed_m_s' must be a finite number > 0"),
        ("travel_speed_m_s", -1.0, "'travel_speed_m_s' must be a finite number > 0"),
        ("vertical_speed_m_s", np.inf, "'vertical_speed_m_s' must be a finite number > 0"),
        ("dwell_s", -0.5, "'dwell_s' must be a finite number >= 0"),
        ("approach_height_m", np.nan, "'approach_height_m' must be a finite number >= 0"),
    ],
)
def test_time_model_bad_fields(field, value, match):
    with pytest.raises(ValueError, match=match):
        TimeModel(**{field: value})


# ---------------------------------------------------------------------------
# raster_plan
# ---------------------------------------------------------------------------
def test_raster_meander_hand_computed():
    tm = TimeModel(
        scan_speed_m_s=0.01, vertical_speed_m_s=0.01, approach_height_m=0.01, dwell_s=1.0
    )
    plan = raster_plan((0.04, 0.1), n_lines=4, time_model=tm, origin_m=(1.0, 2.0, 0.5))
    assert plan.spacing_m == pytest.approx(0.01)
    np.testing.assert_allclose(plan.lines_m[:, 0, 0], [1.005, 1.015, 1.025, 1.035])
    np.testing.assert_allclose(plan.lines_m[:, 0, 1], [2.0, 2.1, 2.0, 2.1])  # alternating
    assert plan.scan_m == pytest.approx(4 * 0.1 + 3 * 0.01)
    # 2 x 1 s vertical + 1 s dwell + 0.43 m / 0.01 m/s
    assert plan.duration_s == pytest.approx(3.0 + 43.0)
    assert plan.waypoints_m.shape == (10, 3)


def test_raster_scans_pattern():
    plan = raster_plan(pattern="scans")
    assert plan.n_lines == 10
    np.testing.assert_allclose(plan.lines_m[:, 0, 1], 0.0)
    # 10 x (16 s vertical + 2 s dwell + 2 x 25 s) + 9 x 12.5 mm / 50 mm/s
    assert plan.duration_s == pytest.approx(680 + 2.25)
    assert plan.waypoints_m.shape == (50, 3)


def test_raster_default_is_about_five_minutes_and_slower_than_planning():
    raster = raster_plan()
    assert 4.5 * 60 <= raster.duration_s <= 5.5 * 60
    three = [node(0, [0, 0], [1, 0]), node(1, [40, 0], [0, 1]), node(2, [80, 30], [1, 1])]
    assert plan_exploration(three, to_world=mm_to_world).duration_s < raster.duration_s / 2


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        ((0.0,), {}, "'tile_size_m' must be a finite number > 0"),
        (((0.1, 0.2, 0.3),), {}, r"'tile_size_m' must be a number or \(width, length\)"),
        ((), {"n_lines": 0}, "'n_lines' must be an integer >= 1, got 0"),
        ((), {"n_lines": 2.5}, "'n_lines' must be an integer >= 1"),
        ((), {"pattern": "spiral"}, "Invalid value for the 'pattern' parameter"),
        ((), {"origin_m": (0, 0)}, "'origin_m' must be 3 finite numbers"),
    ],
)
def test_raster_bad_input(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        raster_plan(*args, **kwargs)


# ---------------------------------------------------------------------------
# midpoint_normal / scan_line (notebook 30's scan across a crack), time_planners
# ---------------------------------------------------------------------------
def _old_scan_across(pts):
    """Notebook 30's scan geometry before it moved into the library (c5f0b82)."""
    i = len(pts) // 2
    t = (pts[i + 1] - pts[i]) / np.hypot(*(pts[i + 1] - pts[i]))
    centre, normal = pts[i], np.array([-t[1], t[0]])
    return np.vstack([centre - 0.015 * normal, centre + 0.015 * normal])


def test_scan_line_across_a_polyline_matches_the_old_notebook_code():
    from cracklib.planning.nodes import SCAN_OFFSET_M, midpoint_normal, scan_line

    rng = np.random.default_rng(0)
    for _ in range(500):
        pts = np.cumsum(rng.uniform(-0.02, 0.02, (int(rng.integers(3, 40)), 2)), axis=0) + 0.06
        line = scan_line(*midpoint_normal(pts))
        assert np.array_equal(line, _old_scan_across(pts))  # bit for bit
        # physically: 2 x 15 mm long, centred on the middle vertex, across its segment
        i = len(pts) // 2
        assert np.hypot(*(line[1] - line[0])) == pytest.approx(2 * SCAN_OFFSET_M)
        assert np.allclose(line.mean(axis=0), pts[i])
        assert abs(np.dot(line[1] - line[0], pts[i + 1] - pts[i])) < 1e-12
    assert SCAN_OFFSET_M == 0.015


def test_midpoint_normal_and_scan_line_check_their_inputs():
    from cracklib.planning.nodes import midpoint_normal, scan_line

    centre, normal = midpoint_normal([[0.0, 0.0], [0.0, 0.02]])  # two vertices: the only segment
    assert centre.tolist() == [0.0, 0.0] and normal.tolist() == [-1.0, 0.0]
    with pytest.raises(ValueError, match="at least 2"):
        midpoint_normal([[0.0, 0.0]])
    with pytest.raises(ValueError, match="rows 1 and 2"):
        midpoint_normal([[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match="'normal' must be a unit vector"):
        scan_line([0.0, 0.0], [2.0, 0.0])
    with pytest.raises(ValueError, match="'centre'"):
        scan_line([0.0, np.nan], [1.0, 0.0])
    with pytest.raises(ValueError, match="'offset_m'"):
        scan_line([0.0, 0.0], [1.0, 0.0], offset_m=0.0)


def _old_solver_table(seed):
    """Notebook 20's solver loop before it moved into the library (c5f0b82), without times."""
    rng = np.random.default_rng(seed)
    rows = []
    for n in (4, 6, 8, 9):
        pts = rng.uniform(0, 250, (n, 2))
        exact = plan_path(pts, method="exact")
        brute = plan_path(pts, method="brute_force")
        rows.append({"n": n, "exact cost px": exact.cost, "brute-force cost px": brute.cost})
    return rows


@pytest.mark.parametrize("seed", [0, 1, 7])
def test_time_planners_matches_the_old_notebook_loop(seed):
    from cracklib.planning.route import time_planners

    table = time_planners((4, 6, 8, 9), methods=("exact", "brute_force"), extent=250, rng=seed)
    assert list(table.columns) == ["n", "exact cost px", "brute-force cost px", "exact ms",
                                   "brute-force ms"]  # fmt: skip
    costs = table.drop(columns=["exact ms", "brute-force ms"]).to_dict("records")
    assert costs == _old_solver_table(seed)  # bit for bit
    assert (table[["exact ms", "brute-force ms"]] > 0).all().all()
    # the dynamic programme finds the brute force's optimum
    assert np.allclose(table["exact cost px"], table["brute-force cost px"])


def test_time_planners_checks_its_inputs():
    from cracklib.planning.route import time_planners

    t = time_planners((5, 20), methods=("heuristic", "auto"), rng=3)
    assert list(t.columns) == ["n", "heuristic cost px", "auto cost px", "heuristic ms", "auto ms"]
    with pytest.raises(ValueError, match="'sizes' holds 10"):
        time_planners((10,), methods=("brute_force",))
    with pytest.raises(ValueError, match="positive integers"):
        time_planners((0,))
    with pytest.raises(ValueError, match="'method'"):
        time_planners((4,), methods=("fastest",))
    with pytest.raises(ValueError, match="'extent'"):
        time_planners((4,), extent=-1.0)
