"""The proximity spot's line-spread: what a groove of known width reads, and its inverse.

P averages the light reflected over its spot, so it sees a groove blurred by the
spot's *line-spread function* (LSF: the spot's weight integrated along the
groove). A groove much wider than the spot reads its own width at half depth
(:func:`cracklib.tactile.width_half_level`); one about as wide as the spot
never shows P its floor alone, and its dip is shallower and wider than the
groove. A lab corrects that as it corrects any instrument: it scans a print
of known grooves with the same finger and mounting, fits the spread to those
scans, and reads every later width through the fitted curve.

The model (:class:`LineSpread`): the groove's profile across its normal, a box
of width ``w``, convolved with a generalised normal LSF of scale ``s`` and
shape ``beta`` (2: Gaussian, 1: Laplace; P's inverse-square fall-off and a
footprint that opens with the distance give it heavier tails than a
Gaussian), whose full width at half its own depth is the seen width, plus a
constant ``offset`` (the chamfered rims and the fall-off move the optical edge
outwards by a fraction of a millimetre):

    seen(w) = FWHM(box_w * LSF_{s, beta}) + offset + c(w)

where ``c`` is what the spot does not explain: the calibration's median
residual at each printed width, interpolated linearly between them and held
at the ends (on the Panda finger: the 4 mm tip sinks into grooves wider than
~3 mm and carries P's fibres towards the floor, so those dips are shaped by
the tip as well as by the spot). With ``c`` the curve passes through the
calibration's own medians; without it, it is the optics' model alone.

``seen`` grows with ``w`` from the LSF's own width (w -> 0) to ``w + offset``
(w >> s); its slope falls for narrow grooves, where an error in the seen width
becomes a larger error in the width. The *resolution* is the narrowest width
whose calibrated value one scan gives within :data:`RESOLUTION_PRECISION` of
it (one standard deviation: the seen widths' scatter over the slope), and no
narrower than the narrowest calibration groove most of whose scans gave a
width: below it, a seen width gives no width but the explicit reason
``'below resolution: '``.

:func:`fit_line_spread` fits ``s``, ``beta`` and ``offset`` to calibration
scans (true width, seen width) by robust least squares; nothing is read from
an emulator (:func:`cracklib.tactile.calibrate_line_spread` measures the scans).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cracklib.check import check_positive

__all__ = ["RESOLUTION_PRECISION", "SHAPE_BOUNDS", "LineSpread", "fit_line_spread"]

#: A groove is resolved where one scan's calibrated width scatters by at most this share
#: of the width (one standard deviation: the seen widths' scatter over the curve's slope).
RESOLUTION_PRECISION = 0.2

#: Range of the LSF's shape fitted (generalised normal beta): heavier-tailed than a
#: Laplace (0.7) to flatter-topped than a Gaussian (4).
SHAPE_BOUNDS = (0.7, 4.0)


def _cdf(z, shape: float):
    """Generalised normal CDF at ``z`` (unit scale)."""
    from scipy.special import gammainc

    z = np.asarray(z, float)
    return 0.5 + 0.5 * np.sign(z) * gammainc(1.0 / shape, np.abs(z) ** shape)


def _fwhm_units(h: float, shape: float) -> float:
    """Full width at half depth of a box of half-width ``h`` blurred by the unit LSF."""
    from scipy.optimize import brentq

    if h <= 1e-9:  # the LSF itself: pdf(x) = pdf(0) / 2 at |x|^beta = ln 2
        return 2.0 * math.log(2.0) ** (1.0 / shape)

    def profile(x):
        return float(_cdf(x + h, shape) - _cdf(x - h, shape))

    half = 0.5 * profile(0.0)
    hi = h + 4.0
    while profile(hi) > half:
        hi *= 2.0
    return 2.0 * brentq(lambda x: profile(x) - half, 0.0, hi, xtol=1e-10)


@dataclass(frozen=True)
class LineSpread:
    """An instrument's line-spread across a groove, as fitted to its calibration scans.

    Attributes
    ----------
    scale_m : float
        Scale ``s`` of the generalised normal LSF, m.
    shape : float
        Its shape ``beta`` (2: Gaussian, 1: Laplace), in :data:`SHAPE_BOUNDS`.
    offset_m : float
        What a wide groove reads beyond its width at half depth, m.
    corrections : tuple of (float, float)
        ``(width_m, residual_m)`` knots of ``c``, sorted by width; empty: none.
    noise_m : float
        Scatter (sd) of one scan's seen width about the curve, m; NaN: unknown
        (then only ``min_width_m`` bounds the resolution).
    min_width_m : float
        The narrowest calibration groove most of whose scans gave a width, m
        (0: none given); the resolution is no finer.
    rms_m : float
        Root mean square of the fit's residuals (seen widths), m; NaN when not fitted.
    n_scans : int
        Calibration scans with a seen width that the fit used (0: not fitted).
    widths_m : tuple of float
        The calibration grooves' widths, m (each scan's), the fit's input.
    seen_m : tuple of float
        Each scan's seen width (half level, angle-corrected), m; NaN where it gave none.

    Examples
    --------
    A Gaussian spot of 1 mm sd (scale sqrt(2) mm) and seen widths that scatter
    by 0.1 mm: wide grooves read true, a 1 mm groove reads 2.5 mm, and a
    reading is inverted back to its groove.

    >>> ls = LineSpread(scale_m=1e-3 * 2 ** 0.5, shape=2.0, offset_m=0.0, noise_m=0.1e-3)
    >>> round(ls.seen_width(10e-3) * 1e3, 2), round(ls.seen_width(1e-3) * 1e3, 2)
    (10.0, 2.5)
    >>> w, reason = ls.groove_width(ls.seen_width(3e-3))
    >>> round(w * 1e3, 3), reason
    (3.0, '')
    >>> round(ls.resolution_m * 1e3, 2)
    1.54
    >>> ls.groove_width(2.5e-3)[1][:18]
    'below resolution: '
    """

    scale_m: float
    shape: float
    offset_m: float = 0.0
    corrections: tuple = ()
    noise_m: float = float("nan")
    min_width_m: float = 0.0
    rms_m: float = float("nan")
    n_scans: int = 0
    widths_m: tuple = ()
    seen_m: tuple = ()

    def __post_init__(self):
        check_positive("scale_m", self.scale_m)
        lo, hi = SHAPE_BOUNDS
        if not (isinstance(self.shape, int | float) and lo <= self.shape <= hi):
            raise ValueError(f"'shape' must be a number in [{lo:g}, {hi:g}], got {self.shape!r}.")
        if not (isinstance(self.offset_m, int | float) and math.isfinite(self.offset_m)):
            raise ValueError(f"'offset_m' must be a finite number, got {self.offset_m!r}.")
        if self.corrections:
            k = np.asarray(self.corrections, float)
            if (
                k.ndim != 2
                or k.shape[1] != 2
                or not np.all(np.isfinite(k))
                or np.any(np.diff(k[:, 0]) <= 0)
            ):
                raise ValueError("'corrections' must be (width_m, residual_m) pairs, finite, "
                                 "sorted by strictly increasing width.")  # fmt: skip

    def lsf(self, x_m) -> np.ndarray:
        """The LSF at ``x_m`` (m from the spot's axis), per metre (integrates to 1)."""
        from scipy.special import gamma

        z = np.abs(np.asarray(x_m, float)) / self.scale_m
        norm = self.shape / (2.0 * self.scale_m * gamma(1.0 / self.shape))
        return norm * np.exp(-(z**self.shape))

    def seen_width(self, width_m, *, corrected: bool = True):
        """The half-level width a groove of ``width_m`` reads, m (scalar or array).

        ``corrected=False``: the optics' model alone (no ``c``).
        """
        w = np.asarray(width_m, float)
        if np.any(~np.isfinite(w)) or np.any(w < 0):
            raise ValueError(f"'width_m' must be finite and >= 0, got {width_m!r}.")
        flat = w.reshape(-1)
        out = np.array([self.scale_m * _fwhm_units(0.5 * v / self.scale_m, self.shape)
                        for v in flat]) + self.offset_m  # fmt: skip
        if corrected and self.corrections:
            knots = np.asarray(self.corrections, float)
            out = out + np.interp(flat, knots[:, 0], knots[:, 1])
        return float(out[0]) if w.ndim == 0 else out.reshape(w.shape)

    def _slope(self, width_m: float) -> float:
        # the optics' smooth curve: the resolution is the spot's, not a knot's
        d = 1e-3 * self.scale_m
        lo = max(width_m - d, 0.0)
        hi = width_m + d
        return (self.seen_width(hi, corrected=False)
                - self.seen_width(lo, corrected=False)) / (hi - lo)  # fmt: skip

    @property
    def resolution_m(self) -> float:
        """The narrowest groove resolved, m (:data:`RESOLUTION_PRECISION`, ``min_width_m``)."""
        from scipy.optimize import brentq

        floor = max(float(self.min_width_m), 0.0)
        if not math.isfinite(self.noise_m) or self.noise_m <= 0:
            return floor

        def spare(w):  # > 0 while one scan's calibrated width scatters too much
            return self.noise_m / max(self._slope(w), 1e-12) - RESOLUTION_PRECISION * w

        lo = max(floor, 1e-3 * self.scale_m)
        if spare(lo) <= 0:
            return lo
        hi = 2.0 * lo
        while spare(hi) > 0:
            hi *= 2.0
        return float(brentq(spare, lo, hi, xtol=1e-9))

    def groove_width(self, seen_m: float) -> tuple[float | None, str]:
        """The groove width that reads ``seen_m``; None and the reason below the resolution.

        Returns
        -------
        width_m : float or None
        reason : str
            Empty, or ``'below resolution: '`` and the figures.
        """
        from scipy.optimize import brentq

        seen = check_positive("seen_m", seen_m)
        res = self.resolution_m
        floor = self.seen_width(res)
        if seen < floor:
            return None, (
                f"below resolution: reads {seen * 1e3:.2f} mm, under the {floor * 1e3:.2f} mm "
                f"that a groove at the resolution ({res * 1e3:.2f} mm) reads"
            )
        hi = max(2.0 * res, seen - self.offset_m + 10.0 * self.scale_m)
        while self.seen_width(hi) < seen:
            hi *= 2.0
        if self.seen_width(res) == seen:
            return res, ""
        return float(brentq(lambda w: self.seen_width(w) - seen, res, hi, xtol=1e-10)), ""

    def table(self):
        """Per calibration width: scans, seen and calibrated widths, resolved share (mm, %).

        Returns
        -------
        pandas.DataFrame
            One row per printed width: ``width mm``, ``scans``, ``seen mm``
            (mean of the scans that gave one), ``model seen mm``
            (:meth:`seen_width`), ``calibrated mm`` (mean over the resolved
            scans), ``calibrated error %`` (its signed relative error),
            ``no width %`` (scans with no seen width or below the resolution).
        """
        import pandas as pd

        w, seen = np.asarray(self.widths_m, float), np.asarray(self.seen_m, float)
        rows = []
        for v in np.unique(w):
            sel = seen[w == v]
            cal = np.array([self.groove_width(x)[0] if np.isfinite(x) else None for x in sel],
                           dtype=float)  # fmt: skip
            good = cal[np.isfinite(cal)]
            rows.append({
                "width mm": 1e3 * v, "scans": len(sel),
                "seen mm": 1e3 * float(np.nanmean(sel)) if np.isfinite(sel).any() else np.nan,
                "model seen mm": 1e3 * self.seen_width(v),
                "calibrated mm": 1e3 * float(good.mean()) if len(good) else np.nan,
                "calibrated error %": 100 * (float(good.mean()) - v) / v if len(good) else np.nan,
                "no width %": 100 * (1 - len(good) / len(sel)),
            })  # fmt: skip
        return pd.DataFrame(rows)

    def as_dict(self) -> dict:
        """The fitted constants and diagnostics (a results file's entry)."""
        return {"scale_m": self.scale_m, "shape": self.shape, "offset_m": self.offset_m,
                "corrections": [list(k) for k in self.corrections], "noise_m": self.noise_m,
                "min_width_m": self.min_width_m,
                "rms_m": self.rms_m, "n_scans": self.n_scans,
                "resolution_m": self.resolution_m,
                "seen_at_resolution_m": self.seen_width(self.resolution_m)}  # fmt: skip


def fit_line_spread(widths_m, seen_m) -> LineSpread:
    """Fit the LSF's scale, shape and offset to calibration scans of known grooves.

    Robust least squares (soft L1, 0.05 mm) on the seen widths fits the
    optics (scale, shape, offset); the median residual at each printed width
    becomes the correction ``c`` (see the module's notes); scans without a
    seen width (NaN) are left out. The seen widths' scatter about the curve
    (``noise_m``: 1.4826 x the median absolute residual) and the narrowest
    width at which most scans gave a seen width (``min_width_m``) set the
    resolution.

    Parameters
    ----------
    widths_m : (N,) array_like of float
        Each calibration scan's groove width, m (> 0).
    seen_m : (N,) array_like of float
        Its seen width (half level, angle-corrected), m; NaN where it gave none.

    Returns
    -------
    LineSpread

    Raises
    ------
    ValueError
        Arrays of different shapes, widths not finite and > 0, seen widths
        <= 0, or fewer than three distinct widths with a seen width.

    Examples
    --------
    >>> truth = LineSpread(scale_m=1.3e-3, shape=1.2, offset_m=0.1e-3)
    >>> w = np.repeat([1e-3, 1.5e-3, 2e-3, 3e-3, 5e-3, 7e-3, 10e-3], 3)
    >>> fit = fit_line_spread(w, truth.seen_width(w))
    >>> round(fit.scale_m * 1e3, 3), round(fit.shape, 3), round(fit.offset_m * 1e3, 3)
    (1.3, 1.2, 0.1)
    """
    from scipy.optimize import least_squares

    w = np.asarray(widths_m, float).reshape(-1)
    seen = np.asarray(seen_m, float).reshape(-1)
    if w.shape != seen.shape:
        raise ValueError(f"'widths_m' and 'seen_m' must have one length, got {w.shape} and "
                         f"{seen.shape}.")  # fmt: skip
    if np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("'widths_m' must be finite and > 0.")
    ok = np.isfinite(seen)
    if np.any(seen[ok] <= 0):
        raise ValueError("'seen_m' must be > 0 (or NaN where a scan gave no width).")
    if len(np.unique(w[ok])) < 3:
        raise ValueError(
            f"need seen widths at three or more groove widths to fit the line-spread, got "
            f"{len(np.unique(w[ok]))} ({ok.sum()} of {len(w)} scans gave a width)."
        )
    wm, sm = 1e3 * w[ok], 1e3 * seen[ok]  # mm: well scaled

    def resid(p):  # the model's seen width minus the scan's, mm
        ls = LineSpread(scale_m=math.exp(p[0]), shape=math.exp(p[1]), offset_m=p[2])
        return ls.seen_width(wm) - sm

    x0 = [math.log(max(0.4 * float(np.min(sm)), 1e-3)), math.log(1.5), 0.0]
    lo = [math.log(1e-3), math.log(SHAPE_BOUNDS[0]), -2.0]
    hi = [math.log(50.0), math.log(SHAPE_BOUNDS[1]), 2.0]
    fit = least_squares(resid, x0, bounds=(lo, hi), loss="soft_l1", f_scale=0.05,
                        x_scale=[0.3, 0.3, 0.1])  # fmt: skip
    r = resid(fit.x)
    measured = [v for v in np.unique(w) if np.mean(ok[w == v]) > 0.5]
    # c: the median residual at each printed width most of whose scans measured, mm -> m;
    # halved until the curve rises everywhere (one width must read one way)
    knots = [(float(v), -1e-3 * float(np.median(r[wm == 1e3 * v]))) for v in measured]
    model = LineSpread(scale_m=1e-3 * math.exp(fit.x[0]), shape=float(math.exp(fit.x[1])),
                       offset_m=1e-3 * float(fit.x[2]))  # fmt: skip
    grid = np.linspace(0.0, 1.5 * float(np.max(w)), 301)
    base = model.seen_width(grid)
    for _ in range(20):
        if not knots:
            break
        k = np.asarray(knots)
        if np.all(np.diff(base + np.interp(grid, k[:, 0], k[:, 1])) > 0):
            break
        knots = [(a, 0.5 * b) for a, b in knots]
    r_c = r + 1e3 * np.interp(wm / 1e3, *np.asarray(knots).T) if knots else r
    return LineSpread(scale_m=model.scale_m, shape=model.shape, offset_m=model.offset_m,
                      corrections=tuple(knots),
                      noise_m=1e-3 * 1.4826 * float(np.median(np.abs(r_c - np.median(r_c)))),
                      min_width_m=float(min(measured)) if measured else 0.0,
                      rms_m=1e-3 * float(np.sqrt(np.mean(r_c**2))),
                      n_scans=int(ok.sum()), widths_m=tuple(float(v) for v in w),
                      seen_m=tuple(float(v) for v in seen))  # fmt: skip
