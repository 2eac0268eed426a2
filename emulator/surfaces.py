"""Surfaces: 3D-printed tiles as height maps, albedo maps and ground truth.

Frames and units
----------------
A surface lives in its own **tile frame** (u, v), metres, origin at the
tile's top-left corner as the camera sees it: u along the image columns, v
along the image rows (down). Map pixel (row, col) covers the square
[col, col + 1) x [row, row + 1) / ``px_per_m``. Heights are metres above the
tile's nominal top face (0 on the flat print, negative in a groove,
positive on a bump or a screw). :class:`TilePose` places a tile in the world
(x, y, z metres, z up): v grows towards world -y, so the camera, looking down
with its image "up" along world +y, sees the albedo map as it is stored.

A crack is a set of branches, each a polyline in the tile frame with a width.
Shapes are generated procedurally from a seed, as the paper's tiles were
traced from real crack images: a trunk that wanders with smoothly varying
heading, and side branches that leave it at junctions. Any binary crack mask
can be a source too (:func:`surface_from_mask`).

The surface holds everything the finger and the camera may use (geometry,
reflectance, compliant cover) and, apart, the ground truth; the sensor
models read only the maps.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

__all__ = [
    "BRANCH_KIND_OF_LOOK",
    "CRACK_KINDS",
    "SURFACE_KINDS",
    "CrackBranchGeometry",
    "Surface",
    "TilePose",
    "crack_surface",
    "procedural_crack",
    "render_albedo",
    "surface_from_mask",
]

CRACK_KINDS = ("simple", "y", "complex")
SURFACE_KINDS = (
    "crack", "flat", "bumpy", "bump", "wavy", "painted", "occluded_screws", "occluded_textile",
)  # fmt: skip
#: Surface kinds whose geometry holds a real groove (the positive class for touch).
GROOVE_KINDS = ("crack", "occluded_screws", "occluded_textile")

#: The kind of a crack's branches for each crack look of :func:`crack_surface`.
BRANCH_KIND_OF_LOOK = {
    "crack": "groove", "painted": "painted", "occluded_screws": "covered",
    "occluded_textile": "covered",
}  # fmt: skip

#: Side length of the paper's tiles, in metres.
TILE_SIZE_M = 0.125


@dataclass(frozen=True)
class CrackBranchGeometry:
    """One branch of a crack's ground truth.

    Attributes
    ----------
    points_m : (N, 2) ndarray of float
        Polyline in the tile frame (u, v), metres.
    width_m : float
        Crack width across the branch, metres.
    kind : {'groove', 'painted', 'covered'}
        What the branch is (:data:`emulator.truth.BRANCH_KINDS`): cut into the
        print, paint only, or a groove under screws or a textile.
    """

    points_m: np.ndarray
    width_m: float
    kind: str = "groove"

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
        a junction); or a trunk (two branches either side of a junction) with
        one to four side branches.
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
    from cracklib.check import check_option, check_positive, check_rng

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
        half = rng.uniform(0.3, 0.6) * size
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
    n_side = int(rng.integers(1, 5))
    for _ in range(n_side):
        i_host = int(rng.integers(0, len(branches)))
        host = branches[i_host].points_m
        if len(host) < 6:
            continue
        at = host[int(rng.integers(2, len(host) - 2))]
        side = heading + rng.choice([-1.0, 1.0]) * rng.uniform(0.6, 1.3)
        arm = _walk(rng, at, side, rng.uniform(0.12, 0.25) * size, step, 0.06)
        arm = CrackBranchGeometry(_clip_inside(arm, size, margin, anchored=True), width())
        if not _overlaps(arm, branches, i_host):
            branches.append(arm)
    return tuple(branches)


def _overlaps(arm, branches, i_host) -> bool:
    """Whether a new side branch's groove would lie over another groove.

    Two grooves closer than the sum of their half widths are one groove on the print (and
    to any sensor): a crack has no such pair of branches. The arm leaves its host at the
    drawn side angle (the host is not checked: a shallow fork is a crack's shape); near
    its root, within twice the two half widths, it may touch a branch that meets the host
    there (a junction nearby). Anywhere else, coming within the two half widths of a
    branch is lying over it (crossing it, or running alongside it).
    """
    pts = np.asarray(arm.points_m)
    from_root = np.linalg.norm(pts - pts[0], axis=1)
    for i, other in enumerate(branches):
        if i == i_host:
            continue
        clearance = 0.5 * (arm.width_m + other.width_m)
        near = _distance_to_polyline(np.asarray(other.points_m), pts[:, 0], pts[:, 1]) < clearance
        if (near & (from_root >= 2.0 * clearance)).any():
            return True
    return False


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

    from cracklib.check import check_positive, check_rng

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


# ---------------------------------------------------------------------------
# Surfaces
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Surface:
    """A tile: height map, albedo map, compliant cover, and its ground truth.

    Attributes
    ----------
    surface_id : str
        Identifier (e.g. ``'panda-crack-y-2'``).
    kind : str
        One of :data:`SURFACE_KINDS`.
    height_m : (M, N) ndarray of float
        Height above the tile's nominal top face, m.
    albedo : (M, N) ndarray of float
        Diffuse reflectance of the material, 0-1 (paint and screws change it;
        a groove does not: it only looks dark to the camera by shadowing).
    px_per_m : float
        Resolution of the maps, pixels per metre.
    cover_m : (M, N) ndarray of float
        Thickness of a compliant cover (textile) over the surface, m; zeros
        when uncovered. Its top is at ``max(height_m, 0) + cover_m`` where
        it lies.
    cracks : tuple of CrackBranchGeometry
        Ground truth: the crack's branches (also for a painted crack, whose
        "branches" are paint only).
    depth_m : float
        Groove depth, m (0 when there is no groove).
    thickness_m : float
        Tile thickness, m (the paper's tiles: 5 mm).
    relief : emulator.relief.PrintRelief or None
        The print's micro-relief under the fingertip (finer than the maps;
        :mod:`emulator.relief`); None: a perfectly smooth print.

    Notes
    -----
    The sensor and camera models read only the maps; ``cracks``, ``kind``
    and :attr:`has_groove` are ground truth for labels and scoring.
    """

    surface_id: str
    kind: str
    height_m: np.ndarray
    albedo: np.ndarray
    px_per_m: float
    cover_m: np.ndarray
    cracks: tuple = ()
    depth_m: float = 0.0
    thickness_m: float = 0.005
    relief: object = None

    def __post_init__(self):
        from cracklib.check import check_option, check_positive

        check_option("kind", self.kind, SURFACE_KINDS)
        check_positive("px_per_m", self.px_per_m)
        shape = np.shape(self.height_m)
        for name in ("height_m", "albedo", "cover_m"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.ndim != 2 or arr.shape != shape or arr.size == 0:
                raise ValueError(
                    f"Surface {self.surface_id!r}: {name!r} must be a non-empty 2D map of "
                    f"shape {shape}, got {arr.shape}."
                )
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"Surface {self.surface_id!r}: {name!r} holds NaN or inf.")
            arr = arr.copy()
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        if np.any((self.albedo < 0) | (self.albedo > 1)):
            raise ValueError(f"Surface {self.surface_id!r}: 'albedo' must lie in [0, 1].")
        if np.any(self.cover_m < 0):
            raise ValueError(f"Surface {self.surface_id!r}: 'cover_m' must be >= 0.")

    @property
    def shape(self) -> tuple[int, int]:
        """(M, N) size of the maps, pixels."""
        return self.height_m.shape

    @property
    def size_m(self) -> tuple[float, float]:
        """(width along u, length along v) of the tile, m."""
        return self.shape[1] / self.px_per_m, self.shape[0] / self.px_per_m

    @property
    def has_groove(self) -> bool:
        """Ground truth: whether the geometry holds a real crack (groove) anywhere.

        A surface-level flag: a board may carry a groove and a painted stroke,
        so a scan's label comes from what its line crosses
        (:attr:`truth`, :func:`emulator.rig.scan_truth`), not from this.
        """
        return self.kind in GROOVE_KINDS

    @cached_property
    def truth(self):
        """The true crack graph, as a skeleton would see it (:func:`emulator.truth.truth_graph`).

        Vertices closer than 1.5 map pixels are one (a graph traced from a
        mask meets its junctions within a pixel or two).
        """
        from emulator.truth import truth_graph

        return truth_graph(self.cracks, tol_m=max(1e-6, 1.5 / self.px_per_m))

    def _sample(self, arr: np.ndarray, uv_m) -> np.ndarray:
        from scipy.ndimage import map_coordinates

        uv = np.asarray(uv_m, dtype=float)
        flat = uv.reshape(-1, 2)
        # Pixel centres sit at (index + 1/2) / px_per_m.
        cols = flat[:, 0] * self.px_per_m - 0.5
        rows = flat[:, 1] * self.px_per_m - 0.5
        out = map_coordinates(arr, [rows, cols], order=1, mode="nearest")
        return out.reshape(uv.shape[:-1])

    def height_at(self, uv_m) -> np.ndarray:
        """Bilinear height (m) at tile points ``uv_m`` (..., 2) in metres."""
        return self._sample(self.height_m, uv_m)

    def albedo_at(self, uv_m) -> np.ndarray:
        """Bilinear albedo (0-1) at tile points ``uv_m`` (..., 2) in metres."""
        return self._sample(self.albedo, uv_m)

    def cover_at(self, uv_m) -> np.ndarray:
        """Bilinear compliant-cover thickness (m) at tile points ``uv_m``."""
        return self._sample(self.cover_m, uv_m)

    def appearance(self) -> np.ndarray:
        """What the camera sees: albedo darkened by shadowing inside grooves.

        A groove of depth d in a white print looks dark because little light
        reaches its bottom; the shading factor falls from 1 at the rim to 0.35
        at 2 mm and deeper. Textile and screws show their own albedo.

        Returns
        -------
        (M, N) ndarray of float
            Grey level 0-1.
        """
        depth = np.clip(-self.height_m, 0.0, None)
        shade = 1.0 - 0.65 * np.clip(depth / 0.002, 0.0, 1.0)
        shade = np.where(self.cover_m > 0, 1.0, shade)
        return np.clip(self.albedo * shade, 0.0, 1.0)


@dataclass(frozen=True)
class TilePose:
    """Where a tile lies in the world.

    Attributes
    ----------
    centre_m : (float, float)
        World (x, y) of the tile's centre, m.
    yaw_rad : float
        Rotation of the tile about world z, rad.
    top_z_m : float
        World height of the tile's nominal top face, m.
    size_m : (float, float)
        Tile (width along u, length along v), m.

    Examples
    --------
    >>> pose = TilePose(centre_m=(0.5, 0.0), yaw_rad=0.0, top_z_m=0.1)
    >>> pose.tile_to_world([[0.0625, 0.0625]]).round(4).tolist()
    [[0.5, 0.0, 0.1]]
    >>> pose.world_to_tile([[0.5, 0.0, 0.1]]).round(4).tolist()
    [[0.0625, 0.0625]]
    """

    centre_m: tuple = (0.5, 0.0)
    yaw_rad: float = 0.0
    top_z_m: float = 0.0
    size_m: tuple = (TILE_SIZE_M, TILE_SIZE_M)

    def _rot(self) -> np.ndarray:
        c, s = np.cos(self.yaw_rad), np.sin(self.yaw_rad)
        return np.array([[c, -s], [s, c]])

    def tile_to_world(self, uv_m, height_m=0.0) -> np.ndarray:
        """Tile points (N, 2) m (and heights above the top face) -> world (N, 3) m."""
        uv = np.asarray(uv_m, dtype=float).reshape(-1, 2)
        w, ln = self.size_m
        local = np.column_stack([uv[:, 0] - w / 2, ln / 2 - uv[:, 1]])
        xy = local @ self._rot().T + np.asarray(self.centre_m, float)
        z = self.top_z_m + np.broadcast_to(np.asarray(height_m, float), (len(uv),))
        return np.column_stack([xy, z])

    def world_to_tile(self, xyz_m) -> np.ndarray:
        """World points (N, 2 or 3) m -> tile points (N, 2) m."""
        xy = np.asarray(xyz_m, dtype=float).reshape(len(np.atleast_2d(xyz_m)), -1)[:, :2]
        local = (xy - np.asarray(self.centre_m, float)) @ self._rot()
        w, ln = self.size_m
        return np.column_stack([local[:, 0] + w / 2, ln / 2 - local[:, 1]])

    def direction_to_tile(self, direction_xy) -> np.ndarray:
        """World direction vectors (N, 2) -> tile-frame (u, v) directions (N, 2)."""
        d = np.asarray(direction_xy, dtype=float).reshape(-1, 2) @ self._rot()
        return np.column_stack([d[:, 0], -d[:, 1]])


def _distance_to_polyline(points_m: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Distance (m) from grid points to a polyline, vectorised over segments."""
    best = np.full(u.shape, np.inf)
    for a, b in zip(points_m[:-1], points_m[1:], strict=True):
        d = b - a
        len2 = float(d @ d)
        if len2 == 0:
            t = np.zeros_like(u)
        else:
            t = np.clip(((u - a[0]) * d[0] + (v - a[1]) * d[1]) / len2, 0.0, 1.0)
        dist = np.hypot(u - (a[0] + t * d[0]), v - (a[1] + t * d[1]))
        np.minimum(best, dist, out=best)
    return best


