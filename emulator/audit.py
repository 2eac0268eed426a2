"""The emulator's physical audit, and its real-vs-emulated statistics.

Two checks on the outputs of the paths the product runs (not on trajectories
built for the purpose):

:func:`audit_recordings`
    Per setup, surface kind and class: the share of the contact phase in which
    the finger touches, the median normal force against the setup's (pressed:
    axial stiffness x preload; weight: the sensor's weight), no constant
    channel, and the P response above the noise floor on cracks. Every
    emulated recording carries its contact diagnostics in ``meta['physics']``
    (written by :func:`emulator.acquire.measure_path`, the one place the finger
    is read), so the audit runs on data sets, node scans, explorations and the
    raster alike.
:func:`real_vs_emulated`
    Where the models look: a classifier two-sample test
    (:func:`cracklib.metrics.two_sample_test`) of the paper's RF features,
    real slides against emulated ones of the same surface kind, beside the
    same test between real repetitions (the control); with
    :func:`spectra` (Welch PSD per kind and channel), :func:`slide_profiles`
    (mean signal over the slide's x) and :func:`track_statistics` (what is
    locked to the position along the track, and the out/back offset).
:func:`signal_statistics` / :func:`compare_statistics`
    Physical statistics of 2020-rig slides (P resting level, dip and rise;
    D1-D3 level, 2-98 % range and white noise; the slide's stick-slip), per
    surface kind, for the authors' real recordings
    (:func:`cracklib.pipeline.io.read_palermo2020`) beside the emulated rig's
    (:func:`emulator.acquire.emulate_palermo2020`), with the tolerance each
    must meet.

Examples
--------
>>> import numpy as np
>>> from cracklib.types import Recording
>>> t = np.arange(800) / 400
>>> rng = np.random.default_rng(0)
>>> chans = {c: 500 + rng.normal(0, 2, 800).round() for c in ("D1", "D2", "D3", "P")}
>>> rec = Recording(t, chans, {"acquisition_id": "a", "surface_kind": "flat"})
>>> s = signal_statistics([rec])
>>> s.loc[0, "surface_kind"], bool(1.5 < s.loc[0, "D1_noise"] < 2.5)
('flat', True)
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "AUDIT_CONTACT_MIN",
    "AUDIT_FORCE_RANGE",
    "STATISTICS",
    "AuditError",
    "audit_recordings",
    "compare_statistics",
    "dip_extent_m",
    "fit_noise",
    "physics_summary",
    "profile_rmse",
    "real_vs_emulated",
    "signal_statistics",
    "slide_profiles",
    "spectra",
    "spectra_difference",
    "track_statistics",
]

CHANNELS = ("D1", "D2", "D3", "P")
#: Least share of the contact phase in which the finger must touch.
AUDIT_CONTACT_MIN = 0.95
#: Allowed median normal force, as a range of multiples of the setup's nominal force.
AUDIT_FORCE_RANGE = (0.5, 2.0)
#: Least median ratio of P's 2-98 % range to its noise over cracks (white noise alone: ~4).
P_RESPONSE_MIN = 10.0
#: Window of the slide-speed statistic, s.
SPEED_WINDOW_S = 0.1

#: The statistics, their meaning and how real and emulated must agree:
#: ``('abs', tol)`` |emulated - real| <= tol; ``('rel', tol)`` within tol of
#: real, relative; ``('ratio', f)`` emulated / real within [1 / f, f].
STATISTICS = {
    "P_level": ("P resting level (median), counts", ("rel", 0.10)),
    "P_dip": ("P dip, 1 - p2 / median", ("abs", 0.10)),
    "P_rise": ("P rise, p98 / median - 1", ("abs", 0.10)),
    "D1_level": ("D1 resting level (median), counts", ("rel", 0.10)),
    "D2_level": ("D2 resting level (median), counts", ("rel", 0.10)),
    "D3_level": ("D3 resting level (median), counts", ("rel", 0.10)),
    "D1_range": ("D1 2-98 % range, counts", ("ratio", 1.5)),
    "D2_range": ("D2 2-98 % range, counts", ("ratio", 1.5)),
    "D3_range": ("D3 2-98 % range, counts", ("ratio", 1.5)),
    "D1_noise": ("D1 white noise, sd of differences / sqrt 2, counts", ("ratio", 1.5)),
    "D2_noise": ("D2 white noise, sd of differences / sqrt 2, counts", ("ratio", 1.5)),
    "D3_noise": ("D3 white noise, sd of differences / sqrt 2, counts", ("ratio", 1.5)),
    "P_noise": ("P white noise, sd of differences / sqrt 2, counts", ("ratio", 1.5)),
    "speed_peak": ("slide stick-slip: peak / median speed over 0.1 s", ("ratio", 1.5)),
}


class AuditError(AssertionError):
    """A recording's physics is outside what its setup allows."""


