"""Crack boxes in camera images: a small Faster R-CNN trained from scratch on renders.

The camera stage of the pipeline (paper, section "Experimental Methods for
Motion Planning"): the overhead image goes in, one box per crack comes out,
and the crop around each box goes to :func:`cracklib.vision.analyse`.

The detector is torchvision's Faster R-CNN (region proposal network, RoI
Align, two-layer box head) with no pretrained weights: nothing is downloaded,
everything is learned from the emulator's renders
(:mod:`emulator.scenes`). The scenes are simple (grey prints, dark cracks, a
brown table), so the default backbone (``architecture='tiny'``) is five
stride-2 blocks of two 3x3 convolutions (16-128 channels, stride 32, one
feature map) with anchors of 32-256 px and aspect ratios 0.25-4 (cracks are
elongated), on the image resized to 320 px along its longer side, and its
RoI Align is computed as two small matrix products (same values as
torchvision's, whose CPU backward pass dominated the step). A training step
(4 images) takes about 0.1 s on 2 free CPU cores, more than thirty times less
than torchvision's ``fasterrcnn_mobilenet_v3_large_320_fpn``
(``architecture='mobilenet_v3_320'``, kept for comparison).

Boxes are ``(x0, y0, x1, y1)`` in image pixels with the convention of
:mod:`cracklib.vision` and :mod:`emulator.camera`: the centre of pixel
``image[r, c]`` is at ``(x, y) = (c, r)``, so an image spans
``[-0.5, W - 0.5] x [-0.5, H - 0.5]``.

torch and torchvision are imported inside the functions that need them.

References
----------
Palermo et al., "Robotic surface exploration with vision and tactile sensing
for cracks detection and characterisation", section "Experimental Methods
for Motion Planning" (a Faster R-CNN finds the cracks in the camera image).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from types import MappingProxyType

import numpy as np

from cracklib.check import check_image, check_option, check_positive, image_white
from cracklib.check import check_int as _check_int  # the shared integer check
from cracklib.metrics import _average_precision, _check_boxes

__all__ = [
    "ARCHITECTURES",
    "PROFILE_SETTINGS",
    "DetectorConfig",
    "crops",
    "suppress_nested",
    "CrackDetector",
    "train_detector",
    "evaluate_ap50",
]

#: Backbones: the small custom one, or torchvision's MobileNet-V3 320 FPN model.
ARCHITECTURES = ("tiny", "mobilenet_v3_320")


#: Version of the training recipe; part of the cache key (bump it when training changes).
_RECIPE = "cracklib-detector/1"


#: Training settings of the suite's profiles (measured in ``benchmarks/bench_detect.py``):
#: scenes from ``emulator.scenes.scene_dataset`` and :func:`train_detector` options.
PROFILE_SETTINGS = MappingProxyType(
    {
        "quick": MappingProxyType({"n_scenes": 160, "epochs": 8, "learning_rate": 3e-3}),
        "paper": MappingProxyType({"n_scenes": 400, "epochs": 10, "learning_rate": 2e-3}),
    }
)


#: Lowest score kept by the network (detections for the AP curve), 0-1.
_MIN_SCORE = 0.01


@dataclass(frozen=True)
class DetectorConfig:
    """Architecture of a :class:`CrackDetector`.

    Attributes
    ----------
    architecture : {'tiny', 'mobilenet_v3_320'}
        Backbone (see the module docstring).
    image_size_px : int
        Longer side of the network's input, pixels (a 640 x 480 camera image
        is resized to 320 x 240 with pixel-area averaging, which keeps thin
        cracks visible).
    channels : tuple of int
        Output channels of the tiny backbone's stride-2 blocks.
    anchor_sizes_px : tuple of int
        Anchor sizes at the network's input scale, pixels.
    aspect_ratios : tuple of float
        Anchor aspect ratios (height / width).
    representation : int
        Width of the box head's two dense layers.

    Examples
    --------
    >>> DetectorConfig().image_size_px
    320
    """

    architecture: str = "tiny"
    image_size_px: int = 320
    channels: tuple = (16, 32, 64, 128, 128)
    anchor_sizes_px: tuple = (32, 64, 128, 256)
    aspect_ratios: tuple = (0.25, 0.5, 1.0, 2.0, 4.0)
    representation: int = 256

    def __post_init__(self):
        check_option("architecture", self.architecture, ARCHITECTURES)
        _check_int("image_size_px", self.image_size_px, low=32)
        for name in ("channels", "anchor_sizes_px", "aspect_ratios"):
            value = tuple(getattr(self, name))
            if not value:
                raise ValueError(f"{name!r} must not be empty, got {value!r}.")
            object.__setattr__(self, name, value)
        for c in self.channels:
            _check_int("channels", c, low=1)
        for s in self.anchor_sizes_px:
            _check_int("anchor_sizes_px", s, low=1)
        for r in self.aspect_ratios:
            check_positive("aspect_ratios", r)
        _check_int("representation", self.representation, low=1)

    def to_dict(self) -> dict:
        """Plain values (JSON-able)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


