"""The learned segmenter: data split, training, inference, shipped weights on real photographs."""

from __future__ import annotations

import os
import shutil

import cv2
import numpy as np
import pytest

from cracklib import vision
from cracklib.metrics import skeleton_prf
from cracklib.pipeline import io, paths, training
from cracklib.vision import segmenter


def _bar(shape=(96, 160), width=4, level=60, background=180):
    img = np.full(shape, background, np.uint8)
    r = shape[0] // 2
    img[r - width // 2 : r - width // 2 + width, 10:-10] = level
    mask = img < (level + background) / 2
    return img, mask


def _rows(n_photos=4, per_photo=2, source="synthetic", seed=0):
    rng = np.random.default_rng(seed)
    rows = []
    for p in range(n_photos):
        for k in range(per_photo):
            img, mask = _bar((128, 128), width=int(rng.integers(2, 6)))
            img = np.clip(img + rng.normal(0, 8, img.shape), 0, 255).astype(np.uint8)
            rows.append({"name": f"p{p}-{k}", "source": source, "photo": f"p{p}",
                         "grey": img, "mask": mask})  # fmt: skip
    return rows


def test_split_never_shares_a_photograph_and_is_stable():
    rows = _rows(10, 3, "a") + _rows(8, 2, "b")
    train, test = segmenter.split_by_photo(rows)
    key = lambda r: (r["source"], r["photo"])  # noqa: E731
    assert {key(r) for r in train}.isdisjoint({key(r) for r in test})
    assert len({key(r) for r in test if r["source"] == "a"}) == round(0.25 * 10)
    assert len({key(r) for r in test if r["source"] == "b"}) == round(0.25 * 8)
    again = segmenter.split_by_photo(list(reversed(rows)))[1]
    assert {key(r) for r in again} == {key(r) for r in test}
    with pytest.raises(ValueError, match="test_fraction"):
        segmenter.split_by_photo(rows, test_fraction=1.0)


def test_load_folder_names_what_is_missing(tmp_path):
    with pytest.raises(FileNotFoundError, match="'image/' and 'mask/'"):
        training.load_folder(tmp_path)
    (tmp_path / "image").mkdir()
    (tmp_path / "mask").mkdir()
    img, mask = _bar()
    cv2.imwrite(str(tmp_path / "image" / "a-1.png"), img)
    with pytest.raises(FileNotFoundError, match="a-1.png has no mask"):
        training.load_folder(tmp_path)
    cv2.imwrite(str(tmp_path / "mask" / "a-1.png"), mask[:-1].astype(np.uint8) * 255)
    with pytest.raises(ValueError, match="mask shape"):
        training.load_folder(tmp_path)
    cv2.imwrite(str(tmp_path / "mask" / "a-1.png"), mask.astype(np.uint8) * 255)
    (row,) = training.load_folder(tmp_path, source="mine")
    assert (row["source"], row["photo"]) == ("mine", "a")
    assert np.array_equal(row["mask"], mask)


def test_normalise_removes_brightness_contrast_and_shading():
    img, _ = _bar((120, 200))
    ramp = np.linspace(-40, 40, 200)[None, :]
    other = np.clip(0.6 * img + 30 + ramp, 0, 255).astype(np.uint8)
    a, b = segmenter.normalise(img), segmenter.normalise(other)
    centre = (slice(40, 80), slice(40, 160))
    assert np.corrcoef(a[centre].ravel(), b[centre].ravel())[0, 1] > 0.98
    assert abs(float(np.median(b))) < 0.5
    blank = segmenter.normalise(np.full((50, 50), 128, np.uint8))
    assert np.all(blank == 0)


def test_training_is_seeded_and_learns(tmp_path):
    rows = _rows(4, 2)
    import torch

    cfg = segmenter.TrainConfig(steps=30, batch=4, patch_px=64, threads=1)
    threads = torch.get_num_threads()
    a = segmenter.train(rows, cfg)
    assert torch.get_num_threads() == threads  # the process's setting is given back
    b = segmenter.train(rows, cfg)
    for k in a["state"]:
        assert np.array_equal(a["state"][k].numpy(), b["state"][k].numpy()), k
    out = training.save_weights(a, tmp_path / "w.pt")
    meta = segmenter.read_meta(out)
    assert meta["config"]["steps"] == 30 and meta["train_images"] == {"synthetic": 8}
    assert meta["torch_threads"] == 1  # what the last bits depend on
    with pytest.raises(ValueError, match="empty"):
        segmenter.train([], cfg)


def test_cldice_counts_length_where_dice_counts_area():
    """The soft skeleton of a bar is its centre line; a perfect prediction costs nothing; and
    a gap cut through a 2 px crack costs clDice more than shaving the same pixels off the edge
    of a 20 px one in the same image (Dice: the same), the reason the training weighs it."""
    import torch

    y = torch.zeros(1, 1, 64, 96)
    y[..., 30:35, 8:88] = 1.0
    skel = segmenter._soft_skeleton(y)[0, 0]
    assert float(skel[30:35].sum()) > 0.9 * float(skel.sum())
    assert abs(float(skel.sum()) - 80) < 12  # about one pixel per column of the bar
    assert float(segmenter._cldice(y, y)) < 1e-6

    # One image, a 2 px crack and a 20 px one: 40 pixels cut out of the thin crack (a gap)
    # or shaved off the wide one's edge cost Dice the same; clDice only sees the gap.
    t = torch.zeros(1, 1, 64, 96)
    t[..., 5:7, 8:88] = 1.0
    t[..., 30:50, 8:88] = 1.0

    def losses(p):
        dice = 1 - 2 * (p * t).sum() / (p.sum() + t.sum())
        return float(dice), float(segmenter._cldice(p, t))

    gap, shave = t.clone(), t.clone()
    gap[..., 5:7, 38:58] = 0.0
    shave[..., 30, 28:68] = 0.0
    (d_gap, c_gap), (d_shave, c_shave) = losses(gap), losses(shave)
    assert d_gap == pytest.approx(d_shave)
    assert c_gap > 0.05 and c_gap > 10 * c_shave


def test_soft_skeleton_of_a_batch_is_each_maps_own():
    """The batch's maps pooled as one channels-last image give each map the skeleton the
    plain formula (one map per image, every erosion recomputed) gives it, value for value,
    and its gradient to float precision; no map leaks into its neighbour; OpenCV's
    skeleton of binary targets is the same."""
    import torch
    from torch.nn import functional as F

    def plain(x, iterations=10):
        def erode(a):
            return -F.max_pool2d(-a, 3, 1, 1)

        def dilate(a):
            return F.max_pool2d(a, 3, 1, 1)

        skel = F.relu(x - dilate(erode(x)))
        for _ in range(iterations):
            x = erode(x)
            delta = F.relu(x - dilate(erode(x)))
            skel = skel + F.relu(delta - skel * delta)
        return skel

    g = torch.Generator().manual_seed(3)
    p = torch.sigmoid(4 * torch.randn(5, 1, 40, 56, generator=g))
    p[2] = 0.0  # an empty map beside full ones
    a, b = p.clone().requires_grad_(), p.clone().requires_grad_()
    sa, sb = segmenter._soft_skeleton(a), plain(b)
    assert sa.shape == p.shape and torch.equal(sa, sb)
    assert float(sa[2].detach().abs().sum()) == 0.0
    w = torch.rand(p.shape, generator=g)
    (sa * w).sum().backward()
    (sb * w).sum().backward()
    assert torch.allclose(a.grad, b.grad, rtol=1e-5, atol=1e-6)
    assert float(b.grad.abs().max()) > 0.1  # the gradient compared is not all zero

    # the targets' skeleton (OpenCV, no gradient): the same values bit for bit, borders included
    t = (torch.rand(p.shape, generator=g) > 0.6).float()
    t[1] = 1.0
    t[3, :, 10:14, :] = 1.0  # a bar through the left and right borders
    assert torch.equal(segmenter._target_skeleton(t), plain(t))
    many = (torch.rand(600, 1, 6, 7, generator=g) > 0.4).float()  # past OpenCV's 512 channels
    assert torch.equal(segmenter._target_skeleton(many), plain(many))


def test_train_from_folders_caches_and_holds_photos_out(tmp_path, capsys):
    folder = tmp_path / "set"
    (folder / "image").mkdir(parents=True)
    (folder / "mask").mkdir()
    for row in _rows(4, 2):
        cv2.imwrite(str(folder / "image" / f"{row['name']}.png"), row["grey"])
        cv2.imwrite(
            str(folder / "mask" / f"{row['name']}.png"), row["mask"].astype(np.uint8) * 255
        )
    cfg = segmenter.TrainConfig(steps=5, batch=2, patch_px=48, threads=1)
    out = tmp_path / "w.pt"
    path, trained = training.train_from_folders([folder], out, config=cfg, progress=False)
    assert trained and path == out
    meta = segmenter.read_meta(out)
    assert meta["held_out_photos"] == [f"set/{p}" for p in
                                       sorted({r["photo"] for r in segmenter.held_out(
                                           training.load_folder(folder), out)})]  # fmt: skip
    assert len(meta["held_out_photos"]) == 1 and meta["train_photos"] == {"set": 3}
    mtime = out.stat().st_mtime_ns
    assert training.train_from_folders([folder], out, config=cfg, progress=False) == (out, False)
    assert out.stat().st_mtime_ns == mtime
    _, trained = training.train_from_folders(
        [folder],
        out,
        config=segmenter.TrainConfig(steps=6, batch=2, patch_px=48, threads=1),
        progress=False,
    )
    assert trained
    assert not list(tmp_path.glob("*.tmp*"))
    other = tmp_path / "fold-1.pt"  # another block of the photographs held out
    training.train_from_folders([folder], other, config=cfg, progress=False, fold=1)
    folded = segmenter.read_meta(other)
    assert folded["fold"] == 1 and len(folded["held_out_photos"]) == 1
    assert folded["held_out_photos"] != meta["held_out_photos"]
    from cracklib.pipeline.cli import main

    bad = ["train-segmenter", "--data", str(folder), "--out", str(other), "--fold", "4"]
    assert main(bad) == 2
    assert "'fold' must be an integer in [0, 3]" in capsys.readouterr().err


def test_faint_augmentation_makes_the_crack_shallower_and_leaves_the_texture():
    """faint_share=1: every crack patch's crack lies closer to its background (in the
    network's normalised units), the background's spread is the same, the label unchanged."""
    from dataclasses import replace

    rng = np.random.default_rng(3)
    img, mask = _bar((128, 128), width=4)
    img = np.clip(img + rng.normal(0, 8, img.shape), 0, 255).astype(np.uint8)
    always = segmenter.TrainConfig(patch_px=64, scale_range=(1.0, 1.0 + 1e-9), faint_share=1.0)
    depth, spread = {}, {}
    for share in (0.0, 1.0):
        cfg = replace(always, faint_share=share)
        rng = np.random.default_rng(0)
        z_crack, z_bg = [], []
        for _ in range(40):
            x, y = segmenter._augment(img, mask, rng, cfg)
            if y.any():
                assert y.sum() % 1 == 0 and set(np.unique(y)) <= {0.0, 1.0}
                z_crack.append(np.median(x[y > 0.5]))
                z_bg.append(np.median(np.abs(x[y == 0])))
        depth[share], spread[share] = -np.median(z_crack), np.median(z_bg)
    assert depth[1.0] < 0.75 * depth[0.0] and depth[1.0] > 0
    assert spread[1.0] == pytest.approx(spread[0.0], rel=0.2)


def test_folded_network_matches_the_trained_one(tmp_path):
    import torch

    blob = segmenter.train(
        _rows(2, 1), segmenter.TrainConfig(steps=3, batch=2, patch_px=48, threads=1)
    )
    path = training.save_weights(blob, tmp_path / "w.pt")
    net = segmenter.make_net(tuple(blob["widths"]))
    net.load_state_dict(blob["state"])
    net.eval()
    folded, _ = segmenter.load_weights(path)
    x = torch.randn(1, 1, 64, 96)
    with torch.no_grad():
        np.testing.assert_allclose(folded(x).numpy(), net(x).numpy(), rtol=1e-4, atol=1e-4)


def test_bad_weights_file_is_named(tmp_path):
    bad = tmp_path / "bad.pt"
    import torch

    torch.save({"format": "something else"}, bad)
    with pytest.raises(ValueError, match="not a cracklib segmenter"):
        segmenter.load_weights(bad)
    with pytest.raises(FileNotFoundError, match="train-segmenter"):
        segmenter.load_weights(tmp_path / "missing.pt")


def test_switching_weights_files_loads_each_once(tmp_path):
    """Two weights files used in turn (a model and its leave-one-out twin): each is traced
    once; tracing again on every switch held ~6 MB more each time (TorchScript frees no graph)."""
    import shutil

    other = tmp_path / "other.pt"
    shutil.copy(segmenter.LODO_WEIGHTS / "without-Crack500.pt", other)
    first = segmenter.load_weights()[0], segmenter.load_weights(other)[0]
    again = segmenter.load_weights()[0], segmenter.load_weights(other)[0]
    assert again[0] is first[0] and again[1] is first[1] and first[0] is not first[1]
    os.utime(other, ns=(1, 1))  # a new version of the file is loaded anew
    assert segmenter.load_weights(other)[0] is not first[1]


# --- the shipped weights --------------------------------------------------------
def test_shipped_weights_are_small_and_never_saw_their_held_out_photographs():
    assert segmenter.DEFAULT_WEIGHTS.stat().st_size <= 5 * 2**20
    meta = segmenter.read_meta()
    rows = training.load_folder(paths.REAL_CRACKS, source="CrackForest")
    _, test = segmenter.split_by_photo(rows, test_fraction=meta["test_fraction"])
    held = segmenter.held_out(rows)
    assert {r["name"] for r in held} == {r["name"] for r in test}
    assert 0 < len(held) < len(rows)
    assert meta["train_photos"]["CrackForest"] == len(rows) - len(held)

    seen = segmenter.trained_on(rows)  # the complement: together every row, once
    assert sorted(r["name"] for r in seen + held) == sorted(r["name"] for r in rows)
    assert not {r["name"] for r in seen} & {r["name"] for r in held}
    assert len(seen) == meta["train_photos"]["CrackForest"]
    other = [{**r, "source": "never-seen"} for r in rows[:2]]
    assert segmenter.trained_on(other) == [] and len(segmenter.held_out(other)) == 2


#: sha256 (first 16 hex) of the shipped weights' training settings, canonical JSON: a change of
#: ``TrainConfig``'s defaults fails here until the weights are retrained (``make segmenter
#: segmenter-lodo``) and this pin is updated with them.
SHIPPED_CONFIG_SHA = "472043fa751e88b9"


def _config_sha(config: dict) -> str:
    import hashlib
    import json

    return hashlib.sha256(json.dumps(config, sort_keys=True).encode()).hexdigest()[:16]


def test_shipped_weights_are_what_make_segmenter_trains_today():
    """Provenance: every shipped weights file's key is the one ``make segmenter`` (or
    ``segmenter-lodo``) computes today from ``TrainConfig()`` and the data it names."""
    config = training.cache_key([], segmenter.TrainConfig())["config"]
    assert _config_sha(config) == SHIPPED_CONFIG_SHA
    sources = {source: folder for folder, source in training.development_sets()}
    files = [segmenter.DEFAULT_WEIGHTS, *sorted(segmenter.LODO_WEIGHTS.glob("without-*.pt"))]
    assert len(files) == 4
    for path in files:
        meta = segmenter.read_meta(path)
        assert meta["cache_key"]["config"] == config, path.name
        assert meta["config"]["seed"] == 0
        assert set(meta["train_photos"]) <= {"CrackForest", "DeepCrack", "Crack500"}, path.name
        if not set(meta["train_photos"]) <= set(sources):
            continue  # the crops live outside the repository (README): the settings only
        rows = []
        for s in (s for s in sources if s in meta["train_photos"]):  # the Makefile's order too
            rows += training.load_folder(sources[s], source=s)
        train, _ = segmenter.split_by_photo(rows, test_fraction=meta["test_fraction"])
        today = training.cache_key(train, segmenter.TrainConfig())
        assert today["data"] == meta["cache_key"]["data"], path.name


def test_learned_front_end_on_held_out_real_photographs():
    """The photographs the shipped weights never saw: real-output figures, not a fit."""
    held = segmenter.held_out(training.load_folder(paths.REAL_CRACKS, source="CrackForest"))
    f1 = []
    for r in held:
        image, truth = io.load_real_crack(r["name"])
        g = vision.analyse(image, method="learned")
        assert g.method == "learned" and g.n_branches >= 1
        f1.append(skeleton_prf(g.skeleton, truth, tol_px=5.0)[2])
    assert np.mean(f1) >= 0.80, f1


def test_learned_front_end_finds_a_bar_and_nothing_on_blank():
    img, _ = _bar((96, 200), width=4)
    g = vision.analyse(img, method="learned")
    assert g.n_branches == 1
    b = g.branches[0]
    angle = np.degrees(b.orientation_rad)  # axial, in [0, 180): 179.6 is horizontal too
    assert min(angle, 180 - angle) < 5 and 150 < b.length_px < 200
    rng = np.random.default_rng(1)
    blank = np.clip(150 + rng.normal(0, 6, (120, 160)), 0, 255).astype(np.uint8)
    assert vision.analyse(blank, method="learned").n_branches == 0


def test_scale_tells_the_segmenter_how_wide_cracks_are():
    img, _ = _bar((96, 200), width=4)
    big = cv2.resize(img, None, fx=3, fy=3, interpolation=cv2.INTER_LINEAR)
    told = vision.analyse(big, method="learned", scale=1 / 3)
    assert told.n_branches == 1
    assert told.mask.shape == big.shape
    with pytest.raises(ValueError, match="'scale' is a parameter of method='learned'"):
        vision.analyse(img, method="robust", scale=0.5)
    with pytest.raises(ValueError, match="scale"):
        vision.analyse(img, method="learned", scale=0)


def test_inference_averages_the_scales_it_names():
    """P(crack) is the mean of the network's output over INFERENCE_SCALES, in image pixels."""
    lo, hi = segmenter.SCALE_RANGE
    assert segmenter.INFERENCE_SCALES[0] == 1.0
    assert all(lo <= f <= hi for f in segmenter.INFERENCE_SCALES)
    img, mask = _bar((96, 160), width=6)
    img = np.clip(img + np.random.default_rng(0).normal(0, 6, img.shape), 0, 255).astype(np.uint8)
    each = [segmenter._infer(img, f, None, scales=(1.0,))[0] for f in segmenter.INFERENCE_SCALES]
    both = segmenter.predict_proba(img)
    assert both.shape == img.shape
    np.testing.assert_allclose(both, np.mean(each, axis=0), atol=1e-6)
    # the smaller copy still sees the bar, so the mean does too (a real output, not a fit)
    assert all(bool(p[mask].mean() > 0.5) for p in each)
    assert not np.array_equal(each[0], each[1])


def test_hysteresis_keeps_what_connects_to_a_sure_pixel():
    p = np.zeros((5, 12), np.float32)
    p[2, 1:8] = [0.9, 0.45, 0.45, 0.42, 0.45, 0.3, 0.45]  # a crack fading out, then a gap
    p[0, 10:12] = 0.48  # a faint blob alone
    p[4, 9] = 0.6  # diagonal neighbours connect (8-connectivity)
    p[3, 10] = 0.45
    got = segmenter.hysteresis(p, 0.4, 0.5)
    want = np.zeros_like(got)
    want[2, 1:5] = want[4, 9] = want[3, 10] = want[2, 5] = True
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(segmenter.hysteresis(p, 0.5, 0.5), p > 0.5)  # one threshold
    with pytest.raises(ValueError, match="'low' must not exceed 'high'"):
        segmenter.hysteresis(p, 0.6, 0.5)
    long = np.zeros((5, 30), np.float32)
    long[1, 2:25] = 0.45
    long[1, 5] = long[3, 27] = 0.9  # a 23 px crack and a 1 px speck, both sure somewhere
    assert segmenter.hysteresis(long, 0.4, 0.5, min_length_px=15).sum() == 23


def test_the_mask_keeps_a_cracks_faint_stretch_and_no_faint_blob_alone():
    """On the product's path: every mask pixel is above LOW_THRESHOLD, every component holds a
    pixel above THRESHOLD, and a crack whose contrast fades along it is longer in the mask than
    its sure part alone."""
    img = np.full((96, 240), 180.0)
    fade = np.linspace(110, 0, 200)  # contrast of the groove's shadow, dark to none
    img[46:50, 20:220] -= fade[None, :]
    img = np.clip(img + np.random.default_rng(0).normal(0, 5, img.shape), 0, 255).astype(np.uint8)
    out = segmenter.segment(img)
    prob, mask = out["probability"], out["mask"]
    assert mask.any() and np.all(prob[mask] > segmenter.LOW_THRESHOLD)
    n, labels = cv2.connectedComponents(mask.view(np.uint8), connectivity=8)
    assert all(prob[labels == k].max() > segmenter.THRESHOLD for k in range(1, n))
    sure = prob > segmenter.THRESHOLD
    assert np.all(mask[sure & mask] == sure[sure & mask])
    assert np.flatnonzero(mask.any(0)).max() > np.flatnonzero(sure.any(0)).max()  # farther on
    with segmenter.use_thresholds(low=segmenter.THRESHOLD):  # one threshold: the sure part
        one = segmenter.segment(img)["mask"]
    assert segmenter.LOW_THRESHOLD < segmenter.THRESHOLD
    np.testing.assert_array_equal(one, mask & sure)


def test_the_faint_rim_of_a_wide_crack_does_not_widen_its_mask():
    """On the product's path: across a wide crack with soft edges the mask is its sure part,
    where the plain hysteresis adds the faint rim (and moves the skeleton where it is uneven)."""
    img = np.full((96, 240), 180.0)
    img[41:55, 20:220] = 90  # a 14 px groove, its edges blurred over ~6 px
    img = cv2.GaussianBlur(img, (0, 0), 6)  # 0.31's weights: a 1.4 px rim (0.3 px at 5 px)
    img = np.clip(img + np.random.default_rng(0).normal(0, 5, img.shape), 0, 255).astype(np.uint8)
    out = segmenter.segment(img)
    prob, mask = out["probability"], out["mask"]
    sure = prob > segmenter.THRESHOLD
    plain = segmenter.hysteresis(prob, segmenter.LOW_THRESHOLD, segmenter.THRESHOLD)
    middle = slice(60, 180)
    width = mask[:, middle].sum(axis=0).mean()
    assert width == sure[:, middle].sum(axis=0).mean() > 10
    assert plain[:, middle].sum(axis=0).mean() > width + 0.5  # the rim is there to leave out
    assert np.all(mask <= plain)


def test_train_segmenter_command_reports_bad_folders(tmp_path, capsys):
    from cracklib.pipeline.cli import main

    assert (
        main(["train-segmenter", "--data", f"x={tmp_path}", "--out", str(tmp_path / "w.pt")]) == 2
    )
    assert "'image/' and 'mask/'" in capsys.readouterr().err


# --- held-out scoring ---------------------------------------------------------------
def test_score_held_out_per_source_and_crops_pooled():
    from cracklib.pipeline import evaluate

    sets = {
        "CrackForest": _rows(2, 1, source="CrackForest", seed=1),
        "a": _rows(2, 2, source="a", seed=2),
        "b": _rows(1, 1, source="b", seed=3),
    }
    tol = {"CrackForest": 5.0}
    s = evaluate.score_held_out(sets, methods=["paper", "robust"], tol_px=tol)
    assert s["counts"] == {
        "CrackForest": {"images": 2, "photos": 2},
        "a": {"images": 4, "photos": 2},
        "b": {"images": 1, "photos": 1},
    }
    assert list(s["per_source"]) == ["CrackForest", "a", "b"]  # sorted by name
    by = {}
    for source, rows in sets.items():  # the same scores as score_vision, source by source
        images = {r["name"]: (r["grey"], r["mask"]) for r in rows}
        ref = evaluate.score_vision(images, methods=["paper", "robust"], tol_px=tol.get(source, 3))
        by[source] = ref
        for m in ("paper", "robust"):
            for k in ("precision", "recall", "f1"):
                want = np.mean([x[k] for x in ref if x["method"] == m])
                assert s["per_source"][source][m][k] == pytest.approx(want, rel=1e-12, abs=1e-15)
    got = [{k: v for k, v in x.items() if k != "ms"} for x in s["rows"]]
    want = [{**x, "source": src} for src, rows in by.items() for x in rows]
    assert got == [{k: v for k, v in x.items() if k != "ms"} for x in want]
    # Pooled: the mean over every crop of 'a' and 'b' together (4 + 1), not of the two means.
    for m in ("paper", "robust"):
        f1 = [x["f1"] for x in by["a"] + by["b"] if x["method"] == m]
        assert len(f1) == 5
        assert s["crops_pooled"][m]["f1"] == pytest.approx(np.mean(f1), rel=1e-12, abs=1e-15)
    only_photos = evaluate.score_held_out({"CrackForest": sets["CrackForest"]}, methods=["paper"])
    assert only_photos["crops_pooled"] == {}
    with pytest.raises(ValueError, match="'methods'"):
        evaluate.score_held_out(sets, methods=["nope"])


def test_scores_by_width_file_each_image_under_its_true_cracks_width():
    """f1_by_width files score_held_out's own rows (each image with a crack once) by the true
    mask's centre-line width; a bar's width is measured exactly where it is odd."""
    from cracklib.metrics import mask_width_px
    from cracklib.pipeline import evaluate

    for w in (1, 3, 7, 21):
        img, mask = _bar((96, 160), width=w)
        assert mask_width_px(mask) == w
        assert mask_width_px(mask[:, :90]) == w  # not its length
    with pytest.raises(ValueError, match="'true_mask'"):
        mask_width_px(np.zeros((3, 4, 5), bool))
    assert np.isnan(mask_width_px(np.zeros((8, 8), bool)))

    def bar(name, w):
        img, mask = _bar((96, 160), width=w)
        return {"name": name, "photo": name, "grey": img, "mask": mask}

    blank = {
        "name": "a0",
        "photo": "a0",
        "grey": np.full((96, 160), 180, np.uint8),
        "mask": np.zeros((96, 160), bool),
    }  # no crack: no width, in no band
    sets = {"a": [bar("a3", 3), bar("a13", 13), bar("a25", 25), blank], "b": [bar("b5", 5)]}
    s = evaluate.score_held_out(sets, methods=["paper", "robust"])
    rows = evaluate.f1_by_width(s, sets, method="robust", edges_px=(10, 20))
    assert [(r["source"], r["band"], r["images"], r["width_px"]) for r in rows] == [
        ("a", "0-10 px", 1, 3.0), ("a", "10-20 px", 1, 13.0), ("a", ">= 20 px", 1, 25.0),
        ("b", "0-10 px", 1, 5.0),
    ]  # fmt: skip
    by_image = {x["image"]: x["f1"] for x in s["rows"] if x["method"] == "robust"}
    assert [r["f1"] for r in rows] == [by_image[n] for n in ("a3", "a13", "a25", "b5")]
    one = evaluate.f1_by_width(s, sets, method="robust", edges_px=(100,))
    assert [(r["source"], r["images"]) for r in one] == [("a", 3), ("b", 1)]
    assert one[0]["f1"] == pytest.approx(np.mean([by_image[n] for n in ("a3", "a13", "a25")]))
    for bad in [(), (20, 10), (0, 5), (float("nan"),)]:
        with pytest.raises(ValueError, match="'edges_px'"):
            evaluate.f1_by_width(s, sets, edges_px=bad)
    with pytest.raises(ValueError, match="lacks the scored images"):
        evaluate.f1_by_width(s, {"a": sets["a"][:1]}, method="robust")


def test_a_width_relative_tolerance_accepts_a_centre_line_inside_the_drawn_crack():
    """A crack drawn 21 px wide whose dark core is its upper 11 px: the found centre line runs
    ~5 px from the drawn one's, outside 3 px, inside half the drawn width."""
    from cracklib.pipeline import evaluate

    img = np.full((96, 160), 180, np.uint8)
    img[40:51, 10:-10] = 60  # the dark core
    drawn = np.zeros(img.shape, bool)
    drawn[40:61, 10:-10] = True  # the annotator's polygon, 21 px
    images = {"offset": (img, drawn)}
    fixed = evaluate.score_vision(images, methods=["paper"], tol_px=3.0)[0]
    half = evaluate.score_vision(images, methods=["paper"], tol_px=3.0, tol_width_fraction=0.5)[0]
    assert fixed["f1"] < 0.2 and half["f1"] > 0.9
    tiny = evaluate.score_vision(images, methods=["paper"], tol_px=3.0, tol_width_fraction=0.01)[0]
    assert tiny["f1"] == fixed["f1"]  # never below tol_px
    rows = [{"name": "offset", "photo": "offset", "grey": img, "mask": drawn}]
    held = evaluate.score_held_out({"c": rows}, methods=["paper"], tol_width_fraction=0.5)
    assert held["per_source"]["c"]["paper"]["f1"] == half["f1"]
    with pytest.raises(ValueError, match="'tol_width_fraction'"):
        evaluate.score_vision(images, methods=["paper"], tol_width_fraction=-0.5)


def test_graphs_analysed_once_score_at_a_second_tolerance_as_a_fresh_call(monkeypatch, tmp_path):
    """``graphs=`` reuses a graph only for the same image array, front end and thresholds."""
    from cracklib.pipeline import evaluate
    from cracklib.vision import graph as vgraph

    img = np.full((96, 160), 180, np.uint8)
    img[40:51, 10:-10] = 60
    drawn = np.zeros(img.shape, bool)
    drawn[40:61, 10:-10] = True
    calls = []
    real = vgraph.analyse
    monkeypatch.setattr(
        vgraph, "analyse", lambda *a, **k: calls.append(k["method"]) or real(*a, **k)
    )
    rows = [{"name": "offset", "photo": "offset", "grey": img, "mask": drawn}]
    cache = {}
    first = evaluate.score_held_out({"c": rows}, methods=["paper", "learned"], graphs=cache)
    assert sorted(calls) == ["learned", "paper"]
    half = evaluate.score_held_out(
        {"c": rows}, methods=["paper", "learned"], tol_width_fraction=0.5, graphs=cache
    )
    assert len(calls) == 2  # scored from the first call's graphs
    calls.clear()
    fresh = evaluate.score_held_out(
        {"c": rows}, methods=["paper", "learned"], tol_width_fraction=0.5
    )
    assert len(calls) == 2
    key = ["image", "method", "precision", "recall", "f1", "n_branches"]
    assert [{k: r[k] for k in key} for r in half["rows"]] == [
        {k: r[k] for k in key} for r in fresh["rows"]
    ]
    assert [r["ms"] for r in half["rows"]] == [r["ms"] for r in first["rows"]]
    assert half["per_source"]["c"]["paper"]["f1"] > first["per_source"]["c"]["paper"]["f1"]
    calls.clear()
    with segmenter.use_thresholds(low=segmenter.THRESHOLD):  # another mask rule: analysed anew
        evaluate.score_held_out({"c": rows}, methods=["learned"], graphs=cache)
    copy = [{**rows[0], "grey": img.copy()}]  # another array under the same name: analysed anew
    evaluate.score_held_out({"c": copy}, methods=["paper"], graphs=cache)
    assert calls == ["learned", "paper"]
    mine = tmp_path / "w.pt"  # the same path retrained in place: analysed anew
    shutil.copyfile(segmenter.DEFAULT_WEIGHTS, mine)
    with segmenter.use_weights(mine):
        evaluate.score_held_out({"c": rows}, methods=["learned"], graphs=cache)
        evaluate.score_held_out({"c": rows}, methods=["learned"], graphs=cache)
        assert calls == ["learned", "paper", "learned"]
        os.utime(mine, ns=(mine.stat().st_atime_ns, mine.stat().st_mtime_ns + 10**9))
        evaluate.score_held_out({"c": rows}, methods=["learned"], graphs=cache)
    assert calls == ["learned", "paper", "learned", "learned"]
    with pytest.raises(TypeError, match="'graphs'"):
        evaluate.score_vision({"x": (img, drawn)}, methods=["paper"], graphs=[])


# --- leave one data set out ---------------------------------------------------------
def test_use_weights_sets_and_restores_the_variable(monkeypatch, tmp_path):
    monkeypatch.delenv("CRACKLIB_SEGMENTER_WEIGHTS", raising=False)
    with segmenter.use_weights(tmp_path / "w.pt") as path:
        assert segmenter.weights_path() == path == tmp_path / "w.pt"
    assert segmenter.weights_path() == segmenter.DEFAULT_WEIGHTS
    monkeypatch.setenv("CRACKLIB_SEGMENTER_WEIGHTS", "mine.pt")
    with pytest.raises(RuntimeError), segmenter.use_weights(tmp_path / "w.pt"):
        raise RuntimeError
    assert segmenter.weights_path().name == "mine.pt"


def test_leave_one_out_scores_each_source_with_the_weights_that_never_saw_it(tmp_path):
    """A source is scored whole by its own left-out weights (the same figures as those
    weights give through score_vision), a source without weights is named, and weights that
    saw their source are refused."""
    from cracklib.pipeline import evaluate

    rows_a, rows_b = _rows(3, 2, source="a", seed=4), _rows(3, 1, source="b", seed=5)
    cfg = segmenter.TrainConfig(steps=40, batch=4, patch_px=64)
    training.save_weights(segmenter.train(rows_b, cfg), tmp_path / "without-a.pt")
    s = evaluate.score_leave_one_out({"a": rows_a, "b": rows_b}, weights_dir=tmp_path)
    assert list(s["per_source"]) == ["a"] and s["missing"] == ["b"]
    got = s["per_source"]["a"]
    assert (got["images"], got["photos"], got["weights"]) == (6, 3, "without-a.pt")
    with segmenter.use_weights(tmp_path / "without-a.pt"):
        ref = evaluate.score_vision(
            {r["name"]: (r["grey"], r["mask"]) for r in rows_a}, methods=["learned"], tol_px=3.0
        )
    assert got["f1"] == pytest.approx(np.mean([x["f1"] for x in ref]))
    assert s["crops_mean"] == pytest.approx(got["f1"])
    training.save_weights(segmenter.train(rows_a, cfg), tmp_path / "without-a.pt")
    with pytest.raises(ValueError, match="trained on 'a'"):
        evaluate.score_leave_one_out({"a": rows_a}, weights_dir=tmp_path)


def test_folds_score_each_photograph_once_by_the_weights_that_held_it_out(tmp_path):
    """split_by_photo's folds hold out every photograph once; score_folds scores each with
    the fold's weights that never trained on it (the figures score_vision gives), names
    photographs no fold held out, and refuses two files holding out one photograph."""
    import json

    from cracklib.pipeline import evaluate

    rows = _rows(4, 2, source="a", seed=6)
    cfg = segmenter.TrainConfig(steps=20, batch=4, patch_px=64, threads=1)
    files = []
    for k in range(2):
        train_rows, test_rows = segmenter.split_by_photo(rows, test_fraction=0.5, fold=k)
        blob = segmenter.train(train_rows, cfg)
        meta = json.loads(blob["meta"])
        meta["held_out_photos"] = sorted(f"a/{r['photo']}" for r in test_rows)
        blob["meta"] = json.dumps(meta)
        files.append(training.save_weights(blob, tmp_path / f"fold-{k}.pt"))
    s = evaluate.score_folds({"a": rows}, files)
    assert s["per_source"]["a"]["photos"] == 4 and s["per_source"]["a"]["images"] == 8
    assert s["unscored"] == {}
    want = []
    for path in files:
        held = segmenter.held_out(rows, path)
        assert len({r["photo"] for r in held}) == 2
        with segmenter.use_weights(path):
            got = evaluate.score_vision(
                {r["name"]: (r["grey"], r["mask"]) for r in held}, methods=["learned"], tol_px=3.0
            )
        want += [x["f1"] for x in got]
    assert s["per_source"]["a"]["f1"] == pytest.approx(np.mean(want))
    assert s["crops_mean"] == pytest.approx(np.mean(want))
    assert [f["weights"] for f in s["per_fold"]] == ["fold-0.pt", "fold-1.pt"]
    cache = {}
    first = evaluate.score_folds({"a": rows}, files, graphs=cache)
    again = evaluate.score_folds({"a": rows}, files, graphs=cache)  # from the first's graphs
    assert first["per_source"] == again["per_source"] == s["per_source"]
    assert [x["ms"] for x in again["rows"]] == [x["ms"] for x in first["rows"]]
    one = evaluate.score_folds({"a": rows}, files[:1])
    assert len(one["unscored"]["a"]) == 2 and one["per_source"]["a"]["photos"] == 2
    with pytest.raises(ValueError, match="held out by both"):
        evaluate.score_folds({"a": rows}, [files[0], files[0]])
    with pytest.raises(ValueError, match="'fold' must be an integer in \\[0, 1\\]"):
        segmenter.split_by_photo(rows, test_fraction=0.5, fold=2)


def test_shipped_leave_one_out_weights_never_saw_their_source():
    """Each without-<source>.pt: the shipped weights' settings, trained on the other sources."""
    shipped = segmenter.read_meta()
    files = sorted(segmenter.LODO_WEIGHTS.glob("without-*.pt"))
    assert {f.stem.removeprefix("without-") for f in files} == set(shipped["train_photos"])
    for f in files:
        meta = segmenter.read_meta(f)
        left_out = f.stem.removeprefix("without-")
        assert set(meta["train_photos"]) == set(shipped["train_photos"]) - {left_out}
        # the settings; ``threads`` (the time, the last bits) may differ
        assert meta["cache_key"]["config"] == shipped["cache_key"]["config"]
        assert meta["test_fraction"] == shipped["test_fraction"]
