"""The raster baseline: cover the whole tile with parallel scan lines."""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cracklib.check import check_int, check_option, check_positive
from cracklib.planning.timing import TimeModel

__all__ = ["RASTER_PATTERNS", "RasterPlan", "raster_plan"]


#: Patterns of :func:`raster_plan`.
RASTER_PATTERNS = ("meander", "scans")


# ---------------------------------------------------------------------------
# Raster baseline
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class RasterPlan:
    """The paper's full-surface scan: parallel lines across the tile.

    Attributes
    ----------
    lines_m : (L, 2, 3) ndarray of float
        Start and end of each line in execution order, world metres.
    pattern : str
        ``'meander'`` or ``'scans'`` (see :func:`raster_plan`).
    spacing_m : float
        Distance between neighbouring lines, m.
    scan_m : float
        Sliding distance in contact, m.
    travel_m : float
        Travel distance at approach height, m.
    duration_s : float
        Robot time, s.
    time_model : TimeModel
        The time model used.
    """

    lines_m: np.ndarray
    pattern: str
    spacing_m: float
    scan_m: float
    travel_m: float
    duration_s: float
    time_model: TimeModel

    @property
    def n_lines(self) -> int:
        """Number of lines."""
        return len(self.lines_m)

    @property
    def waypoints_m(self) -> np.ndarray:
        """(W, 3) robot waypoints in execution order, m."""
        lift = np.array([0.0, 0.0, self.time_model.approach_height_m])
        if self.pattern == "meander":
            pts = self.lines_m.reshape(-1, 3)
            return np.vstack([pts[:1] + lift, pts, pts[-1:] + lift])
        return np.array(
            [p for a, b in self.lines_m for p in (a + lift, a, b, a, a + lift)]
        ).reshape(-1, 3)


def raster_plan(
    tile_size_m: float | Sequence[float] = 0.125,
    *,
    n_lines: int = 10,
    pattern: str = "meander",
    origin_m: Sequence[float] = (0.0, 0.0, 0.0),
    time_model: TimeModel | None = None,
) -> RasterPlan:
    """The paper's baseline: scan the whole tile along parallel lines.

    The lines run along world y across the full tile, placed left to right
    along x at the centres of ``n_lines`` equal strips (12.5 mm apart on a
    125 mm tile).

    Parameters
    ----------
    tile_size_m : float or (2,) sequence of float
        Tile side, m (square), or (width along x, length along y), m.
        Default 0.125 (the paper's 125 x 125 mm tiles).
    n_lines : int
        Number of lines (>= 1; the paper: 10 points from left to right).
    pattern : {'meander', 'scans'}
        ``'meander'``: one touch-down, the lines joined in contact (up one,
        across to the next, down it, ...), one retract; ~5 min on a 125 mm
        tile with the default time model, as the paper reports.
        ``'scans'``: each line is a separate scan like a planned node
        (approach, start -> end -> start, retract), with travel between
        lines; about twice as long.
    origin_m : (3,) sequence of float
        World position of the tile's corner (x, y minimum, top surface), m.
    time_model : TimeModel, optional
        Default ``TimeModel()``.

    Returns
    -------
    RasterPlan
        Lines, distances and ``duration_s``.

    Raises
    ------
    ValueError
        If a size is not positive, ``n_lines`` < 1, ``pattern`` is unknown or
        ``origin_m`` is not 3 finite numbers.

    References
    ----------
    Palermo et al., section "Comparison Between Motion Planning and Complete
    Explorations": "10 points (from left to right) were sent to the control
    of the robot"; the full scan took ~5 min.

    Examples
    --------
    >>> plan = raster_plan()
    >>> plan.n_lines, round(plan.spacing_m, 4), plan.duration_s
    (10, 0.0125, 290.5)
    >>> round(raster_plan(pattern="scans").duration_s, 2)
    682.25
    """
    if isinstance(tile_size_m, numbers.Real):
        width = length = check_positive("tile_size_m", tile_size_m)
    else:
        size = np.asarray(tile_size_m, dtype=float)
        if size.shape != (2,):
            raise ValueError(
                f"'tile_size_m' must be a number or (width, length), got shape {size.shape}."
            )
        width = check_positive("tile_size_m[0]", float(size[0]))
        length = check_positive("tile_size_m[1]", float(size[1]))
    n_lines = check_int("n_lines", n_lines, low=1)
    check_option("pattern", pattern, RASTER_PATTERNS)
    origin = np.asarray(origin_m, dtype=float)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise ValueError(f"'origin_m' must be 3 finite numbers (x, y, z) in m, got {origin_m!r}.")
    if time_model is None:
        time_model = TimeModel()
    if not isinstance(time_model, TimeModel):
        raise TypeError(f"'time_model' must be a TimeModel, got {type(time_model).__name__}.")
    return _raster_plan(width, length, int(n_lines), pattern, origin, time_model)


def _raster_plan(width, length, n_lines, pattern, origin, tm: TimeModel) -> RasterPlan:
    spacing = width / n_lines
    x = (np.arange(n_lines) + 0.5) * spacing
    y0 = np.zeros(n_lines)
    y1 = np.full(n_lines, length)
    if pattern == "meander":
        odd = np.arange(n_lines) % 2 == 1
        y0[odd], y1[odd] = length, 0.0
    z = np.zeros(n_lines)
    lines = np.stack([np.column_stack([x, y0, z]), np.column_stack([x, y1, z])], axis=1)
    lines = lines + origin
    lines.setflags(write=False)
    if pattern == "meander":
        scan_m = n_lines * length + (n_lines - 1) * spacing
        travel_m = 0.0
        duration = 2.0 * tm.vertical_s + tm.dwell_s + scan_m / tm.scan_speed_m_s
    else:
        scan_m = 2.0 * n_lines * length
        travel_m = (n_lines - 1) * spacing
        duration = n_lines * tm.scan_duration_s(length) + tm.travel_duration_s(travel_m)
    return RasterPlan(
        lines_m=lines,
        pattern=pattern,
        spacing_m=spacing,
        scan_m=float(scan_m),
        travel_m=float(travel_m),
        duration_s=float(duration),
        time_model=tm,
    )
