"""The emulated rig: what the online loop sees of the robot, camera and finger.

:class:`EmulatedRig` implements the interface :mod:`cracklib.online` documents
(``render``, ``pixel_to_world``, ``px_per_m``, ``clock_s``, ``execute``), so
the loop runs on the emulator here and on a real rig with the same five
members. Ground truth stays on this side: :meth:`EmulatedRig.truth` scores a
finished scan from the tile's geometry, after the fact.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cracklib._validation import check_rng

__all__ = [
    "MODALITIES",
    "EmulatedRig",
    "RigRun",
    "explore_surface",
    "load_or_explore",
    "modality_runs",
    "run_explorations",
    "scan_truth",
]

MODALITIES = ("1 single and multiple", "2 occluded", "3 painted")


@dataclass(frozen=True, eq=False)
class RigRun:
    """What executing a plan produced.

    Attributes
    ----------
    recordings : tuple of Recording
        One per completed scan, ``meta['node_id']`` = the node's index.
    failures : tuple of dict
        Scans skipped, each ``{'node_id', 'reason'}`` (e.g. unreachable).
    robot_time_s : float
        Simulated robot time of the run, s (travel included).
    """

    recordings: tuple
    failures: tuple = field(default_factory=tuple)
    robot_time_s: float = 0.0


def _segment_polyline_distance(a, b, pts, n=64) -> float:
    """Smallest distance between segment a-b and a polyline (sampled along a-b)."""
    s = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
    best = np.inf
    for p, q in zip(pts[:-1], pts[1:], strict=True):
        d = q - p
        len2 = float(d @ d)
        t = np.zeros(len(s)) if len2 == 0 else np.clip(((s - p) @ d) / len2, 0.0, 1.0)
        best = min(best, float(np.min(np.hypot(*(s - (p + t[:, None] * d)).T))))
    return best


def scan_truth(surface, start_uv_m, end_uv_m) -> dict:
    """Ground truth of a scan from the tile's geometry (never seen by the sensor).

    Parameters
    ----------
    surface : emulator.surfaces.Surface
        The tile.
    start_uv_m, end_uv_m : (2,) array_like of float
        The scan's ends in the tile frame, m.

    Returns
    -------
    dict
        ``label`` ('crack' when the path crosses a groove, else 'no_crack'),
        ``branch`` (index of the nearest ground-truth branch, or None),
        ``width_m``, ``length_m`` and ``orientation_rad`` of that branch (its
        end minus start, folded into [0, pi)), ``distance_m`` from the path to
        its centre line, and ``painted`` (the path crosses paint only).

    Examples
    --------
    >>> from emulator.surfaces import CrackBranchGeometry, crack_surface
    >>> b = CrackBranchGeometry(np.array([[0.03, 0.0], [0.03, 0.06]]), 0.004)
    >>> s = crack_surface((b,), surface_id="t", tile_size_m=0.06, px_per_m=1000, rng=0)
    >>> scan_truth(s, [0.02, 0.03], [0.04, 0.03])["label"]
    'crack'
    >>> scan_truth(s, [0.005, 0.01], [0.01, 0.01])["label"]
    'no_crack'
    """
    a, b = np.asarray(start_uv_m, float), np.asarray(end_uv_m, float)
    out = {"label": "no_crack", "branch": None, "width_m": None, "length_m": None,
           "orientation_rad": None, "distance_m": None, "painted": False}  # fmt: skip
    if not surface.cracks:
        return out
    dists = [
        _segment_polyline_distance(a, b, np.asarray(c.points_m, float)) for c in surface.cracks
    ]
    k = int(np.argmin(dists))
    branch = surface.cracks[k]
    crosses = dists[k] <= branch.width_m / 2
    chord = branch.points_m[-1] - branch.points_m[0]
    out.update(
        branch=k,
        width_m=float(branch.width_m),
        length_m=float(branch.length_m),
        orientation_rad=float(np.mod(np.arctan2(chord[1], chord[0]), np.pi)),
        distance_m=float(dists[k]),
    )
    if crosses and surface.has_groove:
        out["label"] = "crack"
    elif crosses:
        out["painted"] = True
    return out


class EmulatedRig:
    """The emulator behind the online loop's interface.

    Parameters
    ----------
    world : emulator.world.World
        The scene (tile, robot, camera).
    sensor : emulator.finger.FingerSensor
        The mounted finger.
    rng : None, int or numpy.random.Generator
        Random source of the sensor's noise.

    Examples
    --------
    >>> from emulator.finger import FingerSensor, load_params
    >>> from emulator.tiles import build_tile
    >>> from emulator.world import World
    >>> params, setups = load_params()
    >>> with World(build_tile("rig-crack-5mm", px_per_m=1000)) as world:
    ...     rig = EmulatedRig(world, FingerSensor(params, setups["panda"], rng=0), rng=0)
    ...     centre = rig.pixel_to_world([[319.5, 239.5]])[0]
    >>> np.round(centre, 3).tolist()  # the camera looks at the tile's centre
    [0.5, 0.0, 0.005]
    """

    def __init__(self, world, sensor, *, rng=None):
        self.world = world
        self.sensor = sensor
        self.rng = check_rng(rng)

    def render(self) -> np.ndarray:
        """The camera image, (H, W, 3) uint8 RGB."""
        return self.world.render()

    @property
    def px_per_m(self) -> float:
        """Camera pixels per metre on the work surface."""
        return float(self.world.camera.px_per_m)

    @property
    def clock_s(self) -> float:
        """The robot's simulated clock, s."""
        return float(self.world.clock_s)

    def pixel_to_world(self, px) -> np.ndarray:
        """Image points (N, 2) (x, y) px -> world points (N, 3) m on the tile's top face."""
        return self.world.camera.pixel_to_world(px, z_m=self.world.tile_pose.top_z_m)

    def execute(self, plan, *, meta=None) -> RigRun:
        """Run an exploration plan; a scan the robot cannot reach is skipped, with its reason.

        Parameters
        ----------
        plan : cracklib.planning.ExplorationPlan
            In world coordinates (through :meth:`pixel_to_world`).
        meta : dict, optional
            Metadata added to every recording.

        Returns
        -------
        RigRun
        """
        from emulator.acquire import execute_plan

        recs, failures, _, seconds = execute_plan(
            self.world, self.sensor, plan, rng=self.rng, meta=meta, unreachable="skip"
        )
        return RigRun(recs, failures, seconds)

    def truth(self, recording) -> dict:
        """Ground truth of a finished scan, from the tile's geometry."""
        start, end = recording.meta["scan_start_m"], recording.meta["scan_end_m"]
        uv = self.world.tile_pose.world_to_tile(np.array([start, end]))
        return scan_truth(self.world.surface, uv[0], uv[1])


