"""Random camera scenes with ground-truth crack boxes, to train and test a detector.

A scene is one render of the overhead camera (:class:`emulator.camera.Camera`,
looking straight down at a fixed point of the table) over one surface placed
and rotated at random, under a random light. The surface is one of:

``'board'``
    A larger printed board (0.18-0.30 m x 0.14-0.22 m, about what the
    camera sees) holding one to three procedural cracks at random places and
    orientations, each of a random look: a groove (``'crack'``), paint only
    (``'painted'``), or a groove partly hidden by screws or a textile strip
    (``'occluded_screws'``, ``'occluded_textile'``).
``'procedural_tile'``
    A fresh 125 mm tile with one procedural crack of a random look.
``'tile_set'``
    One of the paper's tiles (:func:`emulator.tiles.build_tile`, setup
    ``'panda'``): cracks, bumpy, flat, painted and occluded variants.
``'blank'``
    A flat or bumpy tile: nothing to detect (no box).

Every crack that the camera sees gets a box, painted ones included (the camera
cannot tell paint from a groove; touch rejects it later). A box is the
axis-aligned extent, in image pixels, of the crack's visible polylines widened
by half their width, projected with :meth:`Camera.world_to_pixel`; boxes use
the image convention of :mod:`cracklib.vision`: ``(x, y) = (col, row)``, the
centre of pixel ``image[r, c]`` at ``(c, r)``, so an image spans
``[-0.5, W - 0.5] x [-0.5, H - 0.5]``.

Each scene builds its own :class:`emulator.world.World` (without the robot and
with a coarse heightfield: about 0.02 s) and renders it once (about 0.13 s at
640 x 480); nothing is cached here.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from emulator.camera import Camera, CameraSpec, Lighting
from emulator.surfaces import (
    BRANCH_KIND_OF_LOOK,
    CRACK_KINDS,
    CrackBranchGeometry,
    Surface,
    TilePose,
    crack_surface,
    procedural_crack,
)

__all__ = [
    "CRACK_LOOKS",
    "DEFAULT_KIND_WEIGHTS",
    "SCENE_KINDS",
    "Scene",
    "crack_box_px",
    "random_scene",
    "scene_dataset",
]

#: What a scene's surface is (see the module docstring).
SCENE_KINDS = ("board", "procedural_tile", "tile_set", "blank")
#: Default probability of each scene kind (normalised when drawn).
DEFAULT_KIND_WEIGHTS = {"board": 0.4, "procedural_tile": 0.3, "tile_set": 0.2, "blank": 0.1}
#: How a crack looks to the camera: groove, paint, groove under screws / textile.
CRACK_LOOKS = ("crack", "painted", "occluded_screws", "occluded_textile")
#: Probability of each look for a procedural crack.
_LOOK_WEIGHTS = (0.6, 0.16, 0.12, 0.12)
#: Map resolution of the scenes' surfaces, pixels per metre (0.5 mm per pixel).
PX_PER_M = 2000.0
#: A crack gets a box when at least this much of its polylines is in view, m.
MIN_VISIBLE_M = 0.01
#: World (x, y) the camera looks straight down at, m (the World's default tile centre).
LOOK_AT_M = (0.5, 0.0)
#: Tile thickness, m (the camera looks at the tiles' top face).
_THICKNESS_M = 0.005
#: Heightfield grid of the scenes' worlds, m (nothing touches them: coarse is enough).
_HEIGHTFIELD_STEP_M = 4e-3
_PRINT_ALBEDO = 0.85
_GROOVE_DEPTH_M = 0.003


@dataclass(frozen=True, eq=False)
class Scene:
    """One camera render with the ground truth of every visible crack.

    Attributes
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB render of the overhead camera.
    boxes_px : (K, 4) ndarray of float
        ``(x0, y0, x1, y1)`` box of each visible crack, pixels (image
        convention of the module docstring); ``(0, 4)`` when nothing is in view.
    labels : tuple of str
        Look of each boxed crack, one of :data:`CRACK_LOOKS` (a detector
        treats them all as one class "crack").
    cracks : tuple of tuple of CrackBranchGeometry
        Branches of each boxed crack, in the surface's (u, v) frame, m.
    kind : str
        Scene kind, one of :data:`SCENE_KINDS`.
    surface : Surface
        What the camera looked at (its ``cracks`` hold every crack, in view or not).
    tile_pose : TilePose
        Where the surface lay.
    lighting : Lighting
        The render's lighting.
    camera : Camera
        The camera, for projection only (no PyBullet client).
    seed : int or None
        The seed that regenerates this scene (``random_scene(rng=seed)``),
        when it was made from one.
    """

    image: np.ndarray
    boxes_px: np.ndarray
    labels: tuple
    cracks: tuple
    kind: str
    surface: Surface
    tile_pose: TilePose
    lighting: Lighting
    camera: Camera
    seed: int | None = None

    @property
    def n_boxes(self) -> int:
        """Number of ground-truth boxes."""
        return len(self.boxes_px)

    def __repr__(self) -> str:
        h, w = self.image.shape[:2]
        return (
            f"Scene(kind={self.kind!r}, surface={self.surface.surface_id!r}, "
            f"image={w}x{h}, boxes={self.n_boxes}, labels={self.labels})"
        )


def _check_weights(kind_weights) -> np.ndarray:
    if kind_weights is None:
        kind_weights = DEFAULT_KIND_WEIGHTS
    if not isinstance(kind_weights, Mapping):
        raise TypeError(
            f"'kind_weights' must be a mapping of scene kind to weight, "
            f"got {type(kind_weights).__name__}."
        )
    from cracklib.check import check_option, check_positive

    for k, v in kind_weights.items():
        check_option("kind_weights", k, SCENE_KINDS)
        check_positive(f"kind_weights[{k!r}]", v, allow_zero=True)
    weights = np.array([float(kind_weights.get(k, 0.0)) for k in SCENE_KINDS])
    if weights.sum() <= 0:
        raise ValueError(f"'kind_weights' must have a positive weight, got {dict(kind_weights)}.")
    return weights / weights.sum()


def _random_lighting(rng) -> Lighting:
    """A light up to ~45 deg off vertical, 0.7-1.25 times the nominal intensity."""
    tilt = rng.uniform(0.0, 0.8)
    azimuth = rng.uniform(0.0, 2 * np.pi)
    direction = (
        float(np.sin(tilt) * np.cos(azimuth)),
        float(np.sin(tilt) * np.sin(azimuth)),
        float(np.cos(tilt)),
    )
    return Lighting(direction=direction, intensity=float(rng.uniform(0.7, 1.25)))


def _texture(shape, rng, *, amplitude: float = 0.01) -> np.ndarray:
    import cv2

    noise = cv2.GaussianBlur(rng.normal(0.0, 1.0, shape), (0, 0), 1.5)
    return amplitude * noise / (noise.std() + 1e-12)


def _place_crack(branches, *, angle_rad: float, offset_m) -> tuple:
    """Rotate a 125 mm tile's crack about the tile's centre, then shift it, m."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    rot = np.array([[c, -s], [s, c]])
    centre = np.full(2, 0.125 / 2)
    return tuple(
        CrackBranchGeometry((b.points_m - centre) @ rot.T + np.asarray(offset_m), b.width_m)
        for b in branches
    )


