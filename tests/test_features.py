"""cracklib.tactile.features: peak statistics, transforms, tables, CNN images, sweep, cache."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest
import pywt
from mounting import mounted

from cracklib.pipeline.cache import cache_params, cached_table
from cracklib.tactile import transforms as F
from cracklib.tactile.features import (
    PEAK_STATS,
    SENSOR_SUBSETS,
    TIME_STATS,
    feature_table,
    over_resting_level,
    resting_levels,
    rf_features,
    select_sensors,
    sensor_channels,
    time_features,
)
from cracklib.tactile.images import cnn_images, cnn_images_many
from cracklib.tactile.selection import wavelet_list, wavelet_sweep
from cracklib.tactile.signals import preprocess
from cracklib.tactile.transforms import (
    cwt_magnitude,
    dwt_coefficients,
    fft_magnitude,
    peak_stats,
    spectrogram_image,
)
from cracklib.types import CHANNELS, Recording


def make(kind="flat", *, n=2000, name="a", seed=0, label=None, channels=CHANNELS):
    """Flat with noise, or a dip (crack-like edge event) in the middle, 400 Hz."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 400.0
    event = np.exp(-(((t - t[-1] / 2) / 0.08) ** 2)) if kind == "dip" else 0.0
    chans = {c: 500 + rng.normal(0, 1, n) - 30 * event for c in channels}
    meta = {"acquisition_id": name}
    if label is not None:
        meta["label"] = label
    return Recording(t, chans, meta)


@pytest.fixture(scope="module")
def labelled():
    """16 preprocessed recordings: dips are cracks, flat ones are not."""
    recs = [
        make(
            "dip" if i % 2 else "flat",
            name=f"r{i:02d}",
            seed=i,
            label="crack" if i % 2 else "no_crack",
        )  # fmt: skip
        for i in range(16)
    ]
    return [preprocess(r) for r in recs]


# ---------------------------------------------------------------------------
# Peak statistics on hand-built spectra
# ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("feature", "expected"),
    [
        ([0, 3, 0, 1, 0, 2, 0], (3, 3.0, 1.0)),
        ([0, 1, 0], (1, 1.0, 1.0)),
        ([5, 4, 3, 2, 1], (0, 0.0, 0.0)),  # monotonic: no peak
        ([2, 2, 2, 2], (0, 0.0, 0.0)),  # constant
        ([0, 10, 0, 0.1, 0, 7, 0], (2, 10.0, 7.0)),  # 0.1 is below 5 % of the range
        ([-5, -1, -5, -3, -5], (2, -1.0, -3.0)),  # negative values
        ([0, 2, 2, 2, 0, 1, 0], (2, 2.0, 1.0)),  # a plateau is one peak
    ],
)
def test_peak_stats_exact(feature, expected):
    assert peak_stats(feature) == expected


def test_peak_stats_rule_scales_with_the_feature():
    x = np.array([0, 10, 0, 0.6, 0, 7, 0])
    assert peak_stats(x)[0] == 3 and peak_stats(x, rel_prominence=0.1)[0] == 2
    for scale in (1e-6, 1.0, 1e6):
        assert peak_stats(x * scale)[0] == 3


def test_peak_stats_on_a_spectrum_with_known_lines():
    t = np.arange(4000) / 800.0
    x = 3 * np.sin(2 * np.pi * 5 * t) + 2 * np.sin(2 * np.pi * 12 * t) + np.sin(2 * np.pi * 20 * t)
    f, mag = fft_magnitude(x, sample_rate_hz=800.0)
    n, top, low = peak_stats(mag)
    assert n == 3 and top == pytest.approx(3.0) and low == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("feature", "kwargs", "match"),
    [
        (np.ones((2, 3)), {}, "'feature' must be 1D"),
        ([0, np.nan, 1], {}, "'feature' contains NaN"),
        ([0, 1, 0], {"rel_prominence": 0}, "'rel_prominence' must be a finite number > 0"),
    ],
)
def test_peak_stats_bad_input(feature, kwargs, match):
    with pytest.raises(ValueError, match=match):
        peak_stats(feature, **kwargs)


