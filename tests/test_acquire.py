"""emulator.acquire: signals from geometry only, reproducibility, data sets."""

from __future__ import annotations

import numpy as np
import pytest

from cracklib.pipeline import datasets, io
from cracklib.planning.exploration import plan_exploration
from cracklib.planning.nodes import scan_nodes
from cracklib.planning.raster import raster_plan
from emulator import acquire
from emulator.finger import FingerSensor, load_params
from emulator.surfaces import TilePose
from emulator.tiles import build_tile
from emulator.world import World

PX = 4000.0


@pytest.fixture(scope="module")
def params():
    return load_params()


@pytest.fixture(scope="module")
def world():
    surface = build_tile("crack-simple-1", px_per_m=PX)
    pose = TilePose(centre_m=(0.5, 0.02), yaw_rad=0.6, top_z_m=surface.thickness_m,
                    size_m=surface.size_m)  # fmt: skip
    with World(surface, tile_pose=pose) as w:
        yield w


def crossing(world):
    """Start and end (world) of a scan across the crack's middle."""
    b = world.surface.cracks[0]
    pts = b.points_m
    i = len(pts) // 2
    t = pts[i + 1] - pts[i]
    n = np.array([-t[1], t[0]]) / np.hypot(*t)
    uv = np.vstack([pts[i] - 0.015 * n, pts[i] + 0.015 * n])
    return world.tile_pose.tile_to_world(uv)


def test_scan_recording_contract(world, params):
    sensor = FingerSensor(params[0], params[1]["panda"], rng=1)
    start, end = crossing(world)
    rec, traj = acquire.record_scan(world, sensor, start_m=start, end_m=end, rng=2,
                                    meta={"acquisition_id": "x", "label": "crack"})  # fmt: skip
    rec.check()
    assert rec.meta["setup"] == "panda" and rec.meta["units"] == "adc_counts"
    assert rec.sample_rate_hz == 400.0 and rec.pose_m.shape == (rec.n_samples, 3)
    # Dwell plus both passes of 30 mm at the scan speed.
    speed = params[1]["panda"].scan_speed_m_s
    assert rec.duration_s == pytest.approx(acquire.DWELL_S + 2 * 0.03 / speed, abs=0.02)
    for c in ("D1", "D2", "D3", "P"):
        assert np.ptp(rec.channels[c]) > 0, f"{c} is constant on a crack scan"
    # The pose is the commanded tip, pressed below the top face by the preload.
    assert np.allclose(rec.pose_m[:, 2], world.tile_pose.top_z_m - params[1]["panda"].preload_m)


def test_same_seed_same_stream_labels_do_not_matter(world, params):
    """The label is metadata written beside the stream: it cannot change the stream."""
    start, end = crossing(world)
    out = []
    for label in ("crack", "no_crack"):
        # A fresh world each time: same clock, same robot state.
        with World(world.surface, tile_pose=world.tile_pose) as w:
            sensor = FingerSensor(params[0], params[1]["panda"], rng=7)
            meta = {"acquisition_id": label, "label": label}
            rec, _ = acquire.record_scan(w, sensor, start_m=start, end_m=end, rng=8, meta=meta)
        out.append(rec)
    a, b = out
    assert a.label != b.label
    for c in a.channels:
        assert np.array_equal(a.channels[c], b.channels[c])
    assert np.array_equal(a.t_s, b.t_s)


