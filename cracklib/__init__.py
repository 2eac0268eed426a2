"""cracklib: robotic crack exploration with vision and touch.

The thin library behind the notebook suite. Importing it is cheap: heavy
dependencies (OpenCV, PlantCV, torch, matplotlib) load inside the functions
that need them.

Modules
-------
vision
    Crack image -> mask -> pruned skeleton -> :class:`~cracklib.types.CrackGraph`.
segmenter
    The learned front end of ``vision`` (``method="learned"``): network,
    training by source photograph (``python -m cracklib train-segmenter``).
planning
    Crack graph -> scan nodes -> least-cost exploration plan; raster baseline.
recording
    :class:`~cracklib.types.Recording`: one tactile scan and its metadata.
signals
    Resampling, zero-phase low-pass and derivative of the tactile channels.
features
    FFT, DWT, CWT and spectrogram features and CNN images; the wavelet sweep.
models
    Random Forest, CNN and multimodal CNN: training and prediction.
experiments
    The offline experiments: three models x six sensor subsets, within and
    across setups (and on the 2020 rig's real recordings).
detect
    Crack boxes in camera images: a small Faster R-CNN trained from scratch
    on renders; AP50; crops.
online
    The online exploration loop: detection, vision, plan, scans, classification.
geometry
    Width, length, orientation and branch count from the scans; their MRE.
matching
    Measured crack branches matched one to one to the true branches.
evaluate
    Scores (skeleton precision / recall / F1, classification metrics, splits).
plotting
    The figures the notebooks show.
io
    Results files and images: with ``cache`` and the suite runner, the only
    modules that touch files.
cache
    The caches the pipeline wraps around pure functions: feature tables,
    trained models, the detector (key, atomic writes, clear errors).
datasets
    Emulated data sets and online explorations, run by the pipeline on the
    emulator and cached.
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
