"""cracklib.pipeline.online: the closed loop on a fake rig and on the emulator."""

from __future__ import annotations

import numpy as np
import pytest

from cracklib.pipeline.online import explore_scene
from cracklib.types import CHANNELS, Recording


class FakeRig:
    """A rig whose camera sees a dark bar and whose scans record nothing special."""

    def __init__(self, image, *, unreachable=()):
        self.image = image
        self.clock_s = 0.0
        self.unreachable = set(unreachable)
        self.plans = []

    px_per_m = 2000.0

    def render(self):
        return self.image

    def pixel_to_world(self, px):
        px = np.asarray(px, float).reshape(-1, 2)
        return np.column_stack([px / self.px_per_m, np.zeros(len(px))])

    def execute(self, plan, *, meta=None):
        from emulator.rig import RigRun

        self.plans.append(plan)
        recs, failures = [], []
        for s in plan.scans:
            if s.node_index in self.unreachable:
                failures.append({"node_id": s.node_index, "reason": "out of reach"})
                continue
            t = np.arange(400) / 400.0
            meta = {"acquisition_id": f"n{s.node_index}", "node_id": s.node_index}
            recs.append(Recording(t, {c: np.zeros(400) for c in CHANNELS}, meta))
        self.clock_s += plan.duration_s
        return RigRun(tuple(recs), tuple(failures), plan.duration_s)


class BoxDetector:
    def __init__(self, boxes):
        self.boxes = np.asarray(boxes, float).reshape(-1, 4)

    def detect(self, image):
        return self.boxes, np.ones(len(self.boxes))


def y_image():
    import cv2

    img = np.full((200, 300, 3), 210, np.uint8)
    cv2.line(img, (150, 100), (150, 30), (30, 30, 30), 5)
    cv2.line(img, (150, 100), (90, 160), (30, 30, 30), 5)
    cv2.line(img, (150, 100), (210, 160), (30, 30, 30), 5)
    return img


def test_loop_keeps_every_stage():
    rig = FakeRig(y_image())
    out = explore_scene(rig, detector=BoxDetector([[80, 20, 220, 170]]),
                        classify=lambda recs: np.full(len(recs), 0.9))  # fmt: skip
    (crack,) = out.cracks
    assert crack.graph.n_branches == 3 and len(crack.nodes) == 3
    assert crack.plan.n_scans == 3 and len(crack.recordings) == 3
    assert crack.confirmed and crack.n_branches == 3
    assert out.n_nodes == 3 and out.robot_time_s == pytest.approx(crack.plan.duration_s)
    # Scan points were projected through the crop's offset into image pixels.
    starts_px = np.array([s.start_m[:2] for s in crack.plan.scans]) * rig.px_per_m
    assert np.all((starts_px[:, 0] > 60) & (starts_px[:, 0] < 240))


def test_nothing_found_is_a_result():
    out = explore_scene(FakeRig(np.full((100, 100, 3), 200, np.uint8)),
                        detector=BoxDetector([]), classify=lambda r: np.zeros(len(r)))  # fmt: skip
    assert out.found_nothing and out.cracks == () and out.robot_time_s == 0


def test_empty_crop_is_reported_not_dropped():
    img = y_image()
    out = explore_scene(FakeRig(img), detector=BoxDetector([[5, 150, 40, 190]]),
                        classify=lambda r: np.zeros(len(r)))  # fmt: skip
    assert len(out.cracks) == 1 and out.cracks[0].note == "empty graph"
    assert out.found_nothing


def test_unreachable_scan_skipped_with_reason():
    rig = FakeRig(y_image(), unreachable={1})
    out = explore_scene(rig, detector=BoxDetector([[80, 20, 220, 170]]),
                        classify=lambda recs: np.full(len(recs), 0.2))  # fmt: skip
    crack = out.cracks[0]
    assert len(crack.recordings) == 2
    assert crack.failures == ({"node_id": 1, "reason": "out of reach"},)
    assert not crack.confirmed


