"""Ground truth as a skeleton would see it: the true crack graph, and what a scan crosses.

A tile's crack is defined as drawn branches (:class:`~emulator.surfaces.CrackBranchGeometry`):
a trunk and its continuation, side branches that leave a host at one of its
points. A skeleton sees something else: its vertices are the ends and the
junctions (points where three or more arms meet), so a side branch splits its
host in two, and a trunk meeting its continuation at a point with only two arms
is one branch. :func:`truth_graph` turns the drawn branches into that graph;
:func:`scan_crossings` says what a scan's line crosses (a groove, paint, a
covered groove), from the geometry only.

An edge's length as a groove (:meth:`TruthGraph.extent_m`) runs on beyond
each free tip by the groove's half width there (the cut's rounded end): the
length the physical protocol compares a branch with.

Each edge keeps its kind: ``'groove'`` (cut into the print), ``'painted'``
(paint only, no groove) or ``'covered'`` (a groove under screws or a textile:
the camera sees it partly, the finger still feels a groove). A scan's label is
``crack`` when its line crosses a groove (covered or not), whatever else lies
on the surface: a board that carries a groove and a painted stroke labels a
scan over the paint ``no_crack``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

__all__ = [
    "BRANCH_KINDS",
    "GROOVE_BRANCH_KINDS",
    "TrueEdge",
    "TruthGraph",
    "scan_crossings",
    "truth_graph",
]

#: What a true branch is: a groove, paint only, or a groove under a cover.
BRANCH_KINDS = ("groove", "painted", "covered")
#: Branch kinds the finger feels as a crack (the positive class for touch).
GROOVE_BRANCH_KINDS = ("groove", "covered")


@dataclass(frozen=True, eq=False)
class TrueEdge:
    """One edge of the true crack graph, between two vertices.

    Attributes
    ----------
    points_m : (N, 2) ndarray of float
        Centre line in the tile frame (u, v), m, from ``start_vertex`` to ``end_vertex``.
    widths_m : (N - 1,) ndarray of float
        Width of each segment, m (an edge merged from two drawn branches
        carries both widths).
    kind : str
        One of :data:`BRANCH_KINDS`.
    crack : int
        Index of the connected component (the crack) the edge belongs to.
    start_vertex, end_vertex : int
        Vertex indices (equal for a closed ring).
    """

    points_m: np.ndarray
    widths_m: np.ndarray
    kind: str
    crack: int
    start_vertex: int
    end_vertex: int

    @property
    def length_m(self) -> float:
        """Euclidean polyline length, m."""
        return float(np.sum(np.hypot(*np.diff(self.points_m, axis=0).T)))

    @property
    def orientation_rad(self) -> float:
        """``atan2`` of end minus start, folded into [0, pi)."""
        d = self.points_m[-1] - self.points_m[0]
        a = float(np.mod(np.arctan2(d[1], d[0]), np.pi))
        return 0.0 if np.isclose(a, np.pi) else a

    @property
    def is_groove(self) -> bool:
        """Whether the finger feels this edge as a crack."""
        return self.kind in GROOVE_BRANCH_KINDS


@dataclass(frozen=True, eq=False)
class TruthGraph:
    """The true crack graph of a surface.

    Attributes
    ----------
    edges : tuple of TrueEdge
    vertices_m : (V, 2) ndarray of float
        Vertex positions (ends and junctions), tile frame, m.
    degree : (V,) ndarray of int
        Number of edge ends at each vertex.
    """

    edges: tuple
    vertices_m: np.ndarray
    degree: np.ndarray

    @property
    def n_cracks(self) -> int:
        """Number of connected components."""
        return len({e.crack for e in self.edges})

    def crack_edges(self, crack: int) -> list[int]:
        """Indices of the edges of one crack."""
        return [i for i, e in enumerate(self.edges) if e.crack == crack]

    def extent_m(self, i: int) -> float:
        """The length of edge ``i`` as a groove: its centre line, plus half its width at free ends.

        A groove is cut as every point within half its width of the centre line
        (:func:`emulator.surfaces.groove_height`), so it runs on beyond each free
        tip (a vertex of degree 1) by a rounded end of half its width there; at a
        junction the edge ends at the junction's centre, where its neighbours
        take over. This is the length a crack's tip-to-tip extent has, and what
        a skeleton with end caps measures (:func:`cracklib.vision.analyse`: a
        branch that ends at a tip is extended by the local half-width).

        Examples
        --------
        >>> from emulator.surfaces import CrackBranchGeometry
        >>> g = truth_graph([CrackBranchGeometry(np.array([[0.0, 0.0], [0.02, 0.0]]), 0.004)])
        >>> round(g.edges[0].length_m * 1e3, 1), round(g.extent_m(0) * 1e3, 1)
        (20.0, 24.0)
        """
        e = self.edges[i]
        out = e.length_m
        if e.start_vertex == e.end_vertex:
            return out  # a closed ring has no free end
        for v, w in ((e.start_vertex, e.widths_m[0]), (e.end_vertex, e.widths_m[-1])):
            if self.degree[v] == 1:
                out += 0.5 * float(w)
        return float(out)

    def n_branches(self, crack: int, *, grooves_only: bool = True) -> int:
        """Number of edges of one crack (by default only those the finger feels)."""
        return sum(
            1 for i in self.crack_edges(crack) if self.edges[i].is_groove or not grooves_only
        )


def _cut_points(pts: np.ndarray, others: list[np.ndarray], tol_m: float) -> list[int]:
    """Interior vertex indices of ``pts`` where another polyline's end lies."""
    cuts = set()
    for other in others:
        for end in (other[0], other[-1]):
            d = np.hypot(*(pts - end).T)
            i = int(np.argmin(d))
            if d[i] <= tol_m and 0 < i < len(pts) - 1:
                cuts.add(i)
    return sorted(cuts)