def explore_surface(
    surface,
    tile_pose,
    *,
    detector,
    classify,
    rng=None,
    meta=None,
    threshold: float = 0.5,
    vision_method: str = "paper",
    offset_m: float = 0.015,
    noise_scale: float = 1.0,
):
    """Run the online loop on one surface and label its scans from the geometry.

    The loop (:func:`cracklib.online.explore_scene`) runs on a fresh World with
    a newly mounted panda finger. Afterwards each recording gets, in its
    metadata, its ground truth (:func:`scan_truth`; ``label``) and what vision
    measured of the branch it scanned (``measured``: the branch's length and
    orientation in the tile frame, from its pixels projected through the camera).

    Parameters
    ----------
    surface : emulator.surfaces.Surface
        The tile or board.
    tile_pose : emulator.surfaces.TilePose
        Where it lies.
    detector, classify
        As for :func:`cracklib.online.explore_scene`.
    rng : None, int or numpy.random.Generator
        Random source of the mounting and the sensor noise.
    meta : dict, optional
        Added to every recording (exploration id, modality...).
    threshold, vision_method, offset_m
        As for :func:`cracklib.online.explore_scene`.
    noise_scale : float
        Scale of the finger's white noise (see :func:`emulator.acquire.make_dataset`).

    Returns
    -------
    result : cracklib.online.SceneResult
    recordings : list of Recording
        Every completed scan, labelled.
    """
    from cracklib.geometry import orientation_rad, polyline_length
    from cracklib.online import explore_scene
    from cracklib.recording import Recording
    from emulator.acquire import _noisy_setups
    from emulator.finger import FingerSensor
    from emulator.world import World

    rng = check_rng(rng)
    params, setups = _noisy_setups(float(noise_scale))
    labelled = []
    with World(surface, tile_pose=tile_pose) as world:
        rig = EmulatedRig(world, FingerSensor(params, setups["panda"], rng=rng), rng=rng)
        result = explore_scene(
            rig, detector=detector, classify=classify, threshold=threshold,
            vision_method=vision_method, offset_m=offset_m, meta=meta,
        )  # fmt: skip
        for k, crack in enumerate(result.cracks):
            for rec, p in zip(crack.recordings, crack.proba, strict=True):
                node = int(rec.meta["node_id"])
                branch = crack.graph.branches[node]
                world_pts = rig.pixel_to_world(branch.points_px + crack.offset_px)
                uv = tile_pose.world_to_tile(world_pts)
                truth = rig.truth(rec)
                info = {
                    **rec.meta,
                    "acquisition_id": f"{(meta or {}).get('exploration', 'x')}-d{k}-n{node}",
                    "label": truth["label"],
                    "truth": truth,
                    "measured": {"length_m": polyline_length(uv),
                                 "orientation_rad": orientation_rad(uv[0], uv[-1]),
                                 "online_proba": float(p)},
                }  # fmt: skip
                labelled.append(Recording(rec.t_s, rec.channels, info, rec.pose_m))
    return result, labelled


