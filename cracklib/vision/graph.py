"""Vision stage: crack image -> mask -> pruned skeleton -> skeleton graph.

Two segmentation front ends share one skeleton-and-graph back end:

``method="paper"``
    The paper's chain, step by step: pad with the image's mean colour,
    greyscale, Gaussian 3x3, Otsu + binary threshold, dilate, Canny with
    thresholds from the mean intensity, dilate, external contours with the
    outliers (area below the mean) removed, filled mask, PlantCV skeleton and
    prune, sknw graph. Made for high-contrast 3D-printed tiles.
``method="robust"``
    A ridge front end for real road-crack photographs (illumination
    flattening, multi-scale dark-ridge response, hysteresis, elongated
    components; see :mod:`cracklib.vision._robust`), then the same back end with a
    fast graph-based spur pruning. Constants fitted to one camera.
``method="learned"``
    A small segmentation network trained from scratch on real photographs
    of three data sets (:mod:`cracklib.vision.segmenter`), then the same back end
    as ``"robust"``. The one for photographs of other pavements and
    cameras; ``scale`` tells it the image's scale.

The graph back end (:func:`graph_from_mask`) is public so that a
collaborator's own masks go through the same geometry.

References
----------
Palermo et al., "Robotic surface exploration with vision and tactile sensing
for cracks detection and characterisation", section "Experimental Methods for
Motion Planning" and its figure of processing stages.
"""

from __future__ import annotations

import functools

import numpy as np

from cracklib.check import as_uint8, check_image, check_mask, check_option, check_positive
from cracklib.types import Branch, CrackGraph

__all__ = [
    "Branch",
    "CrackGraph",
    "METHODS",
    "SIMPLIFY_EPSILON_PX",
    "analyse",
    "branch_polyline",
    "graph_from_mask",
    "mask_growth_px",
    "segment",
    "segment_stages",
    "to_grey",
]

METHODS = ("paper", "robust", "learned")

#: Padding added around the image by the paper's method, in pixels.
PAD_PX = 10
#: Canny thresholds are (1 -/+ sigma) x the mean grey level (the usual
#: "automatic Canny" rule; the paper says only "from the mean intensity").
CANNY_SIGMA = 0.33
#: Below this difference (grey levels, 0-255) between the mean grey level of
#: Otsu's two classes the image is taken as blank: Otsu always splits an
#: image in two, even a uniform one with sensor noise.
MIN_CONTRAST = 12.0
#: Default spur length removed from the skeleton, in pixels.
PRUNE_PX = 10


# ---------------------------------------------------------------------------
# Input handling
# ---------------------------------------------------------------------------
def to_grey(image: np.ndarray) -> np.ndarray:
    """Convert an RGB or grey image to an 8-bit greyscale image.

    Parameters
    ----------
    image : (M, N) or (M, N, 3) ndarray
        uint8 (0-255), uint16 (0-65535), other integers (0-255) or float
        (0-1); values outside the dtype's range are refused, not clipped.
        Colour images are RGB.

    Returns
    -------
    grey : (M, N) ndarray of uint8
        A new array; the input is not modified.

    Examples
    --------
    >>> to_grey(np.full((2, 3, 3), 0.5)).tolist()
    [[128, 128, 128], [128, 128, 128]]
    """
    image = check_image("image", image)
    return _to_grey(image)


def _to_grey(image: np.ndarray) -> np.ndarray:
    import cv2

    img = as_uint8(image)
    if img.ndim == 3:
        return cv2.cvtColor(np.ascontiguousarray(img), cv2.COLOR_RGB2GRAY)
    return img.copy()


# ---------------------------------------------------------------------------
# Front ends
# ---------------------------------------------------------------------------
def segment_stages(
    image: np.ndarray, *, method: str = "paper", scale: float = 1.0
) -> dict[str, np.ndarray]:
    """Run a segmentation front end and return every intermediate image.

    Parameters
    ----------
    image : (M, N) or (M, N, 3) ndarray
        Crack image (RGB or grey; uint8 or float in 0-1).
    method : {'paper', 'robust', 'learned'}
        Front end (see the module docstring).
    scale : float
        Only for ``'learned'``: resampling factor before the network, 1 for
        cracks 2-6 px wide (a 480 x 320 road photograph), 0.5 when they are
        twice as wide in pixels, 2 when half as wide (see
        :func:`cracklib.vision.segmenter.predict_proba`).

    Returns
    -------
    stages : dict of str to ndarray
        Ordered stages, ending with ``'mask'`` ((M, N) bool). For ``'paper'``:
        ``padded``, ``grey``, ``blur``, ``binary``, ``dilated``, ``canny``,
        ``canny_dilated``, ``contours``, ``mask``; all but ``mask`` keep the
        padding. For ``'robust'``: ``grey``, ``response``, ``mask``; for
        ``'learned'``: ``grey``, ``probability``, ``mask``.

    Examples
    --------
    >>> img = np.full((40, 60), 200, np.uint8)
    >>> img[18:22, 5:55] = 40
    >>> stages = segment_stages(img)
    >>> list(stages)[-1], stages["mask"].shape, bool(stages["mask"][20, 30])
    ('mask', (40, 60), True)
    """
    image = check_image("image", image)
    check_option("method", method, METHODS)
    return _segment_stages(image, method, _check_scale(scale, method))


