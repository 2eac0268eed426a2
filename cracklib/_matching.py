"""One-to-one matching of measured crack branches to true crack branches.

Vision returns a crack as a set of branches (polylines); the ground truth is
another set of polylines in the same frame. To score per-branch quantities
(length, orientation, width) each measured branch must be compared with *the*
true branch it traces, and each true branch may be claimed at most once.

Why one-to-one, and why by coverage
-----------------------------------
Matching every measured branch to its *nearest* true branch (by midpoint, or
by the branch a scan line first meets) goes wrong exactly where it matters:
where a scan line crosses two grooves (near a junction, or two close parallel
branches) the nearest branch is picked arbitrarily, two measured branches can
claim the same true branch, and a vision branch is then compared with a whole
different true branch, so its length and orientation errors are meaningless.

Here a pair is scored by how much of each branch lies along the other
(:func:`match_branches`, *coverage*), and the pairs are a one-to-one
assignment (Hungarian algorithm, :func:`scipy.optimize.linear_sum_assignment`)
that maximises the summed score. Branches that touch only at a junction share
about ``tol_m`` of length, far below ``min_coverage``, and are never paired.

Where vision's topology differs from the truth (one true branch seen as two
pieces, two true branches seen as one), no one-to-one pairing can be right.
Those cases are not hidden inside the pairs: they are reported as *splits*
and *merges*, together with unmatched (false or missed) branches, and counted
by :attr:`BranchMatch.n_topology_errors`. :meth:`BranchMatch.groups` gives the
groups of branches that trace each other, so that a caller can compare the
summed lengths of a split or merged group instead.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cracklib.check import check_points, check_positive

__all__ = ["BranchMatch", "match_branches"]

#: Two distances closer than this, m, are a tie: a sample equally near two
#: branches (within rounding) counts for both.
_TIE_M = 1e-9
#: Weight of the mean-distance tie-break in the assignment cost. The cost of a
#: pair is ``-score + _TIE_WEIGHT * mean_distance / tol_m`` with the mean
#: distance clipped at ``tol_m``; one sample of a 20,000-sample branch moves the
#: score by 5e-5, far more than this term, so it only orders exact ties.
_TIE_WEIGHT = 1e-6
#: Nearest segment pieces looked at per sample before a full-radius search.
_K = 8


@dataclass(frozen=True, eq=False)
class BranchMatch:
    """Result of :func:`match_branches`: pairs, coverages and topology errors.

    Indices are positions in the ``measured`` and ``true`` sequences given to
    :func:`match_branches`. All tuples are sorted by their first index.

    Attributes
    ----------
    pairs : tuple of (int, int)
        ``(i_measured, j_true)``: the one-to-one assignment. Only pairs whose
        edge is substantial (see ``substantial``) and whose score is > 0 are
        kept, so a branch may stay without a pair.
    coverage : (n_measured, n_true) ndarray of float
        The symmetric score of each pair, in [0, 1]:
        ``min(coverage_measured, coverage_true)``, the covered fraction of the
        *less* covered of the two branches. The assignment maximises its sum.
    splits : tuple of (int, tuple of int)
        ``(j_true, (i1, i2, ...))``: a true branch along which two or more
        measured branches each lie over at least ``min_coverage`` of their own
        length, and which they cover together over at least ``min_coverage``
        of its length.
    merges : tuple of (int, tuple of int)
        ``(i_measured, (j1, j2, ...))``: a measured branch along which two or
        more true branches each lie over at least ``min_coverage`` of their own
        length, and which they cover together over at least ``min_coverage``
        of its length.
    unmatched_measured : tuple of int
        Measured branches in no pair, no split and no merge: false branches
        (no true branch nearby), or a scrap of a branch that another measured
        branch already traces.
    unmatched_true : tuple of int
        True branches in no pair, no split and no merge: missed branches.
    coverage_measured : (n_measured, n_true) ndarray of float
        Fraction of measured branch ``i``'s arc length that lies within
        ``tol_m`` of true branch ``j`` and no farther from ``j`` than from any
        other true branch (a precision).
    coverage_true : (n_measured, n_true) ndarray of float
        Fraction of true branch ``j``'s arc length that lies within ``tol_m``
        of measured branch ``i`` and no farther from ``i`` than from any other
        measured branch (a recall).
    substantial : (n_measured, n_true) ndarray of bool
        ``max(coverage_measured, coverage_true) >= min_coverage``: one of the
        two branches (in effect the shorter) lies along the other over at
        least ``min_coverage`` of its own length. The edges of
        :meth:`groups`.
    """

    pairs: tuple
    coverage: np.ndarray
    splits: tuple
    merges: tuple
    unmatched_measured: tuple
    unmatched_true: tuple
    coverage_measured: np.ndarray
    coverage_true: np.ndarray
    substantial: np.ndarray

    @property
    def n_topology_errors(self) -> int:
        """Number of topology errors: extra, merged, false and missed branches.

        A split into ``k`` measured branches counts ``k - 1`` (the extra
        pieces), a merge of ``k`` true branches counts ``k - 1`` (the branches
        vision lost by joining them), and every unmatched branch on either
        side counts 1. Each branch is in a pair, a split or merge, or the
        unmatched lists, so no branch is left out of the count; a branch seen
        over only part of its length is a length error, not a topology error.
        """
        n_split = sum(len(members) - 1 for _, members in self.splits)
        n_merge = sum(len(members) - 1 for _, members in self.merges)
        return n_split + n_merge + len(self.unmatched_measured) + len(self.unmatched_true)

    def groups(self) -> tuple:
        """Connected components of the substantial-coverage bipartite graph.

        Returns
        -------
        tuple of (tuple of int, tuple of int)
            ``((measured indices), (true indices))`` per component, indices
            sorted. A one-to-one match is ``((i,), (j,))``, a split
            ``((i1, i2), (j,))``, a merge ``((i,), (j1, j2))``; a false branch
            is ``((i,), ())`` and a missed one ``((), (j,))``. Components
            holding a true branch come first, ordered by their smallest true
            index, then the measured-only ones by measured index.
        """
        edges = np.asarray(self.substantial, dtype=bool)
        n_m, n_t = edges.shape
        seen_m = np.zeros(n_m, bool)
        seen_t = np.zeros(n_t, bool)
        found = []
        starts = [(1, j) for j in range(n_t)] + [(0, i) for i in range(n_m)]
        for side, k in starts:
            if (seen_t if side else seen_m)[k]:
                continue
            members_m, members_t, stack = [], [], [(side, k)]
            (seen_t if side else seen_m)[k] = True
            while stack:
                s, idx = stack.pop()
                if s:
                    members_t.append(idx)
                    nxt = np.flatnonzero(edges[:, idx] & ~seen_m)
                    seen_m[nxt] = True
                    stack.extend((0, int(i)) for i in nxt)
                else:
                    members_m.append(idx)
                    nxt = np.flatnonzero(edges[idx] & ~seen_t)
                    seen_t[nxt] = True
                    stack.extend((1, int(j)) for j in nxt)
            found.append((tuple(sorted(members_m)), tuple(sorted(members_t))))
        return tuple(found)


def match_branches(
    measured,
    true,
    *,
    tol_m: float = 2e-3,
    min_coverage: float = 0.5,
    step_m: float = 0.5e-3,
) -> BranchMatch:
    """Match measured crack branches one-to-one to true branches by coverage.

    Parameters
    ----------
    measured : sequence of (N, 2) array_like of float
        Branches found by vision, each a polyline of N >= 2 points in metres.
        May be empty.
    true : sequence of (N, 2) array_like of float
        Ground-truth branches in the same frame, metres. May be empty.
    tol_m : float
        Distance, m, within which a point of one branch counts as lying along
        another (point-to-segment distance to the polyline).
    min_coverage : float
        Fraction in (0, 1] of a branch's own length that must lie along
        another for the two to be linked (a substantial edge) and for
        splits and merges.
    step_m : float
        Sampling step, m: each branch of length L is cut into
        ``ceil(L / step_m)`` equal pieces and a piece counts as covered when
        its midpoint does, so coverages are fractions of arc length resolved
        to ``step_m``.

    Returns
    -------
    BranchMatch
        Pairs, score and coverage matrices, splits, merges and unmatched
        branches; see :class:`BranchMatch`.

    Raises
    ------
    ValueError
        If a branch has fewer than 2 points, zero length, or NaN/infinite
        coordinates (the message names ``measured[i]`` or ``true[j]``), or if
        ``tol_m``, ``step_m`` or ``min_coverage`` is out of range.
    TypeError
        If ``measured`` or ``true`` is a single (N, 2) array instead of a
        sequence of them.

    Notes
    -----
    Coverage of branch A by branch B, from A's side: A is sampled as above;
    a sample counts for B when its distance to B is <= ``tol_m`` *and* B is
    the nearest branch of B's set to it (ties within 1 nm count for every tied
    branch). The second condition makes the coverage exclusive, so that two
    parallel branches closer than ``tol_m`` do not both claim a branch lying
    on one of them, and the arms of a Y do not claim each other near the
    junction. ``coverage_measured[i, j]`` is measured branch i's fraction
    covered by true branch j, ``coverage_true[i, j]`` true branch j's fraction
    covered by measured branch i, and the score is their minimum.

    A branch touching another only at a junction (a shared end point, an end
    point on the other's side, a ring's closing point) is within ``tol_m`` of
    it over about ``tol_m / sin(angle)`` of its length only, so for branches
    longer than a few ``tol_m`` neither coverage comes near ``min_coverage``.

    The assignment maximises the summed score over substantial edges only
    (others score zero and are dropped if assigned); exact ties are broken by
    the smaller mean distance between the two branches.

    Distances are exact point-to-segment distances. Candidates are found with
    a k-d tree on the midpoints of segment pieces no longer than ``step_m``,
    so the cost grows with the number of samples near each branch, not with
    the product of the two sets' sizes.

    Examples
    --------
    One true branch 60 mm long, seen as two pieces (40 mm and 20 mm), and a false
    branch 50 mm away:

    >>> true = [[[0.0, 0.0], [0.06, 0.0]]]
    >>> measured = [[[0.0, 0.0005], [0.04, 0.0005]], [[0.04, 0.0], [0.06, 0.0]],
    ...             [[0.0, 0.05], [0.03, 0.05]]]
    >>> m = match_branches(measured, true)
    >>> m.pairs, m.splits, m.unmatched_measured
    (((0, 0),), ((0, (0, 1)),), (2,))
    >>> m.n_topology_errors
    2
    >>> m.groups()
    (((0, 1), (0,)), ((2,), ()))
    >>> round(float(m.coverage_true[0, 0]), 2), round(float(m.coverage_measured[0, 0]), 2)
    (0.66, 1.0)
    """
    tol_m = check_positive("tol_m", tol_m)
    step_m = check_positive("step_m", step_m)
    min_coverage = check_positive("min_coverage", min_coverage)
    if min_coverage > 1:
        raise ValueError(f"'min_coverage' must be in (0, 1], got {min_coverage!r}.")
    measured = _check_branches("measured", measured)
    true = _check_branches("true", true)
    return _match_branches(measured, true, tol_m=tol_m, min_coverage=min_coverage, step_m=step_m)


def _check_branches(name: str, branches) -> list[np.ndarray]:
    """Validate a sequence of polylines; return them as float arrays without repeats."""
    if isinstance(branches, np.ndarray) and branches.ndim == 2:
        raise TypeError(
            f"{name!r} must be a sequence of (N, 2) polylines, got a single array of "
            f"shape {branches.shape}; wrap one branch in a list."
        )
    if not isinstance(branches, Sequence | np.ndarray):
        raise TypeError(
            f"{name!r} must be a sequence of (N, 2) polylines, got {type(branches).__name__}."
        )
    out = []
    for k, branch in enumerate(branches):
        label = f"{name}[{k}]"
        pts = check_points(label, branch)
        if len(pts) < 2:
            raise ValueError(f"{label!r} must hold at least 2 points, got {len(pts)}.")
        seg = np.hypot(*np.diff(pts, axis=0).T)
        if not np.any(seg > 0):
            raise ValueError(f"{label!r} has zero length: all its points coincide.")
        out.append(pts[np.r_[True, seg > 0]])  # drop repeated points
    return out


def _segments(branches: list[np.ndarray]):
    """All segments of all branches, concatenated.

    Returns starts (G, 2), vectors (G, 2) (end minus start), lengths (G,) and
    the branch index (G,) of each segment. Branches have no zero-length
    segment (:func:`_check_branches` drops repeated points).
    """
    if not branches:
        return np.empty((0, 2)), np.empty((0, 2)), np.empty(0), np.empty(0, int)
    starts = np.concatenate([b[:-1] for b in branches])
    vecs = np.concatenate([np.diff(b, axis=0) for b in branches])
    branch = np.repeat(np.arange(len(branches)), [len(b) - 1 for b in branches])
    return starts, vecs, np.hypot(*vecs.T), branch


def _samples(segments, n_branches: int, step_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Midpoints of ``ceil(L / step_m)`` equal arc-length pieces of every branch.

    Returns the (S, 2) samples and the (n_branches + 1,) offsets of each
    branch's block.
    """
    starts, vecs, lengths, branch = segments
    length_b = np.bincount(branch, weights=lengths, minlength=n_branches)
    n_b = np.maximum(1, np.ceil(length_b / step_m - 1e-9).astype(int))
    offsets = np.r_[0, np.cumsum(n_b)]
    if n_branches == 0:
        return np.empty((0, 2)), offsets
    b = np.repeat(np.arange(n_branches), n_b)
    k = np.arange(offsets[-1]) - offsets[b]
    seg_end = np.cumsum(lengths)  # arc length over all branches end to end
    first_seg = np.searchsorted(branch, np.arange(n_branches))
    last_seg = np.r_[first_seg[1:], len(branch)] - 1
    branch_start = seg_end[first_seg] - lengths[first_seg]
    at = branch_start[b] + (k + 0.5) * (length_b[b] / n_b[b])
    seg = np.clip(np.searchsorted(seg_end, at, side="right"), first_seg[b], last_seg[b])
    t = np.clip((at - (seg_end[seg] - lengths[seg])) / lengths[seg], 0.0, 1.0)
    return starts[seg] + t[:, None] * vecs[seg], offsets


