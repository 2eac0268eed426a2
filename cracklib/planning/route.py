"""The least-cost visiting order of the scan nodes (the paper's "shortest path").

An open path (no return) from any start: exact Held-Karp up to
``EXACT_MAX_N`` nodes, brute force for tiny cases, a seeded 2-opt / Or-opt
heuristic with kicks beyond; :func:`mst_length` gives a lower bound.
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cracklib.check import check_option, check_points, check_positive, check_rng

__all__ = [
    "EXACT_MAX_N",
    "AUTO_EXACT_MAX_N",
    "BRUTE_FORCE_MAX_N",
    "PATH_METHODS",
    "PathPlan",
    "plan_path",
    "time_planners",
    "mst_length",
]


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


_EPS = 1e-12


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
