"""Feature tables: the Random Forest's peak statistics and the time-domain baseline.

Everything works on the output of :func:`cracklib.tactile.preprocess` (the
low-passed derivative of each channel), as in the paper:

- the Random Forest takes, per channel and per feature (FFT magnitude, DWT
  coefficients: :mod:`cracklib.tactile.transforms`), the number of peaks, the
  largest and the smallest peak (:func:`rf_features`, any of the paper's six
  :data:`SENSOR_SUBSETS`);
- :func:`time_features` is the time-domain baseline of the authors' earlier
  work;
- the CNNs' images are :mod:`cracklib.tactile.images`', the wavelet sweep
  :mod:`cracklib.tactile.selection`'s; the pipeline keeps feature tables in
  ``data/processed/`` (:func:`cracklib.pipeline.cache.cached_table`).

Examples
--------
>>> import numpy as np
>>> from cracklib.types import CHANNELS, Recording
>>> t = np.arange(2000) / 400.0
>>> rng = np.random.default_rng(0)
>>> rec = Recording(t, {c: rng.normal(0, 1, t.size) for c in CHANNELS},
...                 {"acquisition_id": "a0", "label": "crack"})
>>> rf_features(rec, sensors="D2,3+P").columns[:3].tolist()
['D2_fft_n_peaks', 'D2_fft_max_peak', 'D2_fft_min_peak']
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np

from cracklib.check import check_option, check_positive
from cracklib.tactile.signals import ProcessedRecording, preprocess_many
from cracklib.tactile.transforms import _fft_magnitude, _peak_stats, _wavedec
from cracklib.types import CHANNELS, Recording

__all__ = [
    "SENSOR_SUBSETS",
    "PEAK_STATS",
    "TIME_STATS",
    "sensor_channels",
    "feature_table",
    "select_sensors",
    "rf_features",
    "time_features",
    "resting_levels",
    "over_resting_level",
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


#: The statistics that carry the signal's units (the peak heights): the ones
#: :func:`over_resting_level` divides by a channel's resting level.
AMPLITUDE_STATS = ("max_peak", "min_peak")

#: Default window of :func:`resting_levels`, s: the Panda's settling dwell in contact
#: before the first pass (``cracklib.planning.TimeModel.dwell_s``).
RESTING_S = 2.0


#: The time-domain baseline's statistics (see :func:`time_features`).
TIME_STATS = ("mav", "std", "rms", "wl", "ptp", "n_zero_crossings")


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
        :func:`~cracklib.tactile.preprocess` (pass processed ones for other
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
    >>> from cracklib.types import CHANNELS, Recording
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
    >>> from cracklib.types import CHANNELS, Recording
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
    >>> from cracklib.types import Recording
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
# Levels: peak heights over each channel's resting level
# ---------------------------------------------------------------------------
def resting_levels(data, *, channels=CHANNELS, resting_s: float = RESTING_S):
    """Each channel's resting level: its median over the recording's first ``resting_s``.

    A scan starts at rest on the surface (the Panda settles ``dwell_s`` in contact
    before its first pass): the median of the low-passed channel over that window
    is where the fibres sit for this mounting (its stand-off, its gain). The peak
    heights of :func:`feature_table` scale with it; :func:`over_resting_level`
    divides them by it, so a groove reads as a fraction of the level instead of a
    number of counts (the peak counts and the CNN images, min-max normalised, are
    level-free already).

    Parameters
    ----------
    data : Recording, ProcessedRecording or iterable of them
        As :func:`feature_table`.
    channels : sequence of str
        Channels to include.
    resting_s : float
        Window from the first sample, s. A recording without a rest at its start
        (the 2020 rig's slides) gives the level over its first ``resting_s`` of
        sliding.

    Returns
    -------
    pandas.DataFrame
        Index ``acquisition_id``; one column per channel (the recording's units); NaN
        where the level is not a positive finite number (a signed channel), which
        :func:`over_resting_level` refuses.

    Examples
    --------
    >>> import numpy as np
    >>> from cracklib.types import Recording
    >>> t = np.arange(2000) / 400.0
    >>> rec = Recording(t, {"P": 500.0 + 100.0 * (t > 3)}, {"acquisition_id": "s"})
    >>> resting_levels(rec, channels=("P",)).round(1).to_dict("records")
    [{'P': 500.0}]
    """
    import pandas as pd

    channels = sensor_channels(channels)
    resting_s = check_positive("resting_s", resting_s)
    processed = _as_processed(data, channels)
    rows = []
    for pr in processed:
        window = pr.t_s < pr.t_s[0] + resting_s
        row = {}
        for c in channels:
            level = float(np.median(pr.filtered[c][window]))  # the first sample at least
            row[c] = level if np.isfinite(level) and level > 0 else np.nan
        rows.append(row)
    table = pd.DataFrame(rows, columns=list(channels), index=pd.Index([p.name for p in processed]))
    table.index.name = "acquisition_id"
    return table


def over_resting_level(table, levels):
    """A feature table with every peak height over its channel's resting level.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`feature_table` (or :func:`select_sensors` of one).
    levels : pandas.DataFrame
        From :func:`resting_levels`, for the same acquisitions (matched by index).

    Returns
    -------
    pandas.DataFrame
        A copy: the :data:`AMPLITUDE_STATS` columns divided by the level of their
        channel; the peak counts and ``label`` as they were.

    Raises
    ------
    ValueError
        An acquisition of ``table`` missing from ``levels``, or a level of a channel
        the table holds that is not positive and finite (named, with its recording).

    Examples
    --------
    >>> import pandas as pd
    >>> t = pd.DataFrame({"P_fft_n_peaks": [3], "P_fft_max_peak": [50.0]}, index=["s"])
    >>> over_resting_level(t, pd.DataFrame({"P": [500.0]}, index=["s"])).to_dict("records")
    [{'P_fft_n_peaks': 3, 'P_fft_max_peak': 0.1}]
    """
    missing = table.index.difference(levels.index)
    if len(missing):
        raise ValueError(
            f"'levels' has no resting level for {len(missing)} acquisition(s) of 'table' "
            f"(e.g. {missing[0]!r})."
        )
    out = table.copy()
    by_channel: dict[str, list] = {}
    for col in table.columns:
        ch, _, stat = str(col).partition("_")
        if any(stat.endswith(f"_{a}") for a in AMPLITUDE_STATS):
            by_channel.setdefault(ch, []).append(col)
    for ch, cols in by_channel.items():
        if ch not in levels.columns:
            raise ValueError(f"'levels' has no column for channel {ch!r} of 'table'.")
        level = levels.loc[table.index, ch].to_numpy(float)
        bad = ~(np.isfinite(level) & (level > 0))
        if bad.any():
            raise ValueError(
                f"channel {ch!r} of recording {table.index[bad.argmax()]!r} has no positive "
                f"resting level (got {level[bad.argmax()]}): its peak heights cannot be read "
                f"over it; use the counts (model 'RF')."
            )
        out[cols] = table[cols].to_numpy(float) / level[:, None]
    return out
