"""cracklib.metrics.match_branches: one-to-one matching of measured to true crack branches."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cracklib import _matching as matching
from cracklib.metrics import match_branches

MM = 1e-3


def line(p0_mm, p1_mm, n=31):
    """Straight polyline from p0 to p1 (given in mm), n points, in metres."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    return (np.asarray(p0_mm, float) + t * (np.subtract(p1_mm, p0_mm))) * MM


def ring(center_mm=(0.0, 0.0), radius_mm=10.0, n=101, start_rad=0.0):
    """Closed circle (first point == last point), metres."""
    a = start_rad + np.linspace(0.0, 2 * np.pi, n)
    pts = np.column_stack([np.cos(a), np.sin(a)]) * radius_mm + center_mm
    pts[-1] = pts[0]
    return pts * MM


def y_arms(length_mm=30.0, n=31):
    """Three arms of a Y, 120 degrees apart, all starting at the junction (0, 0)."""
    angles = np.deg2rad([90.0, 210.0, 330.0])
    return [line((0, 0), (length_mm * np.cos(a), length_mm * np.sin(a)), n) for a in angles]


def jitter(branches, amp_m, rng):
    return [b + rng.uniform(-amp_m, amp_m, b.shape) for b in branches]


def scene():
    """A mixed network without exact ties: a Y, two parallels, a ring, a bent branch."""
    return [
        *y_arms(),
        line((50, 0), (90, 0)),
        line((50, 5), (90, 5)),
        ring((0, 60), 12.0),
        np.array([[40, 40], [55, 48], [62, 65], [80, 70]], float) * MM,
    ]


# ---------------------------------------------------------------------------
# The brute-force reference the k-d tree path must reproduce
# ---------------------------------------------------------------------------
def reference_coverage(a_set, b_set, tol_m, step_m):
    """Exclusive coverage of each branch of a_set by each branch of b_set, brute force."""
    cover = np.zeros((len(a_set), len(b_set)))
    for i, a in enumerate(a_set):
        s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(a, axis=0), axis=1))]
        n = max(1, int(np.ceil(s[-1] / step_m - 1e-9)))
        at = (np.arange(n) + 0.5) * s[-1] / n
        p = np.column_stack([np.interp(at, s, a[:, 0]), np.interp(at, s, a[:, 1])])
        dist = np.empty((n, len(b_set)))
        for j, b in enumerate(b_set):
            s0, s1 = b[:-1], b[1:]
            v = s1 - s0
            w = p[:, None, :] - s0[None]
            vv = np.maximum((v * v).sum(1), 1e-300)
            t = np.clip((w * v).sum(2) / vv, 0, 1)
            dist[:, j] = np.linalg.norm(w - t[..., None] * v, axis=2).min(axis=1)
        near = dist <= tol_m
        owned = near & (dist <= dist.min(axis=1, keepdims=True) + 1e-9)
        cover[i] = owned.mean(axis=0)
    return cover


def random_walks(rng, n_branches, n_points=60, spread_mm=40.0, step_mm=0.6):
    out = []
    for _ in range(n_branches):
        heading = rng.uniform(0, 2 * np.pi) + np.cumsum(rng.normal(0, 0.15, n_points - 1))
        steps = np.column_stack([np.cos(heading), np.sin(heading)]) * step_mm
        start = rng.uniform(0, spread_mm, 2)
        out.append(np.vstack([start, start + np.cumsum(steps, axis=0)]) * MM)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("step_m", [0.25e-3, 0.5e-3, 2e-3])
