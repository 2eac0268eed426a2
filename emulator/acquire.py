"""Acquisition: run plans on tiles and record the finger's streams.

Two rigs, as in the paper:

``panda``
    The Panda executes scans (vertical approach, start -> end -> start,
    retract) through :class:`emulator.panda.Panda`; the fingertip is pressed
    into the surface by the setup's preload. :func:`run_exploration` runs a
    whole :class:`cracklib.planning.ExplorationPlan`, :func:`run_raster` the
    full-scan baseline.
``rig2020``
    The authors' earlier rig: a Phantom Omni slides the finger back and forth
    over 16 mm at ~3.89 mm/s, under the sensor's own weight only, starting
    5-10 mm from the crack edge, 12 movements per recording
    (:func:`rig2020_movements`).

Each acquisition becomes a :class:`cracklib.recording.Recording` whose
signals come from the finger model reading the tile's maps; the label and
the ground truth are written to the metadata afterwards, from the scan's
geometry, and never reach the sensor. :func:`make_dataset` builds the
training / test sets (~150 acquisitions per class per setup), cached in
``data/raw/`` by their parameters and written atomically.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cracklib._validation import check_option, check_positive, check_rng
from cracklib.recording import CHANNELS, Recording

__all__ = [
    "Acquisition",
    "DATASET_SETUPS",
    "dataset_folder",
    "load_or_make_dataset",
    "make_dataset",
    "record_scan",
    "rig2020_movements",
    "run_exploration",
    "run_raster",
]

DATASET_SETUPS = ("panda", "rig2020")
#: Half-length of a training scan across a crack, m (the planner's default offset).
SCAN_HALF_LENGTH_M = 0.015
#: Approach height above the scan start, m (as cracklib.planning.TimeModel).
APPROACH_HEIGHT_M = 0.04
#: Vertical speed of approach and retract, m/s.
VERTICAL_SPEED_M_S = 0.005
#: Settling dwell after touch-down, s.
DWELL_S = 2.0
#: Acquisitions per tile placement and sensor mounting (a "session").
PANDA_SESSION = 6
#: The 2020 rig: stroke, speed, movements per recording, start from the crack edge.
RIG_STROKE_M = 0.016
RIG_MOVEMENTS = 12
RIG_START_M = (0.005, 0.010)
#: Phases of a scan that are recorded (the finger is in contact).
RECORDED_PHASES = ("dwell", "forward", "backward")


@dataclass(frozen=True, eq=False)
class Acquisition:
    """What a run on the robot produced.

    Attributes
    ----------
    recordings : tuple of Recording
        One per scan, in execution order.
    trajectory : emulator.panda.Trajectory
        The robot's whole log (tip path at 400 Hz, joints at a coarser rate).
    robot_time_s : float
        Simulated robot time of the run, s.
    """

    recordings: tuple
    trajectory: object
    robot_time_s: float


def _heading_in_tile(pose, yaw_rad: float) -> float:
    d = pose.direction_to_tile([[np.cos(yaw_rad), np.sin(yaw_rad)]])[0]
    return float(np.arctan2(d[1], d[0]))


def _recording(world, sensor, trajectory, *, rng, meta: dict) -> Recording:
    pose = world.tile_pose
    uv = pose.world_to_tile(trajectory.tip_m)
    z = trajectory.tip_m[:, 2] - pose.top_z_m
    yaw = float(np.asarray(trajectory.yaw_rad).reshape(-1)[0])
    out = sensor.measure(
        world.surface,
        t_s=trajectory.t_s,
        tip_uv_m=uv,
        tip_z_m=z,
        rng=rng,
        heading_rad=_heading_in_tile(pose, yaw),
    )
    keep = np.isin(trajectory.phase, RECORDED_PHASES)
    base = {
        "sample_rate_hz": float(sensor.params.sample_rate_hz),
        "units": "adc_counts",
        "setup": sensor.setup.name,
        "surface_id": world.surface.surface_id,
    }
    return Recording(
        out["t_s"][keep],
        {c: out[c][keep].astype(float) for c in CHANNELS},
        {**base, **meta},
        trajectory.tip_m[keep],
    )


def record_scan(world, sensor, *, start_m, end_m, rng=None, meta=None):
    """One scan on the Panda: approach, dwell, start -> end -> start, retract.

    Parameters
    ----------
    world : emulator.world.World
        The scene (with its robot).
    sensor : emulator.finger.FingerSensor
        The mounted finger (its setup gives the contact height and speed).
    start_m, end_m : (3,) array_like of float
        Scan start and end, world m; their z is replaced by the tile top plus
        the setup's commanded tip height (the preload).
    rng : None, int or numpy.random.Generator
        Random source of the sensor's noise.
    meta : dict, optional
        Metadata for the recording (ids, label, truth).

    Returns
    -------
    recording : Recording
        The in-contact part (dwell and both passes).
    trajectory : emulator.panda.Trajectory
        The robot's log of the scan.
    """
    rng = check_rng(rng)
    z = world.tile_pose.top_z_m + sensor.setup.scan_tip_z_m
    start = np.array([*np.asarray(start_m, float)[:2], z])
    end = np.array([*np.asarray(end_m, float)[:2], z])
    speed = sensor.setup.scan_speed_m_s
    traj = world.panda.scan(
        APPROACH_HEIGHT_M, start, end, scan_speed_m_s=speed,
        vertical_speed_m_s=VERTICAL_SPEED_M_S, dwell_s=DWELL_S,
    )  # fmt: skip
    info = {
        "scan_start_m": start.tolist(),
        "scan_end_m": end.tolist(),
        "speed_m_s": float(speed),
        **(meta or {}),
    }
    return _recording(world, sensor, traj, rng=rng, meta=info), traj


def run_exploration(world, sensor, plan, *, rng=None, meta=None, progress=False) -> Acquisition:
    """Execute an exploration plan: travel, then scan each node in the plan's order.

    Parameters
    ----------
    world : emulator.world.World
        The scene.
    sensor : emulator.finger.FingerSensor
        The mounted finger.
    plan : cracklib.planning.ExplorationPlan
        From :func:`cracklib.planning.plan_exploration`, in world coordinates
        (e.g. through the camera's ``pixel_to_world``).
    rng : None, int or numpy.random.Generator
        Random source of the sensor.
    meta : dict, optional
        Metadata added to every recording.
    progress : bool
        Show a progress bar over the scans.

    Returns
    -------
    Acquisition
        One recording per scan (``node_id`` = the node's index in the plan's
        nodes), the robot log and the robot time, travel included.
    """
    from tqdm import tqdm

    from emulator.panda import Trajectory

    rng = check_rng(rng)
    t0 = world.clock_s
    parts, recs = [], []
    z_travel = world.tile_pose.top_z_m + sensor.setup.scan_tip_z_m + APPROACH_HEIGHT_M
    here = None
    for scan in tqdm(plan.scans, desc="scans", disable=not progress, mininterval=2.0):
        above = np.array([*scan.start_m[:2], z_travel])
        if here is not None:
            parts.append(
                world.panda.travel(here, above, speed_m_s=plan.time_model.travel_speed_m_s)
            )
        info = {"acquisition_id": f"node-{scan.node_index}", "node_id": int(scan.node_index)}
        rec, traj = record_scan(
            world, sensor, start_m=scan.start_m, end_m=scan.end_m, rng=rng,
            meta={**info, **(meta or {})},
        )  # fmt: skip
        recs.append(rec)
        parts.append(traj)
        here = above
    log = Trajectory.concat(parts) if parts else None
    return Acquisition(tuple(recs), log, world.clock_s - t0)


def run_raster(world, sensor, raster, *, rng=None) -> Acquisition:
    """Execute the raster baseline: touch down once, meander over the lines, lift.

    Parameters
    ----------
    world : emulator.world.World
        The scene.
    sensor : emulator.finger.FingerSensor
        The mounted finger.
    raster : cracklib.planning.RasterPlan
        Lines in world coordinates (``origin_m`` at the tile's corner).
    rng : None, int or numpy.random.Generator
        Random source of the sensor.

    Returns
    -------
    Acquisition
        One recording of the whole contact path, the robot log and time.
    """
    from emulator.panda import Trajectory

    rng = check_rng(rng)
    t0 = world.clock_s
    z = world.tile_pose.top_z_m + sensor.setup.scan_tip_z_m
    speed = sensor.setup.scan_speed_m_s
    pts = raster.lines_m.reshape(-1, 3).copy()
    pts[:, 2] = z
    lift = np.array([0.0, 0.0, APPROACH_HEIGHT_M])
    panda = world.panda
    parts = [panda.travel(pts[0] + lift, pts[0], speed_m_s=VERTICAL_SPEED_M_S)]
    parts += [panda.travel(a, b, speed_m_s=speed) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    parts.append(panda.travel(pts[-1], pts[-1] + lift, speed_m_s=VERTICAL_SPEED_M_S))
    traj = Trajectory.concat(parts)
    pose = world.tile_pose
    out = sensor.measure(
        world.surface, t_s=traj.t_s, tip_uv_m=pose.world_to_tile(traj.tip_m),
        tip_z_m=traj.tip_m[:, 2] - pose.top_z_m, rng=rng,
    )  # fmt: skip
    rec = Recording(
        out["t_s"],
        {c: out[c].astype(float) for c in CHANNELS},
        {"acquisition_id": "raster", "setup": sensor.setup.name,
         "surface_id": world.surface.surface_id, "units": "adc_counts",
         "sample_rate_hz": float(sensor.params.sample_rate_hz)},
        traj.tip_m,
    )  # fmt: skip
    return Acquisition((rec,), traj, world.clock_s - t0)


def rig2020_movements(
    surface, sensor, *, start_u_m: float, v_m: float, rng=None, n_movements: int = RIG_MOVEMENTS
):
    """One recording of the 2020 rig: periodic sliding along +u and back.

    Parameters
    ----------
    surface : emulator.surfaces.Surface
        The surface (its crack runs along v).
    sensor : emulator.finger.FingerSensor
        A finger mounted on the ``rig2020`` setup (weight-only contact).
    start_u_m, v_m : float
        Where each movement starts, tile frame m.
    rng : None, int or numpy.random.Generator
        Random source of the sensor.
    n_movements : int
        Back-and-forth movements (the rig: 12 per recording).

    Returns
    -------
    list of (t_s, streams) tuples
        One per movement: sample times (s) and the four channels, cut from
        one continuous recording so drift and mounting carry over.
    """
    from emulator.finger import line_trajectory

    rng = check_rng(rng)
    speed = sensor.setup.scan_speed_m_s
    start = np.array([start_u_m, v_m])
    end = start + np.array([RIG_STROKE_M, 0.0])
    t1, uv1, z1 = line_trajectory(start, end, speed_m_s=speed, tip_z_m=0.0, return_pass=True)
    period = t1[-1] + 1.0 / sensor.params.sample_rate_hz
    n1 = len(t1)
    t = np.concatenate([t1 + k * period for k in range(n_movements)])
    uv = np.tile(uv1, (n_movements, 1))
    z = np.tile(z1, n_movements)
    out = sensor.measure(surface, t_s=t, tip_uv_m=uv, tip_z_m=z, rng=rng, heading_rad=0.0)
    pieces = []
    for k in range(n_movements):
        sl = slice(k * n1, (k + 1) * n1)
        pieces.append((out["t_s"][sl], {c: out[c][sl].astype(float) for c in CHANNELS}, uv[sl]))
    return pieces


# ---------------------------------------------------------------------------
# Data sets
# ---------------------------------------------------------------------------
def _panda_scan_geometry(surface, rng, *, positive: bool):
    """A scan across a random crack point (positive) or anywhere (negative), tile frame."""
    size = np.array(surface.size_m)
    margin = SCAN_HALF_LENGTH_M + 0.004
    for _ in range(200):
        if positive:
            lengths = np.array([b.length_m for b in surface.cracks])
            k = int(rng.choice(len(lengths), p=lengths / lengths.sum()))
            pts = np.asarray(surface.cracks[k].points_m, float)
            seg = np.hypot(*np.diff(pts, axis=0).T)
            cum = np.concatenate([[0.0], np.cumsum(seg)])
            s = rng.uniform(0.2, 0.8) * cum[-1]
            i = int(np.clip(np.searchsorted(cum, s) - 1, 0, len(seg) - 1))
            tangent = (pts[i + 1] - pts[i]) / max(seg[i], 1e-12)
            centre = pts[i] + tangent * (s - cum[i])
            normal = np.array([-tangent[1], tangent[0]]) * rng.choice([-1.0, 1.0])
            truth = {"branch": k, "width_m": float(surface.cracks[k].width_m),
                     "crossing_uv_m": centre.tolist()}  # fmt: skip
        else:
            centre = rng.uniform(margin, size - margin)
            a = rng.uniform(0, 2 * np.pi)
            normal = np.array([np.cos(a), np.sin(a)])
            truth = {}
        start, end = centre - SCAN_HALF_LENGTH_M * normal, centre + SCAN_HALF_LENGTH_M * normal
        if np.all((start > 0.002) & (start < size - 0.002) & (end > 0.002) & (end < size - 0.002)):
            return start, end, truth
    raise RuntimeError(f"no scan fits on surface {surface.surface_id!r}")


def _noisy_setups(noise_scale: float):
    """The finger's constants, with every setup's white noise scaled by ``noise_scale``."""
    import dataclasses

    from emulator.finger import load_params

    params, setups = load_params()
    if noise_scale != 1.0:
        setups = {
            k: dataclasses.replace(
                v, noise_sd_counts=tuple(noise_scale * x for x in v.noise_sd_counts)
            )
            for k, v in setups.items()
        }
    return params, setups


def _panda_dataset(n_per_class, rng, px_per_m, progress, noise_scale=1.0):
    from tqdm import tqdm

    from emulator.finger import FingerSensor
    from emulator.surfaces import TilePose
    from emulator.tiles import build_tile, tile_definition, tile_ids
    from emulator.world import World

    params, setups = _noisy_setups(noise_scale)
    ids = tile_ids("panda")
    pos = [t for t in ids if tile_definition(t)["kind"] == "crack"]
    neg = [t for t in ids if tile_definition(t)["kind"] in ("flat", "bumpy")]
    recs = []
    bar = tqdm(
        total=2 * n_per_class, desc="panda data set", unit="scan",
        disable=not progress, mininterval=2.0,
    )  # fmt: skip
    for label, pool in (("crack", pos), ("no_crack", neg)):
        done, session = 0, 0
        while done < n_per_class:
            tile_id = pool[session % len(pool)]
            surface = build_tile(tile_id, px_per_m=px_per_m)
            pose = TilePose(
                centre_m=(0.5 + rng.uniform(-0.03, 0.03), rng.uniform(-0.05, 0.05)),
                yaw_rad=rng.uniform(-np.pi, np.pi),
                top_z_m=surface.thickness_m,
                size_m=surface.size_m,
            )
            sensor = FingerSensor(params, setups["panda"], rng=rng)
            per_session = min(PANDA_SESSION, -(-n_per_class // len(pool)))  # spread over tiles
            with World(surface, tile_pose=pose) as world:
                for _ in range(min(per_session, n_per_class - done)):
                    start_uv, end_uv, truth = _panda_scan_geometry(
                        surface, rng, positive=label == "crack"
                    )
                    start, end = pose.tile_to_world(np.vstack([start_uv, end_uv]))
                    meta = {
                        "acquisition_id": f"panda-{label}-{done:04d}",
                        "label": label, "tile_id": tile_id, "session": session,
                        "tile_pose": {"centre_m": list(pose.centre_m), "yaw_rad": pose.yaw_rad},
                        "truth": {"kind": surface.kind, **truth},
                    }  # fmt: skip
                    rec, _ = record_scan(
                        world, sensor, start_m=start, end_m=end, rng=rng, meta=meta
                    )
                    recs.append(rec)
                    done += 1
                    bar.update()
            session += 1
    bar.close()
    return recs


def _rig2020_dataset(n_per_class, rng, px_per_m, progress, noise_scale=1.0):
    from tqdm import tqdm

    from emulator.finger import FingerSensor
    from emulator.tiles import build_tile, tile_definition, tile_ids

    params, setups = _noisy_setups(noise_scale)
    ids = tile_ids("rig2020")
    pos = [t for t in ids if tile_definition(t)["kind"] == "crack"]
    neg = [t for t in ids if tile_definition(t)["kind"] != "crack"]
    recs = []
    bar = tqdm(
        total=2 * n_per_class, desc="rig2020 data set", unit="movement", disable=not progress
    )
    for label, pool in (("crack", pos), ("no_crack", neg)):
        done, recording = 0, 0
        while done < n_per_class:
            tile_id = pool[recording % len(pool)]
            surface = build_tile(tile_id, px_per_m=px_per_m)
            size = np.array(surface.size_m)
            width = surface.cracks[0].width_m if surface.cracks else 0.0
            edge = size[0] / 2 - width / 2
            start_u = edge - rng.uniform(*RIG_START_M)
            v = rng.uniform(0.2, 0.8) * size[1]
            sensor = FingerSensor(params, setups["rig2020"], rng=rng)  # re-mounted per recording
            # Small sets take fewer movements per recording, to cover every surface.
            n = min(RIG_MOVEMENTS, -(-n_per_class // len(pool)), n_per_class - done)
            for k, (t, chans, uv) in enumerate(
                rig2020_movements(
                    surface, sensor, start_u_m=start_u, v_m=v, rng=rng, n_movements=n
                )
            ):
                meta = {
                    "acquisition_id": f"rig2020-{label}-{done:04d}",
                    "label": label, "tile_id": tile_id, "session": recording, "movement": k,
                    "sample_rate_hz": float(params.sample_rate_hz), "units": "adc_counts",
                    "setup": "rig2020", "surface_id": surface.surface_id, "pose_frame": "tile",
                    "speed_m_s": float(sensor.setup.scan_speed_m_s),
                    "truth": {"kind": surface.kind, "width_m": float(width)},
                }  # fmt: skip
                pose = np.column_stack([uv, np.zeros(len(uv))])
                recs.append(Recording(t - t[0], chans, meta, pose))
                done += 1
                bar.update()
            recording += 1
    bar.close()
    return recs


def make_dataset(setup: str, *, n_per_class: int = 150, seed=0, px_per_m: float = 4000.0,
                 noise_scale: float = 1.0, progress: bool = False) -> list:  # fmt: skip
    """Generate a labelled data set of one setup (no caching; see :func:`load_or_make_dataset`).

    Parameters
    ----------
    setup : {'panda', 'rig2020'}
        ``'panda'``: scans across random points of the 9 crack tiles
        (positive) and anywhere on the flat and bumpy tiles (negative), each
        session a new random placement and rotation of the tile and a new
        mounting of the sensor. ``'rig2020'``: movements of the 2020 rig over
        the cracks 1-10 mm wide (positive) and the flat, bump and wavy
        surfaces (negative), a new mounting per recording of 12 movements.
    n_per_class : int
        Acquisitions per class (the paper: ~150).
    seed : None, int or numpy.random.Generator
        Random source: the same seed gives the same data set.
    px_per_m : float
        Resolution of the tiles' maps.
    noise_scale : float
        Multiplies the white noise of every channel (``noise_sd_counts`` in
        ``emulator/finger.yaml``; 1 is the documented sensor, 0 none). The
        knob of a noise-level grid (``python -m cracklib batch``).
    progress : bool
        Show a progress bar.

    Returns
    -------
    list of Recording
        Labels in ``meta['label']`` (``'crack'`` / ``'no_crack'``), ground truth
        in ``meta['truth']``.
    """
    check_option("setup", setup, DATASET_SETUPS)
    if isinstance(n_per_class, bool) or not isinstance(n_per_class, int) or n_per_class < 1:
        raise ValueError(f"'n_per_class' must be an int >= 1, got {n_per_class!r}.")
    check_positive("px_per_m", px_per_m)
    check_positive("noise_scale", noise_scale, allow_zero=True)
    rng = check_rng(seed)
    build = _panda_dataset if setup == "panda" else _rig2020_dataset
    return build(n_per_class, rng, px_per_m, progress, float(noise_scale))


def dataset_folder(setup: str, params: dict):
    """``data/raw/<setup>-<key>``: where a data set with these parameters lives."""
    from cracklib import io, paths

    return paths.RAW / f"{setup}-{io.dataset_key(params)}"


def load_or_make_dataset(setup: str, *, n_per_class: int = 150, seed: int = 0,
                         px_per_m: float = 4000.0, noise_scale: float = 1.0,
                         progress: bool = False) -> list:  # fmt: skip
    """A data set from ``data/raw/`` if one with the same parameters exists, else made and saved.

    The cache key covers the parameters, the finger's YAML and the tile
    definitions, so changing the physics regenerates the data. Writing is
    atomic (:func:`cracklib.io.write_dataset`).
    """
    from cracklib import io, paths

    if not isinstance(seed, int) or isinstance(seed, bool):
        raise TypeError(f"'seed' must be an int for a cached data set, got {type(seed).__name__}.")
    params = {
        "setup": setup, "n_per_class": n_per_class, "seed": seed, "px_per_m": px_per_m,
        "finger_yaml": (paths.ROOT / "emulator" / "finger.yaml").read_text(),
        "tiles_yaml": (paths.SAMPLES / "tiles.yaml").read_text(),
        "version": 1,
    }  # fmt: skip
    if noise_scale != 1.0:  # the documented sensor keeps its cache key
        params["noise_scale"] = float(noise_scale)
    folder = dataset_folder(setup, params)
    try:
        if io.read_manifest(folder)["key"] == io.dataset_key(params):
            return io.read_dataset(folder)
    except FileNotFoundError:
        pass
    recs = make_dataset(setup, n_per_class=n_per_class, seed=seed, px_per_m=px_per_m,
                        noise_scale=noise_scale, progress=progress)  # fmt: skip
    io.write_dataset(folder, recs, params=params)
    return recs


def write_sample_recordings(folder, *, n_per_class: int = 10, seed: int = 0):
    """Write the example recordings folder (``data/samples/recordings``).

    ``n_per_class`` scans per class of each setup (panda, rig2020), in the
    collaborators' format of :func:`cracklib.io.load_recordings`, gzipped.
    Regenerate with ``python -c "from emulator.acquire import
    write_sample_recordings as w; w('data/samples/recordings')"``.
    """
    from cracklib import io

    recs = []
    for setup in DATASET_SETUPS:
        recs += make_dataset(setup, n_per_class=n_per_class, seed=seed)
    return io.write_recordings(folder, recs, compress=True)