def crops(image, boxes, *, margin_px: int = 10) -> tuple[list, np.ndarray]:
    """Cut the image around each box, for :func:`cracklib.vision.analyse`.

    The crop of a box ``(x0, y0, x1, y1)`` spans columns ``floor(x0) - margin_px``
    to ``ceil(x1) + margin_px`` and rows ``floor(y0) - margin_px`` to
    ``ceil(y1) + margin_px``, both ends included, clipped to the image, and is at
    least 2 pixels wide and high where the image allows (a box on the last
    column or row gives a 1-pixel strip). It holds every pixel the box touches
    whether pixel ``c`` covers ``[c, c + 1)`` (torchvision's boxes) or
    ``[c - 0.5, c + 0.5)`` (pixel centres at integers), and one extra column and
    row beyond ``x1``, ``y1`` in the first convention. This is the crop of the
    online exploration (:func:`cracklib.pipeline.online.explore_scene`).

    Parameters
    ----------
    image : (H, W) or (H, W, 3) ndarray
        The camera image.
    boxes : (K, 4) array_like of float
        ``(x0, y0, x1, y1)`` boxes, pixels (e.g. from :meth:`CrackDetector.detect`);
        they may overhang the image or lie outside it.
    margin_px : int
        Extra pixels on each side (clipped to the image).

    Returns
    -------
    crops : list of ndarray
        One copy of the image part per box.
    offsets_px : (K, 2) ndarray of int
        ``(col, row)`` of each crop's top-left pixel in the image: a point
        ``p`` of a crop is ``p + offset`` in the image.

    Examples
    --------
    >>> img = np.zeros((100, 200, 3), np.uint8)
    >>> parts, offsets = crops(img, [[20.0, 30.0, 59.6, 39.5]], margin_px=5)
    >>> parts[0].shape, offsets.tolist()
    ((21, 51, 3), [[15, 25]])
    >>> crops(img, [[10.7, 10.2, 40.4, 50.5]])[0][0].shape  # clipped at (0, 0)
    (62, 52, 3)
    """
    image = check_image("image", image, min_size=1)
    boxes = _check_boxes("boxes", boxes)
    margin = _check_int("margin_px", margin_px, low=0)
    h, w = image.shape[:2]
    out, offsets = [], []
    for x0, y0, x1, y1 in boxes.tolist():
        c0 = min(max(math.floor(x0) - margin, 0), w - 1)
        r0 = min(max(math.floor(y0) - margin, 0), h - 1)
        c1 = min(max(math.ceil(x1) + margin + 1, c0 + 2), w)
        r1 = min(max(math.ceil(y1) + margin + 1, r0 + 2), h)
        out.append(image[r0:r1, c0:c1].copy())
        offsets.append((c0, r0))
    return out, np.array(offsets, dtype=int).reshape(-1, 2)