@pytest.mark.parametrize("k_nearest", [1, 8])  # 1: nearly every sample takes the full search
def test_coverage_matches_brute_force_reference(seed, step_m, k_nearest, monkeypatch):
    monkeypatch.setattr(matching, "_K", k_nearest)
    rng = np.random.default_rng(seed)
    true = random_walks(rng, 6)
    measured = jitter(true[:4], 1.5 * MM, rng) + random_walks(rng, 3)
    tol = 2e-3
    m = match_branches(measured, true, tol_m=tol, step_m=step_m)
    np.testing.assert_allclose(
        m.coverage_measured, reference_coverage(measured, true, tol, step_m), atol=1e-12
    )
    np.testing.assert_allclose(
        m.coverage_true, reference_coverage(true, measured, tol, step_m).T, atol=1e-12
    )
    np.testing.assert_array_equal(m.coverage, np.minimum(m.coverage_measured, m.coverage_true))
    # A non-trivial configuration: some coverage is partial.
    assert np.any((m.coverage_true > 0.05) & (m.coverage_true < 0.95))


# ---------------------------------------------------------------------------
# One-to-one cases
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("tol_m", [1e-3, 2e-3])
@pytest.mark.parametrize("step_m", [0.25e-3, 0.5e-3])
def test_identical_sets_give_identity_pairs(tol_m, step_m):
    true = scene()
    m = match_branches([b.copy() for b in true], true, tol_m=tol_m, step_m=step_m)
    n = len(true)
    assert m.pairs == tuple((i, i) for i in range(n))
    assert m.splits == m.merges == m.unmatched_measured == m.unmatched_true == ()
    assert m.n_topology_errors == 0
    assert m.groups() == tuple(((i,), (i,)) for i in range(n))
    np.testing.assert_allclose(np.diag(m.coverage), 1.0)
    off = m.coverage[~np.eye(n, dtype=bool)]
    assert off.max() < 0.2  # the Y's arms and the parallels share little


@pytest.mark.parametrize("shift_mm", [(0.0, 0.0), (0.5, 0.0), (0.0, -0.5), (0.35, 0.35)], ids=str)
@pytest.mark.parametrize("start_rad", [0.0, 2.0])
def test_ring_matches_itself_and_a_shifted_copy(shift_mm, start_rad):
    true = [ring(), line((30, 0), (60, 0))]
    measured = [ring(start_rad=start_rad) + np.multiply(shift_mm, MM), true[1].copy()]
    m = match_branches(measured, true)
    assert m.pairs == ((0, 0), (1, 1))
    assert m.n_topology_errors == 0
    assert m.coverage[0, 0] == pytest.approx(1.0)


