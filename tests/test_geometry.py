"""cracklib.tactile.geometry: widths from synthetic P profiles, lengths, orientations, MRE."""

from __future__ import annotations

import re

import numpy as np
import pytest

from cracklib import metrics, tactile
from cracklib.types import Recording


def dip_profile(width_m, *, speed=0.005, rate=800.0, depth=400.0, polarity=-1, noise=0.0,
                rng=0, edge_m=1e-4, length_m=0.03):  # fmt: skip
    t = np.arange(0, length_m / speed, 1 / rate)
    u = speed * t
    c = length_m / 2

    def step(u0):
        return 1 / (1 + np.exp(-(u - u0) / edge_m))

    p = 600 + polarity * depth * step(c - width_m / 2) * (1 - step(c + width_m / 2))
    return t, p + np.random.default_rng(rng).normal(0, noise, t.size)


@pytest.mark.parametrize("polarity", [-1, 1])
@pytest.mark.parametrize("width_mm", [1.5, 3.0, 5.0, 7.0, 10.0])
@pytest.mark.parametrize("subsample", [False, True])
def test_width_from_synthetic_profiles_with_noise(width_mm, polarity, subsample):
    from scipy.signal import sosfiltfilt

    from cracklib.tactile.signals import butter_sos

    t, p = dip_profile(width_mm / 1000, polarity=polarity, noise=3.0)
    # As in the pipeline, the edges are found on the 30 Hz low-passed signal.
    p = sosfiltfilt(butter_sos(cutoff_hz=30.0, sample_rate_hz=800.0, order=4), p)
    x = p if polarity < 0 else -p  # a bump is measured as the dip of the negated signal
    w = tactile.width_from_pass(t, x, speed_m_s=0.005, subsample=subsample)
    assert w.width_m == pytest.approx(width_mm / 1000, rel=0.05)


def test_no_clear_edges_gives_a_reason():
    t = np.arange(0, 4, 1 / 800)
    noise = np.random.default_rng(0).normal(600, 2, t.size)
    w = tactile.width_from_pass(t, noise, speed_m_s=0.005)
    assert w.width_m is None and "no clear edges" in w.reason


def test_scan_too_fast_for_the_sample_rate():
    t = np.arange(0, 1, 1 / 50)
    with pytest.raises(ValueError, match="moves 2.00 mm between samples"):
        tactile.width_from_pass(t, np.sin(t), speed_m_s=0.1)


def scan_recording(width_m, speed=0.005, rate=400.0):
    """Dwell, forward, backward: P dips twice; pose along x."""
    t1, p1 = dip_profile(width_m, speed=speed, rate=rate, noise=2.0, rng=1)
    t2, p2 = dip_profile(width_m, speed=speed, rate=rate, noise=2.0, rng=2)
    dwell = np.arange(0, 1, 1 / rate)
    t = np.concatenate([dwell, dwell[-1] + 1 / rate + t1, dwell[-1] + 2 / rate + t1[-1] + t2])
    p = np.concatenate([np.full(dwell.size, 600.0), p1, p2[::-1]])
    x = np.concatenate([np.zeros(dwell.size), speed * t1, speed * t2[::-1]])
    pose = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    chans = {c: np.full(t.size, 300.0) for c in ("D1", "D2", "D3")} | {"P": p}
    return Recording(t, chans, {"acquisition_id": "s", "speed_m_s": speed}, pose)


@pytest.mark.parametrize("method", tactile.RAW_WIDTH_METHODS)
def test_estimate_width_mean_of_both_passes(method):
    rec = scan_recording(0.004)
    est = tactile.estimate_width(rec, method=method)
    assert len(est.passes) == 2 and all(p.width_m is not None for p in est.passes)
    assert est.width_m == pytest.approx(0.004, rel=0.05)
    assert est.width_m == pytest.approx(np.mean([p.width_m for p in est.passes]))


