"""The true crack graph and scan labels, checked against the surfaces' own maps."""

import numpy as np
import pytest

from emulator import scenes
from emulator.rig import match_to_truth, scan_truth
from emulator.surfaces import CrackBranchGeometry, crack_surface
from emulator.tiles import build_tile, tile_definition, tile_ids
from emulator.truth import scan_crossings, truth_graph

CRACK_TILES = [t for t in tile_ids("panda") if tile_definition(t)["kind"] != "flat"
               and tile_definition(t)["kind"] != "bumpy"]  # fmt: skip


def _line(a, b, n=600):
    return a + np.linspace(0.0, 1.0, n)[:, None] * (np.asarray(b) - np.asarray(a))


def _min_height_along(surface, a, b):
    return float(surface.height_at(_line(a, b)).min())


def _albedo_min_along(surface, a, b):
    return float(surface.albedo_at(_line(a, b)).min())


def test_y_and_complex_shapes_become_skeleton_graphs():
    trunk = CrackBranchGeometry(np.array([[0.0, 0.0], [0.01, 0.0], [0.02, 0.0]]), 0.003)
    cont = CrackBranchGeometry(np.array([[0.02, 0.0], [0.03, 0.001], [0.04, 0.0]]), 0.002)
    g = truth_graph([trunk, cont])  # a 2-arm point: one branch, two widths
    assert len(g.edges) == 1 and sorted(g.degree.tolist()) == [1, 1]
    assert np.isclose(g.edges[0].length_m, trunk.length_m + cont.length_m)
    assert sorted(set(g.edges[0].widths_m.tolist())) == [0.002, 0.003]
    side = CrackBranchGeometry(np.array([[0.01, 0.0], [0.01, 0.03]]), 0.002)
    g = truth_graph([trunk, cont, side])  # the side branch splits the trunk
    assert len(g.edges) == 3 and sorted(g.degree.tolist()) == [1, 1, 1, 3]
    stub = CrackBranchGeometry(np.array([[0.03, 0.001], [0.0302, 0.0025]]), 0.002)
    assert len(truth_graph([trunk, cont, stub]).edges) == 1  # a bulge of the host's rim
    stub = CrackBranchGeometry(np.array([[0.03, 0.001], [0.0302, 0.0032]]), 0.002)
    assert len(truth_graph([trunk, cont, stub]).edges) == 3  # a lobe as long as it is wide


def _plain_render(surface):
    """The camera's render of ``surface`` lying unrotated under it, cropped to the tile."""
    from emulator.surfaces import TilePose
    from emulator.world import World

    pose = TilePose(centre_m=(0.5, 0.0), yaw_rad=0.0, top_z_m=surface.thickness_m,
                    size_m=surface.size_m)  # fmt: skip
    with World(surface, tile_pose=pose, with_robot=False) as world:
        image = world.render()
        corners = world.camera.world_to_pixel(
            pose.tile_to_world(np.array([[0, 0], surface.size_m]))
        )
    (x0, y0), (x1, y1) = np.floor(corners.min(0)).astype(int), np.ceil(corners.max(0)).astype(int)
    return image[y0:y1, x0:x1]


@pytest.mark.parametrize("yaw", [0.6, 1.9])
def test_the_truth_keeps_the_spurs_the_camera_sees(yaw):
    """The true graph against the product's vision on the plain render of a T of 6 mm grooves:
    a spur whose centre line ends at the host's rim, or sticks out beyond it by a quarter of
    its width, is a bulge to both (until 0.24 the vision kept the second: its skeleton is
    longer than the pruning length); one that sticks out by three quarters of its width a
    branch to both (the earlier rule, a whole width, dropped it)."""
    from cracklib import vision

    w, c = 0.006, np.array([0.0625, 0.0625])
    d = np.array([np.cos(yaw), np.sin(yaw)])
    n = np.array([-d[1], d[0]])
    for stick_out, branches in ((0.0, 1), (0.25, 1), (0.75, 3)):
        host = [CrackBranchGeometry(np.array([c - 0.04 * d, c]), w),
                CrackBranchGeometry(np.array([c, c + 0.04 * d]), w)]  # fmt: skip
        spur = CrackBranchGeometry(np.array([c, c + (w / 2 + stick_out * w) * n]), w)
        s = crack_surface((*host, spur), surface_id="t", rng=0)
        assert len(s.truth.edges) == branches, stick_out
        assert len(vision.analyse(_plain_render(s)).branches) == branches, stick_out


@pytest.mark.parametrize("yaw", [0.3, 2.5])
def test_a_sharp_bend_where_the_crack_widens_is_one_branch_to_the_camera(yaw):
    """A 2.8 mm groove turning by 120 degrees into a 4.9 mm one (crack-complex-1's bend): one
    edge of the true graph, and one branch to the product's vision on the plain render; until
    0.24 the outer corner of the bend was a stub to the skeleton, which split the crack in
    three."""
    from cracklib import vision

    c = np.array([0.0625, 0.0625])
    d = np.array([np.cos(yaw), np.sin(yaw)])
    turn = np.radians(120.0)
    u = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]]) @ d
    arms = (CrackBranchGeometry(np.array([c - 0.045 * d, c]), 0.0028),
            CrackBranchGeometry(np.array([c, c + 0.02 * u]), 0.0049))  # fmt: skip
    s = crack_surface(arms, surface_id="t", rng=0)
    assert len(s.truth.edges) == 1
    assert vision.analyse(_plain_render(s)).n_branches == 1