def _noise(x: np.ndarray) -> float:
    """White-noise sd from successive differences, ``sd(diff) / sqrt 2``, counts.

    The signals move slowly at 400 Hz, so the sample-to-sample differences are
    mostly noise (and quantisation); the 1 % largest differences (a crack's
    edges, a slip) are left out.
    """
    d = np.diff(x)
    if len(d) > 100:
        d = d[np.abs(d - np.median(d)) <= np.percentile(np.abs(d - np.median(d)), 99)]
    return float(np.std(d) / math.sqrt(2))


def _speed_peak(x_m: np.ndarray, rate_hz: float) -> float:
    n = max(2, int(round(SPEED_WINDOW_S * rate_hz)))
    xs = x_m[::n]
    v = np.abs(np.diff(xs))
    med = float(np.median(v))
    return float(v.max() / med) if med > 0 else float("nan")


def _kind(rec) -> str:
    meta = rec.meta
    if "surface_kind" in meta:
        return str(meta["surface_kind"])
    return str((meta.get("truth") or {}).get("kind", "unknown"))


def signal_statistics(recordings):
    """Physical statistics of each recording (one 2020-rig slide, or any scan).

    Parameters
    ----------
    recordings : sequence of Recording
        With D1, D2, D3 and P; ``meta['surface_kind']`` (or
        ``meta['truth']['kind']``) names the surface; a pose gives the slide's
        speed statistic.

    Returns
    -------
    pandas.DataFrame
        One row per recording: ``acquisition_id``, ``surface_kind``,
        ``session`` (repetition or recording), and one column per key of
        :data:`STATISTICS`.
    """
    import pandas as pd

    rows = []
    for rec in recordings:
        row = {"acquisition_id": rec.name, "surface_kind": _kind(rec),
               "session": rec.meta.get("repetition", rec.meta.get("session"))}  # fmt: skip
        p = np.asarray(rec.channels["P"], float)
        med = float(np.median(p))
        p2, p98 = np.percentile(p, [2, 98])
        row.update(P_level=med, P_dip=1 - p2 / med if med else np.nan,
                   P_rise=p98 / med - 1 if med else np.nan)  # fmt: skip
        for c in ("D1", "D2", "D3"):
            x = np.asarray(rec.channels[c], float)
            lo, hi = np.percentile(x, [2, 98])
            row[f"{c}_level"] = float(np.median(x))
            row[f"{c}_range"] = float(hi - lo)
        for c in CHANNELS:
            row[f"{c}_noise"] = _noise(np.asarray(rec.channels[c], float))
        row["speed_peak"] = (
            _speed_peak(rec.pose_m[:, 0], rec.sample_rate_hz) if rec.pose_m is not None else np.nan
        )
        rows.append(row)
    return pd.DataFrame(rows)


def dip_extent_m(recording) -> float:
    """Extent along the slide of P's dip on the outward pass, m (the crack's apparent width).

    The span of positions where P lies below half-way between its median and
    its 1st percentile, on the samples up to the slide's turn (the largest x);
    the spot's footprint widens it by about its diameter.
    """
    x = np.asarray(recording.pose_m[:, 0], float)
    turn = int(np.argmax(x))
    p = np.asarray(recording.channels["P"], float)[: turn + 1]
    level = 0.5 * (np.median(p) + np.percentile(p, 1))
    low = x[: turn + 1][p < level]
    return float(np.ptp(low)) if len(low) else 0.0


def _within(real: float, emulated: float, rule) -> tuple[float, bool]:
    how, tol = rule
    if how == "abs":
        diff = emulated - real
        return diff, bool(abs(diff) <= tol)
    if how == "rel":
        diff = (emulated - real) / real
        return diff, bool(abs(diff) <= tol)
    ratio = emulated / real
    return ratio, bool(1 / tol <= ratio <= tol)


