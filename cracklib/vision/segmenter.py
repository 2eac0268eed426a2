"""A small learned crack segmenter, trained from scratch on real photographs.

The robust front end (:mod:`cracklib.vision._robust`) is a set of constants fitted to
one camera; on photographs of other pavements it returns empty skeletons
(coarse aggregate, faint hairlines, low-contrast cracks on fine asphalt). This
module is the learned alternative behind ``vision.analyse(method="learned")``:

* **Input normalisation** (:func:`normalise`): grey level, minus a Gaussian
  background (``BACKGROUND_SIGMA_PX``: removes shading and stains larger than
  a crack), divided by the image's robust spread (MAD, floored at
  ``MIN_SPREAD``). Brightness, contrast and slow illumination gradients are
  gone before the network sees the image: the texture normalisation.
* **Network** (:func:`make_net`): space-to-depth to 1/4 resolution, a
  three-level encoder (1/4, 1/8, 1/16; dilated convolutions for context
  over aggregate and wide cracks), a feature-pyramid decoder to 1/4 and
  depth-to-space back to full resolution. 3x3 convolutions with batch norm
  (folded into the convolutions for inference)
  and ReLU; 77 k parameters (0.33 MB). Its output is P(crack) per pixel.
* **Training** (:func:`train`): seeded; random patches of every source in
  equal shares; augmentation by the dihedral group, log-uniform rescaling
  (``SCALE_RANGE``), fainter cracks (in half the patches the crack is blended
  30-85 % of the way to its background, :data:`TrainConfig.faint_share`),
  brightness / contrast / gamma, a linear illumination ramp, blur and sensor noise;
  loss = BCE + soft Dice + clDice (the soft skeletons' overlap,
  :data:`TrainConfig.skeleton_weight`: a thin crack's centre line counts as much
  as a wide one's area). Run it with
  ``python -m cracklib train-segmenter`` (see
  :func:`cracklib.pipeline.training.train_from_folders`).
* **Scale**: the network saw cracks of the training photographs over
  ``SCALE_RANGE`` of their own size; ``scale`` resamples an image before the
  network (``scale = 0.5`` for a camera twice as close, i.e. cracks twice as
  wide in pixels as in a 480 x 320 CrackForest photograph) and the result
  back to the image's own pixels. Inference averages P(crack) over the image at
  ``scale`` and half an octave smaller (:data:`INFERENCE_SCALES`).

The shipped weights (:data:`DEFAULT_WEIGHTS`) were trained by
``make segmenter`` on the training photographs of :func:`split_by_photo`
(75 % of the photographs of each source; the rest are held out and only ever
scored): 12 CrackForest photographs (``data/samples/real_cracks``) and the
998 DeepCrack / CRACK500 crops of ``real_cracks_train`` (see the README for
their licences).

Examples
--------
>>> import numpy as np
>>> from cracklib.vision import segmenter
>>> img = np.full((96, 160), 180, np.uint8)
>>> img[46:50, 10:150] = 60                      # a dark crack, 4 px wide
>>> p = segmenter.predict_proba(img)
>>> p.shape, bool(p[48, 80] > 0.5), bool(p[10, 80] < 0.5)
((96, 160), True, True)
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import cv2
import numpy as np

from cracklib._ndimage import hysteresis
from cracklib.check import check_image, check_int, check_positive

__all__ = [
    "DEFAULT_WEIGHTS",
    "INFERENCE_SCALES",
    "LODO_WEIGHTS",
    "SCALE_RANGE",
    "TrainConfig",
    "held_out",
    "hysteresis",
    "hysteresis_along",
    "load_weights",
    "make_net",
    "normalise",
    "photo_id",
    "predict_proba",
    "read_meta",
    "segment",
    "split_by_photo",
    "train",
    "trained_on",
    "use_thresholds",
    "use_weights",
    "weights_path",
]

#: Weights shipped with the package (trained by ``make segmenter``).
DEFAULT_WEIGHTS = Path(__file__).resolve().parent / "weights" / "segmenter.pt"
#: Leave-one-data-set-out weights (``make segmenter-lodo``): ``without-<source>.pt``, each
#: trained as :data:`DEFAULT_WEIGHTS` but without one source's photographs.
LODO_WEIGHTS = DEFAULT_WEIGHTS.parent / "lodo"
_FORMAT = "cracklib-segmenter/1"
#: Shading and stains broader than this (Gaussian sigma, px at scale 1) are
#: removed before the network.
BACKGROUND_SIGMA_PX = 12.0
#: Floor of the robust spread, grey levels (0-255): a blank image is not
#: amplified into noise.
MIN_SPREAD = 4.0
#: Normalised values are clipped to +/- this many spreads.
CLIP = 8.0
#: Resampling factors seen in training (log-uniform): 3 octaves, a crack from ~0.35x to
#: ~2.8x its width in the training photographs. With 0.5-2x (2 octaves) the weights
#: trained without CrackForest scored its 12 photographs 0.835 / 0.658 / 0.734 with training
#: seeds 0 / 1 / 2; with 0.35-2.8x 0.798 / 0.826 / 0.858 (README, *Vision stage in figures*).
SCALE_RANGE = (0.35, 2.8)
#: Inference averages P(crack) over the image resampled by each of these factors (times
#: ``scale``): at its own size and half an octave smaller, where a crack is 1/sqrt(2) as
#: wide in pixels (both inside :data:`SCALE_RANGE`). A wide crack's interior and a coarse
#: texture's grains read differently at the two sizes, a crack reads as one at both; the
#: smaller copy has half the pixels, so inference costs ~1.5x. An octave up would help
#: hairlines (README, *Vision stage in figures*) but costs 2x more pixels.
INFERENCE_SCALES = (1.0, 2**-0.5)
#: Decision threshold on P(crack): a crack pixel is above it, or above
#: :data:`LOW_THRESHOLD` where it continues such pixels (:func:`hysteresis_along`).
THRESHOLD = 0.5
#: Hysteresis (:func:`hysteresis_along`): the faint stretches of a crack the network is sure
#: of elsewhere are kept (a thin crack's P(crack) dips along it), faint blobs alone are not,
#: nor a faint rim around a wide crack. Chosen on the leave-one-data-set-out figures of three
#: training seeds and the held-out photographs (README, *Vision stage in figures*): unseen
#: CrackForest +0.03 to +0.05 skeleton F1 with every seed, the crops' mean unchanged; 0.3
#: gains more on CrackForest and costs DeepCrack's wide cracks more.
LOW_THRESHOLD = 0.4
#: Encoder widths at 1/4, 1/8 and 1/16 resolution.
WIDTHS = (16, 32, 48)


# ---------------------------------------------------------------------------
# Data
# ---------------------------------------------------------------------------
def photo_id(name: str) -> str:
    """Source photograph of a crop named ``PHOTO-N`` (else the name itself).

    >>> photo_id("20160222_081011-144"), photo_id("11111-3"), photo_id("001")
    ('20160222_081011', '11111', '001')
    """
    stem, sep, tail = name.rpartition("-")
    return stem if sep and tail.isdigit() and stem else name


def split_by_photo(rows, *, test_fraction: float = 0.25, salt: str = "cracklib", fold: int = 0):
    """Hold out a share of every source's photographs, never a crop of a training one.

    Photographs are ranked by a hash of ``salt/source/photo`` (stable across
    machines and versions); of each source's ``n`` photographs, ``k = round(test_fraction
    * n)`` are held out: the ``fold``-th block of ``k`` in that ranking (``fold=0``, the
    first ``k``, is the shipped weights' split). Folds ``0 .. ceil(1 / test_fraction) - 1``
    hold out every photograph once (the last fold takes what the rounding leaves, a few
    photographs more or fewer): cross-validation by photograph.

    Returns
    -------
    (train_rows, test_rows)

    Examples
    --------
    >>> rows = [{"source": "s", "photo": f"p{i // 3}"} for i in range(12)]
    >>> train, test = split_by_photo(rows)
    >>> len(train), len(test), {r["photo"] for r in train} & {r["photo"] for r in test}
    (9, 3, set())
    >>> folds = [{r["photo"] for r in split_by_photo(rows, fold=k)[1]} for k in range(4)]
    >>> sorted(p for f in folds for p in f) == [f"p{i}" for i in range(4)]  # each once
    True
    >>> ten = [{"source": "s", "photo": f"p{i}"} for i in range(10)]  # 2 a fold, 4 in the last
    >>> [len(split_by_photo(ten, fold=k)[1]) for k in range(4)]
    [2, 2, 2, 4]
    """
    if not 0.0 <= test_fraction < 1.0:
        raise ValueError(f"'test_fraction' must be in [0, 1), got {test_fraction!r}.")
    n_folds = int(np.ceil(1.0 / test_fraction - 1e-9)) if test_fraction > 0 else 1
    fold = check_int("fold", fold, low=0, high=n_folds - 1)
    held = set()
    for source in sorted({r["source"] for r in rows}):
        photos = sorted({r["photo"] for r in rows if r["source"] == source})
        ranked = sorted(
            photos, key=lambda p: hashlib.sha256(f"{salt}/{source}/{p}".encode()).hexdigest()
        )
        k = int(round(test_fraction * len(photos)))
        # the last fold takes what rounding left over, so that the folds cover every photograph
        end = (fold + 1) * k if fold < n_folds - 1 else (len(photos) if k else 0)
        held |= {(source, p) for p in ranked[fold * k : end]}
    train = [r for r in rows if (r["source"], r["photo"]) not in held]
    test = [r for r in rows if (r["source"], r["photo"]) in held]
    return train, test


def normalise(grey: np.ndarray, *, scale: float = 1.0) -> np.ndarray:
    """Flattened, spread-normalised grey image (float32, ~N(0, 1) on pavement).

    ``grey`` (uint8) minus its Gaussian background (sigma
    ``BACKGROUND_SIGMA_PX * scale``, computed at 1/4 resolution), divided by
    1.4826 x its median absolute deviation (on every other pixel; floored at
    ``MIN_SPREAD``), clipped to +/- ``CLIP``.
    """
    g = grey.astype(np.float32)
    sigma = BACKGROUND_SIGMA_PX * scale
    # the background at 1/4 resolution (it is smooth on that scale): 10x faster
    h, w = g.shape
    small = cv2.resize(g, (max(w // 4, 1), max(h // 4, 1)), interpolation=cv2.INTER_AREA)
    small = cv2.GaussianBlur(small, (0, 0), sigma / 4, borderType=cv2.BORDER_REFLECT)
    d = g - cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)
    sub = d[::2, ::2]
    spread = max(1.4826 * float(np.median(np.abs(sub - np.median(sub)))), MIN_SPREAD)
    return np.clip(d / spread, -CLIP, CLIP).astype(np.float32)


# ---------------------------------------------------------------------------
# Network
# ---------------------------------------------------------------------------
def make_net(widths=WIDTHS):
    """The segmentation network (a torch ``nn.Module``; 1 channel in, logits out).

    Space-to-depth first: the image's 4 x 4 pixel blocks become 16 channels
    at 1/4 resolution (lossless), so that every convolution runs at 1/4,
    1/8 or 1/16 resolution while the first one still sees every pixel (a
    1-px crack included). Encoder widths ``widths`` at 1/4, 1/8 and 1/16
    (dilated convolutions at 1/8 and 1/16 for context over aggregate and
    wide cracks); a feature-pyramid decoder back to 1/4; the head's 16
    channels become the 4 x 4 pixels of each block again (depth-to-space),
    so that the output is at full resolution. Input height and width must
    be multiples of 16.
    """
    import torch
    from torch import nn
    from torch.nn import functional as F

    def block(cin, cout, stride=1, dilation=1):
        return nn.Sequential(
            nn.Conv2d(cin, cout, 3, stride, padding=dilation, dilation=dilation, bias=False),
            nn.BatchNorm2d(cout),
            nn.ReLU(inplace=True),
        )

    a, b, c = widths

    class SegNet(nn.Module):
        def __init__(self):
            super().__init__()
            self.enc1 = nn.Sequential(block(16, a), block(a, a))
            self.enc2 = nn.Sequential(
                block(a, b, 2), block(b, b, dilation=2), block(b, b, dilation=4)
            )
            self.enc3 = nn.Sequential(block(b, c, 2), block(c, c, dilation=2))
            self.lat3 = nn.Conv2d(c, b, 1)
            self.dec2 = block(b, b)
            self.lat2 = nn.Conv2d(b, a, 1)
            self.dec1 = block(a, a)
            self.head = nn.Conv2d(a, 16, 1)

        def forward(self, x):
            x1 = self.enc1(F.pixel_unshuffle(x, 4))
            x2 = self.enc2(x1)
            x3 = self.enc3(x2)
            up = dict(scale_factor=2, mode="bilinear")  # sides are multiples of 16: exact 2x
            y = self.dec2(F.interpolate(self.lat3(x3), **up) + x2)
            y = self.dec1(F.interpolate(self.lat2(y), **up) + x1)
            return F.pixel_shuffle(self.head(y), 4)

    with torch.random.fork_rng(devices=[]):  # the caller's global torch RNG is left alone
        torch.manual_seed(0)  # train() re-seeds the initial weights; a fixed default here
        return SegNet()


#: Input sides are padded to a multiple of this (space-to-depth 4, two stride-2 levels).
MULTIPLE = 16


def _fold_batchnorm(net):
    """Fold every BatchNorm into the convolution before it (inference only)."""
    import torch
    from torch import nn

    for mod in net.modules():
        if isinstance(mod, nn.Sequential) and len(mod) == 3 and isinstance(mod[1], nn.BatchNorm2d):
            conv, bn = mod[0], mod[1]
            w = conv.weight
            s = bn.weight / torch.sqrt(bn.running_var + bn.eps)
            fused = nn.Conv2d(
                conv.in_channels, conv.out_channels, conv.kernel_size, conv.stride,
                conv.padding, conv.dilation, bias=True,
            )  # fmt: skip
            with torch.no_grad():
                fused.weight.copy_(w * s[:, None, None, None])
                fused.bias.copy_(bn.bias - bn.running_mean * s)
            mod[0] = fused
            mod[1] = nn.Identity()
    return net


_LOADED: dict = {}


def _frozen(net):
    """TorchScript-frozen inference network (convolution + ReLU fused: ~30 % faster on CPU).

    The traced graph holds no input size (the decoder upsamples by exactly 2),
    so one trace serves every image size.
    """
    import warnings

    import torch

    with warnings.catch_warnings(), torch.inference_mode():
        warnings.simplefilter("ignore", FutureWarning)  # jit.trace / freeze: deprecated, not gone
        traced = torch.jit.freeze(torch.jit.trace(net, torch.zeros(1, 1, 64, 64)))
    return traced


def weights_path() -> Path:
    """Weights used when none are given: ``$CRACKLIB_SEGMENTER_WEIGHTS``, else the shipped ones.

    Set the variable to use a model retrained on your own photographs
    everywhere (``vision.analyse(method="learned")``, the online loop).
    """
    return Path(os.environ.get("CRACKLIB_SEGMENTER_WEIGHTS", DEFAULT_WEIGHTS))


@contextlib.contextmanager
def use_thresholds(*, low: float | None = None, high: float | None = None):
    """Within the block, the learned mask's thresholds on P(crack) are these.

    ``high`` stands for :data:`THRESHOLD`, ``low`` for :data:`LOW_THRESHOLD` (each kept
    where not given); both are restored on exit. ``low == high`` is one threshold, the
    mask of 0.25 and before (notebook 10 compares the two). P(crack) is the
    network's, calibrated on its training data sets: on a camera of one's own, a pair chosen
    on one's own annotated photographs may serve better.

    Examples
    --------
    >>> with use_thresholds(low=0.5):
    ...     LOW_THRESHOLD, THRESHOLD
    (0.5, 0.5)
    >>> LOW_THRESHOLD < THRESHOLD
    True
    >>> with use_thresholds(low=0.7):
    ...     pass
    Traceback (most recent call last):
    ...
    ValueError: 'low' must be in (0, high] and 'high' in (0, 1), got low=0.7, high=0.5.
    """
    global LOW_THRESHOLD, THRESHOLD
    new_low = LOW_THRESHOLD if low is None else float(low)
    new_high = THRESHOLD if high is None else float(high)
    if not (0.0 < new_low <= new_high < 1.0):
        raise ValueError(
            "'low' must be in (0, high] and 'high' in (0, 1), "
            f"got low={new_low:g}, high={new_high:g}."
        )
    old = LOW_THRESHOLD, THRESHOLD
    LOW_THRESHOLD, THRESHOLD = new_low, new_high
    try:
        yield
    finally:
        LOW_THRESHOLD, THRESHOLD = old


@contextlib.contextmanager
def use_weights(path):
    """Within the block, every learned call without ``weights=`` uses ``path``.

    (``vision.analyse(method="learned")`` and the online loop read
    ``$CRACKLIB_SEGMENTER_WEIGHTS``; the variable is restored on exit.)

    Examples
    --------
    >>> with use_weights("elsewhere.pt"):
    ...     weights_path().name
    'elsewhere.pt'
    >>> weights_path() == DEFAULT_WEIGHTS or "CRACKLIB_SEGMENTER_WEIGHTS" in os.environ
    True
    """
    old = os.environ.get("CRACKLIB_SEGMENTER_WEIGHTS")
    os.environ["CRACKLIB_SEGMENTER_WEIGHTS"] = str(path)
    try:
        yield Path(path)
    finally:
        if old is None:
            del os.environ["CRACKLIB_SEGMENTER_WEIGHTS"]
        else:
            os.environ["CRACKLIB_SEGMENTER_WEIGHTS"] = old


def load_weights(path=None):
    """The inference network of a weights file (cached per path and version; BN folded)."""
    import torch

    path = Path(path) if path is not None else weights_path()
    key = (str(path.resolve()), path.stat().st_mtime_ns if path.exists() else None)
    if key in _LOADED:
        return _LOADED[key]
    if not path.exists():
        raise FileNotFoundError(
            f"segmenter weights {path} not found: train them with "
            "'python -m cracklib train-segmenter' (or 'make segmenter')."
        )
    blob = torch.load(path, map_location="cpu", weights_only=True)
    if not isinstance(blob, dict) or blob.get("format") != _FORMAT:
        raise ValueError(f"{path} is not a cracklib segmenter weights file ({_FORMAT}).")
    net = make_net(tuple(blob["widths"]))
    net.load_state_dict(blob["state"])
    net = _frozen(_fold_batchnorm(net.eval()))
    # One network per file (and version) for the process's life: a traced and frozen module's
    # graph is never freed (pytorch/pytorch#35600, #96726), so re-tracing a file on every
    # switch between two weights files grew memory by ~6 MB a switch.
    for stale in [k for k in _LOADED if k[0] == key[0]]:
        del _LOADED[stale]
    _LOADED[key] = (net, json.loads(blob["meta"]))
    return _LOADED[key]


def predict_proba(image: np.ndarray, *, scale: float = 1.0, weights=None) -> np.ndarray:
    """P(crack) per pixel of an image, (M, N) float32 in 0-1.

    Parameters
    ----------
    image : (M, N) or (M, N, 3) ndarray
        Grey or RGB, uint8 or float in 0-1.
    scale : float
        Resampling factor applied before the network: 1 for cracks of the
        width they have in a 480 x 320 CrackForest photograph (2-6 px);
        0.5 when they are twice as wide in pixels (camera twice as close),
        2 when half as wide. The result is in the image's own pixels, the mean of the
        network's outputs at ``scale`` times each of :data:`INFERENCE_SCALES`.
    weights : path, optional
        Weights file (default :func:`weights_path`: the shipped weights unless
        ``$CRACKLIB_SEGMENTER_WEIGHTS`` names others).
    """
    image = check_image("image", image)
    scale = check_positive("scale", scale)
    return _infer(image, scale, weights)[0]


def _infer(image, scale, weights, scales=INFERENCE_SCALES):
    """P(crack), the dark-evidence map (normalised grey < -``DARK_Z``), the grey image.

    ``image`` is checked already (:func:`cracklib.check.check_image`). P(crack) is the
    mean over ``scales`` (each times ``scale``) of the network's output, in the image's
    own pixels; the dark-evidence map is the first scale's.
    """
    from cracklib.vision.graph import _to_grey

    grey = _to_grey(image)
    net, _ = load_weights(weights)
    prob, dark = None, None
    for factor in scales:
        p, d = _infer_at(net, grey, scale * float(factor))
        prob = p if prob is None else prob + p
        dark = d if dark is None else dark
    if len(scales) > 1:
        prob /= len(scales)
    return prob, dark, grey


def _infer_at(net, grey, scale):
    """The network's P(crack) and the dark-evidence map at one resampling of ``grey``."""
    import torch

    h, w = grey.shape
    if scale != 1.0:
        sh, sw = max(int(round(h * scale)), 8), max(int(round(w * scale)), 8)
        interp = cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR
        work = cv2.resize(grey, (sw, sh), interpolation=interp)
    else:
        work = grey
    x = normalise(work)
    dark = (x < -DARK_Z).view(np.uint8)
    # pad to a multiple of MULTIPLE by reflection
    ph, pw = (-x.shape[0]) % MULTIPLE, (-x.shape[1]) % MULTIPLE
    x = np.pad(x, ((0, ph), (0, pw)), mode="reflect") if (ph or pw) else x
    with torch.inference_mode():
        logits = net(torch.from_numpy(np.ascontiguousarray(x))[None, None])[0, 0].numpy()
    logits = logits[: work.shape[0], : work.shape[1]]
    if scale != 1.0:
        logits = cv2.resize(logits, (w, h), interpolation=cv2.INTER_LINEAR)
        dark = cv2.resize(dark, (w, h), interpolation=cv2.INTER_NEAREST)
    return (1.0 / (1.0 + np.exp(-logits))).astype(np.float32), dark


def segment(image: np.ndarray, *, scale: float = 1.0, weights=None) -> dict[str, np.ndarray]:
    """Stages of the learned front end: ``grey``, ``probability``, ``mask``.

    The mask is P(crack) > ``THRESHOLD`` and what continues it above
    ``LOW_THRESHOLD`` (:func:`hysteresis_along`), without connected components shorter
    than ``MIN_LENGTH_PX`` / ``scale`` (bounding-box diagonal); it is empty
    where fewer pixels than that are ``DARK_Z`` spreads below the background
    (a crack is a shadow: a uniform image, which the network never saw, has
    none).

    Examples
    --------
    >>> img = np.full((64, 96), 128, np.uint8)
    >>> bool(segment(img)["mask"].any())
    False
    """
    image = check_image("image", image)
    scale = check_positive("scale", scale)
    return _segment(image, scale, weights)


def _segment(image: np.ndarray, scale: float, weights) -> dict[str, np.ndarray]:
    """:func:`segment` on checked arguments."""
    prob, dark, grey = _infer(image, scale, weights)
    mask = hysteresis_along(prob, LOW_THRESHOLD, THRESHOLD, min_length_px=MIN_LENGTH_PX / scale)
    if np.count_nonzero(dark) < MIN_LENGTH_PX / scale:
        mask[:] = False
    return {"grey": grey, "probability": prob, "mask": mask}


def hysteresis_along(prob: np.ndarray, low: float, high: float, *, min_length_px: float = 0.0):
    """Hysteresis whose faint pixels join a crack along its centre line, not around it.

    The regions above ``low`` that hold a pixel above ``high`` (:func:`hysteresis`), less
    their faint pixels (``low`` to ``high``) farther than one pixel (8-neighbours) from the
    region's skeleton. A hairline's faint stretch between two sure pieces is one to three
    pixels wide, so it lies on the skeleton and joins; the faint rim around a wide crack
    lies a half-width away from it and stays out: it would widen the mask by a pixel or two
    on either side and move its skeleton off the crack's centre where the rim is uneven.
    Measured (README, *Vision stage in figures*): held-out CRACK500 crops 0.442 with the
    plain hysteresis, 0.461 with this one, 0.473 with one threshold; unseen CrackForest keeps
    the plain hysteresis' gain.

    Examples
    --------
    A 9-px-wide crack with a faint rim, and a hairline broken by a faint stretch:

    >>> p = np.zeros((20, 40), np.float32)
    >>> p[2:11, 5:35] = 0.45
    >>> p[3:10, 5:35] = 0.9
    >>> p[15, 5:35] = 0.9
    >>> p[15, 18:22] = 0.45
    >>> mask = hysteresis_along(p, 0.4, 0.5)
    >>> bool(mask[2, 20]), bool(mask[10, 20]), bool(mask[15, 18:22].all())
    (False, False, True)
    >>> int(hysteresis(p, 0.4, 0.5).sum() - mask.sum())  # the two rim rows, 30 px each
    60
    """
    from skimage.morphology import skeletonize

    from cracklib.vision.graph import _bounding_box

    region = hysteresis(prob, low, high, min_length_px=min_length_px)
    box = _bounding_box(region, margin=2)
    if box is None or low == high:
        return region
    skeleton = np.zeros_like(region)
    skeleton[box] = skeletonize(region[box])
    near = cv2.dilate(skeleton.view(np.uint8), np.ones((3, 3), np.uint8)).view(bool)
    return region & ((prob > high) | near)


#: Components of the thresholded probability shorter than this (bounding-box
#: diagonal, px at scale 1) are dropped.
MIN_LENGTH_PX = 15.0
#: An image without MIN_LENGTH_PX pixels DARK_Z spreads darker than the
#: background has no crack.
DARK_Z = 1.5


# ---------------------------------------------------------------------------
# Training
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class TrainConfig:
    """Training settings of :func:`train` (all of them go into the weights' metadata).

    ``skeleton_weight`` weighs the clDice term (Shit et al., CVPR 2021: the prediction's
    soft skeleton inside the mask, the mask's soft skeleton inside the prediction) against
    BCE + soft Dice. BCE and Dice count pixels, so a 2 px crack weighs a tenth of a 20 px
    one and a broken thin crack costs little; the skeletons count length. Measured with the
    weights trained without CrackForest, on its 12 photographs: skeleton F1 0.612 without
    the term, 0.791 with weight 1 with training seed 0, but 0.639 and 0.627 with seed 1
    (README, *Vision stage in figures*): the gain did not reproduce. It makes a training
    step 2.5x slower (the soft skeletons' 10 min / max pooling rounds: 91 against 37 ms a
    step on one AVX2 core; 269 ms until 0.29, before they pooled the batch as one
    channels-last image; ``benchmarks/bench_vision.py train``).

    ``faint_share`` of the patches that hold a crack get a fainter crack (:func:`_fainter`:
    blended a uniform ``faint_range`` share of the way to the background under it). Contrast,
    gamma and brightness jitter do not make a crack fainter: the input normalisation divides
    them out, so the network only ever met its photographs' own crack depths against their
    texture; CrackForest's faint hairlines (crack 1.5-2 spreads below the background, where
    the others lie at 4-5) were what it missed on photographs it never saw (README, *Vision
    stage in figures*, 0.31).
    """

    seed: int = 0
    steps: int = 4000
    batch: int = 16
    patch_px: int = 112
    lr: float = 3e-3
    weight_decay: float = 1e-4
    pos_weight: float = 3.0
    widths: tuple = WIDTHS
    scale_range: tuple = SCALE_RANGE
    skeleton_weight: float = 1.0
    faint_share: float = 0.5
    faint_range: tuple = (0.3, 0.85)
    threads: int = field(default=0, compare=False)  # 0: torch's default


_CRACK_PIXELS: dict = {}


def _crack_pixels(mask):
    key = id(mask)
    if key not in _CRACK_PIXELS:
        _CRACK_PIXELS[key] = (mask, np.argwhere(mask))  # the mask pins the id
    return _CRACK_PIXELS[key][1]


def _augment(grey, mask, rng, cfg: TrainConfig):
    """One training patch (normalised float32, float32 target) from one image."""
    p = cfg.patch_px
    lo, hi = np.log(cfg.scale_range[0]), np.log(cfg.scale_range[1])
    h, w = grey.shape
    # a q x q window of the image becomes the p x p patch (scale p / q)
    q = int(round(p / float(np.exp(rng.uniform(lo, hi)))))
    q = int(np.clip(q, 8, min(h, w)))
    yx = _crack_pixels(mask)
    if len(yx) and rng.random() < 0.75:  # crack pixels in 3 of 4 patches where there are any
        cy, cx = yx[int(rng.integers(len(yx)))]
        y0 = int(np.clip(cy - rng.integers(q), 0, h - q))
        x0 = int(np.clip(cx - rng.integers(q), 0, w - q))
    else:
        y0, x0 = int(rng.integers(h - q + 1)), int(rng.integers(w - q + 1))
    g = grey[y0 : y0 + q, x0 : x0 + q]
    m = mask[y0 : y0 + q, x0 : x0 + q].astype(np.float32)
    interp = cv2.INTER_AREA if q > p else cv2.INTER_LINEAR
    g = cv2.resize(g, (p, p), interpolation=interp).astype(np.float32)
    m = cv2.resize(m, (p, p), interpolation=cv2.INTER_LINEAR) > 0.5
    if cfg.faint_share > 0 and m.any() and rng.random() < cfg.faint_share:
        g = _fainter(g, m, rng.uniform(*cfg.faint_range))
    # photometric: contrast, gamma, brightness, illumination ramp, blur, noise
    g = g / 255.0
    g = np.clip(g, 1e-3, 1.0) ** float(np.exp(rng.normal(0, 0.25)))
    g = (g - g.mean()) * float(np.exp(rng.normal(0, 0.4))) + g.mean() + rng.normal(0, 0.1)
    yy, xx = np.mgrid[0:p, 0:p] / p - 0.5
    ang = rng.uniform(0, 2 * np.pi)
    g = g + rng.uniform(0, 0.3) * (np.cos(ang) * xx + np.sin(ang) * yy)
    if rng.random() < 0.3:
        g = cv2.GaussianBlur(g, (0, 0), rng.uniform(0.5, 1.2))
    g = g + rng.normal(0, rng.uniform(0, 0.03), g.shape)
    g = np.clip(g * 255.0, 0, 255).astype(np.uint8)
    # dihedral
    k = int(rng.integers(4))
    g, m = np.rot90(g, k), np.rot90(m, k)
    if rng.random() < 0.5:
        g, m = g[:, ::-1], m[:, ::-1]
    return normalise(np.ascontiguousarray(g)), np.ascontiguousarray(m, dtype=np.float32)


_FAINT_DILATE = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))
#: Side of the median filter that estimates a patch's background under a crack, px.
FAINT_MEDIAN_PX = 11