def _grid(shape, px_per_m):
    rows, cols = np.mgrid[0 : shape[0], 0 : shape[1]].astype(float)
    return (cols + 0.5) / px_per_m, (rows + 0.5) / px_per_m


def groove_height(
    branches, shape, px_per_m: float, *, depth_m: float, chamfer_m: float = 2e-4
) -> np.ndarray:
    """Height map (m) of grooves cut along crack branches.

    Each branch is a groove of its width, flat-bottomed at ``depth_m`` with a
    ``chamfer_m`` slope at the rims (one printed layer is 0.2 mm).
    """
    u, v = _grid(shape, px_per_m)
    height = np.zeros(shape)
    for b in branches:
        d = _distance_to_polyline(np.asarray(b.points_m, float), u, v)
        inside = np.clip((b.width_m / 2 - d) / chamfer_m + 0.5, 0.0, 1.0)
        height = np.minimum(height, -depth_m * inside)
    return height


def crack_surface(
    branches,
    *,
    surface_id: str,
    kind: str = "crack",
    depth_m: float = 0.003,
    tile_size_m=TILE_SIZE_M,
    px_per_m: float = 4000.0,
    base_albedo: float = 0.85,
    paint_albedo: float = 0.12,
    texture: float = 0.01,
    rng=None,
    screws: int = 3,
    textile_m: float = 0.001,
) -> Surface:
    """A tile with a crack: a groove, painted, or occluded.

    Parameters
    ----------
    branches : sequence of CrackBranchGeometry
        The crack, in the tile frame.
    surface_id : str
        Identifier.
    kind : {'crack', 'painted', 'occluded_screws', 'occluded_textile'}
        A groove; paint only (albedo, no groove); a groove with screws
        (raised cylinders, 2 mm radius, 1.5 mm high) standing over it; a groove
        with a textile strip (``textile_m`` thick) laid across its middle.
    depth_m : float
        Groove depth, m (< the tile's 5 mm).
    tile_size_m : float or (float, float)
        Tile size, m.
    px_per_m : float
        Map resolution (4000 = 0.25 mm per pixel).
    base_albedo, paint_albedo : float
        Reflectance of the print and of the paint.
    texture : float
        Standard deviation of the print's reflectance texture.
    rng : None, int or numpy.random.Generator
        Random source (texture, screw positions).
    screws : int
        Number of screws for ``'occluded_screws'``.
    textile_m : float
        Textile thickness for ``'occluded_textile'``, m.

    Returns
    -------
    Surface

    Examples
    --------
    >>> br = procedural_crack("simple", rng=0)
    >>> s = crack_surface(br, surface_id="demo", px_per_m=1000, rng=0)
    >>> s.shape, round(float(s.height_m.min()), 4), s.has_groove
    ((125, 125), -0.003, True)
    >>> p = crack_surface(br, surface_id="paint", kind="painted", px_per_m=1000, rng=0)
    >>> float(p.height_m.min()), p.has_groove, bool(p.albedo.min() < 0.2)
    (0.0, False, True)
    """
    from cracklib.check import check_option, check_positive, check_rng

    check_option("kind", kind, ("crack", "painted", "occluded_screws", "occluded_textile"))
    check_positive("depth_m", depth_m)
    check_positive("px_per_m", px_per_m)
    rng = check_rng(rng)
    w, ln = (tile_size_m, tile_size_m) if np.isscalar(tile_size_m) else tile_size_m
    shape = (int(round(ln * px_per_m)), int(round(w * px_per_m)))
    groove = groove_height(branches, shape, px_per_m, depth_m=depth_m)
    albedo = np.full(shape, base_albedo) + texture * _texture(shape, rng)
    cover = np.zeros(shape)
    height = groove
    if kind == "painted":
        height = np.zeros(shape)
        paint = groove < -0.5 * depth_m
        albedo = np.where(paint, paint_albedo, albedo)
    elif kind == "occluded_screws":
        u, v = _grid(shape, px_per_m)
        pts = np.vstack([b.points_m for b in branches])
        for i in rng.choice(len(pts), size=min(screws, len(pts)), replace=False):
            c = pts[i] + rng.normal(0, 0.5e-3, 2)
            head = np.hypot(u - c[0], v - c[1]) <= 2e-3
            height = np.where(head, 1.5e-3, height)
            albedo = np.where(head, 0.45, albedo)
    elif kind == "occluded_textile":
        pts = np.vstack([b.points_m for b in branches])
        centre = pts[len(pts) // 2]
        u, v = _grid(shape, px_per_m)
        strip = np.abs((u - centre[0]) * 0.6 + (v - centre[1]) * 0.8) <= 0.012
        cover = np.where(strip, textile_m, 0.0)
        albedo = np.where(strip, 0.55, albedo)
    return Surface(
        surface_id=surface_id,
        kind=kind,
        height_m=height,
        albedo=np.clip(albedo, 0.0, 1.0),
        px_per_m=px_per_m,
        cover_m=cover,
        cracks=tuple(replace(b, kind=BRANCH_KIND_OF_LOOK[kind]) for b in branches),
        depth_m=0.0 if kind == "painted" else depth_m,
    )


def _texture(shape, rng) -> np.ndarray:
    import cv2

    noise = cv2.GaussianBlur(rng.normal(0.0, 1.0, shape), (0, 0), 1.5)
    return noise / (noise.std() + 1e-12)


def surface_from_mask(
    mask,
    *,
    surface_id: str,
    px_per_m: float,
    depth_m: float = 0.003,
    base_albedo: float = 0.85,
) -> Surface:
    """A tile whose groove is a binary crack mask (e.g. traced from a photograph).

    Parameters
    ----------
    mask : (M, N) ndarray of bool
        Crack pixels; the tile has the mask's size at ``px_per_m``.
    surface_id : str
        Identifier.
    px_per_m : float
        Resolution of the mask, pixels per metre.
    depth_m : float
        Groove depth, m.
    base_albedo : float
        Reflectance of the print.

    Returns
    -------
    Surface
        Its ground-truth branches come from the mask's skeleton graph
        (:func:`cracklib.vision.graph_from_mask`), each with the mask's local width.

    Examples
    --------
    >>> m = np.zeros((100, 100), bool)
    >>> m[48:53, 10:90] = True
    >>> s = surface_from_mask(m, surface_id="bar", px_per_m=1000)
    >>> len(s.cracks), round(s.cracks[0].width_m * 1000, 1)  # 5 mm, within half a pixel
    (1, 5.5)
    """
    from cracklib.check import check_mask, check_positive
    from cracklib.vision.graph import graph_from_mask

    mask = check_mask("mask", mask)
    check_positive("px_per_m", px_per_m)
    graph = graph_from_mask(mask)
    branches = tuple(
        CrackBranchGeometry((b.points_px + 0.5) / px_per_m, float(b.width_px) / px_per_m)
        for b in graph.branches
    )
    height = np.where(mask, -depth_m, 0.0)
    return Surface(
        surface_id=surface_id,
        kind="crack",
        height_m=height,
        albedo=np.full(mask.shape, base_albedo),
        px_per_m=px_per_m,
        cover_m=np.zeros(mask.shape),
        cracks=branches,
        depth_m=depth_m,
    )