def test_bad_arguments():
    with pytest.raises(ValueError, match="'threshold' must lie in"):
        explore_scene(FakeRig(y_image()), detector=BoxDetector([]), classify=len, threshold=2)
    with pytest.raises(ValueError, match="'vision_method' parameter"):
        explore_scene(FakeRig(y_image()), detector=BoxDetector([]), classify=len,
                      vision_method="deep")  # fmt: skip


def test_on_the_emulator_with_ground_truth_boxes():
    """The loop on the emulated robot; a crack scan's truth comes from the geometry."""
    from emulator.finger import FingerSensor, load_params
    from emulator.rig import EmulatedRig
    from emulator.tiles import build_tile
    from emulator.world import World

    params, setups = load_params()
    surface = build_tile("crack-y-1", px_per_m=2000)
    with World(surface) as world:
        rig = EmulatedRig(world, FingerSensor(params, setups["panda"], rng=0), rng=0)
        pts = np.vstack([b.points_m for b in surface.cracks])
        px = world.camera.world_to_pixel(world.tile_pose.tile_to_world(pts))
        box = [*px.min(axis=0) - 8, *px.max(axis=0) + 8]
        out = explore_scene(rig, detector=BoxDetector([box]),
                            classify=lambda recs: np.full(len(recs), 0.5))  # fmt: skip
        crack = out.cracks[0]
        assert len(crack.recordings) >= 3
        truths = [rig.truth(r) for r in crack.recordings]
    # Each planned scan crosses the branch it was planned for.
    assert sum(t["label"] == "crack" for t in truths) >= 3
    assert out.robot_time_s == pytest.approx(crack.plan.duration_s, rel=0.05)


def test_explore_surface_labels_from_geometry():
    from cracklib.pipeline.datasets import explore_surface
    from emulator.surfaces import TilePose
    from emulator.tiles import build_tile

    surface = build_tile("painted-y", px_per_m=2000)
    pose = TilePose(centre_m=(0.5, 0.0), yaw_rad=0.3, top_z_m=surface.thickness_m,
                    size_m=surface.size_m)  # fmt: skip
    from emulator.world import World

    with World(surface, tile_pose=pose) as world:
        pts = np.vstack([b.points_m for b in surface.cracks])
        px = world.camera.world_to_pixel(pose.tile_to_world(pts))
    box = [*px.min(axis=0) - 8, *px.max(axis=0) + 8]
    result, recs = explore_surface(surface, pose, detector=BoxDetector([box]),
                                   classify=lambda r: np.full(len(r), 0.7), rng=0,
                                   meta={"exploration": "p0"})  # fmt: skip
    assert len(recs) == result.n_nodes >= 3
    # Paint: vision found it, the geometry says no groove; vision's branch lengths are kept.
    assert all(r.label == "no_crack" and r.meta["truth"]["painted"] for r in recs)
    assert all(r.meta["measured"]["length_m"] > 0.005 for r in recs)


class DarkBoxDetector:
    """A detector that boxes the image's dark pixels (a groove's shadow on a bright tile)."""

    def detect(self, image):
        gray = image.mean(axis=2)
        top = np.percentile(gray, 99)
        ty, tx = np.nonzero(gray > 0.8 * top)  # the bright tile
        tile = gray[ty.min() + 3 : ty.max() - 3, tx.min() + 3 : tx.max() - 3]
        ys, xs = np.nonzero(tile < 0.5 * top)
        ys, xs = ys + ty.min() + 3, xs + tx.min() + 3
        return np.array([[xs.min() - 8.0, ys.min() - 8.0, xs.max() + 8.0, ys.max() + 8.0]]), [0.9]


