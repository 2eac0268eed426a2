"""The PyBullet scene, the kinematic Panda and the overhead camera."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from emulator.camera import Camera, CameraSpec, Lighting
from emulator.panda import PHASES, PandaSpec, Trajectory, UnreachableError
from emulator.surfaces import Surface, TilePose, crack_surface, procedural_crack
from emulator.world import SceneSpec, World

PX_PER_M = 1000.0
#: Two asymmetric dark marks (tile pixels at 1 px/mm): a tall one near (u, v) = (0, 0)
#: and a wide one near the opposite corner.
MARKS = {"tall": (slice(10, 40), slice(10, 25)), "wide": (slice(95, 110), slice(70, 115))}


def _mark_centre_uv(mark) -> np.ndarray:
    rows, cols = MARKS[mark]
    return np.array([(cols.start + cols.stop) / 2, (rows.start + rows.stop) / 2]) / PX_PER_M


@pytest.fixture(scope="module")
def marked_surface() -> Surface:
    mask = np.zeros((125, 125), bool)
    for rows, cols in MARKS.values():
        mask[rows, cols] = True
    height = np.where(mask, -0.003, 0.0)
    return Surface(
        surface_id="marks",
        kind="crack",
        height_m=height,
        albedo=np.full(mask.shape, 0.85),
        px_per_m=PX_PER_M,
        cover_m=np.zeros(mask.shape),
        depth_m=0.003,
    )


@pytest.fixture(scope="module")
def screws_surface() -> Surface:
    """Grooves and raised screw heads: heights from -3 mm to +1.5 mm (asymmetric)."""
    branches = procedural_crack("y", rng=3)
    return crack_surface(
        branches, surface_id="screws", kind="occluded_screws", px_per_m=PX_PER_M, rng=3
    )


@pytest.fixture(scope="module")
def world(marked_surface):
    with World(marked_surface) as w:
        yield w


@pytest.fixture(scope="module")
def yawed_world(screws_surface):
    pose = TilePose(centre_m=(0.45, 0.08), yaw_rad=0.7, top_z_m=0.012)
    with World(screws_surface, tile_pose=pose, with_robot=False) as w:
        yield w


@pytest.fixture(scope="module")
def scan_args():
    start = np.array([0.48, -0.02, 0.005])
    end = np.array([0.53, 0.01, 0.005])
    return dict(
        approach_m=0.03,
        start_m=start,
        end_m=end,
        scan_speed_m_s=0.005,
        vertical_speed_m_s=0.01,
        dwell_s=0.5,
    )


@pytest.fixture(scope="module")
def scan(world, scan_args):
    clock_before = world.clock_s
    traj = world.panda.scan(**scan_args)
    return traj, clock_before, world.clock_s


def _vertex_uv(w: World) -> np.ndarray:
    """Tile points at the heightfield's interior vertices (a grid over the whole tile)."""
    step = w.scene.heightfield_step_m
    width, length = w.surface.size_m
    u = np.linspace(0.0, width, int(round(width / step)) + 1)[1:-1]
    v = np.linspace(0.0, length, int(round(length / step)) + 1)[1:-1]
    uu, vv = np.meshgrid(u, v)
    return np.column_stack([uu.ravel(), vv.ravel()])


# ---------------------------------------------------------------------------- heightfield
@pytest.mark.parametrize("which", ["world", "yawed_world"])
def test_ray_heights_equal_the_surface_at_heightfield_vertices(which, request):
    w = request.getfixturevalue(which)
    uv = _vertex_uv(w)[::7]
    expected = w.surface.height_at(uv)
    got = w.ray_heights(uv)
    assert np.all(np.isfinite(got))
    np.testing.assert_allclose(got, expected, atol=1e-5)
    # The maps hold grooves (and, for the screws, bumps): the check is not trivial.
    assert expected.min() < -2.9e-3