def _fainter(g: np.ndarray, m: np.ndarray, amount: float) -> np.ndarray:
    """The patch ``g`` with its crack ``m`` blended ``amount`` of the way to the background.

    The background under the crack is the patch's median over ``FAINT_MEDIAN_PX`` pixels
    (a crack narrower than half that is gone from it, the texture's grains stay); the blend
    covers the mask dilated by 2 px with a soft (1 px Gaussian) edge, so no outline is left.
    The crack keeps its shape and its label; its depth against the texture falls by
    ``amount``.

    Examples
    --------
    >>> g = np.full((32, 32), 150.0, np.float32)
    >>> g[15:18, 4:28] = 90.0                   # a 3 px crack, 60 grey levels deep
    >>> m = g < 120
    >>> out = _fainter(g, m, 0.75)
    >>> float(150 - out[16, 16]), float(out[5, 16])  # a quarter as deep; the rest as it was
    (15.0, 150.0)
    """
    bg = cv2.medianBlur(np.clip(g, 0, 255).astype(np.uint8), FAINT_MEDIAN_PX).astype(np.float32)
    cover = cv2.dilate(np.ascontiguousarray(m, dtype=np.uint8), _FAINT_DILATE).astype(np.float32)
    soft = cv2.GaussianBlur(cover, (0, 0), 1.0)
    return g + amount * soft * (bg - g)


