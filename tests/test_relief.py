"""The print's micro-relief and the 0.17 sensor mechanisms: physics pinned, not numbers."""

import dataclasses

import numpy as np
import pytest
from scipy.signal import welch

from emulator import acquire
from emulator.finger import FingerSensor, line_trajectory, load_params
from emulator.relief import line_spectrum, print_params, print_relief
from emulator.tiles import build_tile

RELIEF = {"rms_m": 20e-6, "length_m": 0.3e-3, "smoothness": 0.8, "cutoff_m": 10e-6}


def along_line(relief, speed_m_s, *, fs=400.0, duration_s=40.0, v_m=0.01):
    """The relief under a tip moving along u at a speed, sampled at fs."""
    t = np.arange(int(duration_s * fs)) / fs
    uv = np.column_stack([0.001 + speed_m_s * t, np.full(len(t), v_m)])
    return relief.height_at(uv)


def test_the_relief_has_its_rms_and_is_the_same_at_the_same_points():
    relief = print_relief(**RELIEF, n_modes=256, rng=3)
    assert relief.rms_m == pytest.approx(RELIEF["rms_m"])
    h = np.concatenate([along_line(relief, 5e-3, v_m=v, duration_s=10) for v in (0.01, 0.03)])
    assert 0.7 * RELIEF["rms_m"] < h.std() < 1.3 * RELIEF["rms_m"]
    again = print_relief(**RELIEF, n_modes=256, rng=3)
    np.testing.assert_array_equal(along_line(again, 5e-3), along_line(relief, 5e-3))
    other = print_relief(**RELIEF, n_modes=256, rng=4)
    assert not np.allclose(along_line(other, 5e-3), along_line(relief, 5e-3))
    flat = print_relief(**{**RELIEF, "rms_m": 0.0}, n_modes=16, rng=0)
    assert not along_line(flat, 5e-3, duration_s=1).any()


def test_a_line_cut_follows_its_spectrum():
    """Welch of the relief along a line against the projected 2D spectrum (ensemble of prints)."""
    speed, fs = 5e-3, 400.0
    acc = []
    for seed in range(12):
        h = along_line(print_relief(**RELIEF, n_modes=256, rng=seed), speed, fs=fs)
        f, p = welch(h, fs=fs, nperseg=512)
        acc.append(p)
    p = np.mean(acc, axis=0)
    k = 2 * np.pi * f / speed  # rad/m
    expected = (
        line_spectrum(
            k, **{k_: v for k_, v in RELIEF.items() if k_ != "rms_m"}, rms_m=RELIEF["rms_m"]
        )
        * 2
        * np.pi
        / speed
    )  # per Hz
    band = (f >= 2) & (f <= 60)
    ratio_db = 10 * np.log10(p[band] / expected[band])  # both one-sided, integrals = variance
    assert np.median(np.abs(ratio_db)) < 1.5, ratio_db
    # Red: the power falls with frequency, by more than 4 dB an octave above the knee.
    lo, hi = p[(f >= 5) & (f < 10)].mean(), p[(f >= 20) & (f < 40)].mean()
    assert 10 * np.log10(lo / hi) > 8.0


def test_the_relief_in_time_scales_with_the_speed():
    """The same print scanned twice as fast: the same power at twice the frequencies."""
    relief = print_relief(**RELIEF, n_modes=256, rng=1)
    f, slow = welch(along_line(relief, 2.5e-3, duration_s=80), fs=400.0, nperseg=1024)
    _, fast = welch(along_line(relief, 5e-3, duration_s=40), fs=400.0, nperseg=1024)

    def median_frequency(p):
        c = np.cumsum(p)
        return float(np.interp(0.5 * c[-1], c, f))

    assert median_frequency(fast) == pytest.approx(2 * median_frequency(slow), rel=0.15)
    assert fast.sum() == pytest.approx(slow.sum(), rel=0.25)  # the same variance


def test_bad_relief_options_are_named():
    with pytest.raises(ValueError, match="length_m"):
        print_relief(**{**RELIEF, "length_m": 0.0})
    with pytest.raises(ValueError, match="n_modes"):
        print_relief(**RELIEF, n_modes=0)
    assert set(print_params()) >= {"relief_rms_m", "relief_length_m", "relief_modes"}


