"""Tactile features: FFT, wavelets, spectrograms, peak statistics, CNN images.

Everything works on the output of :func:`cracklib.signals.preprocess` (the
low-passed derivative of each channel), as in the paper:

- the Random Forest takes, per channel and per feature (FFT magnitude, DWT
  coefficients), the number of peaks, the largest and the smallest peak
  (:func:`rf_features`, any of the paper's six :data:`SENSOR_SUBSETS`);
- the CNNs take a CWT magnitude image and a spectrogram image per channel,
  150 x 150, grey 0-1 (:func:`cnn_images`);
- :func:`time_features` is the time-domain baseline of the authors' earlier
  work; :func:`wavelet_sweep` ranks wavelet families by cross-validated F1;
- the pipeline keeps feature tables in ``data/processed/``
  (:func:`cracklib.cache.cached_table`).

Examples
--------
>>> import numpy as np
>>> from cracklib.recording import CHANNELS, Recording
>>> from cracklib.signals import preprocess
>>> t = np.arange(2000) / 400.0
>>> rng = np.random.default_rng(0)
>>> rec = Recording(t, {c: rng.normal(0, 1, t.size) for c in CHANNELS},
...                 {"acquisition_id": "a0", "label": "crack"})
>>> rf_features(rec, sensors="D2,3+P").columns[:3].tolist()
['D2_fft_n_peaks', 'D2_fft_max_peak', 'D2_fft_min_peak']
>>> cnn_images(preprocess(rec), channels=("P",)).shape
(1, 2, 150, 150)
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from cracklib._validation import check_int, check_option, check_positive, check_rng
from cracklib.recording import CHANNELS, LABELS, Recording
from cracklib.signals import ProcessedRecording, preprocess_many

__all__ = [
    "CONTINUOUS_FAMILIES",
    "CONTINUOUS_PARAMETRISED",
    "DISCRETE_FAMILIES",
    "PEAK_STATS",
    "SENSOR_SUBSETS",
    "TIME_STATS",
    "cnn_images",
    "cnn_images_many",
    "cwt_magnitude",
    "dwt_coefficients",
    "feature_table",
    "fft_magnitude",
    "peak_stats",
    "rf_features",
    "select_sensors",
    "sensor_channels",
    "spectrogram_image",
    "time_features",
    "wavelet_list",
    "wavelet_sweep",
]

#: The paper's six sensor combinations, by the name its tables use.
SENSOR_SUBSETS = {
    "P": ("P",),
    "D1,2,3": ("D1", "D2", "D3"),
    "D1,2+P": ("D1", "D2", "P"),
    "D1,3+P": ("D1", "D3", "P"),
    "D2,3+P": ("D2", "D3", "P"),
    "D1,2,3+P": ("D1", "D2", "D3", "P"),
}
#: The three statistics of each feature (paper: "the number of peaks, the max
#: value of the peak and the minimum value of the peak").
PEAK_STATS = ("n_peaks", "max_peak", "min_peak")
#: The time-domain baseline's statistics (see :func:`time_features`).
TIME_STATS = ("mav", "std", "rms", "wl", "ptp", "n_zero_crossings")
#: PyWavelets' discrete families.
DISCRETE_FAMILIES = ("haar", "db", "sym", "coif", "bior", "rbio", "dmey")
#: PyWavelets' continuous families.
CONTINUOUS_FAMILIES = ("cgau", "gaus", "mexh", "morl", "cmor", "shan", "fbsp")
#: The parameters chosen for the continuous families that need them
#: (bandwidth B, centre frequency C; fbsp also its order M): ``cmorB-C``,
#: ``shanB-C``, ``fbspM-B-C``. A B of 1.5 and a C of 1.0 is PyWavelets'
#: documentation example; two bandwidths bracket it. (PyWavelets' centre
#: frequency of shan and fbsp, flat pass bands, is the band's lower edge, so
#: their CWT rows are labelled by it.)
CONTINUOUS_PARAMETRISED = {
    "cmor": ("cmor1.5-1.0", "cmor0.5-1.0", "cmor2.5-1.0"),
    "shan": ("shan1.5-1.0", "shan0.5-1.0", "shan2.5-1.0"),
    "fbsp": ("fbsp1-1.5-1.0", "fbsp2-1.0-0.5", "fbsp2-1.5-1.0"),
}
# The paper's picks, always swept when their family is.
_PAPER_WAVELETS = {"db": "db11", "cgau": "cgau1"}


# ---------------------------------------------------------------------------
# Inputs
# ---------------------------------------------------------------------------
def sensor_channels(sensors) -> tuple[str, ...]:
    """The channels of a sensor subset: a name of :data:`SENSOR_SUBSETS` or channels.

    Parameters
    ----------
    sensors : str or sequence of str
        ``'P'``, ``'D1,2,3'``, ``'D1,2+P'``, ``'D1,3+P'``, ``'D2,3+P'``,
        ``'D1,2,3+P'``, or channel names such as ``('D2', 'P')``.

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> sensor_channels("D2,3+P")
    ('D2', 'D3', 'P')
    >>> sensor_channels(["P", "D1"])
    ('P', 'D1')
    """
    if isinstance(sensors, str):
        return SENSOR_SUBSETS[check_option("sensors", sensors, SENSOR_SUBSETS)]
    try:
        chans = tuple(sensors)
    except TypeError:
        raise TypeError(
            f"'sensors' must be a subset name or a sequence of channels, "
            f"got {type(sensors).__name__}."
        ) from None
    if not chans:
        raise ValueError("'sensors' must name at least one channel, got none.")
    for c in chans:
        check_option("sensors", c, CHANNELS)
    if len(set(chans)) != len(chans):
        raise ValueError(f"'sensors' must not repeat a channel, got {chans}.")
    return chans


def _as_processed(data, channels) -> list[ProcessedRecording]:
    """Recordings or processed recordings -> processed ones holding ``channels``."""
    if isinstance(data, Recording | ProcessedRecording):
        data = [data]
    elif not isinstance(data, Iterable) or isinstance(data, str | bytes | Mapping):
        raise TypeError(
            f"expected a Recording, a ProcessedRecording or an iterable of them, "
            f"got {type(data).__name__}."
        )
    items = list(data)
    for item in items:
        if isinstance(item, ProcessedRecording):
            missing = [c for c in channels if c not in item.derivative]
            if missing:
                raise ValueError(
                    f"recording {item.name!r}: missing processed channel(s) "
                    f"{', '.join(missing)}; it has {', '.join(item.channels)}."
                )
        elif not isinstance(item, Recording):
            raise TypeError(
                f"expected Recording or ProcessedRecording items, got {type(item).__name__}."
            )
    out = preprocess_many(items, channels=channels)
    ids = [p.name for p in out]
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise ValueError(f"the recordings must have unique acquisition ids; repeated: {dup[:5]}")
    return out


def _frame(rows: list[dict], processed: list[ProcessedRecording], columns: list[str]):
    import pandas as pd

    table = pd.DataFrame(rows, columns=columns, index=pd.Index([p.name for p in processed]))
    table.index.name = "acquisition_id"
    labels = [p.label for p in processed]
    if any(lab is not None for lab in labels):
        table["label"] = labels
    return table


# ---------------------------------------------------------------------------
# One-dimensional features
# ---------------------------------------------------------------------------
def peak_stats(feature, *, rel_prominence: float = 0.05) -> tuple[int, float, float]:
    """Number of peaks, largest and smallest peak value of a 1-D feature.

    Parameters
    ----------
    feature : (N,) array_like of float
        An FFT magnitude, DWT coefficients, a CWT profile...
    rel_prominence : float
        A peak counts when :func:`scipy.signal.find_peaks` gives it a
        prominence of at least ``rel_prominence`` times the feature's own
        range (``max - min``): the rule scales with the feature, so it means
        the same for counts, volts or coefficients.

    Returns
    -------
    n_peaks : int
    max_peak, min_peak : float
        Values of the highest and the lowest counted peak; both 0.0 when no
        peak counts (a constant or monotonic feature).

    References
    ----------
    Palermo et al., section "Experiments and Results": "For each feature, the
    number of peaks, the max value of the peak and the minimum value of the
    peak were extracted."

    Examples
    --------
    >>> peak_stats([0, 3, 0, 1, 0, 2, 0])
    (3, 3.0, 1.0)
    >>> peak_stats([0, 3, 2.9, 2.95, 0], rel_prominence=0.1)  # a 0.05 bump is no peak
    (1, 3.0, 3.0)
    >>> peak_stats(np.ones(5))
    (0, 0.0, 0.0)
    """
    x = np.asarray(feature, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"'feature' must be 1D, got shape {x.shape}.")
    if not np.all(np.isfinite(x)):
        raise ValueError("'feature' contains NaN or infinite values.")
    rel_prominence = check_positive("rel_prominence", rel_prominence)
    return _peak_stats(x, rel_prominence)


def _peak_stats(x: np.ndarray, rel_prominence: float) -> tuple[int, float, float]:
    from scipy.signal import find_peaks

    span = float(x.max() - x.min()) if x.size else 0.0
    if span <= 0:
        return 0, 0.0, 0.0
    idx, _ = find_peaks(x, prominence=rel_prominence * span)
    if idx.size == 0:
        return 0, 0.0, 0.0
    vals = x[idx]
    return int(idx.size), float(vals.max()), float(vals.min())


def fft_magnitude(x, *, sample_rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum.

    Parameters
    ----------
    x : (..., T) array_like of float
        Signals along the last axis (the preprocessed derivative).
    sample_rate_hz : float
        Their sample rate, Hz.

    Returns
    -------
    freqs_hz : (T // 2 + 1,) ndarray of float
    magnitude : (..., T // 2 + 1) ndarray of float
        ``2 / T * |rfft(x)|``: a sine of amplitude A shows a peak of A.

    Examples
    --------
    >>> t = np.arange(800) / 800.0
    >>> f, m = fft_magnitude(2.0 * np.sin(2 * np.pi * 10 * t), sample_rate_hz=800.0)
    >>> float(f[np.argmax(m)]), round(float(m.max()), 6)
    (10.0, 2.0)
    """
    x = np.asarray(x, dtype=float)
    if x.ndim < 1 or x.shape[-1] < 2:
        raise ValueError(f"'x' must hold at least 2 samples along its last axis, got {x.shape}.")
    sample_rate_hz = check_positive("sample_rate_hz", sample_rate_hz)
    return _fft_magnitude(x, sample_rate_hz)