def _segment_stages(image: np.ndarray, method: str, scale: float) -> dict[str, np.ndarray]:
    """:func:`segment_stages` on checked arguments."""
    if method == "paper":
        return _paper_stages(image)
    if method == "learned":
        from cracklib.vision import segmenter

        return segmenter._segment(image, scale, None)
    return _robust_stages(image)


def _check_scale(scale, method: str) -> float:
    scale = check_positive("scale", scale)
    if scale != 1.0 and method != "learned":
        raise ValueError(
            f"'scale' is a parameter of method='learned' only, got scale={scale!r} "
            f"with method={method!r}."
        )
    return scale


def segment(image: np.ndarray, *, method: str = "paper", scale: float = 1.0) -> np.ndarray:
    """Segment the crack pixels of an image.

    Parameters
    ----------
    image : (M, N) or (M, N, 3) ndarray
        Crack image (RGB or grey; uint8 or float in 0-1).
    method : {'paper', 'robust', 'learned'}
        Front end (see the module docstring).
    scale : float
        Only for ``'learned'``: resampling factor before the network, 1 for
        cracks 2-6 px wide (a 480 x 320 road photograph), 0.5 when they are
        twice as wide in pixels, 2 when half as wide (see
        :func:`cracklib.vision.segmenter.predict_proba`).

    Returns
    -------
    mask : (M, N) ndarray of bool
        Crack pixels. A blank image gives an all-False mask.

    Examples
    --------
    >>> img = np.full((40, 60), 200, np.uint8)
    >>> img[18:22, 5:55] = 40
    >>> mask = segment(img)
    >>> bool(mask[20, 30]), bool(mask[5, 5])
    (True, False)
    >>> bool(segment(np.full((40, 60), 128, np.uint8)).any())
    False
    """
    return segment_stages(image, method=method, scale=scale)["mask"]


