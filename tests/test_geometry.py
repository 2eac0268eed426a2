"""cracklib.geometry: widths from synthetic P profiles, lengths, orientations, MRE."""

from __future__ import annotations

import numpy as np
import pytest

from cracklib import geometry as geo
from cracklib.recording import Recording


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

    from cracklib.signals import butter_sos

    t, p = dip_profile(width_mm / 1000, polarity=polarity, noise=3.0)
    # As in the pipeline, the edges are found on the 30 Hz low-passed signal.
    p = sosfiltfilt(butter_sos(cutoff_hz=30.0, sample_rate_hz=800.0, order=4), p)
    x = p if polarity < 0 else -p  # a bump is measured as the dip of the negated signal
    w = geo.width_from_pass(t, x, speed_m_s=0.005, subsample=subsample)
    assert w.width_m == pytest.approx(width_mm / 1000, rel=0.05)


def test_no_clear_edges_gives_a_reason():
    t = np.arange(0, 4, 1 / 800)
    noise = np.random.default_rng(0).normal(600, 2, t.size)
    w = geo.width_from_pass(t, noise, speed_m_s=0.005)
    assert w.width_m is None and "no clear edges" in w.reason


def test_scan_too_fast_for_the_sample_rate():
    t = np.arange(0, 1, 1 / 50)
    with pytest.raises(ValueError, match="moves 2.00 mm between samples"):
        geo.width_from_pass(t, np.sin(t), speed_m_s=0.1)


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


@pytest.mark.parametrize("method", geo.WIDTH_METHODS)
def test_estimate_width_mean_of_both_passes(method):
    rec = scan_recording(0.004)
    est = geo.estimate_width(rec, method=method)
    assert len(est.passes) == 2 and all(p.width_m is not None for p in est.passes)
    assert est.width_m == pytest.approx(0.004, rel=0.05)
    assert est.width_m == pytest.approx(np.mean([p.width_m for p in est.passes]))


def test_estimate_width_errors():
    rec = scan_recording(0.004)
    bare = Recording(rec.t_s, rec.channels, {"acquisition_id": "b"}, rec.pose_m)
    with pytest.raises(ValueError, match="no 'speed_m_s'"):
        geo.estimate_width(bare)
    with pytest.raises(ValueError, match="no pose"):
        geo.estimate_width(Recording(rec.t_s, rec.channels, rec.meta))
    with pytest.raises(ValueError, match="'method' parameter"):
        geo.estimate_width(rec, method="magic")


def test_length_orientation_and_mre():
    assert geo.polyline_length([[0, 0], [3, 4]]) == 5.0
    assert geo.polyline_length([[0, 0, 0], [0, 0, 2], [0, 3, 6]]) == 7.0
    assert geo.polyline_length([[1, 1]]) == 0.0
    assert geo.orientation_rad([0, 0], [1, 1]) == pytest.approx(np.pi / 4)
    assert geo.orientation_rad([1, 1], [0, 0]) == pytest.approx(np.pi / 4)  # no direction
    assert np.degrees(geo.orientation_error_rad(np.radians(5), np.radians(175))) == pytest.approx(
        10
    )
    assert geo.orientation_relative_error(np.pi / 2, 0.0) == pytest.approx(1.0)
    assert geo.mean_relative_error([110, 90], [100, 100]) == pytest.approx(0.1)
    assert np.isnan(geo.mean_relative_error([None], [1.0]))
    with pytest.raises(ValueError, match="non-zero"):
        geo.mean_relative_error([1.0], [0.0])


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
    nodes = geo.characterise_nodes([crack, flat])
    assert nodes.loc["c", "width_paper_m"] == pytest.approx(0.004, rel=0.05)
    assert nodes.loc["c", "rel_err_width_paper"] == pytest.approx(0.2, abs=0.01)
    assert nodes.loc["c", "rel_err_length"] == pytest.approx(0.1)
    assert nodes.loc["c", "orientation_err_deg"] == pytest.approx(np.degrees(0.2))
    assert np.isnan(nodes.loc["f", "width_paper_m"]) and nodes.loc["f", "width_paper_reason"]
    assert np.isnan(nodes.loc["f", "rel_err_length"])
    counts = geo.branch_count_errors(nodes, [True, True], {"e0": 1, "e1": 0})
    assert counts.to_dict("records") == [
        {"exploration": "e0", "counted": 2, "true": 1, "rel_err": 1.0}
    ]
