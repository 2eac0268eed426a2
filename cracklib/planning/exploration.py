"""The exploration plan: the scans in path order, in world coordinates.

Approach, scan and retract moves of every node and their times.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from cracklib.check import check_option, check_rng
from cracklib.planning.nodes import ScanNode, _frozen_array
from cracklib.planning.route import (
    BRUTE_FORCE_MAX_N,
    EXACT_MAX_N,
    PATH_METHODS,
    PathPlan,
    _check_distinct,
    _plan_path,
)
from cracklib.planning.timing import TimeModel

__all__ = ["PlannedScan", "ExplorationPlan", "plan_exploration"]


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
