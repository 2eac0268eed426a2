"""Crack characterisation: width, length, orientation and branch count from the scans.

The paper's section "Crack characterisation via geometrical inspection":

- **width** from proximity: the two highest slopes (opposite signs) of the P
  derivative mark the crack's edges; the time between them times the scan
  speed is the width; the mean over the forward and backward passes
  (:func:`estimate_width`, ``method='paper'``). Beyond the paper,
  ``method='subsample'`` refines each edge between samples (parabola through
  the slope peak), and ``method='fused'`` averages that with the width of the
  event in the sum of the deformation channels (where the bending terms of
  three pairs 120 degrees apart cancel, leaving the axial drop of the tip into
  the groove); each is reported in its own column. ``method='half'``
  (:func:`width_half_level`) is a physical estimator: the dip's full width at
  half its depth below the plateau, at the planned crossing point, times the
  cosine of the crossing angle; it declines, with a reason, passes that show
  several dips, a level step instead of a groove, or a dip cut by the pass end;
  ``method='calibrated'`` reads the half-level width through the instrument's
  line-spread (:class:`~cracklib.tactile.linespread.LineSpread`, fitted by
  :func:`calibrate_line_spread` to scans of known grooves): the groove that,
  seen through the spot, gives the measured dip; below the instrument's
  resolution, no width and the reason ``'below resolution: '``;
- **length**: Euclidean polyline over the branch points (:func:`polyline_length`);
- **orientation**: atan2 of end minus start, compared modulo pi
  (:func:`orientation_rad`, :func:`orientation_error_rad`);
- **branches**: +1 for each scanned segment classified as crack;
- **MRE** (in :mod:`cracklib.metrics`): mean relative error per quantity
  (:func:`cracklib.metrics.mean_relative_error`); per classifier over the
  nodes it confirms (:func:`cracklib.metrics.geometry_mre`), one row per model
  and sensor subset (:func:`cracklib.metrics.mre_by_classifier`).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from cracklib.check import check_option, check_points, check_positive
from cracklib.metrics import _rel, orientation_error_rad, orientation_relative_error
from cracklib.tactile.linespread import LineSpread, fit_line_spread

__all__ = [
    "WIDTH_METHODS",
    "RAW_WIDTH_METHODS",
    "PassWidth",
    "WidthEstimate",
    "width_from_pass",
    "width_half_level",
    "split_passes",
    "estimate_width",
    "calibrate_width",
    "calibrate_line_spread",
    "polyline_length",
    "orientation_rad",
    "characterise_nodes",
]

WIDTH_METHODS = ("paper", "subsample", "fused", "half", "calibrated")
#: The methods :func:`characterise_nodes` runs without a line-spread (``'calibrated'``
#: needs one).
RAW_WIDTH_METHODS = WIDTH_METHODS[:4]


#: A slope counts as an edge when it exceeds this many robust standard deviations
#: of the pass's derivative (noise level from the median absolute deviation).
EDGE_Z = 6.0


#: Largest distance the finger may travel between two samples, m: beyond it
#: the edges of a millimetre crack fall between samples.
MAX_STEP_M = 0.25e-3


#: :func:`width_half_level`: share of the pass at each end whose median is that
#: side's plateau level. A centred scan of 30 mm leaves 6 mm at each end, beyond
#: a 10 mm groove crossed at 35 degrees (12.2 mm of path) and the finger's rims.
PLATEAU_FRACTION = 0.2


#: :func:`width_half_level`: a dip counts when its minimum lies more than this many
#: noise levels below the plateau. The noise level is the robust standard deviation
#: (1.4826 x the median absolute deviation) of the plateau samples about their
#: side's median: the white noise after the low-pass plus the surface texture, LED
#: drift and mains pickup that a false dip would be made of.
DIP_Z = 8.0


#: :func:`width_half_level`: a dip counts only when also deeper than this share of
#: the pass's deepest point: the ringing of the low-pass next to a sharp edge and
#: sub-noise texture are no second groove.
MIN_DIP_SHARE = 0.1


#: :func:`width_half_level`: largest difference of the two plateau levels, as a
#: share of the dip's depth. A groove leaves the same surface on both sides; a
#: larger difference is a level step (an albedo edge, e.g. a cloth's border).
#: At the limit the half level sits an eighth of the depth off each side's own
#: half level.
MAX_PLATEAU_STEP = 0.25


#: :func:`width_half_level`: largest |crossing angle| between the scan and the
#: crack's normal, deg: at 80 degrees the cosine is 0.17, and an error of one
#: degree in the angle already moves the width by 10 %.
MAX_CROSSING_ANGLE_DEG = 80.0


@dataclass(frozen=True)
class PassWidth:
    """Width from one pass: value or the reason there is none.

    Attributes
    ----------
    width_m : float or None
        Edge-to-edge distance, m; None when the pass has no clear edges.
    edges_s : (float, float) or None
        Times of the falling and rising edges, s.
    reason : str
        Empty, or why there is no width.
    """

    width_m: float | None
    edges_s: tuple | None = None
    reason: str = ""


@dataclass(frozen=True)
class WidthEstimate:
    """A scan's width: the mean over its passes with a width.

    Attributes
    ----------
    width_m : float or None
        Mean of the passes' widths, m; None when no pass gave one.
    passes : tuple of PassWidth
        Forward then backward.
    method : str
        One of :data:`WIDTH_METHODS`.
    reason : str
        Empty, or why there is no width.
    """

    width_m: float | None
    passes: tuple
    method: str
    reason: str = ""


def _robust_sd(x: np.ndarray) -> float:
    return float(1.4826 * np.median(np.abs(x - np.median(x))))


def _refine(d: np.ndarray, i: int) -> float:
    """Sub-sample position of an extremum of ``d`` at index ``i`` (parabola)."""
    if i <= 0 or i >= len(d) - 1:
        return float(i)
    a, b, c = d[i - 1], d[i], d[i + 1]
    den = a - 2 * b + c
    return float(i) if den == 0 else float(i + 0.5 * (a - c) / den)


def _edges(t: np.ndarray, x: np.ndarray, *, subsample: bool):
    """Falling and rising edge times of the dip in ``x``, or a reason for none."""
    d = np.gradient(x, t)
    noise = _robust_sd(d)
    i_fall, i_rise = int(np.argmin(d)), int(np.argmax(d))
    if np.ptp(x) <= 1e-9 * max(1.0, float(np.max(np.abs(x)))):
        return None, "flat signal: no slope at all"
    scale = max(noise, 1e-12)
    if -d[i_fall] < EDGE_Z * scale or d[i_rise] < EDGE_Z * scale:
        return None, (
            f"no clear edges: steepest slopes {d[i_fall]:.3g} and {d[i_rise]:.3g} are within "
            f"{EDGE_Z:g} noise levels ({scale:.3g}) of zero"
        )
    if i_rise <= i_fall:
        return None, "the steepest rise comes before the steepest fall (no dip)"
    if subsample:
        f, r = _refine(d, i_fall), _refine(d, i_rise)
        tf, tr = np.interp([f, r], np.arange(len(t)), t)
    else:
        tf, tr = t[i_fall], t[i_rise]
    return (float(tf), float(tr)), ""


def _check_pass(t_s, p, speed_m_s, *, finite: bool = False):
    """Validated (t, x, speed) of one pass; ``finite``: also refuse NaN and inf."""
    t = np.asarray(t_s, float)
    x = np.asarray(p, float)
    speed = check_positive("speed_m_s", speed_m_s)
    if t.ndim != 1 or x.shape != t.shape or len(t) < 5:
        raise ValueError(
            f"'t_s' and 'p' must be 1D arrays of one length >= 5, got {t.shape} and {x.shape}."
        )
    if finite and not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise ValueError("'t_s' and 'p' must be finite, got NaN or inf.")
    if np.any(np.diff(t) <= 0):
        raise ValueError("'t_s' must be strictly increasing.")
    step = speed * float(np.median(np.diff(t)))
    if step > MAX_STEP_M:
        raise ValueError(
            f"the scan moves {step * 1000:.2f} mm between samples (speed {speed * 1000:.1f} "
            f"mm/s at {1 / np.median(np.diff(t)):.0f} Hz): more than the "
            f"{MAX_STEP_M * 1000:.2f} mm the width needs; scan slower or sample faster."
        )
    return t, x, speed


def width_from_pass(t_s, p, *, speed_m_s: float, subsample: bool = False) -> PassWidth:
    """Width of a crack from one pass of the proximity signal (the paper's rule).

    Parameters
    ----------
    t_s : (T,) array_like of float
        Sample times of the pass, s (strictly increasing).
    p : (T,) array_like of float
        The proximity signal, low-passed (:func:`cracklib.tactile.preprocess`):
        it dips over the crack. On a raw signal the noise of the derivative
        can hide the edges.
    speed_m_s : float
        Scan speed, m/s.
    subsample : bool
        Refine each edge between samples (beyond the paper).

    Returns
    -------
    PassWidth

    Examples
    --------
    A 4 mm dip crossed at 5 mm/s, sampled at 800 Hz:

    >>> t = np.arange(0, 4, 1 / 800)
    >>> u = 0.005 * t
    >>> def step(u0):
    ...     return 1 / (1 + np.exp(-(u - u0) / 2e-4))
    >>> p = 600 - 400 * step(0.008) * (1 - step(0.012))
    >>> round(width_from_pass(t, p, speed_m_s=0.005).width_m * 1000, 2)
    4.0
    >>> width_from_pass(t, np.full_like(t, 600.0), speed_m_s=0.005).reason
    'flat signal: no slope at all'
    """
    t, x, speed = _check_pass(t_s, p, speed_m_s)
    edges, reason = _edges(t, x, subsample=subsample)
    if edges is None:
        return PassWidth(None, None, reason)
    return PassWidth((edges[1] - edges[0]) * speed, edges, "")


def _check_angle(crossing_angle_rad) -> float:
    if isinstance(crossing_angle_rad, bool) or not isinstance(crossing_angle_rad, numbers.Real):
        raise TypeError(
            f"'crossing_angle_rad' must be a real number, got {type(crossing_angle_rad).__name__}."
        )
    a = float(crossing_angle_rad)
    if not np.isfinite(a) or abs(a) >= np.radians(MAX_CROSSING_ANGLE_DEG):
        raise ValueError(
            f"'crossing_angle_rad' must be finite with |angle| < {MAX_CROSSING_ANGLE_DEG:g} "
            f"degrees ({np.radians(MAX_CROSSING_ANGLE_DEG):.3f} rad): near parallel to the "
            f"crack the cosine correction diverges; got {crossing_angle_rad!r} "
            f"({np.degrees(a):.1f} degrees)."
        )
    return a


def _runs_below(x: np.ndarray, level: float, margin: float) -> list[tuple[int, int]]:
    """(first, last) indices of the runs where ``x < level``, with hysteresis.

    Two runs are one when ``x`` between them stays below ``level + margin``:
    noise around the level on one edge does not cut a dip in pieces.
    """
    edges = np.diff(np.concatenate([[0], (x < level).astype(np.int8), [0]]))
    runs = list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1, strict=True))
    merged = runs[:1]
    for lo, hi in runs[1:]:
        if np.max(x[merged[-1][1] + 1 : lo]) < level + margin:
            merged[-1] = (merged[-1][0], hi)
        else:
            merged.append((lo, hi))
    return [(int(lo), int(hi)) for lo, hi in merged]


def _crossing_time(t, x, i, level) -> float:
    """Time where ``x`` crosses ``level`` between samples ``i`` and ``i + 1`` (linear)."""
    frac = (level - x[i]) / (x[i + 1] - x[i])
    return float(t[i] + frac * (t[i + 1] - t[i]))


def width_half_level(
    t_s,
    p,
    *,
    speed_m_s: float,
    crossing_s: float | None = None,
    crossing_angle_rad: float = 0.0,
    dip_z: float = DIP_Z,
    plateau_fraction: float = PLATEAU_FRACTION,
    max_plateau_step: float = MAX_PLATEAU_STEP,
) -> PassWidth:
    """Width of a crack from one pass of P: the dip's full width at half depth.

    A physical estimator beside the paper's rule (:func:`width_from_pass`).
    The steepest slope of P sits where the P spot passes the rim's outer top,
    not at the rim, and the steepest fall and rise of the whole pass may
    belong to two grooves; here the edges are where P crosses the level half
    way between the plateau and the dip's minimum, and only the dip at the
    planned crossing point is measured:

    1. Plateau: the median of the pass's first and of its last
       ``plateau_fraction`` of samples (one level per side); the noise level
       is the robust standard deviation of those samples about their side's
       median (white noise, texture and drift alike).
    2. Dips: runs of samples deeper below the mean of the two plateau levels
       than ``dip_z`` noise levels and than :data:`MIN_DIP_SHARE` of the
       pass's deepest point; within such a run, each run below its half level
       (half way between the plateau and the run's minimum) is a dip of its
       own. Two runs are one unless the signal between them climbs half that
       significance depth above the level (hysteresis: noise on an edge does
       not make two dips). The dip measured is the one holding ``crossing_s``
       (else the nearest); any other makes the pass ambiguous.
    3. Edges: the samples around the dip's half level, the level half way
       between the plateau and the dip's minimum; each crossing time is
       interpolated linearly between its two samples.
    4. Width: ``(t_rise - t_fall) * speed_m_s * cos(crossing_angle_rad)``.

    Parameters
    ----------
    t_s : (T,) array_like of float
        Sample times of the pass, s (strictly increasing, T >= 5).
    p : (T,) array_like of float
        The proximity signal of one pass, low-passed
        (:func:`cracklib.tactile.preprocess`), ADC counts: it dips over the crack.
    speed_m_s : float
        Scan speed, m/s.
    crossing_s : float, optional
        Time at which the scan crosses the crack as planned, s, within the
        pass; default the pass's middle time (the scan is centred on the node).
    crossing_angle_rad : float
        Angle between the scan direction and the crack's normal, rad (e.g.
        from the vision branch's tangent); |angle| < 80 degrees. The path
        across the groove is ``width / cos(angle)`` long.
    dip_z : float
        A dip counts when deeper than this many noise levels (:data:`DIP_Z`).
    plateau_fraction : float
        Share of the pass at each end that gives the plateau, in (0, 0.5)
        (:data:`PLATEAU_FRACTION`).
    max_plateau_step : float
        Largest difference of the two plateau levels as a share of the dip's
        depth (:data:`MAX_PLATEAU_STEP`).

    Returns
    -------
    PassWidth
        ``width_m`` in m and ``edges_s`` (fall, rise) in s; or ``width_m``
        None and a ``reason`` starting with one of the fixed prefixes
        ``'no dip: '`` (nothing deeper than ``dip_z`` noise levels),
        ``'unequal plateaus: '`` (a level step, not a groove),
        ``'several dips: '`` (a second dip in the pass: e.g. two grooves near
        a junction; how many and where) or ``'dip at the pass end: '`` (an
        edge falls outside the pass).

    Raises
    ------
    ValueError
        Arrays of different shapes or shorter than 5 samples, non-finite
        values, times not strictly increasing, a scan too fast for its sample
        rate (as :func:`width_from_pass`), ``crossing_s`` outside the pass,
        |``crossing_angle_rad``| >= 80 degrees, or tuning values out of range.

    Notes
    -----
    P averages the reflected light over its spot, so for a groove much wider
    than the spot the half-depth crossings sit where half of P's contrast is
    lost, whatever the shape of the edges: a skewed edge, steepest at the
    rim's outer top, widens the paper's rule and not this one. Half of the
    contrast is not half of the depth, though: P's intensity falls as the
    inverse square of the distance, so the top of a chamfered rim already
    takes half of it, and the emulator's grooves (0.2 mm chamfers) read
    about 0.1 mm wide. A groove no wider than the spot (radius 0.75 mm in
    the emulator) never shows P its floor alone; its dip is shallower and
    wider than the groove: a 1 mm groove reads about 20 % wide
    (``benchmarks/bench_width.py``).

    References
    ----------
    Palermo et al., "Robotic surface exploration with vision and tactile
    sensing for cracks detection and characterisation", section "Crack
    characterisation via geometrical inspection" (the paper's width rule,
    which this replaces by a half-depth level).

    Examples
    --------
    A 4 mm dip with soft edges, crossed at 5 mm/s, sampled at 800 Hz:

    >>> t = np.arange(0, 6, 1 / 800)
    >>> u = 0.005 * t
    >>> def step(u0):
    ...     return 1 / (1 + np.exp(-(u - u0) / 2e-4))
    >>> p = 600 - 400 * step(0.013) * (1 - step(0.017))
    >>> w = width_half_level(t, p, speed_m_s=0.005)
    >>> round(w.width_m * 1000, 3), [round(e, 2) for e in w.edges_s]
    (4.0, [2.6, 3.4])

    The same dip crossed 30 degrees off the crack's normal lasts 1 / cos(30 deg)
    longer; the angle corrects it:

    >>> p30 = 600 - 400 * step(0.015 - 0.002 / np.cos(np.pi / 6)) * (
    ...     1 - step(0.015 + 0.002 / np.cos(np.pi / 6)))
    >>> w = width_half_level(t, p30, speed_m_s=0.005, crossing_angle_rad=np.pi / 6)
    >>> round(w.width_m * 1000, 3)
    4.0
    >>> width_half_level(t, np.full_like(t, 600.0), speed_m_s=0.005).reason[:8]
    'no dip: '
    """
    t, x, speed = _check_pass(t_s, p, speed_m_s, finite=True)
    angle = _check_angle(crossing_angle_rad)
    dip_z = check_positive("dip_z", dip_z)
    max_plateau_step = check_positive("max_plateau_step", max_plateau_step)
    plateau_fraction = check_positive("plateau_fraction", plateau_fraction)
    if plateau_fraction >= 0.5:
        raise ValueError(f"'plateau_fraction' must be in (0, 0.5), got {plateau_fraction!r}.")
    if crossing_s is None:
        crossing = 0.5 * (t[0] + t[-1])
    else:
        if isinstance(crossing_s, bool) or not isinstance(crossing_s, numbers.Real):
            raise TypeError(
                f"'crossing_s' must be None or a real number, got {type(crossing_s).__name__}."
            )
        crossing = float(crossing_s)
        if not t[0] <= crossing <= t[-1]:
            raise ValueError(
                f"'crossing_s' must lie within the pass, [{t[0]:.3f}, {t[-1]:.3f}] s, "
                f"got {crossing_s!r}."
            )
    return _width_half_level(t, x, speed, crossing, angle, dip_z, plateau_fraction,
                             max_plateau_step)  # fmt: skip


def _width_half_level(t, x, speed, crossing, angle, dip_z, plateau_fraction, max_plateau_step):
    n = len(t)
    m = max(2, int(round(plateau_fraction * n)))
    left, right = x[:m], x[-m:]
    level_l, level_r = float(np.median(left)), float(np.median(right))
    resid = np.concatenate([left - level_l, right - level_r])
    noise = max(_robust_sd(resid), 1e-9 * max(1.0, float(np.max(np.abs(x)))))
    plateau = 0.5 * (level_l + level_r)
    deepest = plateau - float(np.min(x))
    if deepest <= dip_z * noise:
        return PassWidth(None, None, (
            f"no dip: the lowest point is {deepest:.3g} below the plateau, within {dip_z:g} "
            f"noise levels ({noise:.3g})"
        ))  # fmt: skip
    # A dip is deeper than `significant`; a hump between two dips must climb half of it.
    significant = max(dip_z * noise, MIN_DIP_SHARE * deepest)
    margin = 0.5 * significant
    deep = _runs_below(x, plateau - significant, margin)

    # Dips: each deep run, cut where it rises back above its half level.
    dips = []  # (first, last, index of the minimum, half level), below the half level
    for a, b in deep:
        half = 0.5 * (plateau + float(np.min(x[a : b + 1])))
        for c, d in _runs_below(x[a : b + 1], half, margin):
            k = a + c + int(np.argmin(x[a + c : a + d + 1]))
            dips.append((a + c, a + d, k, half))
    i_cross = int(np.clip(np.searchsorted(t, crossing), 0, n - 1))
    gaps = [max(lo - i_cross, i_cross - hi, 0) for lo, hi, _, _ in dips]
    i0, i1, j, half = dips[int(np.argmin(gaps))]
    depth = plateau - float(x[j])
    step = abs(level_l - level_r)
    if step > max_plateau_step * depth:
        return PassWidth(None, None, (
            f"unequal plateaus: the sides differ by {step:.3g}, {100 * step / depth:.0f} % of "
            f"the dip's depth {depth:.3g} (limit {100 * max_plateau_step:.0f} %): a level "
            f"step such as an albedo edge, not a groove"
        ))  # fmt: skip
    if len(dips) > 1:
        where = ", ".join(
            f"{t[k]:.2f} s ({(t[k] - t[0]) * speed * 1000:.1f} mm into the pass)"
            for _, _, k, _ in dips
        )
        return PassWidth(None, None, (
            f"several dips: {len(dips)} dips deeper than {significant:.3g} (noise level "
            f"{noise:.3g}), at {where}"
        ))  # fmt: skip
    if i0 == 0 or i1 == n - 1:
        side = "start" if i0 == 0 else "end"
        return PassWidth(None, None, (
            f"dip at the pass end: the dip at {t[j]:.2f} s reaches the pass's {side}; "
            f"its edge is not seen"
        ))  # fmt: skip
    t_fall = _crossing_time(t, x, i0 - 1, half)
    t_rise = _crossing_time(t, x, i1, half)
    return PassWidth(float((t_rise - t_fall) * speed * np.cos(angle)), (t_fall, t_rise), "")


def split_passes(recording, *, min_samples: int = 20):
    """Cut a start -> end -> start scan into its forward and backward passes.

    Uses the pose (the fingertip's path): samples while it moves away from the
    scan start, then back. The dwell at the start belongs to neither.

    Returns
    -------
    list of (T_i,) ndarray of int
        Sample indices of each pass, forward first.
    """
    if recording.pose_m is None:
        raise ValueError(f"recording {recording.name!r}: no pose to split its passes by.")
    xy = recording.pose_m[:, :2]
    dist = np.hypot(*(xy - xy[0]).T)
    moving = np.abs(np.gradient(dist)) > 1e-9
    turn = int(np.argmax(dist))
    fwd = np.flatnonzero(moving[: turn + 1])
    back = turn + np.flatnonzero(moving[turn:])
    return [p for p in (fwd, back) if len(p) >= min_samples]


def estimate_width(recording, *, speed_m_s=None, method: str = "paper", processed=None,
                   crossing_angle_rad=None, line_spread=None):  # fmt: skip
    """Width of the crack a scan crossed, mean of its forward and backward passes.

    Parameters
    ----------
    recording : Recording
        A start -> end -> start scan with its pose.
    speed_m_s : float, optional
        Scan speed, m/s; default ``recording.meta['speed_m_s']``.
    method : {'paper', 'subsample', 'fused', 'half', 'calibrated'}
        ``'paper'``: the steepest fall and rise of the P derivative, at sample
        resolution. ``'subsample'``: the same edges refined between samples.
        ``'fused'``: the mean of the sub-sample P width and the width of the
        event in D1 + D2 + D3 (either polarity), P alone when D shows none.
        ``'half'``: the P dip's width at half depth at each pass's middle
        (:func:`width_half_level`), corrected by the crossing angle.
        ``'calibrated'``: each pass's half-level width read through
        ``line_spread`` (:func:`calibrate_width`).
    processed : ProcessedRecording, optional
        The low-passed recording (:func:`cracklib.tactile.preprocess`); made
        here when omitted. The edges are found on the low-passed signals.
    crossing_angle_rad : float, optional
        ``'half'`` and ``'calibrated'`` only: angle between the scan and the
        crack's normal, rad (|angle| < 80 degrees); default
        ``recording.meta['crossing_angle_rad']``, else 0 (a perpendicular
        crossing). The other methods take none.
    line_spread : LineSpread
        ``'calibrated'`` only (and required there): the instrument's
        line-spread, from :func:`calibrate_line_spread`.

    Returns
    -------
    WidthEstimate
        ``width_m`` is None, with the reasons joined by ``'; '``, when no pass
        gives a width.

    Examples
    --------
    A start -> end -> start scan across a 4 mm groove, 30 degrees off its normal:

    >>> from cracklib.types import Recording
    >>> t1 = np.arange(0, 6, 1 / 400)
    >>> u = 0.005 * t1
    >>> def step(u0):
    ...     return 1 / (1 + np.exp(-(u - u0) / 2e-4))
    >>> half = 0.002 / np.cos(np.pi / 6)
    >>> p1 = 600 - 400 * step(0.015 - half) * (1 - step(0.015 + half))
    >>> t = np.concatenate([t1, t1[-1] + 1 / 400 + t1])
    >>> x = np.concatenate([u, u[::-1]])
    >>> pose = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    >>> rec = Recording(t, {"P": np.concatenate([p1, p1[::-1]])},
    ...                 {"acquisition_id": "s", "speed_m_s": 0.005,
    ...                  "crossing_angle_rad": np.pi / 6}, pose)
    >>> round(estimate_width(rec, method="half").width_m * 1000, 2)
    4.0
    >>> round(estimate_width(rec, method="paper").width_m * 1000, 2)  # 4 / cos(30 deg)
    4.62
    """
    check_option("method", method, WIDTH_METHODS)
    if method == "calibrated":
        if not isinstance(line_spread, LineSpread):
            raise TypeError(
                f"method='calibrated' needs 'line_spread', a LineSpread "
                f"(cracklib.tactile.calibrate_line_spread), got {type(line_spread).__name__}."
            )
        half = estimate_width(recording, speed_m_s=speed_m_s, method="half", processed=processed,
                              crossing_angle_rad=crossing_angle_rad)  # fmt: skip
        return calibrate_width(half, line_spread)
    if line_spread is not None:
        raise ValueError(f"'line_spread' applies to method='calibrated' only, got it with "
                         f"method={method!r}.")  # fmt: skip
    if method == "half":
        angle = (
            recording.meta.get("crossing_angle_rad", 0.0)
            if crossing_angle_rad is None else crossing_angle_rad
        )  # fmt: skip
        angle = _check_angle(angle)
    elif crossing_angle_rad is not None:
        raise ValueError(
            f"'crossing_angle_rad' applies to method='half' only (the other methods are the "
            f"paper's rule and its refinements, uncorrected), got it with method={method!r}."
        )
    speed = speed_m_s if speed_m_s is not None else recording.meta.get("speed_m_s")
    if speed is None:
        raise ValueError(f"recording {recording.name!r}: no 'speed_m_s' in its metadata.")
    speed = check_positive("speed_m_s", speed)
    if processed is None:
        from cracklib.tactile.signals import preprocess

        chans = ("D1", "D2", "D3", "P") if method == "fused" else ("P",)
        processed = preprocess(recording, channels=chans)
    passes = split_passes(recording)
    t_raw = recording.t_s
    out = []
    for idx in passes:
        lo, hi = t_raw[idx[0]], t_raw[idx[-1]]
        sel = (processed.t_s >= lo) & (processed.t_s <= hi)
        t = processed.t_s[sel]
        p = processed.filtered["P"][sel]
        if len(t) < 5:
            out.append(PassWidth(None, None, "pass too short"))
            continue
        if method == "half":
            out.append(width_half_level(t, p, speed_m_s=speed, crossing_angle_rad=angle))
            continue
        w = width_from_pass(t, p, speed_m_s=speed, subsample=method != "paper")
        if method == "fused" and w.width_m is not None:
            dsum = sum(processed.filtered[c][sel] for c in ("D1", "D2", "D3"))
            wd = width_from_pass(t, dsum, speed_m_s=speed, subsample=True)
            if wd.width_m is None:
                wd = width_from_pass(t, -dsum, speed_m_s=speed, subsample=True)
            if wd.width_m is not None:
                w = PassWidth((w.width_m + wd.width_m) / 2, w.edges_s, "")
        out.append(w)
    good = [p.width_m for p in out if p.width_m is not None]
    if not good:
        reasons = "; ".join(p.reason for p in out) or "no pass long enough"
        return WidthEstimate(None, tuple(out), method, reasons)
    return WidthEstimate(float(np.mean(good)), tuple(out), method)


def calibrate_width(estimate: WidthEstimate, line_spread: LineSpread) -> WidthEstimate:
    """A half-level width estimate read through the instrument's line-spread.

    Each pass's seen width becomes the groove width that reads it
    (:meth:`~cracklib.tactile.linespread.LineSpread.groove_width`); a pass
    below the resolution gives no width, with the reason
    ``'below resolution: '``. The estimate is the mean over the passes with
    a width.

    Parameters
    ----------
    estimate : WidthEstimate
        From :func:`estimate_width` with ``method='half'``.
    line_spread : LineSpread
        From :func:`calibrate_line_spread`.

    Returns
    -------
    WidthEstimate
        ``method='calibrated'``.

    Examples
    --------
    >>> from cracklib.tactile.linespread import LineSpread
    >>> ls = LineSpread(scale_m=1e-3, shape=1.0, offset_m=0.1e-3, noise_m=0.1e-3)
    >>> seen = WidthEstimate(None, (PassWidth(float(ls.seen_width(3e-3))), PassWidth(1.5e-3)),
    ...                      "half")
    >>> cal = calibrate_width(seen, ls)
    >>> round(cal.width_m * 1e3, 3), cal.passes[1].reason[:17]
    (3.0, 'below resolution:')
    """
    if not isinstance(estimate, WidthEstimate) or estimate.method != "half":
        raise ValueError(f"'estimate' must be a WidthEstimate of method 'half', got "
                         f"{getattr(estimate, 'method', type(estimate).__name__)!r}.")  # fmt: skip
    if not isinstance(line_spread, LineSpread):
        raise TypeError(f"'line_spread' must be a LineSpread, got {type(line_spread).__name__}.")
    out = []
    for p in estimate.passes:
        if p.width_m is None:
            out.append(p)
            continue
        w, reason = line_spread.groove_width(p.width_m)
        out.append(PassWidth(w, p.edges_s, reason))
    good = [p.width_m for p in out if p.width_m is not None]
    if not good:
        reasons = "; ".join(p.reason for p in out) or "no pass long enough"
        return WidthEstimate(None, tuple(out), "calibrated", reasons)
    return WidthEstimate(float(np.mean(good)), tuple(out), "calibrated")


def calibrate_line_spread(recordings, *, width_key: str = "calibration_width_m") -> LineSpread:
    """Fit the instrument's line-spread to scans of grooves of known widths.

    Each scan's half-level width (:func:`estimate_width`, ``method='half'``,
    its crossing angle from ``meta['crossing_angle_rad']``) against the printed
    width in its metadata; :func:`~cracklib.tactile.linespread.fit_line_spread`
    fits the spread to those pairs. Only the scans and their widths enter: a
    finger with another spot fits another spread.

    Parameters
    ----------
    recordings : iterable of Recording
        Start -> end -> start scans across calibration grooves (e.g.
        :func:`emulator.calibration.calibration_scans`, or a lab's own), each
        with ``meta[width_key]`` in metres.
    width_key : str
        The metadata key of the printed width.

    Returns
    -------
    LineSpread
        With the scans' widths and seen widths (``widths_m``, ``seen_m``).

    Raises
    ------
    ValueError
        No recordings, a recording without ``meta[width_key]``, or fewer than
        three widths that gave a seen width.
    """
    recs = list(recordings)
    if not recs:
        raise ValueError("'recordings': no calibration scans.")
    widths, seen = [], []
    for rec in recs:
        w = rec.meta.get(width_key)
        if w is None:
            raise ValueError(f"recording {rec.name!r}: no {width_key!r} in its metadata (the "
                             f"calibration groove's printed width, m).")  # fmt: skip
        est = estimate_width(rec, method="half")
        widths.append(float(w))
        seen.append(np.nan if est.width_m is None else est.width_m)
    return fit_line_spread(widths, seen)


def polyline_length(points) -> float:
    """Euclidean length of a polyline (any units; the paper's branch length).

    Examples
    --------
    >>> polyline_length([[0, 0], [3, 4], [3, 10]])
    11.0
    """
    pts = check_points("points", points, dim=np.shape(points)[-1] if np.ndim(points) == 2 else 2)
    if len(pts) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def orientation_rad(start, end) -> float:
    """atan2 of end minus start, folded into [0, pi): a branch has no direction.

    Examples
    --------
    >>> round(float(np.degrees(orientation_rad([0, 0], [-1, -1]))), 6)
    45.0
    """
    d = np.asarray(end, float)[:2] - np.asarray(start, float)[:2]
    a = float(np.mod(np.arctan2(d[1], d[0]), np.pi))
    return 0.0 if np.isclose(a, np.pi) else a


def characterise_nodes(recordings, *, methods=None, line_spread=None):
    """Width, length and orientation of every scanned node, beside its ground truth.

    Two protocols are scored side by side where the metadata allows:

    - **physical** (the emulator's truth): width against the true width at the
      crossing (``truth.width_m``); length and orientation against the true
      graph's branch that vision's branch was matched to one-to-one
      (``matched``, :func:`emulator.rig.match_to_truth`), lengths compared
      over the matched geometry (a split or merged group's summed lengths);
    - **paper** (``truth_paper``: the same vision pipeline on an unoccluded,
      unrotated render, nodes remapped by the known rotation to the nearest
      ground branch): columns prefixed ``paper_``.

    A folder without ``matched`` falls back to ``truth.length_m`` and
    ``truth.orientation_rad`` (whatever branch its truth names).

    Parameters
    ----------
    recordings : list of Recording
        Online scans whose ``meta`` holds ``truth`` (``label``, ``width_m``, ...)
        and ``measured`` (``length_m``, ``orientation_rad``, optionally
        ``crossing_angle_rad``), optionally ``matched``, ``detection_truth``
        and ``truth_paper``.
    methods : sequence of str, optional
        Width methods (:data:`WIDTH_METHODS`); ``'half'`` corrects the
        crossing angle with ``measured.crossing_angle_rad`` (vision's tangent).
        Default: :data:`RAW_WIDTH_METHODS`, and ``'calibrated'`` where
        ``line_spread`` is given.
    line_spread : LineSpread, optional
        The instrument's line-spread (:func:`calibrate_line_spread`), for
        ``'calibrated'``: the half-level widths read through it.

    Returns
    -------
    pandas.DataFrame
        One row per recording, indexed by acquisition id: the truth, the
        measurements, ``width_<method>_m`` (NaN with ``width_<method>_reason``
        when a scan gives no width), the relative errors
        ``rel_err_width_<method>``, ``rel_err_length``, ``rel_err_orientation``
        (the paper's definition), ``rel_err_orientation_of_90`` and
        ``orientation_err_deg`` (NaN where the scan crossed no true crack),
        ``topology`` of the match, ``detection`` (exploration and detection)
        with ``true_crack_branches``, and the ``paper_`` columns.
    """
    import pandas as pd

    if methods is None:
        methods = RAW_WIDTH_METHODS + (("calibrated",) if line_spread is not None else ())
    methods = tuple(check_option("methods", m, WIDTH_METHODS) for m in methods)
    if "calibrated" in methods and not isinstance(line_spread, LineSpread):
        raise TypeError(f"width method 'calibrated' needs 'line_spread', a LineSpread "
                        f"(calibrate_line_spread), got {type(line_spread).__name__}.")  # fmt: skip
    rows = []
    for rec in recordings:
        meta = rec.meta
        truth, meas = meta.get("truth") or {}, meta.get("measured") or {}
        matched, paper = meta.get("matched"), meta.get("truth_paper") or {}
        detection = meta.get("detection_truth") or {}
        crack = rec.label == "crack"
        true_len = truth.get("length_m", np.nan)
        true_ori = truth.get("orientation_rad", np.nan)
        meas_len = meas.get("length_m", np.nan)
        if matched is not None:
            true_len = matched.get("length_m")
            true_ori = matched.get("orientation_rad")
        row = {"acquisition_id": rec.name, "label": rec.label,
               "exploration": meta.get("exploration"), "modality": meta.get("modality"),
               "detection": f"{meta.get('exploration')}-d{meta.get('detection', 0)}",
               "topology": None if matched is None else matched.get("topology"),
               "true_crack_branches": detection.get("n_branches", np.nan),
               "true_width_m": truth.get("width_m", np.nan),
               "true_length_m": np.nan if true_len is None else true_len,
               "true_orientation_rad": np.nan if true_ori is None else true_ori,
               "true_crossing_angle_deg": np.degrees(truth["crossing_angle_rad"])
               if truth.get("crossing_angle_rad") is not None else np.nan,
               "n_grooves_crossed": truth.get("n_grooves_crossed", np.nan),
               "length_m": meas_len, "orientation_rad": meas.get("orientation_rad", np.nan),
               "crossing_angle_deg": np.degrees(meas.get("crossing_angle_rad", 0.0)),
               "paper_true_branches": paper.get("n_branches", np.nan),
               "paper_true_length_m": paper.get("length_m", np.nan),
               "paper_true_width_m": paper.get("width_m", np.nan)}  # fmt: skip
        half = None
        for m in methods:
            kw = {}
            if m in ("half", "calibrated"):
                angle = float(meas.get("crossing_angle_rad", 0.0))
                kw["crossing_angle_rad"] = angle if abs(angle) < np.radians(80) else 0.0
            if m == "calibrated":
                if half is None:
                    half = estimate_width(rec, method="half", **kw)
                est = calibrate_width(half, line_spread)
            else:
                est = estimate_width(rec, method=m, **kw)
                half = est if m == "half" else half
            w = np.nan if est.width_m is None else est.width_m
            row[f"width_{m}_m"] = w
            row[f"width_{m}_reason"] = est.reason
            row[f"rel_err_width_{m}"] = _rel(w, truth.get("width_m")) if crack else np.nan
            row[f"paper_rel_err_width_{m}"] = _rel(w, paper.get("width_m")) if crack else np.nan
        row["rel_err_length"] = row["rel_err_orientation"] = np.nan
        row["rel_err_orientation_of_90"] = row["orientation_err_deg"] = np.nan
        if crack and meas_len == meas_len and true_len is not None and true_len == true_len:
            if matched is not None:  # matched geometry: a split / merged group's sums
                row["rel_err_length"] = _rel(matched["group_measured_length_m"],
                                             matched["group_true_length_m"])  # fmt: skip
            else:
                row["rel_err_length"] = _rel(meas_len, true_len)
            err = float(orientation_error_rad(meas["orientation_rad"], true_ori))
            row["orientation_err_deg"] = float(np.degrees(err))
            row["rel_err_orientation"] = float(
                orientation_relative_error(meas["orientation_rad"], true_ori)
            )
            row["rel_err_orientation_of_90"] = err / (np.pi / 2)
        row["paper_rel_err_length"] = row["paper_rel_err_orientation"] = np.nan
        row["paper_orientation_err_deg"] = np.nan
        if crack and paper.get("length_m") is not None and meas_len == meas_len:
            row["paper_rel_err_length"] = _rel(meas_len, paper["length_m"])
            err = float(orientation_error_rad(meas["orientation_rad"], paper["orientation_rad"]))
            row["paper_orientation_err_deg"] = float(np.degrees(err))
            row["paper_rel_err_orientation"] = float(
                orientation_relative_error(meas["orientation_rad"], paper["orientation_rad"])
            )
        rows.append(row)
    return pd.DataFrame(rows).set_index("acquisition_id")


def split_recordings(recordings, *, train_setup: str, source: str = "the recordings"):
    """A collaborator's folder, split into nodes to characterise and training scans.

    Scans with an ``exploration`` in their metadata are the nodes (the
    online scans); the others of ``train_setup`` train the classifiers. A
    folder without explorations characterises every scan not of
    ``train_setup``.

    Parameters
    ----------
    recordings : list of Recording
        E.g. :func:`cracklib.pipeline.io.load_recordings`.
    train_setup : str
        Setup of the training scans.
    source : str
        Named in the error message.

    Returns
    -------
    nodes : list of Recording
    train : list of Recording
    true_branches : dict of str to int
        Exploration -> true branch count, where the metadata gives one.

    Examples
    --------
    >>> from cracklib.types import Recording
    >>> t = np.arange(3) / 400
    >>> recs = [Recording(t, {"P": t}, {"acquisition_id": f"a{k}", "setup": s, **extra})
    ...         for k, (s, extra) in enumerate([("lab", {}), ("lab", {"exploration": "e0",
    ...                                          "true_branches": 2})])]
    >>> nodes, train, tb = split_recordings(recs, train_setup="lab")
    >>> [r.name for r in nodes], [r.name for r in train], tb
    (['a1'], ['a0'], {'e0': 2})
    """
    recordings = list(recordings)
    nodes = [r for r in recordings if r.meta.get("exploration") is not None]
    train = [
        r for r in recordings
        if r.meta.get("exploration") is None and r.meta.get("setup") == train_setup
    ]  # fmt: skip
    if not nodes:
        nodes = [r for r in recordings if r.meta.get("setup") != train_setup]
    if not nodes or not train:
        setups = sorted({str(r.meta.get("setup")) for r in recordings})
        raise ValueError(
            f"{source}: need scans to characterise and training scans of setup {train_setup!r}; "
            f"found {len(nodes)} and {len(train)} (setups: {', '.join(setups)})."
        )
    true_branches = {r.meta["exploration"]: int(r.meta["true_branches"])
                     for r in nodes if "true_branches" in r.meta}  # fmt: skip
    return nodes, train, true_branches
