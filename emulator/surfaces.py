"""Crack surfaces: procedural crack geometry and its rendering.

A crack is a set of branches, each a polyline in tile coordinates (metres,
origin at the tile's top-left corner, x to the right, y down, as the camera
sees it) with a width. Shapes are generated procedurally from a seed, as the
paper's tiles were traced from real crack images: a trunk that wanders with
smoothly varying heading, and side branches that leave it at junctions.

This module is the first piece of the emulator's surfaces; the height maps
and the full tile set build on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CRACK_KINDS", "CrackBranchGeometry", "procedural_crack", "render_albedo"]

CRACK_KINDS = ("simple", "y", "complex")

#: Side length of the paper's tiles, in metres.
TILE_SIZE_M = 0.125


@dataclass(frozen=True)
class CrackBranchGeometry:
    """One branch of a crack's ground truth.

    Attributes
    ----------
    points_m : (N, 2) ndarray of float
        Polyline in tile coordinates, metres (x right, y down).
    width_m : float
        Crack width across the branch, metres.
    """

    points_m: np.ndarray
    width_m: float

    @property
    def length_m(self) -> float:
        """Euclidean polyline length, metres."""
        return float(np.sum(np.hypot(*np.diff(self.points_m, axis=0).T)))


def _walk(rng, start, heading, length_m, step_m, wander_rad):
    n = max(2, int(np.ceil(length_m / step_m)) + 1)
    turns = rng.normal(0.0, wander_rad, size=n - 1)
    # Smooth the turning so the crack bends gently rather than zigzags.
    kernel = np.ones(3) / 3.0
    turns = np.convolve(turns, kernel, mode="same")
    headings = heading + np.cumsum(turns)
    steps = np.stack([np.cos(headings), np.sin(headings)], axis=1) * (length_m / (n - 1))
    return np.vstack([start, start + np.cumsum(steps, axis=0)])


def _clip_inside(points, size_m, margin_m, *, anchored=False):
    """Keep the part of a polyline inside the tile's margin.

    An anchored polyline (an arm leaving a junction) keeps its start and is cut
    where it first leaves; a free one keeps its longest run inside.
    """
    lo, hi = margin_m, size_m - margin_m
    inside = np.all((points >= lo) & (points <= hi), axis=1)
    if anchored:
        stop = len(points) if inside.all() else max(int(np.argmin(inside)), 2)
        return np.clip(points[:stop], lo, hi)
    best, start = (0, 0), None
    for i, ok in enumerate(np.append(inside, False)):
        if ok and start is None:
            start = i
        elif not ok and start is not None:
            if i - start > best[1] - best[0]:
                best = (start, i)
            start = None
    if best[1] - best[0] < 2:
        return np.clip(points[:2], lo, hi)
    return points[best[0] : best[1]]


def procedural_crack(
    kind: str = "simple",
    *,
    rng=None,
    tile_size_m: float = TILE_SIZE_M,
    width_range_m: tuple[float, float] = (1.5e-3, 7e-3),
) -> tuple[CrackBranchGeometry, ...]:
    """Generate a crack's branches from a seed.

    Parameters
    ----------
    kind : {'simple', 'y', 'complex'}
        One branch; a Y (trunk split into two arms: three branches meeting at
        a junction); or a trunk with three to five side branches.
    rng : None, int or numpy.random.Generator
        Random source (same seed, same crack).
    tile_size_m : float
        Tile side, metres.
    width_range_m : (float, float)
        Range of branch widths, metres (the paper's tiles: 1.5-7 mm).

    Returns
    -------
    tuple of CrackBranchGeometry
        Branches; branches that meet share their junction point exactly.

    Examples
    --------
    >>> branches = procedural_crack("y", rng=0)
    >>> len(branches)
    3
    >>> bool(np.allclose(branches[0].points_m[-1], branches[1].points_m[0]))
    True
    """
    from cracklib._validation import check_option, check_positive, check_rng

    check_option("kind", kind, CRACK_KINDS)
    size = check_positive("tile_size_m", tile_size_m)
    lo, hi = (check_positive("width_range_m", w) for w in width_range_m)
    if lo > hi:
        raise ValueError(
            f"'width_range_m' must be (low, high) with low <= high, got {width_range_m}."
        )
    rng = check_rng(rng)
    margin = 0.08 * size
    step = size / 60.0
    heading = rng.uniform(0, 2 * np.pi)
    centre = np.full(2, size / 2) + rng.uniform(-0.1, 0.1, 2) * size
    width = lambda: float(rng.uniform(lo, hi))  # noqa: E731

    if kind == "simple":
        half = rng.uniform(0.3, 0.4) * size
        start = centre - half * np.array([np.cos(heading), np.sin(heading)])
        trunk = _clip_inside(_walk(rng, start, heading, 2 * half, step, 0.08), size, margin)
        return (CrackBranchGeometry(trunk, width()),)

    # Trunk from one side to a junction, then arms.
    reach = rng.uniform(0.25, 0.35) * size
    trunk = _walk(rng, centre, heading + np.pi, reach, step, 0.08)
    trunk = _clip_inside(trunk, size, margin, anchored=True)[::-1].copy()
    junction = trunk[-1]
    branches = [CrackBranchGeometry(trunk, width())]
    if kind == "y":
        spread = rng.uniform(0.35, 0.6)
        for sign in (-1.0, 1.0):
            arm_len = rng.uniform(0.25, 0.35) * size
            arm = _walk(rng, junction, heading + sign * spread, arm_len, step, 0.06)
            arm = _clip_inside(arm, size, margin, anchored=True)
            branches.append(CrackBranchGeometry(arm, width()))
        return tuple(branches)

    # complex: the trunk continues past the junction and side branches leave it.
    cont = _walk(rng, junction, heading, rng.uniform(0.25, 0.35) * size, step, 0.08)
    cont = _clip_inside(cont, size, margin, anchored=True)
    branches.append(CrackBranchGeometry(cont, width()))
    n_side = int(rng.integers(1, 4))
    for _ in range(n_side):
        host = branches[int(rng.integers(0, len(branches)))].points_m
        if len(host) < 6:
            continue
        at = host[int(rng.integers(2, len(host) - 2))]
        side = heading + rng.choice([-1.0, 1.0]) * rng.uniform(0.6, 1.3)
        arm = _walk(rng, at, side, rng.uniform(0.12, 0.25) * size, step, 0.06)
        branches.append(
            CrackBranchGeometry(_clip_inside(arm, size, margin, anchored=True), width())
        )
    return tuple(branches)


def render_albedo(
    branches,
    *,
    tile_size_m: float = TILE_SIZE_M,
    px_per_m: float = 2000.0,
    background: float = 0.85,
    crack: float = 0.12,
    texture: float = 0.02,
    rng=None,
) -> np.ndarray:
    """Render a crack's albedo (reflectance) map as the camera would see it.

    Parameters
    ----------
    branches : sequence of CrackBranchGeometry
        The crack.
    tile_size_m : float
        Tile side, metres.
    px_per_m : float
        Resolution, pixels per metre (2000 = 2 px/mm).
    background, crack : float
        Reflectance (0-1) of the tile and inside the groove (shadowed).
    texture : float
        Standard deviation of the print texture (0-1 reflectance units).
    rng : None, int or numpy.random.Generator
        Random source for the texture.

    Returns
    -------
    albedo : (M, M) ndarray of float
        Reflectance in [0, 1], anti-aliased at the crack's edges.

    Examples
    --------
    >>> img = render_albedo(procedural_crack("simple", rng=1), rng=1)
    >>> img.shape, bool(img.min() < 0.3 < 0.8 < img.max())
    ((250, 250), True)
    """
    import cv2

    from cracklib._validation import check_positive, check_rng

    size = check_positive("tile_size_m", tile_size_m)
    res = check_positive("px_per_m", px_per_m)
    rng = check_rng(rng)
    n = int(round(size * res))
    ss = 4  # supersampling for anti-aliased, sub-pixel widths
    canvas = np.zeros((n * ss, n * ss), np.uint8)
    for b in branches:
        pts = np.round(b.points_m * res * ss).astype(np.int32).reshape(-1, 1, 2)
        thick = max(1, int(round(b.width_m * res * ss)))
        cv2.polylines(canvas, [pts], False, 255, thickness=thick, lineType=cv2.LINE_8)
    cover = cv2.resize(canvas, (n, n), interpolation=cv2.INTER_AREA).astype(float) / 255.0
    albedo = background + (crack - background) * cover
    if texture > 0:
        noise = cv2.GaussianBlur(rng.normal(0.0, 1.0, (n, n)), (0, 0), 1.0)
        albedo = albedo + texture * noise / (noise.std() + 1e-12)
    return np.clip(albedo, 0.0, 1.0)
