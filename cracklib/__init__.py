"""cracklib: robotic crack exploration with vision and touch.

The thin library behind the notebook suite, in layers (README, "Architecture";
``tests/test_layers.py`` holds the arrows to them). Importing it is cheap:
heavy dependencies (OpenCV, PlantCV, torch, matplotlib, PyBullet) load inside
the functions that need them.

Packages and modules
--------------------
vision
    Crack image -> mask -> pruned skeleton -> :class:`~cracklib.types.CrackGraph`
    (``graph``; front ends ``paper``, ``robust`` (``_robust``), ``learned``
    (``segmenter``)); crack boxes in camera images (``detector``: a small
    Faster R-CNN trained from scratch on renders, crops, nested boxes).
planning
    Crack graph -> scan nodes (``nodes``) -> least-cost order (``route``) ->
    exploration plan in world coordinates (``exploration``); the robot's time
    model (``timing``); the raster baseline (``raster``).
tactile
    Signal conditioning (``signals``), FFT / DWT / CWT / spectrograms
    (``transforms``), the Random Forest's feature tables (``features``), the
    CNNs' images (``images``), the wavelet sweep (``selection``), Random Forest,
    CNN and M-CNN (``models``), width / length / orientation / branch count
    from the scans (``geometry``), grouping recordings (``recordings``).
metrics
    Scores: classification (scikit-learn), skeleton precision / recall / F1,
    detection AP, the geometry's MRE, branch matching.
types
    :class:`~cracklib.types.Recording`, :class:`~cracklib.types.CrackGraph`,
    :class:`~cracklib.types.Branch`.
check
    The validators every layer (and the emulator) uses: a bad argument gets an
    error naming it.
progress
    Progress bars (off under ``$CRACKLIB_PROGRESS=0``).
plotting
    The figures the notebooks show.
pipeline
    The only layer that touches files: ``paths``, ``io`` (results files,
    recordings, images, tables, models), ``cache``, ``datasets`` (emulated data
    sets and explorations, cached), ``training`` (the segmenter's folders),
    ``experiments``, ``online`` (the exploration loop), ``evaluate``,
    ``suite``, ``batch``, ``report``, ``sensitivity``, ``cli``
    (``python -m cracklib``).
"""

__version__ = "0.31.0"