def _paper_stages(image: np.ndarray) -> dict[str, np.ndarray]:
    import cv2

    img = as_uint8(image)
    rgb = img if img.ndim == 3 else np.repeat(img[..., None], 3, axis=2)
    rgb = np.ascontiguousarray(rgb)
    mean_colour = [float(c) for c in rgb.reshape(-1, 3).mean(axis=0)]
    padded = cv2.copyMakeBorder(
        rgb, PAD_PX, PAD_PX, PAD_PX, PAD_PX, cv2.BORDER_CONSTANT, value=mean_colour
    )
    grey = cv2.cvtColor(padded, cv2.COLOR_RGB2GRAY)
    blur = cv2.GaussianBlur(grey, (3, 3), 0)
    thresh, binary = cv2.threshold(blur, 0, 255, cv2.THRESH_BINARY_INV + cv2.THRESH_OTSU)
    kernel = np.ones((3, 3), np.uint8)
    dilated = cv2.dilate(binary, kernel, iterations=1)
    mean = float(blur.mean())
    lower = int(max(0.0, (1.0 - CANNY_SIGMA) * mean))
    upper = int(min(255.0, (1.0 + CANNY_SIGMA) * mean))
    canny = cv2.Canny(dilated, lower, upper)
    canny_dilated = cv2.dilate(canny, kernel, iterations=1)
    contours, _ = cv2.findContours(canny_dilated, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    filled = np.zeros_like(grey)
    drawn = cv2.cvtColor(grey, cv2.COLOR_GRAY2RGB)
    dark, light = blur[blur <= thresh], blur[blur > thresh]
    contrast = float(light.mean() - dark.mean()) if dark.size and light.size else 0.0
    if contours and contrast >= MIN_CONTRAST:
        areas = np.array([cv2.contourArea(c) for c in contours])
        kept = [c for c, a in zip(contours, areas, strict=True) if a >= areas.mean()]
        cv2.drawContours(filled, kept, -1, 255, thickness=cv2.FILLED)
        cv2.drawContours(drawn, kept, -1, (255, 0, 0), 1)
    mask = filled[PAD_PX:-PAD_PX, PAD_PX:-PAD_PX] > 0
    return {
        "padded": padded,
        "grey": grey,
        "blur": blur,
        "binary": binary,
        "dilated": dilated,
        "canny": canny,
        "canny_dilated": canny_dilated,
        "contours": drawn,
        "mask": mask,
    }


def _robust_stages(image: np.ndarray) -> dict[str, np.ndarray]:
    from cracklib.vision._robust import ridge_response, robust_mask

    grey = _to_grey(image)
    return {"grey": grey, "response": ridge_response(grey), "mask": robust_mask(grey)}


# ---------------------------------------------------------------------------
# Back end: skeleton and graph
# ---------------------------------------------------------------------------
def analyse(
    image: np.ndarray, *, method: str = "paper", prune_px: float = PRUNE_PX, scale: float = 1.0
) -> CrackGraph:
    """Turn a crack image into its skeleton graph.

    Parameters
    ----------
    image : (M, N) or (M, N, 3) ndarray
        Crack image or crop (RGB or grey; uint8 or float in 0-1).
    method : {'paper', 'robust', 'learned'}
        Segmentation front end (see the module docstring).
    prune_px : float
        Spurs (branches ending in an end point) this long or shorter are
        pruned from the skeleton, in pixels.
    scale : float
        Only for ``'learned'``: resampling factor before the network, 1 for
        cracks 2-6 px wide (a 480 x 320 road photograph), 0.5 when they are
        twice as wide in pixels, 2 when half as wide (see
        :func:`cracklib.vision.segmenter.predict_proba`).

    Returns
    -------
    CrackGraph
        Mask, pruned skeleton, branches (with length, orientation, midpoint
        and normal), vertices, and the intermediate stages in ``.stages``.
        A blank image gives an empty graph ("no crack found").

    Examples
    --------
    A dark bar 100 px long and 5 px wide:

    >>> img = np.full((60, 120), 210, np.uint8)
    >>> img[28:33, 10:110] = 30
    >>> g = analyse(img, method="robust")
    >>> g.n_branches
    1
    >>> b = g.branches[0]
    >>> round(b.length_px), round(float(np.degrees(b.orientation_rad))), round(b.width_px)
    (101, 0, 6)

    The paper's chain dilates twice before taking the contours, so its mask,
    and the branch, grow by a few pixels at each edge:

    >>> b = analyse(img, method="paper").branches[0]
    >>> round(b.length_px), round(b.width_px)
    (106, 10)
    """
    image = check_image("image", image)
    check_option("method", method, METHODS)
    prune_px = check_positive("prune_px", prune_px, allow_zero=True)
    scale = _check_scale(scale, method)
    stages = _segment_stages(image, method, scale)
    graph = _graph_from_mask(
        stages["mask"],
        prune_px=prune_px,
        pruner="plantcv" if method == "paper" else "graph",
        growth_px=mask_growth_px(method),
    )
    return CrackGraph(
        mask=graph.mask,
        skeleton=graph.skeleton,
        branches=graph.branches,
        nodes_px=graph.nodes_px,
        node_degree=graph.node_degree,
        method=method,
        stages=stages,
    )


@functools.cache
def mask_growth_px(method: str) -> float:
    """How much wider than a crisp dark stroke a front end's mask is, both edges together, px.

    The paper's chain dilates the threshold, then dilates its Canny edges before
    filling the contours: its mask is wider than the stroke by a fixed few
    pixels, which the graph's widths carry and the rule that tells a branch
    from a bulge of its host's rim takes off (see :func:`graph_from_mask`).
    Measured by running the chain on a 6 px dark bar (the widths' own half-pixel
    bias across an axis-aligned stroke included); the other front ends trace a
    stroke's edge (their masks are taken as they are: 0).

    Examples
    --------
    >>> mask_growth_px("paper")
    5.5
    >>> mask_growth_px("robust")
    0.0
    """
    check_option("method", method, METHODS)
    if method != "paper":
        return 0.0
    img = np.full((64, 160), 210, np.uint8)
    img[29:35, 16:144] = 30
    mask = _paper_stages(img)["mask"]
    from cracklib._ndimage import edt

    ridge = edt(mask)[:, 40:120].max(axis=0)  # the centre line, far from the bar's ends
    return float(np.median(2.0 * ridge - 0.5)) - 6.0


def graph_from_mask(
    mask: np.ndarray, *, prune_px: float = PRUNE_PX, end_caps: bool = True
) -> CrackGraph:
    """Skeletonise a crack mask, prune it and build its graph.

    Spurs up to ``prune_px`` long are pruned; then a terminal branch whose lobe
    beyond its host's rim (from the host's centre line to the mask's end, less
    the host's half-width) is shorter than the branch's own width is dropped as
    a bulge of the rim (the outer corner of a sharp bend, a short stub at a
    junction), and its host's two arms become one branch: the rule of the true
    graph (:func:`emulator.truth.truth_graph`). The mask is taken as the
    crack's extent (:func:`analyse` takes the paper front end's widening,
    :func:`mask_growth_px`, off the own widths).

    Parameters
    ----------
    mask : (M, N) ndarray of bool
        Crack pixels (from :func:`segment` or a collaborator's own mask).
    prune_px : float
        Spurs of this length or shorter are removed, in pixels.
    end_caps : bool
        Extend each branch that ends in an end point by the mask's local
        half-width there: a skeleton stops about half a width short of the
        crack's tip, which would bias lengths low.

    Returns
    -------
    CrackGraph
        With ``method='mask'``.

    Examples
    --------
    >>> mask = np.zeros((50, 50), bool)
    >>> mask[24:27, 5:45] = True       # a horizontal bar
    >>> mask[5:25, 24:27] = True       # and a vertical one meeting it: a T
    >>> g = graph_from_mask(mask)
    >>> g.n_branches, len(g.junctions_px), len(g.endpoints_px)
    (3, 1, 3)
    """
    mask = check_mask("mask", mask)
    prune_px = check_positive("prune_px", prune_px, allow_zero=True)
    return _graph_from_mask(mask, prune_px=prune_px, pruner="graph", end_caps=end_caps)


def _graph_from_mask(
    mask: np.ndarray,
    *,
    prune_px: float,
    pruner: str,
    end_caps: bool = True,
    crop: bool = True,
    growth_px: float = 0.0,
) -> CrackGraph:
    from cracklib._ndimage import edt

    mask = np.ascontiguousarray(mask, dtype=bool)
    # Skeleton and distance map on the mask's bounding box (plus a 2-px margin of
    # background), put back in place: both are exact there (thinning is local; the
    # nearest background pixel of a mask pixel is never beyond the margin), and a crack
    # covers a third of a photograph's box or less, so this saves most of their time.
    box = _bounding_box(mask, margin=2) if crop else (slice(None), slice(None))
    skeleton = np.zeros_like(mask)
    if box is not None:
        skeleton[box] = _skeletonize(mask[box])
    graph_prune = prune_px
    if pruner == "plantcv" and prune_px > 0 and skeleton.any():
        skeleton = _prune_plantcv(skeleton, prune_px)
        graph_prune = 0.0
    dist = np.zeros(mask.shape)
    if skeleton.any():
        dist[box] = edt(mask[box])
    nodes, edges = _clean_graph(*_skeleton_graph(skeleton), prune_px=graph_prune)
    nodes_px, degree, branches = _branches(nodes, edges, dist, end_caps=end_caps)
    while bulges := _bulges(branches, degree, dist, growth_px=growth_px):
        drop = {id(e) for k, e in enumerate(_edge_order(nodes, edges)) if k in bulges}
        edges = [e for e in edges if id(e) not in drop]
        nodes, edges = _clean_graph(nodes, edges, prune_px=0.0)
        nodes_px, degree, branches = _branches(nodes, edges, dist, end_caps=end_caps)
    # sknw adds each vertex's centre to its edges, which need not be a skeleton pixel.
    skeleton = _render(nodes, edges, mask.shape) & skeleton
    return CrackGraph(
        mask=mask,
        skeleton=skeleton,
        branches=branches,
        nodes_px=nodes_px,
        node_degree=degree,
        method="mask",
    )


def _bounding_box(mask: np.ndarray, *, margin: int):
    """Slices of the box around the True pixels, ``margin`` wider (clipped), or None."""
    rows = np.flatnonzero(mask.any(axis=1))
    if len(rows) == 0:
        return None
    cols = np.flatnonzero(mask.any(axis=0))
    h, w = mask.shape
    return (slice(max(rows[0] - margin, 0), min(rows[-1] + margin + 1, h)),
            slice(max(cols[0] - margin, 0), min(cols[-1] + margin + 1, w)))  # fmt: skip


def _skeletonize(mask: np.ndarray) -> np.ndarray:
    from skimage.morphology import skeletonize, thin

    skel = skeletonize(mask)
    # Zhang's skeleton can keep 2x2 blocks where strokes cross; thinning
    # removes those it can without changing the topology.
    if _has_2x2(skel):
        skel = thin(skel)
    if _has_2x2(skel):
        skel = _break_2x2(skel)
    return skel


def _break_2x2(skel: np.ndarray) -> np.ndarray:
    """Remove one pixel of each remaining 2x2 block.

    A block left by thinning joins four diagonal strokes (an X crossing); no
    pixel can go without cutting one stroke off, so the pixel whose removal
    leaves the fewest pieces in its neighbourhood goes.
    """
    from scipy import ndimage as ndi

    skel = skel.copy()
    eight = np.ones((3, 3), bool)
    while True:
        blocks = np.argwhere(skel[:-1, :-1] & skel[1:, :-1] & skel[:-1, 1:] & skel[1:, 1:])
        if len(blocks) == 0:
            return skel
        r, c = blocks[0]
        best, best_n = None, None
        for dr, dc in ((0, 0), (0, 1), (1, 0), (1, 1)):
            rr, cc = r + dr, c + dc
            r0, c0 = max(rr - 2, 0), max(cc - 2, 0)
            window = skel[r0 : rr + 3, c0 : cc + 3].copy()
            window[rr - r0, cc - c0] = False
            n = ndi.label(window, structure=eight)[1]
            if best_n is None or n < best_n:
                best, best_n = (rr, cc), n
        skel[best] = False


def _has_2x2(skel: np.ndarray) -> bool:
    s = skel
    return bool(np.any(s[:-1, :-1] & s[1:, :-1] & s[:-1, 1:] & s[1:, 1:]))


def _prune_plantcv(skeleton: np.ndarray, prune_px: float) -> np.ndarray:
    from plantcv import plantcv as pcv

    previous = pcv.params.debug
    pcv.params.debug = None
    try:
        pruned, _, _ = pcv.morphology.prune(
            skel_img=skeleton.astype(np.uint8) * 255, size=int(round(prune_px))
        )
    finally:
        pcv.params.debug = previous
    pruned = pruned > 0
    return _skeletonize(pruned) if _has_2x2(pruned) else pruned


# A graph here is ``nodes``: {id: (pixels (K, 2) int rows/cols, centre (2,) float
# row/col)} and ``edges``: [[u, v, pixels (L, 2) int rows/cols ordered u -> v]].
_MERGE_PX = 3.0  # junctions closer than this along the skeleton are one junction
_MIN_LOOP_PX = 6.0  # closed loops shorter than this are skeleton artefacts


@functools.cache
def _sknw():
    """sknw, its numba-compiled helpers cached on disk (compiled once per environment).

    sknw's ``@jit`` functions compile on their first call in every process
    (~8 s, in each notebook that builds a graph); numba's file cache (what
    ``@jit(cache=True)`` does: next to sknw's source, or ``NUMBA_CACHE_DIR``)
    makes that once per environment. The machine code is the same.
    """
    import sknw
    from numba.core.dispatcher import Dispatcher

    for obj in vars(sknw.sknw).values():
        if isinstance(obj, Dispatcher):
            try:
                obj.enable_caching()
            except RuntimeError:  # no writable cache folder: compile in memory, as before
                pass
    return sknw


def _skeleton_graph(skeleton: np.ndarray):
    sknw = _sknw()

    if not skeleton.any():
        return {}, []
    g = sknw.build_sknw(skeleton.astype(np.uint16), multi=True, iso=False, ring=True, full=True)
    nodes = {n: (np.asarray(g.nodes[n]["pts"]), np.asarray(g.nodes[n]["o"], float)) for n in g}
    edges = []
    for u, v, _k, data in sorted(g.edges(keys=True, data=True), key=lambda t: t[:3]):
        pts = np.asarray(data["pts"]).reshape(-1, 2)
        if len(pts) == 0:
            continue
        # sknw's edge pixels run between the two vertices; orient them u -> v.
        if u != v and _d(pts[0], nodes[v][1]) < _d(pts[0], nodes[u][1]):
            pts = pts[::-1]
        edges.append([u, v, pts])
    return nodes, edges


def _d(a, b) -> float:
    return float(np.hypot(*(np.asarray(a, float) - np.asarray(b, float))))


def _cumulative_arc(pts: np.ndarray) -> np.ndarray:
    """(len(pts),) arc length from the first point to each, px."""
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])


