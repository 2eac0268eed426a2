"""Tests of emulator.finger: the fibre-optic finger's synthetic tactile stream.

Small tiles (60 x 60 mm at 4000 px/m, 0.25 mm per pixel) with straight grooves
along v at u = 30 mm; straight scans along u across them, at each setup's speed.
"""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.ndimage import gaussian_filter1d

from emulator.finger import (
    CHANNELS,
    MIN_GAP_M,
    FingerParams,
    FingerSensor,
    SetupParams,
    apply_overrides,
    fibre_intensity,
    line_trajectory,
    load_params,
    parse_overrides,
    proximity_spot_radius,
    textile_sink,
)
from emulator.surfaces import CrackBranchGeometry, crack_surface

PX_PER_M = 4000.0
TILE_M = 0.06
CRACK_U_M = 0.03
START_UV = (0.018, 0.03)
END_UV = (0.042, 0.03)
DWELL_S = 0.5


# ---------------------------------------------------------------------------
# Fixtures and helpers
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def params():
    return load_params()[0]


@pytest.fixture(scope="module")
def setups():
    return load_params()[1]


def groove(width_m, kind="crack"):
    # Three points, so that the textile strip (centred on the middle point) covers the scan.
    pts = np.array([[CRACK_U_M, 0.005], [CRACK_U_M, 0.03], [CRACK_U_M, 0.055]])
    branch = CrackBranchGeometry(points_m=pts, width_m=width_m)
    return crack_surface(
        (branch,),
        surface_id=f"{kind}-{width_m * 1e3:g}mm",
        kind=kind,
        tile_size_m=TILE_M,
        px_per_m=PX_PER_M,
        rng=0,
    )


def flat():
    surf = crack_surface((), surface_id="flat", tile_size_m=TILE_M, px_per_m=PX_PER_M, rng=0)
    return dataclasses.replace(surf, kind="flat")


def bump(height_m=1e-3, sigma_m=3e-3):
    surf = flat()
    centres = (np.arange(surf.shape[0]) + 0.5) / PX_PER_M
    uu, vv = np.meshgrid(centres, centres)
    h = height_m * np.exp(-((uu - CRACK_U_M) ** 2 + (vv - 0.03) ** 2) / (2 * sigma_m**2))
    return dataclasses.replace(surf, kind="bump", surface_id="bump", height_m=h)


def scan(surface, setup, params, *, rng=0, mount=0, return_pass=False, start=START_UV, end=END_UV):
    sensor = FingerSensor(params, setup, rng=mount)
    t, uv, z = line_trajectory(
        start,
        end,
        speed_m_s=setup.scan_speed_m_s,
        tip_z_m=setup.scan_tip_z_m,
        dwell_s=DWELL_S,
        return_pass=return_pass,
    )
    return sensor.measure(surface, t_s=t, tip_uv_m=uv, tip_z_m=z, rng=rng)


def quiet(setup):
    """The setup without white noise, pickup and drift: the deformation physics alone.

    The 2020 finger's D channels respond weakly (its stiffer phalanx, calibrated on the
    real recordings) under up to 6.5 counts of noise; the physics tests read the response.
    """
    return dataclasses.replace(setup, noise_sd_counts=(0.0,) * 4, mains_amplitude_counts=0.0,
                               led_drift_rel_sd=0.0)  # fmt: skip


def moving(out):
    return out["t_s"] > DWELL_S + 0.3  # past the dwell and the friction's build-up


def d_response(out):
    """Largest departure of D1-D3 from their flat-run level, summed, counts."""
    m = moving(out)
    return sum(np.abs(out[k][m] - np.median(out[k][m][:200])).max() for k in ("D1", "D2", "D3"))


def p_event_s(out):
    """Time between P's steepest falling and (later) steepest rising slope, s."""
    t = out["t_s"]
    dp = np.gradient(gaussian_filter1d(out["P"].astype(float), 4), t)
    dp[~moving(out)] = 0.0
    i = int(np.argmin(dp))
    j = i + int(np.argmax(dp[i:]))
    return t[j] - t[i]