def test_estimate_width_errors():
    rec = scan_recording(0.004)
    bare = Recording(rec.t_s, rec.channels, {"acquisition_id": "b"}, rec.pose_m)
    with pytest.raises(ValueError, match="no 'speed_m_s'"):
        tactile.estimate_width(bare)
    with pytest.raises(ValueError, match="no pose"):
        tactile.estimate_width(Recording(rec.t_s, rec.channels, rec.meta))
    with pytest.raises(ValueError, match="'method' parameter"):
        tactile.estimate_width(rec, method="magic")


def test_length_orientation_and_mre():
    assert tactile.polyline_length([[0, 0], [3, 4]]) == 5.0
    assert tactile.polyline_length([[0, 0, 0], [0, 0, 2], [0, 3, 6]]) == 7.0
    assert tactile.polyline_length([[1, 1]]) == 0.0
    assert tactile.orientation_rad([0, 0], [1, 1]) == pytest.approx(np.pi / 4)
    assert tactile.orientation_rad([1, 1], [0, 0]) == pytest.approx(np.pi / 4)  # no direction
    assert np.degrees(
        metrics.orientation_error_rad(np.radians(5), np.radians(175))
    ) == pytest.approx(10)
    assert metrics.orientation_relative_error(np.pi / 2, 0.0, definition="of_90") == pytest.approx(
        1.0
    )
    assert metrics.mean_relative_error([110, 90], [100, 100]) == pytest.approx(0.1)
    assert np.isnan(metrics.mean_relative_error([None], [1.0]))
    with pytest.raises(ValueError, match="non-zero"):
        metrics.mean_relative_error([1.0], [0.0])


def test_characterise_nodes_and_branch_counts():
    crack = scan_recording(0.004)
    crack = Recording(crack.t_s, crack.channels, {
        **crack.meta, "acquisition_id": "c", "label": "crack", "exploration": "e0",
        "truth": {"width_m": 0.005, "length_m": 0.05, "orientation_rad": 0.1},
        "measured": {"length_m": 0.045, "orientation_rad": np.pi - 0.1},
    }, crack.pose_m)  # fmt: skip
    flat = Recording(crack.t_s, {**crack.channels, "P": np.full(crack.n_samples, 600.0)}, {
        **crack.meta, "acquisition_id": "f", "label": "no_crack", "exploration": "e0",
        "truth": {}, "measured": {"length_m": 0.02, "orientation_rad": 0.0},
    }, crack.pose_m)  # fmt: skip
    nodes = tactile.characterise_nodes([crack, flat])
    assert nodes.loc["c", "width_paper_m"] == pytest.approx(0.004, rel=0.05)
    assert nodes.loc["c", "rel_err_width_paper"] == pytest.approx(0.2, abs=0.01)
    assert nodes.loc["c", "rel_err_length"] == pytest.approx(0.1)
    assert nodes.loc["c", "orientation_err_deg"] == pytest.approx(np.degrees(0.2))
    assert np.isnan(nodes.loc["f", "width_paper_m"]) and nodes.loc["f", "width_paper_reason"]
    assert np.isnan(nodes.loc["f", "rel_err_length"])
    counts = metrics.branch_count_errors(nodes, [True, True], {"e0": 1, "e1": 0})
    assert counts.to_dict("records") == [
        {"exploration": "e0", "counted": 2, "true": 1, "rel_err": 1.0}
    ]