def _pieces(segments, step_m: float):
    """Every segment cut into pieces no longer than ``step_m``.

    Returns piece starts (P, 2), vectors (P, 2) (end minus start) and the
    branch index of each piece.
    """
    starts, vecs, lengths, branch = segments
    k = np.maximum(1, np.ceil(lengths / step_m - 1e-9).astype(int))
    seg = np.repeat(np.arange(len(k)), k)
    idx = np.arange(len(seg)) - np.repeat(np.cumsum(k) - k, k)  # piece within its segment
    frac = 1.0 / k[seg]
    return starts[seg] + (idx * frac)[:, None] * vecs[seg], vecs[seg] * frac[:, None], branch[seg]


def _ownership(samples: np.ndarray, segments, n_branches: int, *, tol_m, step_m):
    """Which branches each sample counts for, and its distance to them.

    Returns the (S,) distance from each sample to the nearest branch (inf
    beyond ``tol_m``) and the (S, n_branches) bool array of the branches
    within ``tol_m`` and within ``_TIE_M`` of that nearest distance.

    Every point of a piece lies within ``h`` (its half length) of its
    midpoint, so a piece at exact distance ``d`` has its midpoint within
    ``d + h``, and one whose midpoint is farther than ``u + h_max`` from the
    sample is farther than any piece at exact distance ``u``. Hence only the
    pieces whose midpoints lie within ``min(u, tol_m) + h_max``, ``u`` the
    exact distance to some piece, can decide a sample: the ``_K`` nearest
    midpoints usually hold them all, and the samples where they might not
    are searched again over the whole radius.
    """
    from scipy.spatial import cKDTree

    nearest = np.full(len(samples), np.inf)
    owned = np.zeros((len(samples), n_branches), bool)
    if len(samples) == 0 or n_branches == 0:
        return nearest, owned
    a, v, owner = _pieces(segments, step_m)
    vv = np.einsum("ij,ij->i", v, v)
    inv_vv = np.divide(1.0, vv, out=np.zeros_like(vv), where=vv > 0)
    h_max = 0.5 * float(np.sqrt(vv.max())) * (1 + 1e-9) + _TIE_M
    reach = tol_m + h_max
    tree = cKDTree(a + 0.5 * v)
    k = min(_K, len(a))
    dm, p = tree.query(samples, k=k, distance_upper_bound=reach)
    dm, p = dm.reshape(len(samples), k), p.reshape(len(samples), k)
    found = np.isfinite(dm)
    s = np.broadcast_to(np.arange(len(samples))[:, None], p.shape)[found]
    p = p[found]
    d = _point_piece_distance(samples[s], a[p], v[p], inv_vv[p])
    np.minimum.at(nearest, s, d)
    # Rows whose K-th midpoint is close enough that a (K+1)-th could still win.
    bound = np.minimum(nearest, tol_m) + h_max
    redo = np.flatnonzero(found[:, -1] & (dm[:, -1] <= bound))
    if len(redo):
        cand = cKDTree(samples[redo]).sparse_distance_matrix(tree, reach, output_type="ndarray")
        s2, p2 = redo[cand["i"]], cand["j"]
        d2 = _point_piece_distance(samples[s2], a[p2], v[p2], inv_vv[p2])
        np.minimum.at(nearest, s2, d2)
        s, p, d = np.r_[s, s2], np.r_[p, p2], np.r_[d, d2]
    nearest[nearest > tol_m] = np.inf
    tied = (d <= tol_m) & (d <= nearest[s] + _TIE_M)
    owned[s[tied], owner[p[tied]]] = True
    return nearest, owned


