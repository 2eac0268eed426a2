"""The CNN's input images: a CWT scalogram and a spectrogram per channel.

Resized to a square and normalised (paper: 150 x 150, grey 0-1), from the
output of :func:`cracklib.tactile.preprocess`.

Examples
--------
>>> import numpy as np
>>> from cracklib.tactile import preprocess
>>> from cracklib.types import CHANNELS, Recording
>>> t = np.arange(2000) / 400.0
>>> rng = np.random.default_rng(0)
>>> rec = Recording(t, {c: rng.normal(0, 1, t.size) for c in CHANNELS},
...                 {"acquisition_id": "a0", "label": "crack"})
>>> cnn_images(preprocess(rec), channels=("P",)).shape
(1, 2, 150, 150)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cracklib.check import check_int, check_positive
from cracklib.tactile.features import _as_processed, sensor_channels
from cracklib.tactile.signals import ProcessedRecording
from cracklib.tactile.transforms import (
    _check_continuous,
    _check_freq_range,
    _cwt_apply,
    _cwt_bank,
    _decimation,
    _spectrogram,
    _spectrogram_steps,
)

__all__ = ["cnn_images", "cnn_images_many"]


# ---------------------------------------------------------------------------
# CNN images
# ---------------------------------------------------------------------------
def _resize(img: np.ndarray, size: int) -> np.ndarray:
    """Resize to (size, size): area averaging along a shrinking axis, else bilinear."""
    import cv2

    img = np.ascontiguousarray(img, dtype=np.float32)
    h, w = img.shape
    if w != size:
        interp = cv2.INTER_AREA if w > size else cv2.INTER_LINEAR
        img = cv2.resize(img, (size, h), interpolation=interp)
    if h != size:
        interp = cv2.INTER_AREA if h > size else cv2.INTER_LINEAR
        img = cv2.resize(img, (size, size), interpolation=interp)
    return img


def _normalise(img: np.ndarray) -> np.ndarray:
    """Min-max to 0-1 (all zeros for a constant image), float32."""
    lo, hi = float(img.min()), float(img.max())
    if hi - lo <= 0 or not np.isfinite(hi - lo):
        return np.zeros(img.shape, np.float32)
    return ((img - lo) / (hi - lo)).astype(np.float32)


@dataclass(frozen=True)
class _CnnOptions:
    wavelet: str
    size: int
    freq_range_hz: tuple
    window_s: float
    hop_s: float
    cwt_rate_hz: float | None
    spectrogram_rate_hz: float | None


def _cnn_options(wavelet, size, freq_range_hz, window_s, hop_s, cwt_rate_hz, spec_rate_hz):
    _check_continuous(wavelet)
    size = check_int("size", size, low=2)
    window_s = check_positive("window_s", window_s)
    hop_s = check_positive("hop_s", hop_s)
    for name, value in (("cwt_rate_hz", cwt_rate_hz), ("spectrogram_rate_hz", spec_rate_hz)):
        if value is not None:
            check_positive(name, value)
    return _CnnOptions(
        wavelet, size, tuple(freq_range_hz), window_s, hop_s, cwt_rate_hz, spec_rate_hz
    )


def _cnn_impl(pr: ProcessedRecording, chans, opt: _CnnOptions, banks: dict) -> np.ndarray:
    q_cwt, rate_cwt = _decimation(pr, opt.cwt_rate_hz, "cwt_rate_hz")
    lo, hi = _check_freq_range(opt.freq_range_hz, rate_cwt / 2)
    q_spec, rate_spec = _decimation(pr, opt.spectrogram_rate_hz, "spectrogram_rate_hz")
    nperseg, hop = _spectrogram_steps(pr, q_spec, rate_spec, opt.window_s, opt.hop_s)
    bank = banks.get(pr.sample_rate_hz)
    if bank is None:
        bank = _cwt_bank(opt.wavelet, np.geomspace(hi, lo, opt.size), pr.sample_rate_hz)
        banks[pr.sample_rate_hz] = bank
    data = pr.stack(chans)
    cwt = _cwt_apply(bank, data, q_cwt, np.complex64)
    spec = _spectrogram(data[:, ::q_spec], rate_spec, nperseg, hop, 80.0)
    out = np.empty((len(chans), 2, opt.size, opt.size), np.float32)
    for i in range(len(chans)):
        out[i, 0] = _normalise(_resize(cwt[i], opt.size))
        out[i, 1] = _normalise(_resize(spec[i], opt.size))
    return out


def cnn_images(
    processed: ProcessedRecording,
    *,
    channels=("D1", "D2", "D3", "P"),
    wavelet: str = "cgau1",
    size: int = 150,
    freq_range_hz=(1.0, 30.0),
    window_s: float = 0.32,
    hop_s: float = 0.04,
    cwt_rate_hz: float | None = 200.0,
    spectrogram_rate_hz: float | None = 100.0,
) -> np.ndarray:
    """The CNN's input: a CWT image and a spectrogram image per channel.

    Parameters
    ----------
    processed : ProcessedRecording
        Output of :func:`~cracklib.tactile.preprocess`.
    channels : str or sequence of str
        A name of :data:`SENSOR_SUBSETS` or channel names.
    wavelet : str
        Continuous wavelet (the paper's best: ``'cgau1'``); see
        :func:`cwt_magnitude`.
    size : int
        Side of each image, px (the paper: 150).
    freq_range_hz : (2,) tuple of float
        CWT frequencies, Hz: ``size`` scales, one per image row, highest first.
    window_s, hop_s : float
        Spectrogram window and step, s (see :func:`spectrogram_image`).
    cwt_rate_hz : float or None
        Rate of the CWT columns before resizing (``analysis_rate_hz`` of
        :func:`cwt_magnitude`).
    spectrogram_rate_hz : float or None
        Rate the spectrogram works at (``analysis_rate_hz`` of
        :func:`spectrogram_image`).

    Returns
    -------
    (n_channels, 2, size, size) ndarray of float32
        ``[:, 0]`` the CWT magnitude, ``[:, 1]`` the normalised log-power
        spectrogram (80 dB range); each image min-max normalised to 0-1
        after resizing. ``reshape(-1, size, size)`` gives the
        (2 * n_channels, size, size) stack.

    Notes
    -----
    Resizing is :func:`cv2.resize` one axis at a time: area averaging
    (``INTER_AREA``) along an axis that shrinks (the time axis: 1000 CWT
    columns for 5 s at 200 Hz), bilinear (``INTER_LINEAR``) along one that
    grows (the 17 spectrogram rows). The CWT already has ``size`` rows.

    References
    ----------
    Palermo et al., section "Convolutional Neural Network": a 150x150x2
    input, the CGAU-1 wavelet image plus the greyscale spectrogram.

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.types import CHANNELS, Recording
    >>> from cracklib.tactile.signals import preprocess
    >>> t = np.arange(2000) / 400.0
    >>> rec = Recording(t, {c: np.sin(2 * np.pi * 5 * t) for c in CHANNELS},
    ...                 {"acquisition_id": "s"})
    >>> img = cnn_images(preprocess(rec), channels="D2,3+P")
    >>> img.shape, img.dtype, float(img.min()), float(img.max())
    ((3, 2, 150, 150), dtype('float32'), 0.0, 1.0)
    """
    if not isinstance(processed, ProcessedRecording):
        raise TypeError(
            f"'processed' must be a ProcessedRecording, got {type(processed).__name__}."
        )
    chans = sensor_channels(channels)
    opt = _cnn_options(
        wavelet, size, freq_range_hz, window_s, hop_s, cwt_rate_hz, spectrogram_rate_hz
    )
    return _cnn_impl(processed, chans, opt, {})


def cnn_images_many(
    data,
    *,
    channels=("D1", "D2", "D3", "P"),
    wavelet: str = "cgau1",
    size: int = 150,
    freq_range_hz=(1.0, 30.0),
    window_s: float = 0.32,
    hop_s: float = 0.04,
    cwt_rate_hz: float | None = 200.0,
    spectrogram_rate_hz: float | None = 100.0,
) -> np.ndarray:
    """:func:`cnn_images` for many recordings, sharing the wavelet filter bank.

    Parameters
    ----------
    data : Recording, ProcessedRecording or iterable of them
        As in :func:`feature_table`.
    channels, wavelet, size, freq_range_hz, window_s, hop_s, cwt_rate_hz, spectrogram_rate_hz
        As in :func:`cnn_images`.

    Returns
    -------
    (n_recordings, n_channels, 2, size, size) ndarray of float32

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.types import Recording
    >>> t = np.arange(800) / 400.0
    >>> recs = [Recording(t, {"P": np.sin(2 * np.pi * f * t)}, {"acquisition_id": str(f)})
    ...         for f in (3, 7)]
    >>> cnn_images_many(recs, channels="P", size=32).shape
    (2, 1, 2, 32, 32)
    """
    chans = sensor_channels(channels)
    opt = _cnn_options(
        wavelet, size, freq_range_hz, window_s, hop_s, cwt_rate_hz, spectrogram_rate_hz
    )
    processed = _as_processed(data, chans)
    banks: dict = {}
    out = np.empty((len(processed), len(chans), 2, opt.size, opt.size), np.float32)
    for i, pr in enumerate(processed):
        out[i] = _cnn_impl(pr, chans, opt, banks)
    return out
