"""Planning stage: crack graph -> scan nodes -> exploration plan for the robot.

The paper reduces a crack's skeleton graph to the middle points of its
branches, shifts a point to the left and one to the right of each middle
point across the branch, and visits the middle points along the least costly
open path (every node tried as start, total Euclidean distance). The robot
then scans each node: vertical approach above the scan start, a linear scan
start -> end -> start, vertical retract, travel to the next node.

Functions
---------
scan_nodes
    One :class:`ScanNode` per branch: midpoint and the shifted left / right
    points across the branch.
plan_path
    Least-cost open path through points: exact (Held-Karp dynamic programme),
    the paper's brute force, or a 2-opt + Or-opt heuristic for many points.
plan_exploration
    The ordered scans, the travel legs between them, in pixels and in world
    coordinates, and the robot time under a :class:`TimeModel`. Beyond the
    paper it also picks the side (left or right) each scan starts from.
raster_plan
    The paper's baseline: a full raster scan of the tile (10 lines).
midpoint_normal, scan_line
    A single scan across a polyline (e.g. a crack's centre line) at its middle
    vertex, :data:`SCAN_OFFSET_M` either side.
time_planners
    Costs and wall-clock times of the path solvers on random point sets.
mst_length
    Length of the minimum spanning tree, a lower bound on any open path.

Time-model defaults
-------------------
The defaults of :class:`TimeModel` reproduce the paper's two figures from a
physical model (see its docstring): a raster of ten 125 mm lines takes
290.5 s (paper: ~5 min) and the scan of one branch across 30 mm takes 30 s
(paper: ~30 s per branch).

References
----------
Palermo et al., "Robotic surface exploration with vision and tactile sensing
for cracks detection and characterisation", sections "Experimental Methods for
Motion Planning" (midpoint graph, shifted left and right points, least-cost
path with every node as start) and "Comparison Between Motion Planning and
Complete Explorations" (10-line full scan, ~5 min; ~30 s per branch).
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from cracklib._graph_types import Branch, CrackGraph
from cracklib._validation import check_int, check_option, check_points, check_positive, check_rng

__all__ = [
    "DEFAULT_OFFSET_PX",
    "SCAN_OFFSET_M",
    "EXACT_MAX_N",
    "BRUTE_FORCE_MAX_N",
    "AUTO_EXACT_MAX_N",
    "PATH_METHODS",
    "RASTER_PATTERNS",
    "ScanNode",
    "PathPlan",
    "TimeModel",
    "PlannedScan",
    "ExplorationPlan",
    "RasterPlan",
    "scan_nodes",
    "midpoint_normal",
    "scan_line",
    "plan_path",
    "time_planners",
    "mst_length",
    "plan_exploration",
    "raster_plan",
]

#: Default shift of the left / right scan points from the midpoint, in pixels,
#: used when neither ``offset_px`` nor ``offset_m`` is given. At the scale of
#: the paper's crack crops (~100 x 200 px for a few centimetres of tile) this
#: starts the finger clear of a crack up to ~7 mm wide, as in the paper's
#: earlier data set (start 5-10 mm from the crack edge).
DEFAULT_OFFSET_PX = 15.0
#: Shift of a scan's start and end from the crossing point, in metres, for
#: scans given in metres (:func:`scan_line`): 15 mm either side, a 30 mm scan,
#: the one whose robot time :class:`TimeModel` sets to the paper's ~30 s per
#: branch. The emulator's training scans use the same half-length.
SCAN_OFFSET_M = 0.015
#: Largest number of points the exact Held-Karp solver accepts (2^n x n table).
EXACT_MAX_N = 16
#: Largest number of points ``method="auto"`` sends to the exact solver.
AUTO_EXACT_MAX_N = 12
#: Largest number of points the brute-force search accepts (n! paths).
BRUTE_FORCE_MAX_N = 9
#: Largest coordinate magnitude :func:`plan_path` accepts (its squared distances stay finite).
MAX_COORDINATE = 1e150
#: Methods of :func:`plan_path`.
PATH_METHODS = ("auto", "exact", "heuristic", "brute_force")
#: Patterns of :func:`raster_plan`.
RASTER_PATTERNS = ("meander", "scans")

_EPS = 1e-12


def _frozen_array(value, shape: tuple[int, ...], name: str) -> np.ndarray:
    arr = np.array(value, dtype=float)  # a copy: the caller's array is never shared
    if arr.shape != shape:
        raise ValueError(f"{name!r} must have shape {shape}, got {arr.shape}.")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name!r} must be finite, got {arr.tolist()}.")
    arr.setflags(write=False)
    return arr


# ---------------------------------------------------------------------------
# Scan nodes
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ScanNode:
    """One node of the exploration: a scan across a branch at its midpoint.

    Attributes
    ----------
    branch_index : int
        Index of the branch in ``CrackGraph.branches``.
    midpoint_px : (2,) ndarray of float
        Branch midpoint, (x, y) pixels.
    left_px, right_px : (2,) ndarray of float
        The paper's shifted left and right points: ``midpoint_px -/+
        offset_px * normal``. A scan runs between them, across the branch.
    normal : (2,) ndarray of float
        Unit vector across the branch (pixel frame), from left to right.
    offset_px : float
        Shift of the left / right points from the midpoint, in pixels; the
        scan is ``2 * offset_px`` long.
    length_px, orientation_rad, width_px : float
        The branch's length (px), orientation (rad, pixel frame, [0, pi)) and
        width (px, NaN when unknown), carried along for the later stages.

    Arrays are read-only copies. Two nodes compare by identity.
    """

    branch_index: int
    midpoint_px: np.ndarray
    left_px: np.ndarray
    right_px: np.ndarray
    normal: np.ndarray
    offset_px: float
    length_px: float = float("nan")
    orientation_rad: float = float("nan")
    width_px: float = float("nan")

    def __post_init__(self):
        for name in ("midpoint_px", "left_px", "right_px", "normal"):
            object.__setattr__(self, name, _frozen_array(getattr(self, name), (2,), name))
        check_positive("offset_px", self.offset_px)

    @property
    def scan_length_px(self) -> float:
        """Length of one pass from left to right point, in pixels."""
        return float(np.hypot(*(self.right_px - self.left_px)))


def scan_nodes(
    graph: CrackGraph,
    *,
    offset_px: float | None = None,
    offset_m: float | None = None,
    px_per_m: float | None = None,
) -> list[ScanNode]:
    """Turn each branch of a crack graph into a scan node.

    Parameters
    ----------
    graph : CrackGraph
        The crack's skeleton graph; an empty graph gives no node.
    offset_px : float, optional
        Shift of the left / right points from the midpoint along the branch
        normal, in pixels (> 0).
    offset_m : float, optional
        The same shift in metres (> 0); needs ``px_per_m``. Give at most one
        of ``offset_px`` and ``offset_m``; with neither, ``offset_px`` is
        :data:`DEFAULT_OFFSET_PX` (15 px).
    px_per_m : float, optional
        Image scale in pixels per metre (> 0), only used with ``offset_m``.

    Returns
    -------
    nodes : list of ScanNode
        One node per branch, in the order of ``graph.branches``, with
        ``left_px = midpoint_px - offset_px * normal`` and
        ``right_px = midpoint_px + offset_px * normal``.

    Raises
    ------
    TypeError
        If ``graph`` is not a CrackGraph.
    ValueError
        If both offsets are given, ``offset_m`` lacks ``px_per_m`` (or
        ``px_per_m`` comes without ``offset_m``), an offset is not positive,
        or a branch has a non-finite midpoint or a zero normal.

    References
    ----------
    Palermo et al., section "Experimental Methods for Motion Planning": "for
    each middle point, shifted left and right points were created".

    Examples
    --------
    A horizontal branch has a vertical normal, so its left and right points
    differ only in y:

    >>> from cracklib._graph_types import Branch, CrackGraph
    >>> b = Branch(points_px=np.array([[0.0, 5.0], [10.0, 5.0]]), length_px=10.0,
    ...            orientation_rad=0.0, midpoint_px=np.array([5.0, 5.0]),
    ...            normal=np.array([0.0, 1.0]), start_node=0, end_node=1)
    >>> g = CrackGraph(mask=np.zeros((10, 12), bool), skeleton=np.zeros((10, 12), bool),
    ...                branches=(b,), nodes_px=np.array([[0.0, 5.0], [10.0, 5.0]]),
    ...                node_degree=np.array([1, 1]))
    >>> (node,) = scan_nodes(g, offset_px=3)
    >>> node.left_px.tolist(), node.right_px.tolist()
    ([5.0, 2.0], [5.0, 8.0])
    >>> scan_nodes(g, offset_m=0.002, px_per_m=2000)[0].offset_px
    4.0
    """
    if not isinstance(graph, CrackGraph):
        raise TypeError(f"'graph' must be a CrackGraph, got {type(graph).__name__}.")
    if offset_px is not None and offset_m is not None:
        raise ValueError(
            "Give at most one of 'offset_px' and 'offset_m', got "
            f"offset_px={offset_px!r} and offset_m={offset_m!r}."
        )
    if offset_m is not None:
        offset_m = check_positive("offset_m", offset_m)
        if px_per_m is None:
            raise ValueError("'offset_m' needs 'px_per_m' (pixels per metre), got None.")
        offset = offset_m * check_positive("px_per_m", px_per_m)
    else:
        if px_per_m is not None:
            raise ValueError(
                f"'px_per_m' is only used with 'offset_m', got px_per_m={px_per_m!r} "
                "without offset_m."
            )
        offset = DEFAULT_OFFSET_PX if offset_px is None else check_positive("offset_px", offset_px)
    for i, branch in enumerate(graph.branches):
        if not isinstance(branch, Branch):
            raise TypeError(
                f"'graph.branches[{i}]' must be a Branch, got {type(branch).__name__}."
            )
        mid = np.asarray(branch.midpoint_px, dtype=float)
        nrm = np.asarray(branch.normal, dtype=float)
        if mid.shape != (2,) or not np.all(np.isfinite(mid)):
            raise ValueError(
                f"'graph.branches[{i}].midpoint_px' must be a finite (2,) point, got {mid!r}."
            )
        if nrm.shape != (2,) or not np.all(np.isfinite(nrm)) or np.hypot(*nrm) < 1e-9:
            raise ValueError(
                f"'graph.branches[{i}].normal' must be a finite non-zero (2,) vector, got {nrm!r}."
            )
    return _scan_nodes(graph, offset)


def _scan_nodes(graph: CrackGraph, offset_px: float) -> list[ScanNode]:
    nodes = []
    for i, branch in enumerate(graph.branches):
        mid = np.asarray(branch.midpoint_px, dtype=float)
        nrm = np.asarray(branch.normal, dtype=float)
        nrm = nrm / np.hypot(*nrm)
        nodes.append(
            ScanNode(
                branch_index=i,
                midpoint_px=mid,
                left_px=mid - offset_px * nrm,
                right_px=mid + offset_px * nrm,
                normal=nrm,
                offset_px=offset_px,
                length_px=float(branch.length_px),
                orientation_rad=float(branch.orientation_rad),
                width_px=float(branch.width_px),
            )
        )
    return nodes


def midpoint_normal(points) -> tuple[np.ndarray, np.ndarray]:
    """The middle vertex of a polyline and the unit normal of the segment leaving it.

    Parameters
    ----------
    points : (N, 2) array_like of float
        The polyline's vertices, N >= 2 (e.g. a crack's centre line, m).

    Returns
    -------
    centre : (2,) ndarray of float
        Vertex ``N // 2`` (vertex ``N - 2`` for N = 2).
    normal : (2,) ndarray of float
        The unit tangent ``t`` of the segment from ``centre`` to the next
        vertex, turned by +90 degrees: ``(-t[1], t[0])``.

    Raises
    ------
    ValueError
        If ``points`` is not (N, 2) with N >= 2 finite values, or the segment
        leaving the middle vertex has zero length.

    Examples
    --------
    >>> centre, normal = midpoint_normal([[0.0, 0.0], [0.01, 0.0], [0.02, 0.0]])
    >>> centre.tolist(), normal.tolist()
    ([0.01, 0.0], [-0.0, 1.0])
    """
    pts = check_points("points", points, allow_empty=False)
    if len(pts) < 2:
        raise ValueError(f"'points' must hold at least 2 vertices, got {len(pts)}.")
    i = min(len(pts) // 2, len(pts) - 2)
    step = pts[i + 1] - pts[i]
    length = np.hypot(*step)
    if length == 0:
        raise ValueError(
            f"'points' rows {i} and {i + 1} (the segment leaving the middle vertex) are both "
            f"{pts[i].tolist()}: no direction to scan across."
        )
    t = step / length
    return pts[i], np.array([-t[1], t[0]])


def scan_line(centre, normal, *, offset_m: float = SCAN_OFFSET_M) -> np.ndarray:
    """Start and end of a scan through ``centre`` along ``normal``, ``offset_m`` either side.

    The metric counterpart of a :class:`ScanNode`'s left and right points,
    for a crossing point and direction known in metres (a tile frame).

    Parameters
    ----------
    centre : (2,) array_like of float
        The point the scan crosses, m.
    normal : (2,) array_like of float
        Unit vector along the scan, from start to end (e.g. from
        :func:`midpoint_normal`); used as given, not re-normalised.
    offset_m : float
        Distance of start and end from ``centre``, m (> 0; default
        :data:`SCAN_OFFSET_M`, 15 mm).

    Returns
    -------
    (2, 2) ndarray of float
        ``[centre - offset_m * normal, centre + offset_m * normal]``.

    Raises
    ------
    ValueError
        If ``centre`` or ``normal`` is not a finite (2,) vector, ``normal`` is
        not of unit length (within 1e-9), or ``offset_m`` is not positive.

    Examples
    --------
    >>> scan_line([0.05, 0.05], [1.0, 0.0]).tolist()
    [[0.035, 0.05], [0.065, 0.05]]
    """
    offset_m = check_positive("offset_m", offset_m)
    c = np.asarray(centre, dtype=float)
    n = np.asarray(normal, dtype=float)
    for name, v in (("centre", c), ("normal", n)):
        if v.shape != (2,) or not np.all(np.isfinite(v)):
            raise ValueError(f"{name!r} must be a finite (2,) vector, got {v.tolist()!r}.")
    if abs(np.hypot(*n) - 1.0) > 1e-9:
        raise ValueError(f"'normal' must be a unit vector, got length {np.hypot(*n):g}.")
    return np.vstack([c - offset_m * n, c + offset_m * n])


# ---------------------------------------------------------------------------
# Least-cost open path
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class PathPlan:
    """An open path through a set of points.

    Attributes
    ----------
    order : tuple of int
        Indices of the points in visiting order; each index appears once.
    cost : float
        Total Euclidean length of the path, in the points' units.
    method : str
        Solver that produced it: ``'exact'``, ``'brute_force'`` or
        ``'heuristic'`` (``'exact'`` for up to two points whatever was asked).
    """

    order: tuple[int, ...]
    cost: float
    method: str


def _check_distinct(name: str, pts: np.ndarray) -> None:
    if len(pts) < 2:
        return
    idx = np.lexsort(pts.T[::-1])
    same = np.all(pts[idx[1:]] == pts[idx[:-1]], axis=1)
    if np.any(same):
        k = int(np.argmax(same))
        i, j = sorted((int(idx[k]), int(idx[k + 1])))
        raise ValueError(
            f"{name!r} must hold distinct points, got a duplicate: rows {i} and {j} are both "
            f"{pts[i].tolist()}."
        )


def _distance_matrix(pts: np.ndarray) -> np.ndarray:
    diff = pts[:, None, :] - pts[None, :, :]
    return np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))


def _path_cost(dist: np.ndarray, order) -> float:
    order = np.asarray(order, dtype=np.intp)
    if order.size < 2:
        return 0.0
    return float(dist[order[:-1], order[1:]].sum())


def plan_path(points, *, method: str = "auto", rng=None) -> PathPlan:
    """Find the shortest open path that visits every point once, from any start.

    Parameters
    ----------
    points : (N, 2) array_like of float
        Distinct, finite points (e.g. branch midpoints in pixels, or metres).
    method : {'auto', 'exact', 'heuristic', 'brute_force'}
        ``'exact'``: Held-Karp dynamic programme over subsets, the optimum,
        N <= 16 (memory 2^N x N). ``'brute_force'``: the paper's search, every
        node as start and every permutation of the others, N <= 9.
        ``'heuristic'``: nearest-neighbour seed, then 2-opt and Or-opt moves
        to a local optimum, kicked a few times (iterated local search).
        ``'auto'``: exact for N <= 12, heuristic above.
    rng : None, int or numpy.random.Generator
        Seeds the heuristic (seed node and kicks); the exact methods ignore
        it. The same seed gives the same plan.

    Returns
    -------
    PathPlan
        ``order`` (tuple of N indices, oriented so that the first index is
        below the last) and ``cost`` (path length, units of ``points``). No
        point gives an empty order and cost 0.

    Raises
    ------
    ValueError
        If ``points`` is not (N, 2), holds NaN / inf or a duplicate point,
        ``method`` is unknown, or N is too large for the method asked.

    Notes
    -----
    An open path with a free start is a travelling-salesman tour through the
    points plus a dummy point at distance zero from all of them; the
    heuristic works on that tour. On 200 uniform random points it lands
    9-13 % above the minimum-spanning-tree lower bound (:func:`mst_length`)
    in about 0.4 s (a few per cent above the optimum).

    References
    ----------
    Palermo et al., section "Experimental Methods for Motion Planning": "Each
    node was then analysed as starting point and all the possible paths were
    explored."

    Examples
    --------
    >>> plan = plan_path([[0, 0], [3, 0], [1, 0], [2, 0]])
    >>> plan.order, plan.cost
    ((0, 2, 3, 1), 3.0)
    >>> plan_path([[0, 0], [0, 1], [1, 1], [1, 0]], method="brute_force").cost
    3.0
    >>> plan_path(np.zeros((0, 2)))
    PathPlan(order=(), cost=0.0, method='exact')
    """
    pts = check_points("points", points)
    if len(pts) and np.max(np.abs(pts)) > MAX_COORDINATE:
        raise ValueError(
            f"'points' holds coordinates up to {np.max(np.abs(pts)):g}; plan_path accepts "
            f"|x| <= {MAX_COORDINATE:g} (beyond it squared distances overflow float64)."
        )
    _check_distinct("points", pts)
    check_option("method", method, PATH_METHODS)
    gen = check_rng(rng)
    n = len(pts)
    if method == "brute_force" and n > BRUTE_FORCE_MAX_N:
        raise ValueError(
            f"method='brute_force' tries all n! paths and accepts at most "
            f"{BRUTE_FORCE_MAX_N} points, got {n}; use method='exact' or 'auto'."
        )
    if method == "exact" and n > EXACT_MAX_N:
        raise ValueError(
            f"method='exact' (Held-Karp, 2^n x n table) accepts at most {EXACT_MAX_N} "
            f"points, got {n}; use method='heuristic' or 'auto'."
        )
    return _plan_path(pts, method, gen)


def _plan_path(pts: np.ndarray, method: str, rng: np.random.Generator) -> PathPlan:
    n = len(pts)
    if n <= 2:
        return PathPlan(tuple(range(n)), _path_cost(_distance_matrix(pts), range(n)), "exact")
    if method == "auto":
        method = "exact" if n <= AUTO_EXACT_MAX_N else "heuristic"
    dist = _distance_matrix(pts)
    if method == "exact":
        order = _held_karp(dist)
    elif method == "brute_force":
        order = _brute_force(dist)
    else:
        order = _heuristic(dist, rng)
    if order[0] > order[-1]:  # a path and its reverse cost the same: one canonical way
        order = order[::-1]
    order = tuple(int(i) for i in order)
    return PathPlan(order, _path_cost(dist, order), method)


def time_planners(
    sizes: Sequence[int] = (4, 6, 8, 9),
    *,
    methods: Sequence[str] = ("exact", "brute_force"),
    extent: float = 250.0,
    rng=None,
):
    """Cost and wall-clock time of each path solver on random point sets.

    For each size ``n`` in turn, ``n`` points are drawn uniformly in the
    square ``[0, extent)^2`` and every method of :func:`plan_path` plans a
    path through them, timed with :func:`time.perf_counter`.

    Parameters
    ----------
    sizes : sequence of int
        Numbers of points (>= 1 each), one row per size, in this order.
    methods : sequence of {'auto', 'exact', 'heuristic', 'brute_force'}
        The solvers, in the order they run on each point set.
    extent : float
        Side of the square the points are drawn in (> 0; e.g. pixels).
    rng : None, int or numpy.random.Generator
        Source of the points; the heuristic (when asked for) draws its seeds
        from the same generator, after each size's points.

    Returns
    -------
    pandas.DataFrame
        One row per size: ``n``, then ``<method> cost px`` for each method,
        then ``<method> ms`` for each (the method's name with ``-`` for
        ``_``, e.g. ``brute-force ms``). Costs are in the units of
        ``extent``; times are this machine's, to be kept apart from results.

    Raises
    ------
    ValueError
        If a size is not a positive integer or too large for a method
        (:data:`BRUTE_FORCE_MAX_N`, :data:`EXACT_MAX_N`), a method is
        unknown, or ``extent`` is not positive.

    Examples
    --------
    The exact solver finds the brute force's optimum:

    >>> t = time_planners((3, 5), rng=0)
    >>> t["n"].tolist(), bool(np.allclose(t["exact cost px"], t["brute-force cost px"]))
    ([3, 5], True)
    """
    import time

    import pandas as pd

    extent = check_positive("extent", extent)
    methods = tuple(methods)
    for m in methods:
        check_option("method", m, PATH_METHODS)
    limits = {"exact": EXACT_MAX_N, "brute_force": BRUTE_FORCE_MAX_N}
    sizes = tuple(sizes)
    for n in sizes:
        if not isinstance(n, numbers.Integral) or isinstance(n, bool) or n < 1:
            raise ValueError(f"'sizes' must hold positive integers, got {n!r}.")
        for m in methods:
            if n > limits.get(m, n):
                raise ValueError(
                    f"'sizes' holds {n}, more points than method {m!r} accepts ({limits[m]})."
                )
    gen = check_rng(rng)
    rows = []
    for n in sizes:
        pts = gen.uniform(0, extent, (n, 2))
        costs, ms = {}, {}
        for m in methods:
            t0 = time.perf_counter()
            plan = plan_path(pts, method=m, rng=gen)
            ms[m] = time.perf_counter() - t0
            costs[m] = plan.cost
        label = {m: m.replace("_", "-") for m in methods}
        rows.append({"n": n, **{f"{label[m]} cost px": costs[m] for m in methods},
                     **{f"{label[m]} ms": 1000 * ms[m] for m in methods}})  # fmt: skip
    return pd.DataFrame(rows)


def _held_karp(dist: np.ndarray) -> np.ndarray:
    """Exact open path: dp[S, j] = shortest path over subset S ending at j."""
    n = len(dist)
    full = 1 << n
    masks = np.arange(full, dtype=np.int64)
    popcount = np.zeros(full, dtype=np.int64)
    for b in range(n):
        popcount += (masks >> b) & 1
    dp = np.full((full, n), np.inf)
    parent = np.full((full, n), -1, dtype=np.int8)
    nodes = np.arange(n)
    dp[1 << nodes, nodes] = 0.0
    for size in range(2, n + 1):
        layer = masks[popcount == size]
        for j in range(n):
            sel = layer[((layer >> j) & 1) == 1]
            prev = sel ^ (1 << j)
            cand = dp[prev] + dist[:, j]  # cand[r, i] = dp[prev_r, i] + d(i, j)
            arg = np.argmin(cand, axis=1)
            dp[sel, j] = cand[np.arange(len(sel)), arg]
            parent[sel, j] = arg
    mask = full - 1
    last = int(np.argmin(dp[mask]))
    order = [last]
    while True:
        prev_node = int(parent[mask, last])
        if prev_node < 0:
            break
        mask ^= 1 << last
        last = prev_node
        order.append(last)
    return np.array(order[::-1])


def _brute_force(dist: np.ndarray) -> np.ndarray:
    """The paper's search: every start, every permutation of the other nodes."""
    n = len(dist)
    perms = np.array(list(itertools.permutations(range(n - 1))), dtype=np.intp)
    best_cost, best = np.inf, None
    for start in range(n):
        others = np.array([k for k in range(n) if k != start], dtype=np.intp)
        seq = np.empty((len(perms), n), dtype=np.intp)
        seq[:, 0] = start
        seq[:, 1:] = others[perms]
        cost = dist[seq[:, :-1], seq[:, 1:]].sum(axis=1)
        k = int(np.argmin(cost))
        if cost[k] < best_cost - _EPS:
            best_cost, best = float(cost[k]), seq[k].copy()
    return best