def suppress_nested(boxes, scores, *, max_inside: float = 0.7):
    """Drop detections lying mostly inside a higher-scoring one.

    A detector's non-maximum suppression compares boxes by intersection over
    union, so a box nested inside a larger one of the same crack survives it
    and the crack would be explored twice.

    Parameters
    ----------
    boxes : (K, 4) array_like of float
        (x0, y0, x1, y1), pixels.
    scores : (K,) array_like of float
        Detection scores.
    max_inside : float
        A box whose area is more than this share inside a kept, higher-scoring
        box is dropped.

    Returns
    -------
    keep : (K,) ndarray of bool

    Examples
    --------
    >>> suppress_nested([[0, 0, 10, 10], [2, 2, 8, 8], [20, 20, 30, 30]], [0.9, 0.8, 0.7]).tolist()
    [True, False, True]
    """
    b = np.asarray(boxes, float).reshape(-1, 4)
    s = np.asarray(scores, float).reshape(-1)
    area = np.clip(b[:, 2] - b[:, 0], 0, None) * np.clip(b[:, 3] - b[:, 1], 0, None)
    keep = np.ones(len(b), bool)
    for i in np.argsort(-s, kind="stable"):
        for j in np.flatnonzero(keep):
            if j == i or s[j] < s[i] or not keep[i]:
                continue
            w = min(b[i, 2], b[j, 2]) - max(b[i, 0], b[j, 0])
            h = min(b[i, 3], b[j, 3]) - max(b[i, 1], b[j, 1])
            if w > 0 and h > 0 and area[i] > 0 and w * h / area[i] > max_inside:
                keep[i] = False
    return keep


# ---------------------------------------------------------------------------
# The network
# ---------------------------------------------------------------------------
def _tiny_backbone(channels):
    from torch import nn

    layers, c_in = [], 3
    for c_out in channels:
        layers += [
            nn.Conv2d(c_in, c_out, 3, stride=2, padding=1, bias=False),
            nn.BatchNorm2d(c_out),
            nn.ReLU(inplace=True),
            nn.Conv2d(c_out, c_out, 3, padding=1, bias=False),
            nn.BatchNorm2d(c_out),
            nn.ReLU(inplace=True),
        ]
        c_in = c_out
    backbone = nn.Sequential(*layers)
    backbone.out_channels = c_in
    return backbone


def _separable_roi_align(stride: int, output_size: int = 7, sampling_ratio: int = 2):
    """RoI Align on one feature map as two small matrix products (fast backward on a CPU).

    Bilinear sampling is separable, so the pooled features of a box are
    ``Wy @ F @ Wx.T`` with ``Wy`` (output rows x map rows) and ``Wx`` (output
    columns x map columns) the interpolation weights averaged over each bin's
    ``sampling_ratio`` samples per axis. The values of
    ``torchvision.ops.roi_align(F, boxes, output_size, 1 / stride,
    sampling_ratio, aligned=True)`` up to rounding (not bit for bit; float32:
    within 1e-5, gradients within 1e-5 of their size, ``tests/test_detect.py``) for the
    boxes the model pools, which lie in the image (the RPN clips its
    proposals, training its ground truth): their samples are at most half a
    map pixel outside, where torchvision clamps to the border as this does
    (it gives zeros beyond one pixel). Stands in for torchvision's
    ``MultiScaleRoIAlign`` (same call signature), which pools with
    ``aligned=False`` (boxes shifted by half a pixel, bins at least one map
    pixel): the suite's detectors are trained with this one, and any other
    (even roi_align with aligned=True) would change their numbers. Speed is
    the reason for it (torchvision's CPU backward pass):
    ``python benchmarks/bench_detect.py roi`` on 2 busy cores timed a whole
    training step (batch 4, 512 boxes) 1.9x faster with 1 torch thread and
    1.3x with 2 (the op's forward + backward alone: 11.6x and 2.5x), an
    inference (100 boxes) 1.15x and 1.25x.
    """
    import torch
    from torch import nn

    class SeparableRoIAlign(nn.Module):
        def __init__(self):
            super().__init__()
            self.stride = int(stride)
            self.output_size = int(output_size)
            self.sampling_ratio = int(sampling_ratio)

        def _weights(self, lo, hi, n: int):
            s = self.output_size * self.sampling_ratio
            k = (torch.arange(s, dtype=lo.dtype, device=lo.device) + 0.5) / s
            pts = (lo[:, None] + (hi - lo)[:, None] * k).clamp(0, n - 1)
            cells = torch.arange(n, dtype=lo.dtype, device=lo.device)
            w = (1.0 - (pts[:, :, None] - cells).abs()).clamp(min=0.0)
            return w.view(len(lo), self.output_size, self.sampling_ratio, n).mean(2)

        def forward(self, features, proposals, image_shapes):
            feat = next(iter(features.values())) if isinstance(features, dict) else features
            _, _, h, w = feat.shape
            out = []
            for i, boxes in enumerate(proposals):
                b = boxes / self.stride - 0.5  # continuous image coords -> map pixel index
                wx = self._weights(b[:, 0], b[:, 2], w)
                wy = self._weights(b[:, 1], b[:, 3], h)
                rows = torch.einsum("ria,cab->rcib", wy, feat[i])
                out.append(torch.einsum("rcib,rjb->rcij", rows, wx))
            return torch.cat(out)

    return SeparableRoIAlign()