def test_both_protocols_matched_geometry_and_per_crack_counts():
    """A merged vision branch is compared over its group; the paper's truth beside it."""
    base = scan_recording(0.004)

    def node(aid, det, matched, paper, label="crack"):
        return Recording(base.t_s, base.channels, {
            **base.meta, "acquisition_id": aid, "label": label, "exploration": "e0",
            "detection": det, "truth": {"width_m": 0.004, "crossing_angle_rad": 0.0},
            "measured": {"length_m": 0.08, "orientation_rad": 0.33, "crossing_angle_rad": 0.0},
            "matched": matched, "truth_paper": paper,
            "detection_truth": {"crack": 0, "n_branches": 3},
        }, base.pose_m)  # fmt: skip

    merged = {"branch": 0, "topology": "merge", "length_m": 0.05, "orientation_rad": 0.3,
              "group_true_length_m": 0.09, "group_measured_length_m": 0.08}  # fmt: skip
    paper = {"branch": 1, "n_branches": 2, "length_m": 0.1, "orientation_rad": 0.3,
             "width_m": 0.005}  # fmt: skip
    recs = [
        node("a", 0, merged, paper),
        node("b", 0, {**merged, "topology": "one-to-one", "group_true_length_m": 0.08}, paper),
    ]
    nodes = tactile.characterise_nodes(recs)
    assert nodes.loc["a", "rel_err_length"] == pytest.approx(1 / 9)  # the group's sums
    assert nodes.loc["b", "rel_err_length"] == pytest.approx(0.0)
    assert nodes.loc["a", "paper_rel_err_length"] == pytest.approx(0.2)
    assert nodes.loc["a", "rel_err_orientation"] == pytest.approx(0.1)  # 0.03 / 0.3 rad
    assert nodes.loc["a", "rel_err_orientation_of_90"] == pytest.approx(0.03 / (np.pi / 2))
    assert nodes.loc["a", "rel_err_width_half"] == pytest.approx(0.0, abs=0.05)
    counts = metrics.branch_count_per_crack(nodes, [True, False])
    assert counts.to_dict("records") == [
        {"detection": "e0-d0", "counted": 1, "true": 3, "rel_err": pytest.approx(2 / 3)}
    ]
    mre = metrics.geometry_mre(nodes, [True, True])
    assert mre["branches"] == pytest.approx(100 / 3)
    assert mre["branches [paper protocol]"] == pytest.approx(0.0)
    assert mre["length"] == pytest.approx(100 / 18)
    with pytest.raises(ValueError, match="'is_crack'"):
        metrics.geometry_mre(nodes, [True])
    with pytest.raises(ValueError, match="'definition'"):
        metrics.orientation_relative_error(0.1, 0.2, definition="relative")
    assert np.isnan(metrics.orientation_relative_error(0.1, 0.0))


# ---------------------------------------------------------------------------
# width_half_level: the dip's width at half depth
# ---------------------------------------------------------------------------
GUMBEL_MEDIAN = -np.log(np.log(2.0))  # F(x) = exp(-exp(-x)) is 1/2 here; steepest at x = 0


def skewed_dip(path_width_m, *, speed=0.005, rate=800.0, depth=400.0, edge_m=4e-4,
               centre_m=0.015, length_m=0.03, noise=0.0, rng=0):  # fmt: skip
    """A dip whose two edges are mirror images of a skewed step.

    Each edge is a Gumbel step: half way at the nominal rim, steepest
    ``0.37 edge_m`` outside it (as P, whose steepest slope is at the rim's
    outer top). ``path_width_m`` is the dip's width along the path.
    """
    t = np.arange(0, length_m / speed, 1 / rate)
    u = speed * t

    def inside(v):  # v: distance into the groove from a rim, m
        return np.exp(-np.exp(-(v / edge_m + GUMBEL_MEDIAN)))

    lo, hi = centre_m - path_width_m / 2, centre_m + path_width_m / 2
    p = 600 - depth * inside(u - lo) * inside(hi - u)
    return t, p + np.random.default_rng(rng).normal(0, noise, t.size)


def low_pass(p):
    from scipy.signal import sosfiltfilt

    from cracklib.tactile.signals import butter_sos

    return sosfiltfilt(butter_sos(cutoff_hz=30.0, sample_rate_hz=800.0, order=4), p)