def _arms(pieces, ends, v):
    return [(k, s) for k, e in enumerate(ends) if pieces[k] is not None
            for s in (0, 1) if e[s] == v]  # fmt: skip


def _merge_through_two_arms(pieces, ends, n_vertices) -> None:
    """Join, in place, the two pieces of one kind that meet at a vertex with two arms."""
    merged = True
    while merged:
        merged = False
        for v in range(n_vertices):
            at = _arms(pieces, ends, v)
            if len(at) != 2 or at[0][0] == at[1][0]:
                continue
            (a, sa), (b, sb) = at
            if pieces[a][2] != pieces[b][2]:
                continue
            pa, wa, _ = pieces[a]
            pb, wb, _ = pieces[b]
            if sa == 0:  # orient a to end at v
                pa, wa, ends[a] = pa[::-1], wa[::-1], ends[a][::-1]
            if sb == 1:  # orient b to start at v
                pb, wb, ends[b] = pb[::-1], wb[::-1], ends[b][::-1]
            pieces[a] = [np.vstack([pa, pb[1:]]), np.concatenate([wa, wb]), pieces[a][2]]
            ends[a] = [ends[a][0], ends[b][1]]
            pieces[b] = None
            merged = True


def _drop_spur(pieces, ends, n_vertices) -> bool:
    """Remove one spur that is a bulge of its host's groove, not a branch; True if one was.

    A terminal piece at a junction makes a lobe beyond the widest other arm's
    rim: its centre line's stick-out (its length minus half the host's width)
    plus its rounded end (half its own width). A lobe at least as long as it
    is wide is a branch; a shorter one is a bulge of the host's rim, and a
    skeleton pruned at its own scale does not keep it. (Measured with the
    vision on the camera's render of T-shaped grooves of 4 and 6 mm at 12 yaws:
    a centre-line stick-out of 0.75 widths is a branch in 24 of 24 views, of
    0.5 in 17, of 0.25 in 9, of none in 2; the earlier rule, a stick-out of a
    whole width, dropped a 5 mm stick-out of a 5.6 mm branch on crack-complex-3
    that every view of the online run saw. At 2 mm the vision's fixed pruning
    length hides stick-outs up to 1.25 widths: the camera's limit, not the
    crack's.)
    """
    degree = np.zeros(n_vertices, int)
    for k, e in enumerate(ends):
        if pieces[k] is not None:
            degree[e[0]] += 1
            degree[e[1]] += 1
    for k, (pts, widths, _) in ((k, p) for k, p in enumerate(pieces) if p is not None):
        for s, other in ((0, 1), (1, 0)):
            tip, root = ends[k][other], ends[k][s]
            if degree[tip] != 1 or degree[root] < 3:
                continue
            host_w = max(
                float(pieces[j][1][0 if sj == 0 else -1])
                for j, sj in _arms(pieces, ends, root) if j != k
            )  # fmt: skip
            length = float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))
            width = float(np.max(widths))
            if (length - host_w / 2) + width / 2 < width:  # a lobe shorter than it is wide
                pieces[k] = None
                return True
    return False