# ---------------------------------------------------------------------------
# FFT, DWT, CWT, spectrogram
# ---------------------------------------------------------------------------
def test_fft_magnitude_amplitude_and_shape():
    t = np.arange(1600) / 800.0
    f, m = fft_magnitude(np.stack([np.sin(2 * np.pi * 4 * t), 0.5 * np.cos(2 * np.pi * 9 * t)]),
                         sample_rate_hz=800.0)  # fmt: skip
    assert f.shape == (801,) and m.shape == (2, 801) and f[-1] == 400.0
    assert f[np.argmax(m[0])] == 4.0 and m[0].max() == pytest.approx(1.0)
    assert f[np.argmax(m[1])] == 9.0 and m[1].max() == pytest.approx(0.5)
    with pytest.raises(ValueError, match="at least 2 samples"):
        fft_magnitude([1.0], sample_rate_hz=800.0)


def test_dwt_shapes_levels_and_determinism():
    x = np.random.default_rng(0).normal(size=4000)
    coeffs = dwt_coefficients(x)
    assert len(coeffs) == pywt.dwt_max_level(4000, 22) + 1 == 8  # db11: 7 levels
    ref = pywt.wavedec(x, "db11", level=7)
    for a, b in zip(coeffs, ref, strict=True):
        assert np.array_equal(a, b)
    assert [c.shape for c in dwt_coefficients(np.ones(64), wavelet="haar", level=3)] == [
        (8,), (8,), (16,), (32,)
    ]  # fmt: skip
    stacked = dwt_coefficients(np.stack([x, x]), wavelet="sym4")
    assert np.array_equal(stacked[0][0], stacked[0][1])
    assert len(dwt_coefficients(np.ones(20))) == 2  # shorter than the filter: still level 1
    with pytest.raises(ValueError, match="Invalid value for the 'wavelet' parameter"):
        dwt_coefficients(x, wavelet="cgau1")
    with pytest.raises(ValueError, match="'level' must be None or an integer >= 1"):
        dwt_coefficients(x, level=0)


def test_cwt_matches_pywt_at_the_full_rate():
    pr = preprocess(make("dip"), channels=("P",))
    mag, freqs, rate = cwt_magnitude(pr, n_scales=24, analysis_rate_hz=None)
    scales = pywt.frequency2scale("cgau1", freqs / 800.0)
    ref = np.abs(pywt.cwt(pr.derivative["P"], scales, "cgau1", method="fft")[0])
    assert rate == 800.0 and mag.shape == ref.shape == (24, pr.n_samples)
    np.testing.assert_allclose(mag, ref, rtol=0, atol=1e-12 * ref.max())