def _nearest_neighbour(dist: np.ndarray, start: int) -> np.ndarray:
    n = len(dist)
    visited = np.zeros(n, dtype=bool)
    order = np.empty(n, dtype=np.intp)
    cur = start
    for k in range(n):
        order[k] = cur
        visited[cur] = True
        if k == n - 1:
            break
        row = np.where(visited, np.inf, dist[cur])
        cur = int(np.argmin(row))
    return order


class _Tour:
    """A cyclic tour with neighbour-list 2-opt / Or-opt and don't-look bits.

    Plain Python lists: the moves touch a few scalars each, where numpy's
    per-call overhead would dominate.
    """

    def __init__(self, order, dist: np.ndarray, n_neighbours: int):
        self.m = m = len(order)
        self.d = dist.tolist()
        k = min(n_neighbours, m - 1)
        near = np.argsort(dist + np.diag(np.full(m, np.inf)), axis=1, kind="stable")[:, :k]
        self.nbrs = near.tolist()
        self.set(list(order))

    def set(self, tour: list) -> None:
        self.tour = tour
        pos = [0] * self.m
        for i, node in enumerate(tour):
            pos[node] = i
        self.pos = pos

    def cost(self) -> float:
        t, d = self.tour, self.d
        return sum(d[t[i - 1]][t[i]] for i in range(self.m))

    def succ(self, a: int) -> int:
        return self.tour[(self.pos[a] + 1) % self.m]

    def pred(self, a: int) -> int:
        return self.tour[self.pos[a] - 1]

    def reverse_path(self, u: int, v: int) -> None:
        """Reverse the path u -> ... -> v (forward); on wrap, its complement."""
        t, pos = self.tour, self.pos
        i, j = pos[u], pos[v]
        if i > j:
            i, j = j + 1, i - 1
        if i >= j:
            return
        t[i : j + 1] = t[i : j + 1][::-1]
        for k in range(i, j + 1):
            pos[t[k]] = k

    def try_two_opt(self, a: int) -> tuple | None:
        d = self.d
        for forward in (True, False):
            b = self.succ(a) if forward else self.pred(a)
            dab = d[a][b]
            for c in self.nbrs[a]:
                g1 = dab - d[a][c]
                if g1 <= 1e-12:
                    break
                e = self.succ(c) if forward else self.pred(c)
                if c == b or e == a:
                    continue
                gain = g1 + d[c][e] - d[b][e]
                if gain > 1e-10:
                    if forward:
                        self.reverse_path(b, c)
                    else:
                        self.reverse_path(c, b)
                    return gain, (a, b, c, e)
        return None

    def try_or_opt(self, a: int) -> tuple | None:
        d, t, pos, m = self.d, self.tour, self.pos, self.m
        for length in (1, 2, 3):
            if m < length + 3:
                break
            i = pos[a]
            seg = [t[(i + k) % m] for k in range(length)]
            s1, se = seg[0], seg[-1]
            p, nx = self.pred(s1), self.succ(se)
            removal = d[p][s1] + d[se][nx] - d[p][nx]
            if removal <= 1e-10:
                continue
            best = None
            for end in (s1, se):
                for c in self.nbrs[end]:
                    if d[end][c] >= removal:
                        break
                    if c in seg:
                        continue
                    for u, v in ((c, self.succ(c)), (self.pred(c), c)):
                        if u in seg or v in seg:
                            continue
                        duv = d[u][v]
                        fwd = d[u][s1] + d[se][v] - duv
                        rev = d[u][se] + d[s1][v] - duv
                        ins, flip = (fwd, False) if fwd <= rev else (rev, True)
                        gain = removal - ins
                        if gain > 1e-10 and (best is None or gain > best[0]):
                            best = (gain, u, v, flip)
            if best is not None:
                gain, u, v, flip = best
                start = pos[nx]
                rest = (t[start:] + t[:start])[: m - length]
                k = (pos[u] - start) % m
                block = seg[::-1] if flip else seg
                self.set(rest[: k + 1] + block + rest[k + 1 :])
                return gain, (p, nx, u, v, s1, se)
        return None

    def local_search(self, active) -> float:
        """Improve until no active node finds a move; return the total gain."""
        queue = list(dict.fromkeys(active))
        queued = set(queue)
        total = 0.0
        while queue:
            a = queue.pop()
            queued.discard(a)
            res = self.try_two_opt(a) or self.try_or_opt(a)
            if res is None:
                continue
            gain, touched = res
            total += gain
            for node in (a, *touched):
                if node not in queued:
                    queued.add(node)
                    queue.append(node)
        return total

    def kick(self, rng: np.random.Generator, window: int) -> tuple[float, list]:
        """Segment swap (double bridge) within a window; return (delta, nodes)."""
        t, d, m = self.tour, self.d, self.m
        w = min(window, m - 1)
        p1 = int(rng.integers(0, m - w))
        p2, p3 = sorted(int(x) for x in rng.choice(np.arange(p1 + 1, p1 + w), 2, replace=False))
        nxt = t[(p3 + 1) % m]
        ends = [t[p1], t[p1 + 1], t[p2], t[p2 + 1], t[p3], nxt]
        delta = (
            d[t[p1]][t[p2 + 1]]
            + d[t[p3]][t[p1 + 1]]
            + d[t[p2]][nxt]
            - d[t[p1]][t[p1 + 1]]
            - d[t[p2]][t[p2 + 1]]
            - d[t[p3]][nxt]
        )
        self.set(t[: p1 + 1] + t[p2 + 1 : p3 + 1] + t[p1 + 1 : p2 + 1] + t[p3 + 1 :])
        return delta, ends