def truth_graph(branches, *, tol_m: float = 1e-6) -> TruthGraph:
    """The skeleton-like graph of drawn crack branches.

    Parameters
    ----------
    branches : sequence of CrackBranchGeometry
        Drawn branches (with ``kind``); a branch whose end lies on another's
        interior point splits that one there.
    tol_m : float
        Distance under which two points are one vertex, m.

    Returns
    -------
    TruthGraph
        Edges between ends and junctions; two edges meeting at a vertex with
        only two arms (and of one kind) are merged into one; a spur whose lobe
        beyond its host's rim (centre-line stick-out plus its rounded end) is
        shorter than its own width is dropped (a bulge of the rim, not a
        branch: a skeleton cannot see it).

    Examples
    --------
    A trunk, its continuation and a side branch leaving the trunk's middle:
    the skeleton sees three arms at the side branch's root and one straight
    line through the 2-arm point.

    >>> from emulator.surfaces import CrackBranchGeometry
    >>> trunk = CrackBranchGeometry(np.array([[0.0, 0.0], [0.01, 0.0], [0.02, 0.0]]), 0.003)
    >>> cont = CrackBranchGeometry(np.array([[0.02, 0.0], [0.04, 0.0]]), 0.002)
    >>> side = CrackBranchGeometry(np.array([[0.01, 0.0], [0.01, 0.02]]), 0.002)
    >>> g = truth_graph([trunk, cont, side])
    >>> sorted(round(e.length_m * 1000, 1) for e in g.edges)
    [10.0, 20.0, 30.0]
    >>> sorted(int(d) for d in g.degree)
    [1, 1, 1, 3]
    """
    polys = [
        (np.asarray(b.points_m, float), float(b.width_m), str(getattr(b, "kind", "groove")))
        for b in branches
    ]
    for i, (pts, _, kind) in enumerate(polys):
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
            raise ValueError(f"'branches[{i}]' must have (N >= 2, 2) points, got {pts.shape}.")
        if kind not in BRANCH_KINDS:
            raise ValueError(f"'branches[{i}]' has kind {kind!r}; allowed: {BRANCH_KINDS}.")
    # 1. Split each polyline where another one starts or ends on it.
    pieces = []  # (points, segment widths, kind)
    for i, (pts, w, kind) in enumerate(polys):
        others = [p for j, (p, _, _) in enumerate(polys) if j != i]
        bounds = [0, *_cut_points(pts, others, tol_m), len(pts) - 1]
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            pieces.append([pts[a : b + 1].copy(), np.full(b - a, w), kind])
    # 2. Vertices: the pieces' ends, clustered within tol_m.
    vertices: list[np.ndarray] = []

    def vertex_of(p):
        for k, v in enumerate(vertices):
            if np.hypot(*(p - v)) <= tol_m:
                return k
        vertices.append(p.copy())
        return len(vertices) - 1

    ends = [[vertex_of(p[0]), vertex_of(p[-1])] for p, _, _ in pieces]
    # 3. Merge pieces through 2-arm vertices (the skeleton cannot split there), and
    # drop spurs that are bulges of their host's rim (no skeleton sees them).
    _merge_through_two_arms(pieces, ends, len(vertices))
    while _drop_spur(pieces, ends, len(vertices)):
        _merge_through_two_arms(pieces, ends, len(vertices))
    keep = [k for k, p in enumerate(pieces) if p is not None]
    # 4. Cracks: connected components over the vertices (union-find).
    parent = list(range(len(vertices)))

    def root(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for k in keep:
        parent[root(ends[k][0])] = root(ends[k][1])
    crack_of = {}
    edges = []
    for k in keep:
        r = root(ends[k][0])
        crack_of.setdefault(r, len(crack_of))
        pts, widths, kind = pieces[k]
        edges.append(TrueEdge(pts, widths, kind, crack_of[r], ends[k][0], ends[k][1]))
    used = sorted({v for e in edges for v in (e.start_vertex, e.end_vertex)})
    index = {v: i for i, v in enumerate(used)}
    edges = [replace(e, start_vertex=index[e.start_vertex], end_vertex=index[e.end_vertex])
             for e in edges]  # fmt: skip
    degree = np.zeros(len(used), int)
    for e in edges:
        degree[e.start_vertex] += 1
        degree[e.end_vertex] += 1
    return TruthGraph(tuple(edges), np.array([vertices[v] for v in used]).reshape(-1, 2), degree)


def _point_segment_distance(s: np.ndarray, p: np.ndarray, q: np.ndarray):
    """Distances (n, m) from points ``s`` (n, 2) to segments p[j]-q[j] (m, 2)."""
    d = q - p
    len2 = np.einsum("ij,ij->i", d, d)
    rel = s[:, None, :] - p[None, :, :]
    t = np.einsum("nmj,mj->nm", rel, d) / np.where(len2 > 0, len2, 1.0)
    t = np.clip(np.where(len2 > 0, t, 0.0), 0.0, 1.0)
    foot = p[None, :, :] + t[..., None] * d[None, :, :]
    return np.hypot(*(s[:, None, :] - foot).transpose(2, 0, 1))


def scan_crossings(graph: TruthGraph, start_uv_m, end_uv_m, *, step_m: float = 1e-4) -> list:
    """What a scan's straight line crosses, from the true graph's geometry.

    Parameters
    ----------
    graph : TruthGraph
        The surface's true crack graph.
    start_uv_m, end_uv_m : (2,) array_like of float
        The scan's ends, tile frame, m.
    step_m : float
        Sampling step along the line, m.

    Returns
    -------
    list of dict
        One per crossing (a run of the line inside a branch's width), sorted
        along the line: ``edge`` (index), ``kind``, ``crack``, ``s_m`` (distance
        from the start to the crossing's middle), ``width_m`` (the crossed
        segment's width) and ``angle_rad`` (between the scan direction and
        the branch's normal there: 0 for a perpendicular crossing).

    Examples
    --------
    >>> from emulator.surfaces import CrackBranchGeometry
    >>> g = truth_graph([CrackBranchGeometry(np.array([[0.03, 0.0], [0.03, 0.06]]), 0.004)])
    >>> c = scan_crossings(g, [0.015, 0.03], [0.045, 0.03])
    >>> len(c), round(c[0]["s_m"] * 1000, 1), c[0]["width_m"], round(c[0]["angle_rad"], 6)
    (1, 15.0, 0.004, 0.0)
    """
    a, b = np.asarray(start_uv_m, float), np.asarray(end_uv_m, float)
    length = float(np.hypot(*(b - a)))
    if length == 0:
        raise ValueError("'start_uv_m' and 'end_uv_m' are the same point: a scan needs a length.")
    direction = (b - a) / length
    s = np.linspace(0.0, length, max(2, int(np.ceil(length / step_m)) + 1))
    line = a + s[:, None] * direction
    out = []
    for k, e in enumerate(graph.edges):
        p, q = e.points_m[:-1], e.points_m[1:]
        dist = _point_segment_distance(line, p, q)
        nearest = np.argmin(dist, axis=1)
        inside = dist[np.arange(len(s)), nearest] <= e.widths_m[nearest] / 2
        if not inside.any():
            continue
        edges_ = np.flatnonzero(np.diff(np.concatenate([[0], inside.astype(int), [0]])))
        for lo, hi in zip(edges_[::2], edges_[1::2], strict=True):
            mid = (lo + hi - 1) // 2
            j = int(nearest[mid])
            tangent = q[j] - p[j]
            tangent = tangent / max(float(np.hypot(*tangent)), 1e-12)
            along = abs(float(direction @ tangent))
            out.append({"edge": k, "kind": e.kind, "crack": int(e.crack),
                        "s_m": float(0.5 * (s[lo] + s[hi - 1])),
                        "width_m": float(e.widths_m[j]),
                        "angle_rad": float(np.arcsin(min(1.0, along)))})  # fmt: skip
    return sorted(out, key=lambda c: c["s_m"])