# ---------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------
def test_load_params_units_and_setups(params, setups):
    assert set(setups) == {"panda", "rig2020"}
    assert setups["panda"].contact_mode == "pressed"
    assert setups["rig2020"].contact_mode == "weight"
    assert setups["panda"].scan_speed_m_s == pytest.approx(5e-3)
    # Fitted to the real 2020 recordings' x traces (16 mm out and back in 7 s).
    assert setups["rig2020"].scan_speed_m_s == pytest.approx(4.57e-3)
    assert setups["rig2020"].weight_n == pytest.approx(1.96)
    assert params.sample_rate_hz == 400 and params.adc_max_counts == 1023
    assert 3e-3 <= params.tip_radius_m <= 5e-3
    assert params.fibre_angles_deg == (0.0, 120.0, 240.0)
    # The 2020 rig carries another build of the finger: overrides, applied on mounting.
    assert setups["panda"].finger_overrides == ()
    over = dict(setups["rig2020"].finger_overrides)
    sensor = FingerSensor(params, setups["rig2020"], rng=0)
    for name, value in over.items():
        got = getattr(sensor.params, name)
        assert got == (tuple(value) if isinstance(value, list) else value)
    assert FingerSensor(params, setups["panda"], rng=0).params == params
    # Dataclasses are frozen: constants live in the YAML only.
    with pytest.raises(dataclasses.FrozenInstanceError):
        params.tip_radius_m = 1.0