def _extent_m(branches, pad_m: float) -> np.ndarray:
    """((u_min, v_min), (u_max, v_max)) of a crack, widened by half widths and a pad, m."""
    lo = np.min([b.points_m.min(axis=0) - b.width_m / 2 for b in branches], axis=0) - pad_m
    hi = np.max([b.points_m.max(axis=0) + b.width_m / 2 for b in branches], axis=0) + pad_m
    return np.array([lo, hi])


def _board(rng, px_per_m: float) -> tuple[Surface, list]:
    """A board with 1-3 cracks of random looks that do not overlap."""
    size = (float(rng.uniform(0.18, 0.30)), float(rng.uniform(0.14, 0.22)))
    shape = (int(round(size[1] * px_per_m)), int(round(size[0] * px_per_m)))
    height = np.zeros(shape)
    albedo = _PRINT_ALBEDO + _texture(shape, rng)
    cover = np.zeros(shape)
    margin = 0.005
    placed, extents = [], []
    for _ in range(int(rng.integers(1, 4))):
        shape_kind = str(rng.choice(CRACK_KINDS))
        look = str(rng.choice(CRACK_LOOKS, p=_LOOK_WEIGHTS))
        base = procedural_crack(shape_kind, rng=rng)
        for _attempt in range(20):
            moved = _place_crack(base, angle_rad=rng.uniform(0, 2 * np.pi), offset_m=(0.0, 0.0))
            ext = _extent_m(moved, margin)
            room = np.array(size) - (ext[1] - ext[0])
            if np.any(room < 0):
                break  # larger than the board
            shift = rng.uniform(0.0, 1.0, 2) * room - ext[0]
            ext = ext + shift
            if all(np.any(ext[1] < e[0]) or np.any(e[1] < ext[0]) for e in extents):
                moved = _place_crack(moved, angle_rad=0.0, offset_m=shift + 0.125 / 2)
                extents.append(ext)
                placed.append((moved, look))
                break
    for branches, look in placed:
        _paste_crack(height, albedo, cover, branches, look, px_per_m=px_per_m, rng=rng)
    looks = {look for _, look in placed}
    kind = "crack" if looks - {"painted"} else ("painted" if looks else "flat")
    surface = Surface(
        surface_id="board",
        kind=kind,
        height_m=height,
        albedo=np.clip(albedo, 0.0, 1.0),
        px_per_m=px_per_m,
        cover_m=cover,
        cracks=tuple(
            replace(b, kind=BRANCH_KIND_OF_LOOK[look])
            for branches, look in placed
            for b in branches
        ),
        depth_m=_GROOVE_DEPTH_M if kind == "crack" else 0.0,
    )
    return surface, placed