def _input_sizes(config: DetectorConfig) -> tuple[int, int]:
    """(min_size, max_size) of torchvision's transform: a 4:3 image is not resized again."""
    return int(round(0.75 * config.image_size_px)), int(config.image_size_px)


def _build_model(config: DetectorConfig):
    """A torchvision Faster R-CNN with random weights (never downloads anything)."""
    from torchvision.models.detection import FasterRCNN
    from torchvision.models.detection.faster_rcnn import FastRCNNPredictor, TwoMLPHead
    from torchvision.models.detection.rpn import AnchorGenerator
    from torchvision.ops import MultiScaleRoIAlign

    min_size, max_size = _input_sizes(config)
    common = {
        "min_size": min_size,
        "max_size": max_size,
        "image_mean": [0.5, 0.5, 0.5],
        "image_std": [0.25, 0.25, 0.25],
        "rpn_pre_nms_top_n_train": 600,
        "rpn_post_nms_top_n_train": 300,
        "rpn_pre_nms_top_n_test": 300,
        "rpn_post_nms_top_n_test": 100,
        "box_batch_size_per_image": 128,
        "box_score_thresh": _MIN_SCORE,
        "box_detections_per_img": 20,
    }
    if config.architecture == "mobilenet_v3_320":
        from torchvision.models.detection import fasterrcnn_mobilenet_v3_large_320_fpn

        return fasterrcnn_mobilenet_v3_large_320_fpn(
            weights=None, weights_backbone=None, num_classes=2, **common
        )
    backbone = _tiny_backbone(config.channels)
    anchors = AnchorGenerator(
        sizes=(tuple(int(s) for s in config.anchor_sizes_px),),
        aspect_ratios=(tuple(float(r) for r in config.aspect_ratios),),
    )
    # FasterRCNN accepts only a MultiScaleRoIAlign here: swap it for the fast one after.
    pool = MultiScaleRoIAlign(featmap_names=["0"], output_size=7, sampling_ratio=2)
    head = TwoMLPHead(backbone.out_channels * 7 * 7, config.representation)
    model = FasterRCNN(
        backbone,
        num_classes=None,
        rpn_anchor_generator=anchors,
        box_roi_pool=pool,
        box_head=head,
        box_predictor=FastRCNNPredictor(config.representation, 2),
        **common,
    )
    model.roi_heads.box_roi_pool = _separable_roi_align(2 ** len(config.channels))
    return model


def _prepare(image: np.ndarray, size_px: int) -> tuple[np.ndarray, float]:
    """RGB float32 image resized so its longer side is ``size_px``, and the scale."""
    import cv2

    if image.ndim == 2:
        image = np.repeat(image[:, :, None], 3, axis=2)
    img = image.astype(np.float32)
    if np.issubdtype(image.dtype, np.integer):
        img /= image_white(image.dtype)
    h, w = img.shape[:2]
    scale = size_px / max(h, w)
    size = (max(1, int(round(w * scale))), max(1, int(round(h * scale))))
    if size != (w, h):
        interp = cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR
        img = cv2.resize(img, size, interpolation=interp)
    return np.ascontiguousarray(np.clip(img, 0.0, 1.0)), scale


def _to_tensor(img: np.ndarray):
    import torch

    return torch.from_numpy(img).permute(2, 0, 1).contiguous()


