"""cracklib.tactile.signals: resampling, Butterworth filtering, derivative, bad inputs."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cracklib.tactile.signals import ProcessedRecording, butter_sos, preprocess, preprocess_many
from cracklib.types import CHANNELS, Recording


def make(signal=None, *, n=2000, rate_hz=400.0, name="rec-1", jitter_s=0.0, seed=0, **meta):
    """A 4-channel recording; ``signal(t)`` fills every channel (noise if None)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate_hz
    if jitter_s:
        t = t + rng.uniform(-jitter_s, jitter_s, n)
    chans = {c: (signal(t) if signal else rng.normal(0, 1, n)) for c in CHANNELS}
    return Recording(t, chans, {"acquisition_id": name, **meta})


def amplitude(t, x, f_hz):
    """Least-squares amplitude of the f_hz component (interior samples only)."""
    keep = slice(len(t) // 10, -len(t) // 10)
    a = np.column_stack([np.sin(2 * np.pi * f_hz * t), np.cos(2 * np.pi * f_hz * t)])[keep]
    coef, *_ = np.linalg.lstsq(a, x[keep], rcond=None)
    return float(np.hypot(*coef))


def test_10_hz_passes_within_1_percent():
    pr = preprocess(make(lambda t: 2.0 * np.sin(2 * np.pi * 10 * t + 0.3)))
    for c in CHANNELS:
        assert amplitude(pr.t_s, pr.filtered[c], 10) == pytest.approx(2.0, rel=0.01)
        # The derivative of A sin(2 pi f t) has amplitude 2 pi f A.
        assert amplitude(pr.t_s, pr.derivative[c], 10) == pytest.approx(
            2 * np.pi * 10 * 2.0, rel=0.01
        )


def test_100_hz_attenuated_by_more_than_40_db():
    pr = preprocess(make(lambda t: np.sin(2 * np.pi * 100 * t + 0.7)))
    for c in CHANNELS:
        gain = amplitude(pr.t_s, pr.filtered[c], 100)
        assert 20 * np.log10(gain) < -40


def test_derivative_of_a_ramp_is_its_slope():
    pr = preprocess(make(lambda t: 3.0 * t - 1.0))
    inner = slice(200, -200)  # sosfiltfilt's edge transient decays over ~0.2 s
    for c in CHANNELS:
        np.testing.assert_allclose(pr.derivative[c][inner], 3.0, rtol=1e-6)
        assert np.median(pr.derivative[c]) == pytest.approx(3.0, rel=1e-9)
        np.testing.assert_allclose(pr.filtered[c][inner], 3.0 * pr.t_s[inner] - 1.0, atol=1e-6)


def test_constant_gives_zero_derivative():
    pr = preprocess(make(lambda t: np.full_like(t, 512.0)))
    np.testing.assert_allclose(pr.filtered["P"], 512.0)
    np.testing.assert_allclose(pr.derivative["P"], 0.0, atol=1e-9)


def test_jittered_400_hz_is_resampled_to_exactly_800_hz():
    rec = make(n=1000, jitter_s=0.4e-3)  # +-0.4 ms on a 2.5 ms step
    pr = preprocess(rec)
    assert pr.sample_rate_hz == 800.0
    np.testing.assert_allclose(np.diff(pr.t_s), 1 / 800, rtol=0, atol=1e-12)
    assert pr.t_s[0] == rec.t_s[0] and pr.t_s[-1] <= rec.t_s[-1] < pr.t_s[-1] + 1 / 800
    assert pr.n_samples == int(np.floor((rec.t_s[-1] - rec.t_s[0]) * 800 + 1e-9)) + 1


def test_linear_interpolation_is_exact_on_a_line():
    rec = make(lambda t: 5.0 * t, n=1000, jitter_s=0.5e-3)
    pr = preprocess(rec, channels=("P",))
    inner = slice(100, -100)
    np.testing.assert_allclose(pr.filtered["P"][inner], 5.0 * pr.t_s[inner], atol=1e-6)


def test_meta_and_outputs():
    rec = make(name="m", label="crack", surface_id="s1")
    pr = preprocess(rec, channels=("D2", "P"), target_rate_hz=1000.0)
    assert isinstance(pr, ProcessedRecording)
    assert pr.channels == ("D2", "P") and pr.name == "m" and pr.label == "crack"
    assert pr.meta["surface_id"] == "s1" and pr.sample_rate_hz == 1000.0
    assert pr.cutoff_hz == 30.0
    assert pr.stack(["P", "D2"]).shape == (2, pr.n_samples)
    assert pr.stack(["P"], which="filtered").shape == (1, pr.n_samples)


def test_input_not_modified_and_deterministic():
    rec = make(seed=3)
    before = {c: v.copy() for c, v in rec.channels.items()}
    t_before = rec.t_s.copy()
    a, b = preprocess(rec), preprocess(rec)
    assert np.array_equal(rec.t_s, t_before)
    for c in CHANNELS:
        assert np.array_equal(rec.channels[c], before[c])
        assert np.array_equal(a.derivative[c], b.derivative[c])


def test_preprocess_many_matches_preprocess():
    recs = [make(name=f"r{i}", seed=i) for i in range(3)]
    many = preprocess_many(recs, channels=("P",))
    assert [p.name for p in many] == ["r0", "r1", "r2"]
    for r, p in zip(recs, many, strict=True):
        assert np.array_equal(preprocess(r, channels=("P",)).derivative["P"], p.derivative["P"])
    assert preprocess_many(many[0])[0] is many[0]  # processed ones pass through


def test_butter_sos():
    sos = butter_sos(cutoff_hz=30.0, sample_rate_hz=800.0, order=6)
    assert sos.shape == (3, 6)
    with pytest.raises(ValueError, match="'cutoff_hz' must be below the Nyquist"):
        butter_sos(cutoff_hz=400.0, sample_rate_hz=800.0)
    with pytest.raises(ValueError, match="'order' must be an integer >= 1"):
        butter_sos(cutoff_hz=30.0, sample_rate_hz=800.0, order=0)


# ---------------------------------------------------------------------------
# Bad inputs: every error names the recording
# ---------------------------------------------------------------------------
def _with(rec, *, t=None, **channels):
    chans = dict(rec.channels)
    chans.update(channels)
    return Recording(rec.t_s if t is None else t, chans, rec.meta)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_values_raise(bad):
    rec = make(name="bad-values")
    p = rec.channels["P"].copy()
    p[10] = bad
    with pytest.raises(ValueError, match="recording 'bad-values': channel 'P' holds NaN or inf"):
        preprocess(_with(rec, P=p))


def test_missing_channel_raises():
    rec = make(name="no-d3")
    rec = Recording(rec.t_s, {c: rec.channels[c] for c in ("D1", "D2", "P")}, rec.meta)
    with pytest.raises(ValueError, match="recording 'no-d3': missing channel"):
        preprocess(rec)
    assert preprocess(rec, channels=("D1", "P")).channels == ("D1", "P")


def test_non_monotonic_time_raises():
    rec = make(name="backwards")
    t = rec.t_s.copy()
    t[[5, 6]] = t[[6, 5]]
    with pytest.raises(ValueError, match="recording 'backwards': the time column is not strictly"):
        preprocess(_with(rec, t=t))
    t = rec.t_s.copy()
    t[7] = np.nan
    with pytest.raises(ValueError, match="recording 'backwards': the time column holds NaN"):
        preprocess(_with(rec, t=t))


@pytest.mark.parametrize("n", [2, 5, 8])
def test_too_short_raises(n):
    with pytest.raises(ValueError, match="recording 'short': too short for the filter"):
        preprocess(make(n=n, name="short"))


def test_single_sample_raises():
    rec = Recording(np.zeros(1), {c: np.zeros(1) for c in CHANNELS}, {"acquisition_id": "one"})
    with pytest.raises(ValueError, match="recording 'one': too short"):
        preprocess(rec, channels=CHANNELS)


def test_just_long_enough_passes():
    # 9 samples at 400 Hz -> 17 at 800 Hz > padlen 15.
    assert preprocess(make(n=9, name="ok")).n_samples == 17


@pytest.mark.parametrize("rate_hz", [50.0, 60.0])
def test_low_sample_rate_raises(rate_hz):
    # From the time column ...
    with pytest.raises(ValueError, match=f"recording 'slow': sample rate {rate_hz:g} Hz is too"):
        preprocess(make(n=400, rate_hz=rate_hz, name="slow"))
    # ... and from the metadata, which the time column does not override.
    rec = make(n=400, name="slow", sample_rate_hz=rate_hz)
    with pytest.raises(ValueError, match="recording 'slow': sample rate"):
        preprocess(rec)


def test_cutoff_at_target_nyquist_raises():
    with pytest.raises(ValueError, match="'cutoff_hz' must be below the Nyquist frequency of"):
        preprocess(make(), target_rate_hz=60.0)
    with pytest.raises(ValueError, match="'target_rate_hz' must be a finite number > 0"):
        preprocess(make(), target_rate_hz=-800.0)


def test_wrong_types_raise():
    with pytest.raises(TypeError, match="'recording' must be a Recording"):
        preprocess(np.zeros(10))
    with pytest.raises(ValueError, match="'channels' must name at least one channel"):
        preprocess(make(), channels=())


def test_stack_missing_channel_names_recording():
    pr = preprocess(make(name="pr"), channels=("P",))
    with pytest.raises(ValueError, match="recording 'pr': missing processed channel"):
        pr.stack(["D1"])


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(min_value=9, max_value=600),
    jitter=st.floats(min_value=0.0, max_value=1.0e-3),
    rate=st.sampled_from([100.0, 400.0, 1000.0]),
)
def test_grid_is_uniform_and_inside_the_span(n, jitter, rate):
    rng = np.random.default_rng(n)
    t = np.arange(n) / rate + rng.uniform(0, jitter * 100 / rate, n)
    t = np.maximum.accumulate(t) + np.arange(n) * 1e-9
    rec = Recording(t, {"P": rng.normal(size=n)}, {"acquisition_id": "h"})
    try:
        pr = preprocess(rec, channels=("P",))
    except ValueError as err:
        assert "too short for the filter" in str(err)
        return
    np.testing.assert_allclose(np.diff(pr.t_s), 1 / 800, atol=1e-12)
    assert pr.t_s[0] == t[0] and pr.t_s[-1] <= t[-1] + 1e-9
    assert np.all(np.isfinite(pr.derivative["P"]))