def _half_width(width_px: float) -> float:
    """A branch's half-width for the lengths measured in it (at least a pixel), px."""
    return max(1.0, 0.5 * width_px) if np.isfinite(width_px) else 1.0


def _arc_length(pts: np.ndarray) -> float:
    if len(pts) < 2:
        return 0.0
    return float(np.sum(np.hypot(*np.diff(pts.astype(float), axis=0).T)))


def _degrees(nodes, edges) -> dict:
    deg = dict.fromkeys(nodes, 0)
    for u, v, _ in edges:
        deg[u] += 1
        deg[v] += 1
    return deg


def _clean_graph(nodes, edges, *, prune_px: float):
    """Prune spurs and remove skeleton artefacts until nothing changes.

    In turn: terminal branches no longer than ``prune_px`` are removed (a
    component that is one short stroke goes too: at the pruning scale it is
    noise, as in PlantCV's ``prune``); closed loops shorter than a few pixels
    are dropped; junctions a pixel or two apart are merged; vertices left with
    two branches are spliced through, so a vertex is always an end point
    (degree 1), a junction (degree >= 3) or the anchor of a ring.
    """
    nodes, edges = dict(nodes), [list(e) for e in edges]
    for _ in range(100):
        changed = False
        deg = _degrees(nodes, edges)
        if prune_px > 0:
            keep = [
                e
                for e in edges
                if e[0] == e[1]
                or (deg[e[0]] > 1 and deg[e[1]] > 1)
                or _arc_length(e[2]) > prune_px
            ]
            if len(keep) < len(edges):
                edges, changed = keep, True
        keep = [e for e in edges if e[0] != e[1] or _arc_length(e[2]) >= _MIN_LOOP_PX]
        if len(keep) < len(edges):
            edges, changed = keep, True
        deg = _degrees(nodes, edges)
        for e in edges:
            u, v, pts = e
            if u != v and deg[u] >= 3 and deg[v] >= 3 and _arc_length(pts) <= _MERGE_PX:
                edges = [f for f in edges if f is not e]
                nodes[u] = (np.vstack([nodes[u][0], nodes[v][0]]), (nodes[u][1] + nodes[v][1]) / 2)
                del nodes[v]
                for f in edges:
                    f[0] = u if f[0] == v else f[0]
                    f[1] = u if f[1] == v else f[1]
                changed = True
                break
        deg = _degrees(nodes, edges)
        for n in list(nodes):
            if deg[n] == 0:
                del nodes[n]
                changed = True
            elif deg[n] == 2:
                ends = [e for e in edges if n in (e[0], e[1])]
                if len(ends) != 2:  # the anchor of a ring
                    continue
                e1, e2 = ends
                p1 = e1[2] if e1[1] == n else e1[2][::-1]  # ... -> n
                p2 = e2[2] if e2[0] == n else e2[2][::-1]  # n -> ...
                a = e1[0] if e1[1] == n else e1[1]
                b = e2[1] if e2[0] == n else e2[0]
                edges = [e for e in edges if e is not e1 and e is not e2]
                edges.append([a, b, np.vstack([p1, p2[1:]])])
                del nodes[n]
                changed = True
                break
        if not changed:
            break
    return nodes, edges


