"""cracklib: robotic crack exploration with vision and touch.

The thin library behind the notebook suite. Importing it is cheap: heavy
dependencies (OpenCV, PlantCV, torch, matplotlib) load inside the functions
that need them.

Modules
-------
vision
    Crack image -> mask -> pruned skeleton -> :class:`~cracklib.vision.CrackGraph`.
planning
    Crack graph -> scan nodes -> least-cost exploration plan; raster baseline.
recording
    :class:`~cracklib.recording.Recording`: one tactile scan and its metadata.
evaluate
    Scores (skeleton precision / recall / F1, ...).
io
    Results files and images: the only module (with the suite runner) that
    touches files.
paths
    Every project path, computed from the package's location.
suite
    The papermill runner behind ``python -m cracklib suite``.
"""

__version__ = "0.1.0"
