"""Fast, robust crack segmentation for real road photographs.

Cracks in asphalt are long, thin, dark curves on a strongly textured
background whose grains produce plenty of short dark specks. A
segmentation that only looks at pixel intensities (Otsu, Canny) cannot tell
the two apart; what separates them is *length*: a crack stays dark along
its course for tens to hundreds of pixels, a grain does not. The front end
therefore

1. filters the image, at half resolution, with a bank of elongated
   oriented line detectors (second derivative of an anisotropic Gaussian
   across the line, long Gaussian along it) and keeps the best orientation
   per pixel;
2. expresses that response in robust standard scores of the image itself
   (median and MAD), so that every threshold is relative to the texture of
   the image at hand rather than fixed in grey levels;
3. keeps hysteresis regions (low score connected to a high score) that are
   long, thins them to centre lines, cuts off the short spurs the texture
   grows on them and drops short pieces and pieces hugging the image frame;
4. returns the dark pixels (relative to the image's darkness statistics
   and to the cracks' own contrast) in a narrow band around the surviving
   centre lines, connected to them, as the crack mask.

All thresholds are module constants below, each documented; they were set
on 12 CrackForest images (480 x 320), see ``benchmarks/_robust_eval.py``.
The pipeline runs in about 15 ms per 480 x 320 image on one core.
"""

from __future__ import annotations

import math
from functools import lru_cache

import cv2
import numpy as np
from skimage.morphology import skeletonize

from cracklib._ndimage import hysteresis

__all__ = ["ridge_response", "robust_mask"]

#: Work at 1/DOWNSAMPLE resolution for the line filters. Cracks are 1-4 px
#: wide, so a factor 2 keeps them (as weaker, sub-pixel dips) while the
#: filter bank costs a quarter.
DOWNSAMPLE = 2

#: Across-line scale (Gaussian sigma, full-resolution px) of the line
#: detector; matched to cracks a few px wide, wiggle included.
LINE_SIGMA_PX = 2.5

#: Along-line scale (Gaussian sigma, full-resolution px) of the line
#: detector. Averaging ~2 sigma = 24 px along a crack is what lifts it out
#: of the isotropic texture; much longer filters cannot follow its wiggles.
LINE_LENGTH_SIGMA_PX = 12.0

#: Number of filter orientations over [0, pi). Derived, not tuned: the
#: angular spacing pi / n must not exceed the filter's angular resolution
#: LINE_SIGMA_PX / LINE_LENGTH_SIGMA_PX, else cracks between two
#: orientations are missed.
N_ORIENTATIONS = math.ceil(math.pi * LINE_LENGTH_SIGMA_PX / LINE_SIGMA_PX)

#: Hysteresis thresholds on the line response, in robust standard scores
#: (response minus image median, over 1.4826 MAD). Pixels above LOW_Z form
#: candidate regions; a region is kept only if it holds a pixel above HIGH_Z.
LOW_Z = 4.0
HIGH_Z = 10.0

#: Cracks shorter than this are dropped: hysteresis regions whose bounding
#: box diagonal is shorter, and centre-line pieces with fewer pixels. About
#: 1/8 of the 480 x 320 image diagonal and well above the filter length.
MIN_LENGTH_PX = 60

#: Centre-line branches ending free and shorter than this are cut (texture
#: specks next to a crack grow such spurs); about one LINE_LENGTH_SIGMA_PX.
SPUR_PX = 12

#: Line responses within this many px of the image edge are ignored: they
#: see mostly the mirrored padding.
BORDER_PX = 4

#: Centre-line pieces with at least EDGE_FRACTION of their pixels within
#: EDGE_BAND_PX of the image edge are dropped: they are the dark frame /
#: vignetting lines that run along the border of camera images, not cracks.
EDGE_BAND_PX = 10
EDGE_FRACTION = 0.5

#: Half-width (px) of the band around a centre line in which crack pixels
#: are looked for; cracks here are narrower than 2 * 5 + 1 px.
CENTRE_BAND_PX = 5