def _render(nodes, edges, shape) -> np.ndarray:
    skel = np.zeros(shape, bool)
    for u, v, pts in edges:
        skel[pts[:, 0], pts[:, 1]] = True
        for n in (u, v):
            skel[nodes[n][0][:, 0], nodes[n][0][:, 1]] = True
    return skel


#: Douglas-Peucker tolerance of a branch's polyline (:func:`branch_polyline`), pixels: one
#: pixel takes out the 8-connected staircase of the skeleton chain (which reads a diagonal
#: up to 8 % long) and keeps a bend whose sagitta exceeds a pixel.
SIMPLIFY_EPSILON_PX = 1.0


def branch_polyline(branch: Branch) -> np.ndarray:
    """The simplified polyline of a branch: what its length is measured over.

    The skeleton chain (``branch.points_px``) steps between 8-connected pixels,
    so its polyline length reads every diagonal stretch long (up to 8 % at 22.5
    degrees, on average ~5 % over the directions); Douglas-Peucker with
    :data:`SIMPLIFY_EPSILON_PX` keeps the shape within a pixel and drops the
    staircase. ``branch.length_px`` is this polyline's length; map its points
    through a camera to measure the branch in metres.

    Parameters
    ----------
    branch : Branch
        A branch of :func:`analyse` or :func:`graph_from_mask`.

    Returns
    -------
    (K, 2) ndarray of float
        Vertices (x, y) in pixels, ordered as ``branch.points_px``, ends kept.

    Examples
    --------
    A straight stroke 30 degrees off the rows: the skeleton chain is a
    staircase; the simplified polyline is its chord.

    >>> import cv2
    >>> mask = np.zeros((80, 160), np.uint8)
    >>> _ = cv2.line(mask, (20, 20), (140, 89), 1, thickness=5)
    >>> b = graph_from_mask(mask.astype(bool)).branches[0]
    >>> chain = float(np.sum(np.hypot(*np.diff(b.points_px, axis=0).T)))
    >>> poly = branch_polyline(b)
    >>> simplified = float(np.sum(np.hypot(*np.diff(poly, axis=0).T)))
    >>> round(simplified, 6) == round(b.length_px, 6), chain > 1.04 * simplified
    (True, True)
    """
    if not isinstance(branch, Branch):
        raise TypeError(f"'branch' must be a Branch, got {type(branch).__name__}.")
    poly = _simplify(np.asarray(branch.points_px, float), SIMPLIFY_EPSILON_PX)
    return np.vstack([poly, poly]) if len(poly) == 1 else poly