def test_every_tile_carries_its_own_relief_and_p_sees_it_where_d_does_not():
    """Weight mode: the relief lifts the tip (P moves, locked to x); the force stays the weight."""
    params, setups = load_params()
    surface = build_tile("rig-flat", px_per_m=2000)
    assert surface.relief is not None and build_tile("flat", px_per_m=2000).relief is not None
    smooth = dataclasses.replace(surface, relief=None)
    setup = dataclasses.replace(setups["rig2020"], noise_sd_counts=(0.0,) * 4,
                                noise_red_sd_counts=(0.0,) * 4, led_drift_rel_sd=0.0)  # fmt: skip
    sensor = FingerSensor(params, setup, rng=0)
    t, uv, z = line_trajectory((0.015, 0.03), (0.035, 0.03), speed_m_s=setup.scan_speed_m_s,
                               tip_z_m=acquire.scan_height_m(sensor))  # fmt: skip
    a = sensor.measure(surface, t_s=t, tip_uv_m=uv, tip_z_m=z, rng=1, heading_rad=0.0)
    b = sensor.measure(smooth, t_s=t, tip_uv_m=uv, tip_z_m=z, rng=1, heading_rad=0.0)
    lift = a["tip_height_m"] - b["tip_height_m"]
    assert 5e-6 < lift.std() < 60e-6
    assert np.ptp(a["P"]) > np.ptp(b["P"]) + 5  # P reads the relief
    np.testing.assert_allclose(a["normal_force_n"], b["normal_force_n"])  # the weight, still
    np.testing.assert_array_equal(a["D1"], b["D1"])  # and the same D


