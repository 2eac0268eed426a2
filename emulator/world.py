"""The PyBullet scene: table, textured tile with its heightfield, Panda, camera.

Layout (world frame, metres, z up)
----------------------------------
- The robot's base is at the world origin, standing on the table, whose top
  face is at ``z = SceneSpec.table_top_z_m = 0``; the floor (a plane) is
  ``table_height_m = 0.75`` below it.
- The tile (``surface.size_m`` wide, ``surface.thickness_m`` thick) lies on
  the table in front of the robot: by default centred at (0.5, 0.0) m, yaw 0,
  its top face at ``z = 0 + thickness`` (0.005 m for the paper's tiles). Its
  frame is :class:`emulator.surfaces.TilePose`'s: tile (u, v) = (0, 0) at the
  corner seen top-left by the camera, v towards world -y at yaw 0.
- The tile's top face is textured with ``surface.appearance()``: the camera
  looking down sees the map as stored (tested by rendering an asymmetric mark).
- The tile's collision geometry is a heightfield of ``surface.height_m``
  (resampled to ``SceneSpec.heightfield_step_m``) whose surface is the top
  face plus the height map; :meth:`World.ray_heights` casts vertical rays on it.
  It is invisible to the camera (the texture carries the appearance).

The robot is kinematic (joint states are set, nothing is stepped) and the
fingertip contact is not simulated by PyBullet: :mod:`emulator.finger`
computes the tactile signals from the commanded tip trajectory and the
surface maps. The world owns its PyBullet client (DIRECT mode) and passes it
on every call; several worlds can live in one process.
"""

from __future__ import annotations

import shutil
import tempfile
import weakref
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from emulator.camera import Camera, CameraSpec
from emulator.surfaces import Surface, TilePose

__all__ = ["SceneSpec", "World"]

#: Collision group of the tile's heightfield (rays of :meth:`World.ray_heights` see only it).
_HEIGHTFIELD_GROUP = 1 << 5
#: Rays per ``rayTestBatch`` call (PyBullet caps a batch at 16384).
_RAY_BATCH = 8192


@dataclass(frozen=True)
class SceneSpec:
    """Constants of the scene (metres).

    Attributes
    ----------
    table_top_z_m : float
        World height of the table's top face, where the robot's base stands, m.
    table_height_m : float
        Height of the table above the floor, m.
    table_size_m : (float, float)
        Table extent along world x and y, m.
    table_centre_m : (float, float)
        World (x, y) of the table's centre, m (covers the robot's base and
        the reachable area in front of it).
    tile_centre_m : (float, float)
        World (x, y) of the tile's centre when no ``tile_pose`` is given, m.
    heightfield_step_m : float
        Grid step of the heightfield, m (the height map is resampled to it; a
        coarser grid is lighter: 0.5 mm is 251 x 251 vertices for a 125 mm tile).
    table_rgba, tile_side_rgba : (float, float, float, float)
        Colours (the tile's top face carries the surface's texture).
    """

    table_top_z_m: float = 0.0
    table_height_m: float = 0.75
    table_size_m: tuple = (1.2, 1.0)
    table_centre_m: tuple = (0.3, 0.0)
    tile_centre_m: tuple = (0.5, 0.0)
    heightfield_step_m: float = 5e-4
    table_rgba: tuple = (0.42, 0.36, 0.30, 1.0)
    tile_side_rgba: tuple = (0.8, 0.8, 0.8, 1.0)


def _release(client: int, tmpdir: str) -> None:
    """Disconnect a client and remove the world's temporary files (idempotent)."""
    import pybullet as p

    if p.isConnected(physicsClientId=client):
        p.disconnect(physicsClientId=client)
    shutil.rmtree(tmpdir, ignore_errors=True)