def test_ray_heights_over_groove_and_flat_within_a_fraction_of_a_mm(world):
    rng = np.random.default_rng(0)
    rows, cols = MARKS["wide"]
    # Inside the groove, at least 2 mm from its rims; and on the flat far from any mark.
    inside = (
        np.column_stack(
            [
                rng.uniform(cols.start + 2, cols.stop - 2, 50),
                rng.uniform(rows.start + 2, rows.stop - 2, 50),
            ]
        )
        / PX_PER_M
    )
    flat = np.column_stack([rng.uniform(40, 115, 50), rng.uniform(45, 85, 50)]) / PX_PER_M
    for uv, level in ((inside, -0.003), (flat, 0.0)):
        got = world.ray_heights(uv)
        np.testing.assert_allclose(got, world.surface.height_at(uv), atol=5e-5)
        np.testing.assert_allclose(got, level, atol=5e-5)


def test_heightfield_is_placed_despite_pybullet_centring_it(yawed_world):
    # Heights span -3 mm .. +1.5 mm: PyBullet centres at -0.75 mm, which the world undoes.
    h = yawed_world.surface.height_m
    assert h.max() > 1e-3 and h.min() < -2.9e-3
    uv = _vertex_uv(yawed_world)
    got = yawed_world.ray_heights(uv)
    assert got.max() == pytest.approx(yawed_world.surface.height_at(uv).max(), abs=1e-5)
    assert got.min() == pytest.approx(yawed_world.surface.height_at(uv).min(), abs=1e-5)


def test_rays_miss_outside_the_tile(world):
    assert np.isnan(world.ray_heights([[-0.01, 0.05], [0.05, 0.2]])).all()


def test_robot_over_the_tile_does_not_block_rays(world):
    panda = world.panda
    saved = panda.joints
    uv = _mark_centre_uv("wide")
    xyz = world.tile_pose.tile_to_world([uv])[0]
    try:
        panda.set_joints(panda.ik(xyz + [0, 0, 0.002], yaw_rad=0.0))
        assert world.ray_heights([uv])[0] == pytest.approx(-0.003, abs=5e-5)
    finally:
        panda.set_joints(saved)


# ---------------------------------------------------------------------------- texture
def _dark_blobs(image: np.ndarray, tile_mask_px: np.ndarray) -> list[np.ndarray]:
    """Centroids (x, y) = (col, row) of dark blobs inside the tile's image region."""
    dark = (image.mean(axis=2) < 120) & tile_mask_px
    labels, n = ndimage.label(dark)
    return [np.argwhere(labels == k).mean(axis=0)[::-1] for k in range(1, n + 1)]


def _tile_region(w: World) -> np.ndarray:
    h, wd = w.camera.image_shape
    rows, cols = np.mgrid[0:h, 0:wd]
    pts = w.camera.pixel_to_world(np.column_stack([cols.ravel(), rows.ravel()]), z_m=0.0)
    uv = w.tile_pose.world_to_tile(pts)
    size = np.asarray(w.surface.size_m)
    inside = np.all((uv > 0.003) & (uv < size - 0.003), axis=1)
    return inside.reshape(h, wd)


def test_texture_appears_as_stored_at_world_to_pixel(world):
    image = world.render()
    blobs = _dark_blobs(image, _tile_region(world))
    assert len(blobs) == 2
    for mark in MARKS:
        xyz = world.tile_pose.tile_to_world([_mark_centre_uv(mark)])
        expected = world.camera.world_to_pixel(xyz)[0]
        nearest = min(blobs, key=lambda b: np.linalg.norm(b - expected))
        assert np.linalg.norm(nearest - expected) < 1.0
    # Orientation in words: the tall mark (tile v small) is up-left in the image.
    tall = world.camera.world_to_pixel(world.tile_pose.tile_to_world([_mark_centre_uv("tall")]))
    wide = world.camera.world_to_pixel(world.tile_pose.tile_to_world([_mark_centre_uv("wide")]))
    assert tall[0, 0] < wide[0, 0] and tall[0, 1] < wide[0, 1]


def test_texture_orientation_on_a_yawed_tile(marked_surface):
    pose = TilePose(centre_m=(0.5, -0.02), yaw_rad=-1.1, top_z_m=0.005)
    with World(marked_surface, tile_pose=pose, with_robot=False) as w:
        blobs = _dark_blobs(w.render(), _tile_region(w))
        assert len(blobs) == 2
        for mark in MARKS:
            expected = w.camera.world_to_pixel(pose.tile_to_world([_mark_centre_uv(mark)]))[0]
            assert min(np.linalg.norm(b - expected) for b in blobs) < 1.0