#: A pixel is dark (crack) where its darkness below the local background
#: exceeds the image median darkness by DARK_Z robust standard deviations.
#: The background is a median over BACKGROUND_PX (full-res px), far wider
#: than a crack. The dark pixels are then closed with a disk of DARK_CLOSE_PX
#: diameter, which bridges the small breaks of a real crack's dark trace (so
#: the mask stays in one piece) without growing past its ends or sides.
DARK_Z = 1.0
BACKGROUND_PX = 31
DARK_CLOSE_PX = 5

#: A crack pixel must also be darker than CONTRAST_FRACTION of the cracks'
#: own contrast (the CONTRAST_PERCENTILE-th percentile of the darkness on the
#: centre lines), an edge criterion in the spirit of "full width at
#: part maximum": a high-contrast line is then segmented to its edges and
#: noise or texture next to it is not, while for faint cracks the DARK_Z
#: criterion dominates.
CONTRAST_FRACTION = 0.3
CONTRAST_PERCENTILE = 90

#: Lower bounds (grey levels) for the robust spread of the line response and
#: of the darkness, so that a blank or noise-free image (spread 0) neither
#: divides by zero nor turns rounding noise into cracks.
RESPONSE_NOISE_FLOOR = 0.3
DARK_NOISE_FLOOR = 1.0

_MAD_TO_SIGMA = 1.4826  # MAD of a normal distribution, in standard deviations
_EIGHT = np.ones((3, 3), np.float32)


def robust_mask(grey: np.ndarray) -> np.ndarray:
    """Segment thin dark cracks in a greyscale road photograph.

    Elongated oriented line filters find long dark ridges; hysteresis on
    robust standard scores of the response, length filtering and spur
    pruning keep the cracks; the dark pixels near their centre lines form
    the mask. See the module docstring for the method and its constants.

    Parameters
    ----------
    grey : ndarray of uint8, shape (M, N)
        Greyscale image, cracks darker than the background. Not modified.

    Returns
    -------
    mask : ndarray of bool, shape (M, N)
        ``True`` on crack pixels. All ``False`` when no crack of at least
        ``MIN_LENGTH_PX`` is found (blank images, images smaller than that).

    Raises
    ------
    TypeError
        If ``grey`` is not a uint8 ndarray.
    ValueError
        If ``grey`` is not two-dimensional or is empty.

    Examples
    --------
    >>> import numpy as np
    >>> grey = np.full((80, 120), 200, np.uint8)
    >>> grey[38:43, 10:110] = 40                # a dark 5-px line
    >>> mask = robust_mask(grey)
    >>> mask.shape, mask.dtype
    ((80, 120), dtype('bool'))
    >>> bool(mask[38:43, 20:100].all())         # the line is covered ...
    True
    >>> int(mask[:30].sum() + mask[50:].sum())  # ... and nothing far from it
    0
    >>> bool(robust_mask(np.full((80, 120), 128, np.uint8)).any())
    False
    """
    if not isinstance(grey, np.ndarray):
        raise TypeError(f"'grey' must be a numpy ndarray, got {type(grey).__name__}.")
    if grey.dtype != np.uint8:
        raise TypeError(f"'grey' must have dtype uint8, got {grey.dtype}.")
    if grey.ndim != 2 or grey.size == 0:
        raise ValueError(f"'grey' must be a non-empty 2D (M, N) image, got shape {grey.shape}.")

    h, w = grey.shape
    empty = np.zeros((h, w), bool)
    if math.hypot(h, w) < MIN_LENGTH_PX or min(h, w) < 2 * DOWNSAMPLE:
        return empty  # no crack of the minimum length fits

    z, small = _response_z(grey)
    region = hysteresis(z, LOW_Z, HIGH_Z, min_length_px=MIN_LENGTH_PX)
    if not region.any():
        return empty
    centre = skeletonize(region).astype(np.uint8)
    centre = _prune_spurs(centre, SPUR_PX)
    centre = _drop_short_and_edge(centre)
    if not centre.any():
        return empty

    band_k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * CENTRE_BAND_PX + 1,) * 2)
    band = cv2.dilate(centre, band_k).astype(bool)
    return _touching(band & region & _dark_pixels(grey, small, centre), centre)