class CrackDetector:
    """A trained crack detector: camera image in, crack boxes out.

    Parameters
    ----------
    model : torchvision.models.detection.FasterRCNN
        The network (made by :func:`train_detector` or loaded from a state).
    config : DetectorConfig
        Its architecture.
    meta : mapping, optional
        What made it (training time, losses, cache key...).

    Attributes
    ----------
    model, config
    meta : dict
    """

    def __init__(self, model, config: DetectorConfig, *, meta: Mapping | None = None):
        if not isinstance(config, DetectorConfig):
            raise TypeError(f"'config' must be a DetectorConfig, got {type(config).__name__}.")
        self.model = model
        self.config = config
        self.meta = dict(meta or {})

    @classmethod
    def from_state_dict(cls, state: Mapping, config: DetectorConfig, *, meta=None):
        """A detector with the weights of ``state`` (a ``model.state_dict()``)."""
        model = _build_model(config)
        model.load_state_dict(state)
        model.eval()
        return cls(model, config, meta=meta)

    def state_dict(self) -> dict:
        """The network's weights (tensors), for :func:`cracklib.pipeline.io.save_model`."""
        return dict(self.model.state_dict())

    def detect(self, image, *, score_threshold: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
        """Find the cracks of one camera image.

        Parameters
        ----------
        image : (H, W, 3) or (H, W) ndarray
            Camera image (uint8 0-255 or float 0-1).
        score_threshold : float
            Least score (0-1) of a returned box.

        Returns
        -------
        boxes_px : (K, 4) ndarray of float
            ``(x0, y0, x1, y1)`` boxes, pixels, clipped to the image, by
            decreasing score.
        scores : (K,) ndarray of float
            Their scores, 0-1.
        """
        image = check_image("image", image, min_size=8)
        check_positive("score_threshold", score_threshold, allow_zero=True)
        return self._detect(image, float(score_threshold))

    def _detect(self, image: np.ndarray, score_threshold: float):
        import torch

        from cracklib._torch import flush_denormals

        img, scale = _prepare(image, self.config.image_size_px)
        self.model.eval()
        with flush_denormals(), torch.inference_mode():
            out = self.model([_to_tensor(img)])[0]
        boxes = out["boxes"].numpy().astype(float) / scale - 0.5
        scores = out["scores"].numpy().astype(float)
        h, w = image.shape[:2]
        boxes = np.clip(boxes, -0.5, [w - 0.5, h - 0.5, w - 0.5, h - 0.5]).reshape(-1, 4)
        keep = scores >= score_threshold
        order = np.argsort(-scores[keep], kind="stable")
        return boxes[keep][order], scores[keep][order]

    def __repr__(self) -> str:
        return (
            f"CrackDetector(architecture={self.config.architecture!r}, "
            f"image_size_px={self.config.image_size_px})"
        )


# ---------------------------------------------------------------------------
# Training
# ---------------------------------------------------------------------------
def _scene_arrays(scenes) -> tuple[list, list]:
    images, boxes = [], []
    for i, s in enumerate(scenes):
        if not (hasattr(s, "image") and hasattr(s, "boxes_px")):
            raise TypeError(
                f"'scenes[{i}]' must have 'image' and 'boxes_px' attributes "
                f"(e.g. an emulator.scenes.Scene), got {type(s).__name__}."
            )
        images.append(check_image(f"scenes[{i}].image", s.image, min_size=8))
        boxes.append(_check_boxes(f"scenes[{i}].boxes_px", s.boxes_px))
    return images, boxes


def _progress_fn(progress):
    if progress is None or progress is False:
        return None
    if progress is True:
        return lambda epoch, n_epochs, loss: print(
            f"epoch {epoch + 1}/{n_epochs}: loss {loss:.4f}", flush=True
        )
    if callable(progress):
        return progress
    raise TypeError(
        f"'progress' must be None, a bool or a callable(epoch, n_epochs, loss), "
        f"got {type(progress).__name__}."
    )


def train_detector(
    scenes: Sequence,
    *,
    epochs: int = 20,
    seed: int = 0,
    image_size: int = 320,
    architecture: str = "tiny",
    batch_size: int = 4,
    learning_rate: float = 2e-3,
    max_steps: int | None = None,
    n_threads: int | None = None,
    progress=None,
) -> CrackDetector:
    """Train a crack detector from scratch on rendered scenes.

    Parameters
    ----------
    scenes : sequence of Scene
        Objects with ``image`` ((H, W, 3) uint8) and ``boxes_px`` ((K, 4)
        ground-truth boxes, pixels) attributes, e.g. from
        :func:`emulator.scenes.scene_dataset`; scenes without boxes are
        negatives.
    epochs : int
        Passes over the scenes.
    seed : int
        Seed of the weights, the order of the scenes and the augmentation
        (same seed, same scenes, same threads: the same detector on a CPU).
    image_size : int
        Longer side of the network's input, pixels.
    architecture : {'tiny', 'mobilenet_v3_320'}
        Backbone (see the module docstring).
    batch_size : int
        Images per step.
    learning_rate : float
        Peak learning rate of AdamW (linear warm-up over the first 5 % of the
        steps, then cosine decay to zero).
    max_steps : int, optional
        Stop after this many steps (for smoke tests); default: all epochs.
    n_threads : int, optional
        torch's intra-op threads during training (restored afterwards);
        default: leave torch's setting. On a CPU shared with other jobs, 1
        thread is often faster than 2 (no spinning on a busy core).
    progress : None, bool or callable
        ``True`` prints the mean loss after each epoch; a callable gets
        ``(epoch, n_epochs, mean_loss)``.

    Returns
    -------
    CrackDetector
        In evaluation mode; ``meta`` holds ``train_s`` (wall-clock seconds),
        ``n_steps`` and ``losses`` (mean loss of each epoch).

    Examples
    --------
    Two steps on two tiny hand-made images (a real run uses a few hundred
    renders, see ``benchmarks/bench_detect.py``):

    >>> img = np.full((48, 64, 3), 200, np.uint8)
    >>> img[20:24, 10:50] = 40
    >>> class S:  # anything with .image and .boxes_px
    ...     image, boxes_px = img, np.array([[9.5, 19.5, 49.5, 23.5]])
    >>> det = train_detector([S(), S()], epochs=1, batch_size=2, image_size=64, max_steps=2)
    >>> det.meta["n_steps"], det.detect(img)[0].shape[1]
    (1, 4)
    """
    config = DetectorConfig(architecture=architecture, image_size_px=image_size)
    images, boxes = _scene_arrays(scenes)
    if not images:
        raise ValueError("'scenes' must hold at least one scene, got none.")
    if not any(len(b) for b in boxes):
        raise ValueError("'scenes' must hold at least one ground-truth box, got none.")
    epochs = _check_int("epochs", epochs, low=1)
    seed = _check_int("seed", seed, low=0)
    batch_size = _check_int("batch_size", batch_size, low=1)
    check_positive("learning_rate", learning_rate)
    if max_steps is not None:
        max_steps = _check_int("max_steps", max_steps, low=1)
    if n_threads is not None:
        n_threads = _check_int("n_threads", n_threads, low=1)
    report = _progress_fn(progress)
    from cracklib._torch import torch_threads

    with torch_threads(n_threads):
        return _train(
            images, boxes, config, epochs, seed, batch_size, learning_rate, max_steps, report
        )


def _train(images, boxes, config, epochs, seed, batch_size, lr, max_steps, report):

    from cracklib._torch import flush_denormals

    with flush_denormals():  # before torch's thread pool starts (see its docstring)
        return _train_loop(images, boxes, config, epochs, seed, batch_size, lr, max_steps, report)


def _train_loop(images, boxes, config, epochs, seed, batch_size, lr, max_steps, report):
    import torch

    t0 = time.perf_counter()
    inputs, targets = [], []
    for img, bx in zip(images, boxes, strict=True):
        x, scale = _prepare(img, config.image_size_px)
        t = (bx + 0.5) * scale  # pixel-index boxes -> torchvision's continuous ones
        h, w = x.shape[:2]
        t = np.clip(t, 0.0, [w, h, w, h])
        t[:, 2:] = np.maximum(t[:, 2:], t[:, :2] + 1.0)  # at least one input pixel
        inputs.append(_to_tensor(x))
        targets.append(torch.as_tensor(t, dtype=torch.float32).reshape(-1, 4))
    n = len(inputs)
    steps_per_epoch = math.ceil(n / batch_size)
    n_steps = epochs * steps_per_epoch
    if max_steps is not None:
        n_steps = min(n_steps, max_steps)
    warmup = max(1, int(0.05 * n_steps))

    def schedule(step: int) -> float:
        if step < warmup:
            return (step + 1) / warmup
        return 0.5 * (1.0 + math.cos(math.pi * (step - warmup) / max(1, n_steps - warmup)))

    losses, step = [], 0
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        gen = torch.Generator().manual_seed(seed)
        model = _build_model(config)
        model.train()
        opt = torch.optim.AdamW(model.parameters(), lr=lr, weight_decay=1e-4)
        sched = torch.optim.lr_scheduler.LambdaLR(opt, schedule)
        for epoch in range(epochs):
            order = torch.randperm(n, generator=gen).tolist()
            total, count = 0.0, 0
            for k in range(0, n, batch_size):
                if step >= n_steps:
                    break
                batch_x, batch_t = [], []
                for i in order[k : k + batch_size]:
                    x, t = _augment(inputs[i], targets[i], gen)
                    batch_x.append(x)
                    batch_t.append({"boxes": t, "labels": torch.ones(len(t), dtype=torch.int64)})
                loss = sum(model(batch_x, batch_t).values())
                opt.zero_grad(set_to_none=True)
                loss.backward()
                torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
                opt.step()
                sched.step()
                total += float(loss.detach())
                count += 1
                step += 1
            if count:
                losses.append(total / count)
                if report is not None:
                    report(epoch, epochs, losses[-1])
            if step >= n_steps:
                break
    model.eval()
    meta = {"train_s": time.perf_counter() - t0, "n_steps": step, "losses": losses}
    return CrackDetector(model, config, meta=meta)


def _augment(x, boxes, gen):
    """Random horizontal / vertical flips and a brightness / contrast change."""
    import torch

    h, w = x.shape[1:]
    flip_x, flip_y, gain, bias = torch.rand(4, generator=gen).tolist()
    boxes = boxes.clone()
    if flip_x < 0.5:
        x = x.flip(2)
        boxes[:, [0, 2]] = w - boxes[:, [2, 0]]
    if flip_y < 0.5:
        x = x.flip(1)
        boxes[:, [1, 3]] = h - boxes[:, [3, 1]]
    x = ((x - 0.5) * (0.8 + 0.4 * gain) + 0.5 + 0.1 * (bias - 0.5)).clamp(0.0, 1.0)
    return x, boxes


# ---------------------------------------------------------------------------
# Evaluation
# ---------------------------------------------------------------------------
def evaluate_ap50(detector: CrackDetector, scenes: Sequence, *, score_threshold: float = 0.5):
    """AP at IoU 0.5 of a detector on held-out scenes, with precision and recall.

    Parameters
    ----------
    detector : CrackDetector
        Anything with a ``detect(image, *, score_threshold)`` method.
    scenes : sequence of Scene
        Objects with ``image`` and ``boxes_px`` attributes.
    score_threshold : float
        Score from which detections count for ``precision`` and ``recall``
        (the AP uses every detection the network keeps, from score 0.01).

    Returns
    -------
    dict
        As :func:`average_precision` (``ap50`` instead of ``ap``), plus
        ``ms_per_image`` (mean detection time, ms).
    """
    if not hasattr(detector, "detect"):
        raise TypeError(f"'detector' must have a detect() method, got {type(detector).__name__}.")
    check_positive("score_threshold", score_threshold, allow_zero=True)
    images, gts = _scene_arrays(scenes)
    preds, scores = [], []
    t0 = time.perf_counter()
    for img in images:
        b, s = detector.detect(img, score_threshold=min(_MIN_SCORE, float(score_threshold)))
        preds.append(_check_boxes("boxes", b))
        scores.append(np.asarray(s, float).reshape(-1))
    elapsed = time.perf_counter() - t0
    res = _average_precision(preds, scores, gts, 0.5, float(score_threshold))
    res["ap50"] = res.pop("ap")
    res["ms_per_image"] = 1000.0 * elapsed / max(len(images), 1)
    return res
