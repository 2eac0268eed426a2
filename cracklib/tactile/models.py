"""Tactile crack classifiers: Random Forest, CNN and M-CNN (fusion).

- :func:`fit_rf`: 100 trees on the FFT + DWT peak statistics of
  :func:`cracklib.tactile.rf_features`;
- :func:`fit_cnn`: the paper's CNN on the CWT + spectrogram images of
  :func:`cracklib.tactile.cnn_images` (two images per sensor); given
  ``features`` it trains the M-CNN, which joins two hidden dense layers on
  the RF's feature vector to the image branch;
- the pipeline keeps trained models in ``data/processed/models/`` under a key
  of the parameters (data fingerprint included) that made them
  (:func:`cracklib.pipeline.cache.cached_fit`).

Both trained types answer ``predict_proba(...) -> (N,) P(crack)``; crack is
the positive class 1 (:func:`encode_labels`).

Importing this module does not import torch: the ``torch.nn`` classes are
built on first use by :func:`torch_modules`.

Training speed on CPU comes from the channels-last memory layout (oneDNN's
fast path for the convolutions), :func:`bit_dropout` (the element-wise
Bernoulli(0.5) mask drawn as random bits, 64 per random word, instead of one
float per element), the four layers after each convolution fused into two
passes over the feature map each way (:mod:`cracklib.tactile._fused`), one
thread per training (:data:`TRAIN_THREADS`) and the allocator reusing freed
maps (:func:`cracklib._torch.keep_freed_memory`); :func:`train_flops` counts
the work (``benchmarks/bench_models.py`` reports the figures).

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> X = rng.normal(size=(40, 6)); y = (X[:, 0] > 0).astype(int)
>>> rf = fit_rf(X, y, seed=0)
>>> rf.predict_proba(X).shape
(40,)
"""

from __future__ import annotations

import functools
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from cracklib._torch import _default_device, flush_denormals, keep_freed_memory, torch_threads
from cracklib.check import check_int, check_positive
from cracklib.types import LABELS

__all__ = [
    "BLOCK_FILTERS",
    "FUSION_HIDDEN",
    "TRAIN_THREADS",
    "encode_labels",
    "table_xy",
    "make_rf",
    "TrainedRF",
    "fit_rf",
    "bit_dropout",
    "torch_modules",
    "conv_macs",
    "layer_flops",
    "train_flops",
    "stack_images",
    "TrainedNet",
    "fit_cnn",
]

#: Filters of the three convolution blocks (paper: 16, 32, 64).
BLOCK_FILTERS = (16, 32, 64)


#: Units of the M-CNN's two hidden dense layers on the FFT + DWT features
#: (the paper says "two hidden layers" without their size).
FUSION_HIDDEN = (64, 32)


_MODEL_FORMAT = "cracklib-models/3"

#: torch threads of a CNN / M-CNN training on CPU. The numbers a training gives depend on
#: its thread count (a parallel sum is split by it), so it is fixed, and one thread is
#: where the work per core is highest: the pipeline trains as many networks at once as
#: there are cores (:func:`cracklib.pipeline.experiments.pretrain`). The same seed gives
#: the same network on any machine with the same instruction set.
TRAIN_THREADS = 1


# ---------------------------------------------------------------------------
# Labels and tables
# ---------------------------------------------------------------------------
def encode_labels(labels) -> np.ndarray:
    """Labels -> 0/1 with crack = 1, the positive class.

    Parameters
    ----------
    labels : (N,) array_like of {'crack', 'no_crack'}, bool or {0, 1}

    Returns
    -------
    (N,) ndarray of int64

    Examples
    --------
    >>> encode_labels(["crack", "no_crack", "crack"]).tolist()
    [1, 0, 1]
    >>> encode_labels([True, False]).tolist()
    [1, 0]
    """
    arr = np.asarray(labels)
    if arr.ndim != 1:
        raise ValueError(f"'labels' must be 1D, got shape {arr.shape}.")
    if arr.dtype.kind in "OUS":
        bad = sorted({str(v) for v in arr.tolist()} - set(LABELS))
        if bad:
            raise ValueError(
                f"Invalid value for the 'labels' parameter. Allowed values are "
                f"{', '.join(repr(lab) for lab in LABELS)}, but got {bad[0]!r} instead."
            )
        return (arr == "crack").astype(np.int64)
    if arr.dtype.kind == "b":
        return arr.astype(np.int64)
    if arr.dtype.kind in "iuf" and np.all(np.isin(arr, (0, 1))):
        return arr.astype(np.int64)
    raise ValueError(
        f"'labels' must hold 'crack'/'no_crack', booleans or 0/1, got values of dtype {arr.dtype}."
    )


def table_xy(table) -> tuple[np.ndarray, np.ndarray]:
    """Split a feature table into the feature matrix and the 0/1 labels.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`cracklib.tactile.rf_features` (or
        :func:`~cracklib.tactile.select_sensors`), with a ``label`` column.

    Returns
    -------
    X : (N, F) ndarray of float64
    y : (N,) ndarray of int64
        crack = 1.

    Examples
    --------
    >>> import pandas as pd
    >>> X, y = table_xy(pd.DataFrame({"a": [1, 2], "label": ["crack", "no_crack"]}))
    >>> X.tolist(), y.tolist()
    ([[1.0], [2.0]], [1, 0])
    """
    if "label" not in getattr(table, "columns", ()):
        raise ValueError("'table' must be a DataFrame with a 'label' column.")
    X = table.drop(columns="label").to_numpy(dtype=float)
    return X, encode_labels(table["label"].to_numpy())