def train(rows, config: TrainConfig = TrainConfig(), *, progress: bool = False):
    """Train a segmenter on image / mask rows (``pipeline.training.load_folder``).

    Each batch draws its images from every source in equal shares, so that a
    large data set does not drown a small one.

    Returns
    -------
    dict
        The weights blob (``format``, ``widths``, ``state``, ``meta``) that
        ``pipeline.training.save_weights`` writes and :func:`load_weights` reads;
        ``meta`` holds the config, the training photographs' count per source, the
        loss curve (mean per 100 steps) and the thread count it ran on
        (``torch_threads``).
    """
    from cracklib._torch import torch_threads

    if not rows:
        raise ValueError("'rows' is empty: no images to train on.")
    try:
        with torch_threads(config.threads or None):
            return _train(rows, config, progress=progress)
    finally:
        _CRACK_PIXELS.clear()


def _train(rows, config: TrainConfig, *, progress: bool):
    import torch

    from cracklib._torch import flush_denormals
    from cracklib.progress import progress_bar as tqdm

    rng = np.random.default_rng(config.seed)
    sources = sorted({r["source"] for r in rows})
    by_source = [[r for r in rows if r["source"] == s] for s in sources]
    torch.manual_seed(config.seed)
    net = make_net(tuple(config.widths))
    torch.manual_seed(config.seed)
    for m in net.modules():
        if hasattr(m, "reset_parameters"):
            m.reset_parameters()
    opt = torch.optim.AdamW(net.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=config.lr, total_steps=config.steps)
    curve, window = [], []
    t0 = time.perf_counter()
    with flush_denormals():
        net.train()
        for _ in tqdm(range(config.steps), desc="segmenter", disable=not progress):
            xs, ys = [], []
            for i in range(config.batch):
                pool = by_source[i % len(by_source)]
                r = pool[int(rng.integers(len(pool)))]
                x, y = _augment(r["grey"], r["mask"], rng, config)
                xs.append(x)
                ys.append(y)
            x = torch.from_numpy(np.stack(xs))[:, None]
            y = torch.from_numpy(np.stack(ys))[:, None]
            loss = _loss(net(x), y, config)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            sched.step()
            window.append(float(loss.detach()))
            if len(window) == 100:
                curve.append(float(np.mean(window)))
                window = []
    counts = {
        s: len({r["photo"] for r in pool}) for s, pool in zip(sources, by_source, strict=True)
    }
    meta = {
        "config": {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(config).items()},
        "train_photos": counts,
        "train_images": {s: len(pool) for s, pool in zip(sources, by_source, strict=True)},
        "loss_per_100_steps": curve,
        "train_seconds": round(time.perf_counter() - t0, 1),
        # the thread count the weights' last bits depend on (float sums in another order)
        "torch_threads": torch.get_num_threads(),
    }
    state = {k: v.detach().clone() for k, v in net.state_dict().items()}
    return {"format": _FORMAT, "widths": list(config.widths), "state": state,
            "meta": json.dumps(meta, sort_keys=True)}  # fmt: skip


