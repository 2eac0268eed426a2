"""Small frozen types shared by every stage: recordings and crack graphs.

:class:`Recording` is the tactile contract of DESIGN.md (columns ``t`` (s),
``D1``, ``D2``, ``D3``, ``P``; metadata: sample rate, setup, surface, node, scan
start / end, speed, label and ground truth when known). :class:`CrackGraph`
and :class:`Branch` are what vision returns and planning consumes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Branch", "CrackGraph", "CHANNELS", "LABELS", "UNITS", "Recording"]


@dataclass(frozen=True)
class Branch:
    """One edge of a crack's skeleton graph, between two graph vertices.

    Attributes
    ----------
    points_px : (N, 2) ndarray of float
        Skeleton pixels along the branch, ordered from ``start_node`` to
        ``end_node``, as (x, y) = (column, row) pixel coordinates. An end at a
        junction is the point where the junction's arms' centre lines meet
        (the skeleton's own junction, the medial axis's, lies off it by up to
        half the strokes' width); the skeleton pixels within two half-widths
        of it are left out.
    length_px : float
        Length of the branch in pixels: Euclidean polyline over the branch
        points after Douglas-Peucker simplification (1 px tolerance), so that
        the 8-connected staircase of a diagonal does not inflate it. A branch
        that ends at an end point is extended by the local half-width of the
        mask (the skeleton stops half a width short of a tip).
    orientation_rad : float
        ``atan2`` of end minus start point, folded into [0, pi): a branch has
        no direction. Measured in the pixel frame (x right, y down), so a
        positive angle turns clockwise on screen.
    midpoint_px : (2,) ndarray of float
        The point at half the branch's arc length (the paper's "middle point"),
        along the skeleton chain: a junction end's move to where the centre
        lines meet lengthens the branch but leaves its scan point where it was
        (a short arm's midpoint pulled towards its junction would be scanned
        across the other arms' grooves too).
    normal : (2,) ndarray of float
        Unit vector across the branch at its midpoint (the local tangent
        turned by +90 degrees); the scan direction for touch.
    start_node, end_node : int
        Indices of the vertices the branch joins (equal for a closed ring).
    width_px : float
        Median mask width along the branch, from the distance transform on
        the skeleton (within about half a pixel), NaN when unknown.
    """

    points_px: np.ndarray
    length_px: float
    orientation_rad: float
    midpoint_px: np.ndarray
    normal: np.ndarray
    start_node: int
    end_node: int
    width_px: float = float("nan")

    @property
    def tangent(self) -> np.ndarray:
        """Unit vector along the branch at its midpoint."""
        return np.array([self.normal[1], -self.normal[0]])


@dataclass(frozen=True)
class CrackGraph:
    """A crack turned into a graph: mask, skeleton, branches and vertices.

    An empty graph (no branch) means "no crack found"; it is a result, not
    an error.

    Attributes
    ----------
    mask : (M, N) ndarray of bool
        Crack pixels.
    skeleton : (M, N) ndarray of bool
        One-pixel-wide skeleton of ``mask`` after pruning.
    branches : tuple of Branch
        Edges of the skeleton graph.
    nodes_px : (V, 2) ndarray of float
        Graph vertices (end and branch points) in (x, y) pixels; a junction
        where its arms' centre lines meet (:attr:`Branch.points_px`).
    node_degree : (V,) ndarray of int
        Degree of each vertex (a self-loop counts twice).
    method : str
        Segmentation method that produced the mask.
    stages : dict of str to ndarray
        Intermediate images of the processing chain, for figures.
    """

    mask: np.ndarray
    skeleton: np.ndarray
    branches: tuple[Branch, ...]
    nodes_px: np.ndarray
    node_degree: np.ndarray
    method: str = "paper"
    stages: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_branches(self) -> int:
        """Number of branches (edges)."""
        return len(self.branches)

    @property
    def is_empty(self) -> bool:
        """True when no crack was found."""
        return len(self.branches) == 0

    @property
    def endpoints_px(self) -> np.ndarray:
        """(K, 2) vertices of degree 1, in (x, y) pixels."""
        return self.nodes_px[self.node_degree == 1].reshape(-1, 2)

    @property
    def junctions_px(self) -> np.ndarray:
        """(J, 2) vertices of degree >= 3 (branching points), in (x, y) pixels."""
        return self.nodes_px[self.node_degree >= 3].reshape(-1, 2)

    @property
    def midpoints_px(self) -> np.ndarray:
        """(B, 2) branch midpoints, in (x, y) pixels."""
        if not self.branches:
            return np.zeros((0, 2))
        return np.array([b.midpoint_px for b in self.branches], dtype=float)

    def midpoint_graph(self):
        """Fully connected graph of branch midpoints with Euclidean weights.

        The paper's reduced graph (its figure of processing stages, panel h).

        Returns
        -------
        networkx.Graph
            Node ``i`` is branch ``i`` with attribute ``pos`` (x, y); every pair
            of nodes is joined by an edge whose ``weight`` is their distance in px.
        """
        import networkx as nx

        g = nx.Graph()
        mids = self.midpoints_px
        for i, p in enumerate(mids):
            g.add_node(i, pos=tuple(p))
        for i in range(len(mids)):
            for j in range(i + 1, len(mids)):
                g.add_edge(i, j, weight=float(np.hypot(*(mids[i] - mids[j]))))
        return g


CHANNELS = ("D1", "D2", "D3", "P")


LABELS = ("crack", "no_crack")


#: Units of the channel values a recording may state in its ``units`` metadata.
UNITS = ("adc_counts", "volts")


_POSE = ("x", "y", "z")


@dataclass(frozen=True, eq=False)
class Recording:
    """One acquisition: sample times, the four channels, optional pose, metadata.

    Attributes
    ----------
    t_s : (T,) ndarray of float
        Sample times, s.
    channels : mapping of str to (T,) ndarray of float
        ``'D1'``, ``'D2'``, ``'D3'``, ``'P'`` (a subset is allowed for a
        collaborator's sensor; the features state which they need).
    meta : mapping
        At least ``acquisition_id`` (str). Known keys: ``sample_rate_hz``,
        ``units`` (``'adc_counts'`` or ``'volts'``), ``setup``, ``surface_id``,
        ``node_id``, ``scan_start_m``, ``scan_end_m``, ``speed_m_s``, ``label``
        (one of :data:`LABELS`), ``truth`` (ground-truth geometry, a dict).
    pose_m : (T, 3) ndarray of float, optional
        Fingertip position (world), m.

    Notes
    -----
    Construction checks only shapes; :meth:`check` checks the content
    (finite values, increasing time) and is what processing stages call, so a
    collaborator's imperfect file still loads and the error names it.

    Examples
    --------
    >>> t = np.arange(4) / 400
    >>> rec = Recording(t, {c: np.zeros(4) for c in CHANNELS}, {"acquisition_id": "a0"})
    >>> rec.n_samples, rec.sample_rate_hz, rec.name
    (4, 400.0, 'a0')
    """

    t_s: np.ndarray
    channels: Mapping[str, np.ndarray]
    meta: Mapping = field(default_factory=dict)
    pose_m: np.ndarray | None = None

    def __post_init__(self):
        t = np.asarray(self.t_s, dtype=float)
        if t.ndim != 1:
            raise ValueError(f"recording {self._id()}: 't_s' must be 1D, got shape {t.shape}.")
        object.__setattr__(self, "t_s", t)
        if not isinstance(self.channels, Mapping) or not self.channels:
            raise ValueError(f"recording {self._id()}: 'channels' must be a non-empty mapping.")
        chans = {}
        for name, values in self.channels.items():
            arr = np.asarray(values, dtype=float)
            if arr.shape != t.shape:
                raise ValueError(
                    f"recording {self._id()}: channel {name!r} has shape {arr.shape}, "
                    f"but 't_s' has {t.shape}."
                )
            chans[str(name)] = arr
        object.__setattr__(self, "channels", chans)
        meta = dict(self.meta)
        meta.setdefault("acquisition_id", "unnamed")
        object.__setattr__(self, "meta", meta)
        if self.pose_m is not None:
            pose = np.asarray(self.pose_m, dtype=float)
            if pose.shape != (len(t), 3):
                raise ValueError(
                    f"recording {self._id()}: 'pose_m' must have shape ({len(t)}, 3), "
                    f"got {pose.shape}."
                )
            object.__setattr__(self, "pose_m", pose)

    def _id(self) -> str:
        meta = self.meta if isinstance(self.meta, Mapping) else {}
        return repr(meta.get("acquisition_id", "unnamed"))

    @property
    def name(self) -> str:
        """The acquisition id."""
        return str(self.meta["acquisition_id"])

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return len(self.t_s)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample, s."""
        return float(self.t_s[-1] - self.t_s[0]) if len(self.t_s) > 1 else 0.0

    @property
    def sample_rate_hz(self) -> float:
        """The stated sample rate, or the mean rate over the time column's span.

        The span, not the median step: a logger with integer-millisecond
        stamps at 400 Hz steps 2, 3, 2, 3 ms, whose median reads 500 Hz.
        """
        if "sample_rate_hz" in self.meta:
            return float(self.meta["sample_rate_hz"])
        if len(self.t_s) < 2:
            raise ValueError(
                f"recording {self._id()}: cannot infer a sample rate from one sample."
            )
        return float((len(self.t_s) - 1) / (self.t_s[-1] - self.t_s[0]))

    @property
    def label(self) -> str | None:
        """Ground-truth label when known."""
        return self.meta.get("label")

    def check(self, *, channels=CHANNELS) -> Recording:
        """Raise a ValueError naming this recording if its content is unusable.

        Checks: the channels asked for are present, values are finite, the time
        column is strictly increasing. Returns the recording.
        """
        missing = [c for c in channels if c not in self.channels]
        if missing:
            raise ValueError(
                f"recording {self._id()}: missing channel(s) {', '.join(missing)}; "
                f"it has {', '.join(self.channels)}."
            )
        if not np.all(np.isfinite(self.t_s)):
            raise ValueError(f"recording {self._id()}: the time column holds NaN or inf.")
        if len(self.t_s) > 1 and np.any(np.diff(self.t_s) <= 0):
            i = int(np.argmax(np.diff(self.t_s) <= 0))
            raise ValueError(
                f"recording {self._id()}: the time column is not strictly increasing "
                f"(sample {i + 1}: {self.t_s[i + 1]!r} after {self.t_s[i]!r})."
            )
        for c in channels:
            if not np.all(np.isfinite(self.channels[c])):
                raise ValueError(f"recording {self._id()}: channel {c!r} holds NaN or inf.")
        return self

    def to_frame(self):
        """The recording as a pandas DataFrame (columns t, channels, pose)."""
        import pandas as pd

        cols = {"t": self.t_s, **self.channels}
        if self.pose_m is not None:
            cols.update({k: self.pose_m[:, i] for i, k in enumerate(_POSE)})
        return pd.DataFrame(cols)

    @classmethod
    def from_frame(cls, frame, meta: Mapping) -> Recording:
        """Build from a DataFrame with a ``t`` column, channel columns and optional pose."""
        if "t" not in frame.columns:
            raise ValueError(
                f"recording {meta.get('acquisition_id', 'unnamed')!r}: no 't' column; "
                f"columns are {', '.join(map(str, frame.columns))}."
            )
        chans = {c: frame[c].to_numpy(float) for c in frame.columns if c in CHANNELS}
        pose = None
        if all(k in frame.columns for k in _POSE):
            pose = frame[list(_POSE)].to_numpy(float)
        return cls(frame["t"].to_numpy(float), chans, dict(meta), pose)