def _heuristic(
    dist: np.ndarray, rng: np.random.Generator, n_kicks: int | None = None
) -> np.ndarray:
    """Iterated local search on a tour through a dummy node (index n) at distance 0."""
    n = len(dist)
    if n <= 3:
        return _held_karp(dist)
    m = n + 1
    ext = np.zeros((m, m))
    ext[:n, :n] = dist
    seed = _nearest_neighbour(dist, int(rng.integers(n)))
    tour = _Tour([n, *seed.tolist()], ext, n_neighbours=10)
    tour.local_search(range(m))
    if n_kicks is None:
        n_kicks = _default_kicks(n)
    if n >= 8:
        best, cost = list(tour.tour), tour.cost()
        for _ in range(n_kicks):
            delta, ends = tour.kick(rng, window=min(100, m - 1))
            new_cost = cost + delta - tour.local_search(ends)
            if new_cost < cost - 1e-10:
                best, cost = list(tour.tour), new_cost
            else:
                tour.set(list(best))
        tour.set(best)
    t = tour.tour
    k = t.index(n)
    return np.array(t[k + 1 :] + t[:k], dtype=np.intp)


def _default_kicks(n: int) -> int:
    return int(np.clip(5 * n, 100, 1500))


def mst_length(points) -> float:
    """Total length of the Euclidean minimum spanning tree of a point set.

    Every open path through the points is a spanning tree, so this is a lower
    bound on :func:`plan_path`'s cost.

    Parameters
    ----------
    points : (N, 2) array_like of float
        Finite points.

    Returns
    -------
    float
        Length in the points' units; 0 for fewer than two points. The tree is
        :func:`scipy.sparse.csgraph.minimum_spanning_tree`'s (duplicate points
        join at zero length), its edge lengths summed exactly (:func:`math.fsum`).

    Examples
    --------
    >>> mst_length([[0, 0], [0, 1], [1, 1], [1, 0]])
    3.0
    >>> mst_length([[0, 0], [0, 0], [3, 4]])  # a duplicate point
    5.0
    """
    pts = check_points("points", points)
    return _mst_length(_distance_matrix(pts))