def compare_statistics(real, emulated, *, kinds=None):
    """Real beside emulated, per surface kind and statistic, with each tolerance.

    Parameters
    ----------
    real, emulated : pandas.DataFrame
        From :func:`signal_statistics`.
    kinds : sequence of str, optional
        Surface kinds to compare (default: those in both).

    Returns
    -------
    pandas.DataFrame
        Columns ``surface_kind``, ``statistic``, ``meaning``, ``real`` and
        ``emulated`` (medians over slides), ``real_lo`` / ``real_hi`` (the
        range of the per-session medians), ``difference`` (emulated - real for
        fractions; relative for levels; the ratio emulated / real for ranges,
        noise and speed), ``rule``, ``within``.
    """
    import pandas as pd

    if kinds is None:
        kinds = [k for k in real["surface_kind"].unique() if k in set(emulated["surface_kind"])]
    rows = []
    for kind in kinds:
        r = real[real["surface_kind"] == kind]
        e = emulated[emulated["surface_kind"] == kind]
        if r.empty or e.empty:
            raise ValueError(f"no {'real' if r.empty else 'emulated'} recordings of {kind!r}.")
        for stat, (meaning, rule) in STATISTICS.items():
            if stat not in r or stat not in e:
                continue
            rv, ev = float(r[stat].median()), float(e[stat].median())
            if not (math.isfinite(rv) and math.isfinite(ev)):
                continue
            per_session = (
                r.groupby("session")[stat].median() if r["session"].notna().any() else r[stat]
            )
            diff, ok = _within(rv, ev, rule)
            rows.append({"surface_kind": kind, "statistic": stat, "meaning": meaning,
                         "real": rv, "emulated": ev, "real_lo": float(per_session.min()),
                         "real_hi": float(per_session.max()), "difference": float(diff),
                         "rule": f"{rule[0]} {rule[1]}", "within": ok})  # fmt: skip
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------
# Contact and force audit
# ---------------------------------------------------------------------------
#: Below the top face by more than this, the tip is over a groove, m (contact optional there).
GROOVE_DEPTH_M = 1e-4


def physics_summary(out: dict, contact_phase: np.ndarray) -> dict:
    """Contact diagnostics of one measurement, over its contact phase.

    Where the resting tip would sit on or above the top face (the face itself,
    a bump, a crest, a textile) the finger must touch; over a groove a pressed
    tip may legitimately hang free (a wide groove lets the sphere sink deeper
    than the preload), so those samples are counted apart.

    Parameters
    ----------
    out : dict
        :meth:`emulator.finger.FingerSensor.measure`'s output.
    contact_phase : (T,) ndarray of bool
        Samples in which the finger is meant to touch (dwell and both passes
        of a scan, the lines of a raster, the whole of a 2020 slide).

    Returns
    -------
    dict
        ``contact_fraction`` (share of the contact phase off grooves in
        contact), ``contact_fraction_all`` (over the whole contact phase),
        ``groove_fraction`` (share of the contact phase over grooves),
        ``normal_force_median_n``, ``normal_force_p98_n`` (over the contact
        phase), ``n_contact_samples``.
    """
    phase = np.asarray(contact_phase, bool)
    touching = np.asarray(out["in_contact"], bool)[phase]
    force = np.asarray(out["normal_force_n"], float)[phase]
    support = np.asarray(out["contact_height_m"], float)[phase] >= -GROOVE_DEPTH_M
    if not len(force):
        return {"contact_fraction": 0.0, "contact_fraction_all": 0.0, "groove_fraction": 0.0,
                "normal_force_median_n": 0.0, "normal_force_p98_n": 0.0,
                "n_contact_samples": 0}  # fmt: skip
    return {
        "contact_fraction": float(np.mean(touching[support])) if support.any() else 1.0,
        "contact_fraction_all": float(np.mean(touching)),
        "groove_fraction": float(np.mean(~support)),
        "normal_force_median_n": float(np.median(force)),
        "normal_force_p98_n": float(np.percentile(force, 98)),
        "n_contact_samples": int(len(force)),
    }


def _nominal_force_n(setup_name: str) -> float:
    from emulator.finger import load_params

    params, setups = load_params()
    s = setups[setup_name]
    if s.contact_mode == "pressed":
        return params.axial_stiffness_n_per_m * s.preload_m
    return s.weight_n


