"""emulator.surfaces and emulator.tiles: geometry, ground truth, the tile sets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from emulator.surfaces import (
    CrackBranchGeometry,
    Surface,
    TilePose,
    crack_surface,
    procedural_crack,
    surface_from_mask,
)
from emulator.tiles import build_tile, tile_definition, tile_ids

PX = 2000.0  # coarse maps keep these tests fast


def straight(width_m=0.004, u=0.03, size=0.06):
    return CrackBranchGeometry(np.array([[u, 0.0], [u, size]]), width_m)


def test_groove_profile_is_width_and_depth():
    s = crack_surface((straight(0.004),), surface_id="t", tile_size_m=0.06, px_per_m=4000, rng=0)
    v = np.full(241, 0.03)
    u = np.linspace(0.02, 0.04, 241)
    h = s.height_at(np.column_stack([u, v]))
    inside = u[h < -0.0015]
    assert inside.max() - inside.min() == pytest.approx(0.004, abs=0.0005)
    assert h.min() == pytest.approx(-0.003)
    assert s.has_groove and s.depth_m == 0.003


@pytest.mark.parametrize("kind", ["crack", "painted", "occluded_screws", "occluded_textile"])
def test_variants(kind):
    s = crack_surface(
        (straight(),), surface_id=kind, kind=kind, tile_size_m=0.06, px_per_m=PX, rng=1
    )
    groove = s.height_m.min() < -0.001
    assert groove == (kind != "painted")
    assert s.has_groove == (kind != "painted")
    if kind == "painted":
        assert s.albedo.min() < 0.2 and s.height_m.max() == 0.0
    if kind == "occluded_screws":
        assert s.height_m.max() == pytest.approx(0.0015)
    if kind == "occluded_textile":
        assert s.cover_m.max() == pytest.approx(0.001) and (s.cover_m == 0).any()


def test_camera_sees_grooves_and_paint_but_touch_needs_geometry():
    crack = crack_surface((straight(),), surface_id="c", tile_size_m=0.06, px_per_m=PX, rng=2)
    paint = crack_surface(
        (straight(),), surface_id="p", kind="painted", tile_size_m=0.06, px_per_m=PX, rng=2
    )
    on = np.array([[0.03, 0.03]])
    off = np.array([[0.01, 0.03]])
    for s in (crack, paint):
        img = s.appearance()
        assert s._sample(img, on)[0] < 0.5 < s._sample(img, off)[0]
    assert crack.albedo_at(on)[0] > 0.7  # a groove keeps the print's reflectance


def test_surface_maps_are_read_only_and_validated():
    s = build_tile("rig-flat", px_per_m=PX)
    with pytest.raises(ValueError, match="read-only"):
        s.height_m[0, 0] = 1.0
    with pytest.raises(ValueError, match="'albedo' must be a non-empty 2D map"):
        dataclasses.replace(s, albedo=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="'kind' parameter"):
        dataclasses.replace(s, kind="glass")
    with pytest.raises(ValueError, match="NaN"):
        dataclasses.replace(s, height_m=np.full(s.shape, np.nan))


@pytest.mark.parametrize("yaw", [0.0, 0.4, -2.0])
def test_tile_pose_round_trip(yaw):
    pose = TilePose(centre_m=(0.5, 0.1), yaw_rad=yaw, top_z_m=0.02)
    uv = np.random.default_rng(0).uniform(0, 0.125, (20, 2))
    xyz = pose.tile_to_world(uv)
    assert np.allclose(pose.world_to_tile(xyz), uv)
    assert np.allclose(xyz[:, 2], 0.02)
    # v grows towards world -y at yaw 0; directions rotate with the tile.
    d = pose.direction_to_tile(xyz[1:2, :2] - xyz[0:1, :2])
    assert np.allclose(d, uv[1] - uv[0])


def test_procedural_crack_is_seeded():
    a, b = procedural_crack("complex", rng=5), procedural_crack("complex", rng=5)
    assert all(np.array_equal(x.points_m, y.points_m) for x, y in zip(a, b, strict=True))
    c = procedural_crack("complex", rng=6)
    assert not np.array_equal(a[0].points_m, c[0].points_m)


def _distances(points, polyline):
    """Each point's distance to a polyline (dense sampling of the segments)."""
    t = np.linspace(0.0, 1.0, 50)[:, None, None]
    dense = (polyline[:-1][None] * (1 - t) + polyline[1:][None] * t).reshape(-1, 2)
    return np.linalg.norm(points[:, None, :] - dense[None], axis=2).min(axis=1)