def test_untextured_box_appears_at_world_to_pixel(world):
    import pybullet as p

    c = world.client
    centre = np.array([0.55, 0.045, 0.02])
    shape = p.createVisualShape(
        p.GEOM_BOX, halfExtents=[0.004, 0.004, 0.001], rgbaColor=[0, 0, 1, 1], physicsClientId=c
    )
    body = p.createMultiBody(0, -1, shape, basePosition=centre.tolist(), physicsClientId=c)
    try:
        image = world.render().astype(int)
    finally:
        p.removeBody(body, physicsClientId=c)
    blue = (image[..., 2] > 100) & (image[..., 0] < 60) & (image[..., 1] < 60)
    got = np.argwhere(blue).mean(axis=0)[::-1]
    expected = world.camera.world_to_pixel([centre + [0, 0, 0.001]])[0]
    assert np.linalg.norm(got - expected) < 1.0


def test_lighting_changes_the_render(world):
    base = world.render().astype(float)
    dim = world.render(lighting=Lighting(intensity=0.5)).astype(float)
    oblique = world.render(lighting=Lighting(direction=(1.0, 0.0, 0.6))).astype(float)
    region = _tile_region(world)
    assert dim[region].mean() < 0.7 * base[region].mean()
    assert oblique[region].mean() < base[region].mean() - 5
    # Nominal lighting renders the flat print at its texture's grey level.
    flat_uv = np.array([[0.06, 0.06]])
    px = np.round(world.camera.world_to_pixel(world.tile_pose.tile_to_world(flat_uv))).astype(int)
    grey = 255 * world.surface.appearance()[60, 60]
    assert base[px[0, 1], px[0, 0]].mean() == pytest.approx(grey, abs=3)


# ---------------------------------------------------------------------------- camera
def test_camera_matrices_match_pybullet():
    import pybullet as p

    cam = Camera(CameraSpec(width_px=320, height_px=200), look_at_m=(0.4, 0.1, 0.01))
    view = p.computeViewMatrix(cam.eye_m.tolist(), cam.look_at_m.tolist(), [0, 1, 0])
    proj = p.computeProjectionMatrixFOV(
        np.degrees(cam.spec.fov_y_rad), 320 / 200, cam.spec.near_m, cam.spec.far_m
    )
    np.testing.assert_allclose(cam.view_matrix, np.reshape(view, (4, 4)).T, atol=1e-6)
    np.testing.assert_allclose(cam.projection_matrix, np.reshape(proj, (4, 4)).T, atol=1e-5)


def test_camera_defaults_and_scale():
    cam = Camera(look_at_m=(0.5, 0.0, 0.005))
    fx, fy, cx, cy = cam.intrinsics
    assert (cx, cy) == (319.5, 239.5)
    assert fx == pytest.approx(fy)
    assert cam.px_per_m == pytest.approx(fy / 0.5)
    a, b = cam.world_to_pixel([[0.45, 0.0, 0.005], [0.55, 0.0, 0.005]])
    assert b[0] - a[0] == pytest.approx(0.1 * cam.px_per_m)
    # The whole tile is in view with margin.
    corners = TilePose(centre_m=(0.5, 0.0), top_z_m=0.005).tile_to_world(
        [[0, 0], [0.125, 0], [0.125, 0.125], [0, 0.125]]
    )
    px = cam.world_to_pixel(corners)
    assert px.min() > 20 and px[:, 0].max() < 620 and px[:, 1].max() < 460
    # World +y is image up, +x image right.
    up, right = cam.world_to_pixel([[0.5, 0.05, 0.005], [0.55, 0.0, 0.005]])
    assert up[1] < 239.5 and right[0] > 319.5


