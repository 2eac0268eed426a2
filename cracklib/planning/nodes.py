"""Scan nodes: one scan line across each branch of a crack graph, at its midpoint.

The paper's exploration plan starts from the branch midpoints of the skeleton
graph; each node is scanned along the branch's normal, ``offset_px`` on either
side of the crack.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cracklib.check import check_points, check_positive
from cracklib.types import Branch, CrackGraph

__all__ = [
    "DEFAULT_OFFSET_PX",
    "SCAN_OFFSET_M",
    "ScanNode",
    "scan_nodes",
    "midpoint_normal",
    "scan_line",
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

    >>> from cracklib.types import Branch, CrackGraph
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