@pytest.mark.parametrize("seed", range(40))
def test_side_branches_never_lie_over_another_groove(seed):
    """Two grooves closer than their half widths are one groove: a complex crack's side
    branch may touch other branches only near the point it leaves from."""
    branches = procedural_crack("complex", rng=seed)
    for k, arm in enumerate(branches[2:], start=2):
        pts = np.asarray(arm.points_m)
        root = np.linalg.norm(pts - pts[0], axis=1)
        hosts = [i for i in range(k) if _distances(pts[:1], branches[i].points_m)[0] < 1e-9]
        for i in range(k):
            if i in hosts:
                continue
            clearance = 0.5 * (arm.width_m + branches[i].width_m)
            near = _distances(pts, np.asarray(branches[i].points_m)) < clearance - 1e-6
            assert not (near & (root >= 2 * clearance + 1e-6)).any(), (seed, k, i)


def test_a_groove_over_another_is_not_drawn():
    """crack-complex-3's seed drew two wide side branches over other grooves (one crossing
    the trunk, one along another side branch); its print has three side branches."""
    s = build_tile("crack-complex-3", px_per_m=PX)
    assert len(s.cracks) == 5
    # the other tiles' streams are untouched: no side branch of theirs was dropped
    assert [
        len(build_tile(t, px_per_m=PX).cracks) for t in ("crack-complex-1", "crack-complex-2")
    ] == [3, 3]


def test_paper_tile_set():
    panda = tile_ids("panda")
    kinds = [tile_definition(t)["kind"] for t in panda]
    assert kinds.count("crack") == 9 and kinds.count("bumpy") == 3 and kinds.count("flat") == 1
    shapes = [
        tile_definition(t).get("shape") for t in panda if tile_definition(t)["kind"] == "crack"
    ]
    assert shapes.count("simple") == shapes.count("y") == shapes.count("complex") == 3
    n_branches, widths, lengths = [], [], []
    for t in panda[:9]:
        s = build_tile(t, px_per_m=PX)
        assert s.size_m == (0.125, 0.125)
        n_branches.append(len(s.cracks))
        widths += [b.width_m for b in s.cracks]
        lengths += [b.length_m for b in s.cracks]
    assert 1 <= min(n_branches) and max(n_branches) <= 6
    assert 1.5e-3 <= min(widths) and max(widths) <= 7e-3
    assert 0.01 <= min(lengths) and max(lengths) <= 0.16


def test_rig2020_set():
    widths = sorted(build_tile(t, px_per_m=PX).cracks[0].width_m for t in tile_ids("rig2020")
                    if tile_definition(t)["kind"] == "crack")  # fmt: skip
    assert widths == pytest.approx([0.001, 0.002, 0.005, 0.008, 0.010])
    wavy = build_tile("rig-wavy", px_per_m=4000)
    # "1 mm amplitude" read as 1 mm peak to peak (tiles.yaml: what the real P shows).
    assert np.ptp(wavy.height_m) == pytest.approx(0.001, abs=4e-5)  # sampled at pixel centres
    u = np.linspace(0.005, 0.055, 2001)
    h = wavy.height_at(np.column_stack([u, np.full_like(u, 0.03)]))
    crossings = np.sum(np.diff(np.sign(h)) != 0)
    assert crossings == pytest.approx(2 * 0.05 / 0.005, abs=1)  # 5 mm period


def test_unknown_tile():
    with pytest.raises(ValueError, match="'tile_id' parameter"):
        build_tile("nope")


def test_surface_from_mask_real_crack(real_cracks):
    _, mask = real_cracks["001"]
    s = surface_from_mask(mask, surface_id="cf-001", px_per_m=4000)
    assert isinstance(s, Surface) and s.has_groove
    assert len(s.cracks) >= 1 and (s.height_m < 0).sum() == mask.sum()