def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise TypeError(f"'seed' must be a non-negative int, got {seed!r}.")
    return int(seed)


def _check_matrix(name, X, n_rows=None) -> np.ndarray:
    arr = np.asarray(X, dtype=float)
    if arr.ndim != 2:
        raise ValueError(f"{name!r} must be 2D (n_samples, n_features), got shape {arr.shape}.")
    if n_rows is not None and arr.shape[0] != n_rows:
        raise ValueError(f"{name!r} must have {n_rows} rows (one per sample), got {arr.shape[0]}.")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name!r} contains NaN or infinite values.")
    return arr


# ---------------------------------------------------------------------------
# Random Forest
# ---------------------------------------------------------------------------
def make_rf(*, seed: int):
    """The paper's Random Forest: 100 trees, scikit-learn defaults otherwise.

    Parameters
    ----------
    seed : int
        ``random_state``.

    Returns
    -------
    sklearn.ensemble.RandomForestClassifier
        Unfitted.

    References
    ----------
    Palermo et al., section "Random Forest": 100 estimators on the FFT and
    DWT (DB-11) peak statistics.

    Examples
    --------
    >>> make_rf(seed=3).n_estimators
    100
    """
    from sklearn.ensemble import RandomForestClassifier

    return RandomForestClassifier(n_estimators=100, random_state=_check_seed(seed))


@dataclass(frozen=True, eq=False)
class TrainedRF:
    """A fitted Random Forest with the parameters that made it.

    Attributes
    ----------
    model : sklearn.ensemble.RandomForestClassifier
    params : dict
        ``{'model': 'rf', 'seed': ..., 'n_features': ...}``.
    feature_names : tuple of str or None
        The training table's columns, when it was a DataFrame: a table given
        to :meth:`predict_proba` is reordered to them (and must hold them).
    """

    model: object
    params: dict
    feature_names: tuple | None = None

    def predict_proba(self, X) -> np.ndarray:
        """P(crack) of each sample.

        Parameters
        ----------
        X : (N, F) array_like of float or pandas.DataFrame
            A ``label`` column, if any, is ignored.

        Returns
        -------
        (N,) ndarray of float64
        """
        if hasattr(X, "columns"):
            if self.feature_names is not None:
                missing = [c for c in self.feature_names if c not in X.columns]
                if missing:
                    raise ValueError(f"'X' lacks the training column(s) {missing[:5]}.")
                X = X.loc[:, list(self.feature_names)]
            else:
                X = X.drop(columns="label", errors="ignore")
        X = _check_matrix("X", X)
        n_feat = self.params["n_features"]
        if X.shape[1] != n_feat:
            raise ValueError(f"'X' must have {n_feat} feature columns, got {X.shape[1]}.")
        classes = list(self.model.classes_)
        if 1 not in classes:
            return np.zeros(len(X))
        return self.model.predict_proba(X)[:, classes.index(1)].astype(float)


def fit_rf(X, y, *, seed: int) -> TrainedRF:
    """Fit the paper's Random Forest (:func:`make_rf`).

    Parameters
    ----------
    X : (N, F) array_like of float or pandas.DataFrame
        Feature rows (:func:`cracklib.tactile.rf_features`; a ``label``
        column is dropped).
    y : (N,) array_like
        Labels (:func:`encode_labels`: crack = 1).
    seed : int
        The forest's ``random_state``.

    Returns
    -------
    TrainedRF

    Examples
    --------
    >>> X = np.r_[np.zeros((10, 2)), np.ones((10, 2))]; y = [0] * 10 + [1] * 10
    >>> fit_rf(X, y, seed=0).predict_proba([[0, 0], [1, 1]]).tolist()
    [0.0, 1.0]
    """
    names = None
    if hasattr(X, "columns"):
        X = X.drop(columns="label", errors="ignore")
        names = tuple(str(c) for c in X.columns)
    X = _check_matrix("X", X)
    y = encode_labels(y)
    if len(y) != len(X):
        raise ValueError(f"'y' must have one label per row of 'X' ({len(X)}), got {len(y)}.")
    seed = _check_seed(seed)
    model = make_rf(seed=seed).fit(X, y)
    params = {"model": "rf", "seed": seed, "n_features": int(X.shape[1]), "n_estimators": 100}
    return TrainedRF(model, params, names)