def _simplify(points: np.ndarray, epsilon_px: float = SIMPLIFY_EPSILON_PX) -> np.ndarray:
    import cv2

    if len(points) <= 2:
        return points
    if _d(points[0], points[-1]) < 2.0:
        # A closed curve: Douglas-Peucker needs a chord, so split it in two.
        k = int(np.argmax(np.hypot(*(points - points[0]).T)))
        if 0 < k < len(points) - 1:
            a, b = _simplify(points[: k + 1], epsilon_px), _simplify(points[k:], epsilon_px)
            return np.vstack([a, b[1:]])
    approx = cv2.approxPolyDP(points.astype(np.float32).reshape(-1, 1, 2), epsilon_px, False)
    return approx.reshape(-1, 2).astype(float)


def _point_at(poly: np.ndarray, cum: np.ndarray, s: float) -> np.ndarray:
    # min/max on scalars: what np.clip gives, without its per-call overhead
    s = min(max(float(s), 0.0), float(cum[-1]))
    i = min(max(int(np.searchsorted(cum, s, side="right")) - 1, 0), len(poly) - 2)
    seg = cum[i + 1] - cum[i]
    t = 0.0 if seg <= 0 else (s - cum[i]) / seg
    return poly[i] + t * (poly[i + 1] - poly[i])


def _branches(nodes, edges, dist: np.ndarray, *, end_caps: bool):
    if not nodes:
        return np.zeros((0, 2)), np.zeros(0, dtype=int), ()
    order = sorted(nodes)
    index = {n: i for i, n in enumerate(order)}
    nodes_px = np.array([nodes[n][1][::-1] for n in order], float).reshape(-1, 2)
    deg = _degrees(nodes, edges)
    degree = np.array([deg[n] for n in order], dtype=int)
    branches, raw = [], []
    for u, v, pts_rc in _edge_order(nodes, edges):
        pts = pts_rc[:, ::-1].astype(float)
        widths = _widths(dist, (pts_rc[:, 0], pts_rc[:, 1]))
        width = float(np.median(widths)) if len(widths) else float("nan")
        raw.append((pts, index[u], index[v], width))
    moved = _refine_junctions(raw, degree, nodes_px)
    for chain, iu, iv, width in raw:
        if end_caps and iu != iv:
            chain = _add_end_caps(chain, dist, cap_start=degree[iu] == 1, cap_end=degree[iv] == 1)
        if iu != iv and (iu in moved or iv in moved):
            # A junction end is not an end point, so its cap (none) is unchanged. The scan
            # point stays the skeleton chain's midpoint: the refined junction end would
            # pull a short arm's midpoint towards the junction, where a scan across it
            # crosses the other arms' grooves too.
            r, pts = _half_width(width), chain
            if iu in moved:
                pts = np.vstack([moved[iu], _beyond(pts, 2 * r)])
            if iv in moved:
                pts = np.vstack([_beyond(pts[::-1], 2 * r)[::-1], moved[iv]])
            branches.append(_make_branch(pts, iu, iv, width, scan_points=chain))
        else:
            branches.append(_make_branch(chain, iu, iv, width))
    for i, x in moved.items():
        nodes_px[i] = x
    return nodes_px, degree, tuple(branches)


def _widths(dist: np.ndarray, rows_cols) -> np.ndarray:
    """The mask's width at pixels ``(rows, cols)`` of its centre line, from its distance map.

    The distance to the nearest background pixel centre is w/2 + 1/2 across
    an axis-aligned stroke of w pixels and about w/2 across an oblique one:
    2 d - 1/2 is within half a pixel of the width either way.
    """
    return 2.0 * dist[rows_cols] - 0.5


def _pixels(points: np.ndarray, shape) -> tuple[np.ndarray, np.ndarray]:
    """The ``(rows, cols)`` of the pixels nearest (x, y) points, clipped to ``shape``."""
    rc = np.clip(np.round(points[:, ::-1]).astype(int), 0, np.array(shape[:2]) - 1)
    return rc[:, 0], rc[:, 1]


