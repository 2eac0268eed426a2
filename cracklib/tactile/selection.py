"""Model selection for the features: which wavelet.

The paper's sweep over the PyWavelets families, scored by a cross-validated
Random Forest F1.
"""

from __future__ import annotations

import numpy as np

from cracklib.check import check_int, check_n_jobs, check_option, check_positive, check_rng
from cracklib.tactile.features import _as_processed, _dwt_stats, _fft_stats, sensor_channels
from cracklib.tactile.transforms import (
    CONTINUOUS_FAMILIES,
    CONTINUOUS_PARAMETRISED,
    DISCRETE_FAMILIES,
    _cwt_apply,
    _cwt_bank,
    _decimation,
    _family,
    _peak_stats,
)
from cracklib.types import LABELS

__all__ = ["wavelet_list", "wavelet_sweep"]


# The paper's picks, always swept when their family is.
_PAPER_WAVELETS = {"db": "db11", "cgau": "cgau1"}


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
    n_jobs: int | None = None,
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
    n_jobs : int, optional
        Processes fitting the folds of one wavelet (scikit-learn's
        ``cross_validate``; -1: one per core; default one, here). The table
        is the same for any value: each fold's forest has its own seed.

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
    >>> from cracklib.types import Recording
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

    from cracklib.progress import progress_bar as tqdm

    kind = check_option("kind", kind, ("discrete", "continuous"))
    names = wavelet_list(kind, families=families, max_wavelets_per_family=max_wavelets_per_family)
    chans = sensor_channels(sensors)
    cv = check_int("cv", cv, low=2)
    n_jobs = check_n_jobs("n_jobs", n_jobs)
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
        scores = cross_validate(classifier, x, y, cv=folds, scoring=scoring, n_jobs=n_jobs)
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