def _mst_length(dist: np.ndarray) -> float:
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import minimum_spanning_tree

    n = len(dist)
    if n < 2:
        return 0.0
    # Every pair once, as a sparse graph: csgraph reads a dense matrix's zeros
    # as missing edges, a sparse one's explicit zeros as edges (duplicate points).
    rows, cols = np.triu_indices(n, 1)
    graph = csr_matrix((dist[rows, cols], (rows, cols)), shape=(n, n))
    return math.fsum(minimum_spanning_tree(graph).data)


# ---------------------------------------------------------------------------
# Time model
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class TimeModel:
    """Robot motion times: speeds, approach height and settling dwell.

    A scan (one node, or one raster line with ``pattern='scans'``) is: a
    vertical approach from ``approach_height_m`` above the scan start, a
    ``dwell_s`` pause to settle in contact, a linear pass start -> end and
    back end -> start at ``scan_speed_m_s``, and a vertical retract. Between
    scans the robot travels in a straight line at approach height at
    ``travel_speed_m_s``. Accelerations are neglected (they only add a
    constant per move at these speeds).

    Attributes
    ----------
    travel_speed_m_s : float
        Free-space speed between scans, m/s (default 0.05).
    scan_speed_m_s : float
        Sliding speed in contact, m/s (default 0.005, 5 mm/s; the authors'
        earlier data set slid at 3.89 mm/s). Also the speed the width
        estimate multiplies by.
    vertical_speed_m_s : float
        Speed of the guarded vertical approach and retract, m/s
        (default 0.005: slow enough to touch down without impact).
    approach_height_m : float
        Clearance above the surface at which the robot travels and from
        which it approaches, m (default 0.04; >= 0).
    dwell_s : float
        Settling pause after each touch-down before the pass starts, s
        (default 2.0; >= 0).

    Notes
    -----
    The defaults reproduce the paper's two timings. One branch scanned across
    30 mm (the finger starting ~15 mm either side of the crack): 2 x 8 s
    vertical + 2 s dwell + 2 x 6 s sliding = 30 s (paper: ~30 s per branch).
    The full raster of a 125 mm tile, 10 lines 12.5 mm apart joined in
    contact (:func:`raster_plan`, ``pattern='meander'``): 16 s vertical + 2 s
    dwell + (10 x 125 + 9 x 12.5) mm / 5 mm/s = 290.5 s, ~4.8 min (paper:
    ~5 min).

    References
    ----------
    Palermo et al., sections "Tactile Data Acquisition" (vertical approach and
    retract, scan start -> end -> start) and "Comparison Between Motion
    Planning and Complete Explorations" (~5 min full scan, ~30 s per branch).

    Examples
    --------
    >>> TimeModel().scan_duration_s(0.03)
    30.0
    >>> TimeModel(scan_speed_m_s=0.01).travel_duration_s(0.1)
    2.0
    """

    travel_speed_m_s: float = 0.05
    scan_speed_m_s: float = 0.005
    vertical_speed_m_s: float = 0.005
    approach_height_m: float = 0.04
    dwell_s: float = 2.0

    def __post_init__(self):
        for name in ("travel_speed_m_s", "scan_speed_m_s", "vertical_speed_m_s"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        for name in ("approach_height_m", "dwell_s"):
            object.__setattr__(
                self, name, check_positive(name, getattr(self, name), allow_zero=True)
            )

    @property
    def vertical_s(self) -> float:
        """Time of one vertical approach or retract, in seconds."""
        return self.approach_height_m / self.vertical_speed_m_s

    def scan_duration_s(self, length_m: float, *, return_pass: bool = True) -> float:
        """Time of one scan of ``length_m`` metres: approach, dwell, pass(es), retract.

        Parameters
        ----------
        length_m : float
            Distance from scan start to scan end, m (>= 0).
        return_pass : bool
            Whether the scan comes back end -> start (the paper's scans do).

        Returns
        -------
        float
            Duration in seconds.
        """
        length_m = check_positive("length_m", length_m, allow_zero=True)
        passes = 2.0 if return_pass else 1.0
        return 2.0 * self.vertical_s + self.dwell_s + passes * length_m / self.scan_speed_m_s

    def travel_duration_s(self, distance_m: float) -> float:
        """Time to travel ``distance_m`` metres (>= 0) at approach height, in seconds."""
        distance_m = check_positive("distance_m", distance_m, allow_zero=True)
        return distance_m / self.travel_speed_m_s


# ---------------------------------------------------------------------------
# Exploration plan
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PlannedScan:
    """One scan of an exploration plan, in pixels and in world coordinates.

    Attributes
    ----------
    node_index : int
        Position of the node in the ``nodes`` handed to
        :func:`plan_exploration`.
    node : ScanNode
        The node scanned.
    from_left : bool
        True when the scan starts at the node's left point.
    start_px, end_px : (2,) ndarray of float
        Scan start and end, (x, y) pixels. The scan runs start -> end -> start.
    start_m, end_m : (3,) ndarray of float
        The same in world coordinates, m.
    approach_m : (3,) ndarray of float
        Approach / retract point, ``approach_height_m`` above ``start_m``
        along world +z, m.
    length_m : float
        Distance start -> end (one pass), m.
    duration_s : float
        Approach, dwell, both passes and retract, s.
    """

    node_index: int
    node: ScanNode
    from_left: bool
    start_px: np.ndarray
    end_px: np.ndarray
    start_m: np.ndarray
    end_m: np.ndarray
    approach_m: np.ndarray
    length_m: float
    duration_s: float


_SCAN_LABELS = ("approach", "start", "end", "start", "retract")


@dataclass(frozen=True, eq=False)
class ExplorationPlan:
    """An ordered tactile exploration of a crack's scan nodes.

    Attributes
    ----------
    scans : tuple of PlannedScan
        Scans in execution order.
    path : PathPlan
        The order of the nodes' midpoints (``path.order``) and its length in
        pixels (``path.cost``), as the paper plans it.
    legs_px : (S - 1, 2, 2) ndarray of float
        Travel legs between consecutive scans, from one scan start to the
        next, (x, y) pixels.
    legs_m : (S - 1, 2, 3) ndarray of float
        The same legs in world coordinates, between approach points, m.
    travel_m : float
        Total travel distance between scans, m.
    scan_m : float
        Total sliding distance in contact (both passes of every scan), m.
    direction_saving_m : float
        Travel saved by choosing each scan's starting side, compared with
        always starting on the left, m (>= 0; 0 when not chosen).
    scan_s, travel_s, duration_s : float
        Time scanning (approach, dwell, passes, retract), travelling, and the
        total robot time, s. An empty plan takes 0 s.
    time_model : TimeModel
        The time model used.
    """

    scans: tuple[PlannedScan, ...]
    path: PathPlan
    legs_px: np.ndarray
    legs_m: np.ndarray
    travel_m: float
    scan_m: float
    direction_saving_m: float
    scan_s: float
    travel_s: float
    duration_s: float
    time_model: TimeModel = field(default_factory=TimeModel)

    @property
    def n_scans(self) -> int:
        """Number of scans."""
        return len(self.scans)

    @property
    def order(self) -> tuple[int, ...]:
        """Indices into the planned ``nodes``, in execution order."""
        return tuple(s.node_index for s in self.scans)

    @property
    def waypoints_m(self) -> np.ndarray:
        """(5 S, 3) robot waypoints, m: approach, start, end, start, retract per scan."""
        if not self.scans:
            return np.zeros((0, 3))
        return np.array(
            [
                p
                for s in self.scans
                for p in (s.approach_m, s.start_m, s.end_m, s.start_m, s.approach_m)
            ]
        )

    @property
    def waypoint_labels(self) -> tuple[str, ...]:
        """Label of each row of :attr:`waypoints_m`."""
        return _SCAN_LABELS * len(self.scans)


def _world_points(to_world: Callable, pts_px: np.ndarray) -> np.ndarray:
    out = to_world(pts_px.copy())
    try:
        arr = np.asarray(out, dtype=float)
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"'to_world' must return an (N, 3) array of metres, got {type(out).__name__}."
        ) from err
    if arr.shape != (len(pts_px), 3):
        raise ValueError(
            f"'to_world' must map (N, 2) pixels to (N, 3) metres; for N = {len(pts_px)} "
            f"it returned shape {arr.shape}."
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError("'to_world' returned NaN or infinite coordinates.")
    return arr


def plan_exploration(
    nodes: Sequence[ScanNode],
    *,
    to_world: Callable[[np.ndarray], np.ndarray],
    time_model: TimeModel | None = None,
    choose_direction: bool = True,
    method: str = "auto",
    rng=None,
) -> ExplorationPlan:
    """Plan the tactile exploration of a crack's scan nodes.

    The node order is the least-cost open path over the midpoints in pixels
    (:func:`plan_path`, as the paper). Each scan approaches vertically above
    its start, slides start -> end -> start across the branch and retracts;
    the robot then travels at approach height to the next scan. With
    ``choose_direction`` each scan starts from whichever side (left or right
    point) makes the total travel shortest: an exact dynamic programme over
    the two sides of each node along the chosen order, in world metres.

    Parameters
    ----------
    nodes : sequence of ScanNode
        Nodes to scan (e.g. from :func:`scan_nodes`), with distinct midpoints.
        None gives an empty plan of zero duration.
    to_world : callable
        Maps an (N, 2) array of (x, y) pixels to an (N, 3) array of world
        points in metres (the camera's pixel -> robot projection), world z
        up. It receives a copy.
    time_model : TimeModel, optional
        Speeds, approach height and dwell; default ``TimeModel()``.
    choose_direction : bool
        Choose each scan's starting side to shorten travel (beyond the
        paper); False always starts on the left point.
    method : {'auto', 'exact', 'heuristic', 'brute_force'}
        Solver for the node order, see :func:`plan_path`.
    rng : None, int or numpy.random.Generator
        Seed for the heuristic solver.

    Returns
    -------
    ExplorationPlan
        Scans, travel legs (pixels and metres), distances and durations.

    Raises
    ------
    TypeError
        If a node is not a ScanNode, ``to_world`` is not callable or
        ``time_model`` not a TimeModel.
    ValueError
        If two nodes share a midpoint, ``to_world`` returns the wrong shape or
        non-finite values, or ``method`` is invalid.

    References
    ----------
    Palermo et al., sections "Experimental Methods for Motion Planning" and
    "Tactile Data Acquisition".

    Examples
    --------
    Two vertical branches 10 px apart, 1 px = 1 mm:

    >>> def to_world(px):
    ...     return np.column_stack([px * 1e-3, np.zeros(len(px))])
    >>> a = ScanNode(0, [0.0, 0.0], [-15.0, 0.0], [15.0, 0.0], [1.0, 0.0], 15.0)
    >>> b = ScanNode(1, [40.0, 0.0], [25.0, 0.0], [55.0, 0.0], [1.0, 0.0], 15.0)
    >>> plan = plan_exploration([a, b], to_world=to_world)
    >>> plan.order, [s.from_left for s in plan.scans]
    ((0, 1), [False, True])
    >>> round(plan.travel_m, 3), round(plan.direction_saving_m, 3), round(plan.duration_s, 2)
    (0.01, 0.03, 60.2)
    >>> plan_exploration([], to_world=to_world).duration_s
    0.0
    """
    nodes = list(nodes)
    for i, node in enumerate(nodes):
        if not isinstance(node, ScanNode):
            raise TypeError(f"'nodes[{i}]' must be a ScanNode, got {type(node).__name__}.")
    if not callable(to_world):
        raise TypeError(f"'to_world' must be callable, got {type(to_world).__name__}.")
    if time_model is None:
        time_model = TimeModel()
    if not isinstance(time_model, TimeModel):
        raise TypeError(f"'time_model' must be a TimeModel, got {type(time_model).__name__}.")
    if not isinstance(choose_direction, bool | np.bool_):
        raise TypeError(
            f"'choose_direction' must be a bool, got {type(choose_direction).__name__}."
        )
    check_option("method", method, PATH_METHODS)
    gen = check_rng(rng)
    if nodes:
        _check_distinct("nodes", np.array([nd.midpoint_px for nd in nodes]))
        if method == "brute_force" and len(nodes) > BRUTE_FORCE_MAX_N:
            raise ValueError(
                f"method='brute_force' accepts at most {BRUTE_FORCE_MAX_N} nodes, "
                f"got {len(nodes)}."
            )
        if method == "exact" and len(nodes) > EXACT_MAX_N:
            raise ValueError(
                f"method='exact' accepts at most {EXACT_MAX_N} nodes, got {len(nodes)}."
            )
    return _plan_exploration(nodes, to_world, time_model, bool(choose_direction), method, gen)


def _choose_sides(approach_m: np.ndarray) -> tuple[np.ndarray, float]:
    """Exact DP over the side (0 left, 1 right) of each scan along a fixed order.

    ``approach_m`` is (S, 2, 3). Returns the sides and the travel they give.
    """
    n = len(approach_m)
    cost = np.zeros(2)
    back = np.zeros((n, 2), dtype=np.intp)
    for k in range(1, n):
        step = np.linalg.norm(approach_m[k - 1][:, None, :] - approach_m[k][None, :, :], axis=2)
        total = cost[:, None] + step  # total[s_prev, s_next]
        back[k] = np.argmin(total, axis=0)
        cost = total[back[k], [0, 1]]
    sides = np.zeros(n, dtype=np.intp)
    sides[-1] = int(np.argmin(cost))
    for k in range(n - 1, 0, -1):
        sides[k - 1] = back[k, sides[k]]
    return sides, float(cost[sides[-1]])


def _plan_exploration(
    nodes, to_world, tm: TimeModel, choose: bool, method: str, rng: np.random.Generator
) -> ExplorationPlan:
    n = len(nodes)
    if n == 0:
        return ExplorationPlan(
            scans=(),
            path=PathPlan((), 0.0, "exact"),
            legs_px=np.zeros((0, 2, 2)),
            legs_m=np.zeros((0, 2, 3)),
            travel_m=0.0,
            scan_m=0.0,
            direction_saving_m=0.0,
            scan_s=0.0,
            travel_s=0.0,
            duration_s=0.0,
            time_model=tm,
        )
    mids = np.array([nd.midpoint_px for nd in nodes])
    path = _plan_path(mids, method, rng)
    order = np.array(path.order, dtype=np.intp)
    sides_px = np.array([[nodes[i].left_px, nodes[i].right_px] for i in order])  # (S, 2, 2)
    sides_m = _world_points(to_world, sides_px.reshape(-1, 2)).reshape(n, 2, 3)
    lift = np.array([0.0, 0.0, tm.approach_height_m])
    approach = sides_m + lift

    def travel_of(sides: np.ndarray) -> float:
        pts = approach[np.arange(n), sides]
        return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()) if n > 1 else 0.0

    left_travel = travel_of(np.zeros(n, dtype=np.intp))
    if choose:
        sides, _ = _choose_sides(approach)
        travel_m = travel_of(sides)
        saving = max(0.0, left_travel - travel_m)
    else:
        sides = np.zeros(n, dtype=np.intp)
        travel_m, saving = left_travel, 0.0

    scans = []
    for k, i in enumerate(order):
        s = int(sides[k])
        start_m, end_m = sides_m[k, s], sides_m[k, 1 - s]
        length_m = float(np.linalg.norm(end_m - start_m))
        scans.append(
            PlannedScan(
                node_index=int(i),
                node=nodes[i],
                from_left=bool(s == 0),
                start_px=_frozen_array(sides_px[k, s], (2,), "start_px"),
                end_px=_frozen_array(sides_px[k, 1 - s], (2,), "end_px"),
                start_m=_frozen_array(start_m, (3,), "start_m"),
                end_m=_frozen_array(end_m, (3,), "end_m"),
                approach_m=_frozen_array(start_m + lift, (3,), "approach_m"),
                length_m=length_m,
                duration_s=tm.scan_duration_s(length_m),
            )
        )
    starts_px = np.array([sc.start_px for sc in scans])
    approach_pts = np.array([sc.approach_m for sc in scans])
    legs_px = np.stack([starts_px[:-1], starts_px[1:]], axis=1)
    legs_m = np.stack([approach_pts[:-1], approach_pts[1:]], axis=1)
    scan_s = float(sum(sc.duration_s for sc in scans))
    travel_s = tm.travel_duration_s(travel_m)
    for arr in (legs_px, legs_m):
        arr.setflags(write=False)
    return ExplorationPlan(
        scans=tuple(scans),
        path=path,
        legs_px=legs_px,
        legs_m=legs_m,
        travel_m=travel_m,
        scan_m=float(sum(2.0 * sc.length_m for sc in scans)),
        direction_saving_m=saving,
        scan_s=scan_s,
        travel_s=travel_s,
        duration_s=scan_s + travel_s,
        time_model=tm,
    )