def ridge_response(grey: np.ndarray) -> np.ndarray:
    """Robust standard score of the dark-line filter response (for figures).

    The quantity :func:`robust_mask` thresholds: the best response over
    orientations of the oriented line filters, as (response - median) /
    (1.4826 MAD), zero in a BORDER_PX frame.

    Parameters
    ----------
    grey : ndarray of uint8, shape (M, N)
        Greyscale image, cracks darker than the background.

    Returns
    -------
    z : ndarray of float32, shape (M, N)
        Zeros when the image is too small to hold a crack.

    Examples
    --------
    >>> grey = np.full((80, 120), 200, np.uint8)
    >>> grey[38:43, 10:110] = 40
    >>> z = ridge_response(grey)
    >>> bool(z[40, 60] > HIGH_Z > z[10, 60])
    True
    """
    if not isinstance(grey, np.ndarray) or grey.dtype != np.uint8 or grey.ndim != 2:
        raise TypeError("'grey' must be a 2D uint8 ndarray.")
    h, w = grey.shape
    if math.hypot(h, w) < MIN_LENGTH_PX or min(h, w) < 2 * DOWNSAMPLE:
        return np.zeros((h, w), np.float32)
    return _response_z(grey)[0]


# ---------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------
def _response_z(grey: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Standard score of the line response at full size, and the working image."""
    h, w = grey.shape
    small = cv2.resize(grey, (w // DOWNSAMPLE, h // DOWNSAMPLE), interpolation=cv2.INTER_AREA)
    response = _line_response(small.astype(np.float32))
    response = cv2.resize(response, (w, h), interpolation=cv2.INTER_LINEAR)
    z = _robust_z(response, RESPONSE_NOISE_FLOOR)
    b = BORDER_PX
    z[:b], z[-b:], z[:, :b], z[:, -b:] = 0, 0, 0, 0
    return z, small


def _robust_z(x: np.ndarray, floor: float) -> np.ndarray:
    """Robust standard score ``(x - median) / max(1.4826 MAD, floor)``, float32."""
    med = np.median(x)
    spread = max(_MAD_TO_SIGMA * float(np.median(np.abs(x - med))), floor)
    return ((x - med) / spread).astype(np.float32)


@lru_cache(maxsize=16)
def _line_spectra(shape: tuple[int, int]) -> tuple[np.ndarray, ...]:
    """DFT (OpenCV CCS packing) of the oriented line kernels for ``shape``.

    Kernel: second derivative across the line of an anisotropic Gaussian
    (sigmas LINE_SIGMA_PX across, LINE_LENGTH_SIGMA_PX along, scaled to the
    working resolution), zero mean, positive lobe summing to one, so a dark
    line gives a positive response in grey levels.
    """
    sn = LINE_SIGMA_PX / DOWNSAMPLE
    st = LINE_LENGTH_SIGMA_PX / DOWNSAMPLE
    r = _kernel_radius()
    y, x = np.mgrid[-r : r + 1, -r : r + 1].astype(np.float64)
    spectra = []
    for i in range(N_ORIENTATIONS):
        theta = np.pi * i / N_ORIENTATIONS
        along = x * np.cos(theta) + y * np.sin(theta)
        across = -x * np.sin(theta) + y * np.cos(theta)
        g = np.exp(-0.5 * (along / st) ** 2 - 0.5 * (across / sn) ** 2)
        k = (across**2 / sn**4 - 1.0 / sn**2) * g
        k -= k.mean()
        k /= 0.5 * np.abs(k).sum()
        # place the kernel centre at the origin for circular convolution
        full = np.zeros(shape, np.float32)
        full[: 2 * r + 1, : 2 * r + 1] = k
        spec = cv2.dft(np.roll(full, (-r, -r), axis=(0, 1)))
        spec.flags.writeable = False
        spectra.append(spec)
    return tuple(spectra)


def _kernel_radius() -> int:
    """Half-size of the line kernels at the working resolution (3 sigma)."""
    return math.ceil(3 * LINE_LENGTH_SIGMA_PX / DOWNSAMPLE)


def _line_response(f: np.ndarray) -> np.ndarray:
    """Maximum over orientations of the dark-line filter response of ``f``."""
    h, w = f.shape
    r = _kernel_radius()
    # mirror-pad by the kernel radius so the circular FFT convolution does not
    # wrap around, then round up to sizes the DFT handles fast
    big_h = cv2.getOptimalDFTSize(h + 2 * r)
    big_w = cv2.getOptimalDFTSize(w + 2 * r)
    padded = np.pad(f, ((r, big_h - h - r), (r, big_w - w - r)), mode="symmetric")
    spectrum = cv2.dft(padded)
    best = None
    for kernel_spectrum in _line_spectra((big_h, big_w)):
        resp = cv2.idft(
            cv2.mulSpectrums(spectrum, kernel_spectrum, 0),
            flags=cv2.DFT_REAL_OUTPUT | cv2.DFT_SCALE,
        )
        best = resp if best is None else np.maximum(best, resp, out=best)
    return best[r : r + h, r : r + w]


def _neighbours(skel: np.ndarray) -> np.ndarray:
    """Number of 8-neighbours of each pixel of a 0/1 uint8 skeleton."""
    return cv2.filter2D(skel, -1, _EIGHT, borderType=cv2.BORDER_CONSTANT) - skel


def _prune_spurs(skel: np.ndarray, length: int) -> np.ndarray:
    """Cut free branches shorter than ``length`` px (erode ends, regrow the rest)."""
    pruned = skel.copy()
    for _ in range(length):
        ends = (pruned == 1) & (_neighbours(pruned) <= 1)
        if not ends.any():
            break
        pruned[ends] = 0
    # the surviving branches lost ``length`` px at their free ends: regrow
    # them along the original skeleton from the remaining end points only
    grown = ((pruned == 1) & (_neighbours(pruned) == 1)).astype(np.uint8)
    for _ in range(length):
        grown = cv2.dilate(grown, None) & skel
    return pruned | grown


def _drop_short_and_edge(skel: np.ndarray) -> np.ndarray:
    """Drop pieces under MIN_LENGTH_PX px and pieces lying along the frame."""
    n, labels, stats, _ = cv2.connectedComponentsWithStats(skel, connectivity=8)
    e = EDGE_BAND_PX
    near_edge = np.zeros(skel.shape, bool)
    near_edge[:e], near_edge[-e:], near_edge[:, :e], near_edge[:, -e:] = 1, 1, 1, 1
    size = stats[:, cv2.CC_STAT_AREA]
    on_edge = np.bincount(labels[near_edge & (skel > 0)], minlength=n)
    keep = (size >= MIN_LENGTH_PX) & (on_edge < EDGE_FRACTION * size)
    keep[0] = False
    return keep[labels].astype(np.uint8)


def _touching(mask: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Connected components of ``mask`` that contain a centre-line pixel."""
    n, labels = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)
    keep = np.bincount(labels[(centre > 0) & mask], minlength=n) > 0
    keep[0] = False
    return keep[labels]