@pytest.mark.parametrize("width_mm", [3.0, 5.0, 8.0])
@pytest.mark.parametrize("noise", [0.0, 3.0])
def test_half_level_is_unbiased_where_the_steepest_slope_is_not(width_mm, noise):
    t, p = skewed_dip(width_mm / 1000, noise=noise)
    p = low_pass(p)
    half = tactile.width_half_level(t, p, speed_m_s=0.005)
    paper = tactile.width_from_pass(t, p, speed_m_s=0.005)
    assert half.reason == ""
    assert half.width_m == pytest.approx(width_mm / 1000, rel=0.02)
    # The steepest slopes sit at the rims' outer tops: ~0.3 mm too wide.
    assert paper.width_m - width_mm / 1000 > 0.1e-3
    fall, rise = half.edges_s
    assert fall * 0.005 == pytest.approx(0.015 - width_mm / 2000, abs=3e-5)
    assert rise * 0.005 == pytest.approx(0.015 + width_mm / 2000, abs=3e-5)


def test_half_level_edges_are_interpolated_between_samples():
    # A triangle dip, 10 samples per mm, its apex on a sample: the half-level
    # crossings fall between samples and are found exactly (linear interpolation).
    t = np.arange(0, 6, 1 / 50)
    u = 0.005 * t
    p = 600 - np.clip(400 - 400 * np.abs(u - 0.015) / 0.00403, 0, None)
    w = tactile.width_half_level(t, p, speed_m_s=0.005)
    assert w.width_m == pytest.approx(0.00403, rel=1e-9)
    assert w.edges_s[0] * 0.005 == pytest.approx(0.015 - 0.002015, rel=1e-9)


@pytest.mark.parametrize("angle_deg", [0.0, 20.0, 35.0, -60.0])
def test_oblique_crossing_is_corrected_by_the_cosine(angle_deg):
    a = np.radians(angle_deg)
    t, p = skewed_dip(0.005 / np.cos(a), noise=2.0)
    p = low_pass(p)
    corrected = tactile.width_half_level(t, p, speed_m_s=0.005, crossing_angle_rad=a)
    along_path = tactile.width_half_level(t, p, speed_m_s=0.005)
    assert corrected.width_m == pytest.approx(0.005, rel=0.02)
    assert along_path.width_m == pytest.approx(0.005 / np.cos(a), rel=0.02)


def test_two_dips_give_no_width_and_say_where():
    t, p1 = skewed_dip(0.003, centre_m=0.011, noise=2.0)
    _, p2 = skewed_dip(0.003, centre_m=0.019, noise=2.0, rng=1)
    w = tactile.width_half_level(t, low_pass(p1 + p2 - 600), speed_m_s=0.005)
    assert w.width_m is None and w.edges_s is None
    assert w.reason.startswith("several dips: 2 dips")
    where = [float(s) for s in re.findall(r"\(([\d.]+) mm into the pass\)", w.reason)]
    assert where == pytest.approx([11.0, 19.0], abs=0.3)


@pytest.mark.parametrize("noise", [0.0, 2.0])
def test_a_dip_split_by_a_low_hump_is_two_dips(noise):
    # Two grooves 1 mm apart: between them P climbs back above the half level
    # (400) but not to the plateau (600), as near a junction.
    t, p1 = skewed_dip(0.003, centre_m=0.013, edge_m=1e-4, noise=noise)
    _, p2 = skewed_dip(0.003, centre_m=0.017, edge_m=1e-4)
    w = tactile.width_half_level(t, low_pass(np.minimum(np.minimum(p1, p2), 450.0)),
                             speed_m_s=0.005)  # fmt: skip
    assert w.reason.startswith("several dips: 2 dips")


def test_the_low_pass_ringing_of_a_sharp_noiseless_dip_is_no_second_dip():
    t, p = skewed_dip(0.004, edge_m=2e-5)
    w = tactile.width_half_level(t, low_pass(p), speed_m_s=0.005)
    assert w.reason == "" and w.width_m == pytest.approx(0.004, rel=0.02)