def _paste_crack(height, albedo, cover, branches, look, *, px_per_m, rng) -> None:
    """Cut (or paint, or occlude) one crack into a board's maps, in place.

    The crack is built by :func:`crack_surface` on a patch around it (cheaper
    than the whole board) and pasted at the patch's pixel offset.
    """
    ext = _extent_m(branches, 0.004)
    lo = np.maximum(np.floor(ext[0] * px_per_m).astype(int), 0)
    hi = np.minimum(np.ceil(ext[1] * px_per_m).astype(int), [height.shape[1], height.shape[0]])
    origin = lo / px_per_m
    local = tuple(CrackBranchGeometry(b.points_m - origin, b.width_m) for b in branches)
    patch = crack_surface(
        local,
        surface_id="patch",
        kind=look,
        depth_m=_GROOVE_DEPTH_M,
        tile_size_m=((hi[0] - lo[0]) / px_per_m, (hi[1] - lo[1]) / px_per_m),
        px_per_m=px_per_m,
        base_albedo=_PRINT_ALBEDO,
        texture=0.0,
        rng=rng,
    )
    region = (slice(lo[1], hi[1]), slice(lo[0], hi[0]))
    h = height[region]
    height[region] = np.where(
        patch.height_m > 0, np.maximum(h, patch.height_m), np.minimum(h, patch.height_m)
    )
    albedo[region] += patch.albedo - _PRINT_ALBEDO
    cover[region] = np.maximum(cover[region], patch.cover_m)


def _blank(rng, px_per_m: float) -> Surface:
    """A fresh flat tile or board (random texture), or one of the paper's flat / bumpy tiles."""
    from emulator.tiles import build_tile

    choice = int(rng.integers(0, 3))
    if choice == 0:
        return build_tile(
            str(rng.choice(["flat", "bumpy-1", "bumpy-2", "bumpy-3"])), px_per_m=px_per_m
        )
    size = (
        (0.125, 0.125)
        if choice == 1
        else (float(rng.uniform(0.18, 0.3)), float(rng.uniform(0.14, 0.22)))
    )
    shape = (int(round(size[1] * px_per_m)), int(round(size[0] * px_per_m)))
    return Surface(
        surface_id="blank",
        kind="flat",
        height_m=np.zeros(shape),
        albedo=np.clip(_PRINT_ALBEDO + _texture(shape, rng), 0.0, 1.0),
        px_per_m=px_per_m,
        cover_m=np.zeros(shape),
    )


def _surface(kind: str, rng, px_per_m: float) -> tuple[Surface, list]:
    """The scene's surface and its cracks as ``[(branches, look), ...]``."""
    if kind == "board":
        return _board(rng, px_per_m)
    if kind == "procedural_tile":
        look = str(rng.choice(CRACK_LOOKS, p=_LOOK_WEIGHTS))
        branches = procedural_crack(str(rng.choice(CRACK_KINDS)), rng=rng)
        surface = crack_surface(
            branches,
            surface_id=f"procedural-{look}",
            kind=look,
            depth_m=_GROOVE_DEPTH_M,
            px_per_m=px_per_m,
            base_albedo=_PRINT_ALBEDO,
            rng=rng,
        )
        return surface, [(branches, look)]
    if kind == "tile_set":
        from emulator.tiles import build_tile, tile_ids

        surface = build_tile(str(rng.choice(tile_ids("panda"))), px_per_m=px_per_m)
        return surface, [(surface.cracks, surface.kind)] if surface.cracks else []
    return _blank(rng, px_per_m), []