def _centre_line(points: np.ndarray, r: float):
    """``(centre, axis)`` of a chain's stretch from 2 to 6 half-widths ``r`` along it, or None.

    The principal axis of that stretch: an arm's centre line near a junction,
    beyond the junction's disc (fewer than three points there: None).
    """
    arc = _cumulative_arc(points)
    seg = points[(arc >= 2 * r) & (arc <= 6 * r)]
    if len(seg) < 3:
        return None
    centre = seg.mean(axis=0)
    return centre, np.linalg.svd(seg - centre, full_matrices=False)[2][0]


def _edge_order(nodes, edges) -> list:
    """The edges in the order of :func:`_branches`' branches (by end vertices, then size)."""
    index = {n: i for i, n in enumerate(sorted(nodes))}
    return sorted(edges, key=lambda e: (index[e[0]], index[e[1]], len(e[2])))


def _bulges(branches, degree, dist: np.ndarray, *, growth_px: float) -> set:
    """The indices of the terminal branches that are bulges of their host's rim.

    One per junction, the one shortest of its own width (the others at that
    junction are judged again once it is gone and its host's arms are one).

    The vision's side of the true graph's rule (:func:`emulator.truth.truth_graph`
    drops such a spur, and so does a crack's definition of a branch): a terminal
    branch whose lobe beyond the widest other arm's rim (its length from the
    junction to its tip, minus that arm's half-width) is shorter than its own
    width is the rim's bulge, such as the outer corner of a sharp bend where a
    crack widens, not a branch. The length runs from the host's centre line
    to the mask's end (:func:`_reach`). The front end's widening of the mask
    (``growth_px``, both edges together) cancels from the lobe (the end moves
    out by half of it, the rim too) and is taken off the own width, which is
    measured beyond the host's rim (inside it the distance map reads the host).
    """
    at: dict = {}  # vertex -> the branches that end there
    for j, o in enumerate(branches):
        for node in {o.start_node, o.end_node}:
            at.setdefault(node, []).append(j)
    worst: dict = {}  # junction -> (margin, branch index)
    for k, b in enumerate(branches):
        if b.start_node == b.end_node:
            continue
        for root, tip, pts in (
            (b.start_node, b.end_node, b.points_px),
            (b.end_node, b.start_node, b.points_px[::-1]),
        ):
            if degree[tip] != 1 or degree[root] < 3:
                continue
            arms = [branches[j] for j in at[root] if j != k]
            if not arms:
                continue
            widest = max(arms, key=lambda o: o.width_px)
            host = widest.width_px
            host_pts = widest.points_px if widest.start_node == root else widest.points_px[::-1]
            # Its own width over its chain beyond the host's rim, tip left out (a
            # capped tip lies on the mask's edge); over the whole chain if that
            # stretch is under three points.
            outside = pts[:-1][_cumulative_arc(pts)[:-1] > host / 2.0]
            width = b.width_px
            if len(outside) >= 3:
                width = float(np.median(_widths(dist, _pixels(outside, dist.shape))))
            width -= growth_px
            margin = (_reach(pts, dist, host_pts, host) - host / 2.0) - width
            if margin < min(0.0, worst.get(root, (0.0,))[0]):
                worst[root] = (margin, k)
    return {k for _, k in worst.values()}


def _reach(pts: np.ndarray, dist: np.ndarray, host_pts: np.ndarray, host_width: float) -> float:
    """How far the mask reaches along a terminal branch from its host's centre line, px.

    ``pts`` run from the junction to the tip, ``host_pts`` from the junction along
    the widest other arm. The skeleton stops about the mask's half-width short
    of a free end (a short branch has no end cap, :func:`_add_end_caps`), and
    thinning puts a T's junction into its stem, off the host's centre line,
    where the host's arms are in line and the junction cannot be refined: the
    reach is the chain's length, plus the mask's half-width at its tip, plus
    the junction's offset from the host's centre line (fitted over 2 to 6 of
    its half-widths from the junction, :func:`_centre_line`) along the branch.
    """
    reach = _arc_length(pts) + max(float(dist[_pixels(pts[-1:], dist.shape)][0]) - 0.5, 0.0)
    line = _centre_line(host_pts, _half_width(host_width))
    if line is None:
        return reach
    centre, axis = line
    start = centre + axis * ((pts[0] - centre) @ axis)
    chord = pts[-1] - start
    if np.hypot(*chord) == 0:
        return reach
    return reach + float((pts[0] - start) @ chord) / float(np.hypot(*chord))


def _beyond(pts: np.ndarray, arc_px: float) -> np.ndarray:
    """The points of a chain from ``arc_px`` along it on (the last one kept in any case)."""
    keep = pts[_cumulative_arc(pts) >= arc_px]
    return keep if len(keep) else pts[-1:]


#: A junction is moved to where its arms' centre lines meet only when those lines cross at
#: more than about 16 degrees (the condition number of the least-squares system).
_JUNCTION_MAX_COND = 50.0


