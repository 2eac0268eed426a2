"""Small frozen dataclasses shared by the vision and planning stages."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Branch", "CrackGraph"]


@dataclass(frozen=True)
class Branch:
    """One edge of a crack's skeleton graph, between two graph vertices.

    Attributes
    ----------
    points_px : (N, 2) ndarray of float
        Skeleton pixels along the branch, ordered from ``start_node`` to
        ``end_node``, as (x, y) = (column, row) pixel coordinates.
    length_px : float
        Length of the branch in pixels: Euclidean polyline over the branch
        points after Douglas-Peucker simplification (1 px tolerance), so that
        the 8-connected staircase of a diagonal does not inflate it. A branch
        that ends at an end point is extended by the local half-width of the
        mask (the skeleton stops half a width short of a tip).
    orientation_rad : float
        ``atan2`` of end minus start point, folded into [0, pi): a branch has
        no direction. Measured in the pixel frame (x right, y down), so a
        positive angle turns clockwise on screen.
    midpoint_px : (2,) ndarray of float
        The point at half the branch's arc length (the paper's "middle point").
    normal : (2,) ndarray of float
        Unit vector across the branch at its midpoint (the local tangent
        turned by +90 degrees); the scan direction for touch.
    start_node, end_node : int
        Indices of the vertices the branch joins (equal for a closed ring).
    width_px : float
        Median mask width along the branch, from the distance transform on
        the skeleton (within about half a pixel), NaN when unknown.
    """

    points_px: np.ndarray
    length_px: float
    orientation_rad: float
    midpoint_px: np.ndarray
    normal: np.ndarray
    start_node: int
    end_node: int
    width_px: float = float("nan")

    @property
    def tangent(self) -> np.ndarray:
        """Unit vector along the branch at its midpoint."""
        return np.array([self.normal[1], -self.normal[0]])


@dataclass(frozen=True)
class CrackGraph:
    """A crack turned into a graph: mask, skeleton, branches and vertices.

    An empty graph (no branch) means "no crack found"; it is a result, not
    an error.

    Attributes
    ----------
    mask : (M, N) ndarray of bool
        Crack pixels.
    skeleton : (M, N) ndarray of bool
        One-pixel-wide skeleton of ``mask`` after pruning.
    branches : tuple of Branch
        Edges of the skeleton graph.
    nodes_px : (V, 2) ndarray of float
        Graph vertices (end and branch points) in (x, y) pixels.
    node_degree : (V,) ndarray of int
        Degree of each vertex (a self-loop counts twice).
    method : str
        Segmentation method that produced the mask.
    stages : dict of str to ndarray
        Intermediate images of the processing chain, for figures.
    """

    mask: np.ndarray
    skeleton: np.ndarray
    branches: tuple[Branch, ...]
    nodes_px: np.ndarray
    node_degree: np.ndarray
    method: str = "paper"
    stages: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_branches(self) -> int:
        """Number of branches (edges)."""
        return len(self.branches)

    @property
    def is_empty(self) -> bool:
        """True when no crack was found."""
        return len(self.branches) == 0

    @property
    def endpoints_px(self) -> np.ndarray:
        """(K, 2) vertices of degree 1, in (x, y) pixels."""
        return self.nodes_px[self.node_degree == 1].reshape(-1, 2)

    @property
    def junctions_px(self) -> np.ndarray:
        """(J, 2) vertices of degree >= 3 (branching points), in (x, y) pixels."""
        return self.nodes_px[self.node_degree >= 3].reshape(-1, 2)

    @property
    def midpoints_px(self) -> np.ndarray:
        """(B, 2) branch midpoints, in (x, y) pixels."""
        if not self.branches:
            return np.zeros((0, 2))
        return np.array([b.midpoint_px for b in self.branches], dtype=float)

    def midpoint_graph(self):
        """Fully connected graph of branch midpoints with Euclidean weights.

        The paper's reduced graph (its figure of processing stages, panel h).

        Returns
        -------
        networkx.Graph
            Node ``i`` is branch ``i`` with attribute ``pos`` (x, y); every pair
            of nodes is joined by an edge whose ``weight`` is their distance in px.
        """
        import networkx as nx

        g = nx.Graph()
        mids = self.midpoints_px
        for i, p in enumerate(mids):
            g.add_node(i, pos=tuple(p))
        for i in range(len(mids)):
            for j in range(i + 1, len(mids)):
                g.add_edge(i, j, weight=float(np.hypot(*(mids[i] - mids[j]))))
        return g