@settings(max_examples=50, deadline=None)
@given(
    col=st.floats(-50, 690),
    row=st.floats(-50, 530),
    z=st.floats(-0.1, 0.3),
    yaw_x=st.floats(0.2, 0.8),
)
def test_pixel_world_round_trip(col, row, z, yaw_x):
    cam = Camera(look_at_m=(yaw_x, -0.05, 0.005))
    xyz = cam.pixel_to_world([[col, row]], z_m=z)
    np.testing.assert_allclose(xyz[0, 2], z, atol=1e-12)
    np.testing.assert_allclose(cam.world_to_pixel(xyz), [[col, row]], atol=1e-6)


@settings(max_examples=50, deadline=None)
@given(x=st.floats(0.4, 0.6), y=st.floats(-0.1, 0.1), z=st.floats(-0.05, 0.2))
def test_world_pixel_round_trip(x, y, z):
    cam = Camera(look_at_m=(0.5, 0.0, 0.005))
    px = cam.world_to_pixel([[x, y, z]])
    np.testing.assert_allclose(cam.pixel_to_world(px, z_m=z), [[x, y, z]], atol=1e-9)


def test_crop_around_returns_the_box():
    cam = Camera(look_at_m=(0.5, 0.0, 0.005))
    image = np.zeros((480, 640, 3), np.uint8)
    crop, offset = cam.crop_around(image, [[0.48, -0.01], [0.52, 0.01]])
    px = cam.world_to_pixel([[0.48, 0.01, 0.005]])[0]
    assert np.all(np.abs(offset - np.floor(px)) <= 1)
    assert crop.shape[1] == pytest.approx(0.04 * cam.px_per_m, abs=3)
    assert crop.shape[0] == pytest.approx(0.02 * cam.px_per_m, abs=3)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"spec": CameraSpec(width_px=1)}, "'width_px' must be an integer >= 2"),
        ({"spec": CameraSpec(fov_y_rad=-1.0)}, "'fov_y_rad' must be a finite number > 0"),
        ({"spec": CameraSpec(height_above_m=5.0)}, "'near_m' < 'height_above_m' < 'far_m'"),
        ({"look_at_m": (0.0, 1.0)}, "'look_at_m' must be a finite"),
    ],
)
def test_camera_rejects_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Camera(**kwargs)


def test_camera_errors():
    cam = Camera(look_at_m=(0.5, 0.0, 0.0))
    with pytest.raises(ValueError, match="no PyBullet 'client'"):
        cam.render()
    with pytest.raises(ValueError, match="'z_m' must be a finite height below the camera"):
        cam.pixel_to_world([[0, 0]], z_m=1.0)
    with pytest.raises(ValueError, match="behind the camera"):
        cam.world_to_pixel([[0.5, 0.0, 0.9]])
    with pytest.raises(ValueError, match=r"'xyz_m' must have shape \(N, 3\)"):
        cam.world_to_pixel([[0.5, 0.0]])
    with pytest.raises(TypeError, match="'lighting' must be a Lighting"):
        Camera(look_at_m=(0.5, 0.0, 0.0), client=0).render(lighting="bright")


# ---------------------------------------------------------------------------- IK
@pytest.mark.parametrize("yaw_rad", np.linspace(-np.pi, np.pi, 6, endpoint=False).tolist())
def test_ik_reaches_a_grid_over_the_tile(world, yaw_rad):
    panda = world.panda
    before = panda.joints
    uv = np.stack(np.meshgrid(np.linspace(0.005, 0.12, 4), np.linspace(0.005, 0.12, 4)), -1)
    for height in (0.0, 0.04):
        for xyz in world.tile_pose.tile_to_world(uv.reshape(-1, 2), height):
            q = panda.ik(xyz, yaw_rad=yaw_rad)
            tip, quat = panda.fk(q)
            assert np.linalg.norm(tip - xyz) < 1e-4
            assert np.all(q >= panda.lower_rad) and np.all(q <= panda.upper_rad)
            rot = _rotation(quat)
            np.testing.assert_allclose(rot[:, 2], [0, 0, -1], atol=2e-3)
            np.testing.assert_allclose(rot[:, 1], [np.cos(yaw_rad), np.sin(yaw_rad), 0], atol=2e-3)
    np.testing.assert_array_equal(panda.joints, before)  # ik leaves the state alone