def _tile_mesh(width_m: float, length_m: float, thickness_m: float):
    """Vertices, indices, UVs and normals of a tile box, top face at local z = 0.

    The top face maps the texture so that tile (u, v) shows image pixel
    (row = v, col = u): PyBullet's tiny renderer reads texture coordinate
    t = 0 at the image's *bottom* row, so t = 1 - v / length.
    """
    hw, hl, t = width_m / 2.0, length_m / 2.0, thickness_m
    # Top face: tile corners (u, v) = (0, 0), (w, 0), (w, l), (0, l).
    top = [[-hw, hl, 0.0], [hw, hl, 0.0], [hw, -hl, 0.0], [-hw, -hl, 0.0]]
    top_uv = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]
    faces = [(top, top_uv, [0.0, 0.0, 1.0])]
    edge_uv = [[0.002, 0.998]] * 4  # sides and bottom take the texture's corner colour
    bottom = [[-hw, hl, -t], [-hw, -hl, -t], [hw, -hl, -t], [hw, hl, -t]]
    faces.append((bottom, edge_uv, [0.0, 0.0, -1.0]))
    for (ax, ay), (bx, by), normal in (
        ((-hw, -hl), (hw, -hl), [0.0, -1.0, 0.0]),
        ((hw, -hl), (hw, hl), [1.0, 0.0, 0.0]),
        ((hw, hl), (-hw, hl), [0.0, 1.0, 0.0]),
        ((-hw, hl), (-hw, -hl), [-1.0, 0.0, 0.0]),
    ):
        quad = [[ax, ay, -t], [bx, by, -t], [bx, by, 0.0], [ax, ay, 0.0]]
        faces.append((quad, edge_uv, normal))
    vertices, uvs, normals, indices = [], [], [], []
    for quad, quad_uv, normal in faces:
        base = len(vertices)
        vertices += quad
        uvs += quad_uv
        normals += [normal] * 4
        # The top quad is listed clockwise seen from above; the others counter-clockwise
        # seen from outside. Emit both triangles counter-clockwise from outside.
        if normal == [0.0, 0.0, 1.0]:
            indices += [base, base + 3, base + 2, base, base + 2, base + 1]
        else:
            indices += [base, base + 1, base + 2, base, base + 2, base + 3]
    return vertices, indices, uvs, normals


