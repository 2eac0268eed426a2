"""Tactile signal conditioning: the paper's chain before any feature.

Per channel: oversample 400 -> 800 Hz onto a uniform time grid, Butterworth
low-pass at 30 Hz (zero phase), derivative, the same Butterworth again
(paper, section "Experimental Methods for Frequency Domain Features").

Examples
--------
>>> import numpy as np
>>> from cracklib.types import Recording
>>> t = np.arange(2000) / 400.0
>>> rec = Recording(t, {"P": np.sin(2 * np.pi * 2 * t)}, {"acquisition_id": "a0"})
>>> pr = preprocess(rec, channels=("P",))
>>> pr.sample_rate_hz, pr.n_samples, pr.channels
(800.0, 3999, ('P',))
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from cracklib.check import check_int, check_positive
from cracklib.types import CHANNELS, Recording

__all__ = ["ProcessedRecording", "butter_sos", "preprocess", "preprocess_many"]

# A derivative whose every sample is below this many float64 epsilons of the
# signal's magnitude (per second) is rounding noise: see _preprocess_impl.
_ROUNDING = 1e3 * np.finfo(float).eps


@dataclass(frozen=True, eq=False)
class ProcessedRecording:
    """One recording after :func:`preprocess`.

    Attributes
    ----------
    t_s : (T,) ndarray of float
        The uniform time grid, s: ``t_s[0] + k / sample_rate_hz``.
    filtered : mapping of str to (T,) ndarray of float
        Each channel resampled and low-passed (the recording's units).
    derivative : mapping of str to (T,) ndarray of float
        Time derivative of ``filtered``, low-passed again (units per second).
    sample_rate_hz : float
        Rate of the grid, Hz (the ``target_rate_hz`` of :func:`preprocess`).
    cutoff_hz : float
        The low-pass cut-off used, Hz: nothing above it survives, which the
        feature stages use to work at a lower rate.
    meta : mapping
        The source recording's metadata (``acquisition_id``, ``label``, ...).
    """

    t_s: np.ndarray
    filtered: Mapping[str, np.ndarray]
    derivative: Mapping[str, np.ndarray]
    sample_rate_hz: float
    cutoff_hz: float
    meta: Mapping = field(default_factory=dict)

    @property
    def name(self) -> str:
        """The acquisition id."""
        return str(self.meta.get("acquisition_id", "unnamed"))

    @property
    def label(self) -> str | None:
        """Ground-truth label when known."""
        return self.meta.get("label")

    @property
    def channels(self) -> tuple[str, ...]:
        """The channels held, in processing order."""
        return tuple(self.derivative)

    @property
    def n_samples(self) -> int:
        """Number of samples of the grid."""
        return len(self.t_s)

    def stack(self, channels, *, which: str = "derivative") -> np.ndarray:
        """The given channels as one (n_channels, T) array (a new array).

        Raises a ValueError naming the recording when a channel is missing.
        """
        source = self.derivative if which == "derivative" else self.filtered
        missing = [c for c in channels if c not in source]
        if missing:
            raise ValueError(
                f"recording {self.name!r}: missing processed channel(s) "
                f"{', '.join(missing)}; it has {', '.join(source)}."
            )
        return np.stack([source[c] for c in channels])


def butter_sos(*, cutoff_hz: float, sample_rate_hz: float, order: int = 4) -> np.ndarray:
    """Second-order sections of a Butterworth low-pass.

    Parameters
    ----------
    cutoff_hz : float
        -3 dB frequency of one pass, Hz (zero-phase filtering squares the
        response: -6 dB at the cut-off).
    sample_rate_hz : float
        Rate of the signal to filter, Hz; the cut-off must be below its Nyquist.
    order : int
        Filter order.

    Returns
    -------
    (n_sections, 6) ndarray of float

    Examples
    --------
    >>> butter_sos(cutoff_hz=30.0, sample_rate_hz=800.0).shape
    (2, 6)
    """
    cutoff_hz = check_positive("cutoff_hz", cutoff_hz)
    sample_rate_hz = check_positive("sample_rate_hz", sample_rate_hz)
    order = _check_order(order)
    if cutoff_hz >= sample_rate_hz / 2:
        raise ValueError(
            f"'cutoff_hz' must be below the Nyquist frequency ({sample_rate_hz / 2:g} Hz "
            f"at {sample_rate_hz:g} Hz), got {cutoff_hz:g}."
        )
    return _butter_sos(cutoff_hz, sample_rate_hz, order)


def _butter_sos(cutoff_hz, sample_rate_hz, order):
    from scipy.signal import butter

    return butter(order, cutoff_hz, btype="low", fs=sample_rate_hz, output="sos")


def _check_order(order) -> int:
    return check_int("order", order, low=1)


def _padlen(sos: np.ndarray) -> int:
    """The default ``padlen`` of :func:`scipy.signal.sosfiltfilt` for ``sos``."""
    n_zeros = min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    return 3 * (2 * len(sos) + 1 - n_zeros)


def preprocess(
    recording: Recording,
    *,
    channels=CHANNELS,
    target_rate_hz: float = 800.0,
    cutoff_hz: float = 30.0,
    order: int = 4,
) -> ProcessedRecording:
    """Resample, low-pass, differentiate and low-pass again, per channel.

    Parameters
    ----------
    recording : Recording
        One acquisition; its sample rate (metadata ``sample_rate_hz``, else
        the median rate of its time column) must exceed ``2 * cutoff_hz``.
    channels : sequence of str
        Channels to process, e.g. ``('D2', 'D3', 'P')``.
    target_rate_hz : float
        Rate of the uniform output grid, Hz (the paper: 800).
    cutoff_hz : float
        Butterworth cut-off, Hz (the paper: 30); below the Nyquist of
        ``target_rate_hz`` and of the recording's own rate.
    order : int
        Butterworth order of one pass (zero-phase filtering doubles it).

    Returns
    -------
    ProcessedRecording

    Raises
    ------
    ValueError
        Naming the recording: a channel missing, NaN or inf, a time column
        that does not strictly increase, a sample rate at or below
        ``2 * cutoff_hz`` or a recording too short for the filter (the output
        grid must be longer than :func:`scipy.signal.sosfiltfilt`'s
        ``padlen``, 15 samples for order 4). Also ``cutoff_hz`` at or above
        the Nyquist frequency of ``target_rate_hz``.

    Notes
    -----
    The oversampling is **linear interpolation** (:func:`numpy.interp`) of
    each channel onto ``t_s[0] + k / target_rate_hz`` for every ``k`` that
    stays within the recording's time span: the emulator's (and an Arduino's)
    samples jitter, so a polyphase filter, which needs a uniform input, would
    first need this step anyway. For content at or below the 30 Hz cut-off
    sampled at 400 Hz, linear interpolation loses less than 0.7 % of the
    amplitude (``cos(pi * f / fs)`` at the mid-points, 0.2 % at 10 Hz).

    Filtering is :func:`scipy.signal.sosfiltfilt` (forward and backward,
    zero phase, odd extension at the edges); the derivative is
    :func:`numpy.gradient` with the grid step (central differences), in the
    channel's units per second. A channel whose derivative is only rounding
    noise (every sample below ``1000 * eps * (max|x| + 1) * rate``: a
    constant input) gets an exactly zero derivative, so its normalised
    features are zero rather than amplified noise. The filter's edge
    transient (``sosfiltfilt`` with its default ``padlen``) is absent for a
    constant and decays within ~0.2 s for a ramp.

    References
    ----------
    Palermo et al., section "Experimental Methods for Frequency Domain
    Features": over-sampled from 400 Hz to 800 Hz, Butterworth 30 Hz,
    derivative, Butterworth again.

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.types import Recording
    >>> t = np.arange(400) / 400.0
    >>> rec = Recording(t, {"P": 3.0 * t}, {"acquisition_id": "ramp"})
    >>> pr = preprocess(rec, channels=("P",))
    >>> round(float(np.median(pr.derivative["P"])), 6)
    3.0
    """
    channels, target_rate_hz, cutoff_hz, order = _check_options(
        channels, target_rate_hz, cutoff_hz, order
    )
    sos = _butter_sos(cutoff_hz, target_rate_hz, order)
    return _preprocess_one(recording, channels, target_rate_hz, cutoff_hz, sos)


def preprocess_many(
    recordings,
    *,
    channels=CHANNELS,
    target_rate_hz: float = 800.0,
    cutoff_hz: float = 30.0,
    order: int = 4,
) -> list[ProcessedRecording]:
    """:func:`preprocess` over several recordings, designing the filter once.

    Parameters
    ----------
    recordings : Recording, ProcessedRecording or iterable of them
        Already processed ones pass through unchanged.
    channels, target_rate_hz, cutoff_hz, order
        As in :func:`preprocess`.

    Returns
    -------
    list of ProcessedRecording

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.types import Recording
    >>> recs = [Recording(np.arange(100) / 400, {"P": np.ones(100)}, {"acquisition_id": i})
    ...         for i in ("a", "b")]
    >>> [p.name for p in preprocess_many(recs, channels=("P",))]
    ['a', 'b']
    """
    if isinstance(recordings, Recording | ProcessedRecording):
        recordings = [recordings]
    channels, target_rate_hz, cutoff_hz, order = _check_options(
        channels, target_rate_hz, cutoff_hz, order
    )
    sos = _butter_sos(cutoff_hz, target_rate_hz, order)
    return [
        r
        if isinstance(r, ProcessedRecording)
        else _preprocess_one(r, channels, target_rate_hz, cutoff_hz, sos)
        for r in recordings
    ]


def _check_options(channels, target_rate_hz, cutoff_hz, order):
    if isinstance(channels, str):
        channels = (channels,)
    channels = tuple(channels)
    if not channels:
        raise ValueError("'channels' must name at least one channel, got none.")
    target_rate_hz = check_positive("target_rate_hz", target_rate_hz)
    cutoff_hz = check_positive("cutoff_hz", cutoff_hz)
    order = _check_order(order)
    if cutoff_hz >= target_rate_hz / 2:
        raise ValueError(
            f"'cutoff_hz' must be below the Nyquist frequency of 'target_rate_hz' "
            f"({target_rate_hz / 2:g} Hz), got {cutoff_hz:g}."
        )
    return channels, target_rate_hz, cutoff_hz, order


def _preprocess_one(recording, channels, target_rate_hz, cutoff_hz, sos):
    """Check one recording against the (validated) options, then process it."""
    if not isinstance(recording, Recording):
        raise TypeError(f"'recording' must be a Recording, got {type(recording).__name__}.")
    recording.check(channels=channels)
    name = recording.name
    if recording.n_samples < 2:
        raise ValueError(
            f"recording {name!r}: too short to filter ({recording.n_samples} sample)."
        )
    source_rate_hz = recording.sample_rate_hz
    # A small tolerance: a 60 Hz time column's median step may read as 60.000000001 Hz.
    if not (np.isfinite(source_rate_hz) and source_rate_hz > 2 * cutoff_hz * (1 + 1e-9)):
        raise ValueError(
            f"recording {name!r}: sample rate {source_rate_hz:g} Hz is too low for the "
            f"{cutoff_hz:g} Hz cut-off (it needs more than {2 * cutoff_hz:g} Hz: the "
            f"cut-off must be below the Nyquist frequency)."
        )
    n_out = _grid_length(recording.t_s, target_rate_hz)
    if n_out <= _padlen(sos):
        raise ValueError(
            f"recording {name!r}: too short for the filter: {recording.n_samples} samples "
            f"({recording.duration_s:g} s) give {n_out} at {target_rate_hz:g} Hz, "
            f"it needs more than {_padlen(sos)} (sosfiltfilt's padlen)."
        )
    return _preprocess_impl(recording, channels, target_rate_hz, cutoff_hz, sos, n_out)


def _grid_length(t_s: np.ndarray, rate_hz: float) -> int:
    # A small tolerance keeps the last sample when the span is an exact multiple.
    return int(np.floor((t_s[-1] - t_s[0]) * rate_hz + 1e-9)) + 1


def _preprocess_impl(recording, channels, rate_hz, cutoff_hz, sos, n_out):
    from scipy.signal import sosfiltfilt

    t_src = recording.t_s
    t_new = t_src[0] + np.arange(n_out) / rate_hz
    stacked = np.stack([np.interp(t_new, t_src, recording.channels[c]) for c in channels])
    filtered = sosfiltfilt(sos, stacked, axis=-1)
    deriv = sosfiltfilt(sos, np.gradient(filtered, 1.0 / rate_hz, axis=-1), axis=-1)
    # A constant channel: its derivative is rounding noise (~eps * |x| * rate), which
    # the normalised features would blow up; make it exactly zero.
    floor = _ROUNDING * (np.max(np.abs(filtered), axis=-1) + 1.0) * rate_hz
    deriv[np.max(np.abs(deriv), axis=-1) <= floor] = 0.0
    return ProcessedRecording(
        t_s=t_new,
        filtered={c: filtered[i] for i, c in enumerate(channels)},
        derivative={c: deriv[i] for i, c in enumerate(channels)},
        sample_rate_hz=float(rate_hz),
        cutoff_hz=float(cutoff_hz),
        meta=dict(recording.meta),
    )