@pytest.mark.parametrize(("kind", "tol"), [("dip", 1e-3), ("flat", 1e-2)])
def test_decimated_cwt_is_the_full_rate_cwt_subsampled(kind, tol):
    pr = preprocess(make(kind, seed=4), channels=("P",))
    full, _, _ = cwt_magnitude(pr, n_scales=30, analysis_rate_hz=None)
    dec, freqs, rate = cwt_magnitude(pr, n_scales=30)
    assert rate == 200.0 and dec.shape == (30, -(-pr.n_samples // 4))
    assert freqs[0] == pytest.approx(30.0) and freqs[-1] == pytest.approx(1.0)
    assert np.max(np.abs(dec - full[:, ::4])) < tol * full.max()


def test_cwt_finds_the_frequency_and_is_deterministic():
    t = np.arange(3000) / 400.0
    rec = Recording(t, {"P": np.sin(2 * np.pi * 8 * t)}, {"acquisition_id": "s8"})
    pr = preprocess(rec, channels=("P",))
    # cgau1 is broad-band: with the sqrt(scale) weight its response to a sine
    # peaks ~15 % below the sine's frequency.
    for wavelet, rel in (("cgau1", 0.25), ("morl", 0.05), ("cmor1.5-1.0", 0.05)):
        mag, freqs, _ = cwt_magnitude(pr, wavelet=wavelet, n_scales=60)
        profile = mag[:, 300:-300].mean(axis=1)
        assert freqs[np.argmax(profile)] == pytest.approx(8.0, rel=rel)
        assert np.array_equal(mag, cwt_magnitude(pr, wavelet=wavelet, n_scales=60)[0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"wavelet": "db11"}, "Invalid value for the 'wavelet' parameter"),
        ({"wavelet": "cmor"}, "needs its parameters"),
        ({"wavelet": "cgau9"}, "Allowed values are 'cgau1'.*but got 'cgau9'"),
        ({"wavelet": "cmor1.5"}, "'cmor1.5' is not a valid continuous wavelet"),
        ({"freq_range_hz": (30.0, 1.0)}, "'freq_range_hz' must satisfy 0 < low < high"),
        ({"freq_range_hz": (1.0, 120.0)}, "'freq_range_hz' must satisfy"),
        ({"analysis_rate_hz": 50.0}, "'analysis_rate_hz' must stay above twice"),
        ({"n_scales": 0}, "'n_scales' must be an integer >= 1"),
    ],
)
def test_cwt_bad_options(kwargs, match):
    pr = preprocess(make(), channels=("P",))
    with pytest.raises(ValueError, match=match):
        cwt_magnitude(pr, **kwargs)


def test_spectrogram_image_range_and_orientation():
    t = np.arange(2000) / 400.0
    rec = Recording(t, {"P": np.sin(2 * np.pi * 10 * t)}, {"acquisition_id": "s"})
    img = spectrogram_image(preprocess(rec, channels=("P",)))
    assert img.shape == (17, 118) and img.min() == 0.0 and img.max() == 1.0
    row = np.argmax(img[:, 50])  # row 0 is 50 Hz, rows step 100 / 32 Hz downwards
    assert 50 - row * 100 / 32 == pytest.approx(10.0, abs=100 / 32)
    zero = Recording(t, {"P": np.full(2000, 3.0)}, {"acquisition_id": "z"})
    assert not spectrogram_image(preprocess(zero, channels=("P",))).any()


def test_spectrogram_too_short_names_recording():
    pr = preprocess(make(n=40, name="tiny"), channels=("P",))
    with pytest.raises(ValueError, match="recording 'tiny': too short for the spectrogram"):
        spectrogram_image(pr)


# ---------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("subset", list(SENSOR_SUBSETS))
def test_every_sensor_subset_gives_exactly_its_columns(subset, labelled):
    chans = SENSOR_SUBSETS[subset]
    rf = rf_features(labelled[:3], sensors=subset)
    expected = [f"{c}_{p}_{s}" for c in chans for p in ("fft", "dwt") for s in PEAK_STATS]
    assert rf.columns.tolist() == [*expected, "label"]
    assert rf.index.tolist() == ["r00", "r01", "r02"] and rf.index.name == "acquisition_id"
    tf = time_features(labelled[:3], sensors=subset)
    assert tf.columns.tolist() == [*[f"{c}_{s}" for c in chans for s in TIME_STATS], "label"]
    # Selecting from the full table is the same as computing the subset.
    full = feature_table(labelled[:3])
    pd.testing.assert_frame_equal(select_sensors(full, subset), rf)