# ---------------------------------------------------------------------------
# CNN: the torch pieces (built lazily)
# ---------------------------------------------------------------------------
def _bit_mask(x, generator):
    """(uint8 tensor shaped and strided like ``x``): 2 where kept, 0 where dropped.

    One random 64-bit word gives 64 independent fair bits: the words are
    read as bytes and each byte is split into its 8 bits, bit ``k`` of byte
    ``j`` deciding element ``8 j + k`` of ``x``'s memory (so a channels-last
    tensor gets its mask in its own layout, without a copy).
    """
    import torch

    n = x.numel()
    words = _random_words(n, generator, x.device)
    shifts = torch.arange(8, dtype=torch.uint8, device=x.device)
    bits = (words.view(torch.uint8).unsqueeze(-1) >> shifts).bitwise_and_(1)
    mask = bits.bitwise_left_shift_(1).view(-1)[:n]
    return mask.as_strided(x.shape, x.stride())


def _random_words(n, generator, device):
    """``ceil(n / 64)`` random int64 words, all 64 bits uniform: one dropout bit per element."""
    import torch

    words = torch.empty((n + 63) // 64, dtype=torch.int64, device=device)
    return words.random_(-(2**63), None, generator=generator)


def _dense_layout(x):
    """``x`` itself if its memory is dense (contiguous in some order), else a copy."""
    import torch

    if x.is_contiguous() or x.is_contiguous(memory_format=torch.channels_last):
        return x
    return x.contiguous()


def bit_dropout(x, *, generator, training: bool = True):
    """Element-wise dropout with p = 0.5 and inverted scaling, from random bits.

    Each element is kept with probability 1/2, independently of every
    other, and a kept element is multiplied by 2 (so the expectation is
    unchanged); in evaluation mode it is the identity. This is exactly
    ``torch.nn.functional.dropout(x, 0.5)`` in distribution, but the mask
    costs one random 64-bit word per 64 elements instead of one random float
    per element.

    Parameters
    ----------
    x : torch.Tensor
        Any shape; float.
    generator : torch.Generator
        On ``x``'s device: the only source of randomness.
    training : bool
        False: return ``x`` unchanged.

    Returns
    -------
    torch.Tensor
        Like ``x`` (same layout). Its backward multiplies the gradient by the
        same 0/2 mask, kept as one byte per element.

    References
    ----------
    Palermo et al., section "Convolutional Neural Network": "dropout layer,
    set to a 0.5 rate".

    Examples
    --------
    >>> import torch
    >>> g = torch.Generator().manual_seed(0)
    >>> out = bit_dropout(torch.ones(1000), generator=g)
    >>> sorted(set(out.tolist())), 400 < int((out == 0).sum()) < 600
    ([0.0, 2.0], True)
    >>> bool((bit_dropout(torch.ones(3), generator=g, training=False) == 1).all())
    True
    """
    if not training:
        return x
    return torch_modules().BitDropoutFn.apply(x, generator)


@functools.cache
def torch_modules() -> SimpleNamespace:
    """The torch classes of this module, defined on first use (torch imported here).

    Returns
    -------
    types.SimpleNamespace
        ``BitDropoutFn`` (the autograd function of :func:`bit_dropout`),
        ``BitDropout`` (its ``nn.Module``), ``CrackCNN`` (the CNN / M-CNN).

    Examples
    --------
    >>> import torch
    >>> nets = torch_modules()
    >>> net = nets.CrackCNN(2, image_shape=(16, 16), generator=torch.Generator())
    >>> net(torch.zeros(3, 2, 16, 16)).shape
    torch.Size([3, 2])
    """
    import torch
    import torch.nn.functional as F
    from torch import nn

    class BitDropoutFn(torch.autograd.Function):
        """Dropout(0.5) from random bits; saves the 0/2 mask as uint8."""

        @staticmethod
        def forward(ctx, x, generator):
            x = _dense_layout(x)
            mask = _bit_mask(x, generator)
            ctx.save_for_backward(mask)
            out = mask.to(x.dtype)  # same strides as x
            return out.mul_(x)

        @staticmethod
        def backward(ctx, grad):
            (mask,) = ctx.saved_tensors
            return grad * mask.to(grad.dtype), None

    class BitDropout(nn.Module):
        """``nn.Dropout(0.5)`` whose mask is drawn from ``generator`` as bits."""

        def __init__(self, generator):
            super().__init__()
            self.generator = generator

        def forward(self, x):
            return BitDropoutFn.apply(x, self.generator) if self.training else x

    class FusedBlockFn(torch.autograd.Function):
        """ReLU -> batch norm (training) -> bit dropout -> max pool 2 x 2, fused.

        See :mod:`cracklib.tactile._fused`. ``x`` is the convolution's output (any dense
        layout; computed channels-last); ``words`` the dropout's random int64 words (one
        bit per element of ``x``); the running statistics are updated in place (torch's
        rule: ``(1 - momentum) * running + momentum * batch``, the unbiased variance).
        """

        @staticmethod
        def forward(ctx, x, weight, bias, words, running_mean, running_var, eps, momentum):
            from cracklib.tactile import _fused

            x = x.detach().contiguous(memory_format=torch.channels_last)
            n, c, h, w = x.shape
            xn = x.permute(0, 2, 3, 1).numpy()
            s, ss = _fused.relu_moments(xn.reshape(-1, c))
            m = n * h * w
            mean = s / m
            var = np.maximum(ss / m - mean * mean, 0.0)
            invstd = 1.0 / np.sqrt(var + eps)
            a = weight.detach().double().numpy() * invstd
            scale = a.astype(np.float32)
            shift = (bias.detach().double().numpy() - mean * a).astype(np.float32)
            out = torch.empty((n, h // 2, w // 2, c), dtype=x.dtype)
            arg = torch.empty((n, h // 2, w // 2, c), dtype=torch.uint8)
            win = torch.empty((n, h // 2, w // 2, c), dtype=x.dtype)
            keep = np.unpackbits(words.numpy().view(np.uint8), count=x.numel(), bitorder="little")
            _fused.norm_drop_pool(xn.reshape(-1), (n, h, w, c), scale, shift, keep,
                                  out.numpy().reshape(-1), arg.numpy().reshape(-1),
                                  win.numpy().reshape(-1))  # fmt: skip
            if running_mean is not None:
                with torch.no_grad():
                    unbiased = var * (m / max(m - 1, 1))
                    running_mean.mul_(1 - momentum).add_(torch.from_numpy(mean).float(),
                                                         alpha=momentum)  # fmt: skip
                    running_var.mul_(1 - momentum).add_(torch.from_numpy(unbiased).float(),
                                                        alpha=momentum)  # fmt: skip
            ctx.save_for_backward(x, arg, win)
            ctx.stats = (mean, invstd, a)
            return out.permute(0, 3, 1, 2)

        @staticmethod
        def backward(ctx, gout):
            from cracklib.tactile import _fused

            x, arg, win = ctx.saved_tensors
            mean, invstd, a = ctx.stats
            n, c, h, w = x.shape
            xn = x.permute(0, 2, 3, 1).numpy()
            g = gout.detach().contiguous(memory_format=torch.channels_last)
            gn = g.permute(0, 2, 3, 1).numpy()
            argn = arg.numpy()
            gsum, gv = _fused.pooled_sums(argn.reshape(-1, c), win.numpy().reshape(-1, c),
                                          gn.reshape(-1, c))  # fmt: skip
            gx = (gv - mean * gsum) * invstd  # the sum of dY * xhat
            # dx = [x > 0] a (dY - gsum / m - xhat gx / m), xhat = (x - mean) invstd
            m = n * h * w
            gb = -a * invstd * gx / m
            gc = -a * gsum / m - gb * mean
            dx = torch.empty((n, h, w, c), dtype=x.dtype)
            _fused.block_grad(xn.reshape(-1), (n, h, w, c), argn.reshape(-1), gn.reshape(-1),
                              a.astype(np.float32),
                              gb.astype(np.float32), gc.astype(np.float32),
                              dx.numpy().reshape(-1))  # fmt: skip
            dweight = torch.from_numpy(gx).to(x.dtype)
            dbias = torch.from_numpy(gsum).to(x.dtype)
            return dx.permute(0, 3, 1, 2), dweight, dbias, None, None, None, None, None

    class ConvBlock(nn.Module):
        """Conv 3x3 ('same') -> ReLU -> BatchNorm -> Dropout(0.5) -> MaxPool 2x2.

        ``conv`` and ``norm`` hold the parameters (``norm``: Keras' ``eps=1e-3`` and
        momentum 0.99, torch's ``momentum=0.01``). Training on CPU with ``fused`` runs
        the four layers after the convolution as one :class:`FusedBlockFn`; otherwise
        (evaluation, a GPU, ``fused=False``) they run as torch's own layers, with
        :func:`bit_dropout`. Both draw the same dropout words from ``generator``.
        """

        def __init__(self, cin, cout, *, generator, fused=True):
            super().__init__()
            self.conv = nn.Conv2d(cin, cout, 3, padding=1)
            self.norm = nn.BatchNorm2d(cout, eps=1e-3, momentum=0.01)
            self.generator = generator
            self.fused = fused

        def forward(self, x):
            x = self.conv(x)
            if not self.training:
                return F.max_pool2d(self.norm(F.relu(x)), 2)
            if self.fused and x.device.type == "cpu" and x.dtype == torch.float32:
                words = _random_words(x.numel(), self.generator, x.device)
                norm = self.norm
                if norm.num_batches_tracked is not None:
                    norm.num_batches_tracked.add_(1)
                return FusedBlockFn.apply(x, norm.weight, norm.bias, words, norm.running_mean,
                                          norm.running_var, norm.eps, norm.momentum)  # fmt: skip
            x = self.norm(F.relu(x))
            return F.max_pool2d(BitDropoutFn.apply(x, self.generator), 2)

    class CrackCNN(nn.Module):
        """The paper's CNN, and the M-CNN when ``n_features > 0``.

        Three :class:`ConvBlock` (Conv 3x3 ('same' padding) -> ReLU -> BatchNorm ->
        Dropout(0.5) -> MaxPool 2x2) with 16, 32, 64 filters, flattened; the
        M-CNN concatenates two ReLU dense layers (:data:`FUSION_HIDDEN`) on
        the feature vector; a dense layer gives the 2 class logits (softmax
        and categorical cross-entropy are applied outside, on the logits).
        Initialisation and batch-norm constants follow Keras, the paper's
        framework: Glorot-uniform weights, zero biases, batch-norm
        ``eps=1e-3`` and momentum 0.99 (torch's ``momentum=0.01``).
        ``fused=False`` trains the blocks through torch's separate layers (the
        reference the fused blocks are tested against).
        """

        def __init__(
            self,
            n_channels,
            *,
            n_features=0,
            image_shape=(150, 150),
            generator,
            fused=True,
            init_generator=None,
        ):
            super().__init__()
            blocks, cin = [], n_channels
            h, w = image_shape
            for cout in BLOCK_FILTERS:
                blocks.append(ConvBlock(cin, cout, generator=generator, fused=fused))
                cin, h, w = cout, h // 2, w // 2
            self.blocks = nn.Sequential(*blocks)
            n_flat = cin * h * w
            self.n_features = n_features
            if n_features:
                self.fusion = nn.Sequential(
                    nn.Linear(n_features, FUSION_HIDDEN[0]),
                    nn.ReLU(),
                    nn.Linear(FUSION_HIDDEN[0], FUSION_HIDDEN[1]),
                    nn.ReLU(),
                )
                n_flat += FUSION_HIDDEN[1]
            self.head = nn.Linear(n_flat, 2)
            self._init_keras(init_generator)

        @torch.no_grad()
        def _init_keras(self, gen):
            for mod in self.modules():
                if isinstance(mod, nn.Conv2d | nn.Linear):
                    nn.init.xavier_uniform_(mod.weight, generator=gen)
                    nn.init.zeros_(mod.bias)

        def forward(self, images, features=None):
            z = self.blocks(images).flatten(1)
            if self.n_features:
                z = torch.cat([z, self.fusion(features)], dim=1)
            return self.head(z)

    return SimpleNamespace(
        BitDropoutFn=BitDropoutFn,
        BitDropout=BitDropout,
        FusedBlockFn=FusedBlockFn,
        ConvBlock=ConvBlock,
        CrackCNN=CrackCNN,
    )


def _new_net(n_channels, n_features, image_shape, seeds, device, fused=True):
    """A CrackCNN built without touching torch's global generator."""
    import torch

    init_gen = torch.Generator().manual_seed(int(seeds[0]))
    drop_gen = torch.Generator(device=device).manual_seed(int(seeds[1]))
    with torch.random.fork_rng(devices=[]):  # nn layers draw a default init first
        net = torch_modules().CrackCNN(
            n_channels,
            n_features=n_features,
            image_shape=tuple(image_shape),
            generator=drop_gen,
            fused=fused,
            init_generator=init_gen,
        )
    return net.to(device=device, memory_format=torch.channels_last)


# ---------------------------------------------------------------------------
# FLOPs
# ---------------------------------------------------------------------------
def conv_macs(n_channels: int, *, image_shape=(150, 150)) -> int:
    """Multiply-accumulates of the three convolutions for one image (forward).

    Parameters
    ----------
    n_channels : int
        Input channels (2 per sensor).
    image_shape : (2,) tuple of int
        Image rows and columns, px.

    Returns
    -------
    int
        ``sum(H_i * W_i * C_out_i * C_in_i * 9)`` over the blocks, with
        'same' padding (150 -> 75 -> 37 px between blocks).

    Examples
    --------
    >>> conv_macs(2)
    57633408
    """
    return sum(r["forward"] for r in layer_flops(n_channels, image_shape=image_shape)) // 2


def layer_flops(n_channels: int, *, image_shape=(150, 150)) -> list[dict]:
    """Floating-point operations of one training step for one image, per convolution.

    Each convolution costs ``2 * MACs`` (a multiply and an add per
    multiply-accumulate) forward, as much again for the gradient of its
    weights, and as much again for the gradient of its input, except the
    first one: the images need no gradient, and torch does not compute it.

    Parameters
    ----------
    n_channels : int
        Input channels (2 per sensor).
    image_shape : (2,) tuple of int
        Image rows and columns, px.

    Returns
    -------
    list of dict
        Per block: ``c_in``, ``c_out``, ``height``, ``width`` (its input map, 'same'
        padding), ``forward``, ``input_grad``, ``weight_grad`` (FLOPs).

    Examples
    --------
    >>> [(r["c_in"], r["c_out"], r["height"], r["input_grad"]) for r in layer_flops(2)]
    [(2, 16, 150, 0), (16, 32, 75, 51840000), (32, 64, 37, 50466816)]
    """
    n_channels = check_int("n_channels", n_channels, low=1)
    h, w = (int(v) for v in image_shape)
    rows, cin = [], n_channels
    for k, cout in enumerate(BLOCK_FILTERS):
        flops = 2 * h * w * cout * cin * 9
        rows.append({"c_in": cin, "c_out": cout, "height": h, "width": w, "forward": flops,
                     "input_grad": flops if k else 0, "weight_grad": flops})  # fmt: skip
        cin, h, w = cout, h // 2, w // 2
    return rows


def train_flops(n_channels: int, *, image_shape=(150, 150)) -> int:
    """Floating-point operations of one training step for one image, convolutions only.

    The sum of :func:`layer_flops`: forward, weight gradients and the input
    gradients of the second and third convolutions. The dense layers
    (< 0.1 %) and the element-wise layers are not counted: an effective
    GFLOP/s of ``train_flops / time`` is the convolution work divided by the
    whole step's time.

    Examples
    --------
    >>> round(train_flops(2) / 1e9, 3), round(train_flops(8) / 1e9, 3)
    (0.333, 0.411)
    """
    rows = layer_flops(n_channels, image_shape=image_shape)
    return sum(r["forward"] + r["input_grad"] + r["weight_grad"] for r in rows)


# ---------------------------------------------------------------------------
# CNN training
# ---------------------------------------------------------------------------
def stack_images(images) -> np.ndarray:
    """Images of :func:`~cracklib.tactile.cnn_images_many` as the CNN's (N, C, H, W) input.

    (N, n_ch, 2, H, W) becomes (N, 2 n_ch, H, W): per sensor, its CWT image
    then its spectrogram.

    A 4-D array is returned as it is (as float32).

    Examples
    --------
    >>> stack_images(np.zeros((5, 3, 2, 8, 8))).shape
    (5, 6, 8, 8)
    """
    arr = np.asarray(images, dtype=np.float32)
    if arr.ndim == 5:
        arr = arr.reshape(arr.shape[0], -1, *arr.shape[3:])
    if arr.ndim != 4:
        raise ValueError(
            f"'images' must be (N, C, H, W) or (N, n_channels, 2, H, W), got shape {arr.shape}."
        )
    if min(arr.shape[2:]) < 8:
        raise ValueError(f"'images' must be at least 8 x 8 px, got {arr.shape[2:]}.")
    if not np.all(np.isfinite(arr)):
        raise ValueError("'images' contains NaN or infinite values.")
    return arr


# Reproducibility on CPU: the kernels this network uses (oneDNN convolutions,
# max-pool, batch-norm, Adam) give identical numbers for the same seed and
# thread count; tests/test_models.py checks it. torch's
# ``use_deterministic_algorithms(True)`` is not needed for that and made a
# training step ~1.5x slower (8.2 against 5.5 ms per sample, 2 threads).


def _standardiser(features):
    mean = features.mean(axis=0)
    std = features.std(axis=0)
    return mean, np.where(std > 0, std, 1.0)


@dataclass(eq=False)
class TrainedNet:
    """A trained CNN / M-CNN: the network, its history and its parameters.

    Attributes
    ----------
    module : torch.nn.Module
        The network, in evaluation mode, on ``device``.
    params : dict
        What made it (architecture, ``epochs``, ``batch_size``, ``lr``,
        ``seed``, ...).
    history : dict of list of float
        Per epoch: ``loss``, ``accuracy`` (training batches, in training
        mode, as Keras reports them), ``val_loss``, ``val_accuracy`` (empty
        without validation data). Accuracies are fractions.
    feature_mean, feature_std : (F,) ndarray or None
        Standardisation of the M-CNN's features (training-set statistics).
    """

    module: object
    params: dict
    history: dict = field(default_factory=dict)
    feature_mean: np.ndarray | None = None
    feature_std: np.ndarray | None = None

    @property
    def device(self):
        """The torch device of the network."""
        return next(self.module.parameters()).device

    def predict_proba(self, images, features=None, *, batch_size: int = 64) -> np.ndarray:
        """P(crack) of each sample.

        Parameters
        ----------
        images : (N, C, H, W) or (N, n_ch, 2, H, W) array_like of float
            As in training.
        features : (N, F) array_like of float, optional
            Required by an M-CNN (raw values: standardised here).
        batch_size : int
            Samples per forward pass.

        Returns
        -------
        (N,) ndarray of float64
        """
        images = self._check_images(images)
        feats = self._check_features(features, len(images))
        batch_size = check_int("batch_size", batch_size, low=1)
        import torch

        out = []
        self.module.eval()
        with flush_denormals(), torch.inference_mode():
            x_all, f_all = _to_tensors(images, feats, torch.device("cpu"))
            for lo in range(0, len(images), batch_size):
                xb, fb = _batch(x_all, f_all, slice(lo, lo + batch_size), self.device)
                out.append(torch.softmax(self.module(xb, fb), dim=1)[:, 1].double().cpu())
        return torch.cat(out).numpy() if out else np.zeros(0)

    def _check_images(self, images):
        images = stack_images(images)
        want = (self.params["n_channels"], *self.params["image_shape"])
        if images.shape[1:] != tuple(want):
            raise ValueError(
                f"'images' must be (N, {want[0]}, {want[1]}, {want[2]}), got {images.shape}."
            )
        return images

    def _check_features(self, features, n):
        n_feat = self.params["n_features"]
        if not n_feat:
            if features is not None:
                raise ValueError("'features' given to a CNN trained without features.")
            return None
        if features is None:
            raise ValueError(f"this M-CNN needs 'features' ({n_feat} columns).")
        feats = _check_matrix("features", features, n)
        if feats.shape[1] != n_feat:
            raise ValueError(f"'features' must have {n_feat} columns, got {feats.shape[1]}.")
        return ((feats - self.feature_mean) / self.feature_std).astype(np.float32)

    def to_state(self) -> dict:
        """Tensors and plain values only (for ``torch.load(weights_only=True)``)."""
        import torch

        def tensor(a):
            return None if a is None else torch.from_numpy(np.asarray(a))

        return {
            "format": _MODEL_FORMAT,
            "params": self.params,
            "history": {k: [float(v) for v in vs] for k, vs in self.history.items()},
            "state_dict": {k: v.detach().cpu() for k, v in self.module.state_dict().items()},
            "feature_mean": None
            if self.feature_mean is None
            else torch.from_numpy(self.feature_mean),
            "feature_std": None
            if self.feature_std is None
            else torch.from_numpy(self.feature_std),
        }

    @classmethod
    def from_state(cls, state: Mapping, *, device=None) -> TrainedNet:
        """Rebuild a :class:`TrainedNet` from :meth:`to_state` (on ``device``, default auto)."""
        if not isinstance(state, Mapping) or "format" not in state:
            raise ValueError("'state' is not a TrainedNet state (see TrainedNet.to_state).")
        if state["format"] != _MODEL_FORMAT:
            raise ValueError(
                f"'state' is a TrainedNet state of format {state['format']!r}; this cracklib "
                f"reads {_MODEL_FORMAT!r} (the network's layers changed): train it again."
            )
        import torch

        params = dict(state["params"])
        device = _default_device() if device is None else torch.device(device)
        net = _new_net(
            params["n_channels"], params["n_features"], params["image_shape"], (0, 0), device
        )
        net.load_state_dict(state["state_dict"])
        net.eval()
        mean, std = state["feature_mean"], state["feature_std"]
        return cls(
            net,
            params,
            {k: list(v) for k, v in state["history"].items()},
            None if mean is None else mean.numpy(),
            None if std is None else std.numpy(),
        )


def _to_tensors(images, feats, device):
    import torch

    x = torch.from_numpy(images).to(device).contiguous(memory_format=torch.channels_last)
    f = None if feats is None else torch.from_numpy(feats).to(device)
    return x, f


def _batch(x, f, idx, device):
    import torch

    xb = x[idx].to(device, non_blocking=True).contiguous(memory_format=torch.channels_last)
    fb = None if f is None else f[idx].to(device, non_blocking=True)
    return xb, fb


def _run_epoch(net, opt, x, f, y, order, batch_size, device):
    """One pass over the training data in ``order``; returns (sum of losses, n correct)."""
    import torch
    import torch.nn.functional as F

    net.train()
    loss_sum, correct = 0.0, 0
    for lo in range(0, len(order), batch_size):
        idx = order[lo : lo + batch_size]
        xb, fb = _batch(x, f, idx, device)
        yb = y[idx].to(device)
        logits = net(xb, fb)
        loss = F.cross_entropy(logits, yb)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        with torch.no_grad():
            loss_sum += float(loss) * len(idx)
            correct += int((logits.argmax(1) == yb).sum())
    return loss_sum, correct


def _evaluate(net, x, f, y, device, batch_size=64):
    import torch
    import torch.nn.functional as F

    net.eval()
    loss_sum, correct = 0.0, 0
    with torch.inference_mode():
        for lo in range(0, len(y), batch_size):
            sl = slice(lo, lo + batch_size)
            xb, fb = _batch(x, f, sl, device)
            yb = y[sl].to(device)
            logits = net(xb, fb)
            loss_sum += float(F.cross_entropy(logits, yb, reduction="sum"))
            correct += int((logits.argmax(1) == yb).sum())
    return loss_sum / len(y), correct / len(y)


def _check_val(val, with_features, n_channels_shape):
    if val is None:
        return None
    if not isinstance(val, tuple | list) or len(val) != (3 if with_features else 2):
        want = "(images_val, y_val, features_val)" if with_features else "(images_val, y_val)"
        got = f"{len(val)} items" if isinstance(val, tuple | list) else type(val).__name__
        raise ValueError(f"'val' must be None or {want}, got {got}.")
    images = stack_images(val[0])
    if images.shape[1:] != n_channels_shape:
        want = ", ".join(map(str, n_channels_shape))
        raise ValueError(f"'val' images must be (N, {want}), got {images.shape}.")
    y = encode_labels(val[1])
    if len(y) != len(images):
        raise ValueError(f"'val' must have one label per image ({len(images)}), got {len(y)}.")
    feats = _check_matrix("features_val", val[2], len(images)) if with_features else None
    return images, y, feats


def fit_cnn(
    images,
    y,
    *,
    features=None,
    epochs: int = 50,
    batch_size: int = 16,
    lr: float = 1e-3,
    seed: int,
    val=None,
    progress: bool = False,
    device=None,
    n_threads: int = TRAIN_THREADS,
) -> TrainedNet:
    """Train the paper's CNN, or its M-CNN when ``features`` are given.

    Parameters
    ----------
    images : (N, C, H, W) or (N, n_ch, 2, H, W) array_like of float
        The CWT and spectrogram images (:func:`cracklib.tactile.cnn_images_many`),
        0-1; ``C = 2 x`` the number of sensors; the paper: 150 x 150 px.
    y : (N,) array_like
        Labels (:func:`encode_labels`: crack = 1).
    features : (N, F) array_like of float, optional
        The RF's FFT + DWT feature rows: trains the M-CNN. They are
        standardised with this training set's mean and std (kept in the
        result and applied again by :meth:`TrainedNet.predict_proba`).
    epochs : int
        Passes over the data (paper: 50).
    batch_size : int
        Samples per Adam step (not given by the paper).
    lr : float
        Adam's learning rate (Keras' default, 1e-3; ``eps=1e-7`` as Keras).
    seed : int
        Seeds the weight initialisation, the shuffling and every dropout
        mask, from generators this call owns (torch's global generator is
        left as it was). On CPU the same seed gives the same numbers.
    val : tuple, optional
        ``(images_val, y_val)``, with ``features_val`` third for the M-CNN:
        scored after every epoch into ``history`` (never used to train).
    progress : bool
        Show a progress bar over the epochs.
    device : str or torch.device, optional
        Default CUDA when available, else CPU.
    n_threads : int
        torch threads of the training on CPU (default :data:`TRAIN_THREADS`, one),
        restored afterwards. The result depends on it to the last bit; more threads
        train one network faster, but several one-thread trainings at once use the
        cores better (``benchmarks/bench_models.py``).

    Returns
    -------
    TrainedNet

    References
    ----------
    Palermo et al., sections "Convolutional Neural Network" and "Multi
    Modal-Convolution Neural Network", figure "fig:architecture": a
    150x150x2 input; three blocks of Conv 3x3 (16, 32, 64 filters), ReLU,
    batch normalisation, dropout 0.5, max pooling 2x2; a two-neuron softmax;
    categorical cross-entropy; Adam; 50 epochs. The M-CNN adds two hidden
    layers on the Fourier and discrete-wavelet values, concatenated with
    the image branch.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> X = rng.random((8, 2, 16, 16), dtype=np.float32); y = [0, 1] * 4
    >>> net = fit_cnn(X, y, epochs=1, batch_size=4, seed=0, device="cpu")
    >>> net.predict_proba(X).shape, len(net.history["loss"])
    ((8,), 1)
    """
    import torch

    images = stack_images(images)
    y = encode_labels(y)
    if len(y) != len(images):
        raise ValueError(f"'y' must have one label per image ({len(images)}), got {len(y)}.")
    feats = None if features is None else _check_matrix("features", features, len(images))
    epochs = check_int("epochs", epochs, low=1)
    batch_size = check_int("batch_size", batch_size, low=1)
    lr = check_positive("lr", lr)
    seed = _check_seed(seed)
    n_threads = check_int("n_threads", n_threads, low=1)
    val = _check_val(val, feats is not None, images.shape[1:])
    device = _default_device() if device is None else torch.device(device)
    params = {
        "model": "mcnn" if feats is not None else "cnn",
        "n_channels": int(images.shape[1]),
        "image_shape": [int(images.shape[2]), int(images.shape[3])],
        "n_features": 0 if feats is None else int(feats.shape[1]),
        "epochs": epochs,
        "batch_size": batch_size,
        "lr": lr,
        "seed": seed,
        "n_train": int(len(images)),
        "n_threads": n_threads if device.type == "cpu" else None,
    }
    return _fit_cnn(images, y, feats, val, params, device, progress)


def _fit_cnn(images, y, feats, val, params, device, progress):
    keep_freed_memory()
    with flush_denormals(), torch_threads(params["n_threads"]):
        return _fit_cnn_loop(images, y, feats, val, params, device, progress)


def _fit_cnn_loop(images, y, feats, val, params, device, progress):
    import torch

    from cracklib.progress import progress_bar as tqdm

    mean = std = None
    if feats is not None:
        mean, std = _standardiser(feats)
        feats = ((feats - mean) / std).astype(np.float32)
    seeds = np.random.SeedSequence(params["seed"]).generate_state(3)
    net = _new_net(
        params["n_channels"], params["n_features"], params["image_shape"], seeds[:2], device
    )
    opt = torch.optim.Adam(net.parameters(), lr=params["lr"], eps=1e-7)
    shuffle = torch.Generator().manual_seed(int(seeds[2]))
    x, f = _to_tensors(images, feats, torch.device("cpu"))
    yt = torch.from_numpy(y)
    if val is not None:
        v_feats = None if val[2] is None else ((val[2] - mean) / std).astype(np.float32)
        vx, vf = _to_tensors(val[0], v_feats, torch.device("cpu"))
        vy = torch.from_numpy(val[1])
    history = {"loss": [], "accuracy": [], "val_loss": [], "val_accuracy": []}
    for _ in tqdm(range(params["epochs"]), desc=params["model"], disable=not progress):
        order = torch.randperm(len(y), generator=shuffle)
        loss_sum, correct = _run_epoch(net, opt, x, f, yt, order, params["batch_size"], device)
        history["loss"].append(loss_sum / len(y))
        history["accuracy"].append(correct / len(y))
        if val is not None:
            vl, va = _evaluate(net, vx, vf, vy, device)
            history["val_loss"].append(vl)
            history["val_accuracy"].append(va)
    net.eval()
    return TrainedNet(net, params, history, mean, std)
