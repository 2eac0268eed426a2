"""Crack detection: AP50 on hand-built boxes, scene ground truth, training and its cache."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cracklib import metrics, vision
from cracklib.pipeline import cache
from emulator.camera import CameraSpec
from emulator.scenes import CRACK_LOOKS, SCENE_KINDS, random_scene, scene_dataset

SMALL = CameraSpec(width_px=160, height_px=120)
BOX = [0.0, 0.0, 10.0, 10.0]
FAR = [50.0, 50.0, 60.0, 60.0]


# ---------------------------------------------------------------------------
# Average precision on hand-built cases
# ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("pred_boxes", "pred_scores", "gt_boxes", "expected"),
    [
        # perfect: every crack found once, nothing else
        ([[BOX], [FAR]], [[0.9], [0.8]], [[BOX], [FAR]], (1.0, 1.0, 1.0)),
        # nothing detected
        ([[], []], [[], []], [[BOX], [FAR]], (0.0, math.nan, 0.0)),
        # only false positives
        ([[FAR], [BOX]], [[0.9], [0.8]], [[BOX], [FAR]], (0.0, 0.0, 0.0)),
        # half right: one crack found (score 0.9), a miss beside the other (0.8):
        # recall 0.5 at precision 1, then precision falls -> AP = 0.5 * 1
        ([[BOX], [FAR]], [[0.9], [0.8]], [[BOX], [BOX]], (0.5, 0.5, 0.5)),
        # a false positive ranked above the true one: precision 1/2 at recall 1
        ([[FAR, BOX]], [[0.9, 0.8]], [[BOX]], (0.5, 0.5, 1.0)),
        # a duplicate is a false positive (the crack is already taken)
        ([[BOX, BOX]], [[0.9, 0.8]], [[BOX]], (1.0, 0.5, 1.0)),
        # a box with IoU exactly 0.5 counts; the low-scoring extra is below the threshold
        ([[[0, 0, 10, 5], FAR]], [[0.9, 0.2]], [[BOX]], (1.0, 1.0, 1.0)),
    ],
)
def test_average_precision_hand_built(pred_boxes, pred_scores, gt_boxes, expected):
    r = metrics.average_precision(pred_boxes, pred_scores, gt_boxes, score_threshold=0.5)
    got = (r["ap"], r["precision"], r["recall"])
    np.testing.assert_allclose(got, expected, equal_nan=True)
    assert r["n_gt"] == sum(len(g) for g in gt_boxes)


def test_average_precision_two_of_three_by_hand():
    # 3 cracks; ranked detections TP (0.9), FP (0.8), TP (0.7): precisions 1, 1/2, 2/3 at
    # recalls 1/3, 1/3, 2/3; the envelope gives 1/3 * 1 + 1/3 * 2/3 = 5/9.
    gt = [[BOX, FAR], [BOX]]
    pred = [[BOX, [100, 100, 110, 110]], [BOX]]
    r = metrics.average_precision(pred, [[0.9, 0.8], [0.7]], gt, score_threshold=0.75)
    assert r["ap"] == pytest.approx(5 / 9)
    assert (r["precision"], r["recall"], r["n_detections"]) == (0.5, pytest.approx(1 / 3), 2)


def test_average_precision_without_ground_truth_is_nan():
    r = metrics.average_precision([[BOX]], [[0.9]], [[]])
    assert math.isnan(r["ap"]) and r["precision"] == 0.0 and math.isnan(r["recall"])


@pytest.mark.parametrize(
    ("args", "error", "match"),
    [
        (([[BOX]], [[0.9]], []), ValueError, "one entry per image"),
        (([[BOX]], [[0.9, 0.8]], [[BOX]]), ValueError, "one score per box"),
        (([[[0, 0, 1]]], [[0.9]], [[BOX]]), ValueError, r"shape \(K, 4\)"),
        (([[[5, 0, 1, 1]]], [[0.9]], [[BOX]]), ValueError, "x0 <= x1"),
    ],
)
def test_average_precision_rejects_bad_input(args, error, match):
    with pytest.raises(error, match=match):
        metrics.average_precision(*args)


def test_box_iou_exact():
    iou = metrics.box_iou([BOX, [0, 0, 0, 0]], [BOX, [5, 5, 15, 15], FAR])
    np.testing.assert_allclose(iou, [[1.0, 25 / 175, 0.0], [0.0, 0.0, 0.0]])


def test_crops_offsets_map_back_to_the_image():
    img = np.arange(50 * 80, dtype=np.uint16).reshape(50, 80) % 251
    img = img.astype(np.uint8)
    before = img.copy()
    parts, offsets = vision.crops(
        img, [[10.2, 5.0, 20.0, 9.4], [70.0, 40.0, 79.5, 49.5]], margin_px=2
    )
    assert offsets.tolist() == [[8, 3], [68, 38]]
    assert parts[0].shape == (10, 15) and parts[1].shape == (12, 12)
    c, r = offsets[0]
    np.testing.assert_array_equal(parts[0], img[r : r + 10, c : c + 15])
    parts[0][:] = 0  # a copy: the image is untouched
    np.testing.assert_array_equal(img, before)
    empty, none = vision.crops(img, np.zeros((0, 4)))
    assert empty == [] and none.shape == (0, 2)
    with pytest.raises(ValueError, match="'margin_px' must be an integer >= 0"):
        vision.crops(img, [BOX], margin_px=-1)


def _online_crop(image, box, margin_px):
    """The former ``online._crop`` (online loop and rig), kept as the reference."""
    h, w = image.shape[:2]
    x0, y0, x1, y1 = np.asarray(box, float)
    c0 = int(np.clip(np.floor(x0) - margin_px, 0, w - 1))
    r0 = int(np.clip(np.floor(y0) - margin_px, 0, h - 1))
    c1 = int(np.clip(np.ceil(x1) + margin_px + 1, c0 + 2, w))
    r1 = int(np.clip(np.ceil(y1) + margin_px + 1, r0 + 2, h))
    return image[r0:r1, c0:c1], np.array([c0, r0])


def test_crops_is_the_online_crop_and_holds_the_box():
    rng = np.random.default_rng(0)
    for _ in range(300):
        h, w = (int(v) for v in rng.integers(1, 60, size=2))
        img = rng.integers(0, 256, size=(h, w, 3), dtype=np.uint8)
        corners = rng.uniform(-15, [w + 15, h + 15], size=(6, 2))
        boxes = np.hstack(
            [np.minimum(corners[:3], corners[3:]), np.maximum(corners[:3], corners[3:])]
        )
        boxes[0] = [0, 0, w - 1, h - 1]  # touching every border
        boxes[1, 2:] = boxes[1, :2]  # a point
        boxes[2] = np.round(boxes[2])  # integer corners
        margin = int(rng.integers(0, 12))
        parts, offsets = vision.crops(img, boxes, margin_px=margin)
        assert offsets.dtype == np.int64 and offsets.shape == (len(boxes), 2)
        for box, part, offset in zip(boxes, parts, offsets, strict=True):
            ref, ref_offset = _online_crop(img, box, margin)
            assert part.dtype == ref.dtype and part.shape == ref.shape
            np.testing.assert_array_equal(part, ref)
            np.testing.assert_array_equal(offset, ref_offset)
            # Every image pixel the box touches lies in the crop, whether pixel c
            # covers [c, c + 1) or [c - 0.5, c + 0.5): floor(x0) .. floor(x1 + 0.5).
            x0, y0, x1, y1 = box
            cols = range(max(math.floor(x0), 0), min(math.floor(x1 + 0.5) + 1, w))
            rows = range(max(math.floor(y0), 0), min(math.floor(y1 + 0.5) + 1, h))
            c, r = offset
            for lo, hi, first, n in ((cols.start, cols.stop, c, part.shape[1]),
                                     (rows.start, rows.stop, r, part.shape[0])):  # fmt: skip
                if lo < hi:
                    assert first <= lo and hi <= first + n


def test_crops_names_the_one_crop_of_the_product():
    import inspect

    from cracklib.pipeline import online
    from emulator import rig

    assert not hasattr(online, "_crop")
    for fn in (online.explore_scene, rig.plain_render_truth):
        assert "crops(image, boxes, margin_px=" in inspect.getsource(fn)


# ---------------------------------------------------------------------------
# Scenes
# ---------------------------------------------------------------------------
def _dark_grey(image: np.ndarray) -> np.ndarray:
    """Crack and paint pixels: dark and grey (the table is brown: red >> blue)."""
    rgb = image.astype(int)
    return (rgb.mean(axis=2) < 120) & (np.abs(rgb[..., 0] - rgb[..., 2]) < 10)


@pytest.mark.parametrize("seed", [3, 11, 12, 20])
def test_scene_boxes_lie_in_the_image_and_hold_the_crack_pixels(seed):
    scene = random_scene(rng=seed, kind_weights={"board": 1, "procedural_tile": 1}, lighting=False)
    h, w = scene.image.shape[:2]
    assert scene.n_boxes >= 1 and scene.boxes_px.shape == (scene.n_boxes, 4)
    b = scene.boxes_px
    assert np.all(b[:, :2] >= -0.5) and np.all(b[:, 2] <= w - 0.5) and np.all(b[:, 3] <= h - 0.5)
    assert np.all(b[:, 2:] > b[:, :2] + 4)
    assert set(scene.labels) <= set(CRACK_LOOKS) and len(scene.cracks) == scene.n_boxes
    # Every dark grey pixel away from the image's border lies in a box (cracks with
    # less than MIN_VISIBLE_M in view, at the border, have none).
    dark = _dark_grey(scene.image)
    rows, cols = np.nonzero(dark[30:-30, 30:-30])
    rows, cols = rows + 30, cols + 30
    inside = np.zeros(len(rows), bool)
    for x0, y0, x1, y1 in b:
        inside |= (cols >= x0 - 1) & (cols <= x1 + 1) & (rows >= y0 - 1) & (rows <= y1 + 1)
    assert len(rows) > 50 and inside.all()
    # A box of a plain crack is tight: its dark pixels reach each of its sides.
    for (x0, y0, x1, y1), look in zip(b, scene.labels, strict=True):
        if look not in ("crack", "painted"):
            continue
        r0, r1 = int(np.ceil(y0)), int(np.floor(y1)) + 1
        c0, c1 = int(np.ceil(x0)), int(np.floor(x1)) + 1
        rr, cc = np.nonzero(dark[r0:r1, c0:c1])
        assert rr.min() <= 4 and cc.min() <= 4
        assert rr.max() >= r1 - r0 - 5 and cc.max() >= c1 - c0 - 5


def test_scene_generation_is_seeded():
    a = random_scene(rng=5, camera=SMALL)
    b = random_scene(rng=5, camera=SMALL)
    c = random_scene(rng=6, camera=SMALL)
    np.testing.assert_array_equal(a.image, b.image)
    np.testing.assert_array_equal(a.boxes_px, b.boxes_px)
    assert a.labels == b.labels and a.seed == 5
    assert not np.array_equal(a.image, c.image)
    scenes = scene_dataset(3, rng=1, camera=SMALL)
    again = scene_dataset(3, rng=1, camera=SMALL)
    for s, t in zip(scenes, again, strict=True):
        np.testing.assert_array_equal(s.image, t.image)
    one = random_scene(rng=scenes[2].seed, camera=SMALL)
    np.testing.assert_array_equal(one.image, scenes[2].image)
    # Rendered side by side: the same scenes, in the same order.
    side = scene_dataset(3, rng=1, camera=SMALL, n_jobs=2)
    for s, t in zip(scenes, side, strict=True):
        np.testing.assert_array_equal(s.image, t.image)
        np.testing.assert_array_equal(s.boxes_px, t.boxes_px)
        assert s.seed == t.seed and s.labels == t.labels


@pytest.mark.parametrize("seed", range(4))
def test_blank_scene_has_no_box(seed):
    scene = random_scene(rng=seed, kind_weights={"blank": 1}, camera=SMALL)
    assert scene.kind == "blank" and scene.boxes_px.shape == (0, 4) and scene.labels == ()
    assert not scene.surface.cracks
    assert scene.image.std() > 1  # not a constant image: the tile and the table are seen


def test_scene_kinds_and_lighting_vary():
    scenes = scene_dataset(12, rng=2, camera=SMALL)
    assert {s.kind for s in scenes} <= set(SCENE_KINDS) and len({s.kind for s in scenes}) >= 3
    assert len({s.lighting.intensity for s in scenes}) == len(scenes)
    fixed = random_scene(rng=2, camera=SMALL, lighting=False)
    assert fixed.lighting == SMALL.lighting


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"rng": None}, TypeError, "'rng' must be an int seed"),
        ({"rng": 0, "kind_weights": {"tiles": 1}}, ValueError, "'kind_weights' parameter"),
        ({"rng": 0, "kind_weights": {"board": 0}}, ValueError, "positive weight"),
        ({"rng": 0, "camera": (640, 480)}, TypeError, "'camera' must be a CameraSpec"),
        ({"rng": 0, "lighting": "on"}, TypeError, "'lighting' must be a bool"),
    ],
)
def test_random_scene_rejects_bad_input(kwargs, error, match):
    with pytest.raises(error, match=match):
        random_scene(**kwargs)


def test_scene_dataset_rejects_bad_n():
    with pytest.raises(ValueError, match="'n_jobs'"):
        scene_dataset(2, rng=0, n_jobs=0)
    with pytest.raises(ValueError, match="'n' must be an integer >= 0"):
        scene_dataset(-1, rng=0)


# ---------------------------------------------------------------------------
# Detector: training, detection, cache
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def tiny_scenes():
    return scene_dataset(4, rng=0, kind_weights={"procedural_tile": 1, "blank": 0.3}, camera=SMALL)


def _train(scenes, **kwargs):
    options = {"epochs": 1, "seed": 0, "image_size": 96, "batch_size": 2, "max_steps": 2}
    return vision.train_detector(scenes, **{**options, **kwargs})


def test_tiny_detector_trains_and_detects(tiny_scenes):
    det = _train(tiny_scenes)
    assert det.meta["n_steps"] == 2 and len(det.meta["losses"]) == 1
    boxes, scores = det.detect(tiny_scenes[0].image, score_threshold=0.0)
    assert boxes.ndim == 2 and boxes.shape[1] == 4 and scores.shape == (len(boxes),)
    assert np.all(np.diff(scores) <= 0) and np.all(boxes[:, 2:] >= boxes[:, :2])
    assert np.all(boxes >= -0.5) and np.all(boxes[:, [2]] <= SMALL.width_px - 0.5)
    none, no_scores = det.detect(tiny_scenes[0].image, score_threshold=1.0)
    assert none.shape == (0, 4) and no_scores.shape == (0,)
    grey = det.detect(tiny_scenes[0].image.mean(axis=2).astype(np.uint8), score_threshold=0.0)
    assert grey[0].shape[1] == 4
    r = vision.evaluate_ap50(det, tiny_scenes)
    assert {"ap50", "precision", "recall", "ms_per_image"} <= set(r) and r["n_images"] == 4


def test_training_is_deterministic_given_a_seed(tiny_scenes):
    a, b = _train(tiny_scenes, seed=3), _train(tiny_scenes, seed=3)
    c = _train(tiny_scenes, seed=4)
    sa, sb, sc = a.state_dict(), b.state_dict(), c.state_dict()
    assert all(np.array_equal(sa[k].numpy(), sb[k].numpy()) for k in sa)
    assert not all(np.array_equal(sa[k].numpy(), sc[k].numpy()) for k in sa)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"epochs": 0}, ValueError, "'epochs' must be an integer >= 1"),
        ({"architecture": "resnet"}, ValueError, "'architecture' parameter"),
        ({"progress": "yes"}, TypeError, "'progress' must be None"),
        ({"learning_rate": -1.0}, ValueError, "'learning_rate' must be a finite number"),
    ],
)
def test_train_detector_rejects_bad_input(tiny_scenes, kwargs, error, match):
    with pytest.raises(error, match=match):
        _train(tiny_scenes, **kwargs)


def test_train_detector_needs_boxes_and_scenes(tiny_scenes):
    blank = [s for s in tiny_scenes if s.n_boxes == 0] or [
        random_scene(rng=0, kind_weights={"blank": 1}, camera=SMALL)
    ]
    with pytest.raises(ValueError, match="at least one ground-truth box"):
        _train(blank)
    with pytest.raises(TypeError, match="'image' and 'boxes_px' attributes"):
        _train([np.zeros((8, 8, 3))])


def test_cache_reloads_instead_of_retraining(tiny_scenes, tmp_path, monkeypatch):
    calls = []
    real = vision.train_detector

    def once(scenes, **kwargs):
        if calls:
            raise AssertionError("trained twice: the cache was not used")
        calls.append(1)
        return real(scenes, **kwargs, max_steps=1)

    monkeypatch.setattr(vision.detector, "train_detector", once)
    options = {
        "dataset_params": {"n": 4, "seed": 0},
        "epochs": 1,
        "image_size": 96,
        "batch_size": 2,
        "folder": tmp_path,
    }
    first = cache.load_or_train_detector(lambda: tiny_scenes, **options)
    made = []
    second = cache.load_or_train_detector(lambda: made.append(1) or tiny_scenes, **options)
    assert (first.meta["loaded"], second.meta["loaded"]) == (False, True)
    assert made == [] and len(calls) == 1 and first.meta["key"] == second.meta["key"]
    img = tiny_scenes[0].image
    for x, y in zip(
        first.detect(img, score_threshold=0.0),
        second.detect(img, score_threshold=0.0),
        strict=True,
    ):
        np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-4)
    assert len(list(tmp_path.glob("detector-*.pt"))) == 1
    # Another parameter, another model.
    with pytest.raises(AssertionError, match="trained twice"):
        cache.load_or_train_detector(tiny_scenes, **{**options, "epochs": 2})


# ---------------------------------------------------------------------------
# The separable RoI Align against torchvision's
# ---------------------------------------------------------------------------
def _model_roi_inputs(dtype, seed):
    """Random feature maps and proposals of the default detector's shapes.

    Features: the backbone's map of a 320 x 240 input (padded to 320 x 256 by
    torchvision's transform, a multiple of 32): 128 x 8 x 10. Proposals: like
    the RPN's, clipped to the 320 x 240 image; with boxes on each border, the
    whole image, one-pixel-wide and zero-wide boxes at the borders.
    """
    import torch

    config = vision.DetectorConfig()
    width, height = config.image_size_px, vision.detector._input_sizes(config)[0]
    model = vision.detector._build_model(config)
    with torch.no_grad():
        shape = model.backbone(torch.zeros(1, 3, 256, width)).shape[1:]
    gen = torch.Generator().manual_seed(seed)
    features = torch.randn(2, *shape, generator=gen, dtype=dtype)
    size = torch.tensor([width, height, width, height], dtype=dtype)
    proposals = []
    for _ in range(2):
        xy = torch.rand(200, 2, generator=gen, dtype=dtype) * size[:2]
        wh = torch.rand(200, 2, generator=gen, dtype=dtype) * size[:2] * 0.7
        b = torch.cat([xy, xy + wh], 1).clamp(min=torch.zeros(4, dtype=dtype), max=size)
        w, h = float(width), float(height)
        b[:4] = torch.tensor([[0, 0, w, h], [0, 0, 1, h], [w - 1, 0, w, h], [0, h, w, h]])
        b[4:24, 0], b[24:44, 1], b[44:64, 2], b[64:84, 3] = 0, 0, w, h
        b[84:94, 2] = b[84:94, 0] + 1.0  # one input pixel wide
        b[94:98, 0] = b[94:98, 2] = w  # zero width on the right border
        proposals.append(b)
    return model.roi_heads.box_roi_pool, features, proposals, [(height, width)] * 2


@pytest.mark.parametrize(
    ("dtype_name", "atol"),
    [
        # Same formula: agreement to rounding of float64.
        ("float64", 1e-12),
        # Rounding only: each output sums 4 x 4 weighted features (|f| < 5 here) in
        # another order, float32 epsilon 1.2e-7; observed 4.9e-6 on these inputs.
        ("float32", 1e-5),
    ],
)
def test_separable_roi_align_equals_torchvision_roi_align(dtype_name, atol):
    import torch
    from torchvision.ops import roi_align

    dtype = getattr(torch, dtype_name)
    pool, features, proposals, image_shapes = _model_roi_inputs(dtype, seed=0)
    # What the model uses: output 7 x 7 (the box head's input), 2 x 2 samples per bin,
    # the backbone's stride, pixel-centre ("aligned") coordinates.
    assert (pool.output_size, pool.sampling_ratio, pool.stride) == (7, 2, 32)
    features.requires_grad_(True)
    ours = pool({"0": features}, proposals, image_shapes)
    ref = roi_align(
        features,
        proposals,
        output_size=pool.output_size,
        spatial_scale=1.0 / pool.stride,
        sampling_ratio=pool.sampling_ratio,
        aligned=True,
    )
    assert ours.shape == ref.shape == (400, features.shape[1], 7, 7)
    torch.testing.assert_close(ours, ref, rtol=0.0, atol=atol)
    # The backward pass (the reason for the separable form) agrees too, relative to
    # the gradients' size (each sums up to hundreds of boxes; float32: 1.3e-4 of 52).
    g = torch.randn(ours.shape, generator=torch.Generator().manual_seed(1), dtype=dtype)
    (grad_ours,) = torch.autograd.grad(ours, features, g)
    (grad_ref,) = torch.autograd.grad(ref, features, g)
    torch.testing.assert_close(
        grad_ours, grad_ref, rtol=0.0, atol=atol * float(grad_ref.abs().max())
    )