@pytest.mark.parametrize("seed", range(10))
def test_noise_on_a_slow_edge_does_not_make_a_second_dip(seed):
    # Slow edges, a shallow dip and noise: the signal wanders across the
    # detection and half levels on each edge; the hysteresis keeps one dip.
    t, p = skewed_dip(0.008, edge_m=1e-3, depth=60.0, noise=4.0, rng=seed)
    w = tactile.width_half_level(t, low_pass(p), speed_m_s=0.005)
    assert w.reason == "" and w.width_m == pytest.approx(0.008, rel=0.1)


def test_a_level_step_is_not_a_groove():
    # An albedo edge (e.g. a cloth's border) in the middle of the pass.
    t = np.arange(0, 6, 1 / 800)
    step = 1 / (1 + np.exp(-(0.005 * t - 0.015) / 2e-4))
    for sign in (-1, 1):
        p = low_pass(400 + sign * 150 * step + np.random.default_rng(0).normal(0, 2, t.size))
        w = tactile.width_half_level(t, p, speed_m_s=0.005)
        assert w.width_m is None and w.reason.startswith("unequal plateaus: ")
    # A groove beside a cloth edge: the plateaus differ by more than a quarter
    # of the dip's depth.
    _, dip = skewed_dip(0.004)
    w = tactile.width_half_level(t, low_pass(dip - 120 * step), speed_m_s=0.005)
    assert w.reason.startswith("unequal plateaus: ")
    # Tilted plateaus well within the limit still give the width.
    w = tactile.width_half_level(t, low_pass(dip - 40 * step), speed_m_s=0.005)
    assert w.reason == "" and w.width_m == pytest.approx(0.004, rel=0.03)


@pytest.mark.parametrize("kind", ["constant", "noise", "shallow"])
def test_no_dip_gives_a_reason(kind):
    t = np.arange(0, 6, 1 / 800)
    noise = np.random.default_rng(0).normal(0, 2, t.size)
    p = {"constant": np.full(t.size, 600.0), "noise": 600 + noise,
         "shallow": skewed_dip(0.005, depth=1.0)[1] + noise}[kind]  # fmt: skip
    w = tactile.width_half_level(t, low_pass(p), speed_m_s=0.005)
    assert w.width_m is None and w.reason.startswith("no dip: ")


@pytest.mark.parametrize("centre_mm", [1.0, 29.5])
def test_a_dip_cut_by_the_pass_end_gives_no_width(centre_mm):
    # The dip covers less than half of the end's plateau window: that side's
    # level is still the plateau, and the cut edge is reported.
    t, p = skewed_dip(0.002, centre_m=centre_mm / 1000, noise=2.0)
    w = tactile.width_half_level(t, low_pass(p), speed_m_s=0.005)
    side = "start" if centre_mm < 15 else "end"
    assert w.width_m is None
    assert w.reason.startswith("dip at the pass end: ") and f"pass's {side}" in w.reason


def test_the_dip_at_the_crossing_point_is_measured():
    t, p = skewed_dip(0.004, centre_m=0.02, noise=2.0)
    p = low_pass(p)
    for crossing in (None, 1.0, 4.0, t[-1]):
        w = tactile.width_half_level(t, p, speed_m_s=0.005, crossing_s=crossing)
        assert w.width_m == pytest.approx(0.004, rel=0.02)


