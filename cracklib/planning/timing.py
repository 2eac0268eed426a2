"""The robot's time model: how long moves and scans take."""

from __future__ import annotations

from dataclasses import dataclass

from cracklib.check import check_positive

__all__ = ["TimeModel"]


# ---------------------------------------------------------------------------
# Time model
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class TimeModel:
    """Robot motion times: speeds, approach height and settling dwell.

    A scan (one node, or one raster line with ``pattern='scans'``) is: a
    vertical approach from ``approach_height_m`` above the scan start, a
    ``dwell_s`` pause to settle in contact, a linear pass start -> end and
    back end -> start at ``scan_speed_m_s``, and a vertical retract. Between
    scans the robot travels in a straight line at approach height at
    ``travel_speed_m_s``. Accelerations are neglected (they only add a
    constant per move at these speeds).

    Attributes
    ----------
    travel_speed_m_s : float
        Free-space speed between scans, m/s (default 0.05).
    scan_speed_m_s : float
        Sliding speed in contact, m/s (default 0.005, 5 mm/s; the authors'
        earlier data set slid at 3.89 mm/s). Also the speed the width
        estimate multiplies by.
    vertical_speed_m_s : float
        Speed of the guarded vertical approach and retract, m/s
        (default 0.005: slow enough to touch down without impact).
    approach_height_m : float
        Clearance above the surface at which the robot travels and from
        which it approaches, m (default 0.04; >= 0).
    dwell_s : float
        Settling pause after each touch-down before the pass starts, s
        (default 2.0; >= 0).

    Notes
    -----
    The defaults reproduce the paper's two timings. One branch scanned across
    30 mm (the finger starting ~15 mm either side of the crack): 2 x 8 s
    vertical + 2 s dwell + 2 x 6 s sliding = 30 s (paper: ~30 s per branch).
    The full raster of a 125 mm tile, 10 lines 12.5 mm apart joined in
    contact (:func:`raster_plan`, ``pattern='meander'``): 16 s vertical + 2 s
    dwell + (10 x 125 + 9 x 12.5) mm / 5 mm/s = 290.5 s, ~4.8 min (paper:
    ~5 min).

    References
    ----------
    Palermo et al., sections "Tactile Data Acquisition" (vertical approach and
    retract, scan start -> end -> start) and "Comparison Between Motion
    Planning and Complete Explorations" (~5 min full scan, ~30 s per branch).

    Examples
    --------
    >>> TimeModel().scan_duration_s(0.03)
    30.0
    >>> TimeModel(scan_speed_m_s=0.01).travel_duration_s(0.1)
    2.0
    """

    travel_speed_m_s: float = 0.05
    scan_speed_m_s: float = 0.005
    vertical_speed_m_s: float = 0.005
    approach_height_m: float = 0.04
    dwell_s: float = 2.0

    def __post_init__(self):
        for name in ("travel_speed_m_s", "scan_speed_m_s", "vertical_speed_m_s"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        for name in ("approach_height_m", "dwell_s"):
            object.__setattr__(
                self, name, check_positive(name, getattr(self, name), allow_zero=True)
            )

    @property
    def vertical_s(self) -> float:
        """Time of one vertical approach or retract, in seconds."""
        return self.approach_height_m / self.vertical_speed_m_s

    def scan_duration_s(self, length_m: float, *, return_pass: bool = True) -> float:
        """Time of one scan of ``length_m`` metres: approach, dwell, pass(es), retract.

        Parameters
        ----------
        length_m : float
            Distance from scan start to scan end, m (>= 0).
        return_pass : bool
            Whether the scan comes back end -> start (the paper's scans do).

        Returns
        -------
        float
            Duration in seconds.
        """
        length_m = check_positive("length_m", length_m, allow_zero=True)
        passes = 2.0 if return_pass else 1.0
        return 2.0 * self.vertical_s + self.dwell_s + passes * length_m / self.scan_speed_m_s

    def travel_duration_s(self, distance_m: float) -> float:
        """Time to travel ``distance_m`` metres (>= 0) at approach height, in seconds."""
        distance_m = check_positive("distance_m", distance_m, allow_zero=True)
        return distance_m / self.travel_speed_m_s
