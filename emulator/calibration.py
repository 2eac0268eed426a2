"""The width-calibration print, scanned by the Panda as a lab would scan it.

A lab that measures crack widths with the finger's proximity channel first
prints grooves of known widths and scans them with the same finger and
mounting (:func:`cracklib.tactile.calibrate_line_spread` fits the spot's
line-spread to those scans). The print here: the Panda tiles' material and
grooves (PLA, 3 mm deep, 0.2 mm chamfered rims, the print's micro-relief),
one straight groove per cell of a 3 x 3 grid on a 125 mm tile
(:data:`CALIBRATION_WIDTHS_MM`, 30 mm long, along the tile's v axis), so a
30 mm scan across one meets no other.

:func:`calibration_scans` scans each groove across its middle at a few
crossing angles through the Panda (:func:`emulator.acquire.record_scan`,
start -> end -> start, as every online scan). Each recording's metadata gives
what the lab knows and nothing else: the groove's printed width
(``calibration_width_m``) and the scan's angle to the groove's normal
(``crossing_angle_rad``).

Examples
--------
>>> s = calibration_surface(px_per_m=1000)
>>> [round(b.width_m * 1e3, 2) for b in s.cracks][:4], s.size_m
([0.5, 0.75, 1.0, 1.5], (0.125, 0.125))
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from cracklib.check import check_int, check_positive, check_rng

__all__ = [
    "CALIBRATION_ANGLES_DEG",
    "CALIBRATION_FORMAT",
    "CALIBRATION_WIDTHS_MM",
    "calibration_params",
    "calibration_scans",
    "calibration_surface",
]

#: The printed grooves' widths, mm: below the spot (0.5-1 mm) to well beyond it (10 mm).
CALIBRATION_WIDTHS_MM = (0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0)
#: Crossing angles of the calibration scans, degrees off the groove's normal (the online
#: scans cross at up to ~35 degrees: vision's normals and the cracks' curvature).
CALIBRATION_ANGLES_DEG = (0.0, 20.0, 35.0)
#: Length of each groove, m; the tile's size, m; the print's seed (texture and relief).
GROOVE_LENGTH_M = 0.03
TILE_SIZE_M = 0.125
PRINT_SEED = 900
#: Largest offset of a scan's centre from the groove's middle: along the scan, m (a lab's
#: placement), and along the groove, m.
CENTRE_JITTER_M = 1e-3
ALONG_JITTER_M = 5e-3
#: Format of the calibration scans (part of their cache key).
CALIBRATION_FORMAT = "calibration/1"


@lru_cache(maxsize=4)
def calibration_surface(*, px_per_m: float = 4000.0):
    """The calibration print's :class:`~emulator.surfaces.Surface` (deterministic, cached)."""
    from dataclasses import replace

    from emulator.surfaces import CrackBranchGeometry, crack_surface
    from emulator.tiles import DEPTH_M, PRINT_ALBEDO, tile_relief

    check_positive("px_per_m", px_per_m)
    cell = TILE_SIZE_M / 3
    branches = []
    for k, w in enumerate(CALIBRATION_WIDTHS_MM):
        row, col = divmod(k, 3)
        u, v = (col + 0.5) * cell, (row + 0.5) * cell
        pts = np.array([[u, v - GROOVE_LENGTH_M / 2], [u, v + GROOVE_LENGTH_M / 2]])
        branches.append(CrackBranchGeometry(pts, w / 1000.0))
    surface = crack_surface(
        tuple(branches), surface_id="calibration-grooves", depth_m=DEPTH_M,
        tile_size_m=TILE_SIZE_M, px_per_m=float(px_per_m), base_albedo=PRINT_ALBEDO,
        rng=PRINT_SEED,
    )  # fmt: skip
    return replace(surface, relief=tile_relief(PRINT_SEED))


def calibration_params(*, seed: int = 0, n_repeats: int = 3, noise_scale: float = 1.0,
                       physics=None, angles_deg=CALIBRATION_ANGLES_DEG) -> dict:  # fmt: skip
    """What the calibration scans depend on beside the emulator's constants (a key's part)."""
    from emulator.acquire import _physics

    params = {"format": CALIBRATION_FORMAT, "seed": int(seed), "n_repeats": int(n_repeats),
              "widths_mm": list(CALIBRATION_WIDTHS_MM),
              "angles_deg": [float(a) for a in angles_deg],
              "groove_length_m": GROOVE_LENGTH_M, "print_seed": PRINT_SEED}  # fmt: skip
    if noise_scale != 1.0:
        params["noise_scale"] = float(noise_scale)
    physics = _physics(physics)
    if physics:
        params["physics"] = dict(sorted(physics.items()))
    return params