def test_half_level_does_not_modify_its_input_and_is_affine_invariant():
    t, p = skewed_dip(0.005, noise=2.0)
    p = low_pass(p)
    before = p.copy()
    w = tactile.width_half_level(t, p, speed_m_s=0.005)
    np.testing.assert_array_equal(p, before)
    # A mounting's gain and offset, and a clock offset, change nothing.
    w2 = tactile.width_half_level(t + 12.5, 1.7 * p + 40, speed_m_s=0.005)
    assert w2.width_m == pytest.approx(w.width_m, rel=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"crossing_angle_rad": np.radians(80.0)}, ValueError, "'crossing_angle_rad' must be"),
        ({"crossing_angle_rad": -1.5}, ValueError, r"got -1.5 \(-85.9 degrees\)"),
        ({"crossing_angle_rad": np.nan}, ValueError, "'crossing_angle_rad' must be finite"),
        ({"crossing_angle_rad": "30"}, TypeError, "'crossing_angle_rad' must be a real"),
        ({"crossing_s": 99.0}, ValueError, "'crossing_s' must lie within the pass"),
        ({"crossing_s": "1"}, TypeError, "'crossing_s' must be None or a real"),
        ({"dip_z": 0.0}, ValueError, "'dip_z' must be a finite number > 0"),
        ({"plateau_fraction": 0.5}, ValueError, r"'plateau_fraction' must be in \(0, 0.5\)"),
        ({"max_plateau_step": -1.0}, ValueError, "'max_plateau_step' must be"),
        ({"speed_m_s": 0.25}, ValueError, "mm between samples"),
    ],
)
def test_width_half_level_rejects_bad_input(kwargs, error, match):
    t, p = skewed_dip(0.004)
    with pytest.raises(error, match=match):
        tactile.width_half_level(t, p, **{"speed_m_s": 0.005, **kwargs})


def test_width_half_level_rejects_bad_arrays():
    t, p = skewed_dip(0.004)
    with pytest.raises(ValueError, match="must be finite, got NaN"):
        tactile.width_half_level(t, np.where(t > 1, p, np.nan), speed_m_s=0.005)
    with pytest.raises(ValueError, match="one length >= 5"):
        tactile.width_half_level(t, p[:-1], speed_m_s=0.005)
    with pytest.raises(ValueError, match="strictly increasing"):
        tactile.width_half_level(t[::-1], p, speed_m_s=0.005)


def oblique_scan_recording(width_m, angle_rad, *, meta_angle=True):
    """scan_recording with the dips' path width 1 / cos(angle) longer."""
    rec = scan_recording(width_m / np.cos(angle_rad))
    meta = {**rec.meta, "crossing_angle_rad": angle_rad} if meta_angle else rec.meta
    return Recording(rec.t_s, rec.channels, meta, rec.pose_m)


def test_estimate_width_half_takes_the_angle_from_the_metadata():
    a = np.radians(35.0)
    rec = oblique_scan_recording(0.004, a)
    est = tactile.estimate_width(rec, method="half")
    assert est.method == "half" and len(est.passes) == 2
    assert est.width_m == pytest.approx(0.004, rel=0.03)
    assert est.width_m == pytest.approx(np.mean([p.width_m for p in est.passes]))
    # The argument wins over the metadata; without either the crossing is perpendicular.
    assert tactile.estimate_width(rec, method="half", crossing_angle_rad=0.0).width_m == (
        pytest.approx(0.004 / np.cos(a), rel=0.03)
    )
    bare = oblique_scan_recording(0.004, a, meta_angle=False)
    assert tactile.estimate_width(bare, method="half").width_m == pytest.approx(
        0.004 / np.cos(a), rel=0.03
    )
    # The paper's rule reads the path: w / cos(angle).
    assert tactile.estimate_width(rec, method="paper").width_m == pytest.approx(
        0.004 / np.cos(a), rel=0.03
    )


