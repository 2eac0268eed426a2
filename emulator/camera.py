"""A pinhole camera looking straight down at the tile, and its projection.

Frames and conventions
----------------------
World points are (x, y, z) metres, z up (the frame of :mod:`emulator.surfaces`).
The camera sits ``height_above_m`` above its look-at point (by default the tile's
centre on its top face) and looks straight down (-z); the image's "up" is world
+y and its "right" world +x, so a tile at yaw 0 appears as its maps are stored
(tile v, the image rows, grows towards world -y).

Image points are ``(x, y) = (col, row)`` in pixel-index coordinates, as in
:mod:`cracklib.vision`: the centre of pixel ``image[r, c]`` is at ``(c, r)``.
The projection is OpenGL's (the one PyBullet renders with), so the intrinsics
are ``fx = P[0, 0] W / 2``, ``fy = P[1, 1] H / 2``, ``cx = (W - 1) / 2`` and
``cy = (H - 1) / 2``.

Rendering uses PyBullet's ``ER_TINY_RENDERER`` (DIRECT mode has no OpenGL);
the lighting is fixed by a :class:`Lighting` (change it per render to vary the
illumination, e.g. to train a detector).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Camera", "CameraSpec", "Lighting"]


@dataclass(frozen=True)
class Lighting:
    """Fixed lighting of a render (PyBullet's tiny renderer, Phong shading).

    Attributes
    ----------
    direction : (float, float, float)
        World direction *towards* the light (unitless; normalised by PyBullet).
        Straight above by default, so the tile's top face renders at its
        texture's grey level.
    color : (float, float, float)
        Light colour, RGB 0-1.
    intensity : float
        Scale of the ambient, diffuse and specular coefficients (1 = nominal;
        < 1 darker, > 1 brighter, saturating at white).
    ambient_coeff, diffuse_coeff, specular_coeff : float
        Phong coefficients (at ``intensity`` 1 the defaults sum to 1).
    distance_m : float
        Light distance, m (used by the shadow map).
    shadow : bool
        Whether to cast shadows.
    """

    direction: tuple = (0.0, 0.0, 1.0)
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    ambient_coeff: float = 0.6
    diffuse_coeff: float = 0.4
    specular_coeff: float = 0.0
    distance_m: float = 2.0
    shadow: bool = False


@dataclass(frozen=True)
class CameraSpec:
    """Intrinsic and mounting constants of the overhead camera.

    Attributes
    ----------
    width_px, height_px : int
        Image size, pixels (640 x 480).
    height_above_m : float
        Height of the camera's centre above its look-at point, m (0.5).
    fov_y_rad : float
        Vertical field of view, rad (0.37 rad = 21.2 deg: 0.187 m x 0.250 m of
        the tile plane at 0.5 m, i.e. 2565 px/m, about 2.6 px/mm).
    near_m, far_m : float
        Clipping planes, m.
    lighting : Lighting
        Default lighting of :meth:`Camera.render`.
    """

    width_px: int = 640
    height_px: int = 480
    height_above_m: float = 0.5
    fov_y_rad: float = 0.37
    near_m: float = 0.05
    far_m: float = 3.0
    lighting: Lighting = field(default_factory=Lighting)


def _check_spec(spec) -> CameraSpec:
    from cracklib.check import check_int, check_positive

    if not isinstance(spec, CameraSpec):
        raise TypeError(f"'camera' must be a CameraSpec, got {type(spec).__name__}.")
    for name in ("width_px", "height_px"):
        value = getattr(spec, name)
        check_int(name, value, low=2)
    check_positive("height_above_m", spec.height_above_m)
    check_positive("fov_y_rad", spec.fov_y_rad)
    if not spec.fov_y_rad < np.pi:
        raise ValueError(f"'fov_y_rad' must be in (0, pi), got {spec.fov_y_rad!r}.")
    check_positive("near_m", spec.near_m)
    check_positive("far_m", spec.far_m)
    if not spec.near_m < spec.height_above_m < spec.far_m:
        raise ValueError(
            "'near_m' < 'height_above_m' < 'far_m' is required, got "
            f"{spec.near_m!r}, {spec.height_above_m!r}, {spec.far_m!r}."
        )
    return spec


def _check_lighting(lighting) -> Lighting:
    from cracklib.check import check_positive

    if not isinstance(lighting, Lighting):
        raise TypeError(f"'lighting' must be a Lighting, got {type(lighting).__name__}.")
    direction = np.asarray(lighting.direction, float)
    if direction.shape != (3,) or not np.all(np.isfinite(direction)) or not direction.any():
        raise ValueError(
            f"'direction' must be a non-zero finite 3-vector, got {lighting.direction!r}."
        )
    check_positive("intensity", lighting.intensity, allow_zero=True)
    for name in ("ambient_coeff", "diffuse_coeff", "specular_coeff"):
        check_positive(name, getattr(lighting, name), allow_zero=True)
    check_positive("distance_m", lighting.distance_m)
    return lighting


def _look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """OpenGL view matrix (4, 4), world -> camera (camera looks along its -z)."""
    f = target - eye
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = s, u, -f
    view[:3, 3] = -view[:3, :3] @ eye
    return view


def _perspective(fov_y_rad: float, aspect: float, near_m: float, far_m: float) -> np.ndarray:
    """OpenGL projection matrix (4, 4), as ``computeProjectionMatrixFOV``."""
    f = 1.0 / np.tan(fov_y_rad / 2.0)
    proj = np.zeros((4, 4))
    proj[0, 0] = f / aspect
    proj[1, 1] = f
    proj[2, 2] = (far_m + near_m) / (near_m - far_m)
    proj[2, 3] = 2.0 * far_m * near_m / (near_m - far_m)
    proj[3, 2] = -1.0
    return proj


class Camera:
    """An overhead pinhole camera: projection maths and PyBullet renders.

    Parameters
    ----------
    spec : CameraSpec, optional
        Image size, mounting height, field of view, lighting.
    look_at_m : (float, float, float)
        World point the camera looks straight down at, m (the tile's centre
        on its top face); the camera is ``spec.height_above_m`` above it.
    client : int, optional
        PyBullet client to render from (owned by a :class:`emulator.world.World`);
        without one the camera only projects.

    Attributes
    ----------
    eye_m : (3,) ndarray
        World position of the camera centre, m.
    view_matrix, projection_matrix : (4, 4) ndarray
        OpenGL matrices (row-major here; PyBullet gets them column-major).

    Examples
    --------
    >>> cam = Camera(look_at_m=(0.5, 0.0, 0.005))
    >>> cam.world_to_pixel([[0.5, 0.0, 0.005]]).tolist()
    [[319.5, 239.5]]
    >>> round(cam.px_per_m)
    2565
    >>> cam.pixel_to_world([[319.5, 239.5]], z_m=0.005).round(6).tolist()
    [[0.5, 0.0, 0.005]]
    """

    def __init__(self, spec: CameraSpec | None = None, *, look_at_m=(0.5, 0.0, 0.0), client=None):
        self.spec = _check_spec(CameraSpec() if spec is None else spec)
        target = np.asarray(look_at_m, dtype=float)
        if target.shape != (3,) or not np.all(np.isfinite(target)):
            raise ValueError(f"'look_at_m' must be a finite (x, y, z) point, got {look_at_m!r}.")
        self.look_at_m = target
        self.eye_m = target + np.array([0.0, 0.0, self.spec.height_above_m])
        self.client = client
        s = self.spec
        self.view_matrix = _look_at(self.eye_m, target, np.array([0.0, 1.0, 0.0]))
        self.projection_matrix = _perspective(
            s.fov_y_rad, s.width_px / s.height_px, s.near_m, s.far_m
        )

    # ------------------------------------------------------------------ intrinsics
    @property
    def image_shape(self) -> tuple[int, int]:
        """(H, W) of the rendered image, pixels."""
        return self.spec.height_px, self.spec.width_px

    @property
    def intrinsics(self) -> tuple[float, float, float, float]:
        """(fx, fy, cx, cy), pixels, derived from the projection matrix."""
        w, h = self.spec.width_px, self.spec.height_px
        fx = float(self.projection_matrix[0, 0] * w / 2.0)
        fy = float(self.projection_matrix[1, 1] * h / 2.0)
        return fx, fy, (w - 1) / 2.0, (h - 1) / 2.0

    @property
    def camera_matrix(self) -> np.ndarray:
        """(3, 3) OpenCV-style intrinsic matrix K."""
        fx, fy, cx, cy = self.intrinsics
        return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])

    @property
    def px_per_m(self) -> float:
        """Image scale on the look-at plane (the tile's top face), pixels per metre."""
        return self.intrinsics[1] / self.spec.height_above_m

    # ------------------------------------------------------------------ projection
    def world_to_pixel(self, xyz_m) -> np.ndarray:
        """Project world points into the image.

        Parameters
        ----------
        xyz_m : (N, 3) array_like of float
            World points, m (in front of the camera).

        Returns
        -------
        (N, 2) ndarray of float
            ``(x, y) = (col, row)`` pixel-index coordinates (may lie outside
            the image).
        """
        from cracklib.check import check_points

        pts = check_points("xyz_m", xyz_m, dim=3)
        homo = np.column_stack([pts, np.ones(len(pts))])
        clip = homo @ (self.projection_matrix @ self.view_matrix).T
        if np.any(clip[:, 3] <= 0):
            raise ValueError("'xyz_m' holds points behind the camera (at or above its height).")
        ndc = clip[:, :2] / clip[:, 3:4]
        w, h = self.spec.width_px, self.spec.height_px
        col = (ndc[:, 0] + 1.0) * w / 2.0 - 0.5
        row = (1.0 - ndc[:, 1]) * h / 2.0 - 0.5
        return np.column_stack([col, row])

    def pixel_to_world(self, px, *, z_m: float) -> np.ndarray:
        """Back-project pixels onto the horizontal plane ``z = z_m``.

        Parameters
        ----------
        px : (N, 2) array_like of float
            ``(x, y) = (col, row)`` pixel-index coordinates.
        z_m : float
            World height of the plane, m (usually the tile's top face); must
            lie below the camera.

        Returns
        -------
        (N, 3) ndarray of float
            World points on the plane, m.
        """
        from cracklib.check import check_points

        pts = check_points("px", px, dim=2)
        z = float(z_m)
        if not np.isfinite(z) or z >= self.eye_m[2]:
            raise ValueError(
                f"'z_m' must be a finite height below the camera ({self.eye_m[2]:.4f} m), "
                f"got {z_m!r}."
            )
        w, h = self.spec.width_px, self.spec.height_px
        ndc_x = (pts[:, 0] + 0.5) * 2.0 / w - 1.0
        ndc_y = 1.0 - (pts[:, 1] + 0.5) * 2.0 / h
        d_cam = np.column_stack(
            [
                ndc_x / self.projection_matrix[0, 0],
                ndc_y / self.projection_matrix[1, 1],
                -np.ones(len(pts)),
            ]
        )
        d_world = d_cam @ self.view_matrix[:3, :3]  # R^T d for each row
        t = (z - self.eye_m[2]) / d_world[:, 2]
        return self.eye_m + t[:, None] * d_world

    def crop_around(self, image, box_m, *, z_m: float | None = None, margin_px: int = 0):
        """Crop the image around a world box.

        Parameters
        ----------
        image : (H, W) or (H, W, 3) ndarray
            A render of this camera.
        box_m : (2, 2) array_like of float
            ``((x_min, y_min), (x_max, y_max))`` world rectangle, m.
        z_m : float, optional
            Plane height, m (default: the look-at height).
        margin_px : int
            Extra pixels on each side.

        Returns
        -------
        crop : ndarray
            The image part (a view, not a copy), clipped to the image.
        offset_px : (2,) ndarray of int
            ``(col, row)`` of the crop's top-left pixel in the image.
        """
        box = np.asarray(box_m, dtype=float)
        if box.shape != (2, 2):
            raise ValueError(f"'box_m' must have shape (2, 2), got {box.shape}.")
        z = self.look_at_m[2] if z_m is None else float(z_m)
        corners = np.array([[x, y, z] for x in box[:, 0] for y in box[:, 1]])
        px = self.world_to_pixel(corners)
        h, w = image.shape[:2]
        c0, r0 = np.floor(px.min(axis=0)).astype(int) - int(margin_px)
        c1, r1 = np.ceil(px.max(axis=0)).astype(int) + int(margin_px) + 1
        c0, r0 = max(c0, 0), max(r0, 0)
        c1, r1 = min(c1, w), min(r1, h)
        return image[r0:r1, c0:c1], np.array([c0, r0])

    # ------------------------------------------------------------------ render
    def render(self, *, lighting: Lighting | None = None) -> np.ndarray:
        """Render the scene with PyBullet's tiny renderer.

        Parameters
        ----------
        lighting : Lighting, optional
            Lighting of this render (default: ``spec.lighting``).

        Returns
        -------
        (H, W, 3) ndarray of uint8
            RGB image.
        """
        import pybullet as p

        if self.client is None:
            raise ValueError("This Camera has no PyBullet 'client' to render from.")
        light = _check_lighting(self.spec.lighting if lighting is None else lighting)
        w, h = self.spec.width_px, self.spec.height_px
        k = float(light.intensity)
        out = p.getCameraImage(
            w,
            h,
            viewMatrix=self.view_matrix.T.ravel().tolist(),
            projectionMatrix=self.projection_matrix.T.ravel().tolist(),
            lightDirection=[float(v) for v in light.direction],
            lightColor=[float(v) for v in light.color],
            lightDistance=float(light.distance_m),
            shadow=int(bool(light.shadow)),
            lightAmbientCoeff=k * light.ambient_coeff,
            lightDiffuseCoeff=k * light.diffuse_coeff,
            lightSpecularCoeff=k * light.specular_coeff,
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.client,
        )
        rgba = np.asarray(out[2], dtype=np.uint8).reshape(h, w, 4)
        return np.ascontiguousarray(rgba[:, :, :3])