def test_table_types_labels_and_recordings_in(labelled):
    table = rf_features(labelled[:4])
    assert table["P_fft_n_peaks"].dtype.kind == "i" and table["P_dwt_max_peak"].dtype.kind == "f"
    assert table.label.tolist() == ["no_crack", "crack", "no_crack", "crack"]
    unlabelled = rf_features(make("dip", name="u"), sensors="P")
    assert "label" not in unlabelled.columns and unlabelled.index.tolist() == ["u"]
    # A raw recording gives the same row as its default preprocessing.
    rec = make("dip", name="same", seed=9)
    pd.testing.assert_frame_equal(rf_features(rec), rf_features(preprocess(rec)))


def test_features_tell_a_dip_from_flat(labelled):
    table = rf_features(labelled, sensors="P")
    crack = table[table.label == "crack"]
    flat = table[table.label == "no_crack"]
    assert crack.P_fft_max_peak.min() > flat.P_fft_max_peak.max()


def test_other_wavelets_and_sensor_lists(labelled):
    a = rf_features(labelled[:2], sensors=["P", "D1"], wavelet="haar")
    assert a.columns[0] == "P_fft_n_peaks" and a.columns[6] == "D1_fft_n_peaks"
    assert not a.equals(rf_features(labelled[:2], sensors=["P", "D1"]))


@pytest.mark.parametrize(
    ("sensors", "match"),
    [
        ("D4", "Invalid value for the 'sensors' parameter"),
        (["P", "P"], "must not repeat a channel"),
        ([], "must name at least one channel"),
    ],
)
def test_bad_sensors(sensors, match):
    with pytest.raises(ValueError, match=match):
        sensor_channels(sensors)


def test_table_bad_inputs_name_the_recording(labelled):
    partial = preprocess(make(name="only-p"), channels=("P",))
    with pytest.raises(ValueError, match="recording 'only-p': missing processed channel"):
        rf_features([partial], sensors="D2,3+P")
    with pytest.raises(ValueError, match="recording 'raw-d3': missing channel"):
        rf_features(make(name="raw-d3", channels=("D1", "D2", "P")))
    with pytest.raises(ValueError, match="unique acquisition ids; repeated: \\['r00'\\]"):
        rf_features([labelled[0], labelled[0]])
    with pytest.raises(TypeError, match="expected a Recording"):
        rf_features("r00")
    with pytest.raises(ValueError, match="'table' has no columns for channel"):
        select_sensors(feature_table(labelled[:1], channels="P"), "D1,2+P")


def test_resting_level_is_the_rest_before_the_scan():
    t = np.arange(2400) / 400.0  # 2 s at rest, then a 30-count step over a groove
    rec = Recording(t, {"P": 600.0 + 0.5 * np.sin(40 * t) - 300.0 * (t > 2.5),
                        "D1": -5.0 + 0 * t}, {"acquisition_id": "s"})  # fmt: skip
    levels = resting_levels(rec, channels=("P", "D1"))
    assert levels.index.tolist() == ["s"] and levels.columns.tolist() == ["P", "D1"]
    assert levels.loc["s", "P"] == pytest.approx(600.0, abs=1.0)  # the groove is not the rest
    assert np.isnan(levels.loc["s", "D1"])  # a signed channel has no level to divide by
    assert resting_levels(rec, channels=("P",), resting_s=5.0).loc["s", "P"] < 590.0
    with pytest.raises(ValueError, match="'resting_s'"):
        resting_levels(rec, resting_s=0.0)


def test_peak_heights_over_the_resting_level_do_not_see_the_mounting():
    """A mounting's gain scales every count of a channel: over the rest, nothing moves."""
    recs = [make("dip" if i % 2 else "flat", name=f"g{i}", seed=i) for i in range(4)]
    gains = {"D1": 0.6, "D2": 1.7, "D3": 1.0, "P": 0.45}
    plain = [feature_table(recs), resting_levels(recs)]
    through = [mounted(r, gains) for r in recs]
    seen = [feature_table(through), resting_levels(through)]
    assert not np.allclose(plain[0].to_numpy(float), seen[0].to_numpy(float))  # counts move
    a, b = over_resting_level(*plain), over_resting_level(*seen)
    np.testing.assert_allclose(a.to_numpy(float), b.to_numpy(float), rtol=1e-9)
    heights = [c for c in a.columns if c.endswith("_peak")]
    counts = [c for c in a.columns if c.endswith("_n_peaks")]
    assert len(heights) == 16 and len(counts) == 8
    assert (a[counts] == plain[0][counts]).all().all()  # the peak counts stay as they were
    np.testing.assert_allclose(a["P_fft_max_peak"], plain[0]["P_fft_max_peak"] / plain[1]["P"])