def _rotation(quat) -> np.ndarray:
    import pybullet as p

    return np.reshape(p.getMatrixFromQuaternion(list(quat)), (3, 3))


def test_fk_of_home_pose(world):
    panda = world.panda
    tip, quat = panda.fk(np.asarray(PandaSpec().home_joints_rad))
    # Flange of the ready pose 0.59 m above the base, finger 0.1 m below it.
    np.testing.assert_allclose(tip, [0.3069, 0.0, 0.4903], atol=1e-4)
    np.testing.assert_allclose(_rotation(quat)[:, 2], [0, 0, -1], atol=1e-6)


@pytest.mark.parametrize(
    "target", [[2.0, 0.0, 0.1], [1.0, 0.0, 0.0], [0.0, -0.95, 0.3], [0.3, 0.2, 1.4]]
)
def test_unreachable_target_raises(world, target):
    with pytest.raises(UnreachableError, match=r"fingertip target \[.*\] m .* is unreachable"):
        world.panda.ik(target, yaw_rad=0.0)
    assert issubclass(UnreachableError, ValueError)


def test_ik_rejects_bad_input(world):
    with pytest.raises(ValueError, match="'tip_xyz_m' must be a finite"):
        world.panda.ik([0.5, 0.0], yaw_rad=0.0)
    with pytest.raises(ValueError, match="'yaw_rad' must be a finite angle"):
        world.panda.ik([0.5, 0.0, 0.1], yaw_rad=float("nan"))


# ---------------------------------------------------------------------------- trajectories
def test_scan_duration_phases_and_clock(scan, scan_args):
    traj, before, after = scan
    a = scan_args
    length = np.linalg.norm(a["end_m"] - a["start_m"])
    expected = (
        2 * a["approach_m"] / a["vertical_speed_m_s"]
        + a["dwell_s"]
        + 2 * length / a["scan_speed_m_s"]
    )
    dt = 1 / traj.sample_rate_hz
    assert expected - dt < traj.duration_s <= expected + 1e-9
    assert traj.t_s[0] == before
    np.testing.assert_allclose(np.diff(traj.t_s), dt, rtol=1e-9)
    assert after - before == pytest.approx(traj.n_samples * dt)
    order = [k for k, _ in _runs(traj.phase)]
    assert order == ["approach", "dwell", "forward", "backward", "retract"]
    assert set(traj.phase) <= set(PHASES)
    assert traj.tip_m.shape == (traj.n_samples, 3) and traj.joints.shape[1] == 7


def _runs(values):
    out = []
    for v in values:
        if not out or out[-1][0] != v:
            out.append([v, 0])
        out[-1][1] += 1
    return out


@pytest.mark.parametrize(
    ("phase", "speed_key", "start", "end"),
    [
        ("approach", "vertical_speed_m_s", "top", "start_m"),
        ("forward", "scan_speed_m_s", "start_m", "end_m"),
        ("backward", "scan_speed_m_s", "end_m", "start_m"),
        ("retract", "vertical_speed_m_s", "start_m", "top"),
    ],
)
def test_scan_moves_on_straight_lines_at_the_set_speed(
    scan, scan_args, phase, speed_key, start, end
):
    traj = scan[0]
    points = dict(scan_args, top=scan_args["start_m"] + [0, 0, scan_args["approach_m"]])
    a, b = np.asarray(points[start]), np.asarray(points[end])
    tips = traj.tip_m[traj.select(phase)]
    direction = (b - a) / np.linalg.norm(b - a)
    off_line = (tips - a) - np.outer((tips - a) @ direction, direction)
    assert np.abs(off_line).max() < 1e-9
    speed = np.linalg.norm(np.diff(tips, axis=0), axis=1) * traj.sample_rate_hz
    np.testing.assert_allclose(speed, scan_args[speed_key], rtol=1e-6)
    assert np.all(np.diff(tips @ direction) > 0)  # monotonic from a towards b


def test_scan_dwells_at_the_start(scan, scan_args):
    traj = scan[0]
    dwell = traj.tip_m[traj.select("dwell")]
    assert len(dwell) == 200  # 0.5 s at 400 Hz
    np.testing.assert_allclose(dwell, np.broadcast_to(scan_args["start_m"], dwell.shape))