# ---------------------------------------------------------------------------
# Raster baseline
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class RasterPlan:
    """The paper's full-surface scan: parallel lines across the tile.

    Attributes
    ----------
    lines_m : (L, 2, 3) ndarray of float
        Start and end of each line in execution order, world metres.
    pattern : str
        ``'meander'`` or ``'scans'`` (see :func:`raster_plan`).
    spacing_m : float
        Distance between neighbouring lines, m.
    scan_m : float
        Sliding distance in contact, m.
    travel_m : float
        Travel distance at approach height, m.
    duration_s : float
        Robot time, s.
    time_model : TimeModel
        The time model used.
    """

    lines_m: np.ndarray
    pattern: str
    spacing_m: float
    scan_m: float
    travel_m: float
    duration_s: float
    time_model: TimeModel

    @property
    def n_lines(self) -> int:
        """Number of lines."""
        return len(self.lines_m)

    @property
    def waypoints_m(self) -> np.ndarray:
        """(W, 3) robot waypoints in execution order, m."""
        lift = np.array([0.0, 0.0, self.time_model.approach_height_m])
        if self.pattern == "meander":
            pts = self.lines_m.reshape(-1, 3)
            return np.vstack([pts[:1] + lift, pts, pts[-1:] + lift])
        return np.array(
            [p for a, b in self.lines_m for p in (a + lift, a, b, a, a + lift)]
        ).reshape(-1, 3)


