"""Recordings: one tactile scan's streams and what is known about it.

The contract of DESIGN.md: columns ``t`` (s), ``D1``, ``D2``, ``D3``, ``P``
(raw ADC counts or volts, stated in the metadata), optional pose ``x``,
``y``, ``z`` (m); metadata: sample rate, setup, surface id, node id, scan
start / end (world, m), speed, label and ground-truth geometry when known.
The emulator writes them and a collaborator's own recordings load into the
same type (:func:`cracklib.io.read_csv_recording`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["CHANNELS", "LABELS", "UNITS", "Recording", "by_setup", "pick_examples"]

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


def by_setup(recordings, *, required=(), source: str = "the recordings") -> dict[str, list]:
    """Group recordings by ``meta['setup']``, checking that the required setups are there.

    Parameters
    ----------
    recordings : iterable of Recording
        A recording without a ``setup`` goes to ``'unknown'``.
    required : sequence of str
        Setups the caller needs (e.g. the training and the test setup).
    source : str
        What the recordings are, for the error message (a folder, ...).

    Returns
    -------
    dict of str to list of Recording
        In order of first appearance.

    Examples
    --------
    >>> t = np.arange(3) / 400
    >>> recs = [Recording(t, {"P": t}, {"acquisition_id": f"a{k}", "setup": s})
    ...         for k, s in enumerate(["lab", "field", "lab"])]
    >>> {k: len(v) for k, v in by_setup(recs, required=["lab"]).items()}
    {'lab': 2, 'field': 1}
    >>> by_setup(recs, required=["panda"])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: the recordings have no recording of setup 'panda'; their setups are lab, field...
    """
    out: dict[str, list] = {}
    for r in recordings:
        out.setdefault(str(r.meta.get("setup", "unknown")), []).append(r)
    for name in required:
        if name not in out:
            raise ValueError(
                f"{source} have no recording of setup {name!r}; their setups are "
                f"{', '.join(out) or 'none'}. Set the notebook's train_setup / test_setup "
                f"to one of them."
            )
    return out


def pick_examples(recordings, kinds=("flat", "bumpy", "crack"), *, min_crack_width_m=0.003):
    """The first recording of each surface kind, for a figure.

    The kind is the ground truth's ``truth['kind']``, else ``'crack'`` for a
    crack label and ``'flat'`` otherwise. For ``'crack'`` the first crack
    wider than ``min_crack_width_m`` is taken (a wide crack shows the
    signature best); where none is that wide (a collaborator's narrow cracks,
    or no width known) the widest crack is taken. Kinds with no recording
    are left out.

    Parameters
    ----------
    recordings : sequence of Recording
    kinds : sequence of str
    min_crack_width_m : float

    Returns
    -------
    dict of str to int
        Kind -> index into ``recordings``, in the order of ``kinds``.

    Examples
    --------
    >>> t = np.arange(10) / 400
    >>> ch = {c: np.zeros(10) for c in CHANNELS}
    >>> recs = [Recording(t, ch, {"acquisition_id": f"a{k}", "label": lab, "truth": tr})
    ...         for k, (lab, tr) in enumerate([("no_crack", {"kind": "flat"}),
    ...                                        ("crack", {"width_m": 0.0021}),
    ...                                        ("crack", {"width_m": 0.0025})])]
    >>> pick_examples(recs)
    {'flat': 0, 'crack': 2}
    """

    def kind_of(r):
        truth = r.meta.get("truth") or {}
        return truth.get("kind", "crack" if r.label == "crack" else "flat")

    def width(r):
        w = (r.meta.get("truth") or {}).get("width_m")
        return float(w) if isinstance(w, int | float) and not isinstance(w, bool) else np.nan

    out = {}
    for kind in kinds:
        idx = [i for i, r in enumerate(recordings) if kind_of(r) == kind]
        if not idx:
            continue
        if kind == "crack":
            widths = np.array([width(recordings[i]) for i in idx])
            wide = [i for i, w in zip(idx, widths, strict=True) if w > min_crack_width_m]
            if wide:
                idx = wide
            elif np.isfinite(widths).any():
                idx = [idx[int(np.nanargmax(widths))]]
        out[kind] = idx[0]
    return out