def test_joint_log_tracks_the_path_within_tolerance(world, scan):
    traj = scan[0]
    expected = traj.tip_at(traj.joints_t_s)
    for q, tip in zip(traj.joints, expected, strict=True):
        assert np.linalg.norm(world.panda.fk(q)[0] - tip) < 1e-4
    # Waypoints are logged; entries are at most 5 mm / 0.1 s apart.
    assert np.isin(traj.waypoints_t_s, traj.joints_t_s).all()
    assert np.diff(traj.joints_t_s).max() <= 0.1 + 1e-9
    assert np.linalg.norm(np.diff(expected, axis=0), axis=1).max() <= 5e-3 + 1e-9


def test_finger_y_axis_along_the_scan(world, scan, scan_args):
    traj = scan[0]
    direction = scan_args["end_m"] - scan_args["start_m"]
    direction = direction / np.linalg.norm(direction)
    np.testing.assert_allclose(np.cos(traj.yaw_rad), direction[0], atol=1e-12)
    np.testing.assert_allclose(np.sin(traj.yaw_rad), direction[1], atol=1e-12)
    for q in traj.joints[:: max(1, len(traj.joints) // 10)]:
        rot = _rotation(world.panda.fk(q)[1])
        np.testing.assert_allclose(rot[:, 1], direction, atol=2e-3)
        np.testing.assert_allclose(rot[:, 2], [0, 0, -1], atol=2e-3)


def test_scan_falls_back_to_the_opposite_yaw_when_beyond_the_wrist(world, monkeypatch):
    # Every yaw is reachable over the tile with the IK's restarts; emulate a blocked one.
    panda = world.panda
    start = np.array([0.5, 0.0, 0.005])
    blocked = 0.3
    end = start + 0.02 * np.array([np.cos(blocked), np.sin(blocked), 0.0])
    solve = panda._ik

    def blocked_ik(tip, yaw_rad, q0):
        if abs(np.angle(np.exp(1j * (yaw_rad - blocked)))) < 1e-6:
            raise UnreachableError("blocked yaw")
        return solve(tip, yaw_rad, q0)

    monkeypatch.setattr(panda, "_ik", blocked_ik)
    traj = panda.scan(0.01, start, end, scan_speed_m_s=0.02, vertical_speed_m_s=0.02)
    assert np.cos(traj.yaw_rad - blocked) == pytest.approx(-1.0)
    with pytest.raises(UnreachableError, match="blocked yaw"):
        panda.scan(0.01, start, end, scan_speed_m_s=0.02, vertical_speed_m_s=0.02, yaw_rad=blocked)


def test_same_inputs_give_identical_trajectories(marked_surface, scan_args):
    results = []
    for _ in range(2):
        with World(marked_surface) as w:
            results.append(w.panda.scan(**scan_args))
    a, b = results
    for name in ("t_s", "tip_m", "phase", "yaw_rad", "joints", "joints_t_s"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_travel_then_scan_concatenate_on_one_grid(world, scan_args):
    panda = world.panda
    start = scan_args["start_m"] + [0.01, 0.0, 0.0]
    top = start + [0, 0, 0.02]
    t0 = world.clock_s
    move = panda.travel(panda.tip_m, top, speed_m_s=0.1, to_yaw_rad=0.5)
    assert move.t_s[0] == t0 and set(move.phase) == {"travel"}
    # The yaw turns continuously (not wrapped); the last sample is within one period of the end.
    step = np.abs(np.diff(move.yaw_rad)).max()
    assert np.cos(move.yaw_rad[-1] - 0.5) >= np.cos(step) - 1e-12
    rot = _rotation(panda.fk()[1])
    np.testing.assert_allclose(rot[:, 1], [np.cos(0.5), np.sin(0.5), 0.0], atol=2e-3)
    assert np.abs(np.diff(move.yaw_rad)).max() < np.pi / move.n_samples + 1e-12
    np.testing.assert_allclose(panda.tip_m, top, atol=1e-4)
    node = panda.scan(
        0.02, start, start + [0.0, 0.02, 0.0], scan_speed_m_s=0.01, vertical_speed_m_s=0.02
    )
    joined = Trajectory.concat([move, node])
    assert joined.n_samples == move.n_samples + node.n_samples
    np.testing.assert_allclose(np.diff(joined.t_s), 1 / 400, rtol=1e-6)
    assert np.linalg.norm(joined.tip_m[move.n_samples] - move.tip_m[-1]) < 0.1 / 400 + 1e-9
    with pytest.raises(ValueError, match="in time order"):
        Trajectory.concat([node, move])


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"scan_speed_m_s": 0.0}, "'scan_speed_m_s' must be a finite number > 0, got 0.0"),
        ({"vertical_speed_m_s": -1.0}, "'vertical_speed_m_s' must be a finite number > 0"),
        ({"dwell_s": -0.1}, "'dwell_s' must be a finite number >= 0"),
        ({"approach_m": 0.0}, "'approach_m' must be a finite number > 0"),
        ({"end_m": [0.48, -0.02, 0.005]}, "'end_m' must differ from 'start_m'"),
        ({"start_m": [1.5, 0.0, 0.005]}, "unreachable"),
    ],
)
def test_scan_rejects_bad_input(world, scan_args, change, match):
    clock = world.clock_s
    with pytest.raises(ValueError, match=match):
        world.panda.scan(**dict(scan_args, **change))
    assert world.clock_s == clock