def audit_recordings(recordings, *, raise_on_error: bool = True):
    """Audit emulated recordings: contact, force range, live channels, P response.

    Parameters
    ----------
    recordings : sequence of Recording
        Emulated recordings (each with ``meta['physics']`` and ``meta['setup']``).
    raise_on_error : bool
        Raise :class:`AuditError` naming every failing group; False returns the
        table only.

    Returns
    -------
    pandas.DataFrame
        One row per (setup, surface kind, label): ``n``, ``contact_fraction``
        (the least over the group), ``force_median_n`` (median over the group)
        and ``force_nominal_n``, ``constant_channels`` (channels constant in any
        recording), ``p_response`` (median P 2-98 % range over P's noise, on
        cracks), and ``problems`` (empty when the group passes).

    Raises
    ------
    AuditError
        When a group loses contact (contact fraction < :data:`AUDIT_CONTACT_MIN`
        in any recording), leaves its force range (:data:`AUDIT_FORCE_RANGE`),
        has a constant channel, or its cracks move P no more than the noise.
    """
    import pandas as pd

    groups: dict = {}
    for rec in recordings:
        if "physics" not in rec.meta:
            raise ValueError(
                f"recording {rec.name!r} has no 'physics' metadata: not written by "
                "emulator.acquire.measure_path (or read from an old cache)."
            )
        key = (str(rec.meta["setup"]), _kind(rec), str(rec.meta.get("label")))
        groups.setdefault(key, []).append(rec)
    rows = []
    for (setup, kind, label), recs in sorted(groups.items()):
        phys = [r.meta["physics"] for r in recs]
        nominal = _nominal_force_n(setup)
        contact = min(p["contact_fraction"] for p in phys)
        force = float(np.median([p["normal_force_median_n"] for p in phys]))
        constant = sorted({c for r in recs for c in CHANNELS if np.ptp(r.channels[c]) == 0})
        problems = []
        if contact < AUDIT_CONTACT_MIN:
            worst = min(recs, key=lambda r: r.meta["physics"]["contact_fraction"])
            problems.append(f"contact fraction {contact:.2f} < {AUDIT_CONTACT_MIN} ({worst.name})")
        lo, hi = (f * nominal for f in AUDIT_FORCE_RANGE)
        if not lo <= force <= hi:
            problems.append(f"median normal force {force:.2f} N outside [{lo:.2f}, {hi:.2f}] N")
        if constant:
            problems.append(f"constant channel(s) {', '.join(constant)}")
        response = np.nan
        if label == "crack":
            ratios = [
                np.ptp(np.percentile(r.channels["P"], [2, 98]))
                / max(_noise(np.asarray(r.channels["P"], float)), 0.5)
                for r in recs
            ]
            response = float(np.median(ratios))
            if response < P_RESPONSE_MIN:
                problems.append(f"P moves over cracks only {response:.1f} x its noise")
        rows.append({"setup": setup, "surface_kind": kind, "label": label, "n": len(recs),
                     "contact_fraction": contact, "force_median_n": force,
                     "force_nominal_n": nominal, "constant_channels": ", ".join(constant),
                     "p_response": response, "problems": "; ".join(problems)})  # fmt: skip
    table = pd.DataFrame(rows)
    bad = table[table["problems"] != ""] if len(table) else table
    if raise_on_error and len(bad):
        lines = [f"{r.setup}/{r.surface_kind}/{r.label}: {r.problems}" for r in bad.itertuples()]
        raise AuditError("physical audit failed:\n  " + "\n  ".join(lines))
    return table


# ---------------------------------------------------------------------------
# Where the models look: features, spectra, profiles
# ---------------------------------------------------------------------------
#: Frequency bands of :func:`spectra_difference`, Hz.
SPECTRUM_BANDS = ((1.0, 2.0), (2.0, 5.0), (5.0, 10.0), (10.0, 20.0), (20.0, 40.0),
                  (40.0, 80.0), (80.0, 200.0))  # fmt: skip
#: The sensor sets of the two-sample test.
TWO_SAMPLE_SENSORS = ("P", "D1,2,3", "D1,2,3+P")


def _by_kind(recordings, kinds):
    groups: dict = {}
    for rec in recordings:
        groups.setdefault(_kind(rec), []).append(rec)
    if kinds is None:
        return groups
    return {k: groups.get(k, []) for k in kinds}