def _point_piece_distance(x, a, v, inv_vv):
    """Distance from points ``x`` to the pieces ``a + t v``, t in [0, 1], row by row."""
    w = x - a
    t = np.clip(np.einsum("ij,ij->i", w, v) * inv_vv, 0.0, 1.0)
    w -= t[:, None] * v
    return np.sqrt(np.einsum("ij,ij->i", w, w))


def _one_sided(samples, offsets, segments, n_other: int, *, tol_m, step_m):
    """Exclusive coverage of each sampled branch by each branch of the other set.

    Returns (n_sampled, n_other) coverage, (n_sampled, n_other) mean distance
    (a sample's distance where it counts for that branch, ``tol_m`` elsewhere),
    and the (S, n_other) bool ownership of each sample.
    """
    nearest, owned = _ownership(samples, segments, n_other, tol_m=tol_m, step_m=step_m)
    if len(samples) == 0:
        shape = (len(offsets) - 1, n_other)
        return np.zeros(shape), np.full(shape, tol_m), owned
    counts = np.diff(offsets)[:, None]
    dist = np.where(owned, np.minimum(nearest, tol_m)[:, None], tol_m)
    cover = np.add.reduceat(owned.astype(float), offsets[:-1], axis=0) / counts
    mean_d = np.add.reduceat(dist, offsets[:-1], axis=0) / counts
    return cover, mean_d, owned