def _fft_magnitude(x, rate_hz):
    n = x.shape[-1]
    return np.fft.rfftfreq(n, 1.0 / rate_hz), np.abs(np.fft.rfft(x, axis=-1)) * (2.0 / n)


def dwt_coefficients(x, *, wavelet: str = "db11", level: int | None = None) -> list[np.ndarray]:
    """Multilevel discrete wavelet decomposition (:func:`pywt.wavedec`).

    Parameters
    ----------
    x : (..., T) array_like of float
        Signals along the last axis.
    wavelet : str
        A discrete PyWavelets wavelet (``pywt.wavelist(kind='discrete')``);
        the paper's best is ``'db11'``.
    level : int, optional
        Decomposition level; default :func:`pywt.dwt_max_level` (the deepest
        without boundary-only coefficients, at least 1): for 5 s at 800 Hz
        and db11 that is 7, whose approximation covers 0-3.1 Hz and whose
        details split 3.1-400 Hz in octaves.

    Returns
    -------
    list of ndarray
        ``[cA_n, cD_n, ..., cD_1]`` (symmetric extension). The RF statistics
        use their concatenation, in this order.

    Examples
    --------
    >>> [c.shape for c in dwt_coefficients(np.ones(64), wavelet="haar", level=2)]
    [(16,), (16,), (32,)]
    """
    import pywt

    x = np.asarray(x, dtype=float)
    if x.ndim < 1 or x.shape[-1] < 2:
        raise ValueError(f"'x' must hold at least 2 samples along its last axis, got {x.shape}.")
    check_option("wavelet", wavelet, pywt.wavelist(kind="discrete"))
    if level is not None and (isinstance(level, bool) or not isinstance(level, int) or level < 1):
        raise ValueError(f"'level' must be None or an integer >= 1, got {level!r}.")
    return _wavedec(x, pywt.Wavelet(wavelet), level)