def _refine_junctions(raw, degree, nodes_px) -> dict:
    """Where each junction's arms' centre lines meet, for the junctions where that is defined.

    The skeleton's junction of wide strokes is the medial axis's: the centre of the
    largest disc touching three walls, which lies off the point where the strokes'
    centre lines meet, by up to about half their width (into the narrowest arm,
    or along the widest). Each arm's centre line is fitted (principal axis) over
    its stretch from 2 to 6 of its half-widths from the junction, beyond the
    junction's disc; the point nearest all those lines (least squares) is the
    junction. Kept only with two or more lines that cross clearly, and within
    three arm widths of the skeleton's junction.

    Returns
    -------
    dict
        Node index -> (2,) position, px.
    """
    lines: dict = {}
    for pts, iu, iv, width in raw:
        if iu == iv or len(pts) < 3:
            continue
        r = _half_width(width)
        for node, q in ((iu, pts), (iv, pts[::-1])):
            if degree[node] < 3:
                continue
            line = _centre_line(q, r)
            if line is not None:
                lines.setdefault(node, []).append((*line, width))
    moved = {}
    for node, found in lines.items():
        if len(found) < 2:
            continue
        a, b = np.zeros((2, 2)), np.zeros(2)
        for centre, axis, _ in found:
            proj = np.eye(2) - np.outer(axis, axis)
            a += proj
            b += proj @ centre
        if np.linalg.cond(a) > _JUNCTION_MAX_COND:
            continue
        x = np.linalg.solve(a, b)
        if np.hypot(*(x - nodes_px[node])) <= 3.0 * max(w for _, _, w in found):
            moved[node] = x
    return moved


def _add_end_caps(pts: np.ndarray, dist: np.ndarray, *, cap_start: bool, cap_end: bool):
    """Extend the branch at its free ends to where the mask ends.

    The skeleton stops about a half-width short of the crack's tip and its
    last half-width bends towards a corner of the tip, so the tip's direction
    is fitted on the stretch just before it and the bent stretch is replaced
    by a straight run along that direction to the mask's edge.
    """

    def cap(p: np.ndarray) -> np.ndarray:
        tip = p[0]
        r = float(dist[int(round(tip[1])), int(round(tip[0]))])
        if r <= 0.5 or len(p) < 3:
            return p
        arc = _cumulative_arc(p)
        if arc[-1] < 6 * r:
            return p
        cut = int(np.searchsorted(arc, 2 * r))
        far = int(np.searchsorted(arc, 6 * r))
        seg = p[cut : far + 1]
        direction = seg[0] - seg[-1]
        centred = seg - seg.mean(axis=0)
        axis = np.linalg.svd(centred, full_matrices=False)[2][0]
        axis = axis if axis @ direction >= 0 else -axis
        # Project the cut point onto the fitted line, then march to the mask's edge
        # (the last pixel centre inside, plus half a pixel to its edge).
        base = seg.mean(axis=0) + axis * ((p[cut] - seg.mean(axis=0)) @ axis)
        steps = np.arange(0.0, arc[cut] + 3 * r + 2, 0.25)
        ray = base + steps[:, None] * axis
        ij = np.round(ray).astype(int)
        ok = (
            (ij[:, 0] >= 0)
            & (ij[:, 1] >= 0)
            & (ij[:, 0] < dist.shape[1])
            & (ij[:, 1] < dist.shape[0])
        )
        ok[ok] = dist[ij[ok, 1], ij[ok, 0]] > 0
        n_in = int(np.argmin(ok)) if not ok.all() else len(ok)
        if n_in == 0:
            return p
        new_tip = base + (steps[n_in - 1] + 0.5) * axis
        return np.vstack([new_tip, p[cut:]])

    if cap_start:
        pts = cap(pts)
    if cap_end:
        pts = cap(pts[::-1])[::-1]
    return pts


def _polyline(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The simplified polyline of a chain (at least two vertices) and its cumulative arc."""
    poly = _simplify(points)
    if len(poly) == 1:
        poly = np.vstack([poly, poly])
    return poly, _cumulative_arc(poly)


def _chord(points: np.ndarray) -> np.ndarray:
    """End to end; a closed ring (ends within a pixel): its principal axis."""
    chord = points[-1] - points[0]
    if np.hypot(*chord) < 1.0:
        centred = points - points.mean(axis=0)
        _, _, vt = np.linalg.svd(centred, full_matrices=False)
        chord = vt[0]
    return chord


def _midpoint_normal(points, poly, cum) -> tuple[np.ndarray, np.ndarray]:
    """The point half-way along a polyline of ``points`` (:func:`_polyline`), its unit normal."""
    length = float(cum[-1])
    mid = _point_at(poly, cum, length / 2.0)
    h = float(np.clip(0.1 * length, 2.0, 10.0))
    tangent = _point_at(poly, cum, length / 2.0 + h) - _point_at(poly, cum, length / 2.0 - h)
    if np.hypot(*tangent) == 0:
        chord = _chord(points)
        tangent = chord if np.hypot(*chord) > 0 else np.array([1.0, 0.0])
    tangent = tangent / np.hypot(*tangent)
    return mid, np.array([-tangent[1], tangent[0]])


def _make_branch(points, start, end, width_px, *, scan_points=None) -> Branch:
    """A branch along ``points``; its midpoint and normal (the scan) from ``scan_points``."""
    poly, cum = _polyline(points)
    length = float(cum[-1])
    if scan_points is None:
        mid, normal = _midpoint_normal(points, poly, cum)
    else:
        mid, normal = _midpoint_normal(scan_points, *_polyline(scan_points))
    chord = _chord(points)
    orientation = float(np.mod(np.arctan2(chord[1], chord[0]), np.pi))
    if abs(orientation - np.pi) <= 1e-8 + 1e-5 * np.pi:  # np.isclose's test, as a scalar
        orientation = 0.0
    return Branch(
        points_px=points,
        length_px=length,
        orientation_rad=orientation,
        midpoint_px=mid,
        normal=normal,
        start_node=start,
        end_node=end,
        width_px=width_px,
    )
