"""Tactile: from a scan's streams to crack or not, and its geometry.

Signal conditioning, transforms, features, CNN images, models, geometry
(width, length, orientation, branches).

Modules
-------
_fused
    The CNN block's element-wise layers in two passes: ReLU -> batch norm -> dropout -> max pool.
features
    Tactile features: FFT, wavelets, spectrograms, peak statistics, CNN images.
geometry
    Crack characterisation: width, length, orientation, branch count, and their errors.
linespread
    The proximity spot's line-spread: what a groove of known width reads, and its inverse.
images
    The CNN's input images: a CWT scalogram and a spectrogram per channel.
models
    Tactile crack classifiers: Random Forest, CNN and M-CNN (fusion).
recordings
    Grouping and picking recordings (by setup, one example per kind).
selection
    Model selection for the features: which wavelet.
signals
    Tactile signal conditioning: the paper's chain before any feature.
transforms
    Frequency-domain transforms of the conditioned tactile channels.
"""

from __future__ import annotations

from cracklib.tactile import (
    features,
    geometry,
    images,
    linespread,
    models,
    recordings,
    selection,
    signals,
    transforms,
)
from cracklib.tactile.features import (
    PEAK_STATS,
    SENSOR_SUBSETS,
    TIME_STATS,
    feature_table,
    over_resting_level,
    resting_levels,
    rf_features,
    select_sensors,
    sensor_channels,
    time_features,
)
from cracklib.tactile.geometry import (
    RAW_WIDTH_METHODS,
    WIDTH_METHODS,
    PassWidth,
    WidthEstimate,
    calibrate_line_spread,
    calibrate_width,
    characterise_nodes,
    estimate_width,
    orientation_rad,
    polyline_length,
    split_passes,
    width_from_pass,
    width_half_level,
)
from cracklib.tactile.images import cnn_images, cnn_images_many
from cracklib.tactile.linespread import LineSpread, fit_line_spread
from cracklib.tactile.models import (
    BLOCK_FILTERS,
    FUSION_HIDDEN,
    TRAIN_THREADS,
    TrainedNet,
    TrainedRF,
    bit_dropout,
    conv_macs,
    encode_labels,
    fit_cnn,
    fit_rf,
    layer_flops,
    make_rf,
    stack_images,
    table_xy,
    torch_modules,
    train_flops,
)
from cracklib.tactile.recordings import by_setup, pick_examples
from cracklib.tactile.selection import wavelet_list, wavelet_sweep
from cracklib.tactile.signals import ProcessedRecording, butter_sos, preprocess, preprocess_many
from cracklib.tactile.transforms import (
    CONTINUOUS_FAMILIES,
    CONTINUOUS_PARAMETRISED,
    DISCRETE_FAMILIES,
    cwt_magnitude,
    dwt_coefficients,
    fft_magnitude,
    peak_stats,
    spectrogram_image,
)

__all__ = [
    "SENSOR_SUBSETS",
    "PEAK_STATS",
    "TIME_STATS",
    "sensor_channels",
    "feature_table",
    "over_resting_level",
    "resting_levels",
    "select_sensors",
    "rf_features",
    "time_features",
    "WIDTH_METHODS",
    "RAW_WIDTH_METHODS",
    "PassWidth",
    "WidthEstimate",
    "width_from_pass",
    "width_half_level",
    "split_passes",
    "estimate_width",
    "calibrate_width",
    "calibrate_line_spread",
    "LineSpread",
    "fit_line_spread",
    "polyline_length",
    "orientation_rad",
    "characterise_nodes",
    "cnn_images",
    "cnn_images_many",
    "BLOCK_FILTERS",
    "FUSION_HIDDEN",
    "TRAIN_THREADS",
    "encode_labels",
    "table_xy",
    "make_rf",
    "TrainedRF",
    "fit_rf",
    "bit_dropout",
    "torch_modules",
    "conv_macs",
    "layer_flops",
    "train_flops",
    "stack_images",
    "TrainedNet",
    "fit_cnn",
    "by_setup",
    "pick_examples",
    "wavelet_list",
    "wavelet_sweep",
    "ProcessedRecording",
    "butter_sos",
    "preprocess",
    "preprocess_many",
    "DISCRETE_FAMILIES",
    "CONTINUOUS_FAMILIES",
    "CONTINUOUS_PARAMETRISED",
    "peak_stats",
    "fft_magnitude",
    "dwt_coefficients",
    "cwt_magnitude",
    "spectrogram_image",
    "features",
    "geometry",
    "linespread",
    "images",
    "models",
    "recordings",
    "selection",
    "signals",
    "transforms",
    "_fused",
]


#: Submodules imported on first use (numba compiles or loads its kernels there):
#: ``from cracklib.tactile import _fused`` works as usual.
_LAZY = ("_fused",)


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