def _wavedec(x, wavelet, level):
    import pywt

    if level is None:
        level = max(1, pywt.dwt_max_level(x.shape[-1], wavelet.dec_len))
    with warnings.catch_warnings():
        # Very short signals: pywt warns that every coefficient feels the boundary.
        warnings.filterwarnings("ignore", message="Level value of", category=UserWarning)
        return pywt.wavedec(x, wavelet, mode="symmetric", level=level, axis=-1)


# ---------------------------------------------------------------------------
# Continuous wavelet transform, vectorised over scales and channels
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _CwtBank:
    """The sampled, integrated wavelet at every scale: what pywt.cwt rebuilds per call.

    Built at the signal's full rate. ``spectra`` caches, per FFT size and
    decimation step, each scale's frequency response (kernel,
    ``-sqrt(scale) * diff`` and pywt's centring trim) over the band kept, so
    that recordings of similar length reuse it.
    """

    kernels: np.ndarray  # (n_scales, m_max), zero-padded on the right, time-reversed
    lengths: np.ndarray  # (n_scales,) true kernel lengths
    scales: np.ndarray
    freqs_hz: np.ndarray
    rate_hz: float
    spectra: dict = field(default_factory=dict)

    def response(self, size: int, q: int, dtype=complex) -> np.ndarray:
        """(n_scales, n_bins) response of 'convolve, -sqrt(s) diff, centre' on the kept bins.

        pywt computes ``coef[t] = -sqrt(s) * (conv[t + a + 1] - conv[t + a])``
        with ``a = (m - 2) // 2`` for a kernel ``k`` of length ``m``; that is
        the convolution with ``h = -sqrt(s) * (k[p] - k[p - 1])`` (length
        ``m + 1``) read ``a + 1`` samples later, i.e. a circular convolution
        with ``h`` rotated left by ``a + 1``, exact for ``size >= T + m``.
        """
        key = (size, q, np.dtype(dtype).str)
        g = self.spectra.get(key)
        if g is None:
            from scipy import fft as sfft

            n_scales, m_max = self.kernels.shape
            h = np.zeros((n_scales, size), dtype=self.kernels.dtype)
            h[:, :m_max] = self.kernels
            h[:, 1 : m_max + 1] -= self.kernels
            h *= -np.sqrt(self.scales)[:, None]
            for i, a in enumerate((self.lengths - 2) // 2 + 1):
                h[i] = np.roll(h[i], -int(a))
            g = _fold(sfft.fft(h, axis=-1, overwrite_x=True), q).astype(dtype, copy=False)
            if len(self.spectra) >= 8:  # recordings of many lengths: keep the cache small
                self.spectra.pop(next(iter(self.spectra)))
            self.spectra[key] = g
        return g


def _fold(spec: np.ndarray, q: int) -> np.ndarray:
    """Keep the bins of a full-rate spectrum below the Nyquist frequency of rate / q.

    (..., size) -> (..., size // q), laid out as a size // q spectrum
    (non-negative frequencies, the decimated Nyquist bin zeroed, negative
    frequencies), so that its inverse FFT, divided by q, is the full-rate
    signal at every q-th sample when that signal is band-limited.
    """
    if q == 1:
        return spec
    size = spec.shape[-1]
    m = size // q
    k = m // 2 - 1
    out = np.zeros((*spec.shape[:-1], m), dtype=complex)
    out[..., : k + 1] = spec[..., : k + 1]
    out[..., m - k :] = spec[..., size - k :]
    return out


def _cwt_bank(wavelet: str, freqs_hz: np.ndarray, rate_hz: float, precision: int = 12):
    """Kernels exactly as :func:`pywt.cwt` builds them, for reuse.

    As the locked PyWavelets does (test_features checks the CWT against it).
    """
    import pywt

    w = pywt.ContinuousWavelet(wavelet)
    int_psi, x = pywt.integrate_wavelet(w, precision=precision)
    if w.complex_cwt:
        int_psi = np.conj(int_psi)
    else:
        int_psi = np.real(int_psi)
    scales = np.asarray(pywt.frequency2scale(w, freqs_hz / rate_hz), dtype=float)
    step = x[1] - x[0]
    kernels = []
    for s in scales:
        j = (np.arange(s * (x[-1] - x[0]) + 1) / (s * step)).astype(int)
        j = j[j < int_psi.size]
        kernels.append(int_psi[j][::-1])
    lengths = np.array([k.size for k in kernels])
    if lengths.min() < 2:
        raise ValueError(
            f"the CWT scale for {freqs_hz.max():g} Hz is too small at {rate_hz:g} Hz for "
            f"{wavelet!r}: lower the top frequency of 'freq_range_hz'."
        )
    bank = np.zeros((len(kernels), lengths.max()), dtype=int_psi.dtype)
    for i, k in enumerate(kernels):
        bank[i, : k.size] = k
    return _CwtBank(bank, lengths, scales, np.asarray(freqs_hz, float), float(rate_hz))


def _cwt_apply(bank: _CwtBank, data: np.ndarray, q: int = 1, dtype=complex) -> np.ndarray:
    """|CWT| of full-rate (n_channels, T) data at every ``q``-th sample.

    Returns (n_channels, n_scales, ceil(T / q)): ``abs(pywt.cwt(data, scales,
    wavelet, method='fft'))[:, :, ::q]`` (transposed), computed in one batched
    FFT. The full-rate spectrum of each scale's output is kept below the
    decimated Nyquist frequency and inverted at the decimated size, which is
    exact for band-limited output (the derivative is low-passed at 30 Hz
    twice, zero phase). ``dtype=np.complex64`` runs the batched product and
    inverse FFT in single precision (relative error ~1e-7, for the float32
    CNN images), about twice as fast.
    """
    from scipy import fft as sfft

    n = data.shape[-1]
    size = 1 << int(np.ceil(np.log2(n + bank.kernels.shape[1])))  # powers of 2: cache hits
    spec = _fold(sfft.fft(data, size, axis=-1), q).astype(dtype, copy=False)
    prod = spec[:, None, :] * bank.response(size, q, dtype)[None]
    coef = sfft.ifft(prod, axis=-1, overwrite_x=True)
    return np.abs(coef[..., : -(-n // q)]) / q


def _decimation(processed: ProcessedRecording, analysis_rate_hz, name="analysis_rate_hz"):
    """Step q: rate / q close to analysis_rate_hz and still above twice the cut-off."""
    rate = processed.sample_rate_hz
    if analysis_rate_hz is None:
        return 1, rate
    q = max(1, int(rate // analysis_rate_hz))
    if rate / q <= 2 * processed.cutoff_hz:
        raise ValueError(
            f"{name!r} must stay above twice the recording's cut-off "
            f"({2 * processed.cutoff_hz:g} Hz), got {analysis_rate_hz:g}."
        )
    return q, rate / q


def _check_freq_range(freq_range_hz, nyquist_hz) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in freq_range_hz)
    except (TypeError, ValueError):
        raise ValueError(
            f"'freq_range_hz' must be a (low, high) pair in Hz, got {freq_range_hz!r}."
        ) from None
    if not (0 < lo < hi < nyquist_hz):
        raise ValueError(
            f"'freq_range_hz' must satisfy 0 < low < high < {nyquist_hz:g} Hz (the analysis "
            f"Nyquist frequency), got {freq_range_hz!r}."
        )
    return lo, hi


def _check_continuous(wavelet: str) -> str:
    import pywt

    if not isinstance(wavelet, str):
        raise TypeError(f"'wavelet' must be a str, got {type(wavelet).__name__}.")
    family = _family(wavelet)
    parametrised = tuple(CONTINUOUS_PARAMETRISED)
    if family in parametrised and wavelet == family:
        raise ValueError(
            f"Invalid value for the 'wavelet' parameter: {wavelet!r} needs its parameters, "
            f"e.g. {CONTINUOUS_PARAMETRISED[family][0]!r}."
        )
    if family not in parametrised:
        plain = [w for w in pywt.wavelist(kind="continuous") if w not in parametrised]
        check_option("wavelet", wavelet, [*plain, "cmorB-C", "shanB-C", "fbspM-B-C"])
    try:
        pywt.ContinuousWavelet(wavelet)
    except ValueError as err:
        raise ValueError(
            f"'wavelet' {wavelet!r} is not a valid continuous wavelet: {err}"
        ) from None
    return wavelet


def cwt_magnitude(
    processed: ProcessedRecording,
    *,
    channel: str = "P",
    wavelet: str = "cgau1",
    freq_range_hz=(1.0, 30.0),
    n_scales: int = 150,
    analysis_rate_hz: float | None = 200.0,
) -> tuple[np.ndarray, np.ndarray, float]:
    """Magnitude of the continuous wavelet transform of one channel's derivative.

    Parameters
    ----------
    processed : ProcessedRecording
        Output of :func:`~cracklib.signals.preprocess`.
    channel : str
        The channel whose derivative is transformed.
    wavelet : str
        A continuous PyWavelets wavelet; complex ones (``cgau*``, ``cmor*``,
        ``shan*``, ``fbsp*``) give a complex transform whose magnitude is
        returned, real ones (``gaus*``, ``mexh``, ``morl``) their absolute
        value. The paper's best: ``'cgau1'``.
    freq_range_hz : (2,) tuple of float
        Lowest and highest analysed frequency, Hz; ``n_scales`` scales whose
        centre frequencies (:func:`pywt.frequency2scale`) are geometrically
        spaced from the highest (row 0) to the lowest (last row).
    n_scales : int
        Number of scales (rows).
    analysis_rate_hz : float or None
        Rate of the output columns, Hz: the full-rate transform is returned
        at every ``q``-th sample, ``q = floor(rate / analysis_rate_hz)``
        (800 -> 200 Hz), and computed at that cost (see Notes). ``None``: every
        sample.

    Returns
    -------
    magnitude : (n_scales, T') ndarray of float
        ``|W(scale, t)|`` at the analysis rate.
    freqs_hz : (n_scales,) ndarray of float
        Centre frequency of each row, Hz.
    rate_hz : float
        Sample rate of the columns, Hz.

    Notes
    -----
    The transform is that of :func:`pywt.cwt` with ``method='fft'`` at the
    recording's full rate (the integrated wavelet sampled at each scale,
    linear convolution, ``-sqrt(scale) * diff``, centred trim): with
    ``analysis_rate_hz=None`` it agrees with ``abs(pywt.cwt(...))`` to
    rounding, with all scales in one batched FFT. With decimation, each
    scale's output spectrum is kept below the analysis Nyquist frequency and
    inverted at the smaller size, which is exact for band-limited output:
    the derivative is low-passed at 30 Hz twice, so at 200 Hz the result is
    within 0.1 % of the full-rate magnitude's maximum for a crack-like dip
    and within 1 % for band-limited noise (cgau1; measured in the tests).
    Pointwise, a decimated pywt.cwt would be worse: pywt's discretisation
    is coarse when a scale spans only a few samples (30 Hz at 100 Hz).

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.recording import Recording
    >>> from cracklib.signals import preprocess
    >>> t = np.arange(2000) / 400.0
    >>> rec = Recording(t, {"P": np.sin(2 * np.pi * 5 * t)}, {"acquisition_id": "s"})
    >>> mag, f, rate = cwt_magnitude(preprocess(rec, channels=("P",)), n_scales=40)
    >>> mag.shape, rate
    ((40, 1000), 200.0)
    >>> 4.0 < float(f[np.argmax(mag[:, 250])]) < 6.5
    True
    """
    if not isinstance(processed, ProcessedRecording):
        raise TypeError(
            f"'processed' must be a ProcessedRecording, got {type(processed).__name__}."
        )
    _check_continuous(wavelet)
    n_scales = check_int("n_scales", n_scales, low=1)
    if analysis_rate_hz is not None:
        check_positive("analysis_rate_hz", analysis_rate_hz)
    q, rate = _decimation(processed, analysis_rate_hz)
    lo, hi = _check_freq_range(freq_range_hz, rate / 2)
    bank = _cwt_bank(wavelet, np.geomspace(hi, lo, n_scales), processed.sample_rate_hz)
    return _cwt_apply(bank, processed.stack([channel]), q)[0], bank.freqs_hz, rate


def spectrogram_image(
    processed: ProcessedRecording,
    *,
    channel: str = "P",
    window_s: float = 0.32,
    hop_s: float = 0.04,
    dynamic_range_db: float = 80.0,
    analysis_rate_hz: float | None = 100.0,
) -> np.ndarray:
    """Normalised log-power spectrogram of one channel's derivative, grey 0-1.

    Parameters
    ----------
    processed : ProcessedRecording
        Output of :func:`~cracklib.signals.preprocess`.
    channel : str
        The channel whose derivative is analysed.
    window_s : float
        Hann window length, s (0.32 s: 3.1 Hz resolution).
    hop_s : float
        Step between windows, s.
    dynamic_range_db : float
        Powers more than this below the image's maximum are clipped to black,
        so the filtered-out band does not decide the grey scale.
    analysis_rate_hz : float or None
        The (band-limited) derivative is taken every ``q``-th sample, ``q =
        floor(rate / analysis_rate_hz)`` (800 -> 100 Hz: rows span 0-50 Hz;
        what could alias into 0-30 Hz, >= 70 Hz, is down by > 50 dB after
        the two Butterworth passes). ``None``: the full rate (rows 0-400 Hz,
        mostly the filtered-out band).

    Returns
    -------
    (F, T') ndarray of float
        Row 0 the highest frequency (as a plotted spectrogram, the same
        orientation as the CWT image); 0 = the clipped floor, 1 = the
        maximum; all zeros for a signal without power.

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.recording import Recording
    >>> from cracklib.signals import preprocess
    >>> t = np.arange(2000) / 400.0
    >>> rec = Recording(t, {"P": np.sin(2 * np.pi * 5 * t)}, {"acquisition_id": "s"})
    >>> img = spectrogram_image(preprocess(rec, channels=("P",)))
    >>> img.shape, float(img.min()), float(img.max())
    ((17, 118), 0.0, 1.0)
    """
    if not isinstance(processed, ProcessedRecording):
        raise TypeError(
            f"'processed' must be a ProcessedRecording, got {type(processed).__name__}."
        )
    window_s = check_positive("window_s", window_s)
    hop_s = check_positive("hop_s", hop_s)
    dynamic_range_db = check_positive("dynamic_range_db", dynamic_range_db)
    if analysis_rate_hz is not None:
        check_positive("analysis_rate_hz", analysis_rate_hz)
    q, rate = _decimation(processed, analysis_rate_hz)
    nperseg, hop = _spectrogram_steps(processed, q, rate, window_s, hop_s)
    data = processed.stack([channel])[:, ::q]
    return _spectrogram(data, rate, nperseg, hop, dynamic_range_db)[0]


def _spectrogram_steps(processed, q, rate, window_s, hop_s):
    nperseg = max(2, int(round(window_s * rate)))
    hop = max(1, int(round(hop_s * rate)))
    if hop > nperseg:
        raise ValueError(f"'hop_s' ({hop_s:g} s) must not exceed 'window_s' ({window_s:g} s).")
    n = -(-processed.n_samples // q)
    if n < nperseg:
        raise ValueError(
            f"recording {processed.name!r}: too short for the spectrogram window: "
            f"{n} samples at {rate:g} Hz, the window needs {nperseg} ({window_s:g} s)."
        )
    return nperseg, hop


def _spectrogram(data, rate, nperseg, hop, dynamic_range_db):
    """(n_channels, T) -> (n_channels, F, T') normalised log power, high frequency first."""
    from scipy.signal import spectrogram

    _, _, power = spectrogram(
        data, fs=rate, window="hann", nperseg=nperseg, noverlap=nperseg - hop, axis=-1
    )
    power = power[:, ::-1, :]
    out = np.zeros(power.shape)
    for i, p in enumerate(power):
        top = p.max()
        if top <= 0 or not np.isfinite(top):
            continue
        db = 10.0 * np.log10(np.maximum(p, top * 10 ** (-dynamic_range_db / 10)) / top)
        out[i] = db / dynamic_range_db + 1.0
    return out


# ---------------------------------------------------------------------------
# Tables for the Random Forest and the time-domain baseline
# ---------------------------------------------------------------------------
def _rf_columns(channels, parts=("fft", "dwt")) -> list[str]:
    return [f"{c}_{p}_{s}" for c in channels for p in parts for s in PEAK_STATS]


def _fft_stats(pr: ProcessedRecording, channels, rel_prominence) -> np.ndarray:
    _, mag = _fft_magnitude(pr.stack(channels), pr.sample_rate_hz)
    return np.array([_peak_stats(m, rel_prominence) for m in mag], dtype=float)


def _dwt_stats(pr: ProcessedRecording, channels, wavelet, rel_prominence) -> np.ndarray:
    coeffs = _wavedec(pr.stack(channels), wavelet, None)
    flat = np.concatenate(coeffs, axis=-1)
    return np.array([_peak_stats(v, rel_prominence) for v in flat], dtype=float)


def _stats_rows(blocks: list[np.ndarray], channels, parts) -> dict:
    """Per-part (n_channels, 3) blocks -> one row dict in _rf_columns order."""
    row = {}
    for ci, c in enumerate(channels):
        for block, part in zip(blocks, parts, strict=True):
            for si, s in enumerate(PEAK_STATS):
                v = block[ci, si]
                row[f"{c}_{part}_{s}"] = int(v) if s == "n_peaks" else float(v)
    return row


def feature_table(data, *, channels=CHANNELS, wavelet: str = "db11", rel_prominence: float = 0.05):
    """The FFT and DWT peak statistics of every channel: one row per recording.

    Compute it once and pick sensor subsets with :func:`select_sensors`.

    Parameters
    ----------
    data : Recording, ProcessedRecording or iterable of them
        Recordings are preprocessed with the defaults of
        :func:`~cracklib.signals.preprocess` (pass processed ones for other
        settings).
    channels : sequence of str
        Channels to include.
    wavelet : str
        Discrete wavelet of the DWT (the paper: ``'db11'``).
    rel_prominence : float
        Peak rule of :func:`peak_stats`.

    Returns
    -------
    pandas.DataFrame
        Index ``acquisition_id``; columns ``<channel>_<fft|dwt>_<stat>`` with
        stat in :data:`PEAK_STATS` (counts are int), channel by channel; a
        ``label`` column when any label is known.

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.recording import CHANNELS, Recording
    >>> t = np.arange(1000) / 400.0
    >>> rec = Recording(t, {c: np.sin(2 * np.pi * 3 * t) for c in CHANNELS},
    ...                 {"acquisition_id": "s"})
    >>> table = feature_table(rec)
    >>> table.shape, table.index.tolist()
    ((1, 24), ['s'])
    """
    import pywt

    channels = sensor_channels(channels)
    check_option("wavelet", wavelet, pywt.wavelist(kind="discrete"))
    rel_prominence = check_positive("rel_prominence", rel_prominence)
    processed = _as_processed(data, channels)
    return _feature_table(processed, channels, pywt.Wavelet(wavelet), rel_prominence)


def _feature_table(processed, channels, wavelet, rel_prominence):
    parts = ("fft", "dwt")
    rows = [
        _stats_rows(
            [
                _fft_stats(pr, channels, rel_prominence),
                _dwt_stats(pr, channels, wavelet, rel_prominence),
            ],
            channels,
            parts,
        )
        for pr in processed
    ]
    return _frame(rows, processed, _rf_columns(channels, parts))


def select_sensors(table, sensors):
    """The columns of ``table`` that belong to a sensor subset (a cheap view).

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`feature_table` or :func:`time_features`.
    sensors : str or sequence of str
        A name of :data:`SENSOR_SUBSETS` or channel names.

    Returns
    -------
    pandas.DataFrame
        The subset's columns in channel order, then ``label`` if present.

    Examples
    --------
    >>> import pandas as pd
    >>> t = pd.DataFrame({"D1_fft_n_peaks": [1], "P_fft_n_peaks": [2], "label": ["crack"]})
    >>> select_sensors(t, "P").columns.tolist()
    ['P_fft_n_peaks', 'label']
    """
    chans = sensor_channels(sensors)
    cols = [c for ch in chans for c in table.columns if str(c).startswith(f"{ch}_")]
    missing = [ch for ch in chans if not any(str(c).startswith(f"{ch}_") for c in table.columns)]
    if missing:
        raise ValueError(
            f"'table' has no columns for channel(s) {', '.join(missing)}; "
            f"build it with those channels."
        )
    if "label" in table.columns:
        cols.append("label")
    return table.loc[:, cols]


def rf_features(data, *, sensors="D1,2,3+P", wavelet: str = "db11", rel_prominence: float = 0.05):
    """The Random Forest's features for one sensor subset: FFT + DWT peak statistics.

    Parameters
    ----------
    data : Recording, ProcessedRecording or iterable of them
        As in :func:`feature_table`.
    sensors : str or sequence of str
        A name of :data:`SENSOR_SUBSETS` (``'P'``, ``'D1,2,3'``, ``'D1,2+P'``,
        ``'D1,3+P'``, ``'D2,3+P'``, ``'D1,2,3+P'``) or channel names.
    wavelet : str
        Discrete wavelet (the paper's best: ``'db11'``).
    rel_prominence : float
        Peak rule of :func:`peak_stats`.

    Returns
    -------
    pandas.DataFrame
        One row per recording (index ``acquisition_id``), 6 columns per
        channel (``P_fft_n_peaks``, ``P_fft_max_peak``, ``P_fft_min_peak``,
        ``P_dwt_n_peaks``, ...), plus ``label`` when known.

    References
    ----------
    Palermo et al., section "Experiments and Results" and table
    "tb:offline_true" (RF, DB-11 + FFT).

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.recording import CHANNELS, Recording
    >>> t = np.arange(1000) / 400.0
    >>> rec = Recording(t, {c: np.cos(2 * np.pi * 4 * t) for c in CHANNELS},
    ...                 {"acquisition_id": "c", "label": "no_crack"})
    >>> rf_features(rec, sensors="P").columns.tolist()  # doctest: +NORMALIZE_WHITESPACE
    ['P_fft_n_peaks', 'P_fft_max_peak', 'P_fft_min_peak',
     'P_dwt_n_peaks', 'P_dwt_max_peak', 'P_dwt_min_peak', 'label']
    """
    chans = sensor_channels(sensors)
    return feature_table(data, channels=chans, wavelet=wavelet, rel_prominence=rel_prominence)


def _n_zero_crossings(d: np.ndarray, hysteresis: float) -> int:
    """Sign changes of ``d`` between excursions beyond +-hysteresis * max|d|."""
    top = float(np.max(np.abs(d)))
    if top == 0:
        return 0
    h = hysteresis * top
    s = np.where(d > h, 1, np.where(d < -h, -1, 0))
    s = s[s != 0]
    return int(np.count_nonzero(s[1:] != s[:-1]))


def time_features(data, *, sensors="D1,2,3+P", hysteresis: float = 0.05):
    """Time-domain baseline (the authors' earlier work): per-channel statistics.

    Parameters
    ----------
    data : Recording, ProcessedRecording or iterable of them
        As in :func:`feature_table`.
    sensors : str or sequence of str
        A name of :data:`SENSOR_SUBSETS` or channel names.
    hysteresis : float
        A zero crossing of the derivative counts when it swings from above
        ``+hysteresis * max|derivative|`` to below the negative of it (or
        back), so ripple around zero is not counted.

    Returns
    -------
    pandas.DataFrame
        Like :func:`rf_features`: per channel ``<ch>_mav`` (mean absolute
        value), ``<ch>_std``, ``<ch>_rms``, ``<ch>_wl`` (waveform length,
        sum of absolute sample-to-sample changes), ``<ch>_ptp`` (peak to
        peak) of the low-passed signal (``filtered``, the recording's units)
        and ``<ch>_n_zero_crossings`` of its derivative; ``label`` when known.

    References
    ----------
    Palermo et al., section "Experimental Methods for Frequency Domain
    Features" (time-domain features of the earlier works).

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.recording import Recording
    >>> t = np.arange(800) / 400.0
    >>> rec = Recording(t, {"P": np.full(800, 2.0)}, {"acquisition_id": "flat"})
    >>> time_features(rec, sensors="P").round(6).iloc[0].tolist()
    [2.0, 0.0, 2.0, 0.0, 0.0, 0.0]
    """
    chans = sensor_channels(sensors)
    hysteresis = check_positive("hysteresis", hysteresis)
    if hysteresis >= 1:
        raise ValueError(f"'hysteresis' must be below 1, got {hysteresis!r}.")
    processed = _as_processed(data, chans)
    return _time_features(processed, chans, hysteresis)


def _time_features(processed, chans, hysteresis):
    rows = []
    for pr in processed:
        row = {}
        for c in chans:
            x, d = pr.filtered[c], pr.derivative[c]
            row[f"{c}_mav"] = float(np.mean(np.abs(x)))
            row[f"{c}_std"] = float(np.std(x))
            row[f"{c}_rms"] = float(np.sqrt(np.mean(x * x)))
            row[f"{c}_wl"] = float(np.sum(np.abs(np.diff(x))))
            row[f"{c}_ptp"] = float(np.ptp(x))
            row[f"{c}_n_zero_crossings"] = _n_zero_crossings(d, hysteresis)
        rows.append(row)
    return _frame(rows, processed, [f"{c}_{s}" for c in chans for s in TIME_STATS])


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
        Output of :func:`~cracklib.signals.preprocess`.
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
    >>> from cracklib.recording import CHANNELS, Recording
    >>> from cracklib.signals import preprocess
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
    >>> from cracklib.recording import Recording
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


# ---------------------------------------------------------------------------
# Wavelet family sweep
# ---------------------------------------------------------------------------
def wavelet_list(
    kind: str = "discrete", *, families=None, max_wavelets_per_family: int | None = None
) -> list[str]:
    """The wavelets a sweep covers.

    Parameters
    ----------
    kind : {'discrete', 'continuous'}
    families : sequence of str, optional
        Default: every family of the kind (:data:`DISCRETE_FAMILIES`,
        :data:`CONTINUOUS_FAMILIES`).
    max_wavelets_per_family : int, optional
        Keep the first ``k`` of each family in PyWavelets' order (db1, db2,
        ...; for cmor / shan / fbsp the order of
        :data:`CONTINUOUS_PARAMETRISED`), plus the paper's picks (db11,
        cgau1) when their family is swept. Default: all (106 discrete, 27
        continuous).

    Returns
    -------
    list of str

    Examples
    --------
    >>> wavelet_list("discrete", families=["db", "haar"], max_wavelets_per_family=2)
    ['db1', 'db2', 'db11', 'haar']
    >>> wavelet_list("continuous", families=["cgau", "cmor"], max_wavelets_per_family=1)
    ['cgau1', 'cmor1.5-1.0']
    """
    import pywt

    kind = check_option("kind", kind, ("discrete", "continuous"))
    allowed = DISCRETE_FAMILIES if kind == "discrete" else CONTINUOUS_FAMILIES
    if families is None:
        families = allowed
    elif isinstance(families, str):
        families = (families,)
    for f in families:
        check_option("families", f, allowed)
    if max_wavelets_per_family is not None:
        max_wavelets_per_family = check_int(
            "max_wavelets_per_family", max_wavelets_per_family, low=1
        )
    out = []
    for f in families:
        names = list(CONTINUOUS_PARAMETRISED.get(f, ())) or pywt.wavelist(f)
        keep = names[:max_wavelets_per_family] if max_wavelets_per_family else names
        pick = _PAPER_WAVELETS.get(f)
        if pick is not None and pick not in keep:
            keep.append(pick)
        out.extend(keep)
    return out


def _family(name: str) -> str:
    return name.split("-")[0].rstrip("0123456789.")


def _cwt_stats(pr, chans, bank, q, rel_prominence) -> list[float]:
    """Peak statistics of the scale profile (mean over time) and time profile (max over scales)."""
    mag = _cwt_apply(bank, pr.stack(chans), q, np.complex64)
    row = []
    for m in mag:
        row.extend(_peak_stats(m.mean(axis=1), rel_prominence))
        row.extend(_peak_stats(m.max(axis=0), rel_prominence))
    return row


def _check_labels(processed) -> np.ndarray:
    for p in processed:
        if p.label not in LABELS:
            raise ValueError(
                f"recording {p.name!r}: the sweep needs a label in {LABELS}, got {p.label!r}."
            )
    return np.array([p.label for p in processed])


def wavelet_sweep(
    recordings,
    *,
    kind: str = "discrete",
    families=None,
    max_wavelets_per_family: int | None = None,
    classifier=None,
    cv: int = 5,
    sensors="D1,2,3+P",
    with_fft: bool = True,
    n_scales: int = 48,
    rel_prominence: float = 0.05,
    rng=None,
    progress: bool = True,
):
    """Rank wavelets by the cross-validated F1 of a fixed classifier.

    Parameters
    ----------
    recordings : iterable of Recording or ProcessedRecording
        Labelled (``'crack'`` is the positive class), at least ``cv`` per class.
    kind : {'discrete', 'continuous'}
        Discrete: the RF features of :func:`rf_features` with the DWT of
        each wavelet. Continuous: per channel the three
        :data:`PEAK_STATS` of two reductions of the CWT magnitude (1-30 Hz,
        ``n_scales`` scales, columns at 200 Hz, see :func:`cwt_magnitude`):
        its scale profile (mean over time) and its time profile (max over
        scales).
    families : sequence of str, optional
        Families to sweep; see :func:`wavelet_list`.
    max_wavelets_per_family : int, optional
        See :func:`wavelet_list`; the cost is linear in the wavelet count.
    classifier : scikit-learn classifier, optional
        Default ``RandomForestClassifier(n_estimators=100, random_state=seed)``
        (the paper's RF), one job.
    cv : int
        Stratified folds (shuffled with the seed; the same folds for every
        wavelet).
    sensors : str or sequence of str
        A name of :data:`SENSOR_SUBSETS` or channel names.
    with_fft : bool
        Add the FFT peak statistics (the same for every wavelet), as the
        paper's "DB-11 + FFT" rows do.
    n_scales : int
        Scales of the continuous transform.
    rel_prominence : float
        Peak rule of :func:`peak_stats`.
    rng : None, int or numpy.random.Generator
        Seed of the folds and of the default classifier.
    progress : bool
        Show a tqdm progress bar over the wavelets.

    Returns
    -------
    pandas.DataFrame
        One row per wavelet, best first: ``rank``, ``wavelet``, ``family``,
        ``f1_mean``, ``f1_std``, ``accuracy_mean``, ``accuracy_std``,
        ``n_features``.

    Notes
    -----
    Cost on one core, 300 acquisitions of 5-12 s, 4 channels: about 2 min
    for the 106 discrete wavelets (1.2 s each, mostly the five forest fits),
    1 min for the 27 continuous ones; ``max_wavelets_per_family=3`` sweeps 18
    discrete wavelets in about 20 s (``benchmarks/bench_features.py --sweep``).

    References
    ----------
    Palermo et al., section "Discrete and Continuous Wavelets": every
    PyWavelets family investigated; DB-11 and CGAU-1 the best.

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.recording import Recording
    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(800) / 400.0
    >>> def rec(i, crack):
    ...     p = rng.normal(0, 0.05, t.size) - crack * np.exp(-((t - 1) / 0.05) ** 2)
    ...     return Recording(t, {"P": p}, {"acquisition_id": str(i),
    ...                                   "label": "crack" if crack else "no_crack"})
    >>> recs = [rec(i, i % 2) for i in range(12)]
    >>> res = wavelet_sweep(recs, families=["haar"], sensors="P", cv=3, rng=0,
    ...                     progress=False)
    >>> res[["rank", "wavelet"]].values.tolist(), bool(res.f1_mean[0] > 0.9)
    ([[1, 'haar']], True)
    """
    import pandas as pd
    import pywt
    from sklearn.metrics import f1_score, make_scorer
    from sklearn.model_selection import StratifiedKFold, cross_validate

    from cracklib._progress import progress_bar as tqdm

    kind = check_option("kind", kind, ("discrete", "continuous"))
    names = wavelet_list(kind, families=families, max_wavelets_per_family=max_wavelets_per_family)
    chans = sensor_channels(sensors)
    cv = check_int("cv", cv, low=2)
    n_scales = check_int("n_scales", n_scales, low=2)
    rel_prominence = check_positive("rel_prominence", rel_prominence)
    if isinstance(rng, int | np.integer) and not isinstance(rng, bool):
        seed = int(rng)
    else:
        seed = int(check_rng(rng).integers(2**31 - 1))
    processed = _as_processed(recordings, chans)
    y = _check_labels(processed)
    counts = {lab: int(np.sum(y == lab)) for lab in LABELS}
    if min(counts.values()) < cv:
        raise ValueError(
            f"'cv' = {cv} folds need at least {cv} recordings of each class, got {counts}."
        )
    if classifier is None:
        from sklearn.ensemble import RandomForestClassifier

        classifier = RandomForestClassifier(n_estimators=100, random_state=seed, n_jobs=1)
    folds = list(StratifiedKFold(cv, shuffle=True, random_state=seed).split(np.zeros(len(y)), y))
    scoring = {
        "f1": make_scorer(f1_score, pos_label="crack", zero_division=0.0),
        "accuracy": "accuracy",
    }
    base = (
        np.array([_fft_stats(p, chans, rel_prominence).ravel() for p in processed])
        if with_fft
        else np.empty((len(processed), 0))
    )
    rows = []
    banks: dict = {}
    for name in tqdm(names, desc=f"{kind} wavelets", disable=not progress):
        if kind == "discrete":
            w = pywt.Wavelet(name)
            feats = [_dwt_stats(p, chans, w, rel_prominence).ravel() for p in processed]
        else:
            feats = []
            for p in processed:
                q, _ = _decimation(p, 200.0)
                key = (name, p.sample_rate_hz)
                if key not in banks:
                    banks[key] = _cwt_bank(
                        name, np.geomspace(30.0, 1.0, n_scales), p.sample_rate_hz
                    )
                feats.append(_cwt_stats(p, chans, banks[key], q, rel_prominence))
        x = np.hstack([base, np.asarray(feats, dtype=float)])
        scores = cross_validate(classifier, x, y, cv=folds, scoring=scoring)
        rows.append(
            {
                "wavelet": name,
                "family": _family(name),
                "f1_mean": float(np.mean(scores["test_f1"])),
                "f1_std": float(np.std(scores["test_f1"])),
                "accuracy_mean": float(np.mean(scores["test_accuracy"])),
                "accuracy_std": float(np.std(scores["test_accuracy"])),
                "n_features": int(x.shape[1]),
            }
        )
    table = pd.DataFrame(rows).sort_values(
        ["f1_mean", "accuracy_mean", "wavelet"], ascending=[False, False, True], kind="stable"
    )
    table.insert(0, "rank", np.arange(1, len(table) + 1))
    return table.reset_index(drop=True)