def _loss(logits, y, config: TrainConfig):
    """A batch's training loss: BCE (``pos_weight``) + soft Dice + ``skeleton_weight`` x clDice."""
    import torch
    from torch.nn import functional as F

    pos_weight = torch.tensor(config.pos_weight)
    bce = F.binary_cross_entropy_with_logits(logits, y, pos_weight=pos_weight)
    prob = torch.sigmoid(logits)
    inter = (prob * y).sum(dim=(1, 2, 3))
    dice = 1 - (2 * inter + 1) / (prob.sum(dim=(1, 2, 3)) + y.sum(dim=(1, 2, 3)) + 1)
    loss = bce + dice.mean()
    if config.skeleton_weight > 0:
        loss = loss + config.skeleton_weight * _cldice(prob, y)
    return loss


def _skeleton_rounds(x, erode, dilate, relu, iterations: int):
    """The soft skeleton's recursion (Shit et al., clDice, 2021) over given 3 x 3 morphology."""
    eroded = erode(x)
    skel = relu(x - dilate(eroded))
    for _ in range(iterations):
        x = eroded
        eroded = erode(x)
        delta = relu(x - dilate(eroded))
        skel = skel + relu(delta - skel * delta)
    return skel


def _soft_skeleton(x, iterations: int = 10):
    """Soft morphological skeleton of a (N, 1, H, W) map in 0-1 (Shit et al., clDice, 2021).

    The N maps are pooled as the N channels of one channels-last image: torch's CPU max
    pooling vectorises over channels there and runs per pixel row otherwise. Same values
    (a maximum does not round) in a third of the time for a 16-patch batch, forward and
    backward; the gradients agree with the one-map-per-image layout's to the last bits
    (they are summed in another order).

    Examples
    --------
    >>> import torch
    >>> bar = torch.zeros(1, 1, 9, 9)
    >>> bar[0, 0, 3:6, :] = 1.0  # a bar 3 px wide
    >>> [int(v) for v in _soft_skeleton(bar)[0, 0, :, 4]]  # its centre line
    [0, 0, 0, 0, 1, 0, 0, 0, 0]
    """
    import torch
    from torch.nn import functional as F

    n, c, h, w = x.shape
    x = x.reshape(1, n * c, h, w).contiguous(memory_format=torch.channels_last)
    skel = _skeleton_rounds(
        x, lambda a: -F.max_pool2d(-a, 3, 1, 1), lambda a: F.max_pool2d(a, 3, 1, 1), F.relu,
        iterations,
    )  # fmt: skip
    return skel.contiguous().reshape(n, c, h, w)