def test_exploration_and_raster_times(world, params):
    from cracklib.vision.graph import analyse

    sensor = FingerSensor(params[0], params[1]["panda"], rng=3)
    image = world.render()
    graph = analyse(image)
    cam = world.camera
    nodes = scan_nodes(graph, offset_m=0.015, px_per_m=cam.px_per_m)
    plan = plan_exploration(
        nodes, to_world=lambda px: cam.pixel_to_world(px, z_m=world.tile_pose.top_z_m)
    )
    assert plan.n_scans >= 1
    acq = acquire.run_exploration(world, sensor, plan, rng=4)
    assert len(acq.recordings) == plan.n_scans
    # The robot's clock agrees with the planner's time model within a few percent.
    assert acq.robot_time_s == pytest.approx(plan.duration_s, rel=0.05)
    raster = raster_plan(0.125, n_lines=3)
    corner = world.tile_pose.tile_to_world([[0.0, 0.125]])[0]
    lines = raster.lines_m.copy()
    c, s = np.cos(world.tile_pose.yaw_rad), np.sin(world.tile_pose.yaw_rad)
    lines[..., :2] = lines[..., :2] @ np.array([[c, s], [-s, c]]) + corner[:2]
    from dataclasses import replace

    run = acquire.run_raster(world, sensor, replace(raster, lines_m=lines), rng=5)
    assert run.robot_time_s == pytest.approx(raster.duration_s, rel=0.02)


def test_a_scans_noise_does_not_depend_on_the_scans_before_it(world, params):
    """Paired comparisons: dropping a plan's first scan leaves the others' streams as they were.

    Exactly so without the mains hum and the lamps' flicker, whose phase runs with the robot's
    clock (a scan that starts later sees them at another phase); with them, by their amplitude.
    """
    from dataclasses import replace

    from cracklib.vision.graph import analyse
    from emulator.finger import AMBIENT_FLICKER

    cam = world.camera
    nodes = scan_nodes(analyse(world.render()), offset_m=0.015, px_per_m=cam.px_per_m)
    plan = plan_exploration(
        nodes, to_world=lambda px: cam.pixel_to_world(px, z_m=world.tile_pose.top_z_m)
    )
    first = plan.scans[0]
    along = np.array([0.004, 0.002, 0.0])  # 4.5 mm apart: three lines over the tile
    scans = [
        replace(first, node_index=k, start_m=first.start_m + k * along,
                end_m=first.end_m + k * along)
        for k in range(3)
    ]  # fmt: skip
    panda = params[1]["panda"]
    quiet = replace(panda, mains_amplitude_counts=0.0, proximity_ambient_counts=0.0)

    def run(chosen, setup=quiet, rng=4):
        with World(world.surface, tile_pose=world.tile_pose) as w:
            sensor = FingerSensor(params[0], setup, rng=3)
            recs, failures, _, _ = acquire.execute_plan(
                w, sensor, replace(plan, scans=tuple(chosen)), rng=rng
            )
        assert not failures
        return recs

    full, later = run(scans), run(scans[1:])
    for a, b in zip(full[1:], later, strict=True):
        assert a.meta["node_id"] == b.meta["node_id"]
        assert a.t_s[0] != b.t_s[0]  # the later start of the full plan's scans
        for c in a.channels:
            assert np.array_equal(a.channels[c], b.channels[c]), c
    # With the hum: apart by at most its amplitude (both signs) and the ADC's rounding.
    a, b = run(scans, setup=panda)[1], run(scans[1:], setup=panda)[0]
    hum = 2 * panda.mains_amplitude_counts + 1
    assert np.abs(a.channels["D1"] - b.channels["D1"]).max() <= hum
    flicker = 2 * panda.proximity_ambient_counts * AMBIENT_FLICKER
    assert np.abs(a.channels["P"] - b.channels["P"]).max() <= hum + flicker
    # A repeat of a line is a new draw; another root is other noise.
    again = run([scans[1], scans[1]])
    assert not np.array_equal(again[0].channels["P"], again[1].channels["P"])
    assert np.array_equal(again[0].channels["P"], later[0].channels["P"])
    other = run([scans[1]], rng=5)
    assert not np.array_equal(other[0].channels["P"], later[0].channels["P"])


def test_scan_noise_names_a_bad_line():
    with pytest.raises(ValueError, match="'start_m' and 'end_m'"):
        acquire.ScanNoise(0).generator([np.nan, 0.0], [0.1, 0.0])


