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

Each acquisition becomes a :class:`cracklib.types.Recording` whose
signals come from the finger model reading the tile's maps; the label and
the ground truth are written to the metadata afterwards, from the scan's
geometry, and never reach the sensor. :func:`make_dataset` builds the
training / test sets (~150 acquisitions per class per setup); the pipeline
keeps them in ``data/raw/`` (:func:`cracklib.pipeline.datasets.load_or_make_dataset`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cracklib.check import check_int, check_option, check_positive, check_rng
from cracklib.types import CHANNELS, Recording

__all__ = [
    "Acquisition",
    "CONTACT_PHASES",
    "DATASET_SETUPS",
    "ScanNoise",
    "emulate_palermo2020",
    "execute_plan",
    "make_dataset",
    "measure_path",
    "record_scan",
    "rig2020_movements",
    "run_exploration",
    "run_raster",
    "scan_height_m",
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
#: Phases in which the finger must touch the surface (the physical audit's contact phase).
CONTACT_PHASES = ("dwell", "forward", "backward")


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


def scan_height_m(sensor, *, top_z_m: float = 0.0) -> float:
    """The commanded tip height while scanning: the one rule every path uses.

    ``top_z_m`` (the surface's top face, world m; 0 in the tile frame) plus the
    setup's :attr:`~emulator.finger.SetupParams.scan_tip_z_m` (pressed: minus
    the preload; weight: the middle of the slide's free travel, so the finger
    rests on the surface under its weight).
    """
    return float(top_z_m) + float(sensor.setup.scan_tip_z_m)


def measure_path(surface, sensor, *, t_s, tip_uv_m, tip_z_m, phase, rng, meta,
                 heading_rad=None, pose_m=None, keep=RECORDED_PHASES,
                 contact=CONTACT_PHASES) -> Recording:  # fmt: skip
    """Read the finger along a path and keep the in-contact part: every path comes here.

    Parameters
    ----------
    surface : emulator.surfaces.Surface
        What the finger touches.
    sensor : emulator.finger.FingerSensor
        The mounted finger.
    t_s : (T,) array_like of float
        Sample times, s.
    tip_uv_m : (T, 2) array_like of float
        Tip positions in the tile frame, m.
    tip_z_m : (T,) array_like of float
        Commanded tip height above the top face, m (from :func:`scan_height_m`
        wherever the finger scans).
    phase : (T,) array_like of str
        Phase of each sample (``'approach'``, ``'dwell'``, ``'forward'``,
        ``'backward'``, ``'retract'``, ``'travel'``).
    rng : numpy.random.Generator
        Random source of the sensor.
    meta : dict
        The recording's metadata (the sensor's sample rate, units, setup,
        surface id and kind, and the contact diagnostics ``physics`` are
        added).
    heading_rad : float, optional
        The finger's y axis in the tile frame (see
        :meth:`~emulator.finger.FingerSensor.measure`).
    pose_m : (T, 3) array_like of float, optional
        The pose to store (world m); default the tile-frame path with z.
    keep, contact : tuple of str
        Phases recorded, and phases in which the finger must touch (the
        contact diagnostics of ``meta['physics']``, see
        :func:`emulator.audit.physics_summary`).

    Returns
    -------
    Recording
    """
    from emulator.audit import physics_summary

    phase = np.asarray(phase)
    out = sensor.measure(
        surface, t_s=t_s, tip_uv_m=tip_uv_m, tip_z_m=tip_z_m, rng=rng, heading_rad=heading_rad
    )
    kept = np.isin(phase, keep)
    if pose_m is None:
        pose_m = np.column_stack([np.asarray(tip_uv_m, float), np.asarray(tip_z_m, float)])
    base = {
        "sample_rate_hz": float(sensor.params.sample_rate_hz),
        "units": "adc_counts",
        "setup": sensor.setup.name,
        "surface_id": surface.surface_id,
        "surface_kind": surface.kind,  # metadata for the audit; the sensor never reads it
    }
    physics = physics_summary(out, np.isin(phase, contact))
    return Recording(
        out["t_s"][kept],
        {c: out[c][kept].astype(float) for c in CHANNELS},
        {**base, **meta, "physics": physics},
        np.asarray(pose_m, float)[kept],
    )


def _recording(world, sensor, trajectory, *, rng, meta: dict, phase=None) -> Recording:
    """A Panda trajectory in the world -> the recording of its contact phases."""
    pose = world.tile_pose
    yaw = float(np.asarray(trajectory.yaw_rad).reshape(-1)[0])
    return measure_path(
        world.surface, sensor, t_s=trajectory.t_s, tip_uv_m=pose.world_to_tile(trajectory.tip_m),
        tip_z_m=trajectory.tip_m[:, 2] - pose.top_z_m,
        phase=trajectory.phase if phase is None else phase, rng=rng, meta=meta,
        heading_rad=_heading_in_tile(pose, yaw), pose_m=trajectory.tip_m,
    )  # fmt: skip


def record_scan(world, sensor, *, start_m, end_m, rng=None, meta=None):
    """One scan on the Panda: approach, dwell, start -> end -> start, retract.

    Parameters
    ----------
    world : emulator.world.World
        The scene (with its robot).
    sensor : emulator.finger.FingerSensor
        The mounted finger (its setup gives the contact height and speed).
    start_m, end_m : (3,) array_like of float
        Scan start and end, world m; their z is replaced by
        :func:`scan_height_m` (the tile top minus the preload).
    rng : None, int or numpy.random.Generator
        Random source of the sensor's noise.
    meta : dict, optional
        Metadata for the recording (ids, label, truth).

    Returns
    -------
    recording : Recording
        The in-contact part (dwell and both passes), with ``meta['physics']``.
    trajectory : emulator.panda.Trajectory
        The robot's log of the scan.
    """
    rng = check_rng(rng)
    z = scan_height_m(sensor, top_z_m=world.tile_pose.top_z_m)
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


#: Resolution of the scan line that keys a scan's noise stream, m (1 um).
NOISE_KEY_RESOLUTION_M = 1e-6


class ScanNoise:
    """Each scan's own noise stream, keyed by where the scan goes: paired comparisons.

    A real finger's noise in one scan does not depend on which scans the robot
    made before it. Drawing every scan from one generator in scan order would
    make it so: a vision change that adds or drops one scan would give every
    later scan other noise, and two versions of the loop could then only be
    compared through their noise. Here one root is drawn from ``rng`` when the
    source is made; a scan's generator is then seeded by the root, its line
    (start and end in the plane, to :data:`NOISE_KEY_RESOLUTION_M`) and how many
    times this source has already scanned that line (a repeat is a new draw).

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Where the root comes from (one draw).

    Examples
    --------
    >>> a, b = ScanNoise(0), ScanNoise(0)
    >>> x = a.generator([0.5, 0.0, 0.01], [0.52, 0.0, 0.01]).normal()
    >>> _ = b.generator([0.1, 0.1, 0.01], [0.12, 0.1, 0.01])  # another scan first
    >>> bool(x == b.generator([0.5, 0.0, 0.01], [0.52, 0.0, 0.01]).normal())
    True
    >>> bool(x == a.generator([0.5, 0.0, 0.01], [0.52, 0.0, 0.01]).normal())  # a repeat
    False
    """

    def __init__(self, rng=None):
        self.root = int(check_rng(rng).integers(2**63))
        self._seen: dict[bytes, int] = {}

    def __repr__(self) -> str:
        return f"ScanNoise(root={self.root}, scans={sum(self._seen.values())})"

    def generator(self, start_m, end_m) -> np.random.Generator:
        """The noise stream of the next scan from ``start_m`` to ``end_m`` (world m; z ignored)."""
        import hashlib

        ends = [np.atleast_1d(np.asarray(p, float))[:2] for p in (start_m, end_m)]
        line = np.concatenate(ends)
        if line.shape != (4,) or not np.all(np.isfinite(line)):
            raise ValueError(
                f"'start_m' and 'end_m' must be finite points with x and y, got {start_m!r}, "
                f"{end_m!r}."
            )
        key = np.round(line / NOISE_KEY_RESOLUTION_M).astype(np.int64).tobytes()
        repeat = self._seen.get(key, 0)
        self._seen[key] = repeat + 1
        digest = int.from_bytes(hashlib.blake2b(key, digest_size=8).digest(), "little")
        return np.random.default_rng(np.random.SeedSequence([self.root, digest, repeat]))


#: What a plan's loop does with a scan the robot cannot reach.
UNREACHABLE_POLICIES = ("skip", "raise")


def execute_plan(world, sensor, plan, *, rng=None, meta=None, unreachable: str = "skip",
                 progress: bool = False):  # fmt: skip
    """Execute an exploration plan: travel, then scan each node in the plan's order.

    The one loop behind :func:`run_exploration` and
    :meth:`emulator.rig.EmulatedRig.execute`.

    Parameters
    ----------
    world : emulator.world.World
        The scene.
    sensor : emulator.finger.FingerSensor
        The mounted finger.
    plan : cracklib.planning.ExplorationPlan
        In world coordinates.
    rng : None, int, numpy.random.Generator or ScanNoise
        Random source of the sensor: each scan draws its noise from its own
        stream, keyed by its line (:class:`ScanNoise`; a generator or seed is
        made into one), so a scan's noise does not depend on the scans before it.
    meta : dict, optional
        Metadata added to every recording.
    unreachable : {'skip', 'raise'}
        A scan the robot cannot reach: skipped and reported in ``failures``
        (the robot stays where it was), or the error raised.
    progress : bool
        Show a progress bar over the scans.

    Returns
    -------
    recordings : tuple of Recording
        One per completed scan (``node_id`` = the node's index).
    failures : tuple of dict
        ``{'node_id', 'reason'}`` per skipped scan.
    trajectory : emulator.panda.Trajectory or None
        The robot's log of the completed moves.
    robot_time_s : float
        Simulated robot time, s (travel included).
    """
    from cracklib.progress import progress_bar as tqdm
    from emulator.panda import Trajectory, UnreachableError

    check_option("unreachable", unreachable, UNREACHABLE_POLICIES)
    noise = rng if isinstance(rng, ScanNoise) else ScanNoise(rng)
    t0 = world.clock_s
    z_travel = scan_height_m(sensor, top_z_m=world.tile_pose.top_z_m) + APPROACH_HEIGHT_M
    parts, recs, failures, here = [], [], [], None
    for scan in tqdm(plan.scans, desc="scans", disable=not progress, mininterval=2.0):
        above = np.array([*scan.start_m[:2], z_travel])
        info = {"acquisition_id": f"node-{scan.node_index}", "node_id": int(scan.node_index)}
        try:
            moves = []
            if here is not None:
                moves.append(
                    world.panda.travel(here, above, speed_m_s=plan.time_model.travel_speed_m_s)
                )
            rec, traj = record_scan(
                world, sensor, start_m=scan.start_m, end_m=scan.end_m,
                rng=noise.generator(scan.start_m, scan.end_m), meta={**info, **(meta or {})},
            )  # fmt: skip
        except UnreachableError as exc:
            if unreachable == "raise":
                raise
            failures.append({"node_id": int(scan.node_index), "reason": str(exc)})
            continue
        parts += [*moves, traj]
        recs.append(rec)
        here = above
    log = Trajectory.concat(parts) if parts else None
    return tuple(recs), tuple(failures), log, world.clock_s - t0


def run_exploration(world, sensor, plan, *, rng=None, meta=None, progress=False) -> Acquisition:
    """Execute an exploration plan; an unreachable scan raises (see :func:`execute_plan`).

    Returns
    -------
    Acquisition
        One recording per scan (``node_id`` = the node's index in the plan's
        nodes), the robot log and the robot time, travel included.
    """
    recs, _, log, seconds = execute_plan(
        world, sensor, plan, rng=rng, meta=meta, unreachable="raise", progress=progress
    )
    return Acquisition(recs, log, seconds)


def run_raster(world, sensor, raster, *, rng=None) -> Acquisition:
    """Execute the raster baseline: touch down once, meander over the lines, lift.

    Parameters
    ----------
    world : emulator.world.World
        The scene.
    sensor : emulator.finger.FingerSensor
        The mounted finger.
    raster : cracklib.planning.RasterPlan
        Lines in world coordinates (``origin_m`` at the tile's corner); their
        height is replaced by :func:`scan_height_m`.
    rng : None, int or numpy.random.Generator
        Random source of the sensor.

    Returns
    -------
    Acquisition
        One recording of the whole contact path (the lines), the robot log and time.
    """
    from emulator.panda import Trajectory

    rng = check_rng(rng)
    t0 = world.clock_s
    z = scan_height_m(sensor, top_z_m=world.tile_pose.top_z_m)
    speed = sensor.setup.scan_speed_m_s
    pts = raster.lines_m.reshape(-1, 3).copy()
    pts[:, 2] = z
    lift = np.array([0.0, 0.0, APPROACH_HEIGHT_M])
    panda = world.panda
    parts = [panda.travel(pts[0] + lift, pts[0], speed_m_s=VERTICAL_SPEED_M_S)]
    parts += [panda.travel(a, b, speed_m_s=speed) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    parts.append(panda.travel(pts[-1], pts[-1] + lift, speed_m_s=VERTICAL_SPEED_M_S))
    names = ["approach"] + ["forward"] * (len(parts) - 2) + ["retract"]
    phase = np.concatenate(
        [np.full(p.n_samples, n, dtype="<U8") for p, n in zip(parts, names, strict=True)]
    )
    traj = Trajectory.concat(parts)
    info = {"acquisition_id": "raster", "speed_m_s": float(speed)}
    rec = _recording(world, sensor, traj, rng=rng, meta=info, phase=phase)
    return Acquisition((rec,), traj, world.clock_s - t0)


def _slide_positions(sensor, surface, u_set, v_m):
    """Where the tip really is along a weight-mode slide driven through a compliant servo.

    Quasi-static: the rig's position servo pulls the tip towards the set point
    with ``drive_stiffness_n_per_m`` plus its integral term, which in steady
    sliding carries the kinetic friction (``mu_k W``), so on a flat face the tip
    follows the set point. What is left for the spring is the contact slope's
    push ``W dc/du`` and the static excess ``(mu_s - mu_k) W`` that holds a
    tip at rest. The tip lags while the slope resists (climbing out of a
    groove, up a bump) and slips forward at once where the balance has no
    nearby solution (over the crest, over the rim): the stick-slip steps of the
    real rig's x trace. Stiffness 0: the tip follows the set point.
    """
    k = sensor.setup.drive_stiffness_n_per_m
    if k == 0:
        return np.asarray(u_set, float)
    p = sensor.params
    w = sensor.setup.weight_n
    lo, hi = float(np.min(u_set)) - 0.01, float(np.max(u_set)) + 0.01
    step = 2.5e-5
    grid = np.arange(lo, hi, step)
    _, grad = sensor.contact_profile(surface, np.column_stack([grid, np.full(len(grid), v_m)]))
    tan_max = math.tan(math.radians(p.max_contact_angle_deg))
    push = (w * np.clip(grad[:, 0], -tan_max, tan_max)).tolist()  # slope's force against +u
    excess = (p.friction_static - p.friction_kinetic) * w
    u = np.empty(len(u_set))
    j = int(np.clip(round((float(u_set[0]) - lo) / step), 0, len(grid) - 1))
    stuck = True
    for i, target in enumerate(np.asarray(u_set, float).tolist()):
        net = k * (target - (lo + j * step)) - push[j]
        if abs(net) > (excess if stuck else 0.0):
            # Slide that way until the spring balances the slope again.
            d = 1 if net > 0 else -1
            while (
                0 < j < len(grid) - 1
                and d * (k * (target - (lo + (j + d) * step)) - push[j + d]) > 0
            ):
                j += d
            stuck = False
        else:
            stuck = True
        u[i] = lo + j * step
    return u


def rig2020_movements(
    surface, sensor, *, start_u_m: float, v_m: float, rng=None, n_movements: int = RIG_MOVEMENTS
):
    """One recording of the 2020 rig: periodic sliding along +u and back.

    The Phantom Omni's set point slides at the setup's speed over
    :data:`RIG_STROKE_M` and back; the finger rests on the surface under its
    weight (tip height from :func:`scan_height_m`, the same rule as every
    path) and the tip's position follows the set point through the servo's
    compliance (:func:`_slide_positions`: stick-slip at edges and slopes).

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
    list of Recording
        One per movement, cut from one continuous measurement so drift and
        mounting carry over: times from 0 at the movement's start, pose the
        tip's (u, v, z) in the tile frame, ``meta`` with ``movement``,
        ``pose_frame`` ``'tile'``, ``speed_m_s`` and ``physics`` (contact over
        the whole movement).
    """
    from emulator.finger import line_trajectory

    rng = check_rng(rng)
    speed = sensor.setup.scan_speed_m_s
    start = np.array([start_u_m, v_m])
    end = start + np.array([RIG_STROKE_M, 0.0])
    z_scan = scan_height_m(sensor)
    t1, uv1, z1 = line_trajectory(start, end, speed_m_s=speed, tip_z_m=z_scan, return_pass=True)
    period = t1[-1] + 1.0 / sensor.params.sample_rate_hz
    n1 = len(t1)
    t = np.concatenate([t1 + k * period for k in range(n_movements)])
    u_set = np.tile(uv1[:, 0], n_movements)
    uv = np.column_stack([_slide_positions(sensor, surface, u_set, v_m), np.full(len(t), v_m)])
    z = np.tile(z1, n_movements)
    turn = np.argmax(uv1[:, 0])
    phase1 = np.where(np.arange(n1) <= turn, "forward", "backward")
    phase = np.tile(phase1, n_movements)
    whole = measure_path(
        surface, sensor, t_s=t, tip_uv_m=uv, tip_z_m=z, phase=phase, rng=rng, meta={},
        heading_rad=0.0, pose_m=np.column_stack([uv, np.zeros(len(t))]),
    )  # fmt: skip
    pieces = []
    for k in range(n_movements):
        sl = slice(k * n1, (k + 1) * n1)
        chans = {c: whole.channels[c][sl] for c in CHANNELS}
        meta = {**whole.meta, "movement": k, "pose_frame": "tile", "speed_m_s": float(speed)}
        pieces.append(Recording(whole.t_s[sl] - whole.t_s[sl][0], chans, meta, whole.pose_m[sl]))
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


def _setups(noise_scale: float = 1.0, physics=None):
    """The finger's constants: ``physics`` overrides applied, then the white noise scaled.

    Parameters
    ----------
    noise_scale : float
        Multiplies every setup's ``noise_sd_counts`` (after the overrides).
    physics : mapping, str or None
        Overrides of :func:`emulator.finger.apply_overrides` (``None`` or
        empty: the documented constants).

    Returns
    -------
    params : FingerParams
    setups : dict of str to SetupParams

    Raises
    ------
    ValueError
        An unknown key or a bad value, named by :func:`~emulator.finger.apply_overrides`.

    Examples
    --------
    >>> from emulator.finger import load_params
    >>> params, setups = _setups(2.0, "rig2020.weight_n=3.0")
    >>> doubled = tuple(2 * x for x in load_params()[1]["panda"].noise_sd_counts)
    >>> setups["rig2020"].weight_n, setups["panda"].noise_sd_counts == doubled
    (3.0, True)
    """
    import dataclasses

    from emulator.finger import apply_overrides, load_params
    from emulator.tiles import split_tile_overrides

    params, setups = load_params()
    _, overrides = split_tile_overrides(_physics(physics))  # the tiles' keys: checked there
    if overrides:
        params, setups = apply_overrides(params, setups, overrides)
    if noise_scale != 1.0:
        setups = {
            k: dataclasses.replace(
                v, noise_sd_counts=tuple(noise_scale * x for x in v.noise_sd_counts)
            )
            for k, v in setups.items()
        }
    return params, setups


def _physics(physics) -> dict:
    """``physics`` as a dict of overrides (:func:`emulator.finger.parse_overrides`); None: {}."""
    from collections.abc import Mapping

    from emulator.finger import parse_overrides

    if physics is None:
        return {}
    if isinstance(physics, Mapping):
        physics = dict(physics)
    elif not isinstance(physics, str):
        raise TypeError(
            f"'physics' must be a mapping, a 'key=value; ...' string or None, "
            f"got {type(physics).__name__}."
        )
    return parse_overrides(physics)


def _panda_dataset(n_per_class, rng, px_per_m, progress, params, setups, tiles=None):
    from cracklib.progress import progress_bar as tqdm
    from emulator.finger import FingerSensor
    from emulator.surfaces import TilePose
    from emulator.tiles import build_tile, tile_definition, tile_ids
    from emulator.world import World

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
            surface = build_tile(tile_id, px_per_m=px_per_m, **(tiles or {}))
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


def _rig2020_dataset(n_per_class, rng, px_per_m, progress, params, setups, tiles=None):
    from cracklib.progress import progress_bar as tqdm
    from emulator.finger import FingerSensor
    from emulator.tiles import build_tile, tile_definition, tile_ids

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
            surface = build_tile(tile_id, px_per_m=px_per_m, **(tiles or {}))
            size = np.array(surface.size_m)
            width = surface.cracks[0].width_m if surface.cracks else 0.0
            edge = size[0] / 2 - width / 2
            start_u = edge - rng.uniform(*RIG_START_M)
            v = rng.uniform(0.2, 0.8) * size[1]
            sensor = FingerSensor(params, setups["rig2020"], rng=rng)  # re-mounted per recording
            # Small sets take fewer movements per recording, to cover every surface.
            n = min(RIG_MOVEMENTS, -(-n_per_class // len(pool)), n_per_class - done)
            for k, piece in enumerate(
                rig2020_movements(
                    surface, sensor, start_u_m=start_u, v_m=v, rng=rng, n_movements=n
                )
            ):
                meta = {
                    **piece.meta,
                    "acquisition_id": f"rig2020-{label}-{done:04d}",
                    "label": label, "tile_id": tile_id, "session": recording, "movement": k,
                    "truth": {"kind": surface.kind, "width_m": float(width)},
                }  # fmt: skip
                recs.append(Recording(piece.t_s, piece.channels, meta, piece.pose_m))
                done += 1
                bar.update()
            recording += 1
    bar.close()
    return recs


#: The real 2020 recordings' surfaces -> the emulated rig's tiles (the crack's width
#: inferred from the real P dip's extent along x, see notebook 30).
PALERMO2020_TILES = {"flat": "rig-flat", "crack": "rig-crack-5mm", "bump": "rig-bump",
                     "wavy": "rig-wavy"}  # fmt: skip


def emulate_palermo2020(*, n_repetitions: int = 3, n_slides: int = RIG_MOVEMENTS, seed=0,
                        px_per_m: float = 4000.0, kinds=None, tiles=None) -> list:  # fmt: skip
    """The real 2020 recordings' protocol, emulated: the same surfaces, slides and stroke.

    Per surface kind (flat, crack, bump, wavy: :data:`PALERMO2020_TILES`) and
    repetition, a new mounting of the ``rig2020`` finger slides
    ``n_slides`` times over 16 mm, starting 5-10 mm before the surface's
    feature, as :func:`cracklib.pipeline.io.read_palermo2020` reads the real ones.

    Parameters
    ----------
    n_repetitions, n_slides : int
        Recordings per surface, slides per recording.
    seed : None, int or numpy.random.Generator
        Random source.
    px_per_m : float
        Resolution of the tiles' maps.
    kinds : sequence of str, optional
        Surface kinds (default all four).
    tiles : mapping of str to str, optional
        Kind -> tile id, overriding :data:`PALERMO2020_TILES` (e.g. another
        crack width).

    Returns
    -------
    list of Recording
        ``meta``: ``surface_kind``, ``repetition``, ``slide``, ``label``,
        ``physics``; pose (u, v, 0) in the tile frame.

    Examples
    --------
    >>> recs = emulate_palermo2020(n_repetitions=1, n_slides=1, px_per_m=2000, kinds=["flat"])
    >>> len(recs), recs[0].meta["surface_kind"], recs[0].meta["physics"]["contact_fraction"]
    (1, 'flat', 1.0)
    """
    from emulator.finger import FingerSensor, load_params
    from emulator.tiles import build_tile, tile_definition

    kinds = list(PALERMO2020_TILES) if kinds is None else list(kinds)
    for k in kinds:
        check_option("kinds", k, tuple(PALERMO2020_TILES))
    tile_of = {**PALERMO2020_TILES, **dict(tiles or {})}
    rng = check_rng(seed)
    params, setups = load_params()
    out = []
    for kind in kinds:
        surface = build_tile(tile_of[kind], px_per_m=px_per_m)
        size = np.array(surface.size_m)
        width = surface.cracks[0].width_m if surface.cracks else 0.0
        feature = (
            tile_definition(tile_of[kind]).get("width_mm", 0) / 2e3 if kind == "bump" else 0.0
        )
        for rep in range(1, n_repetitions + 1):
            sensor = FingerSensor(params, setups["rig2020"], rng=rng)
            start_u = size[0] / 2 - width / 2 - feature - rng.uniform(*RIG_START_M)
            v = rng.uniform(0.3, 0.7) * size[1]
            for k, piece in enumerate(
                rig2020_movements(
                    surface, sensor, start_u_m=start_u, v_m=v, rng=rng, n_movements=n_slides
                )  # fmt: skip
            ):
                meta = {**piece.meta, "acquisition_id": f"emulated2020-{kind}-r{rep}-s{k + 1:02d}",
                        "label": "crack" if kind == "crack" else "no_crack",
                        "surface_kind": kind, "repetition": rep, "slide": k + 1,
                        "tile_id": tile_of[kind],
                        "truth": {"kind": kind, "width_m": float(width)}}  # fmt: skip
                out.append(Recording(piece.t_s, piece.channels, meta, piece.pose_m))
    return out


def make_dataset(setup: str, *, n_per_class: int = 150, seed=0, px_per_m: float = 4000.0,
                 noise_scale: float = 1.0, physics=None,
                 progress: bool = False) -> list:  # fmt: skip
    """Generate a labelled data set of one setup (no caching: the pipeline caches it).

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
    physics : mapping, str or None
        Overrides of the finger's constants (``emulator/finger.yaml``), read by
        :func:`emulator.finger.parse_overrides` and applied by
        :func:`emulator.finger.apply_overrides` before ``noise_scale``: keys
        ``'finger.<field>'``, ``'<setup>.<field>'``,
        ``'<setup>.finger.<field>'``, and the tiles' :data:`emulator.tiles.TILE_OVERRIDES`
        (the Panda's bumpy domes' height and width scales, the print relief's scale), e.g.
        ``'panda.rest_gap_sd_m=1e-3; finger.tip_radius_m=5e-3'``. None or
        empty: the documented sensor. The knob of the sensitivity sweep
        (``notebooks/grids/sensitivity.yaml``).
    progress : bool
        Show a progress bar.

    Returns
    -------
    list of Recording
        Labels in ``meta['label']`` (``'crack'`` / ``'no_crack'``), ground truth
        in ``meta['truth']``.

    Raises
    ------
    ValueError
        A bad argument, or an unknown key or bad value in ``physics`` (named).

    Examples
    --------
    >>> a = make_dataset("rig2020", n_per_class=1, seed=0, px_per_m=2000)
    >>> b = make_dataset("rig2020", n_per_class=1, seed=0, px_per_m=2000,
    ...                  physics="rig2020.weight_n=3.0")
    >>> [r.label for r in a], bool((a[0].channels["P"] != b[0].channels["P"]).any())
    (['crack', 'no_crack'], True)
    """
    check_option("setup", setup, DATASET_SETUPS)
    n_per_class = check_int("n_per_class", n_per_class, low=1)
    check_positive("px_per_m", px_per_m)
    check_positive("noise_scale", noise_scale, allow_zero=True)
    from emulator.tiles import split_tile_overrides

    tiles, _ = split_tile_overrides(_physics(physics))
    params, setups = _setups(float(noise_scale), physics)  # a bad key fails before any work
    rng = check_rng(seed)
    build = _panda_dataset if setup == "panda" else _rig2020_dataset
    return build(n_per_class, rng, px_per_m, progress, params, setups, tiles)
