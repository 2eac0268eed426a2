"""The width calibration: the line-spread model, its fit and inverse, and the emulated print."""

import numpy as np
import pytest

from cracklib import tactile
from cracklib.tactile.geometry import PassWidth, WidthEstimate
from cracklib.tactile.linespread import LineSpread, fit_line_spread

SPREADS = [
    LineSpread(scale_m=1.0e-3, shape=1.0, offset_m=0.1e-3, noise_m=0.1e-3),
    LineSpread(scale_m=1.4e-3, shape=2.0, offset_m=0.0, noise_m=0.05e-3),
    LineSpread(scale_m=0.6e-3, shape=0.8, offset_m=0.2e-3, noise_m=0.1e-3),
]


@pytest.mark.parametrize("ls", SPREADS)
def test_seen_width_is_monotone_from_the_spots_width_to_the_groove(ls):
    w = np.linspace(0.0, 12e-3, 61)
    seen = ls.seen_width(w)
    assert np.all(np.diff(seen) > 0)
    # w -> 0: the LSF's own full width at half maximum, plus the offset
    x = np.linspace(0, 10 * ls.scale_m, 200001)
    half = x[np.argmin(np.abs(ls.lsf(x) - ls.lsf(0.0) / 2))]
    assert seen[0] == pytest.approx(2 * half + ls.offset_m, rel=1e-3)
    # a groove many spreads wide reads its width plus the offset
    assert ls.seen_width(30 * ls.scale_m) == pytest.approx(30 * ls.scale_m + ls.offset_m, rel=2e-3)


@pytest.mark.parametrize("ls", SPREADS)
def test_groove_width_inverts_seen_width_above_the_resolution(ls):
    res = ls.resolution_m
    for w in np.linspace(res, 10e-3, 12):
        got, reason = ls.groove_width(ls.seen_width(w))
        assert reason == "" and got == pytest.approx(w, rel=1e-6)
    got, reason = ls.groove_width(0.99 * ls.seen_width(res))
    assert got is None and reason.startswith("below resolution: ")


def test_the_resolution_follows_the_noise_and_the_narrowest_calibrated_groove():
    base = SPREADS[0]
    noisier = LineSpread(scale_m=base.scale_m, shape=base.shape, offset_m=base.offset_m,
                         noise_m=4 * base.noise_m)  # fmt: skip
    assert noisier.resolution_m > base.resolution_m
    # one scan's calibrated width at the resolution scatters by 20 % of it
    res = base.resolution_m
    slope = (base.seen_width(res * 1.001) - base.seen_width(res * 0.999)) / (0.002 * res)
    assert base.noise_m / slope == pytest.approx(0.2 * res, rel=0.01)
    bounded = LineSpread(scale_m=base.scale_m, shape=base.shape, noise_m=base.noise_m,
                         min_width_m=3e-3)  # fmt: skip
    assert bounded.resolution_m == pytest.approx(3e-3)
    unknown = LineSpread(scale_m=base.scale_m, shape=base.shape)
    assert unknown.resolution_m == 0.0  # no noise known: only the calibrated grooves bound it


@pytest.mark.parametrize("ls", SPREADS)
def test_fit_recovers_a_spread_from_noisy_scans(ls):
    rng = np.random.default_rng(0)
    w = np.repeat([0.75e-3, 1e-3, 1.5e-3, 2e-3, 3e-3, 5e-3, 7e-3, 10e-3], 6)
    seen = ls.seen_width(w) + rng.normal(0, 0.03e-3, w.size)
    fit = fit_line_spread(w, seen)
    assert fit.n_scans == w.size and fit.rms_m < 0.05e-3
    assert fit.noise_m == pytest.approx(0.03e-3, rel=0.5)
    for v in (2e-3, 4e-3, 8e-3):  # what matters: the curve, not each constant
        assert fit.seen_width(v) == pytest.approx(ls.seen_width(v), abs=0.03e-3)
    table = fit.table()
    assert list(table["width mm"]) == pytest.approx([0.75, 1, 1.5, 2, 3, 5, 7, 10])
    assert table.loc[table["width mm"] >= 2, "calibrated error %"].abs().max() < 3


def test_fit_leaves_out_scans_without_a_width_and_bounds_the_resolution_by_them():
    ls = SPREADS[0]
    w = np.repeat([0.5e-3, 1e-3, 2e-3, 5e-3, 10e-3], 4)
    seen = ls.seen_width(w)
    seen[:3] = np.nan  # three of the four 0.5 mm scans gave no width
    fit = fit_line_spread(w, seen)
    assert fit.n_scans == w.size - 3 and fit.min_width_m == pytest.approx(1e-3)
    assert fit.resolution_m >= 1e-3 and np.isnan(fit.seen_m[0])