_SQUARE = np.ones((3, 3), np.uint8)
_CV_MAX_CHANNELS = 512  # OpenCV's CV_CN_MAX


def _target_skeleton(y, iterations: int = 10):
    """:func:`_soft_skeleton` of a target batch (no gradient), by OpenCV's morphology.

    The same float32 values bit for bit (OpenCV's borders, like max pooling's, ignore
    the outside), in a fifth of torch's time: the maps are one image's channels (at most
    OpenCV's 512 a call).
    """
    import torch

    n, c, h, w = y.shape
    maps = y.detach().numpy().astype(np.float32, copy=False).reshape(n * c, h, w)
    out = np.empty_like(maps)
    for i in range(0, n * c, _CV_MAX_CHANNELS):
        x = np.ascontiguousarray(maps[i : i + _CV_MAX_CHANNELS].transpose(1, 2, 0))
        skel = _skeleton_rounds(
            x, lambda a: cv2.erode(a, _SQUARE).reshape(a.shape),
            lambda a: cv2.dilate(a, _SQUARE).reshape(a.shape), lambda a: np.maximum(a, 0),
            iterations,
        )  # fmt: skip
        out[i : i + _CV_MAX_CHANNELS] = skel.transpose(2, 0, 1)
    return torch.from_numpy(out.reshape(n, c, h, w))