def test_an_explorations_noise_does_not_depend_on_the_explorations_before_it():
    """Paired runs: what the first exploration scans leaves the second one's streams alone.

    (Each exploration its own stream, each scan its own: 0.24's one generator in scan order
    fails this, the first exploration's scans moving every later draw.)
    """
    from cracklib.pipeline.datasets import run_explorations
    from emulator.surfaces import TilePose
    from emulator.tiles import build_tile
    from emulator.world import World

    scene = {}
    for tile_id in ("crack-y-1", "flat"):
        s = build_tile(tile_id, px_per_m=2000)
        pose = TilePose(centre_m=(0.5, 0.0), yaw_rad=0.4, top_z_m=s.thickness_m,
                        size_m=s.size_m)  # fmt: skip
        scene[tile_id] = ("1", tile_id, s, pose)
    _, _, s, pose = scene["crack-y-1"]
    with World(s, tile_pose=pose) as world:
        pts = np.vstack([b.points_m for b in s.cracks])
        px = world.camera.world_to_pixel(pose.tile_to_world(pts))
    detector = BoxDetector([[*px.min(axis=0) - 8, *px.max(axis=0) + 8]])
    out = {}
    for first in ("crack-y-1", "flat"):  # the same box: the flat tile's crop has no graph
        recs, table = run_explorations(
            [scene[first], scene["crack-y-1"]], detector=detector,
            classify=lambda r: np.full(len(r), 0.7), rng=0, progress=False,
        )  # fmt: skip
        assert (table.nodes[0] > 0) == (first != "flat")
        out[first] = [r for r in recs if r.meta["exploration"] == "e001"]
    a, b = out["crack-y-1"], out["flat"]
    assert len(a) == len(b) >= 3
    for x, y in zip(a, b, strict=True):
        assert x.name == y.name
        for c in x.channels:
            assert np.array_equal(x.channels[c], y.channels[c]), (x.name, c)


def test_explore_surface_labels_and_matches_follow_the_geometry():
    """Physical invariants on the product's path: labels from the map, matches on the truth."""
    from cracklib.metrics import match_branches
    from cracklib.pipeline.datasets import explore_surface
    from emulator.rig import _segment_polyline_distance, plain_render_truth
    from emulator.surfaces import TilePose
    from emulator.tiles import build_tile
    from emulator.world import World

    surface = build_tile("crack-complex-3", px_per_m=2000)
    pose = TilePose(centre_m=(0.5, 0.01), yaw_rad=0.7, top_z_m=surface.thickness_m,
                    size_m=surface.size_m)  # fmt: skip
    with World(surface, tile_pose=pose) as world:
        pts = np.vstack([b.points_m for b in surface.cracks])
        px = world.camera.world_to_pixel(pose.tile_to_world(pts))
    box = [*px.min(axis=0) - 8, *px.max(axis=0) + 8]
    ground = plain_render_truth(surface, detector=DarkBoxDetector())
    result, recs = explore_surface(surface, pose, detector=BoxDetector([box]),
                                   classify=lambda r: np.full(len(r), 0.7), rng=0,
                                   meta={"exploration": "c0"}, paper_truth=ground)  # fmt: skip
    assert len(recs) >= 5
    edges = surface.truth.edges
    for r in recs:
        ends = pose.world_to_tile(np.array([r.meta["scan_start_m"], r.meta["scan_end_m"]]))
        line = ends[0] + np.linspace(0, 1, 600)[:, None] * (ends[1] - ends[0])
        # The label is the crossing of a true centre line, and every path here that dips into
        # a groove crosses one: the spur that the true graph's old rule dropped (a 5.6 mm
        # branch sticking out 5 mm) gave one path a groove's full depth and a no_crack label.
        dips = surface.height_at(line).min() < -0.5 * surface.depth_m
        assert (r.label == "crack") == dips, r.name
        m = r.meta["matched"]
        assert m["topology"] in ("one-to-one", "split", "merge", "split+merge", "unmatched")
        assert r.meta["detection_truth"]["crack"] == 0
        assert r.meta["detection_truth"]["n_branches"] == len(edges)
        assert r.meta["truth_paper"]["n_branches"] == len(ground)
        assert abs(r.meta["measured"]["crossing_angle_rad"]) < np.radians(60)
    assert sum(r.label == "crack" for r in recs) >= 0.8 * len(recs)
    # The plain render's branches lie on the true graph (it is the same crack, unrotated).

    for b in ground:  # the frame is right: every branch found lies on a groove
        mid = b["midpoint_m"]
        assert min(_segment_polyline_distance(mid, mid, e.points_m, n=2) for e in edges) < 5e-3
    g = match_branches([b["points_m"] for b in ground], [e.points_m for e in edges], tol_m=3e-3)
    assert len(g.pairs) >= len(edges) - 2