def real_vs_emulated(real, emulated, *, sensors=TWO_SAMPLE_SENSORS, kinds=None,
                     n_permutations: int = 0, seed: int = 0, n_top: int = 3,
                     n_jobs=None):  # fmt: skip
    """Real against emulated slides: a two-sample test of the paper's features.

    Per surface kind and sensor set, :func:`cracklib.metrics.two_sample_test`
    of the RF features (FFT + DWT peak statistics,
    :func:`cracklib.tactile.rf_features`) of the real slides against the
    emulated slides of the same kind. The control: each real repetition
    against the other real repetitions of that kind (the AUC that recordings
    of one instrument reach between sessions); its mean and largest value.

    Parameters
    ----------
    real, emulated : sequence of Recording
        With ``meta['surface_kind']``; ``meta['repetition']`` (or ``session``)
        on the real ones for the control.
    sensors : sequence of str
        Sensor sets (:data:`cracklib.tactile.SENSOR_SUBSETS` names).
    kinds : sequence of str, optional
        Surface kinds (default: those in both).
    n_permutations : int
        Permutations of each test's null (0: the Mann-Whitney p-value; none
        for the control).
    seed : int
        Seed of the folds, forests and permutations.
    n_top : int
        Separating features reported per row.
    n_jobs : None or int
        Processes of the forests.

    Returns
    -------
    pandas.DataFrame
        One row per (kind, sensors): ``kind``, ``sensors``, ``auc``,
        ``p_value``, ``null_q95``, ``auc_control`` (mean over repetitions; NaN
        with fewer than two), ``auc_control_max``, ``n_real``, ``n_emulated``,
        ``separating`` (the ``n_top`` features that separate best: name, real
        and emulated medians, single-feature AUC).

    Raises
    ------
    ValueError
        A kind without real or emulated slides.
    """
    import pandas as pd

    from cracklib.metrics import two_sample_test
    from cracklib.tactile import rf_features, select_sensors

    real, emulated = list(real), list(emulated)
    if kinds is None:
        have = {_kind(r) for r in emulated}
        kinds = [k for k in dict.fromkeys(_kind(r) for r in real) if k in have]
    table_r = rf_features(real, sensors="D1,2,3+P").drop(columns="label", errors="ignore")
    table_e = rf_features(emulated, sensors="D1,2,3+P").drop(columns="label", errors="ignore")
    kind_r = np.array([_kind(r) for r in real])
    kind_e = np.array([_kind(r) for r in emulated])
    reps = np.array([r.meta.get("repetition", r.meta.get("session")) for r in real], dtype=object)
    rows = []
    for kind in kinds:
        mr, me = kind_r == kind, kind_e == kind
        if not mr.any() or not me.any():
            raise ValueError(f"no {'real' if not mr.any() else 'emulated'} slides of {kind!r}.")
        for sens in sensors:
            fr = select_sensors(table_r, sens)[mr]
            fe = select_sensors(table_e, sens)[me]
            res = two_sample_test(fr, fe, n_permutations=n_permutations, seed=seed, n_jobs=n_jobs)
            control = []
            kreps = [r for r in dict.fromkeys(reps[mr]) if r is not None]
            if len(kreps) >= 2:
                for rep in kreps:
                    inside = reps[mr] == rep
                    if inside.sum() >= 5 and (~inside).sum() >= 5:
                        control.append(two_sample_test(fr[~inside], fr[inside], seed=seed,
                                                       n_jobs=n_jobs)["auc"])  # fmt: skip
            top = res["features"].head(n_top)
            rows.append({
                "kind": kind, "sensors": sens, "auc": res["auc"], "p_value": res["p_value"],
                "null_q95": res["null_q95"],
                "auc_control": float(np.mean(control)) if control else float("nan"),
                "auc_control_max": float(np.max(control)) if control else float("nan"),
                "n_real": res["n_a"], "n_emulated": res["n_b"],
                "separating": "; ".join(f"{f.feature} {f.median_a:.3g}/{f.median_b:.3g} "
                                        f"(AUC {f.auc:.2f})" for f in top.itertuples()),
            })  # fmt: skip
    return pd.DataFrame(rows)


def spectra(recordings, *, kinds=None, channels=CHANNELS, nperseg: int = 256):
    """Welch power spectral density per surface kind and channel, averaged over slides.

    Each slide's channel has its linear trend removed (its level and the
    slow drift), then :func:`scipy.signal.welch` (Hann, ``nperseg`` samples,
    half overlap) at the slide's sample rate.

    Returns
    -------
    pandas.DataFrame
        Columns ``kind``, ``channel``, ``freq_hz``, ``psd`` (counts^2 / Hz, mean
        over the slides), ``n`` (slides).
    """
    import pandas as pd
    from scipy.signal import welch

    rows = []
    for kind, recs in _by_kind(recordings, kinds).items():
        recs = [r for r in recs if r.n_samples >= nperseg]
        if not recs:
            continue
        for c in channels:
            acc = []
            for r in recs:
                x = np.asarray(r.channels[c], float)
                k = np.arange(len(x))
                x = x - np.polyval(np.polyfit(k, x, 1), k)
                f, p = welch(x, fs=r.sample_rate_hz, nperseg=nperseg)
                acc.append(p)
            psd = np.mean(acc, axis=0)
            rows += [{"kind": kind, "channel": c, "freq_hz": float(a), "psd": float(b),
                      "n": len(recs)} for a, b in zip(f, psd, strict=True)]  # fmt: skip
    return pd.DataFrame(rows)