def _densify(points_m: np.ndarray, step_m: float) -> np.ndarray:
    """Points along a polyline at most ``step_m`` apart (the vertices included)."""
    out = [points_m[:1]]
    for a, b in zip(points_m[:-1], points_m[1:], strict=True):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / step_m)))
        t = np.arange(1, n + 1)[:, None] / n
        out.append(a + t * (b - a))
    return np.vstack(out)


def crack_box_px(branches, *, tile_pose: TilePose, camera: Camera, min_visible_m=MIN_VISIBLE_M):
    """The image box of a crack's visible part, or ``None`` when too little is in view.

    Parameters
    ----------
    branches : sequence of CrackBranchGeometry
        The crack, in the surface's (u, v) frame, m.
    tile_pose : TilePose
        Where the surface lies.
    camera : Camera
        The camera that sees it.
    min_visible_m : float
        Least polyline length in view for a box, m.

    Returns
    -------
    (4,) ndarray of float or None
        ``(x0, y0, x1, y1)``, pixels, clipped to the image.

    Examples
    --------
    A straight crack 50 mm long and 4 mm wide across the middle of a tile
    under the camera: about 128 x 10 px.

    >>> cam = Camera(look_at_m=(0.5, 0.0, 0.005))
    >>> pose = TilePose(centre_m=(0.5, 0.0), top_z_m=0.005)
    >>> crack = [CrackBranchGeometry(np.array([[0.0375, 0.0625], [0.0875, 0.0625]]), 0.004)]
    >>> crack_box_px(crack, tile_pose=pose, camera=cam).round(1).tolist()
    [250.2, 234.4, 388.8, 244.6]
    """
    w, h = camera.spec.width_px, camera.spec.height_px
    half = camera.px_per_m * 0.5
    step = 5e-4
    lo, hi, seen_m = [], [], 0.0
    for b in branches:
        dense = _densify(np.asarray(b.points_m, float), step)
        px = camera.world_to_pixel(tile_pose.tile_to_world(dense))
        inside = np.all((px >= -0.5) & (px <= [w - 0.5, h - 0.5]), axis=1)
        if not inside.any():
            continue
        seen_m += step * max(int(inside.sum()) - 1, 0)
        hw = half * b.width_m
        lo.append(px[inside].min(axis=0) - hw)
        hi.append(px[inside].max(axis=0) + hw)
    if seen_m < min_visible_m:
        return None
    box = np.concatenate([np.min(lo, axis=0), np.max(hi, axis=0)])
    return np.clip(box, -0.5, [w - 0.5, h - 0.5, w - 0.5, h - 0.5])


def random_scene(
    *,
    rng,
    kind_weights: Mapping | None = None,
    lighting: bool = True,
    camera: CameraSpec | None = None,
    px_per_m: float = PX_PER_M,
) -> Scene:
    """Render one random scene and the boxes of its visible cracks.

    Parameters
    ----------
    rng : int or numpy.random.Generator
        Random source (same seed, same scene: image and boxes).
    kind_weights : mapping of str to float, optional
        Relative probability of each scene kind of :data:`SCENE_KINDS`
        (missing kinds get 0); default :data:`DEFAULT_KIND_WEIGHTS`.
    lighting : bool
        Vary the lighting (direction up to ~45 deg off vertical, intensity
        0.7-1.25); ``False`` renders under the camera's default light.
    camera : CameraSpec, optional
        The camera (default: :class:`CameraSpec`, 640 x 480); it looks straight
        down at :data:`LOOK_AT_M` on the tiles' top face.
    px_per_m : float
        Resolution of the surface maps, pixels per metre.

    Returns
    -------
    Scene

    Examples
    --------
    >>> from emulator.camera import CameraSpec
    >>> small = CameraSpec(width_px=160, height_px=120)
    >>> s = random_scene(rng=1, kind_weights={"procedural_tile": 1}, camera=small)
    >>> s.image.shape, s.boxes_px.shape, s.labels
    ((120, 160, 3), (1, 4), ('occluded_textile',))
    >>> random_scene(rng=0, kind_weights={"blank": 1}, camera=small).n_boxes
    0
    """
    from cracklib.check import check_positive, check_rng

    if isinstance(rng, bool) or rng is None:
        raise TypeError(
            f"'rng' must be an int seed or a numpy Generator, got {type(rng).__name__}."
        )
    seed = int(rng) if isinstance(rng, int | np.integer) else None
    rng = check_rng(rng)
    weights = _check_weights(kind_weights)
    if not isinstance(lighting, bool | np.bool_):
        raise TypeError(f"'lighting' must be a bool, got {type(lighting).__name__}.")
    spec = CameraSpec() if camera is None else camera
    if not isinstance(spec, CameraSpec):
        raise TypeError(f"'camera' must be a CameraSpec, got {type(spec).__name__}.")
    check_positive("px_per_m", px_per_m)
    return _random_scene(rng, weights, bool(lighting), spec, float(px_per_m), seed)


