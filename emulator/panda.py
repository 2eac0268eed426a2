"""The Franka Panda, kinematic: inverse kinematics and Cartesian trajectories.

The robot is ``franka_panda/panda.urdf`` from ``pybullet_data`` on a fixed
base at the world origin (on the table top). It is *kinematic*: joint states
are set with ``resetJointState``; nothing is stepped, and the fingertip's
contact is computed elsewhere (:mod:`emulator.finger`) from the commanded tip
trajectory and the surface maps.

The fingertip frame
-------------------
The finger replaces the gripper (whose visuals are hidden): its tip is
``PandaSpec.finger_length_m`` = 0.1 m along the flange's z axis (flange =
``panda_link8``), and the tip frame is the flange frame moved there. During
every motion the finger points straight down (tip z = world -z, perpendicular
to the tile) and the end-effector y axis lies in the horizontal plane at
``yaw_rad`` from world +x: ``y = (cos yaw, sin yaw, 0)``,
``x = (-sin yaw, cos yaw, 0)``. The paper scans with y along the scan.

The Panda's last joint spans +-2.967 rad, so from a given warm start about 20
degrees of yaw run it into its limit; the IK then restarts from a few elbow
twists of the home pose (the arm is redundant), and where a scan's direction
stays out of reach :meth:`Panda.scan` with ``yaw_rad=None`` turns the finger by
pi (y still along the scan line, pointing from end to start).

Trajectories
------------
A :class:`Trajectory` holds the commanded tip at ``sample_rate_hz`` (400 Hz,
the finger's rate) on a grid starting at the world clock; between waypoints
the path is exact linear interpolation (the kinematic robot tracks the line).
The joint log is coarser: an IK solution at every waypoint and every
``joint_log_step_m`` (5 mm) of path or ``joint_log_period_s`` (0.1 s),
whichever comes first, each within ``position_tolerance_m`` (0.1 mm) of its
target by forward kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["PHASES", "Panda", "PandaSpec", "Trajectory", "UnreachableError", "tip_quaternion"]

#: Phase codes of a trajectory's samples.
PHASES = ("travel", "approach", "dwell", "forward", "backward", "retract")

_N_ARM = 7
_FLANGE_LINK = 7  # panda_link8
_HIDDEN_LINKS = (8, 9, 10, 11)  # hand, fingers, grasp target: the sensor replaces them
#: Restarts of a failed IK (offsets from the home pose, rad): twisting the elbow
#: (joints 1, 3, 5) lets the redundant arm reach yaws where the warm start runs the
#: last joint into its limit.
_RESTART_OFFSETS_RAD = (
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0),
    (0.8, 0.0, -0.8, 0.0, 0.0, 0.0, 0.0),
    (-0.8, 0.0, 0.8, 0.0, 0.0, 0.0, 0.0),
)


class UnreachableError(ValueError):
    """A fingertip target the Panda cannot reach with the finger pointing down."""


@dataclass(frozen=True)
class PandaSpec:
    """Constants of the robot and its IK.

    Attributes
    ----------
    finger_length_m : float
        Fingertip offset from the flange along the flange's z axis, m.
    home_joints_rad : tuple of 7 float
        Joint angles at start, rad (the Panda's "ready" pose: flange 0.59 m
        above the table, 0.31 m in front of the base).
    position_tolerance_m : float
        Largest fingertip position error accepted from IK, m.
    orientation_tolerance_rad : float
        Largest fingertip orientation error accepted from IK, rad.
    max_ik_rounds : int
        Rounds of (reset joints, ``calculateInverseKinematics``) per solve.
    ik_inner_iterations : int
        ``maxNumIterations`` of each PyBullet IK call.
    joint_log_step_m : float
        Largest tip path between two joint-log entries, m.
    joint_log_period_s : float
        Largest time between two joint-log entries, s.
    """

    finger_length_m: float = 0.1
    home_joints_rad: tuple = (0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4)
    position_tolerance_m: float = 1e-4
    orientation_tolerance_rad: float = 1e-3
    max_ik_rounds: int = 40
    ik_inner_iterations: int = 20
    joint_log_step_m: float = 5e-3
    joint_log_period_s: float = 0.1


def tip_quaternion(yaw_rad: float) -> np.ndarray:
    """Quaternion (x, y, z, w) of the fingertip frame pointing down at ``yaw_rad``.

    The rotation is ``Rz(yaw + pi/2) Rx(pi)``: z = world -z, y = (cos yaw, sin yaw, 0).

    Examples
    --------
    >>> import pybullet as p
    >>> r = np.reshape(p.getMatrixFromQuaternion(tip_quaternion(0.0)), (3, 3))
    >>> r[:, 1].round(6).tolist(), r[:, 2].round(6).tolist()  # y and z axes
    ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0])
    """
    half = (float(yaw_rad) + np.pi / 2) / 2.0
    return np.array([np.cos(half), np.sin(half), 0.0, 0.0])


def _quat_angle(q1, q2) -> float:
    """Angle (rad) of the rotation between two unit quaternions (x, y, z, w)."""
    dot = abs(float(np.dot(q1, q2)))
    return 2.0 * float(np.arccos(min(1.0, dot)))


def _check_point(name: str, value) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name!r} must be a finite (x, y, z) point in metres, got {value!r}.")
    return arr


def _check_yaw(name: str, value) -> float:
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise ValueError(f"{name!r} must be a finite angle in radians, got {value!r}.")
    return float(value)


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A commanded fingertip trajectory and the joint log that realises it.

    Attributes
    ----------
    t_s : (T,) ndarray of float
        Sample times, s (world clock), at ``sample_rate_hz``.
    tip_m : (T, 3) ndarray of float
        Commanded fingertip positions (world), m.
    phase : (T,) ndarray of str
        Phase of each sample, one of :data:`PHASES`.
    yaw_rad : (T,) ndarray of float
        Finger yaw of each sample, rad (end-effector y = (cos, sin, 0)).
    joints : (K, 7) ndarray of float
        Joint log, rad: IK solutions along the path.
    joints_t_s : (K,) ndarray of float
        Times of the joint log, s.
    sample_rate_hz : float
        Rate of the tip samples, Hz.
    waypoints_m : (S + 1, 3) ndarray of float
        The path's corners (fingertip, world), m.
    waypoints_t_s : (S + 1,) ndarray of float
        Times at which the path passes them, s (the path is linear between).
    """

    t_s: np.ndarray
    tip_m: np.ndarray
    phase: np.ndarray
    yaw_rad: np.ndarray
    joints: np.ndarray
    joints_t_s: np.ndarray
    sample_rate_hz: float = 400.0
    waypoints_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    waypoints_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self):
        for name in (
            "t_s", "tip_m", "phase", "yaw_rad", "joints", "joints_t_s", "waypoints_m",
            "waypoints_t_s",
        ):  # fmt: skip
            arr = np.array(getattr(self, name))
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample, s."""
        return float(self.t_s[-1] - self.t_s[0]) if len(self.t_s) else 0.0

    @property
    def n_samples(self) -> int:
        """Number of tip samples T."""
        return len(self.t_s)

    def tip_at(self, t_s) -> np.ndarray:
        """Commanded fingertip (N, 3), m, at any times ``t_s`` (N,) within the trajectory.

        Exact: linear interpolation between the waypoints.
        """
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        return np.column_stack(
            [np.interp(t, self.waypoints_t_s, self.waypoints_m[:, k]) for k in range(3)]
        )

    def select(self, phase: str) -> np.ndarray:
        """Boolean mask (T,) of the samples in ``phase``."""
        from cracklib.check import check_option

        check_option("phase", phase, PHASES)
        return self.phase == phase

    @staticmethod
    def concat(trajectories) -> Trajectory:
        """Join trajectories in time order (they must share one sample rate).

        Examples
        --------
        >>> a = Trajectory(np.arange(2) / 400, np.zeros((2, 3)), np.array(["dwell"] * 2),
        ...                np.zeros(2), np.zeros((1, 7)), np.zeros(1))
        >>> b = Trajectory(np.arange(2, 5) / 400, np.ones((3, 3)), np.array(["travel"] * 3),
        ...                np.zeros(3), np.ones((1, 7)), np.ones(1) / 200)
        >>> Trajectory.concat([a, b]).n_samples
        5
        """
        parts = list(trajectories)
        if not parts:
            raise ValueError("'trajectories' must hold at least one Trajectory, got none.")
        rates = {float(t.sample_rate_hz) for t in parts}
        if len(rates) != 1:
            raise ValueError(f"'trajectories' must share one sample rate, got {sorted(rates)}.")
        for a, b in zip(parts[:-1], parts[1:], strict=True):
            if len(a.t_s) and len(b.t_s) and b.t_s[0] <= a.t_s[-1]:
                raise ValueError(
                    "'trajectories' must be in time order without overlap, got one ending at "
                    f"{a.t_s[-1]:.6f} s followed by one starting at {b.t_s[0]:.6f} s."
                )
        return Trajectory(
            t_s=np.concatenate([t.t_s for t in parts]),
            tip_m=np.concatenate([t.tip_m for t in parts]),
            phase=np.concatenate([t.phase for t in parts]),
            yaw_rad=np.concatenate([t.yaw_rad for t in parts]),
            joints=np.concatenate([t.joints for t in parts]),
            joints_t_s=np.concatenate([t.joints_t_s for t in parts]),
            sample_rate_hz=rates.pop(),
            waypoints_m=np.concatenate([t.waypoints_m for t in parts]),
            waypoints_t_s=np.concatenate([t.waypoints_t_s for t in parts]),
        )


class Panda:
    """The kinematic Franka Panda of a :class:`emulator.world.World`.

    Parameters
    ----------
    world : emulator.world.World
        The world whose PyBullet client and clock the robot uses.
    spec : PandaSpec, optional
        Finger length, home pose and IK tolerances.

    Attributes
    ----------
    body : int
        PyBullet body id.
    lower_rad, upper_rad : (7,) ndarray
        Joint limits, rad.
    n_ik_solves : int
        IK solves run so far (a cost counter for benchmarks).

    Examples
    --------
    >>> from emulator.surfaces import crack_surface, procedural_crack
    >>> from emulator.world import World
    >>> s = crack_surface(procedural_crack("simple", rng=0), surface_id="d", px_per_m=1000)
    >>> with World(s) as world:
    ...     q = world.panda.ik([0.5, 0.0, 0.05], yaw_rad=0.0)
    ...     tip, _ = world.panda.fk(q)
    >>> bool(np.linalg.norm(tip - [0.5, 0.0, 0.05]) < 1e-4)
    True
    """

    def __init__(self, world, *, spec: PandaSpec | None = None):
        import pybullet as p
        import pybullet_data

        self.world = world
        self.spec = PandaSpec() if spec is None else spec
        if not isinstance(self.spec, PandaSpec):
            raise TypeError(f"'panda' must be a PandaSpec, got {type(self.spec).__name__}.")
        self.client = world.client
        urdf = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
        self.body = p.loadURDF(
            str(urdf),
            basePosition=[0.0, 0.0, world.scene.table_top_z_m],
            useFixedBase=True,
            physicsClientId=self.client,
        )
        info = [p.getJointInfo(self.body, j, physicsClientId=self.client) for j in range(_N_ARM)]
        self.lower_rad = np.array([i[8] for i in info])
        self.upper_rad = np.array([i[9] for i in info])
        for link in _HIDDEN_LINKS:
            p.changeVisualShape(
                self.body, link, rgbaColor=[1, 1, 1, 0], physicsClientId=self.client
            )
        self._offset = np.array([0.0, 0.0, self.spec.finger_length_m])
        self._home = np.asarray(self.spec.home_joints_rad, dtype=float)
        self.set_joints(self._home)
        self._yaw_rad = 0.0
        self.n_ik_solves = 0

    # ------------------------------------------------------------------ state
    def _reset(self, q) -> None:
        import pybullet as p

        for j in range(_N_ARM):
            p.resetJointState(self.body, j, float(q[j]), physicsClientId=self.client)

    def _flange(self):
        import pybullet as p

        state = p.getLinkState(
            self.body, _FLANGE_LINK, computeForwardKinematics=True, physicsClientId=self.client
        )
        return np.array(state[4]), np.array(state[5])

    def _tip_of_flange(self, pos, quat) -> np.ndarray:
        import pybullet as p

        rot = np.reshape(p.getMatrixFromQuaternion(quat, physicsClientId=self.client), (3, 3))
        return pos + rot @ self._offset

    @property
    def joints(self) -> np.ndarray:
        """Current arm joint angles (7,), rad."""
        return self._q.copy()

    def set_joints(self, joints) -> None:
        """Set the arm's joint angles (7,), rad (kinematic: no dynamics)."""
        q = np.asarray(joints, dtype=float)
        if q.shape != (_N_ARM,) or not np.all(np.isfinite(q)):
            raise ValueError(f"'joints' must be 7 finite angles in radians, got shape {q.shape}.")
        self._reset(q)
        self._q = q.copy()

    @property
    def tip_m(self) -> np.ndarray:
        """Current fingertip position (3,), world, m."""
        return self.fk(self._q)[0]

    def fk(self, joints=None) -> tuple[np.ndarray, np.ndarray]:
        """Forward kinematics of the fingertip.

        Parameters
        ----------
        joints : (7,) array_like of float, optional
            Joint angles, rad (default: the current ones). The robot's state
            is left unchanged.

        Returns
        -------
        tip_xyz_m : (3,) ndarray
            Fingertip position, world, m.
        quaternion : (4,) ndarray
            Fingertip (= flange) orientation, (x, y, z, w).
        """
        q = self._q if joints is None else np.asarray(joints, dtype=float)
        if q.shape != (_N_ARM,):
            raise ValueError(f"'joints' must have shape (7,), got {q.shape}.")
        self._reset(q)
        pos, quat = self._flange()
        if joints is not None:
            self._reset(self._q)
        return self._tip_of_flange(pos, quat), quat

    # ------------------------------------------------------------------ IK
    def _wrap(self, q: np.ndarray) -> np.ndarray:
        """Bring revolute angles into their limits by +-2 pi where that helps."""
        q = q.copy()
        for shift in (2 * np.pi, -2 * np.pi):
            moved = q + shift
            fix = ((q < self.lower_rad) | (q > self.upper_rad)) & (
                (moved >= self.lower_rad) & (moved <= self.upper_rad)
            )
            q[fix] = moved[fix]
        return q

    def _solve(self, tip: np.ndarray, yaw_rad: float, q0: np.ndarray):
        """Iterated IK from ``q0``; returns (joints, position error m, angle error rad)."""
        import pybullet as p

        sp = self.spec
        quat = tip_quaternion(yaw_rad)
        target = (tip + self._offset).tolist()  # the flange, above the tip (finger down)
        self._reset(q0)
        q = q0
        err = ang = np.inf
        for _ in range(sp.max_ik_rounds):
            sol = p.calculateInverseKinematics(
                self.body,
                _FLANGE_LINK,
                target,
                quat.tolist(),
                maxNumIterations=sp.ik_inner_iterations,
                residualThreshold=1e-7,
                physicsClientId=self.client,
            )
            q = np.asarray(sol[:_N_ARM], dtype=float)
            self._reset(q)
            pos, got = self._flange()
            err = float(np.linalg.norm(self._tip_of_flange(pos, got) - tip))
            ang = _quat_angle(got, quat)
            # Converge the position well inside its tolerance (PyBullet's IK may stall
            # just under the orientation tolerance, so that one is met as it is).
            if err < 0.2 * sp.position_tolerance_m and ang < sp.orientation_tolerance_rad:
                break
        self.n_ik_solves += 1
        return self._wrap(q), err, ang

    def _ik(self, tip: np.ndarray, yaw_rad: float, q0: np.ndarray) -> np.ndarray:
        sp = self.spec
        tries = [q0] + [self._home + np.asarray(d) for d in _RESTART_OFFSETS_RAD]
        try:
            for start in tries:
                q, err, ang = self._solve(tip, yaw_rad, start)
                in_limits = np.all(q >= self.lower_rad - 1e-9) and np.all(
                    q <= self.upper_rad + 1e-9
                )
                if err < sp.position_tolerance_m and ang < sp.orientation_tolerance_rad:
                    if in_limits:
                        return q
            why = "outside the joint limits" if not in_limits else "not converged"
        finally:
            self._reset(self._q)
        raise UnreachableError(
            f"The fingertip target {np.round(tip, 4).tolist()} m at yaw {yaw_rad:.4f} rad "
            f"is unreachable with the finger pointing down: best residual "
            f"{err * 1000:.3f} mm, {np.degrees(ang):.3f} deg ({why}); tolerance "
            f"{sp.position_tolerance_m * 1000:.3f} mm, "
            f"{np.degrees(sp.orientation_tolerance_rad):.3f} deg."
        )

    def ik(self, tip_xyz_m, *, yaw_rad: float, initial_joints=None) -> np.ndarray:
        """Joint angles that put the fingertip at a point, pointing down.

        Parameters
        ----------
        tip_xyz_m : (3,) array_like of float
            Fingertip target, world, m.
        yaw_rad : float
            Rotation of the end-effector y axis about the vertical, rad
            (y = (cos yaw, sin yaw, 0)).
        initial_joints : (7,) array_like of float, optional
            Warm start, rad (default: the current joints).

        Returns
        -------
        (7,) ndarray of float
            Joint angles, rad, within the joint limits, with the fingertip
            within ``spec.position_tolerance_m`` of the target. The robot's
            state is left unchanged.

        Raises
        ------
        UnreachableError
            When no solution meets the tolerances within the joint limits.
        """
        tip = _check_point("tip_xyz_m", tip_xyz_m)
        yaw = _check_yaw("yaw_rad", yaw_rad)
        q0 = self._q if initial_joints is None else np.asarray(initial_joints, dtype=float)
        if q0.shape != (_N_ARM,):
            raise ValueError(f"'initial_joints' must have shape (7,), got {q0.shape}.")
        return self._ik(tip, yaw, q0)

    # ------------------------------------------------------------------ motions
    def _run(self, knots_m, knot_phases, durations_s, yaws, sample_rate_hz) -> Trajectory:
        """Sample a piecewise-linear path, solve the joint log, advance the clock.

        ``knots_m`` (S + 1, 3), ``durations_s`` (S,), ``knot_phases`` (S,), ``yaws`` (S + 1,).
        """
        sp = self.spec
        knots = np.asarray(knots_m, float)
        durations = np.asarray(durations_s, float)
        yaws = np.asarray(yaws, float)
        t_knots = np.concatenate([[0.0], np.cumsum(durations)])
        total = float(t_knots[-1])
        t0 = self.world.clock_s
        n = int(np.floor(total * sample_rate_hz + 1e-9)) + 1
        t_rel = np.arange(n) / sample_rate_hz
        seg = np.clip(np.searchsorted(t_knots, t_rel, side="right") - 1, 0, len(durations) - 1)
        frac = np.divide(
            t_rel - t_knots[seg],
            durations[seg],
            out=np.zeros(n),
            where=durations[seg] > 0,
        ).clip(0.0, 1.0)
        tip = knots[seg] + frac[:, None] * (knots[seg + 1] - knots[seg])
        yaw = yaws[seg] + frac * (yaws[seg + 1] - yaws[seg])

        # Joint log: every waypoint, and every step_m of path or period_s of time between.
        log_t, log_tip, log_yaw = [0.0], [knots[0]], [yaws[0]]
        for s, dur in enumerate(durations):
            if dur == 0:
                continue
            length = float(np.linalg.norm(knots[s + 1] - knots[s]))
            n_sub = max(
                1,
                int(np.ceil(length / sp.joint_log_step_m - 1e-9)),
                int(np.ceil(dur / sp.joint_log_period_s - 1e-9)),
            )
            for k in range(1, n_sub + 1):
                f = k / n_sub
                log_t.append(t_knots[s] + f * dur)
                log_tip.append(knots[s] + f * (knots[s + 1] - knots[s]))
                log_yaw.append(yaws[s] + f * (yaws[s + 1] - yaws[s]))
        q = self._q
        joints = []
        prev = None
        for target, y in zip(log_tip, log_yaw, strict=True):
            key = (tuple(target), y)
            if key != prev:  # a dwell repeats the same target: no new solve
                q = self._ik(np.asarray(target), float(y), q)
                prev = key
            joints.append(q)
        self.set_joints(q)
        self._yaw_rad = float(yaws[-1])
        self.world.advance_clock(n / sample_rate_hz)
        return Trajectory(
            t_s=t0 + t_rel,
            tip_m=tip,
            phase=np.asarray([knot_phases[s] for s in seg], dtype="<U8"),
            yaw_rad=yaw,
            joints=np.asarray(joints),
            joints_t_s=t0 + np.asarray(log_t),
            sample_rate_hz=float(sample_rate_hz),
            waypoints_m=knots,
            waypoints_t_s=t0 + t_knots,
        )

    def scan(
        self,
        approach_m: float,
        start_m,
        end_m,
        *,
        scan_speed_m_s: float,
        vertical_speed_m_s: float,
        dwell_s: float = 0.0,
        yaw_rad: float | None = None,
        sample_rate_hz: float = 400.0,
    ) -> Trajectory:
        """One node scan: approach, dwell, start -> end, end -> start, retract.

        Parameters
        ----------
        approach_m : float
            Height of the approach point above ``start_m``, m: the finger comes
            down vertically from there and goes back up to it.
        start_m, end_m : (3,) array_like of float
            Scan start and end (fingertip, world), m.
        scan_speed_m_s : float
            Tip speed along the scan, m/s.
        vertical_speed_m_s : float
            Tip speed of the approach and retract, m/s.
        dwell_s : float
            Rest at the start before scanning, s.
        yaw_rad : float, optional
            Finger yaw, rad; default: the end-effector y axis along start -> end
            (or along end -> start where that direction is beyond the last
            joint's range).
        sample_rate_hz : float
            Rate of the tip samples, Hz (the finger's 400 Hz).

        Returns
        -------
        Trajectory
            Duration ``2 approach / vertical + dwell + 2 length / scan`` (the last
            sample within one sample period of it); phases 'approach', 'dwell',
            'forward', 'backward', 'retract'. The world clock advances by
            ``n_samples / sample_rate_hz``.

        Raises
        ------
        UnreachableError
            When a waypoint or a point of the path cannot be reached.

        References
        ----------
        Palermo et al., section "Setup": vertical approach and retract, the
        finger perpendicular to the surface, end-effector y parallel to the scan,
        start -> end -> start.
        """
        from cracklib.check import check_positive

        approach = check_positive("approach_m", approach_m)
        start = _check_point("start_m", start_m)
        end = _check_point("end_m", end_m)
        v_scan = check_positive("scan_speed_m_s", scan_speed_m_s)
        v_vert = check_positive("vertical_speed_m_s", vertical_speed_m_s)
        dwell = check_positive("dwell_s", dwell_s, allow_zero=True)
        rate = check_positive("sample_rate_hz", sample_rate_hz)
        length = float(np.linalg.norm(end - start))
        if length == 0:
            raise ValueError(f"'end_m' must differ from 'start_m', got {start.tolist()} twice.")
        top = start + np.array([0.0, 0.0, approach])
        if yaw_rad is None:
            direction = float(np.arctan2(end[1] - start[1], end[0] - start[0]))
            yaw = self._feasible_yaw((top, start, end), [direction, direction + np.pi])
        else:
            yaw = _check_yaw("yaw_rad", yaw_rad)
            self._feasible_yaw((top, start, end), [yaw])
        knots = [top, start, start, end, start, top]
        durations = [approach / v_vert, dwell, length / v_scan, length / v_scan, approach / v_vert]
        phases = ("approach", "dwell", "forward", "backward", "retract")
        return self._run(knots, phases, durations, [yaw] * 6, rate)

    def _feasible_yaw(self, waypoints, yaws) -> float:
        """First yaw at which every waypoint is reachable (chained warm starts)."""
        error = None
        for yaw in yaws:
            yaw = float(np.angle(np.exp(1j * yaw)))  # into (-pi, pi]
            q = self._q
            try:
                for w in waypoints:
                    q = self._ik(np.asarray(w), yaw, q)
            except UnreachableError as exc:
                error = error or exc
                continue
            return yaw
        raise error

    def travel(
        self,
        from_m,
        to_m,
        *,
        speed_m_s: float,
        yaw_rad: float | None = None,
        to_yaw_rad: float | None = None,
        sample_rate_hz: float = 400.0,
    ) -> Trajectory:
        """A straight Cartesian move of the fingertip (phase 'travel').

        Parameters
        ----------
        from_m, to_m : (3,) array_like of float
            Start and end of the move (fingertip, world), m.
        speed_m_s : float
            Tip speed, m/s.
        yaw_rad : float, optional
            Finger yaw at the start, rad (default: the last commanded yaw).
        to_yaw_rad : float, optional
            Finger yaw at the end, rad (default: ``yaw_rad``); the yaw turns
            linearly, the short way round.
        sample_rate_hz : float
            Rate of the tip samples, Hz.

        Returns
        -------
        Trajectory
            Duration ``|to - from| / speed`` (last sample within one period).
        """
        from cracklib.check import check_positive

        a = _check_point("from_m", from_m)
        b = _check_point("to_m", to_m)
        speed = check_positive("speed_m_s", speed_m_s)
        rate = check_positive("sample_rate_hz", sample_rate_hz)
        y0 = self._yaw_rad if yaw_rad is None else _check_yaw("yaw_rad", yaw_rad)
        y1 = y0 if to_yaw_rad is None else _check_yaw("to_yaw_rad", to_yaw_rad)
        y1 = y0 + float(np.angle(np.exp(1j * (y1 - y0))))
        duration = float(np.linalg.norm(b - a)) / speed
        return self._run([a, b], ("travel",), [duration], [y0, y1], rate)