@pytest.mark.parametrize("gap_mm", [10.0, 3.0, 1.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_parallel_branches_are_not_swapped(gap_mm, seed):
    # At 1 mm apart with tol 2 mm both true branches are within tol of each
    # measured one: only the exclusive (nearest-branch) coverage keeps them apart.
    rng = np.random.default_rng(seed)
    true = [line((0, 0), (60, 0), 61), line((0, gap_mm), (60, gap_mm), 61)]
    measured = jitter(true, gap_mm / 5 * MM, rng)[::-1]
    m = match_branches(measured, true, tol_m=2e-3)
    assert m.pairs == ((0, 1), (1, 0))
    assert m.splits == m.merges == ()
    assert m.n_topology_errors == 0


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_y_with_jitter_gives_three_pairs(seed):
    rng = np.random.default_rng(seed)
    true = y_arms()
    order = rng.permutation(3)
    measured = [jitter(true, 1 * MM, rng)[k] for k in order]
    m = match_branches(measured, true)
    assert m.pairs == tuple((i, int(order[i])) for i in range(3))
    assert m.n_topology_errors == 0
    assert all(m.coverage[i, j] > 0.85 for i, j in m.pairs)


# ---------------------------------------------------------------------------
# Topology errors
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("gap_mm", [-1.0, 0.0, 1.0])  # overlapping, touching, apart
@pytest.mark.parametrize("reverse_second", [False, True])
def test_true_branch_split_into_two_halves(gap_mm, reverse_second):
    true = [line((0, 0), (60, 0), 61)]
    second = line((30 + gap_mm / 2, 0.3), (60, 0.3))
    measured = [line((0, 0), (30 - gap_mm / 2, 0)), second[::-1] if reverse_second else second]
    m = match_branches(measured, true)
    assert m.splits == ((0, (0, 1)),)
    assert m.merges == m.unmatched_measured == m.unmatched_true == ()
    assert len(m.pairs) == 1 and m.pairs[0][1] == 0
    assert m.groups() == (((0, 1), (0,)),)
    assert m.n_topology_errors == 1


def test_three_way_split_counts_two_errors():
    true = [line((0, 0), (60, 0), 61)]
    measured = [line((0, 0), (19, 0)), line((20, 0), (39, 0)), line((40, 0), (60, 0))]
    m = match_branches(measured, true)
    assert m.splits == ((0, (0, 1, 2)),)
    assert len(m.pairs) == 1
    assert m.n_topology_errors == 2


@pytest.mark.parametrize("bend_deg", [0.0, 30.0])
def test_trunk_and_continuation_seen_as_one_branch_is_a_merge(bend_deg):
    b = np.deg2rad(bend_deg)
    joint = (30.0, 0.0)
    end = (30 + 30 * np.cos(b), 30 * np.sin(b))
    true = [line((0, 0), joint), line(joint, end)]
    measured = [np.vstack([line((0, 0), joint), line(joint, end)[1:]])]
    m = match_branches(measured, true)
    assert m.merges == ((0, (0, 1)),)
    assert m.splits == m.unmatched_measured == m.unmatched_true == ()
    assert len(m.pairs) == 1
    assert m.groups() == (((0,), (0, 1)),)
    assert m.n_topology_errors == 1


def test_scraps_along_a_mostly_missed_branch_are_not_a_split():
    # Two 3 mm pieces on a 60 mm branch cover 10% of it together: one piece is
    # paired (a length error), the other is an extra branch, not a split.
    true = [line((0, 0), (60, 0), 61)]
    measured = [line((10, 0), (13, 0)), line((40, 0), (43, 0))]
    m = match_branches(measured, true)
    assert m.splits == ()
    assert len(m.pairs) == 1
    assert len(m.unmatched_measured) == 1
    assert m.n_topology_errors == 1
    # With a threshold low enough for the pair to cover the branch, it is a split.
    assert match_branches(measured, true, min_coverage=0.1).splits == ((0, (0, 1)),)


def test_duplicate_true_branches_share_the_samples_they_tie_on():
    # Three identical true branches: every sample ties, so each counts for all
    # three, and the one measured branch is a merge of the three.
    true = [line((0, 0), (40, 0))] * 3
    m = match_branches([line((0, 0.5), (40, 0.5))], true)
    np.testing.assert_array_equal(m.coverage_measured, 1.0)
    np.testing.assert_array_equal(m.coverage_true, 1.0)
    assert m.merges == ((0, (0, 1, 2)),)
    assert len(m.pairs) == 1
    assert m.n_topology_errors == 2


def test_false_and_missed_branches_are_unmatched():
    true = [line((0, 0), (40, 0)), line((0, 30), (40, 30))]
    measured = [line((0, 0.5), (40, 0.5)), line((100, 100), (120, 110))]
    m = match_branches(measured, true)
    assert m.pairs == ((0, 0),)
    assert m.unmatched_measured == (1,)
    assert m.unmatched_true == (1,)
    assert m.n_topology_errors == 2
    assert m.groups() == (((0,), (0,)), ((), (1,)), ((1,), ()))


@pytest.mark.parametrize(
    ("n_measured", "n_true"), [(0, 2), (2, 0), (0, 0)], ids=["no-measured", "no-true", "none"]
)
def test_empty_sides(n_measured, n_true):
    branches = [line((0, 0), (40, 0)), line((0, 20), (40, 20))]
    m = match_branches(branches[:n_measured], branches[:n_true])
    assert m.pairs == m.splits == m.merges == ()
    assert m.coverage.shape == m.coverage_true.shape == (n_measured, n_true)
    assert m.unmatched_measured == tuple(range(n_measured))
    assert m.unmatched_true == tuple(range(n_true))
    assert m.n_topology_errors == n_measured + n_true
    assert len(m.groups()) == n_measured + n_true


# ---------------------------------------------------------------------------
# Junctions: touching is not coverage
# ---------------------------------------------------------------------------
def junction_cases():
    arms = y_arms()
    return {
        "end-to-end": ([line((30, 0), (60, 0))], [line((0, 0), (30, 0))]),
        "end-to-end-bent": ([line((30, 0), (50, 20))], [line((0, 0), (30, 0))]),
        "t-junction": ([line((30, 0), (30, 30))], [line((0, 0), (60, 0))]),
        "y-arm-vs-others": ([arms[0]], arms[1:]),
        "ring-closing-point": ([line((10, 0), (40, 0))], [ring()]),
        "ring-side": ([line((0, 10), (0, 40))], [ring()]),
    }


@pytest.mark.parametrize("case", list(junction_cases()))
@pytest.mark.parametrize("swap", [False, True])
def test_touching_only_at_a_junction_gives_no_pair(case, swap):
    measured, true = junction_cases()[case]
    if swap:
        measured, true = true, measured
    m = match_branches(measured, true)
    assert m.pairs == ()
    assert not m.substantial.any()
    assert m.coverage_measured.max() < 0.15 and m.coverage_true.max() < 0.15
    assert m.unmatched_measured == tuple(range(len(measured)))
    assert m.unmatched_true == tuple(range(len(true)))


@pytest.mark.parametrize("tol_m", [1e-3, 2e-3, 4e-3])
def test_a_shared_end_point_covers_about_tol_of_length(tol_m):
    length = 30e-3
    m = match_branches([line((30, 0), (60, 0))], [line((0, 0), (30, 0))], tol_m=tol_m)
    step = 0.5e-3
    assert m.coverage_measured[0, 0] == pytest.approx(tol_m / length, abs=step / length)
    assert m.coverage_true[0, 0] == pytest.approx(tol_m / length, abs=step / length)


def test_partial_overlap_is_resolved_to_the_step():
    m = match_branches([line((0, 0), (30, 0))], [line((0, 0), (60, 0), 61)], step_m=0.5e-3)
    # True branch: 30 mm traced plus tol past the measured end.
    assert m.coverage_true[0, 0] == pytest.approx(32 / 60, abs=0.5 / 60)
    assert m.coverage_measured[0, 0] == 1.0
    assert m.pairs == ((0, 0),)


# ---------------------------------------------------------------------------
# Order invariance, purity, validation
# ---------------------------------------------------------------------------
def permutation_scene():
    """Measured: the Y and the y=0 parallel jittered, the y=5 parallel in two
    pieces, the ring shifted, a false branch; the bent true branch is missed."""
    true = scene()
    rng = np.random.default_rng(5)
    measured = jitter(true[:4], 0.4 * MM, rng) + [
        line((50, 5.3), (75, 5.3)),
        line((76, 5.3), (90, 5.3)),
        ring((0.4, 60), 12.0),
        line((150, 0), (170, 0)),
    ]
    return measured, true


def test_permutation_scene_has_one_error_of_each_kind():
    m = match_branches(*permutation_scene())
    assert m.pairs == ((0, 0), (1, 1), (2, 2), (3, 3), (4, 4), (6, 5))
    assert m.splits == ((4, (4, 5)),)
    assert m.unmatched_measured == (7,)
    assert m.unmatched_true == (6,)
    assert m.n_topology_errors == 3


@settings(max_examples=20, deadline=None)
@given(perm_m=st.permutations(range(8)), perm_t=st.permutations(range(7)))
def test_permuting_the_inputs_permutes_the_result(perm_m, perm_t):
    measured, true = permutation_scene()
    base = match_branches(measured, true)
    got = match_branches([measured[k] for k in perm_m], [true[k] for k in perm_t])

    def im(i):  # position in the permuted list -> original index
        return int(perm_m[i])

    def it(j):
        return int(perm_t[j])

    assert sorted((im(i), it(j)) for i, j in got.pairs) == list(base.pairs)
    assert sorted((it(j), tuple(sorted(map(im, ii)))) for j, ii in got.splits) == list(base.splits)
    assert sorted((im(i), tuple(sorted(map(it, jj)))) for i, jj in got.merges) == list(base.merges)
    assert sorted(map(im, got.unmatched_measured)) == list(base.unmatched_measured)
    assert sorted(map(it, got.unmatched_true)) == list(base.unmatched_true)
    inv_m, inv_t = np.argsort(perm_m), np.argsort(perm_t)
    np.testing.assert_array_equal(got.coverage[inv_m][:, inv_t], base.coverage)
    np.testing.assert_array_equal(got.coverage_true[inv_m][:, inv_t], base.coverage_true)


def test_inputs_are_not_modified_and_results_are_read_only():
    true = scene()
    measured = jitter(true, 0.5 * MM, np.random.default_rng(0))
    before = [b.copy() for b in measured + true]
    m = match_branches(measured, true)
    for a, b in zip(measured + true, before, strict=True):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="read-only"):
        m.coverage[0, 0] = 0.0
    with pytest.raises(AttributeError):
        m.pairs = ()


def test_accepts_lists_and_repeated_points():
    pts = [[0.0, 0.0], [0.01, 0.0], [0.01, 0.0], [0.03, 0.0]]
    m = match_branches([pts], (np.array(pts),))
    assert m.pairs == ((0, 0),)
    assert m.coverage[0, 0] == 1.0


GOOD = line((0, 0), (30, 0))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"measured": [[[0.0, 0.0]]]}, r"'measured\[0\]' must hold at least 2 points, got 1"),
        ({"true": [GOOD, [[0.0, 0.0]]]}, r"'true\[1\]' must hold at least 2 points"),
        ({"measured": [GOOD, [[0.0, np.nan], [1.0, 1.0]]]}, r"'measured\[1\]' contains NaN"),
        ({"true": [[[0.0, 0.0], [np.inf, 0.0]]]}, r"'true\[0\]' contains NaN or infinite"),
        ({"measured": [[[0.0, 0.0, 0.0], [1.0, 0, 0]]]}, r"'measured\[0\]' must have shape"),
        ({"true": [[[0.01, 0.0], [0.01, 0.0]]]}, r"'true\[0\]' has zero length"),
        ({"tol_m": 0.0}, r"'tol_m' must be a finite number > 0, got 0.0"),
        ({"tol_m": -1e-3}, "'tol_m'"),
        ({"tol_m": np.nan}, "'tol_m'"),
        ({"step_m": 0}, r"'step_m' must be a finite number > 0"),
        ({"min_coverage": 0.0}, "'min_coverage'"),
        ({"min_coverage": 1.5}, r"'min_coverage' must be in \(0, 1\], got 1.5"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, match):
    args = {"measured": [GOOD], "true": [GOOD], **kwargs}
    with pytest.raises(ValueError, match=match):
        match_branches(**args)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"measured": GOOD}, r"'measured' must be a sequence of \(N, 2\) polylines"),
        ({"true": 3.0}, r"'true' must be a sequence .* got float"),
        ({"tol_m": "2mm"}, "'tol_m' must be a real number"),
    ],
)
def test_wrong_types_raise_type_error(kwargs, match):
    args = {"measured": [GOOD], "true": [GOOD], **kwargs}
    with pytest.raises(TypeError, match=match):
        match_branches(**args)


def test_min_coverage_one_still_pairs_exact_copies():
    true = y_arms()
    m = match_branches([b.copy() for b in true], true, min_coverage=1.0)
    assert m.pairs == ((0, 0), (1, 1), (2, 2))
