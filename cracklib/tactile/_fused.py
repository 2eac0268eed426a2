"""The CNN block's element-wise layers in two passes: ReLU -> batch norm -> dropout -> max pool.

The paper's block is Conv 3x3 -> ReLU -> BatchNorm -> Dropout(0.5) -> MaxPool 2x2. In
training, torch runs the four layers after the convolution as separate kernels: each
reads and writes the whole feature map (16 x 150 x 150 floats per image in the first
block), about twenty passes over it per step, forward and backward. On a CPU that traffic,
not the arithmetic, took most of a training step. Here the four layers are one
``torch.autograd.Function`` on channels-last maps (rows of channels), with numba kernels
that read the convolution's output twice forward (the batch statistics, then normalise,
drop and pool in one pass) and once backward (the dense gradient), besides a pass over the
pooled winners for the batch-norm sums.

What is computed is the same model as the layers one after another, to float rounding:

- ReLU, then batch statistics over (N, H, W) of the ReLU output (biased variance for
  the normalisation, the unbiased one for the running estimate, as torch does);
- dropout with p = 0.5 and inverted scaling, element ``e`` (its memory offset in the
  channels-last map) kept where bit ``e % 64`` of random word ``e // 64`` is set: the mask
  of :func:`cracklib.tactile.bit_dropout` for the same words (unpacked to one byte per
  element for the forward pass);
- max pooling 2 x 2 with stride 2 (floor mode: an odd last row or column is not pooled,
  but counts in the batch statistics), the first maximum of each window winning.

The kernels are serial (one thread): the trainings run one per core
(:data:`cracklib.tactile.TRAIN_THREADS`), and a serial sum is the same sum on every machine.
Sums are accumulated in float64. ``tests/test_models.py`` checks values and gradients against
torch's own layers.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["relu_moments", "norm_drop_pool", "pooled_sums", "block_grad"]

_JIT = {"cache": True, "nogil": True, "error_model": "numpy", "boundscheck": False}


@numba.njit(**_JIT)
def relu_moments(x):  # pragma: no cover - compiled
    """Per channel: sum and sum of squares of ``max(x, 0)`` over the rows of ``x`` (M, C)."""
    m, c = x.shape
    s = np.zeros(c, np.float64)
    ss = np.zeros(c, np.float64)
    for i in range(m):
        for k in range(c):
            v = max(x[i, k], np.float32(0.0))
            s[k] += v
            ss[k] += np.float64(v) * v
    return s, ss


# The kernels below take the maps flat (channels-last order) with their shape (n, h, w, c).
# Each 2 x 2 window is four runs of c contiguous floats: sliced as such, with every load
# unconditional and selects instead of branches, the loops over the channels vectorise.
# The forward pass keeps, per pooled element, its winner's position and dropout bit
# (``arg = d + 4 * kept``) and its ReLU value: the backward pass reads neither the mask nor
# the losing elements.


@numba.njit(**_JIT)
def norm_drop_pool(x, shape, scale, shift, keep, out, arg, win):  # pragma: no cover
    """Forward: ``out = maxpool(dropout(relu(x) * scale + shift))``, and its winners.

    ``x`` the flat (n, h, w, c) float32 map; ``scale``, ``shift`` (c,) float32; ``keep``
    the dropout's mask (uint8, 1: kept and doubled, 0: dropped), flat like ``x``.
    Written, flat (n, h // 2, w // 2, c): ``out`` (float32), ``arg`` (uint8: the
    winner's place in its window, 0-3, plus 4 where the dropout kept it) and ``win``
    (float32: the winner's ReLU value).
    """
    n, h, w, c = shape
    ho, wo = h // 2, w // 2
    zero = np.float32(0.0)
    two = np.float32(2.0)
    for a in range(n):
        for i in range(ho):
            for j in range(wo):
                o = ((a * ho + i) * wo + j) * c
                p0 = ((a * h + 2 * i) * w + 2 * j) * c
                p1, p2 = p0 + c, p0 + w * c
                p3 = p2 + c
                x0, x1, x2, x3 = x[p0 : p0 + c], x[p1 : p1 + c], x[p2 : p2 + c], x[p3 : p3 + c]
                m0, m1 = keep[p0 : p0 + c], keep[p1 : p1 + c]
                m2, m3 = keep[p2 : p2 + c], keep[p3 : p3 + c]
                oo, aa, ww = out[o : o + c], arg[o : o + c], win[o : o + c]
                for k in range(c):
                    r0, r1 = max(x0[k], zero), max(x1[k], zero)
                    r2, r3 = max(x2[k], zero), max(x3[k], zero)
                    k0, k1, k2, k3 = m0[k] != 0, m1[k] != 0, m2[k] != 0, m3[k] != 0
                    z0 = r0 * scale[k] + shift[k]
                    z1 = r1 * scale[k] + shift[k]
                    z2 = r2 * scale[k] + shift[k]
                    z3 = r3 * scale[k] + shift[k]
                    # a dropped element is 0 * z (-0.0 where z < 0), as a 0/2 mask gives
                    z0 = z0 * two if k0 else zero * z0
                    z1 = z1 * two if k1 else zero * z1
                    z2 = z2 * two if k2 else zero * z2
                    z3 = z3 * two if k3 else zero * z3
                    best, d, v = z0, np.uint8(4) if k0 else np.uint8(0), r0
                    if z1 > best:
                        best, d, v = z1, np.uint8(5) if k1 else np.uint8(1), r1
                    if z2 > best:
                        best, d, v = z2, np.uint8(6) if k2 else np.uint8(2), r2
                    if z3 > best:
                        best, d, v = z3, np.uint8(7) if k3 else np.uint8(3), r3
                    oo[k] = best
                    aa[k] = d
                    ww[k] = v


@numba.njit(**_JIT)
def pooled_sums(arg, win, gout):  # pragma: no cover - compiled
    """Backward, first pass: per channel, the sums of dY and of dY * relu(x) at the winners.

    dY, the gradient at the batch norm's output, is non-zero only at each window's winner
    where the dropout kept it: twice ``gout`` there. ``arg``, ``win``, ``gout``: the
    pooled maps as (M / 4, c) arrays. Returns two (c,) float64 arrays.
    """
    m, c = arg.shape
    gsum = np.zeros(c, np.float64)
    gv = np.zeros(c, np.float64)
    for i in range(m):
        for k in range(c):
            g = 2.0 * np.float64(gout[i, k]) if arg[i, k] >= 4 else 0.0
            gsum[k] += g
            gv[k] += g * win[i, k]
    return gsum, gv


@numba.njit(**_JIT)
def block_grad(x, shape, arg, gout, ga, gb, gc, dx):  # pragma: no cover - compiled
    """Backward, second pass: ``dx = [x > 0] (ga dY + gb x + gc)``, every element.

    ``ga``, ``gb``, ``gc`` (c,) float32: the batch norm's backward folded into one
    multiply-add per element (``FusedBlockFn`` in :mod:`cracklib.tactile.models`);
    ``dx`` the flat (n, h, w, c) float32 map, written (an odd last row or column, outside
    every window, gets dY = 0).
    """
    n, h, w, c = shape
    ho, wo = h // 2, w // 2
    zero = np.float32(0.0)
    two = np.float32(2.0)
    for a in range(n):
        for i in range(ho):
            for j in range(wo):
                o = ((a * ho + i) * wo + j) * c
                p0 = ((a * h + 2 * i) * w + 2 * j) * c
                go, aa = gout[o : o + c], arg[o : o + c]
                for d in range(4):
                    p = p0 + (d // 2) * w * c + (d % 2) * c
                    xs, out = x[p : p + c], dx[p : p + c]
                    kept_here = np.uint8(d + 4)
                    for k in range(c):
                        v = xs[k]
                        dy = go[k] * two if aa[k] == kept_here else zero
                        r = ga[k] * dy + gb[k] * v + gc[k]
                        out[k] = r if v > zero else zero
        for r in range(h):  # an odd last row / column
            for q in range(w):
                if r < 2 * ho and q < 2 * wo:
                    continue
                p = ((a * h + r) * w + q) * c
                for k in range(c):
                    v = x[p + k]
                    dx[p + k] = gb[k] * v + gc[k] if v > zero else zero