def _dark_pixels(grey: np.ndarray, small: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Pixels clearly darker than their local (median) background.

    ``small`` is ``grey`` at working resolution (for a cheap background),
    ``centre`` the 0/1 crack centre lines (for the crack contrast).
    """
    h, w = grey.shape
    k = max(3, (BACKGROUND_PX // DOWNSAMPLE) | 1)
    background = cv2.resize(cv2.medianBlur(small, k), (w, h), interpolation=cv2.INTER_LINEAR)
    darkness = background.astype(np.float32) - grey.astype(np.float32)
    contrast = float(np.percentile(darkness[centre > 0], CONTRAST_PERCENTILE))
    threshold = max(_dark_threshold(darkness), CONTRAST_FRACTION * contrast)
    dark = (darkness > threshold).astype(np.uint8)
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (DARK_CLOSE_PX, DARK_CLOSE_PX))
    return cv2.morphologyEx(dark, cv2.MORPH_CLOSE, disk).astype(bool)


def _dark_threshold(darkness: np.ndarray) -> float:
    """Median + DARK_Z robust standard deviations of the darkness (subsampled)."""
    sample = darkness[::2, ::2]
    med = float(np.median(sample))
    spread = max(_MAD_TO_SIGMA * float(np.median(np.abs(sample - med))), DARK_NOISE_FLOOR)
    return med + DARK_Z * spread