def modality_runs(*, n_orientations: int, n_multi: int, n_occluded: int, n_painted: int, rng):
    """The paper's three online modalities as a list of surfaces to explore.

    Modality 1: every crack tile at ``n_orientations`` evenly spread yaws (a
    little jitter in yaw and place) and ``n_multi`` random boards of several
    cracks; modality 2: ``n_occluded`` explorations of the occluded tiles;
    modality 3: ``n_painted`` of the painted (groove-less) tiles.

    Parameters
    ----------
    n_orientations, n_multi, n_occluded, n_painted : int
        Counts (>= 0).
    rng : int or numpy.random.Generator
        Random source of the placements and boards.

    Returns
    -------
    list of (modality, tile_id, Surface, TilePose)
    """
    from emulator import scenes
    from emulator.surfaces import TilePose
    from emulator.tiles import build_tile, tile_definition, tile_ids

    for name, n in (("n_orientations", n_orientations), ("n_multi", n_multi),
                    ("n_occluded", n_occluded), ("n_painted", n_painted)):  # fmt: skip
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ValueError(f"'{name}' must be an int >= 0, got {n!r}.")
    rng = check_rng(rng)

    def tile_runs(ids, n, modality):
        runs = []
        for k in range(n):
            tile_id = ids[k % len(ids)]
            s = build_tile(tile_id)
            turn = (k // len(ids)) / max(1, -(-n // len(ids)))
            yaw = 2 * np.pi * turn + rng.uniform(-0.2, 0.2)
            p = TilePose(centre_m=(0.5 + rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02)),
                         yaw_rad=yaw, top_z_m=s.thickness_m, size_m=s.size_m)  # fmt: skip
            runs.append((modality, tile_id, s, p))
        return runs

    kinds = {t: tile_definition(t)["kind"] for t in tile_ids("panda")}
    crack_ids = [t for t, k in kinds.items() if k == "crack"]
    occluded_ids = [t for t, k in kinds.items() if k.startswith("occluded")]
    painted_ids = [t for t, k in kinds.items() if k == "painted"]
    runs = tile_runs(crack_ids, n_orientations * len(crack_ids), MODALITIES[0])
    for k in range(n_multi):
        sc = scenes.random_scene(rng=rng, kind_weights={"board": 1.0})
        runs.append((MODALITIES[0], f"board-{k}", sc.surface, sc.tile_pose))
    runs += tile_runs(occluded_ids, n_occluded, MODALITIES[1])
    runs += tile_runs(painted_ids, n_painted, MODALITIES[2])
    return runs


def run_explorations(runs, *, detector, classify, rng, noise_scale: float = 1.0,
                     progress: bool = True):  # fmt: skip
    """Explore every run of :func:`modality_runs`; the scans and one row per exploration.

    Returns
    -------
    recordings : list of Recording
        Every scan, labelled, with ``exploration``, ``modality`` and ``tile_id``.
    explorations : pandas.DataFrame
        Per exploration: detections, nodes, true and found branches, empty
        crops, skipped scans, robot seconds.
    """
    import pandas as pd
    from tqdm import tqdm

    rng = check_rng(rng)
    online, rows = [], []
    for i, (modality, tile_id, s, p) in enumerate(
        tqdm(runs, desc="explorations", disable=not progress)
    ):
        ex = f"e{i:03d}"
        res, recs = explore_surface(
            s, p, detector=detector, classify=classify, rng=rng, noise_scale=noise_scale,
            meta={"exploration": ex, "modality": modality, "tile_id": tile_id},
        )  # fmt: skip
        online += recs
        rows.append({"exploration": ex, "modality": modality, "tile": tile_id,
                     "detections": len(res.boxes_px), "nodes": res.n_nodes,
                     "true branches": len(s.cracks) if s.has_groove else 0,
                     "branches found": sum(c.n_branches for c in res.cracks),
                     "empty crops": sum(c.note == "empty graph" for c in res.cracks),
                     "skipped scans": sum(len(c.failures) for c in res.cracks),
                     "robot s": res.robot_time_s})  # fmt: skip
    return online, pd.DataFrame(rows)


def load_or_explore(key_params, explore_fn):
    """The online scans from ``data/processed/online-<key>/`` or, on a miss, explored and saved.

    Parameters
    ----------
    key_params : mapping
        Everything that changes the scans (seed, counts, detector key, the
        online classifier's parameters, noise); the emulator's constants
        (finger and tile definitions) are added here.
    explore_fn : callable
        ``explore_fn() -> (recordings, explorations)``, as
        :func:`run_explorations`; called only on a cache miss.

    Returns
    -------
    recordings : list of Recording
    explorations : pandas.DataFrame
    folder : Path
        The cached data set (with ``explorations.parquet`` beside its table).
    """
    from cracklib import io, paths

    params = {
        **dict(key_params),
        "finger_yaml": (paths.ROOT / "emulator" / "finger.yaml").read_text(),
        "tiles_yaml": (paths.SAMPLES / "tiles.yaml").read_text(),
        "format": "online/2",
    }
    key = io.dataset_key(params)
    folder = paths.PROCESSED / f"online-{key}"
    table = folder / "explorations.parquet"
    try:
        if io.read_manifest(folder)["key"] == key and table.is_file():
            return io.read_dataset(folder), io.read_table(table), folder
    except FileNotFoundError:
        pass
    recordings, explorations = explore_fn()
    # The table is written last: a data set without it (a run killed between) is a miss.
    io.write_dataset(folder, recordings, params=params)
    io.write_table(explorations, table)
    return recordings, explorations, folder
