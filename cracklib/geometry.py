"""Crack characterisation: width, length, orientation, branch count, and their errors.

The paper's section "Crack characterisation via geometrical inspection":

- **width** from proximity: the two highest slopes (opposite signs) of the P
  derivative mark the crack's edges; the time between them times the scan
  speed is the width; the mean over the forward and backward passes
  (:func:`estimate_width`, ``method='paper'``). Beyond the paper,
  ``method='subsample'`` refines each edge between samples (parabola through
  the slope peak), and ``method='fused'`` averages that with the width of the
  event in the sum of the deformation channels (where the bending terms of
  three pairs 120 degrees apart cancel, leaving the axial drop of the tip into
  the groove); each is reported in its own column;
- **length**: Euclidean polyline over the branch points (:func:`polyline_length`);
- **orientation**: atan2 of end minus start, compared modulo pi
  (:func:`orientation_rad`, :func:`orientation_error_rad`);
- **branches**: +1 for each scanned segment classified as crack;
- **MRE**: mean relative error per quantity (:func:`mean_relative_error`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cracklib._validation import check_option, check_points, check_positive

__all__ = [
    "WIDTH_METHODS",
    "branch_count_errors",
    "characterise_nodes",
    "PassWidth",
    "WidthEstimate",
    "estimate_width",
    "mean_relative_error",
    "orientation_error_rad",
    "orientation_rad",
    "orientation_relative_error",
    "polyline_length",
    "split_passes",
    "width_from_pass",
]

WIDTH_METHODS = ("paper", "subsample", "fused")
#: A slope counts as an edge when it exceeds this many robust standard deviations
#: of the pass's derivative (noise level from the median absolute deviation).
EDGE_Z = 6.0
#: Largest distance the finger may travel between two samples, m: beyond it
#: the edges of a millimetre crack fall between samples.
MAX_STEP_M = 0.25e-3


@dataclass(frozen=True)
class PassWidth:
    """Width from one pass: value or the reason there is none.

    Attributes
    ----------
    width_m : float or None
        Edge-to-edge distance, m; None when the pass has no clear edges.
    edges_s : (float, float) or None
        Times of the falling and rising edges, s.
    reason : str
        Empty, or why there is no width.
    """

    width_m: float | None
    edges_s: tuple | None = None
    reason: str = ""


@dataclass(frozen=True)
class WidthEstimate:
    """A scan's width: the mean over its passes with a width.

    Attributes
    ----------
    width_m : float or None
        Mean of the passes' widths, m; None when no pass gave one.
    passes : tuple of PassWidth
        Forward then backward.
    method : str
        One of :data:`WIDTH_METHODS`.
    reason : str
        Empty, or why there is no width.
    """

    width_m: float | None
    passes: tuple
    method: str
    reason: str = ""


def _robust_sd(x: np.ndarray) -> float:
    return float(1.4826 * np.median(np.abs(x - np.median(x))))


def _refine(d: np.ndarray, i: int) -> float:
    """Sub-sample position of an extremum of ``d`` at index ``i`` (parabola)."""
    if i <= 0 or i >= len(d) - 1:
        return float(i)
    a, b, c = d[i - 1], d[i], d[i + 1]
    den = a - 2 * b + c
    return float(i) if den == 0 else float(i + 0.5 * (a - c) / den)


def _edges(t: np.ndarray, x: np.ndarray, *, subsample: bool):
    """Falling and rising edge times of the dip in ``x``, or a reason for none."""
    d = np.gradient(x, t)
    noise = _robust_sd(d)
    i_fall, i_rise = int(np.argmin(d)), int(np.argmax(d))
    if np.ptp(x) <= 1e-9 * max(1.0, float(np.max(np.abs(x)))):
        return None, "flat signal: no slope at all"
    scale = max(noise, 1e-12)
    if -d[i_fall] < EDGE_Z * scale or d[i_rise] < EDGE_Z * scale:
        return None, (
            f"no clear edges: steepest slopes {d[i_fall]:.3g} and {d[i_rise]:.3g} are within "
            f"{EDGE_Z:g} noise levels ({scale:.3g}) of zero"
        )
    if i_rise <= i_fall:
        return None, "the steepest rise comes before the steepest fall (no dip)"
    if subsample:
        f, r = _refine(d, i_fall), _refine(d, i_rise)
        tf, tr = np.interp([f, r], np.arange(len(t)), t)
    else:
        tf, tr = t[i_fall], t[i_rise]
    return (float(tf), float(tr)), ""


def width_from_pass(t_s, p, *, speed_m_s: float, subsample: bool = False) -> PassWidth:
    """Width of a crack from one pass of the proximity signal (the paper's rule).

    Parameters
    ----------
    t_s : (T,) array_like of float
        Sample times of the pass, s (strictly increasing).
    p : (T,) array_like of float
        The proximity signal, low-passed (:func:`cracklib.signals.preprocess`):
        it dips over the crack. On a raw signal the noise of the derivative
        can hide the edges.
    speed_m_s : float
        Scan speed, m/s.
    subsample : bool
        Refine each edge between samples (beyond the paper).

    Returns
    -------
    PassWidth

    Examples
    --------
    A 4 mm dip crossed at 5 mm/s, sampled at 800 Hz:

    >>> t = np.arange(0, 4, 1 / 800)
    >>> u = 0.005 * t
    >>> def step(u0):
    ...     return 1 / (1 + np.exp(-(u - u0) / 2e-4))
    >>> p = 600 - 400 * step(0.008) * (1 - step(0.012))
    >>> round(width_from_pass(t, p, speed_m_s=0.005).width_m * 1000, 2)
    4.0
    >>> width_from_pass(t, np.full_like(t, 600.0), speed_m_s=0.005).reason
    'flat signal: no slope at all'
    """
    t = np.asarray(t_s, float)
    x = np.asarray(p, float)
    speed = check_positive("speed_m_s", speed_m_s)
    if t.ndim != 1 or x.shape != t.shape or len(t) < 5:
        raise ValueError(
            f"'t_s' and 'p' must be 1D arrays of one length >= 5, got {t.shape} and {x.shape}."
        )
    if np.any(np.diff(t) <= 0):
        raise ValueError("'t_s' must be strictly increasing.")
    step = speed * float(np.median(np.diff(t)))
    if step > MAX_STEP_M:
        raise ValueError(
            f"the scan moves {step * 1000:.2f} mm between samples (speed {speed * 1000:.1f} "
            f"mm/s at {1 / np.median(np.diff(t)):.0f} Hz): more than the "
            f"{MAX_STEP_M * 1000:.2f} mm the width needs; scan slower or sample faster."
        )
    edges, reason = _edges(t, x, subsample=subsample)
    if edges is None:
        return PassWidth(None, None, reason)
    return PassWidth((edges[1] - edges[0]) * speed, edges, "")


def split_passes(recording, *, min_samples: int = 20):
    """Cut a start -> end -> start scan into its forward and backward passes.

    Uses the pose (the fingertip's path): samples while it moves away from the
    scan start, then back. The dwell at the start belongs to neither.

    Returns
    -------
    list of (T_i,) ndarray of int
        Sample indices of each pass, forward first.
    """
    if recording.pose_m is None:
        raise ValueError(f"recording {recording.name!r}: no pose to split its passes by.")
    xy = recording.pose_m[:, :2]
    dist = np.hypot(*(xy - xy[0]).T)
    moving = np.abs(np.gradient(dist)) > 1e-9
    turn = int(np.argmax(dist))
    fwd = np.flatnonzero(moving[: turn + 1])
    back = turn + np.flatnonzero(moving[turn:])
    return [p for p in (fwd, back) if len(p) >= min_samples]


def estimate_width(recording, *, speed_m_s=None, method: str = "paper", processed=None):
    """Width of the crack a scan crossed, mean of its forward and backward passes.

    Parameters
    ----------
    recording : Recording
        A start -> end -> start scan with its pose.
    speed_m_s : float, optional
        Scan speed, m/s; default ``recording.meta['speed_m_s']``.
    method : {'paper', 'subsample', 'fused'}
        ``'paper'``: the steepest fall and rise of the P derivative, at sample
        resolution. ``'subsample'``: the same edges refined between samples.
        ``'fused'``: the mean of the sub-sample P width and the width of the
        event in D1 + D2 + D3 (either polarity), P alone when D shows none.
    processed : ProcessedRecording, optional
        The low-passed recording (:func:`cracklib.signals.preprocess`); made
        here when omitted. The edges are found on the low-passed signals.

    Returns
    -------
    WidthEstimate
        ``width_m`` is None, with the reason, when no pass shows clear edges.
    """
    check_option("method", method, WIDTH_METHODS)
    speed = speed_m_s if speed_m_s is not None else recording.meta.get("speed_m_s")
    if speed is None:
        raise ValueError(f"recording {recording.name!r}: no 'speed_m_s' in its metadata.")
    speed = check_positive("speed_m_s", speed)
    if processed is None:
        from cracklib.signals import preprocess

        chans = ("D1", "D2", "D3", "P") if method == "fused" else ("P",)
        processed = preprocess(recording, channels=chans)
    passes = split_passes(recording)
    t_raw = recording.t_s
    out = []
    for idx in passes:
        lo, hi = t_raw[idx[0]], t_raw[idx[-1]]
        sel = (processed.t_s >= lo) & (processed.t_s <= hi)
        t = processed.t_s[sel]
        p = processed.filtered["P"][sel]
        if len(t) < 5:
            out.append(PassWidth(None, None, "pass too short"))
            continue
        w = width_from_pass(t, p, speed_m_s=speed, subsample=method != "paper")
        if method == "fused" and w.width_m is not None:
            dsum = sum(processed.filtered[c][sel] for c in ("D1", "D2", "D3"))
            wd = width_from_pass(t, dsum, speed_m_s=speed, subsample=True)
            if wd.width_m is None:
                wd = width_from_pass(t, -dsum, speed_m_s=speed, subsample=True)
            if wd.width_m is not None:
                w = PassWidth((w.width_m + wd.width_m) / 2, w.edges_s, "")
        out.append(w)
    good = [p.width_m for p in out if p.width_m is not None]
    if not good:
        reasons = "; ".join(p.reason for p in out) or "no pass long enough"
        return WidthEstimate(None, tuple(out), method, reasons)
    return WidthEstimate(float(np.mean(good)), tuple(out), method)


def polyline_length(points) -> float:
    """Euclidean length of a polyline (any units; the paper's branch length).

    Examples
    --------
    >>> polyline_length([[0, 0], [3, 4], [3, 10]])
    11.0
    """
    pts = check_points("points", points, dim=np.shape(points)[-1] if np.ndim(points) == 2 else 2)
    if len(pts) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def orientation_rad(start, end) -> float:
    """atan2 of end minus start, folded into [0, pi): a branch has no direction.

    Examples
    --------
    >>> round(float(np.degrees(orientation_rad([0, 0], [-1, -1]))), 6)
    45.0
    """
    d = np.asarray(end, float)[:2] - np.asarray(start, float)[:2]
    a = float(np.mod(np.arctan2(d[1], d[0]), np.pi))
    return 0.0 if np.isclose(a, np.pi) else a


def orientation_error_rad(measured, true) -> np.ndarray:
    """Absolute difference of orientations modulo pi, in [0, pi/2].

    Examples
    --------
    >>> np.degrees(orientation_error_rad(np.radians(179.0), np.radians(1.0))).round(6)
    np.float64(2.0)
    """
    d = np.mod(np.asarray(measured, float) - np.asarray(true, float), np.pi)
    return np.minimum(d, np.pi - d)


def orientation_relative_error(measured, true) -> np.ndarray:
    """Orientation error as a fraction of the largest possible error (90 degrees).

    An orientation has no natural zero (a relative error against the true
    angle would explode near 0 degrees), so its relative error is the angular
    error over the worst case, pi / 2.
    """
    return orientation_error_rad(measured, true) / (np.pi / 2)


def mean_relative_error(measured, true) -> float:
    """Mean of |measured - true| / |true| over the pairs with a measurement.

    NaN or None measurements are left out (count them separately); true values
    must be non-zero.

    Examples
    --------
    >>> mean_relative_error([1.1, 1.8, None], [1.0, 2.0, 3.0])
    0.1
    """
    m = np.array([np.nan if v is None else v for v in measured], float)
    t = np.asarray(true, float)
    if m.shape != t.shape:
        raise ValueError(f"'measured' and 'true' differ in shape: {m.shape} and {t.shape}.")
    if np.any(t == 0):
        raise ValueError("'true' holds zeros: a relative error needs non-zero true values.")
    ok = np.isfinite(m)
    if not ok.any():
        return float("nan")
    return float(np.mean(np.abs(m[ok] - t[ok]) / np.abs(t[ok])))


def characterise_nodes(recordings, *, methods=WIDTH_METHODS):
    """Width, length and orientation of every scanned node, beside its ground truth.

    Parameters
    ----------
    recordings : list of Recording
        Online scans whose ``meta`` holds ``truth`` (``label``, ``width_m``,
        ``length_m``, ``orientation_rad`` of the nearest true branch) and
        ``measured`` (``length_m``, ``orientation_rad`` of the branch vision
        found, in the same frame).
    methods : sequence of str
        Width methods (:data:`WIDTH_METHODS`).

    Returns
    -------
    pandas.DataFrame
        One row per recording, indexed by acquisition id: the truth, the
        measurements, ``width_<method>_m`` (NaN with ``width_<method>_reason``
        when a scan shows no clear edges) and the relative errors
        ``rel_err_width_<method>``, ``rel_err_length``, ``rel_err_orientation``
        and ``orientation_err_deg`` (NaN where the scan crossed no true crack).
    """
    import pandas as pd

    rows = []
    for rec in recordings:
        truth, meas = rec.meta.get("truth", {}), rec.meta.get("measured", {})
        row = {"acquisition_id": rec.name, "label": rec.label,
               "exploration": rec.meta.get("exploration"), "modality": rec.meta.get("modality"),
               "true_width_m": truth.get("width_m", np.nan),
               "true_length_m": truth.get("length_m", np.nan),
               "true_orientation_rad": truth.get("orientation_rad", np.nan),
               "length_m": meas.get("length_m", np.nan),
               "orientation_rad": meas.get("orientation_rad", np.nan)}  # fmt: skip
        crack = rec.label == "crack"
        for m in methods:
            est = estimate_width(rec, method=m)
            row[f"width_{m}_m"] = np.nan if est.width_m is None else est.width_m
            row[f"width_{m}_reason"] = est.reason
            row[f"rel_err_width_{m}"] = (
                abs(est.width_m - truth["width_m"]) / truth["width_m"]
                if crack and est.width_m is not None and truth.get("width_m") else np.nan
            )  # fmt: skip
        if crack and meas.get("length_m") is not None and truth.get("length_m"):
            row["rel_err_length"] = abs(meas["length_m"] - truth["length_m"]) / truth["length_m"]
            err = float(orientation_error_rad(meas["orientation_rad"], truth["orientation_rad"]))
            row["orientation_err_deg"] = float(np.degrees(err))
            row["rel_err_orientation"] = err / (np.pi / 2)
        else:
            for key in ("rel_err_length", "orientation_err_deg", "rel_err_orientation"):
                row[key] = np.nan
        rows.append(row)
    return pd.DataFrame(rows).set_index("acquisition_id")


def branch_count_errors(nodes, is_crack, true_branches):
    """Relative error of the paper's branch count, per exploration.

    Parameters
    ----------
    nodes : pandas.DataFrame
        From :func:`characterise_nodes` (its ``exploration`` column).
    is_crack : (N,) array_like of bool
        A model's decision per node (same order as ``nodes``).
    true_branches : mapping of str to int
        Exploration -> number of true branches (explorations with none are
        left out: a relative error needs a true count).

    Returns
    -------
    pandas.DataFrame
        ``exploration``, ``counted`` (+1 per node classified crack), ``true``,
        ``rel_err``.
    """
    import pandas as pd

    counted = (
        pd.Series(np.asarray(is_crack, bool), index=nodes.index)
        .groupby(nodes["exploration"])
        .sum()
    )
    rows = [{"exploration": e, "counted": int(counted.get(e, 0)), "true": int(n),
             "rel_err": abs(int(counted.get(e, 0)) - n) / n}
            for e, n in true_branches.items() if n > 0]  # fmt: skip
    return pd.DataFrame(rows, columns=["exploration", "counted", "true", "rel_err"])


def split_recordings(recordings, *, train_setup: str, source: str = "the recordings"):
    """A collaborator's folder, split into nodes to characterise and training scans.

    Scans with an ``exploration`` in their metadata are the nodes (the
    online scans); the others of ``train_setup`` train the classifiers. A
    folder without explorations characterises every scan not of
    ``train_setup``.

    Parameters
    ----------
    recordings : list of Recording
        E.g. :func:`cracklib.io.load_recordings`.
    train_setup : str
        Setup of the training scans.
    source : str
        Named in the error message.

    Returns
    -------
    nodes : list of Recording
    train : list of Recording
    true_branches : dict of str to int
        Exploration -> true branch count, where the metadata gives one.

    Examples
    --------
    >>> from cracklib.recording import Recording
    >>> t = np.arange(3) / 400
    >>> recs = [Recording(t, {"P": t}, {"acquisition_id": f"a{k}", "setup": s, **extra})
    ...         for k, (s, extra) in enumerate([("lab", {}), ("lab", {"exploration": "e0",
    ...                                          "true_branches": 2})])]
    >>> nodes, train, tb = split_recordings(recs, train_setup="lab")
    >>> [r.name for r in nodes], [r.name for r in train], tb
    (['a1'], ['a0'], {'e0': 2})
    """
    recordings = list(recordings)
    nodes = [r for r in recordings if r.meta.get("exploration") is not None]
    train = [
        r for r in recordings
        if r.meta.get("exploration") is None and r.meta.get("setup") == train_setup
    ]  # fmt: skip
    if not nodes:
        nodes = [r for r in recordings if r.meta.get("setup") != train_setup]
    if not nodes or not train:
        setups = sorted({str(r.meta.get("setup")) for r in recordings})
        raise ValueError(
            f"{source}: need scans to characterise and training scans of setup {train_setup!r}; "
            f"found {len(nodes)} and {len(train)} (setups: {', '.join(setups)})."
        )
    true_branches = {r.meta["exploration"]: int(r.meta["true_branches"])
                     for r in nodes if "true_branches" in r.meta}  # fmt: skip
    return nodes, train, true_branches