def test_over_resting_level_names_what_it_cannot_divide():
    recs = [make(name="a"), make("dip", name="b", seed=1)]
    table, levels = feature_table(recs), resting_levels(recs)
    with pytest.raises(ValueError, match="no resting level for 1 acquisition.*'b'"):
        over_resting_level(table, levels.loc[["a"]])
    bad = levels.copy()
    bad.loc["b", "D2"] = np.nan
    with pytest.raises(ValueError, match="channel 'D2' of recording 'b' has no positive"):
        over_resting_level(table, bad)
    with pytest.raises(ValueError, match="no column for channel 'P'"):
        over_resting_level(table, levels.drop(columns="P"))
    only_d = select_sensors(table, "D1,2,3")  # a subset needs only its own channels' levels
    assert over_resting_level(only_d, levels.drop(columns="P")).shape == only_d.shape


def test_time_features_on_constant_and_sine():
    t = np.arange(2000) / 400.0
    a_, f_ = 2.0, 4.0
    recs = [
        Recording(t, {"P": np.full(2000, 7.0)}, {"acquisition_id": "const"}),
        Recording(t, {"P": a_ * np.sin(2 * np.pi * f_ * t)}, {"acquisition_id": "sine"}),
    ]
    table = time_features(recs, sensors="P")
    const, sine = table.loc["const"], table.loc["sine"]
    assert const.P_mav == pytest.approx(7.0) and const.P_rms == pytest.approx(7.0)
    assert const.P_std == pytest.approx(0.0, abs=1e-9) and const.P_wl == pytest.approx(0, abs=1e-9)
    assert const.P_ptp == pytest.approx(0.0, abs=1e-9) and const.P_n_zero_crossings == 0
    duration = 1999 / 400.0
    assert sine.P_mav == pytest.approx(2 * a_ / np.pi, rel=0.01)
    assert sine.P_std == pytest.approx(a_ / np.sqrt(2), rel=0.01)
    assert sine.P_rms == pytest.approx(a_ / np.sqrt(2), rel=0.01)
    assert sine.P_wl == pytest.approx(4 * a_ * f_ * duration, rel=0.01)
    assert sine.P_ptp == pytest.approx(2 * a_, rel=0.01)
    assert sine.P_n_zero_crossings == pytest.approx(2 * f_ * duration, abs=1)
    with pytest.raises(ValueError, match="'hysteresis' must be below 1"):
        time_features(recs, sensors="P", hysteresis=1.5)


# ---------------------------------------------------------------------------
# CNN images
# ---------------------------------------------------------------------------
def test_cnn_images_shape_range_and_content(labelled):
    img = cnn_images(labelled[1], channels="D2,3+P")
    assert img.shape == (3, 2, 150, 150) and img.dtype == np.float32
    assert img.min() == 0.0 and img.max() == 1.0
    for i in range(3):
        for j in range(2):
            assert img[i, j].min() == 0.0 and img[i, j].max() == 1.0
    flat = cnn_images(labelled[0], channels="D2,3+P")
    # A dip lights the middle columns of the CWT image; flat noise spreads over time.
    dip_cols, flat_cols = img[2, 0].mean(axis=0), flat[2, 0].mean(axis=0)
    assert 65 <= np.argmax(dip_cols) <= 85
    assert dip_cols.max() / np.median(dip_cols) > 2 * flat_cols.max() / np.median(flat_cols)
    assert np.array_equal(img, cnn_images(labelled[1], channels=("D2", "D3", "P")))