def _groups_that_cover(owned, offsets, links, min_coverage):
    """Splits or merges: branches with >= 2 linked branches that cover them together.

    For each sampled branch ``k``, the other-side branches linked to it in
    ``links`` (a bool (n_sampled, n_other) array), kept when there are two or
    more and they cover at least ``min_coverage`` of ``k`` together.
    """
    found = []
    for k in range(len(offsets) - 1):
        members = np.flatnonzero(links[k])
        if len(members) < 2:
            continue
        block = owned[offsets[k] : offsets[k + 1]][:, members]
        if np.mean(block.any(axis=1)) >= min_coverage:
            found.append((k, tuple(int(m) for m in members)))
    return tuple(found)


def _match_branches(measured, true, *, tol_m, min_coverage, step_m) -> BranchMatch:
    """Coverage matrices, assignment and topology of already validated branches."""
    from scipy.optimize import linear_sum_assignment

    n_m, n_t = len(measured), len(true)
    seg_m, seg_t = _segments(measured), _segments(true)
    s_m, off_m = _samples(seg_m, n_m, step_m)
    s_t, off_t = _samples(seg_t, n_t, step_m)
    cov_m, dist_m, owned_m = _one_sided(s_m, off_m, seg_t, n_t, tol_m=tol_m, step_m=step_m)
    cov_t_T, dist_t_T, owned_t = _one_sided(s_t, off_t, seg_m, n_m, tol_m=tol_m, step_m=step_m)
    cov_t, dist_t = cov_t_T.T, dist_t_T.T  # (n_m, n_t)

    score = np.minimum(cov_m, cov_t)
    substantial = np.maximum(cov_m, cov_t) >= min_coverage
    linked = np.where(substantial, score, 0.0)
    pairs = ()
    if n_m and n_t:
        cost = -linked + _TIE_WEIGHT * np.where(substantial, (dist_m + dist_t) / (2 * tol_m), 0)
        rows, cols = linear_sum_assignment(cost)
        pairs = tuple(
            (int(i), int(j)) for i, j in zip(rows, cols, strict=True) if linked[i, j] > 0
        )
    pairs = tuple(sorted(pairs))

    # Split: measured branches lying along true j (their own length); merge: true
    # branches lying along measured i.
    splits = _groups_that_cover(owned_t, off_t, (cov_m >= min_coverage).T, min_coverage)
    merges = _groups_that_cover(owned_m, off_m, cov_t >= min_coverage, min_coverage)

    used_m = {i for i, _ in pairs} | {i for _, ii in splits for i in ii} | {i for i, _ in merges}
    used_t = {j for _, j in pairs} | {j for j, _ in splits} | {j for _, jj in merges for j in jj}
    for arr in (score, cov_m, cov_t, substantial):
        arr.setflags(write=False)
    return BranchMatch(
        pairs=pairs,
        coverage=score,
        splits=splits,
        merges=merges,
        unmatched_measured=tuple(i for i in range(n_m) if i not in used_m),
        unmatched_true=tuple(j for j in range(n_t) if j not in used_t),
        coverage_measured=cov_m,
        coverage_true=cov_t,
        substantial=substantial,
    )