def _random_scene(rng, weights, vary_light, spec, px_per_m, seed) -> Scene:
    from emulator.world import SceneSpec, World

    kind = SCENE_KINDS[int(rng.choice(len(SCENE_KINDS), p=weights))]
    surface, cracks = _surface(kind, rng, px_per_m)
    if surface.relief is None:  # the print's micro-relief, from a child stream (draws nothing)
        from dataclasses import replace

        from emulator.tiles import tile_relief

        child = int(rng.spawn(1)[0].integers(0, 2**63 - 1))
        surface = replace(surface, relief=tile_relief(child))
    shift = 0.04 if kind in ("board", "blank") and surface.size_m[0] > 0.13 else 0.05
    pose = TilePose(
        centre_m=(
            LOOK_AT_M[0] + float(rng.uniform(-shift, shift)),
            LOOK_AT_M[1] + float(rng.uniform(-0.75 * shift, 0.75 * shift)),
        ),
        yaw_rad=float(rng.uniform(0.0, 2 * np.pi)),
        top_z_m=_THICKNESS_M,
        size_m=surface.size_m,
    )
    light = _random_lighting(rng) if vary_light else spec.lighting
    look_at = (*LOOK_AT_M, _THICKNESS_M)
    with World(
        surface,
        tile_pose=pose,
        camera=spec,
        with_robot=False,
        scene=SceneSpec(heightfield_step_m=_HEIGHTFIELD_STEP_M),
    ) as world:
        image = Camera(spec, look_at_m=look_at, client=world.client).render(lighting=light)
    camera = Camera(spec, look_at_m=look_at)
    boxes, labels, kept = [], [], []
    for branches, look in cracks:
        box = crack_box_px(branches, tile_pose=pose, camera=camera)
        if box is not None:
            boxes.append(box)
            labels.append(look)
            kept.append(tuple(branches))
    return Scene(
        image=image,
        boxes_px=np.array(boxes, float).reshape(-1, 4),
        labels=tuple(labels),
        cracks=tuple(kept),
        kind=kind,
        surface=surface,
        tile_pose=pose,
        lighting=light,
        camera=camera,
        seed=seed,
    )


def scene_dataset(
    n: int,
    *,
    rng,
    kind_weights: Mapping | None = None,
    lighting: bool = True,
    camera: CameraSpec | None = None,
    n_jobs: int | None = None,
) -> list[Scene]:
    """Render ``n`` random scenes (:func:`random_scene`), each from its own seed.

    Parameters
    ----------
    n : int
        Number of scenes (>= 0).
    rng : int or numpy.random.Generator
        Random source of the scenes' seeds (same seed, same data set).
    kind_weights, lighting, camera
        As for :func:`random_scene`.
    n_jobs : int, optional
        Processes rendering side by side (joblib's convention: ``None`` or 1
        one at a time, -1 every core). The same scenes for any value: each
        one renders from its own seed in its own world.

    Returns
    -------
    list of Scene
        Scene ``i`` is ``random_scene(rng=scenes[i].seed, ...)``.

    Examples
    --------
    >>> from emulator.camera import CameraSpec
    >>> scenes = scene_dataset(2, rng=0, camera=CameraSpec(width_px=64, height_px=48))
    >>> len(scenes), scenes[0].image.shape
    (2, (48, 64, 3))
    """
    from cracklib.check import check_int, check_n_jobs, check_rng

    n = check_int("n", n, low=0)
    n_jobs = check_n_jobs("n_jobs", n_jobs)
    rng = check_rng(rng)
    seeds = [int(s) for s in rng.integers(0, 2**63 - 1, size=int(n))]
    options = {"kind_weights": kind_weights, "lighting": lighting, "camera": camera}
    if n_jobs in (None, 1) or n < 2:
        return [random_scene(rng=s, **options) for s in seeds]
    first = random_scene(rng=seeds[0], **options)  # bad options fail here, not in a worker
    from joblib import Parallel, delayed

    rest = Parallel(n_jobs=n_jobs)(delayed(random_scene)(rng=s, **options) for s in seeds[1:])
    return [first, *rest]