@pytest.mark.parametrize(
    ("widths", "seen", "match"),
    [
        ([1e-3, 2e-3], [2e-3], "one length"),
        ([1e-3, -2e-3, 3e-3], [2e-3, 3e-3, 4e-3], "'widths_m' must be finite and > 0"),
        ([1e-3, 2e-3, 3e-3], [2e-3, 0.0, 4e-3], "'seen_m' must be > 0"),
        ([1e-3, 1e-3, 3e-3, 3e-3], [2e-3, 2e-3, 4e-3, 4e-3], "three or more groove widths"),
        ([1e-3, 2e-3, 3e-3], [2e-3, np.nan, 4e-3], "three or more groove widths"),
    ],
)
def test_fit_rejects_bad_input(widths, seen, match):
    with pytest.raises(ValueError, match=match):
        fit_line_spread(widths, seen)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"scale_m": 0.0, "shape": 1.0}, "scale_m"), ({"scale_m": 1e-3, "shape": 9.0}, "'shape'"),
     ({"scale_m": 1e-3, "shape": 1.0, "offset_m": float("nan")}, "'offset_m'")],
)  # fmt: skip
def test_line_spread_rejects_bad_constants(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LineSpread(**kwargs)


def test_calibrate_width_reads_each_pass_and_keeps_the_reasons():
    ls = SPREADS[0]
    seen = WidthEstimate(None, (PassWidth(float(ls.seen_width(4e-3))), PassWidth(None, None,
                         "no dip: flat")), "half")  # fmt: skip
    cal = tactile.calibrate_width(seen, ls)
    assert cal.method == "calibrated" and cal.width_m == pytest.approx(4e-3)
    assert cal.passes[1].reason == "no dip: flat"
    low = tactile.calibrate_width(WidthEstimate(None, (PassWidth(1e-3),), "half"), ls)
    assert low.width_m is None and low.reason.startswith("below resolution: ")
    with pytest.raises(ValueError, match="method 'half'"):
        tactile.calibrate_width(WidthEstimate(None, (), "paper"), ls)
    with pytest.raises(TypeError, match="'line_spread' must be a LineSpread"):
        tactile.calibrate_width(seen, {"scale_m": 1e-3})


def test_estimate_width_calibrated_needs_a_line_spread_and_only_it_takes_one():
    from tests.test_geometry import scan_recording

    rec = scan_recording(0.004)
    ls = LineSpread(scale_m=0.2e-3, shape=2.0, noise_m=0.01e-3)  # a sharp spot: small correction
    half = tactile.estimate_width(rec, method="half")
    cal = tactile.estimate_width(rec, method="calibrated", line_spread=ls)
    each = [ls.groove_width(p.width_m)[0] for p in half.passes]
    assert cal.width_m == pytest.approx(np.mean(each))
    with pytest.raises(TypeError, match="needs 'line_spread'"):
        tactile.estimate_width(rec, method="calibrated")
    with pytest.raises(ValueError, match="applies to method='calibrated' only"):
        tactile.estimate_width(rec, method="half", line_spread=ls)


def test_calibrate_line_spread_names_a_scan_without_its_width():
    from tests.test_geometry import scan_recording

    with pytest.raises(ValueError, match="no calibration scans"):
        tactile.calibrate_line_spread([])
    with pytest.raises(ValueError, match="recording 's': no 'calibration_width_m'"):
        tactile.calibrate_line_spread([scan_recording(0.004)])


@pytest.fixture(scope="module")
def emulated_print():
    """Calibration scans of the emulated print at two spot apertures, and fresh scans to read."""
    from emulator.calibration import calibration_scans

    out = {}
    for na in (0.3, 0.5):
        physics = {"finger.proximity_numerical_aperture": na}
        cal = calibration_scans(seed=0, n_repeats=1, angles_deg=(0.0, 30.0), physics=physics)
        test = calibration_scans(seed=1, n_repeats=1, angles_deg=(15.0,), physics=physics)
        out[na] = (cal, test)
    return out


def test_calibration_scans_carry_what_a_lab_knows(emulated_print):
    from emulator.calibration import CALIBRATION_WIDTHS_MM

    cal, _ = emulated_print[0.5]
    assert len(cal) == 2 * len(CALIBRATION_WIDTHS_MM)
    widths = sorted({round(r.meta["calibration_width_m"] * 1e3, 3) for r in cal})
    assert widths == sorted(CALIBRATION_WIDTHS_MM)
    for r in cal:
        assert r.label == "crack" and r.meta["speed_m_s"] > 0
        assert 0 <= r.meta["crossing_angle_rad"] <= np.radians(30) + 1e-12
        assert "truth" not in r.meta  # the printed width and the angle only


def test_the_calibration_follows_the_spot_without_a_code_change(emulated_print):
    """Change the spot's aperture in the emulator: the fitted spread and the raw widths move,
    the calibrated widths stay on the grooves."""
    fits, raw, calibrated = {}, {}, {}
    for na, (cal, test) in emulated_print.items():
        fits[na] = tactile.calibrate_line_spread(cal)
        for r in test:
            w = round(r.meta["calibration_width_m"] * 1e3, 3)
            raw[na, w] = tactile.estimate_width(r, method="half").width_m
            calibrated[na, w] = tactile.estimate_width(r, method="calibrated",
                                                       line_spread=fits[na]).width_m  # fmt: skip
    # a wider aperture: a wider spread, a coarser resolution, wider raw widths
    assert fits[0.5].seen_width(2e-3) > fits[0.3].seen_width(2e-3) + 0.2e-3
    assert raw[0.5, 2.0] > 1.1 * raw[0.3, 2.0] and raw[0.3, 2.0] > 1.1 * 2e-3
    for na in fits:
        for w in (2.0, 3.0, 5.0, 7.0, 10.0):
            assert calibrated[na, w] == pytest.approx(w * 1e-3, rel=0.1), (na, w)
        assert fits[na].resolution_m < 2e-3
