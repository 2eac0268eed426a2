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
    "physics_summary",
    "signal_statistics",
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