def _cldice(prob, y, iterations: int = 10):
    """1 - clDice: the prediction's soft skeleton inside the mask and the mask's inside it."""
    sp, sy = _soft_skeleton(prob, iterations), _target_skeleton(y, iterations)
    dims = (1, 2, 3)
    tprec = ((sp * y).sum(dim=dims) + 1) / (sp.sum(dim=dims) + 1)
    tsens = ((sy * prob).sum(dim=dims) + 1) / (sy.sum(dim=dims) + 1)
    return (1 - 2 * tprec * tsens / (tprec + tsens)).mean()


def _fingerprint(rows) -> str:
    """Hash of the training data: names, sources and pixels."""
    h = hashlib.sha256()
    for r in rows:
        h.update(f"{r['source']}/{r['name']}".encode())
        h.update(np.ascontiguousarray(r["grey"]).tobytes())
        h.update(np.packbits(r["mask"]).tobytes())
    return h.hexdigest()[:16]


def held_out(rows, weights=None) -> list[dict]:
    """The rows whose photographs a weights file was never trained on.

    ``rows`` from :func:`cracklib.pipeline.training.load_folder`; the weights' metadata lists its
    held-out photographs (``source/photo``). Sources the weights never saw
    at all are held out whole.
    """
    held = _never_trained_on(weights)
    return [r for r in rows if held(r)]


def trained_on(rows, weights=None) -> list[dict]:
    """The rows whose photographs a weights file was trained on: :func:`held_out`'s complement.

    The same weights scored on these and on :func:`held_out`'s rows tell a generalisation
    gap (the held-out figure lower) from a task the network does not fit even where it
    learnt (both figures low alike; README, *Vision stage in figures*).

    Examples
    --------
    >>> rows = [{"source": "elsewhere", "photo": "p", "name": "p"}]  # a source never trained on
    >>> trained_on(rows), len(held_out(rows))
    ([], 1)
    """
    held = _never_trained_on(weights)
    return [r for r in rows if not held(r)]


def _never_trained_on(weights):
    """A predicate on rows: True where the weights never trained on the row's photograph."""
    meta = read_meta(weights)
    held = set(meta.get("held_out_photos", []))
    seen = set(meta.get("train_photos", {}))
    return lambda r: r["source"] not in seen or f"{r['source']}/{r['photo']}" in held


def read_meta(path=None) -> dict:
    """The metadata of a weights file (config, data, held-out photographs, loss curve)."""
    return load_weights(path)[1]
