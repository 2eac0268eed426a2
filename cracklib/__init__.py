"""cracklib: robotic crack exploration with vision and touch.

The thin library behind the notebook suite. Importing it is cheap: heavy
dependencies (OpenCV, PlantCV, torch, matplotlib) load inside the functions
that need them.

Modules
-------
vision
    Crack image -> mask -> pruned skeleton -> :class:`~cracklib.vision.CrackGraph`.
segmenter
    The learned front end of ``vision`` (``method="learned"``): network,
    training by source photograph (``python -m cracklib train-segmenter``).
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
batch
    Parameter grids over a notebook or the suite: ``python -m cracklib batch``
    (local process pool or a Dask distributed scheduler).
report
    The paper's findings checked against a run's results files (notebook 90).
sensitivity
    Whether the findings the Random Forest rows decide hold over the
    emulator's plausible physics (the sweep ``make sensitivity``).
"""

__version__ = "0.13.0"