def test_estimate_width_half_reasons_and_angle_errors():
    rec = scan_recording(0.004)
    flat = Recording(rec.t_s, {**rec.channels, "P": np.full(rec.n_samples, 600.0)}, rec.meta,
                     rec.pose_m)  # fmt: skip
    est = tactile.estimate_width(flat, method="half")
    assert est.width_m is None
    assert [r.startswith("no dip: ") for r in est.reason.split("; ")] == [True, True]
    with pytest.raises(ValueError, match="'crossing_angle_rad' must be finite with"):
        tactile.estimate_width(rec, method="half", crossing_angle_rad=np.radians(85))
    bad = Recording(rec.t_s, rec.channels, {**rec.meta, "crossing_angle_rad": 1.5}, rec.pose_m)
    with pytest.raises(ValueError, match="'crossing_angle_rad' must be finite with"):
        tactile.estimate_width(bad, method="half")
    with pytest.raises(ValueError, match="applies to method='half' only"):
        tactile.estimate_width(rec, method="paper", crossing_angle_rad=0.1)


# ---------------------------------------------------------------------------
# The product's path: the Panda finger across the 2020 rig's straight grooves
# ---------------------------------------------------------------------------
RIG_WIDTHS_MM = (1, 2, 5, 8, 10)


def panda_groove_scan(width_mm, angle_deg, seed):
    """A Panda scan (dwell, start -> end -> start) across a 2020 rig groove.

    The analytic path of emulator.acquire (no PyBullet): the tip height from
    scan_height_m, the metadata of record_scan, through measure_path. The
    groove runs along v at u = 30 mm; the scan is centred on it, 30 mm long,
    ``angle_deg`` off its normal.
    """
    from emulator.acquire import DWELL_S, SCAN_HALF_LENGTH_M, measure_path, scan_height_m
    from emulator.finger import FingerSensor, line_trajectory, load_params
    from emulator.tiles import build_tile

    surface = build_tile(f"rig-crack-{width_mm}mm")
    params, setups = load_params()
    rng = np.random.default_rng(seed)
    sensor = FingerSensor(params, setups["panda"], rng=rng)
    speed, z = sensor.setup.scan_speed_m_s, scan_height_m(sensor)
    a = np.radians(angle_deg)
    centre = np.array([surface.cracks[0].points_m[0][0], rng.uniform(0.02, 0.04)])
    normal = np.array([np.cos(a), np.sin(a)])
    start, end = centre - SCAN_HALF_LENGTH_M * normal, centre + SCAN_HALF_LENGTH_M * normal
    t, uv, tip_z = line_trajectory(start, end, speed_m_s=speed, tip_z_m=z, dwell_s=DWELL_S,
                                   return_pass=True)  # fmt: skip
    move = 2 * SCAN_HALF_LENGTH_M / speed
    phase = np.where(t <= DWELL_S, "dwell", np.where(t - DWELL_S <= move, "forward", "backward"))
    meta = {"acquisition_id": f"groove-{width_mm}mm-{angle_deg:g}deg-{seed}",
            "scan_start_m": [*start, z], "scan_end_m": [*end, z], "speed_m_s": float(speed),
            "crossing_angle_rad": float(a), "label": "crack",
            "truth": {"width_m": float(surface.cracks[0].width_m)}}  # fmt: skip
    return measure_path(surface, sensor, t_s=t, tip_uv_m=uv, tip_z_m=tip_z, phase=phase,
                        rng=rng, meta=meta)  # fmt: skip


@pytest.fixture(scope="module")
def rig_groove_scans():
    return [panda_groove_scan(w, angle, seed)
            for w in RIG_WIDTHS_MM for angle in (0.0, 30.0) for seed in (0, 1)]  # fmt: skip


