"""Figures for the notebooks (matplotlib, imported only here and lazily).

Plotting is kept out of the computational modules; every function takes the
result objects of those modules and an optional matplotlib ``Axes``.
"""

from __future__ import annotations

import numpy as np

from cracklib.types import CrackGraph

__all__ = [
    "interval_errors",
    "plot_beside_paper",
    "plot_crack_graph",
    "plot_cross_setup_forest",
    "plot_exploration",
    "plot_line_spread",
    "plot_midpoint_graph",
    "plot_processing_stages",
    "plot_profiles",
    "plot_raster",
    "plot_recording",
    "plot_scan_on_map",
    "plot_spectra",
    "plot_timings",
    "plot_verdicts",
]

#: The colour of each three-way verdict (:mod:`cracklib.pipeline.intervals`).
VERDICT_COLOURS = {"reproduced": "#1a7f37", "not reproduced": "#cf222e", "undecided": "#bf8700",
                   None: "#8c959f"}  # fmt: skip


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    return ax


def plot_crack_graph(graph: CrackGraph, image=None, *, ax=None, show_normals: bool = True):
    """Draw a crack graph: branches, vertices, midpoints (red) and normals.

    Parameters
    ----------
    graph : CrackGraph
        From :func:`cracklib.vision.analyse`.
    image : (M, N) or (M, N, 3) ndarray, optional
        Background image; the skeleton when omitted.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when omitted.
    show_normals : bool
        Draw each branch's normal at its midpoint (the scan direction).

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    bg = graph.skeleton if image is None else image
    ax.imshow(bg, cmap="gray")
    for b in graph.branches:
        ax.plot(b.points_px[:, 0], b.points_px[:, 1], lw=1.5)
    if len(graph.nodes_px):
        ax.plot(*graph.nodes_px.T, "o", ms=4, mfc="none", mec="cyan", label="vertices")
    mids = graph.midpoints_px
    if len(mids):
        ax.plot(*mids.T, "o", ms=5, color="red", label="midpoints")
        if show_normals:
            scale = 0.04 * max(graph.mask.shape)
            for b in graph.branches:
                p, n = b.midpoint_px, b.normal * scale
                ax.plot([p[0] - n[0], p[0] + n[0]], [p[1] - n[1], p[1] + n[1]], "r-", lw=0.8)
    ax.set_axis_off()
    return ax


def plot_midpoint_graph(graph: CrackGraph, *, ax=None, shape=None):
    """Draw the fully connected graph of branch midpoints (the paper's panel h).

    Parameters
    ----------
    graph : CrackGraph
        From :func:`cracklib.vision.analyse`.
    ax : matplotlib.axes.Axes, optional
        Where to draw.
    shape : (int, int), optional
        Image shape for the axis limits; the mask's shape by default.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    g = graph.midpoint_graph()
    mids = graph.midpoints_px
    lw = 0.8 if len(mids) <= 30 else 0.1
    for i, j in g.edges:
        ax.plot(*np.array([mids[i], mids[j]]).T, "-", color="0.6", lw=lw)
    if len(mids):
        ax.plot(*mids.T, "o", color="red", ms=6 if len(mids) <= 30 else 3)
        if len(mids) <= 30:  # beyond that the labels are only clutter
            for i, p in enumerate(mids):
                ax.annotate(str(i), p, textcoords="offset points", xytext=(4, 4), fontsize=8)
    h, w = shape if shape is not None else graph.mask.shape
    ax.set_xlim(0, w)
    ax.set_ylim(h, 0)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return ax


_PAPER_PANELS = (
    ("padded", "(a) original, padded"),
    ("binary", "(b) Otsu + binary"),
    ("canny_dilated", "(c) Canny + dilation"),
    ("contours", "(d) contours"),
    ("mask", "(e) mask"),
)
_ROBUST_PANELS = (
    ("grey", "(a) greyscale"),
    ("response", "(b) ridge response"),
    ("mask", "(e) mask"),
)
_LEARNED_PANELS = (
    ("grey", "(a) greyscale"),
    ("probability", "(b) P(crack)"),
    ("mask", "(e) mask"),
)


def plot_processing_stages(graph: CrackGraph, *, axes=None, title: str | None = None):
    """The paper's figure of processing stages for one image.

    Panels: the front end's stages (original, binary, Canny, contours, mask
    for ``'paper'``; grey, ridge response or P(crack), mask for ``'robust'`` and
    ``'learned'``), then the
    pruned skeleton, the graph with midpoints, and the midpoint graph.

    Parameters
    ----------
    graph : CrackGraph
        From :func:`cracklib.vision.analyse` (carries its stages).
    axes : sequence of matplotlib.axes.Axes, optional
        One per panel (8 for 'paper', 6 for the others); a new row when omitted.
    title : str, optional
        Figure row label.

    Returns
    -------
    list of matplotlib.axes.Axes
    """
    panels = {"paper": _PAPER_PANELS, "learned": _LEARNED_PANELS}.get(graph.method, _ROBUST_PANELS)
    n = len(panels) + 3
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(1, n, figsize=(2.4 * n, 2.6))
    axes = list(np.ravel(axes))
    if len(axes) < n:
        raise ValueError(
            f"'axes' must hold at least {n} axes for method {graph.method!r}, got {len(axes)}."
        )
    letters = "abcdefghij"
    for k, (ax, (key, label)) in enumerate(zip(axes, panels, strict=False)):
        img = graph.stages.get(key)
        if img is not None:
            ax.imshow(img, cmap="gray")
        ax.set_title(f"({letters[k]}) {label}", fontsize=9)
        ax.set_axis_off()
    k = len(panels)
    ax_sk, ax_g, ax_m = axes[k : k + 3]
    ax_sk.imshow(graph.skeleton, cmap="gray")
    ax_sk.set_title(f"({letters[k]}) pruned skeleton", fontsize=9)
    ax_sk.set_axis_off()
    plot_crack_graph(graph, graph.mask, ax=ax_g)
    ax_g.set_title(f"({letters[k + 1]}) graph: {graph.n_branches} branches", fontsize=9)
    plot_midpoint_graph(graph, ax=ax_m)
    ax_m.set_title(f"({letters[k + 2]}) midpoint graph", fontsize=9)
    if title:
        axes[0].text(-0.15, 0.5, title, transform=axes[0].transAxes, rotation=90,
                     va="center", ha="right", fontsize=10)  # fmt: skip
    return axes[:n]


def plot_exploration(plan, image=None, *, ax=None, shape=None):
    """Draw an exploration plan over the crack: scans, order and travel legs.

    Parameters
    ----------
    plan : cracklib.planning.ExplorationPlan
        From :func:`cracklib.planning.plan_exploration`.
    image : (M, N) or (M, N, 3) ndarray, optional
        Background (the crack image the nodes came from).
    ax : matplotlib.axes.Axes, optional
        Where to draw.
    shape : (int, int), optional
        Image shape for the axis limits when no image is given.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    if image is not None:
        ax.imshow(image, cmap="gray")
    for leg in plan.legs_px:
        ax.annotate(
            "", xy=leg[1], xytext=leg[0],
            arrowprops={"arrowstyle": "->", "color": "tab:orange", "lw": 1.2},
        )  # fmt: skip
    for k, s in enumerate(plan.scans):
        ax.plot(*np.array([s.start_px, s.end_px]).T, "-", color="tab:blue", lw=2)
        ax.plot(*s.start_px, "o", color="tab:green", ms=5)
        ax.plot(*s.end_px, "s", color="tab:red", ms=4)
        ax.plot(*s.node.midpoint_px, ".", color="k", ms=4)
        ax.annotate(str(k + 1), s.start_px, textcoords="offset points", xytext=(3, 3), fontsize=8)
    if shape is not None and image is None:
        ax.set_xlim(0, shape[1])
        ax.set_ylim(shape[0], 0)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return ax


def plot_raster(raster, *, px_per_m: float, image=None, ax=None):
    """Draw a raster plan (world metres in the tile's frame) over the tile image.

    Parameters
    ----------
    raster : cracklib.planning.RasterPlan
        From :func:`cracklib.planning.raster_plan`, with the tile's corner at
        the world origin.
    px_per_m : float
        Image resolution, pixels per metre.
    image : (M, N) or (M, N, 3) ndarray, optional
        The tile image.
    ax : matplotlib.axes.Axes, optional
        Where to draw.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    if image is not None:
        ax.imshow(image, cmap="gray")
    pts = raster.waypoints_m[:, :2] * px_per_m
    ax.plot(pts[:, 0], pts[:, 1], "-", color="tab:blue", lw=1.2)
    ax.plot(*pts[0], "o", color="tab:green", ms=5)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return ax


def plot_recording(recording, *, axes=None, channels=("D1", "D2", "D3", "P"), title=None):
    """Plot a recording's channels against time, one panel per channel.

    Parameters
    ----------
    recording : cracklib.types.Recording
        The acquisition.
    axes : sequence of matplotlib.axes.Axes, optional
        One per channel; a new column of panels when omitted.
    channels : sequence of str
        Channels to draw.
    title : str, optional
        Title of the first panel (default: the acquisition id).

    Returns
    -------
    list of matplotlib.axes.Axes
    """
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(len(channels), 1, figsize=(5, 1.4 * len(channels)), sharex=True)
    axes = list(np.ravel(axes))
    t = recording.t_s - recording.t_s[0]
    unit = recording.meta.get("units", "")
    for ax, c in zip(axes, channels, strict=False):
        ax.plot(t, recording.channels[c], lw=0.8)
        ax.set_ylabel(f"{c}" + (f"\n({unit.replace('_', ' ')})" if unit else ""), fontsize=8)
    axes[0].set_title(title if title is not None else recording.name, fontsize=9)
    axes[len(channels) - 1].set_xlabel("time (s)")
    return axes


def plot_line_spread(line_spread, *, axes=None):
    """The width calibration: seen against printed widths, and the fitted line-spread.

    Parameters
    ----------
    line_spread : cracklib.tactile.LineSpread
        From :func:`cracklib.tactile.calibrate_line_spread` (its scans drawn).
    axes : (2,) sequence of matplotlib.axes.Axes, optional
        Where to draw; a new row of two panels when omitted.

    Returns
    -------
    list of matplotlib.axes.Axes
        The calibration curve (scans, the fitted curve, the identity, the
        resolution) and the line-spread function.
    """
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    axes = list(np.ravel(axes))
    ls = line_spread
    w, seen = 1e3 * np.asarray(ls.widths_m, float), 1e3 * np.asarray(ls.seen_m, float)
    top = max(float(np.max(w)) if len(w) else 10.0, 1.0) * 1.05
    grid = np.linspace(0.0, top, 200)
    ax = axes[0]
    ax.plot(w, seen, "o", ms=4, alpha=0.6, label="calibration scans (half level)")
    ax.plot(grid, 1e3 * ls.seen_width(grid / 1e3), "-", label="fitted curve")
    ax.plot(grid, grid, "k:", lw=0.8, label="seen = true")
    res = 1e3 * ls.resolution_m
    ax.axvline(res, color="0.5", ls="--", lw=0.8, label=f"resolution {res:.2f} mm")
    missing = w[~np.isfinite(seen)]
    if len(missing):
        ax.plot(missing, np.zeros_like(missing), "x", color="C3", label="no seen width")
    ax.set_xlabel("printed groove width (mm)")
    ax.set_ylabel("seen width (mm)")
    ax.legend(fontsize=7)
    ax = axes[1]
    x = np.linspace(-4 * ls.scale_m, 4 * ls.scale_m, 400)
    ax.plot(1e3 * x, ls.lsf(x) / ls.lsf(0.0), "-")
    ax.set_xlabel("across the groove (mm)")
    ax.set_ylabel("line-spread (of its peak)")
    ax.set_title(f"generalised normal: scale {1e3 * ls.scale_m:.2f} mm, shape {ls.shape:.2f}, "
                 f"offset {1e3 * ls.offset_m:+.2f} mm", fontsize=8)  # fmt: skip
    return axes


def plot_beside_paper(
    labels, here, paper, *, here_err=None, paper_err=None, ylabel: str = "", ax=None,
    here_label: str = "here (emulator)",
):  # fmt: skip
    """Grouped bars: each measured figure beside the paper's (NaN: no paper figure).

    Parameters
    ----------
    labels : sequence of str
        One per group (e.g. ``'RF D1,2+P'``).
    here, paper : sequence of float
        Measured and published values; a NaN paper value draws no bar.
    here_err, paper_err : sequence of float, optional
        Error bars (e.g. std over seeds).
    ylabel : str
        Axis label.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> ax = plot_beside_paper(["a", "b"], [90, 80], [88, float("nan")], ylabel="F1 (%)")
    >>> len(ax.patches)
    4
    """
    ax = _axes(ax)
    x = np.arange(len(labels))
    paper = np.asarray(paper, dtype=float)
    ax.bar(x - 0.2, here, 0.4, yerr=here_err, capsize=2, label=here_label, color="tab:blue")
    ax.bar(x + 0.2, np.nan_to_num(paper, nan=0.0), 0.4, yerr=paper_err, capsize=2,
           label="paper", color="tab:orange")  # fmt: skip
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    return ax


def plot_timings(seconds, *, ax=None, target_s: float | None = None, started=None):
    """Minutes per notebook as horizontal bars, or as a timeline when the start times are known.

    Parameters
    ----------
    seconds : mapping of str to float
        Notebook name -> seconds.
    target_s : float, optional
        The profile's time target: in the title, and drawn as a line on a timeline.
    started : mapping of str to float, optional
        Notebook name -> start, seconds after the run's start
        (:func:`cracklib.pipeline.report.timings`). Given for every notebook,
        each bar spans its notebook's run, so notebooks that ran side by side
        overlap and the title gives the wall-clock beside the sum.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> len(plot_timings({"10_a": 3.0, "20_b": 5.0}).patches)
    2
    >>> plot_timings({"10_a": 60.0, "20_b": 120.0}, started={"10_a": 0.0, "20_b": 0.0}).get_title()
    'wall-clock 2.0 min, sum over notebooks 3.0 min'
    """
    ax = _axes(ax)
    names = list(seconds)[::-1]
    values = [seconds[n] / 60 for n in names]
    timeline = started is not None and all(n in started for n in names) and names
    left = [started[n] / 60 for n in names] if timeline else [0.0] * len(names)
    ax.barh(names, values, left=left, color="tab:blue")
    for y, (v, x0) in enumerate(zip(values, left, strict=True)):
        ax.text(x0 + v, y, f" {v:.1f} min", va="center", fontsize=8)
    total = sum(values)
    if timeline:
        wall = max(x0 + v for v, x0 in zip(values, left, strict=True))
        title = f"wall-clock {wall:.1f} min, sum over notebooks {total:.1f} min"
        if target_s is not None:
            ax.axvline(target_s / 60, color="k", ls="--", lw=0.8)
        ax.set_xlabel("minutes since the run started")
    else:
        title = f"total {total:.1f} min"
        ax.set_xlabel("minutes")
    if target_s is not None:
        title += f" (target {target_s / 60:.0f} min)"
    ax.set_title(title, fontsize=9)
    return ax


def plot_real_vs_emulated(real, emulated, *, kinds=("flat", "crack", "bump", "wavy"),
                          channels=("D1", "D2", "D3", "P")):  # fmt: skip
    """One real and one emulated slide per surface kind, against the position along the slide.

    Parameters
    ----------
    real, emulated : sequence of Recording
        Slides with a pose (x along the slide, m) and ``meta['surface_kind']``
        (:func:`cracklib.pipeline.io.read_palermo2020`,
        :func:`emulator.acquire.emulate_palermo2020`); the first slide of each
        kind is drawn, both passes, x from the slide's start.
    kinds, channels : sequence of str
        Rows and columns of the figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(kinds), len(channels), figsize=(3.4 * len(channels),
                             2.0 * len(kinds)), squeeze=False)  # fmt: skip
    for i, kind in enumerate(kinds):
        for source, recs, style in (("real", real, "k-"), ("emulated", emulated, "C1-")):
            rec = next((r for r in recs if r.meta.get("surface_kind") == kind), None)
            if rec is None or rec.pose_m is None:
                continue
            x_mm = (rec.pose_m[:, 0] - rec.pose_m[:, 0].min()) * 1000
            for j, c in enumerate(channels):
                axes[i, j].plot(x_mm, rec.channels[c], style, lw=0.6, alpha=0.8, label=source)
        for j, c in enumerate(channels):
            axes[i, j].set_title(f"{kind}: {c}", fontsize=8)
            axes[i, j].tick_params(labelsize=7)
        axes[i, 0].set_ylabel("ADC counts", fontsize=8)
    for j in range(len(channels)):
        axes[-1, j].set_xlabel("x along the slide (mm)", fontsize=8)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def _grid_of(real, emulated, xcol, value, *, kinds, channels, xlabel, ylabel, logx, to_db):
    import matplotlib.pyplot as plt

    kinds = [k for k in kinds if (real["kind"] == k).any()]
    fig, axes = plt.subplots(len(kinds), len(channels), figsize=(3.4 * len(channels),
                             2.0 * len(kinds)), squeeze=False)  # fmt: skip
    for i, kind in enumerate(kinds):
        for j, c in enumerate(channels):
            ax = axes[i, j]
            for source, table, style in (("real", real, "k-"), ("emulated", emulated, "C1-")):
                t = table[(table["kind"] == kind) & (table["channel"] == c)]
                if t.empty:
                    continue
                x, y = t[xcol].to_numpy(), t[value].to_numpy()
                if to_db:
                    keep = x > 0
                    x, y = x[keep], 10 * np.log10(y[keep])
                ax.plot(x, y, style, lw=0.8, label=source)
                if not to_db and "sd" in t:
                    ax.fill_between(x, y - t["sd"], y + t["sd"], color=style[:-1], alpha=0.15,
                                    lw=0)  # fmt: skip
            if logx:
                ax.set_xscale("log")
            ax.set_title(f"{kind}: {c}", fontsize=8)
            ax.tick_params(labelsize=7)
        axes[i, 0].set_ylabel(ylabel, fontsize=8)
    for j in range(len(channels)):
        axes[-1, j].set_xlabel(xlabel, fontsize=8)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_spectra(real, emulated, *, kinds=("flat", "crack", "bump", "wavy"),
                 channels=("D1", "D2", "D3", "P")):  # fmt: skip
    """Welch spectra of real and emulated slides overlaid, per surface kind and channel.

    Parameters
    ----------
    real, emulated : pandas.DataFrame
        :func:`emulator.audit.spectra` tables (``kind``, ``channel``,
        ``freq_hz``, ``psd``).
    kinds, channels : sequence of str
        Rows and columns of the figure.

    Returns
    -------
    matplotlib.figure.Figure
        PSD in dB (counts^2 / Hz) against frequency, log scale.
    """
    return _grid_of(real, emulated, "freq_hz", "psd", kinds=kinds, channels=channels,
                    xlabel="frequency (Hz)", ylabel="PSD (dB counts²/Hz)", logx=True,
                    to_db=True)  # fmt: skip


def plot_profiles(real, emulated, *, kinds=("flat", "crack", "bump", "wavy"),
                  channels=("D1", "D2", "D3", "P")):  # fmt: skip
    """Mean signal over the slide's x, real and emulated, with their spread over slides.

    Parameters
    ----------
    real, emulated : pandas.DataFrame
        :func:`emulator.audit.slide_profiles` tables (``kind``, ``channel``,
        ``x_mm``, ``mean``, ``sd``).
    kinds, channels : sequence of str
        Rows and columns of the figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    return _grid_of(real, emulated, "x_mm", "mean", kinds=kinds, channels=channels,
                    xlabel="x from the slide's start (mm)", ylabel="counts - median",
                    logx=False, to_db=False)  # fmt: skip


_KIND_COLOURS = {"groove": "tab:blue", "painted": "tab:orange", "covered": "tab:purple"}


def plot_scan_on_map(height_m, px_per_m: float, scan_uv_m, *, branches=(), highlight=None,
                     ax=None, title=None):  # fmt: skip
    """A scan's line over a tile's height map, with the true branches drawn by kind.

    Parameters
    ----------
    height_m : (M, N) array_like of float
        The tile's height map, m (tile frame: u along columns, v along rows).
    px_per_m : float
        Map resolution.
    scan_uv_m : (2, 2) array_like of float
        The scan's start and end in the tile frame, m.
    branches : sequence of (points_m (K, 2), kind)
        True branches (kind 'groove', 'painted' or 'covered').
    highlight : int, optional
        Index of the branch to draw thick (e.g. the one the scan was matched to).
    ax : matplotlib.axes.Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    h = np.asarray(height_m, float)
    extent = (0, h.shape[1] / px_per_m * 1e3, h.shape[0] / px_per_m * 1e3, 0)
    ax.imshow(h * 1e3, cmap="gray", extent=extent, interpolation="nearest")
    for k, (pts, kind) in enumerate(branches):
        pts = np.asarray(pts, float) * 1e3
        ax.plot(pts[:, 0], pts[:, 1], color=_KIND_COLOURS.get(kind, "k"),
                lw=3 if k == highlight else 1, alpha=0.9 if k == highlight else 0.6)  # fmt: skip
    line = np.asarray(scan_uv_m, float) * 1e3
    ax.plot(line[:, 0], line[:, 1], "r-", lw=1.5)
    ax.plot(*line.mean(axis=0), "r+", ms=10)
    ax.set_xlabel("u (mm)")
    ax.set_ylabel("v (mm)")
    if title:
        ax.set_title(title, fontsize=8)
    return ax


def interval_errors(mean, low, high):
    """``yerr`` / ``xerr`` for matplotlib from a mean and its interval (0 where it is NaN).

    Examples
    --------
    >>> interval_errors([5.0, 3.0], [4.0, float("nan")], [7.0, float("nan")]).tolist()
    [[1.0, 0.0], [2.0, 0.0]]
    """
    mean, low, high = (np.asarray(v, float) for v in (mean, low, high))
    below = np.where(np.isfinite(low), mean - low, 0.0)
    above = np.where(np.isfinite(high), high - mean, 0.0)
    return np.vstack([below, above])


def plot_cross_setup_forest(cross, paper_rows, *, metric: str = "f1", ax=None):
    """Forest plot: each (model, subset)'s mean and 95 % interval, the paper's mean ± std beside.

    Parameters
    ----------
    cross : pandas.DataFrame or list of dict
        :func:`cracklib.pipeline.experiments.summarise` rows (``model``, ``sensors``,
        ``<metric>_mean``, ``<metric>_low``, ``<metric>_high``).
    paper_rows : list of dict
        The paper's rows (``model``, ``sensors``, ``mean``, ``std``: accuracy,
        precision, recall, F1), ``io.paper_results()["cross_setup"]["rows"]``.
    metric : {'accuracy', 'precision', 'recall', 'f1'}
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
    """
    import pandas as pd

    metrics = ("accuracy", "precision", "recall", "f1")
    if metric not in metrics:
        raise ValueError(f"'metric' must be one of {', '.join(metrics)}, got {metric!r}.")
    frame = pd.DataFrame(cross).reset_index(drop=True)
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7.5, 0.3 * len(frame) + 1.2))
    paper = {(r["model"], r["sensors"]): r for r in paper_rows}
    k = metrics.index(metric)
    y = np.arange(len(frame))[::-1].astype(float)
    mean = frame[f"{metric}_mean"].to_numpy(float)
    err = interval_errors(
        mean, frame.get(f"{metric}_low", mean), frame.get(f"{metric}_high", mean)
    )
    ax.errorbar(mean, y + 0.15, xerr=err, fmt="o", ms=4, capsize=2, color="C0",
                label="here: mean, 95 % interval")  # fmt: skip
    pm = [paper.get((m, s)) for m, s in zip(frame["model"], frame["sensors"], strict=True)]
    has = np.array([p is not None for p in pm])
    if has.any():
        pmean = np.array([p["mean"][k] if p else np.nan for p in pm], float)
        pstd = np.array([p["std"][k] if p else np.nan for p in pm], float)
        ax.errorbar(pmean[has], y[has] - 0.15, xerr=pstd[has], fmt="s", ms=4, capsize=2,
                    color="0.35", label="paper: mean ± std")  # fmt: skip
    ax.set_yticks(y, [f"{m} {s}" for m, s in zip(frame["model"], frame["sensors"], strict=True)],
                  fontsize=7)  # fmt: skip
    for i, (a, b) in enumerate(zip(frame["model"], frame["model"][1:], strict=False)):
        if a != b:
            ax.axhline(y[i] - 0.5, color="0.85", lw=0.8)
    ax.set_xlabel(f"{'F1' if metric == 'f1' else metric} (%)")
    ax.set_xlim(-2, 102)
    ax.legend(fontsize=7, loc="lower left")
    ax.grid(axis="x", color="0.92")
    return ax


def plot_verdicts(findings, *, ax=None):
    """Each finding's deciding comparison: its margin and interval, coloured by verdict.

    A finding holds when its margin is above 0 (:mod:`cracklib.pipeline.intervals`):
    green when the whole interval is, red when none of it is, amber when it
    straddles 0; grey: not run. Margins are in the comparison's own units (F1
    points, balanced-accuracy points, MRE points; spreads as 1 - a variance ratio).

    Parameters
    ----------
    findings : list of dict
        :func:`cracklib.pipeline.report.findings` (``id``, ``verdict``, ``interval``).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
    """
    rows = list(findings)
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7.5, 0.3 * len(rows) + 1.0))
    y = np.arange(len(rows))[::-1]
    for yi, f in zip(y, rows, strict=True):
        iv = f.get("interval") or {}
        colour = VERDICT_COLOURS.get(f.get("verdict"), VERDICT_COLOURS[None])
        m = iv.get("mean")
        if m is None or not np.isfinite(m):
            ax.text(0, yi, "not run" if f.get("verdict") is None else "decided on its point",
                    va="center", ha="center", fontsize=7, color=colour)  # fmt: skip
            continue
        lo, hi = iv.get("low"), iv.get("high")
        lo = m if lo is None else lo
        hi = m if hi is None else hi
        ax.plot([lo, hi], [yi, yi], color=colour, lw=2)
        ax.plot([m], [yi], "o", color=colour, ms=5)
    ax.axvline(0, color="k", lw=0.8)
    ax.set_yticks(y, [f["id"] for f in rows], fontsize=7)
    ax.set_ylim(-0.7, len(rows) - 0.3)
    ax.set_xlabel("margin of the deciding comparison (> 0: the finding holds)")
    ax.grid(axis="x", color="0.92")
    handles = [ax.plot([], [], color=c, lw=2, label=str(v or "not run"))[0]
               for v, c in VERDICT_COLOURS.items()]  # fmt: skip
    ax.legend(handles=handles, fontsize=7, loc="upper center", ncol=4,
              bbox_to_anchor=(0.5, -0.12 * 20 / max(len(rows), 1)), frameon=False)  # fmt: skip
    return ax