class World:
    """A PyBullet scene holding one tile, the Panda and the overhead camera.

    Parameters
    ----------
    surface : Surface
        The tile: its size, thickness, height map and appearance.
    tile_pose : TilePose, optional
        Where the tile lies; default: centred at ``scene.tile_centre_m``
        = (0.5, 0.0) m, yaw 0, top face at ``table_top_z_m + surface.thickness_m``.
        Its ``size_m`` must equal ``surface.size_m``.
    camera : CameraSpec, optional
        The overhead camera's constants (default :class:`CameraSpec`: 0.5 m
        above the tile's centre, 640 x 480, about 2565 px/m on the tile).
    with_robot : bool
        Load the Panda (:attr:`panda`); without it the world is the scene and
        the camera only (faster to build).
    scene : SceneSpec, optional
        Table and heightfield constants.
    panda : emulator.panda.PandaSpec, optional
        Robot constants (finger length, IK tolerances...).

    Attributes
    ----------
    client : int
        The PyBullet client id (DIRECT mode) this world owns.
    tile_pose : TilePose
    camera : Camera
    panda : emulator.panda.Panda or None
    clock_s : float
        Simulated time, s, advanced by the robot's motions.

    Examples
    --------
    >>> from emulator.surfaces import crack_surface, procedural_crack
    >>> s = crack_surface(procedural_crack("simple", rng=0), surface_id="d", px_per_m=1000)
    >>> with World(s, with_robot=False) as world:
    ...     image = world.render()
    ...     top = world.tile_pose.top_z_m
    >>> image.shape, image.dtype.name, top
    ((480, 640, 3), 'uint8', 0.005)
    """

    def __init__(
        self,
        surface: Surface,
        *,
        tile_pose: TilePose | None = None,
        camera: CameraSpec | None = None,
        with_robot: bool = True,
        scene: SceneSpec | None = None,
        panda=None,
    ):
        import pybullet as p

        if not isinstance(surface, Surface):
            raise TypeError(f"'surface' must be a Surface, got {type(surface).__name__}.")
        self.scene = SceneSpec() if scene is None else scene
        if not isinstance(self.scene, SceneSpec):
            raise TypeError(f"'scene' must be a SceneSpec, got {type(self.scene).__name__}.")
        from cracklib.check import check_positive

        check_positive("heightfield_step_m", self.scene.heightfield_step_m)
        self.surface = surface
        if tile_pose is None:
            tile_pose = TilePose(
                centre_m=tuple(float(c) for c in self.scene.tile_centre_m),
                yaw_rad=0.0,
                top_z_m=self.scene.table_top_z_m + surface.thickness_m,
                size_m=surface.size_m,
            )
        if not isinstance(tile_pose, TilePose):
            raise TypeError(f"'tile_pose' must be a TilePose, got {type(tile_pose).__name__}.")
        if not np.allclose(tile_pose.size_m, surface.size_m, rtol=0, atol=1e-9):
            raise ValueError(
                f"'tile_pose.size_m' must equal the surface's size {surface.size_m} m, "
                f"got {tile_pose.size_m}."
            )
        self.tile_pose = tile_pose
        self._clock_s = 0.0

        self.client = p.connect(p.DIRECT)
        self._tmpdir = tempfile.mkdtemp(prefix="cracklib-world-")
        self._finalizer = weakref.finalize(self, _release, self.client, self._tmpdir)
        try:
            self._build_scene()
            self.camera = Camera(
                camera,
                look_at_m=(*(float(c) for c in tile_pose.centre_m), tile_pose.top_z_m),
                client=self.client,
            )
            self.panda = None
            if with_robot:
                from emulator.panda import Panda

                self.panda = Panda(self, spec=panda)
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ scene
    def _build_scene(self) -> None:
        import pybullet as p
        import pybullet_data

        c, sc = self.client, self.scene
        data = Path(pybullet_data.getDataPath())
        floor_z = sc.table_top_z_m - sc.table_height_m
        self.floor_body = p.loadURDF(
            str(data / "plane.urdf"), basePosition=[0, 0, floor_z], physicsClientId=c
        )
        half = [sc.table_size_m[0] / 2, sc.table_size_m[1] / 2, sc.table_height_m / 2]
        self.table_body = p.createMultiBody(
            baseMass=0,
            baseCollisionShapeIndex=p.createCollisionShape(
                p.GEOM_BOX, halfExtents=half, physicsClientId=c
            ),
            baseVisualShapeIndex=p.createVisualShape(
                p.GEOM_BOX, halfExtents=half, rgbaColor=list(sc.table_rgba), physicsClientId=c
            ),
            basePosition=[*sc.table_centre_m, sc.table_top_z_m - half[2]],
            physicsClientId=c,
        )
        self._build_tile()
        self._build_heightfield()

    def _yaw_quaternion(self) -> list[float]:
        half = self.tile_pose.yaw_rad / 2.0
        return [0.0, 0.0, float(np.sin(half)), float(np.cos(half))]

    def _build_tile(self) -> None:
        import cv2
        import pybullet as p

        c, s, pose = self.client, self.surface, self.tile_pose
        grey = np.round(np.clip(s.appearance(), 0.0, 1.0) * 255.0).astype(np.uint8)
        self.texture_path = Path(self._tmpdir) / "tile.png"
        if not cv2.imwrite(str(self.texture_path), cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR)):
            raise OSError(f"Could not write the tile texture to {self.texture_path}.")
        vertices, indices, uvs, normals = _tile_mesh(*s.size_m, s.thickness_m)
        visual = p.createVisualShape(
            p.GEOM_MESH,
            vertices=vertices,
            indices=indices,
            uvs=uvs,
            normals=normals,
            physicsClientId=c,
        )
        # Visual only: the tile's collision geometry is the heightfield.
        self.tile_body = p.createMultiBody(
            baseMass=0,
            baseCollisionShapeIndex=-1,
            baseVisualShapeIndex=visual,
            basePosition=[*pose.centre_m, pose.top_z_m],
            baseOrientation=self._yaw_quaternion(),
            physicsClientId=c,
        )
        self.texture_id = p.loadTexture(str(self.texture_path), physicsClientId=c)
        p.changeVisualShape(
            self.tile_body,
            -1,
            textureUniqueId=self.texture_id,
            rgbaColor=[1, 1, 1, 1],
            physicsClientId=c,
        )

    def _heightfield_grid(self):
        """Heightfield vertices: tile points (rows along v, cols along u) and heights.

        The vertices span the whole tile, edges included (rays exactly on the
        heightfield's border may miss it).
        """
        s = self.surface
        width, length = s.size_m
        step = self.scene.heightfield_step_m
        u = np.linspace(0.0, width, max(2, int(round(width / step)) + 1))
        v = np.linspace(0.0, length, max(2, int(round(length / step)) + 1))
        uu, vv = np.meshgrid(u, v)
        heights = s.height_at(np.stack([uu, vv], axis=-1))
        return u, v, heights

    def _build_heightfield(self) -> None:
        import pybullet as p

        c, pose = self.client, self.tile_pose
        u, v, heights = self._heightfield_grid()
        # PyBullet's heightfield: data[i + j * n_rows] is the vertex at local
        # x = (i - (n_rows - 1) / 2) * sx, y = (j - (n_cols - 1) / 2) * sy, so
        # "rows" run along x. Local y = l/2 - v grows opposite to v: flip the rows.
        along_y = heights[::-1, :]  # [j, i]: j along +y, i along +x
        sx = float(u[1] - u[0])
        sy = float(v[1] - v[0])
        shape = p.createCollisionShape(
            p.GEOM_HEIGHTFIELD,
            meshScale=[sx, sy, 1.0],
            heightfieldData=along_y.ravel().tolist(),
            numHeightfieldRows=len(u),
            numHeightfieldColumns=len(v),
            physicsClientId=c,
        )
        # PyBullet centres a heightfield vertically between its lowest and highest
        # vertex: lift the body by the mid-height so that local z = h - mid lands
        # at the tile's top + h.
        mid = 0.5 * (float(heights.min()) + float(heights.max()))
        self.heightfield_body = p.createMultiBody(
            baseMass=0,
            baseCollisionShapeIndex=shape,
            baseVisualShapeIndex=-1,
            basePosition=[*pose.centre_m, pose.top_z_m + mid],
            baseOrientation=self._yaw_quaternion(),
            physicsClientId=c,
        )
        # PyBullet draws a collision-only body; make it invisible (alpha 0 is
        # skipped by the tiny renderer) and give it its own collision group.
        p.changeVisualShape(self.heightfield_body, -1, rgbaColor=[1, 1, 1, 0], physicsClientId=c)
        p.setCollisionFilterGroupMask(
            self.heightfield_body, -1, _HEIGHTFIELD_GROUP, -1, physicsClientId=c
        )
        self._height_range_m = (float(heights.min()), float(heights.max()))

    # ------------------------------------------------------------------ queries
    @property
    def clock_s(self) -> float:
        """Simulated time, s (advanced by the robot's motions)."""
        return self._clock_s

    def advance_clock(self, duration_s: float) -> float:
        """Advance the simulated clock by ``duration_s`` (>= 0) seconds; return the new time."""
        from cracklib.check import check_positive

        self._clock_s += check_positive("duration_s", duration_s, allow_zero=True)
        return self._clock_s

    def ray_heights(self, uv_m) -> np.ndarray:
        """Heights of the tile's collision surface, cast with vertical rays.

        Parameters
        ----------
        uv_m : (N, 2) array_like of float
            Tile points (u, v), m.

        Returns
        -------
        (N,) ndarray of float
            Height of the heightfield above the tile's nominal top face, m
            (NaN where a ray misses it: outside the tile). Only the heightfield
            is hit: the robot, table and tile visuals do not block the rays.

        Examples
        --------
        >>> height = np.zeros((125, 125))
        >>> height[50:75, :] = -0.003  # a 25 mm wide, 3 mm deep groove along u
        >>> s = Surface("bar", "crack", height, np.full_like(height, 0.85), 1000.0,
        ...             np.zeros_like(height), depth_m=0.003)
        >>> with World(s, with_robot=False) as world:
        ...     h = world.ray_heights([[0.06, 0.0625], [0.06, 0.02]])
        >>> (h * 1000).round(3).tolist()
        [-3.0, 0.0]
        """
        import pybullet as p

        from cracklib.check import check_points

        uv = check_points("uv_m", uv_m, dim=2)
        lo, hi = self._height_range_m
        top = self.tile_pose.tile_to_world(uv)
        z0 = self.tile_pose.top_z_m
        start = top.copy()
        end = top.copy()
        start[:, 2] = z0 + hi + 0.01
        end[:, 2] = z0 + lo - 0.01
        out = np.full(len(uv), np.nan)
        for k in range(0, len(uv), _RAY_BATCH):
            hits = p.rayTestBatch(
                start[k : k + _RAY_BATCH].tolist(),
                end[k : k + _RAY_BATCH].tolist(),
                collisionFilterMask=_HEIGHTFIELD_GROUP,
                physicsClientId=self.client,
            )
            for i, hit in enumerate(hits):
                if hit[0] == self.heightfield_body:
                    out[k + i] = hit[3][2] - z0
        return out

    def render(self, **kwargs) -> np.ndarray:
        """Render the camera's image, (H, W, 3) uint8 RGB (see :meth:`Camera.render`)."""
        return self.camera.render(**kwargs)

    # ------------------------------------------------------------------ lifetime
    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return not self._finalizer.alive

    def close(self) -> None:
        """Disconnect the PyBullet client and delete the temporary files (idempotent)."""
        self._finalizer()

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self.closed else f"client={self.client}"
        return (
            f"World(surface={self.surface.surface_id!r}, {state}, "
            f"clock_s={self._clock_s:.3f}, robot={self.panda is not None})"
        )