def spectra_difference(real, emulated, *, bands=SPECTRUM_BANDS):
    """Band power of two :func:`spectra` tables, in dB, and emulated minus real.

    Returns
    -------
    pandas.DataFrame
        ``kind``, ``channel``, ``band`` (e.g. ``'5-10 Hz'``), ``real_db``,
        ``emulated_db`` (10 log10 of the mean PSD in the band, counts^2 / Hz),
        ``difference_db``.
    """
    import pandas as pd

    rows = []
    for (kind, c), r in real.groupby(["kind", "channel"], sort=False):
        e = emulated[(emulated["kind"] == kind) & (emulated["channel"] == c)]
        if e.empty:
            continue
        for lo, hi in bands:
            pr = r[(r["freq_hz"] >= lo) & (r["freq_hz"] < hi)]["psd"]
            pe = e[(e["freq_hz"] >= lo) & (e["freq_hz"] < hi)]["psd"]
            if pr.empty or pe.empty:
                continue
            a, b = 10 * np.log10(pr.mean()), 10 * np.log10(pe.mean())
            rows.append({"kind": kind, "channel": c, "band": f"{lo:g}-{hi:g} Hz",
                         "real_db": float(a), "emulated_db": float(b),
                         "difference_db": float(b - a)})  # fmt: skip
    return pd.DataFrame(rows)


def _forward(rec):
    """X from the slide's start (mm) and the samples of its outward pass."""
    x = np.asarray(rec.pose_m[:, 0], float)
    turn = int(np.argmax(x))
    return (x[: turn + 1] - x[0]) * 1e3, slice(0, turn + 1)


def slide_profiles(recordings, *, kinds=None, channels=CHANNELS, bin_mm: float = 0.25,
                   stroke_mm: float = 16.0):  # fmt: skip
    """Mean signal over the position along the slide (outward passes), per kind and channel.

    Each slide's samples are binned by x from its start (``bin_mm`` bins
    over ``stroke_mm``) with its median removed (levels differ between
    mountings; the shape is what is compared), then averaged over slides.

    Returns
    -------
    pandas.DataFrame
        ``kind``, ``channel``, ``x_mm`` (bin centre), ``mean``, ``sd`` (over
        slides), ``n``.
    """
    import pandas as pd

    edges = np.arange(0.0, stroke_mm + bin_mm / 2, bin_mm)
    centres = 0.5 * (edges[1:] + edges[:-1])
    rows = []
    for kind, recs in _by_kind(recordings, kinds).items():
        recs = [r for r in recs if r.pose_m is not None]
        if not recs:
            continue
        for c in channels:
            prof = np.full((len(recs), len(centres)), np.nan)
            for i, r in enumerate(recs):
                x, sl = _forward(r)
                y = np.asarray(r.channels[c], float)[sl]
                y = y - np.median(np.asarray(r.channels[c], float))
                idx = np.digitize(x, edges) - 1
                ok = (idx >= 0) & (idx < len(centres))
                sums = np.bincount(idx[ok], y[ok], len(centres))
                counts = np.bincount(idx[ok], minlength=len(centres))
                prof[i] = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
            with np.errstate(all="ignore"):
                mean, sd = np.nanmean(prof, axis=0), np.nanstd(prof, axis=0)
            rows += [{"kind": kind, "channel": c, "x_mm": float(a), "mean": float(m),
                      "sd": float(d), "n": len(recs)}
                     for a, m, d in zip(centres, mean, sd, strict=True)]  # fmt: skip
    return pd.DataFrame(rows)