@pytest.mark.parametrize("setup", ["panda", "rig2020"])
def test_make_dataset_is_reproducible_and_balanced(setup):
    a = acquire.make_dataset(setup, n_per_class=3, seed=11, px_per_m=2000)
    b = acquire.make_dataset(setup, n_per_class=3, seed=11, px_per_m=2000)
    assert [r.label for r in a] == ["crack"] * 3 + ["no_crack"] * 3
    for x, y in zip(a, b, strict=True):
        assert x.name == y.name and np.array_equal(x.channels["P"], y.channels["P"])
    c = acquire.make_dataset(setup, n_per_class=3, seed=12, px_per_m=2000)
    assert not np.array_equal(a[0].channels["P"], c[0].channels["P"])
    assert all(r.meta["setup"] == setup for r in a)


def test_rig2020_movements_start_before_the_crack(params):
    setup = params[1]["rig2020"]
    # The tip lags the servo's set point by the friction it overcomes (mu W / k) at each end.
    lag = params[0].friction_static * setup.weight_n / setup.drive_stiffness_n_per_m
    recs = acquire.make_dataset("rig2020", n_per_class=12, seed=0, px_per_m=2000)
    for r in recs[:12]:
        u = r.pose_m[:, 0]
        width = r.meta["truth"]["width_m"]
        edge = 0.03 - width / 2
        assert 0.005 - 1e-9 <= edge - u[0] <= 0.010 + 1e-9
        assert acquire.RIG_STROKE_M - 2 * lag <= np.ptp(u) <= acquire.RIG_STROKE_M + 1e-9
        assert r.duration_s == pytest.approx(
            2 * acquire.RIG_STROKE_M / setup.scan_speed_m_s, abs=0.01
        )
        # It rests on the surface under the sensor's weight the whole slide.
        assert r.meta["physics"]["contact_fraction"] == 1.0
        assert r.meta["physics"]["normal_force_median_n"] == pytest.approx(setup.weight_n)


def test_rig2020_slide_sticks_and_slips_at_the_groove(params):
    """The compliant drive: the tip lags while climbing out of a groove, then jumps."""
    sensor = FingerSensor(params[0], params[1]["rig2020"], rng=0)
    surface = build_tile("rig-crack-5mm", px_per_m=PX)
    flat = build_tile("rig-flat", px_per_m=PX)
    peaks = []
    for s in (flat, surface):
        (rec,) = acquire.rig2020_movements(s, sensor, start_u_m=0.02, v_m=0.03, rng=1,
                                           n_movements=1)  # fmt: skip
        v = np.abs(np.diff(rec.pose_m[::40, 0])) / 0.1
        peaks.append(v.max() / np.median(v))
    assert peaks[0] < 1.2 < 2.0 < peaks[1]


def test_cached_dataset(tmp_path, monkeypatch):
    from cracklib.pipeline import paths

    monkeypatch.setattr(paths, "RAW", tmp_path)
    a = datasets.load_or_make_dataset("rig2020", n_per_class=2, seed=0, px_per_m=2000)
    (folder,) = list(tmp_path.iterdir())
    assert io.read_manifest(folder)["n_acquisitions"] == 4

    def fail(*args, **kwargs):
        raise AssertionError("regenerated despite a valid cache")

    monkeypatch.setattr(acquire, "make_dataset", fail)
    b = datasets.load_or_make_dataset("rig2020", n_per_class=2, seed=0, px_per_m=2000)
    assert [r.name for r in a] == [r.name for r in b]
    assert np.array_equal(a[1].channels["D2"], b[1].channels["D2"])


def test_bad_arguments():
    with pytest.raises(ValueError, match="'setup' parameter"):
        acquire.make_dataset("lab", n_per_class=1)
    with pytest.raises(ValueError, match="n_per_class"):
        acquire.make_dataset("panda", n_per_class=0)