def test_half_level_on_the_panda_finger_across_rig_grooves(rig_groove_scans):
    errors = {"paper": [], "half": [], "half_all": []}
    for rec in rig_groove_scans:
        # The real path's invariants first: the finger touched, P dipped.
        assert rec.meta["physics"]["contact_fraction"] > 0.95, rec.name
        assert np.ptp(rec.channels["P"]) > 100, rec.name
        true = rec.meta["truth"]["width_m"]
        if true < 2e-3:
            # Narrower than P's spot at its stand-off (the fibres' aperture opens it to
            # ~3.8 mm): a blurred dip; the width is either refused or overestimated.
            est = tactile.estimate_width(rec, method="half")
            assert est.width_m is None or est.width_m > true, (rec.name, est.width_m)
            continue
        ests = {m: tactile.estimate_width(rec, method=m) for m in ("paper", "half")}
        # The half level always measures from 2 mm up. The paper's rule (the steepest slopes
        # of raw P) may refuse, saying why: the print's relief moves the Panda's P by ~3x its
        # electronic noise, and the raw derivative's noise level then reaches a sixth of the
        # edges' slope (the 0.17 physics; before it the rule measured every groove).
        assert ests["half"].width_m is not None, (rec.name, ests["half"].reason)
        if ests["paper"].width_m is None:
            assert "no clear edges" in ests["paper"].reason, (rec.name, ests["paper"].reason)
        for method, est in ests.items():
            if est.width_m is not None and ests["paper"].width_m is not None:
                errors[method].append((est.width_m - true) / true)
        errors["half_all"].append((ests["half"].width_m - true) / true)
        # The spot's blur adds about a millimetre: within 15 % from 5 mm on.
        assert errors["half_all"][-1] > 0, rec.name
        if true >= 5e-3:
            assert errors["half_all"][-1] <= 0.15, (rec.name, errors["half_all"][-1])
    # Where both measured, the half level is the better estimate.
    assert len(errors["paper"]) >= 2
    half, paper = np.abs(errors["half"]), np.abs(errors["paper"])
    assert half.mean() <= paper.mean(), (half.mean(), paper.mean())


def test_mre_by_classifier_equals_notebook_70s_loop():
    """One row per classifier, exactly as the loop notebook 70 ran before (c5f0b82)."""
    import pandas as pd

    rng = np.random.default_rng(0)
    n = 40
    nodes = pd.DataFrame({
        "label": rng.choice(["crack", "no_crack"], n), "exploration": rng.choice(["e0", "e1"], n),
        **{c: rng.uniform(0, 1, n) for c in ("rel_err_width_paper", "rel_err_width_half",
                                             "rel_err_length", "rel_err_orientation",
                                             "rel_err_orientation_of_90", "paper_rel_err_length",
                                             "paper_rel_err_width_paper",
                                             "paper_rel_err_orientation")},
        "orientation_err_deg": rng.uniform(0, 90, n), "width_half_m": rng.uniform(0, 0.01, n),
        "true_crack_branches": np.nan, "paper_true_branches": np.nan,
    })  # fmt: skip
    true_branches = {"e0": 2, "e1": 1}
    models, subsets = ("RF", "CNN", "M-CNN"), ("P", "D1,2,3", "D1,2+P")
    decision = {(m, s): rng.uniform(0, 1, n) >= 0.5 for m in models for s in subsets}

    rows, old_decisions = [], {}
    for model in models:
        for sensors in subsets:
            is_crack = decision[(model, sensors)]
            old_decisions[(model, sensors)] = is_crack
            mre = metrics.geometry_mre(nodes, is_crack, true_branches=true_branches)
            rows.append({"model": model, "sensors": sensors, **mre})
    old = pd.DataFrame(rows)

    calls = []

    def decide(model, sensors):
        calls.append((model, sensors))
        return decision[(model, sensors)]

    pairs = [(m, s) for m in models for s in subsets]
    mre, decisions = metrics.mre_by_classifier(nodes, decide, pairs, true_branches=true_branches)
    pd.testing.assert_frame_equal(mre, old, check_exact=True)
    assert calls == pairs and list(decisions) == pairs
    assert all(decisions[k] is old_decisions[k] for k in pairs)
    # a classifier that confirms more nodes has the count of the nodes it confirmed
    assert mre["confirmed"].tolist() == [int(decision[k].sum()) for k in pairs]
    with pytest.raises(ValueError, match="'is_crack'"):
        metrics.mre_by_classifier(nodes, lambda m, s: [True], [("RF", "P")])