def test_cnn_images_channel_order_and_many(labelled):
    both = cnn_images(labelled[1], channels=("P", "D1"))
    assert np.array_equal(both[0], cnn_images(labelled[1], channels=("P",))[0])
    many = cnn_images_many(labelled[:3], channels="P", size=64)
    assert many.shape == (3, 1, 2, 64, 64)
    np.testing.assert_allclose(many[1], cnn_images(labelled[1], channels="P", size=64), atol=0)


def test_cnn_images_bad_inputs(labelled):
    partial = preprocess(make(name="cnn-p"), channels=("P",))
    with pytest.raises(ValueError, match="recording 'cnn-p': missing processed channel"):
        cnn_images(partial, channels="D1,2+P")
    with pytest.raises(TypeError, match="'processed' must be a ProcessedRecording"):
        cnn_images(make(), channels="P")
    with pytest.raises(ValueError, match="'size' must be an integer >= 2"):
        cnn_images(labelled[0], size=1)
    with pytest.raises(ValueError, match="'cwt_rate_hz' must stay above twice"):
        cnn_images(labelled[0], cwt_rate_hz=40.0)
    short = preprocess(make(n=60, name="cnn-short"), channels=("P",))
    with pytest.raises(ValueError, match="recording 'cnn-short': too short for the spectrogram"):
        cnn_images(short, channels="P")


# ---------------------------------------------------------------------------
# Wavelet sweep
# ---------------------------------------------------------------------------
def test_wavelet_lists():
    discrete = wavelet_list("discrete")
    assert len(discrete) == 106 and "db11" in discrete and "dmey" in discrete
    few = wavelet_list("discrete", max_wavelets_per_family=2)
    assert few[:3] == ["haar", "db1", "db2"] and "db11" in few
    assert {F._family(w) for w in few} == set(F.DISCRETE_FAMILIES)
    continuous = wavelet_list("continuous")
    assert len(continuous) == 27 and "cgau1" in continuous
    for name in continuous:
        pywt.ContinuousWavelet(name)  # every name is valid, with parameters where needed
    assert wavelet_list("continuous", families="cgau", max_wavelets_per_family=1) == ["cgau1"]
    with pytest.raises(ValueError, match="Invalid value for the 'families' parameter"):
        wavelet_list("discrete", families=["cgau"])
    with pytest.raises(ValueError, match="Invalid value for the 'kind' parameter"):
        wavelet_list("wavelet")


def test_discrete_sweep_ranks_and_is_reproducible(labelled):
    from sklearn.ensemble import RandomForestClassifier

    clf = RandomForestClassifier(n_estimators=10, random_state=0)
    kw = dict(families=["haar", "db"], max_wavelets_per_family=1, sensors="P", cv=4,
              classifier=clf, rng=1, progress=False)  # fmt: skip
    res = wavelet_sweep(labelled, **kw)
    assert res.columns.tolist() == [
        "rank", "wavelet", "family", "f1_mean", "f1_std",
        "accuracy_mean", "accuracy_std", "n_features",
    ]  # fmt: skip
    assert set(res.wavelet) == {"haar", "db1", "db11"} and res["rank"].tolist() == [1, 2, 3]
    assert res.f1_mean.is_monotonic_decreasing and (res.n_features == 6).all()
    assert res.f1_mean.iloc[0] == 1.0
    pd.testing.assert_frame_equal(res, wavelet_sweep(labelled, **kw))
    # Folds fitted in two processes: the same table.
    pd.testing.assert_frame_equal(res, wavelet_sweep(labelled, **kw, n_jobs=2))
    no_fft = wavelet_sweep(labelled, **{**kw, "families": ["haar"]}, with_fft=False)
    assert no_fft.n_features.tolist() == [3]