def test_the_mountings_compliance_trails_the_tip_and_ramps_the_reversal():
    """rig2020: the tip lags the recorded x by mu_k W / k_mount; the friction reverses over it."""
    params, setups = load_params()
    s = setups["rig2020"]
    surface = dataclasses.replace(build_tile("rig-flat", px_per_m=2000), relief=None)
    quiet = dict(noise_sd_counts=(0.0,) * 4, noise_red_sd_counts=(0.0,) * 4)
    out = {}
    for k in (s.mount_stiffness_n_per_m, 0.0):
        sensor = FingerSensor(params, dataclasses.replace(s, mount_stiffness_n_per_m=k, **quiet),
                              rng=0)  # fmt: skip
        t, uv, z = line_trajectory(
            (0.015, 0.03),
            (0.03, 0.03),
            speed_m_s=s.scan_speed_m_s,
            tip_z_m=acquire.scan_height_m(sensor),
            return_pass=True,
        )
        out[k] = sensor.measure(surface, t_s=t, tip_uv_m=uv, tip_z_m=z, rng=1, heading_rad=0.0)
    k_m = s.mount_stiffness_n_per_m
    mu_w = sensor.params.friction_kinetic * s.weight_n
    f = out[k_m]["tangential_force_n"][:, 1]
    turn = int(np.argmax(uv[:, 0]))
    # Steady sliding: the full kinetic friction either way.
    assert np.median(f[turn // 4 : turn // 2]) == pytest.approx(-mu_w, rel=0.05)
    assert np.median(f[turn + turn // 4 : turn + turn // 2]) == pytest.approx(mu_w, rel=0.05)

    def reversal_s(force):  # from -80 % to +80 % of the friction
        after = force[turn - 40 :]
        i0 = np.argmax(after > -0.8 * mu_w)
        i1 = np.argmax(after > 0.8 * mu_w)
        return (i1 - i0) / 400.0

    k_eff = 1 / (1 / sensor.params.tangential_stiffness_n_per_m + 1 / k_m)
    expected = 1.6 * mu_w / k_eff / s.scan_speed_m_s  # 80 % each way of 2 mu_k W / k of travel
    assert reversal_s(f) == pytest.approx(expected, rel=0.3)
    assert reversal_s(out[0.0]["tangential_force_n"][:, 1]) < 0.5 * expected  # stiff: a step


def test_the_pass_shift_is_twice_the_lag():
    """Out and back over one track: P's profile shifts by 2 mu_k W / k_mount (track_statistics)."""
    from emulator import audit

    recs = acquire.emulate_palermo2020(n_repetitions=1, n_slides=4, seed=0, px_per_m=2000,
                                       kinds=["flat"])  # fmt: skip
    params, setups = load_params()
    s = setups["rig2020"]
    lag = params.friction_kinetic * s.weight_n / s.mount_stiffness_n_per_m
    shift = audit.track_statistics(recs)["pass_shift_mm"].iloc[0]
    assert shift == pytest.approx(2 * lag * 1e3, abs=0.15)


@pytest.mark.parametrize("theta", [-0.2, 0.0])
def test_the_electronic_noise_has_its_spectrum(theta):
    """An MA(1) of sd and theta, plus a band-limited part, as finger.yaml declares them."""
    params, setups = load_params()
    setup = dataclasses.replace(setups["rig2020"], noise_sd_counts=(3.0,) * 4,
                                noise_lag1=(theta,) * 4, noise_red_sd_counts=(0.0, 2.0, 0.0, 0.0),
                                noise_red_corner_hz=(15.0,) * 4, led_drift_rel_sd=0.0)  # fmt: skip
    sensor = FingerSensor(params, setup, rng=0)
    n = 40000
    t = np.arange(n) / 400.0
    counts = sensor._adc(np.zeros((4, n)), t, np.random.default_rng(2))
    noise = counts - sensor.offset_counts[:, None]
    d1 = noise[0] - noise[0].mean()
    assert d1.std() == pytest.approx(3.0, rel=0.05)
    r1 = np.corrcoef(d1[:-1], d1[1:])[0, 1]
    assert r1 == pytest.approx(theta / (1 + theta**2), abs=0.03)
    # The band-limited part: D2 louder than D1 below its corner, the same above a few corners.
    f, p1 = welch(noise[0], fs=400.0, nperseg=1024)
    _, p2 = welch(noise[1], fs=400.0, nperseg=1024)
    low, high = (f > 2) & (f < 10), (f > 100) & (f < 190)
    assert 10 * np.log10(p2[low].mean() / p1[low].mean()) > 3.0
    assert abs(10 * np.log10(p2[high].mean() / p1[high].mean())) < 1.0


def test_the_bumpy_domes_are_a_swept_assumption():
    """tiles.*_scale: domes higher or narrower, a scaled relief; new data keys, bad ones named."""
    from cracklib.pipeline.datasets import dataset_params

    base = build_tile("bumpy-1", px_per_m=2000)
    high = build_tile("bumpy-1", px_per_m=2000, bumpy_height_scale=2.0)
    narrow = build_tile("bumpy-1", px_per_m=2000, bumpy_sigma_scale=0.5)
    np.testing.assert_allclose(high.height_m, 2.0 * base.height_m)
    assert narrow.height_m.max() <= base.height_m.max() * 1.01  # the same heights...
    slope = lambda s: np.abs(np.gradient(s.height_m)).max()  # noqa: E731
    assert slope(narrow) > 1.3 * slope(base)  # ...steeper (overlapping domes: less than 2x)
    flat = build_tile("flat", px_per_m=500, bumpy_height_scale=3.0)
    np.testing.assert_array_equal(flat.height_m, build_tile("flat", px_per_m=500).height_m)
    key = dataset_params("panda", n_per_class=2, physics="tiles.bumpy_height_scale=2")
    assert key["physics"] == {"tiles.bumpy_height_scale": 2.0}
    with pytest.raises(ValueError, match="tiles.bumpy_width"):
        dataset_params("panda", n_per_class=2, physics="tiles.bumpy_width=2")
    with pytest.raises(ValueError, match="must be a number > 0"):
        acquire.make_dataset("panda", n_per_class=1, physics="tiles.bumpy_sigma_scale=0")
    smooth = build_tile("flat", px_per_m=500, relief_scale=0.0)
    assert smooth.relief.rms_m == 0.0
    half = build_tile("flat", px_per_m=500, relief_scale=0.5)
    assert half.relief.rms_m == pytest.approx(0.5 * build_tile("flat", px_per_m=500).relief.rms_m)