def raster_plan(
    tile_size_m: float | Sequence[float] = 0.125,
    *,
    n_lines: int = 10,
    pattern: str = "meander",
    origin_m: Sequence[float] = (0.0, 0.0, 0.0),
    time_model: TimeModel | None = None,
) -> RasterPlan:
    """The paper's baseline: scan the whole tile along parallel lines.

    The lines run along world y across the full tile, placed left to right
    along x at the centres of ``n_lines`` equal strips (12.5 mm apart on a
    125 mm tile).

    Parameters
    ----------
    tile_size_m : float or (2,) sequence of float
        Tile side, m (square), or (width along x, length along y), m.
        Default 0.125 (the paper's 125 x 125 mm tiles).
    n_lines : int
        Number of lines (>= 1; the paper: 10 points from left to right).
    pattern : {'meander', 'scans'}
        ``'meander'``: one touch-down, the lines joined in contact (up one,
        across to the next, down it, ...), one retract; ~5 min on a 125 mm
        tile with the default time model, as the paper reports.
        ``'scans'``: each line is a separate scan like a planned node
        (approach, start -> end -> start, retract), with travel between
        lines; about twice as long.
    origin_m : (3,) sequence of float
        World position of the tile's corner (x, y minimum, top surface), m.
    time_model : TimeModel, optional
        Default ``TimeModel()``.

    Returns
    -------
    RasterPlan
        Lines, distances and ``duration_s``.

    Raises
    ------
    ValueError
        If a size is not positive, ``n_lines`` < 1, ``pattern`` is unknown or
        ``origin_m`` is not 3 finite numbers.

    References
    ----------
    Palermo et al., section "Comparison Between Motion Planning and Complete
    Explorations": "10 points (from left to right) were sent to the control
    of the robot"; the full scan took ~5 min.

    Examples
    --------
    >>> plan = raster_plan()
    >>> plan.n_lines, round(plan.spacing_m, 4), plan.duration_s
    (10, 0.0125, 290.5)
    >>> round(raster_plan(pattern="scans").duration_s, 2)
    682.25
    """
    if isinstance(tile_size_m, numbers.Real):
        width = length = check_positive("tile_size_m", tile_size_m)
    else:
        size = np.asarray(tile_size_m, dtype=float)
        if size.shape != (2,):
            raise ValueError(
                f"'tile_size_m' must be a number or (width, length), got shape {size.shape}."
            )
        width = check_positive("tile_size_m[0]", float(size[0]))
        length = check_positive("tile_size_m[1]", float(size[1]))
    n_lines = check_int("n_lines", n_lines, low=1)
    check_option("pattern", pattern, RASTER_PATTERNS)
    origin = np.asarray(origin_m, dtype=float)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise ValueError(f"'origin_m' must be 3 finite numbers (x, y, z) in m, got {origin_m!r}.")
    if time_model is None:
        time_model = TimeModel()
    if not isinstance(time_model, TimeModel):
        raise TypeError(f"'time_model' must be a TimeModel, got {type(time_model).__name__}.")
    return _raster_plan(width, length, int(n_lines), pattern, origin, time_model)