def profile_rmse(real, emulated, *, max_shift_mm: float = 4.0):
    """RMS difference of two :func:`slide_profiles` tables per kind and channel, counts.

    The feature's place along the stroke depends on where each slide
    started, so the emulated profile is first shifted (within
    ``max_shift_mm``) to where it differs least from the real one.

    Returns
    -------
    pandas.DataFrame
        ``kind``, ``channel``, ``rmse`` (over the bins both cover, at the best
        shift), ``shift_mm``, ``real_sd`` (the real profile's own spread over
        x, for scale).
    """
    import pandas as pd

    rows = []
    for (kind, c), r in real.groupby(["kind", "channel"], sort=False):
        e = emulated[(emulated["kind"] == kind) & (emulated["channel"] == c)]
        if e.empty:
            continue
        m = r.merge(e, on="x_mm", suffixes=("_r", "_e"))
        m = m[np.isfinite(m["mean_r"]) & np.isfinite(m["mean_e"])]
        if m.empty:
            continue
        a, b = m["mean_r"].to_numpy(), m["mean_e"].to_numpy()
        step = float(np.median(np.diff(m["x_mm"]))) if len(m) > 1 else 1.0
        n = min(int(round(max_shift_mm / step)), len(a) // 3)
        best = (np.inf, 0)
        for k in range(-n, n + 1):  # where the feature lies along the stroke differs
            lo, hi = max(0, k), min(len(a), len(a) + k)
            err = float(np.sqrt(np.mean((b[lo - k : hi - k] - a[lo:hi]) ** 2)))
            best = min(best, (err, k))
        rows.append({"kind": kind, "channel": c, "rmse": best[0],
                     "shift_mm": best[1] * step, "real_sd": float(np.std(a))})  # fmt: skip
    return pd.DataFrame(rows)


def _on_grid(rec, y, grid, outward=True):
    """One pass of ``y`` (outward or return) resampled on an x grid (mm), repeats averaged."""
    x = np.asarray(rec.pose_m[:, 0], float) * 1e3
    turn = int(np.argmax(x))
    sl = slice(0, turn + 1) if outward else slice(turn, None)
    ux, inv = np.unique(x[sl], return_inverse=True)
    return np.interp(grid, ux, np.bincount(inv, y[sl]) / np.bincount(inv))


#: Band of :func:`track_statistics`' position-locking test, Hz.
LOCK_BAND_HZ = (5.0, 20.0)


def track_statistics(recordings, *, band_hz=LOCK_BAND_HZ, grid_mm: float = 0.01):
    """What is locked to the position along the track, per kind and recording.

    The slides of one recording run over the same track. Each outward pass's
    channel, band-passed to ``band_hz``, is resampled on a common x grid: the
    mean correlation between the passes (``<channel>_locked``) is near 0 for
    noise of the electronics and high for what the surface under the tip
    makes. ``pass_shift_mm``: the offset of P's mean profile between the
    outward and return passes (high-passed at 2 mm), where the tip trails the
    recorded x by its mounting's compliance.

    Parameters
    ----------
    recordings : sequence of Recording
        Slides with a pose, ``meta['surface_kind']`` and ``meta['repetition']``
        (or ``session``): slides of one (kind, repetition) share a track.

    Returns
    -------
    pandas.DataFrame
        ``kind``, ``session``, ``n_slides``, ``P_locked``, ``D1_locked``,
        ``D2_locked``, ``D3_locked``, ``pass_shift_mm``.
    """
    import pandas as pd
    from scipy.signal import butter, sosfiltfilt

    groups: dict = {}
    for r in recordings:
        if r.pose_m is None:
            continue
        key = (_kind(r), r.meta.get("repetition", r.meta.get("session")))
        groups.setdefault(key, []).append(r)
    rows = []
    for (kind, session), recs in groups.items():
        if len(recs) < 2:
            continue
        fs = recs[0].sample_rate_hz
        sos = butter(2, band_hz, btype="band", fs=fs, output="sos")
        lo = max(float(np.min(r.pose_m[:, 0])) for r in recs) * 1e3 + 0.5
        hi = min(float(np.max(r.pose_m[:, 0])) for r in recs) * 1e3 - 0.5
        if hi - lo < 4.0:
            continue
        grid = np.arange(lo, hi, grid_mm)
        row = {"kind": kind, "session": session, "n_slides": len(recs)}

        for c in CHANNELS:
            prof = np.array([_on_grid(r, sosfiltfilt(sos, np.asarray(r.channels[c], float)),
                                      grid) for r in recs])  # fmt: skip
            cc = np.corrcoef(prof)
            row[f"{c}_locked"] = float(np.nanmean(cc[np.triu_indices(len(cc), 1)]))
        hp = butter(2, 1 / 2.0, btype="high", fs=1 / grid_mm, output="sos")
        fwd = sosfiltfilt(hp, np.mean([_on_grid(r, np.asarray(r.channels["P"], float), grid)
                                       for r in recs], axis=0))  # fmt: skip
        bwd = sosfiltfilt(hp, np.mean([_on_grid(r, np.asarray(r.channels["P"], float), grid,
                                                outward=False)
                                       for r in recs], axis=0))  # fmt: skip
        n = min(int(2.0 / grid_mm), len(grid) // 4)
        lags = np.arange(-n, n + 1)
        inner = slice(n, len(grid) - n)
        cc = [np.corrcoef(fwd[inner], np.roll(bwd, k)[inner])[0, 1] for k in lags]
        row["pass_shift_mm"] = float(abs(lags[int(np.nanargmax(cc))]) * grid_mm)
        rows.append(row)
    return pd.DataFrame(rows)


def fit_noise(real, emulated=None, *, kinds=("flat",), above_hz: float = 40.0,
              red_band_hz=(2.0, 60.0)):  # fmt: skip
    """The electronic noise of each channel, fitted to real slides' spectra.

    Two parts, each a least-squares fit of the spectrum in dB:

    - above ``above_hz`` (no surface or slide content there in the D channels):
      a moving average ``e_n + theta e_(n-1)``, its ``sd`` and ``theta``
      (``noise_sd_counts``, ``noise_lag1`` of ``emulator/finger.yaml``);
    - given ``emulated`` slides of the same kinds made *without* a red
      noise: what the real spectrum holds above them in ``red_band_hz``, as
      white noise through a second-order low-pass (``red_sd``,
      ``red_corner_hz``: ``noise_red_sd_counts``, ``noise_red_corner_hz``).

    Returns
    -------
    pandas.DataFrame
        One row per channel: ``channel``, ``sd``, ``theta``, ``residual_db``
        (rms of the fit), and with ``emulated``: ``red_sd``, ``red_corner_hz``,
        ``red_residual_db`` and ``residual_db_without`` (rms before the red part).
    """
    import pandas as pd
    from scipy.optimize import least_squares
    from scipy.signal import butter, sosfilt, sosfreqz

    spec_r = spectra([r for r in real if _kind(r) in kinds], nperseg=512)
    spec_e = (spectra([r for r in emulated if _kind(r) in kinds], nperseg=512)
              if emulated is not None else None)  # fmt: skip
    rows = []
    for c in CHANNELS:
        r = spec_r[spec_r["channel"] == c].groupby("freq_hz")["psd"].mean()
        f, p = r.index.to_numpy(), r.to_numpy()
        fs = 2 * f.max()
        m = (f >= above_hz) & (f < f.max())
        w = 2 * np.pi * f[m] / fs

        def res(q, w=w, pm=p[m], fs=fs):
            s2, th = q
            model = s2 * (1 + th * th + 2 * th * np.cos(w)) * 2 / fs
            return 10 * np.log10(model) - 10 * np.log10(pm)

        s2, th = least_squares(res, [1.0, 0.0], bounds=([1e-9, -0.9], [1e6, 0.9])).x
        row = {"channel": c, "sd": float(np.sqrt(s2 * (1 + th * th))), "theta": float(th),
               "residual_db": float(np.sqrt(np.mean(res([s2, th]) ** 2)))}  # fmt: skip
        if spec_e is not None:
            e = spec_e[spec_e["channel"] == c].groupby("freq_hz")["psd"].mean()
            pe = np.interp(f, e.index.to_numpy(), e.to_numpy())
            band = (f >= red_band_hz[0]) & (f <= red_band_hz[1])

            def red(q, band=band, pe=pe, f=f, p=p, fs=fs):
                sd, fc = q
                sos = butter(2, fc, fs=fs, output="sos")
                _, h = sosfreqz(sos, worN=f[band], fs=fs)
                gain = float(np.sum(sosfilt(sos, np.r_[1.0, np.zeros(4095)]) ** 2))
                return (10 * np.log10(pe[band] + sd**2 * 2 / fs * np.abs(h) ** 2 / gain)
                        - 10 * np.log10(p[band]))  # fmt: skip

            q = least_squares(red, [1.0, 15.0], bounds=([0.0, 2.0], [50.0, 0.45 * fs])).x
            row.update(
                red_sd=float(q[0]),
                red_corner_hz=float(q[1]),
                red_residual_db=float(np.sqrt(np.mean(red(q) ** 2))),
                residual_db_without=float(np.sqrt(np.mean(red([0.0, q[1]]) ** 2))),
            )
        rows.append(row)
    return pd.DataFrame(rows)