def test_truth_edges_lie_on_the_grooves_and_paint_of_every_tile():
    """Physical invariant on the product's tiles: each edge's centre line is in its groove."""
    for tile in CRACK_TILES:
        s = build_tile(tile)
        graph = s.truth
        assert graph.edges, tile
        drawn = sum(b.length_m for b in s.cracks)
        assert sum(e.length_m for e in graph.edges) <= drawn + 1e-9, tile
        for e in graph.edges:
            pts = e.points_m[1:-1] if len(e.points_m) > 2 else e.points_m
            if e.kind == "painted":
                assert np.all(s.albedo_at(pts) < 0.3), tile
                assert np.all(s.height_at(pts) == 0.0), tile
            else:
                h = s.height_at(pts)
                px = 1.0 / s.px_per_m  # a screw head's rim blends over a pixel
                near = [s.height_at(pts + d) for d in ([px, 0], [-px, 0], [0, px], [0, -px])]
                under_screw = np.max([h, *near], axis=0) > 0
                assert np.all(h[~under_screw] < -0.5 * s.depth_m), tile
        assert {e.kind for e in graph.edges} == {
            {"crack": "groove", "painted": "painted"}.get(s.kind, "covered")
        }, tile


def test_scan_labels_follow_the_height_map_on_boards():
    """On boards that carry grooves and paint, a scan is a crack exactly when it dips."""
    seen = {"crack": 0, "no_crack": 0, "painted": 0}
    for seed in range(12):
        sc = scenes.random_scene(rng=seed, kind_weights={"board": 1.0})
        s = sc.surface
        if s.cover_m.any() or np.any(s.height_m > 0):
            continue  # screws and textile: the map's height is not the groove alone
        for e in s.truth.edges:
            arc = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(e.points_m, axis=0).T))])
            i = int(np.searchsorted(arc, arc[-1] / 2))
            i = min(max(i, 1), len(arc) - 1)
            t = e.points_m[i] - e.points_m[i - 1]
            n = np.array([-t[1], t[0]]) / np.hypot(*t)
            mid = e.points_m[i]
            a, b = mid - 0.015 * n, mid + 0.015 * n
            if np.any(a < 0) or np.any(b > np.array(s.size_m)):
                continue
            truth = scan_truth(s, a, b)
            dips = _min_height_along(s, a, b) < -0.5 * s.depth_m
            assert (truth["label"] == "crack") == dips, (seed, e.kind)
            if e.kind == "painted" and not dips:
                assert truth["painted"] and _albedo_min_along(s, a, b) < 0.3
                seen["painted"] += 1
            seen[truth["label"]] += 1
    assert seen["crack"] >= 5 and seen["painted"] >= 2, seen


def test_the_crossing_nearest_the_scan_middle_gives_the_width():
    wide = CrackBranchGeometry(np.array([[0.02, 0.0], [0.02, 0.06]]), 0.006)
    narrow = CrackBranchGeometry(np.array([[0.03, 0.0], [0.03, 0.06]]), 0.002)
    s = crack_surface((wide, narrow), surface_id="two", tile_size_m=0.06, px_per_m=2000, rng=0)
    t = scan_truth(s, [0.015, 0.03], [0.045, 0.03])  # middle at u = 30 mm: the narrow one
    assert t["label"] == "crack" and t["n_grooves_crossed"] == 2
    assert t["width_m"] == 0.002 and abs(t["crossing_offset_m"]) < 2e-4
    oblique = scan_crossings(s.truth, [0.015, 0.02], [0.045, 0.04])
    assert len(oblique) == 2
    assert np.isclose(oblique[0]["angle_rad"], np.arctan2(0.02, 0.03), atol=1e-6)
    with pytest.raises(ValueError, match="same point"):
        scan_crossings(s.truth, [0.01, 0.01], [0.01, 0.01])


def test_match_to_truth_reports_the_merge_of_a_trunk_and_its_continuation():
    trunk = CrackBranchGeometry(np.array([[0.01, 0.03], [0.03, 0.03]]), 0.003)
    arm1 = CrackBranchGeometry(np.array([[0.03, 0.03], [0.05, 0.04]]), 0.003)
    arm2 = CrackBranchGeometry(np.array([[0.03, 0.03], [0.05, 0.02]]), 0.003)
    s = crack_surface((trunk, arm1, arm2), surface_id="y", tile_size_m=0.06, px_per_m=2000,
                      rng=0)  # fmt: skip
    # Vision joins the trunk and one arm into one branch and misses nothing else.
    seen = [np.array([[0.01, 0.03], [0.03, 0.03], [0.05, 0.04]]),
            np.array([[0.03, 0.03], [0.05, 0.02]])]  # fmt: skip
    matched, detection = match_to_truth(seen, s.truth)
    assert matched[0]["topology"] == "merge" and matched[1]["topology"] == "one-to-one"
    # each free tip runs on by the groove's half width (the cut's rounded end)
    assert np.isclose(matched[0]["group_true_length_m"], trunk.length_m + arm1.length_m + 0.003)
    assert np.isclose(matched[1]["length_m"], arm2.length_m + 0.0015)
    assert detection == {"crack": 0, "n_branches": 3, "n_branches_drawn": 3,
                         "n_topology_errors": detection["n_topology_errors"]}  # fmt: skip
    assert detection["n_topology_errors"] >= 1
    nothing, det = match_to_truth([], s.truth)
    assert nothing == [] and det["crack"] is None
    # The measured lengths, where given (the simplified polylines'), are what the groups sum.
    given, _ = match_to_truth(seen, s.truth, lengths_m=[0.04, 0.02])
    assert given[0]["group_measured_length_m"] == pytest.approx(0.04)
    assert [m["branch"] for m in given] == [m["branch"] for m in matched]
    with pytest.raises(ValueError, match="one length per branch"):
        match_to_truth(seen, s.truth, lengths_m=[0.04])