def test_travel_rejects_bad_speed(world):
    with pytest.raises(ValueError, match="'speed_m_s' must be a finite number > 0"):
        world.panda.travel([0.5, 0, 0.1], [0.5, 0.1, 0.1], speed_m_s=0)


# ---------------------------------------------------------------------------- world
def test_worlds_coexist_and_close_cleanly(marked_surface, screws_surface):
    import pybullet as p

    a = World(marked_surface, with_robot=False)
    b = World(screws_surface, with_robot=False)
    try:
        assert a.client != b.client
        assert a.render().shape == b.render().shape == (480, 640, 3)
        assert not np.array_equal(a.ray_heights(_vertex_uv(a)), b.ray_heights(_vertex_uv(b)))
        texture = a.texture_path
        assert texture.exists()
        a.close()
        a.close()  # idempotent
        assert a.closed and not p.isConnected(physicsClientId=a.client)
        assert not texture.parent.exists()
        assert b.ray_heights([[0.06, 0.06]]).shape == (1,)  # b still works
    finally:
        a.close()
        b.close()


def test_world_clock_advances(world):
    t = world.clock_s
    assert world.advance_clock(0.25) == pytest.approx(t + 0.25)
    with pytest.raises(ValueError, match="'duration_s' must be a finite number >= 0"):
        world.advance_clock(-1.0)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"tile_pose": TilePose(size_m=(0.1, 0.1))}, ValueError, "'tile_pose.size_m' must equal"),
        ({"tile_pose": (0.5, 0.0)}, TypeError, "'tile_pose' must be a TilePose"),
        ({"camera": "overhead"}, TypeError, "'camera' must be a CameraSpec"),
        ({"scene": SceneSpec(heightfield_step_m=0.0)}, ValueError, "'heightfield_step_m'"),
    ],
)
def test_world_rejects_bad_input(marked_surface, kwargs, error, match):
    with pytest.raises(error, match=match):
        World(marked_surface, with_robot=False, **kwargs)


def test_world_rejects_a_non_surface():
    with pytest.raises(TypeError, match="'surface' must be a Surface, got ndarray"):
        World(np.zeros((10, 10)))


def test_default_layout(world):
    assert world.scene.table_top_z_m == 0.0
    assert world.tile_pose.centre_m == (0.5, 0.0)
    assert world.tile_pose.top_z_m == pytest.approx(0.005)
    np.testing.assert_allclose(world.camera.eye_m, [0.5, 0.0, 0.505])


def test_import_starts_no_physics_client():
    code = (
        "import pybullet as p, emulator.world, emulator.panda, emulator.camera;"
        "print(p.isConnected())"
    )
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=root, check=True
    )
    assert out.stdout.strip().splitlines()[-1] == "0"