def test_continuous_sweep_default_classifier(labelled):
    res = wavelet_sweep(labelled, kind="continuous", families=["cgau", "mexh"],
                        max_wavelets_per_family=1, sensors="P", cv=3, rng=0, n_scales=16,
                        progress=False)  # fmt: skip
    assert res.wavelet.tolist() in (["cgau1", "mexh"], ["mexh", "cgau1"])
    assert (res.n_features == 3 + 6).all() and res.f1_mean.max() == 1.0


def test_sweep_bad_inputs(labelled):
    unlabelled = [preprocess(make(name=f"u{i}", seed=i)) for i in range(2)]
    with pytest.raises(ValueError, match="recording 'u0': the sweep needs a label"):
        wavelet_sweep(unlabelled, families="haar", progress=False)
    with pytest.raises(ValueError, match="'cv' = 10 folds need at least 10 recordings"):
        wavelet_sweep(labelled, families="haar", cv=10, progress=False)
    with pytest.raises(ValueError, match="'n_jobs' must be None, -1 or a positive int"):
        wavelet_sweep(labelled, families="haar", n_jobs=0, progress=False)


# ---------------------------------------------------------------------------
# Cache
# ---------------------------------------------------------------------------
def test_cached_table_round_trip_and_key(tmp_path, labelled):
    calls = []

    def compute():
        calls.append(1)
        return rf_features(labelled[:3], sensors="D1,2+P")

    key = cache_params(labelled[:3], table="rf", sensors="D1,2+P", wavelet="db11")
    first = cached_table(key, compute, folder=tmp_path)
    second = cached_table(key, compute, folder=tmp_path)
    assert len(calls) == 1
    pd.testing.assert_frame_equal(first, second)
    assert [p.name.split("-")[0] for p in tmp_path.iterdir()] == ["rf"]
    other = cache_params(labelled[:3], table="rf", sensors="D1,2+P", wavelet="haar")
    cached_table(other, compute, folder=tmp_path)
    assert len(calls) == 2 and len(list(tmp_path.iterdir())) == 2
    assert cache_params("abc", table="rf")["dataset_key"] == "abc"
    # recordings are keyed by their contents: the same ids with another label or other
    # samples (another seed of an emulated data set) are another table
    assert cache_params(labelled[:1], table="rf") == cache_params(labelled[:1], table="rf")
    assert cache_params(["r00"], table="rf") != cache_params(labelled[:1], table="rf")
    relabelled = dataclasses.replace(
        labelled[0],
        meta={
            **labelled[0].meta,
            "label": "no_crack" if labelled[0].label == "crack" else "crack",
        },
    )
    shifted = dataclasses.replace(labelled[0], derivative={
        k: v + 1.0 for k, v in labelled[0].derivative.items()})  # fmt: skip
    for other in (relabelled, shifted):
        assert other.name == labelled[0].name
        assert cache_params([other], table="rf") != cache_params(labelled[:1], table="rf")


def test_cached_table_write_is_atomic(tmp_path, monkeypatch):
    def broken(self, *args, **kwargs):
        raise KeyboardInterrupt  # killed half-way through writing

    monkeypatch.setattr(pd.DataFrame, "to_parquet", broken)
    with pytest.raises(KeyboardInterrupt):
        cached_table({"table": "x"}, lambda: pd.DataFrame({"a": [1]}), folder=tmp_path)
    assert list(tmp_path.iterdir()) == []  # neither the table nor a temporary file


def test_cached_table_bad_inputs(tmp_path):
    with pytest.raises(TypeError, match="'compute_fn' must return a DataFrame"):
        cached_table({"table": "x"}, lambda: [1], folder=tmp_path)
    with pytest.raises(TypeError, match="'key_params' must be a mapping"):
        cached_table("x", lambda: None, folder=tmp_path)
    with pytest.raises(ValueError, match="'table' must be a short alphanumeric name"):
        cache_params("k", table="../x")
