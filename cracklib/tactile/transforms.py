"""Frequency-domain transforms of the conditioned tactile channels.

FFT magnitude, DWT coefficients, CWT magnitude (a precomputed filter bank)
and spectrogram images, plus the peak statistics the Random Forest's features
are made of (paper, section "Experimental Methods for Frequency Domain
Features").
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from cracklib.check import check_int, check_option, check_positive
from cracklib.tactile.signals import ProcessedRecording

__all__ = [
    "DISCRETE_FAMILIES",
    "CONTINUOUS_FAMILIES",
    "CONTINUOUS_PARAMETRISED",
    "peak_stats",
    "fft_magnitude",
    "dwt_coefficients",
    "cwt_magnitude",
    "spectrogram_image",
]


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
        Output of :func:`~cracklib.tactile.preprocess`.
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
    >>> from cracklib.types import Recording
    >>> from cracklib.tactile.signals import preprocess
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
        Output of :func:`~cracklib.tactile.preprocess`.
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
    >>> from cracklib.types import Recording
    >>> from cracklib.tactile.signals import preprocess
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


def _family(name: str) -> str:
    return name.split("-")[0].rstrip("0123456789.")
