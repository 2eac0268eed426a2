"""Vision: crack image -> mask -> pruned skeleton -> crack graph.

Three front ends (paper, robust, learned segmenter) and the crack detector (boxes).

Modules
-------
_robust
    Fast, robust crack segmentation for real road photographs.
detector
    Crack boxes in camera images: a small Faster R-CNN trained from scratch on renders.
graph
    Vision stage: crack image -> mask -> pruned skeleton -> skeleton graph.
segmenter
    A small learned crack segmenter, trained from scratch on real photographs.
"""

from __future__ import annotations

from cracklib.vision import detector, graph
from cracklib.vision.detector import (
    ARCHITECTURES,
    PROFILE_SETTINGS,
    CrackDetector,
    DetectorConfig,
    crops,
    evaluate_ap50,
    suppress_nested,
    train_detector,
)
from cracklib.vision.graph import (
    METHODS,
    analyse,
    branch_polyline,
    graph_from_mask,
    mask_growth_px,
    segment,
    segment_stages,
    to_grey,
)

#: Submodules imported on first use (they import heavy libraries or run the
#: pipeline): ``from cracklib.vision import segmenter`` works as usual.
_LAZY = (
    "_robust",
    "segmenter",
)


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "ARCHITECTURES",
    "PROFILE_SETTINGS",
    "DetectorConfig",
    "crops",
    "suppress_nested",
    "CrackDetector",
    "train_detector",
    "evaluate_ap50",
    "METHODS",
    "to_grey",
    "segment_stages",
    "segment",
    "analyse",
    "graph_from_mask",
    "mask_growth_px",
    "branch_polyline",
    "detector",
    "graph",
    "_robust",
    "segmenter",
]
