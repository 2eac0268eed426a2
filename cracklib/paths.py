"""Every path of the project, computed from the package's own location.

No other module builds project paths by hand.

Examples
--------
>>> from cracklib import paths
>>> paths.NOTEBOOKS.name, paths.REPORTS.name
('notebooks', 'reports')
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = ROOT / "notebooks"
DATA = ROOT / "data"
SAMPLES = DATA / "samples"
RAW = DATA / "raw"
PROCESSED = DATA / "processed"
REPORTS = ROOT / "reports"
REAL_CRACKS = SAMPLES / "real_cracks"

__all__ = ["ROOT", "NOTEBOOKS", "DATA", "SAMPLES", "RAW", "PROCESSED", "REPORTS", "REAL_CRACKS"]
