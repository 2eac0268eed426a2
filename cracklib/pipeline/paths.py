"""Every path of the project, computed from the package's own location.

No other module builds project paths by hand.

Examples
--------
>>> from cracklib.pipeline import paths
>>> paths.NOTEBOOKS.name, paths.REPORTS.name
('notebooks', 'reports')
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = ROOT / "notebooks"
DATA = ROOT / "data"
SAMPLES = DATA / "samples"
RAW = DATA / "raw"
PROCESSED = DATA / "processed"
REPORTS = ROOT / "reports"
REAL_CRACKS = SAMPLES / "real_cracks"
#: The segmenter's cross-validation folds 1-3 (``make segmenter-folds``: ``fold-1.pt`` ..
#: ``fold-3.pt``; fold 0 is the shipped weights), scored by ``evaluate.score_folds``.
SEGMENTER_FOLDS = PROCESSED / "segmenter-folds"
#: The DeepCrack / CRACK500 training crops (``DeepCrack/``, ``Crack500/``, each
#: with ``image/`` and ``mask/``). Not in the repository (their licences
#: restrict redistribution): ``$CRACKLIB_REAL_CRACKS_TRAIN``, else
#: ``shared/real_cracks_train`` beside the project.
REAL_CRACKS_TRAIN = Path(
    os.environ.get("CRACKLIB_REAL_CRACKS_TRAIN", ROOT.parent / "shared" / "real_cracks_train")
)

__all__ = [
    "ROOT", "NOTEBOOKS", "DATA", "SAMPLES", "RAW", "PROCESSED", "REPORTS", "REAL_CRACKS",
    "REAL_CRACKS_TRAIN", "relative",
]  # fmt: skip


def relative(path) -> str:
    """``path`` relative to the project root when inside it (as a results file stores it).

    A results file holds no machine's folder layout, so that two checkouts give
    the same file.

    >>> relative(PROCESSED / "datasets"), relative("/elsewhere/x")
    ('data/processed/datasets', '/elsewhere/x')
    """
    path = Path(path)
    try:
        return path.resolve().relative_to(ROOT).as_posix()
    except ValueError:
        return str(path)