def calibration_scans(*, seed=0, n_repeats: int = 3, noise_scale: float = 1.0, physics=None,
                      angles_deg=CALIBRATION_ANGLES_DEG, px_per_m: float = 4000.0,
                      progress: bool = False) -> list:  # fmt: skip
    """Scan every groove of the calibration print: ``n_repeats`` per width and angle.

    One mounting of the Panda finger for the whole session (a lab calibrates a
    mounting), the tile at the robot's usual place; each scan crosses its
    groove's middle (within :data:`ALONG_JITTER_M` along it and
    :data:`CENTRE_JITTER_M` across) at each of ``angles_deg``, turned to
    either side of the normal at random.

    Parameters
    ----------
    seed : None, int or numpy.random.Generator
        Random source of the mounting, the placements and the sensor noise.
    n_repeats : int
        Scans per width and angle (>= 1).
    noise_scale : float
        Scale of the finger's white noise (as :func:`emulator.acquire.make_dataset`).
    physics : mapping or str, optional
        Overrides of the finger's constants (:func:`emulator.finger.apply_overrides`):
        the calibration sees the instrument those constants make.
    angles_deg : sequence of float
        Crossing angles off the grooves' normals, degrees, each in [0, 60]
        (default :data:`CALIBRATION_ANGLES_DEG`).
    px_per_m : float
        Resolution of the print's maps.
    progress : bool
        Show a progress bar.

    Returns
    -------
    list of Recording
        Labelled ``'crack'`` (every scan crosses a groove); metadata
        ``calibration_width_m``, ``crossing_angle_rad``, ``speed_m_s`` and the
        scan's ends, as a lab's scan log would give them.
    """
    from cracklib.progress import progress_bar as tqdm
    from emulator.acquire import SCAN_HALF_LENGTH_M, _setups, record_scan
    from emulator.finger import FingerSensor
    from emulator.surfaces import TilePose
    from emulator.world import World

    n_repeats = check_int("n_repeats", n_repeats, low=1)
    angles = [float(a) for a in np.atleast_1d(np.asarray(angles_deg, float))]
    if not angles or not all(0.0 <= a <= 60.0 for a in angles):
        raise ValueError(f"'angles_deg' must hold angles in [0, 60] degrees, got {angles_deg!r}.")
    rng = check_rng(seed)
    params, setups = _setups(float(noise_scale), physics)
    surface = calibration_surface(px_per_m=float(px_per_m))
    pose = TilePose(centre_m=(0.5, 0.0), yaw_rad=0.0, top_z_m=surface.thickness_m,
                    size_m=surface.size_m)  # fmt: skip
    sensor = FingerSensor(params, setups["panda"], rng=rng)
    jobs = [(k, a, r) for k in range(len(CALIBRATION_WIDTHS_MM))
            for a in angles for r in range(n_repeats)]  # fmt: skip
    out = []
    with World(surface, tile_pose=pose) as world:
        for k, angle_deg, r in tqdm(jobs, desc="calibration scans", unit="scan",
                                    disable=not progress):  # fmt: skip
            groove = surface.cracks[k]
            a = np.radians(angle_deg) * rng.choice([-1.0, 1.0])
            normal = np.array([np.cos(a), np.sin(a)]) * rng.choice([-1.0, 1.0])
            middle = np.asarray(groove.points_m, float).mean(axis=0)
            centre = (middle + np.array([0.0, rng.uniform(-ALONG_JITTER_M, ALONG_JITTER_M)])
                      + rng.uniform(-CENTRE_JITTER_M, CENTRE_JITTER_M) * normal)  # fmt: skip
            start_uv = centre - SCAN_HALF_LENGTH_M * normal
            end_uv = centre + SCAN_HALF_LENGTH_M * normal
            start, end = pose.tile_to_world(np.vstack([start_uv, end_uv]))
            meta = {"acquisition_id": f"calibration-{CALIBRATION_WIDTHS_MM[k]:g}mm-"
                                      f"{angle_deg:g}deg-{r}",
                    "label": "crack", "tile_id": surface.surface_id,
                    "calibration_width_m": float(groove.width_m),
                    "crossing_angle_rad": float(abs(a))}  # fmt: skip
            rec, _ = record_scan(world, sensor, start_m=start, end_m=end, rng=rng, meta=meta)
            out.append(rec)
    return out