def _raster_plan(width, length, n_lines, pattern, origin, tm: TimeModel) -> RasterPlan:
    spacing = width / n_lines
    x = (np.arange(n_lines) + 0.5) * spacing
    y0 = np.zeros(n_lines)
    y1 = np.full(n_lines, length)
    if pattern == "meander":
        odd = np.arange(n_lines) % 2 == 1
        y0[odd], y1[odd] = length, 0.0
    z = np.zeros(n_lines)
    lines = np.stack([np.column_stack([x, y0, z]), np.column_stack([x, y1, z])], axis=1)
    lines = lines + origin
    lines.setflags(write=False)
    if pattern == "meander":
        scan_m = n_lines * length + (n_lines - 1) * spacing
        travel_m = 0.0
        duration = 2.0 * tm.vertical_s + tm.dwell_s + scan_m / tm.scan_speed_m_s
    else:
        scan_m = 2.0 * n_lines * length
        travel_m = (n_lines - 1) * spacing
        duration = n_lines * tm.scan_duration_s(length) + tm.travel_duration_s(travel_m)
    return RasterPlan(
        lines_m=lines,
        pattern=pattern,
        spacing_m=spacing,
        scan_m=float(scan_m),
        travel_m=float(travel_m),
        duration_s=float(duration),
        time_model=tm,
    )