def test_load_params_rejects_bad_files(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("finger: {}\n", encoding="utf-8")
    with pytest.raises(ValueError, match="must hold the keys 'finger' and 'setups'"):
        load_params(bad)
    bad.write_text("finger: {tip_radius_m: 0.004}\nsetups: {}\n", encoding="utf-8")
    with pytest.raises(ValueError, match="fields of FingerParams are .* missing"):
        load_params(bad)


def test_params_validate_values(params, setups):
    with pytest.raises(ValueError, match="'tip_radius_m' must be a finite number > 0"):
        dataclasses.replace(params, tip_radius_m=-1.0)
    with pytest.raises(ValueError, match="'friction_static' must be >= 'friction_kinetic'"):
        dataclasses.replace(params, friction_static=0.1)
    with pytest.raises(ValueError, match="Invalid value for the 'contact_mode' parameter"):
        dataclasses.replace(setups["panda"], contact_mode="glued")
    with pytest.raises(ValueError, match="'gain_median_counts' must hold 4 finite numbers"):
        dataclasses.replace(setups["panda"], gain_median_counts=(1.0, 2.0))


def test_fibre_curve_shape():
    d = np.linspace(0, 10e-3, 2001)
    f = fibre_intensity(d, peak_m=1e-3)
    assert f[0] == 0.0
    assert d[np.argmax(f)] == pytest.approx(1e-3, abs=1e-5)
    assert f.max() == pytest.approx(1.0)
    # Back slope ~ 1 / d^2: doubling a far distance quarters the intensity.
    far = fibre_intensity([5e-3, 10e-3], peak_m=1e-3)
    assert far[0] / far[1] == pytest.approx(4.0, rel=0.01)


# ---------------------------------------------------------------------------
# Reproducibility, mountings, labels
# ---------------------------------------------------------------------------
def test_same_seed_same_streams_and_channels_vary(params, setups):
    surf = groove(4e-3)
    a = scan(surf, setups["panda"], params, rng=3, mount=1)
    b = scan(surf, setups["panda"], params, rng=3, mount=1)
    c = scan(surf, setups["panda"], params, rng=4, mount=1)
    for k in (*CHANNELS, "t_s"):
        np.testing.assert_array_equal(a[k], b[k])
    assert any(not np.array_equal(a[k], c[k]) for k in CHANNELS)
    for k in CHANNELS:
        assert a[k].dtype == np.int32
        assert 0 <= a[k].min() and a[k].max() <= params.adc_max_counts
        # Not constant, and more than noise: the crack moves every channel.
        assert np.ptp(a[k][moving(a)]) > 10 * setups["panda"].noise_sd_counts[0]
    assert np.all(np.diff(a["t_s"]) > 0)
    assert not np.array_equal(a["t_s"], np.round(a["t_s"] * 400) / 400)  # jittered


def test_mountings_draw_different_couplings(params, setups):
    a = FingerSensor(params, setups["panda"], rng=0)
    b = a.relocate(rng=1)
    same = FingerSensor(params, setups["panda"], rng=0)
    assert np.all(a.gain_counts != b.gain_counts)
    assert np.all(a.offset_counts != b.offset_counts)
    np.testing.assert_array_equal(a.gain_counts, same.gain_counts)
    with pytest.raises(ValueError, match="read-only"):
        a.gain_counts[0] = 1.0
    # Another setup's cables couple differently: the flat-run levels move.
    surf = flat()
    pa = scan(surf, setups["panda"], params, mount=0)
    pr = scan(surf, setups["rig2020"], params, mount=0)
    assert any(abs(np.median(pa[k]) - np.median(pr[k])) > 20 for k in CHANNELS)


def test_sensor_sees_maps_not_labels(params, setups):
    surf = groove(5e-3)
    relabelled = dataclasses.replace(
        surf, surface_id="other", kind="flat", cracks=(), depth_m=0.0, thickness_m=0.01
    )
    for setup in setups.values():
        a = scan(surf, setup, params, rng=7)
        b = scan(relabelled, setup, params, rng=7)
        for k in (*CHANNELS, "t_s"):
            np.testing.assert_array_equal(a[k], b[k])
    signature = inspect.signature(FingerSensor.measure)
    assert list(signature.parameters) == [
        "self", "surface", "t_s", "tip_uv_m", "tip_z_m", "rng", "heading_rad",
    ]  # fmt: skip


# ---------------------------------------------------------------------------
# Physics
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("setup_name", ["panda", "rig2020"])
def test_painted_crack_moves_p_not_d(params, setups, setup_name):
    setup = setups[setup_name]
    plain = scan(flat(), setup, params, rng=5)
    painted = scan(groove(5e-3, "painted"), setup, params, rng=5)
    other_noise = scan(groove(5e-3, "painted"), setup, params, rng=6)
    for i, k in enumerate(("D1", "D2", "D3")):
        # Same geometry, same noise draw: the deformation streams are identical...
        np.testing.assert_array_equal(painted[k], plain[k])
        # ...and with another draw they differ only by noise (and slow LED drift).
        diff = (other_noise[k] - plain[k]).astype(float)
        assert diff.std() < 4 * setup.noise_sd_counts[i]
    q = quiet(setup)
    real = scan(groove(5e-3), q, params, rng=6)
    paint = d_response(scan(groove(5e-3, "painted"), q, params))
    assert paint == d_response(scan(flat(), q, params))
    assert paint < 0.3 * d_response(real)
    m = moving(plain)
    base = np.median(plain["P"][m])
    assert painted["P"][m].min() < 0.5 * base
    assert plain["P"][m].min() > 0.9 * base


@pytest.mark.parametrize("setup_name", ["panda", "rig2020"])
def test_textile_reduces_the_crack_in_d(params, setups, setup_name):
    setup = setups[setup_name]
    bare = scan(groove(4e-3), quiet(setup), params)
    covered = scan(groove(4e-3, "occluded_textile"), quiet(setup), params)
    assert d_response(covered) < 0.8 * d_response(bare)
    depth = [np.ptp(o["contact_height_m"][moving(o)]) for o in (bare, covered)]
    assert depth[1] < 0.8 * depth[0]
    assert d_response(covered) > 5 * setup.noise_sd_counts[0]  # still felt


def test_p_event_duration_grows_with_width(params, setups):
    # The event lasts the groove's width plus the spot's blur (the spot opens with the
    # fibres' NA): slope 1 in the width, a positive offset of about the spot's size.
    setup = setups["panda"]
    widths = np.array([2e-3, 4e-3, 7e-3, 10e-3])
    measured = np.array(
        [p_event_s(scan(groove(w), setup, params)) * setup.scan_speed_m_s for w in widths]
    )
    slope, offset = np.polyfit(widths, measured, 1)
    assert 0.85 < slope < 1.15
    spot_m = float(proximity_spot_radius(params.proximity_standoff_m, params))
    assert 0.0 < offset < 2 * spot_m
    assert np.all(np.diff(measured) > 0)
    # A fixed spot (NA 0) gives the width itself.
    fixed = dataclasses.replace(params, proximity_numerical_aperture=0.0)
    narrow = p_event_s(scan(groove(2e-3), setup, fixed)) * setup.scan_speed_m_s
    assert narrow == pytest.approx(2e-3, rel=0.15)


def p_dip(out):
    """P's dip over the groove: 1 - its lowest level / its median, moving samples."""
    p = gaussian_filter1d(out["P"].astype(float), 2)[moving(out)]
    return 1.0 - p.min() / np.median(p)


def test_p_dip_deepens_with_width_and_blurs_narrow_grooves(params, setups):
    setup = quiet(setups["panda"])
    widths = (0.5e-3, 1e-3, 2e-3, 4e-3, 7e-3)
    dips = [p_dip(scan(groove(w), setup, params)) for w in widths]
    assert np.all(np.diff(dips) > 0), dips  # wider groove, deeper dip
    assert dips[0] < 0.6 * dips[-1]  # a groove narrower than the spot: a partial dip
    # The spot at the stand-off is wider than a 1 mm groove...
    assert 2 * proximity_spot_radius(params.proximity_standoff_m, params) > 1e-3
    # ...so its dip, at half depth, is wider than the groove (blurred).
    out = scan(groove(1e-3), setup, params)
    p = gaussian_filter1d(out["P"].astype(float), 2)[moving(out)]
    half = np.median(p) - (np.median(p) - p.min()) / 2
    assert np.sum(p < half) / params.sample_rate_hz * setup.scan_speed_m_s > 1e-3
    # Without the aperture (a fixed 0.75 mm spot) the narrow groove's dip is deeper.
    fixed = dataclasses.replace(params, proximity_numerical_aperture=0.0)
    assert p_dip(scan(groove(1e-3), setup, fixed)) > dips[1] + 0.05


def test_proximity_spot_opens_with_the_aperture(params):
    d = np.array([0.0, 1e-3, 3e-3])
    r0 = proximity_spot_radius(d, dataclasses.replace(params, proximity_numerical_aperture=0.0))
    np.testing.assert_allclose(r0, params.proximity_spot_radius_m)
    r = proximity_spot_radius(d, dataclasses.replace(params, proximity_numerical_aperture=0.5))
    np.testing.assert_allclose(np.diff(r) / np.diff(d), np.tan(np.arcsin(0.5)))
    with pytest.raises(ValueError, match="proximity_numerical_aperture"):
        dataclasses.replace(params, proximity_numerical_aperture=1.0)


def test_ambient_light_adds_a_level_to_p_only(params, setups):
    setup = setups["panda"]
    setup = dataclasses.replace(setup, proximity_standoff_sd_m=0.0)  # P well inside the ADC
    lit = dataclasses.replace(setup, proximity_ambient_counts=100.0)
    dark = dataclasses.replace(setup, proximity_ambient_counts=0.0)
    a, b = scan(flat(), lit, params, rng=3), scan(flat(), dark, params, rng=3)
    for k in ("D1", "D2", "D3"):
        np.testing.assert_array_equal(a[k], b[k])
    assert np.median(a["P"] - b["P"]) == pytest.approx(100.0, abs=3)
    # with its flicker at twice the mains frequency
    diff = (a["P"] - b["P"]).astype(float)
    assert 5 < np.ptp(diff) < 40


def test_a_mounting_moves_the_operating_point(params, setups):
    # The response to pressing, relative to the free level, does not depend on the
    # coupling gain: with a fixed rest gap it is the same in every mounting, with a
    # spread of rest gaps it differs, and a gap below the curve's peak reverses it.
    q = quiet(setups["panda"])

    def press_response(setup, mount, p=params):
        sensor = FingerSensor(p, setup, rng=mount)
        t = np.arange(200) / 400.0  # half a second at rest on the flat
        uv = np.tile(START_UV, (len(t), 1))
        free = sensor.measure(flat(), t_s=t, tip_uv_m=uv, tip_z_m=np.full(len(t), 1e-3), rng=0)
        pressed = sensor.measure(flat(), t_s=t, tip_uv_m=uv, tip_z_m=np.full(len(t), -1e-3),
                                 rng=0)  # fmt: skip
        dark = sensor.offset_counts
        return np.array([(np.median(pressed[k]) - dark[i]) / (np.median(free[k]) - dark[i]) - 1
                         for i, k in enumerate(CHANNELS[:3])])  # fmt: skip

    fixed = dataclasses.replace(q, rest_gap_sd_m=0.0, gain_log_sd=0.3)
    same = np.array([press_response(fixed, m) for m in range(4)])
    assert np.ptp(same, axis=0).max() < 0.01  # gains alone: the same relative response
    assert np.all(same > 0)  # back slope: pressing closes the gap, more light
    spread = dataclasses.replace(q, rest_gap_sd_m=1e-3)
    moved = np.array([press_response(spread, m) for m in range(4)])
    assert np.ptp(moved, axis=0).max() > 0.05
    gaps = np.array([FingerSensor(params, spread, rng=m).rest_gap_m for m in range(200)])
    assert gaps.std() == pytest.approx(1e-3, rel=0.15)
    assert gaps.min() >= MIN_GAP_M
    # An operating point below the peak (front slope): pressing dims the channel.
    front = dataclasses.replace(params, rest_gap_m=0.9e-3, curve_peak_m=1.5e-3)
    assert np.all(press_response(fixed, 0, front) < 0)


def test_a_glued_sensor_keeps_its_operating_point(params, setups):
    rig = setups["rig2020"]
    gaps = np.array([FingerSensor(params, rig, rng=m).rest_gap_m for m in range(20)])
    assert np.ptp(gaps) <= 2 * rig.rest_gap_sd_m * 6 + 1e-12
    assert setups["panda"].rest_gap_sd_m > rig.rest_gap_sd_m


def test_textile_sinks_more_under_more_load_and_over_wider_gaps(params, setups):
    # The membrane formula itself...
    s = textile_sink(np.array([0.5e-3, 1e-3, 1.5e-3]), 3e-3, 2.4, params)
    assert np.all(np.diff(s) > 0)  # deepest mid-groove
    assert textile_sink(1.5e-3, 3e-3, 4.8, params) == pytest.approx(2 * s[-1])
    assert textile_sink(1e-3, 4e-3, 2.4, params) > textile_sink(1e-3, 2e-3, 2.4, params)
    # ...and what the pressed tip feels: deeper over the covered groove under more preload.
    panda = quiet(setups["panda"])
    light, heavy = (dataclasses.replace(panda, preload_m=x) for x in (0.3e-3, 1.2e-3))
    surface = groove(4e-3, "occluded_textile")
    outs = [scan(surface, s_, params) for s_ in (light, heavy)]
    depth = [np.ptp(o["contact_height_m"][moving(o)]) for o in outs]
    assert depth[1] > depth[0] * 1.2
    # and deeper over a wider covered groove (same load)
    wide = [
        np.ptp(o["contact_height_m"][moving(o)])
        for o in (scan(groove(w, "occluded_textile"), panda, params) for w in (2e-3, 6e-3))
    ]
    assert wide[1] > wide[0]


def test_narrow_cracks_are_faint_in_d(params, setups):
    for setup in setups.values():
        widths = (1e-3, 2e-3, 4e-3, 7e-3)
        resp = [d_response(scan(groove(w), quiet(setup), params)) for w in widths]
        assert np.all(np.diff(resp) > 0), resp
        assert resp[0] < 0.5 * resp[-1]
    # The tip bridges a narrow groove: it sinks R - sqrt(R^2 - (w/2)^2), not the depth.
    out = scan(groove(2e-3), setups["rig2020"], params)
    r = params.tip_radius_m
    sag = r - np.sqrt(r**2 - 1e-3**2)
    assert -out["contact_height_m"].min() == pytest.approx(sag, rel=0.1)


def test_reversing_the_scan_flips_the_bending(params, setups):
    setup = setups["panda"]
    out = scan(flat(), setup, params, return_pass=True)
    t, gap = out["t_s"], out["gap_m"]
    still = t < DWELL_S - 0.05
    turn = DWELL_S + 0.024 / setup.scan_speed_m_s
    fwd = (t > DWELL_S + 0.5) & (t < turn - 0.2)
    bwd = t > turn + 0.5
    split = gap[:, 1] - gap[:, 2]  # D2 - D3 gaps: the bending term along the scan
    rest = FingerSensor(params, setup, rng=0).rest_gap_m  # the mounting's operating points
    split = split - (rest[1] - rest[2])
    assert abs(split[still]).max() < 1e-9
    assert split[fwd].mean() * split[bwd].mean() < 0
    assert abs(split[fwd].mean()) > 50e-6
    # In counts: D2 - D3 moves the opposite way on the two passes.
    d = (out["D2"] - out["D3"]).astype(float)
    ref = d[still].mean()
    assert (d[fwd].mean() - ref) * (d[bwd].mean() - ref) < 0
    # Two separate passes with the finger's frame held give the same flip.
    heading = 0.0
    sensor = FingerSensor(params, setup, rng=0)
    streams = []
    for a, b in ((START_UV, END_UV), (END_UV, START_UV)):
        tt, uv, z = line_trajectory(a, b, speed_m_s=setup.scan_speed_m_s, tip_z_m=-6e-4)
        o = sensor.measure(flat(), t_s=tt, tip_uv_m=uv, tip_z_m=z, rng=1, heading_rad=heading)
        streams.append(o["tangential_force_n"][len(tt) // 2 :, 1].mean())
    assert streams[0] < 0 < streams[1]


def test_pressed_force_and_bumps(params, setups):
    setup = setups["panda"]
    out = scan(flat(), setup, params)
    expected = params.axial_stiffness_n_per_m * setup.preload_m
    np.testing.assert_allclose(out["normal_force_n"], expected, rtol=1e-9)
    on_bump = scan(bump(), setup, params)
    assert on_bump["normal_force_n"].max() > 2 * expected
    assert np.median(on_bump["D1"]) < on_bump["D1"].max() - 100  # compression brightens D


def test_weight_mode_follows_the_surface(params, setups):
    setup = setups["rig2020"]
    out = scan(groove(10e-3), setup, params)
    contact = out["in_contact"]
    assert contact.all()
    np.testing.assert_allclose(out["normal_force_n"], setup.weight_n)
    # Wider than the tip: it reaches the 3 mm groove's bottom.
    assert out["tip_height_m"].min() == pytest.approx(-3e-3, abs=0.1e-3)
    np.testing.assert_allclose(out["tip_height_m"], out["contact_height_m"])
    pressed = scan(groove(10e-3), setups["panda"], params)
    assert pressed["tip_height_m"].min() == pytest.approx(-setups["panda"].preload_m)
    assert not pressed["in_contact"].all()  # the pressed tip loses the floor


@pytest.mark.parametrize("setup_name", ["panda", "rig2020"])
def test_lifted_tip_has_no_contact(params, setups, setup_name):
    setup = setups[setup_name]
    sensor = FingerSensor(params, setup, rng=0)
    t, uv, _ = line_trajectory(START_UV, END_UV, speed_m_s=setup.scan_speed_m_s, tip_z_m=0.0)
    lifted = sensor.measure(groove(4e-3), t_s=t, tip_uv_m=uv, tip_z_m=np.full(len(t), 0.02), rng=0)
    assert not lifted["in_contact"].any()
    assert np.all(lifted["normal_force_n"] == 0)
    np.testing.assert_array_equal(lifted["gap_m"], np.broadcast_to(sensor.rest_gap_m, (len(t), 3)))
    touching = scan(groove(4e-3), setup, params)
    assert np.median(lifted["P"]) < 0.25 * np.median(touching["P"])
    # A descent: contact starts when the commanded height reaches the surface.
    z = np.linspace(5e-3, setup.scan_tip_z_m, len(t))
    still = np.tile(START_UV, (len(t), 1))
    down = sensor.measure(flat(), t_s=t, tip_uv_m=still, tip_z_m=z, rng=0)
    first = int(np.argmax(down["in_contact"]))
    assert abs(np.interp(down["t_s"][first], t, z)) < 1e-5
    assert np.all(down["in_contact"][first:])


# ---------------------------------------------------------------------------
# Inputs
# ---------------------------------------------------------------------------
def test_bad_inputs_raise_clear_errors(params, setups):
    sensor = FingerSensor(params, setups["panda"], rng=0)
    surf = flat()
    t, uv, z = line_trajectory(START_UV, END_UV, speed_m_s=5e-3, tip_z_m=-6e-4)
    with pytest.raises(ValueError, match="must have the same length T, got 1921, 1920"):
        sensor.measure(surf, t_s=t, tip_uv_m=uv[:-1], tip_z_m=z, rng=0)
    with pytest.raises(ValueError, match="'t_s' must be strictly increasing"):
        sensor.measure(surf, t_s=t[::-1], tip_uv_m=uv, tip_z_m=z, rng=0)
    bad = t.copy()
    bad[5] = np.nan
    with pytest.raises(ValueError, match="'t_s' contains NaN"):
        sensor.measure(surf, t_s=bad, tip_uv_m=uv, tip_z_m=z, rng=0)
    bad_uv = uv.copy()
    bad_uv[3, 0] = np.nan
    with pytest.raises(ValueError, match="'tip_uv_m' contains NaN"):
        sensor.measure(surf, t_s=t, tip_uv_m=bad_uv, tip_z_m=z, rng=0)
    with pytest.raises(ValueError, match="'tip_z_m' contains NaN"):
        sensor.measure(surf, t_s=t, tip_uv_m=uv, tip_z_m=np.full(len(t), np.nan), rng=0)
    with pytest.raises(ValueError, match=r"'tip_uv_m' must have shape \(N, 2\)"):
        sensor.measure(surf, t_s=t, tip_uv_m=uv[:, :1], tip_z_m=z, rng=0)
    with pytest.raises(TypeError, match="'surface' must be an emulator.surfaces.Surface"):
        sensor.measure(np.zeros((4, 4)), t_s=t, tip_uv_m=uv, tip_z_m=z, rng=0)
    with pytest.raises(TypeError, match="'rng' must be None, an int seed or a numpy Generator"):
        sensor.measure(surf, t_s=t, tip_uv_m=uv, tip_z_m=z, rng="seed")
    with pytest.raises(TypeError, match="'setup' must be a SetupParams"):
        FingerSensor(params, "panda", rng=0)
    with pytest.raises(TypeError, match="'params' must be a FingerParams"):
        FingerSensor({}, setups["panda"], rng=0)
    assert isinstance(params, FingerParams) and isinstance(setups["panda"], SetupParams)


def test_inputs_are_not_modified(params, setups):
    sensor = FingerSensor(params, setups["panda"], rng=0)
    t, uv, z = line_trajectory(START_UV, END_UV, speed_m_s=5e-3, tip_z_m=-6e-4)
    copies = t.copy(), uv.copy(), z.copy()
    sensor.measure(groove(3e-3), t_s=t, tip_uv_m=uv, tip_z_m=z, rng=0)
    for a, b in zip((t, uv, z), copies, strict=True):
        np.testing.assert_array_equal(a, b)


@settings(max_examples=15, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    n=st.integers(2, 300),
    z_mm=st.floats(-3.0, 3.0),
    setup_name=st.sampled_from(["panda", "rig2020"]),
)
def test_any_trajectory_gives_valid_streams(params, setups, seed, n, z_mm, setup_name):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(1e-3, 5e-3, n))
    uv = np.cumsum(rng.normal(0, 2e-4, (n, 2)), axis=0) + rng.uniform(-0.01, 0.07, 2)
    z = np.full(n, z_mm * 1e-3)
    sensor = FingerSensor(params, setups[setup_name], rng=seed)
    out = sensor.measure(groove(3e-3), t_s=t, tip_uv_m=uv, tip_z_m=z, rng=seed)
    assert np.all(np.diff(out["t_s"]) > 0)
    for k in CHANNELS:
        assert out[k].shape == (n,)
        assert 0 <= out[k].min() and out[k].max() <= params.adc_max_counts
    assert np.all(np.isfinite(out["tangential_force_n"]))
    assert np.all(out["normal_force_n"] >= 0)
    assert np.all(out["gap_m"] >= 0)


def test_overrides_replace_fields_and_name_bad_keys(params, setups):
    p, s = apply_overrides(params, setups, "finger.tip_radius_m=5e-3; panda.rest_gap_sd_m=0")
    assert p.tip_radius_m == 5e-3 and s["panda"].rest_gap_sd_m == 0.0
    assert s["rig2020"] == setups["rig2020"]
    _, s = apply_overrides(params, setups, {"rig2020.finger.proximity_standoff_m": 4e-3})
    assert dict(s["rig2020"].finger_overrides)["proximity_standoff_m"] == 4e-3
    # a common-finger override does not reach a setup whose build sets the field itself
    _, s2 = apply_overrides(params, setups, "finger.proximity_standoff_m=1e-3")
    sensor = FingerSensor(params, s2["rig2020"], rng=0)
    assert (
        sensor.params.proximity_standoff_m
        == dict(setups["rig2020"].finger_overrides)["proximity_standoff_m"]
    )
    assert parse_overrides("panda.noise_sd_counts=[1, 2, 3, 4]") == {
        "panda.noise_sd_counts": (1.0, 2.0, 3.0, 4.0)
    }
    with pytest.raises(ValueError, match="'panda.nonsense'"):
        apply_overrides(params, setups, "panda.nonsense=1")
    with pytest.raises(ValueError, match="key=value"):
        parse_overrides("finger.tip_radius_m")
    with pytest.raises(ValueError, match="needs a number"):
        parse_overrides("finger.tip_radius_m=big")
    with pytest.raises(ValueError, match="tip_radius_m"):
        apply_overrides(params, setups, "finger.tip_radius_m=-1")
