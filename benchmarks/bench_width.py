"""Width estimators on known widths: the Panda finger across the 2020 rig's grooves.

Run:  .venv/bin/python benchmarks/bench_width.py

For each straight groove of the 2020 rig (``rig-crack-1mm`` ... ``-10mm``,
:func:`emulator.tiles.build_tile`) and each crossing angle (0, 20 and 35
degrees between the scan and the groove's normal), a few seeded scans of the
emulated Panda finger: a new mounting each (gain, offset, yaw), the setup's
white noise (as emulated, then four times it), LED drift and mains pickup,
the scan's centre up to 1 mm off the
groove along the scan (a node placed by vision), 30 mm start -> end -> start
at 5 mm/s through the analytic path of :func:`emulator.acquire.measure_path`
(tip height from :func:`emulator.acquire.scan_height_m`, no PyBullet). Each
scan is measured by :func:`cracklib.tactile.estimate_width` with ``'paper'``
(steepest fall and rise of the P derivative), ``'subsample'`` (the same,
refined between samples), ``'half'`` (the dip's width at half depth, given
the crossing angle) and ``'calibrated'`` (the half-level width read through
the spot's line-spread, :func:`cracklib.tactile.calibrate_line_spread`,
fitted to a calibration session: the Panda across the calibration print's
nine grooves, :func:`emulator.calibration.calibration_scans`, with another
seed and mounting, another tile and another path than the scans it reads).
Printed: the calibration's fit, then per groove and angle the mean signed
relative error and its standard deviation over the scans that gave a width,
and the share of scans that gave none. This checks bias on known widths; it
is not a comparison with the paper's figures. Nothing passes or fails.

What comes out, and why (the emulator's physics, ``emulator/finger.yaml``;
measured 2026-12-22 on AMD EPYC, 2 cores, seed 0, white noise x1):

- P's spot opens with the fibres' aperture (NA 0.5: 1.9 mm radius at the
  2 mm stand-off, Gaussian weights), so the raw half-level width reads the
  groove seen through the spot: +135 % at 1 mm, +55 % at 2 mm, +8 % at 5 mm,
  +2 % from 8 mm (the chamfered rims and P's inverse-square fall-off add
  ~0.1-0.2 mm). ``'half'`` divides out the crossing angle.
- ``'calibrated'`` reads those dips back to the grooves: within 5 % from
  2 mm up at every angle (-1 to -5 %, sd 1-8 %); at 1 mm 50-60 % of the
  scans give a width (-6 to +12 %, sd 16-31 %) and the others say
  ``'below resolution'`` (the fitted resolution: 0.75 mm, where one scan's
  calibrated width scatters by 20 %). The fit: a generalised normal of
  scale 1.21 mm and shape 0.88 (heavier-tailed than a Laplace: the
  footprint widens with the distance), offset +0.17 mm, seen-width scatter
  0.06 mm.
- The paper's steepest-slope rule finds no edges in 90-100 % of the scans
  below 10 mm: the spot spreads each edge over ~2 mm, and its slope peak no
  longer stands 6 robust sd above the derivative's noise (its edge test).
- With four times the white noise the calibrated widths move by about a
  percent; the paper's rule gives no width at all.
- ``'half'`` declines a few 1 mm passes as ``'several dips'``: over a groove
  narrower than the spot the footprint, whose size follows the distance at
  its centre, widens when the centre looks into the groove, and P rises
  between two rims.
"""

from __future__ import annotations

import dataclasses
import time
from collections import Counter

import numpy as np

from cracklib import tactile
from cracklib.tactile.signals import preprocess
from emulator.acquire import DWELL_S, SCAN_HALF_LENGTH_M, measure_path, scan_height_m
from emulator.calibration import calibration_scans
from emulator.finger import FingerSensor, line_trajectory, load_params
from emulator.tiles import build_tile

WIDTHS_MM = (1, 2, 5, 8, 10)
ANGLES_DEG = (0.0, 20.0, 35.0)
METHODS = ("paper", "subsample", "half", "calibrated")
#: White noise of the setup (finger.yaml), times these: as emulated, and a noisy mounting.
NOISE_SCALES = (1.0, 4.0)
#: Largest offset of the scan's centre from the groove, along the scan, m.
CENTRE_OFFSET_M = 1e-3


def groove_scan(surface, params, setup, *, angle_rad, rng):
    """One Panda scan (dwell, start -> end -> start) across a rig groove, tile frame."""
    sensor = FingerSensor(params, setup, rng=rng)
    speed, z = setup.scan_speed_m_s, scan_height_m(sensor)
    normal = np.array([np.cos(angle_rad), np.sin(angle_rad)])
    on_groove = np.array([surface.cracks[0].points_m[0][0], rng.uniform(0.02, 0.04)])
    centre = on_groove + rng.uniform(-CENTRE_OFFSET_M, CENTRE_OFFSET_M) * normal
    start, end = centre - SCAN_HALF_LENGTH_M * normal, centre + SCAN_HALF_LENGTH_M * normal
    t, uv, tip_z = line_trajectory(start, end, speed_m_s=speed, tip_z_m=z, dwell_s=DWELL_S,
                                   return_pass=True)  # fmt: skip
    move = 2 * SCAN_HALF_LENGTH_M / speed
    phase = np.where(t <= DWELL_S, "dwell", np.where(t - DWELL_S <= move, "forward", "backward"))
    meta = {"acquisition_id": surface.surface_id, "scan_start_m": [*start, z],
            "scan_end_m": [*end, z], "speed_m_s": float(speed),
            "crossing_angle_rad": float(angle_rad)}  # fmt: skip
    return measure_path(surface, sensor, t_s=t, tip_uv_m=uv, tip_z_m=tip_z, phase=phase,
                        rng=rng, meta=meta)  # fmt: skip


def table(n_scans: int, seed: int, noise_scale: float) -> None:
    """Print the table of one noise level."""
    params, setups = load_params()
    setup = setups["panda"]
    if noise_scale != 1.0:
        noise = tuple(noise_scale * s for s in setup.noise_sd_counts)
        setup = dataclasses.replace(setup, noise_sd_counts=noise)
    rng = np.random.default_rng(seed)
    print(f"\nPanda finger, {n_scans} scans per cell, seed {seed}, white noise "
          f"x{noise_scale:g} (P: {setup.noise_sd_counts[3]:g} counts sd)")  # fmt: skip
    t0 = time.perf_counter()
    # The lab's calibration: the print's grooves through the Panda, another seed and mounting.
    line_spread = tactile.calibrate_line_spread(
        calibration_scans(seed=seed + 1000, noise_scale=noise_scale)
    )
    c = line_spread.as_dict()
    print(f"calibration ({c['n_scans']} scans of the print, {time.perf_counter() - t0:.0f} s): "
          f"scale {1e3 * c['scale_m']:.2f} mm, shape {c['shape']:.2f}, offset "
          f"{1e3 * c['offset_m']:+.2f} mm, seen-width scatter {1e3 * c['noise_m']:.2f} mm; "
          f"resolution {1e3 * c['resolution_m']:.2f} mm")  # fmt: skip
    print("signed relative error of the width, % (mean +- sd over the scans with a width); "
          "no width, % of scans")  # fmt: skip
    head = f"{'width':>6} {'angle':>6}" + "".join(f" {m[:15]:>15} {'none':>5}" for m in METHODS)
    print(head)
    print("-" * len(head))
    reasons = Counter()
    t0 = time.perf_counter()
    for width_mm in WIDTHS_MM:
        surface = build_tile(f"rig-crack-{width_mm}mm")
        true = surface.cracks[0].width_m
        for angle_deg in ANGLES_DEG:
            errors = {m: [] for m in METHODS}
            for _ in range(n_scans):
                rec = groove_scan(surface, params, setup, angle_rad=np.radians(angle_deg),
                                  rng=rng)  # fmt: skip
                processed = preprocess(rec, channels=("P",))
                for m in METHODS:
                    kw = {"line_spread": line_spread} if m == "calibrated" else {}
                    est = tactile.estimate_width(rec, method=m, processed=processed, **kw)
                    ok = est.width_m is not None
                    errors[m].append((est.width_m - true) / true if ok else np.nan)
                    if m == "calibrated":
                        reasons.update(p.reason.split(":")[0] for p in est.passes if p.reason)
            row = f"{width_mm:>4}mm {angle_deg:>5.0f}d"
            for m in METHODS:
                e = np.array(errors[m])
                good = e[np.isfinite(e)]
                cell = (f"{100 * good.mean():+6.1f} +- {100 * good.std(ddof=1):4.1f}"
                        if len(good) > 1 else f"{'-':>15}")  # fmt: skip
                row += f" {cell:>15} {100 * (1 - len(good) / len(e)):5.0f}"
            print(row)
    seconds = time.perf_counter() - t0
    n = len(WIDTHS_MM) * len(ANGLES_DEG) * n_scans
    print(f"'calibrated', passes without a width: {dict(reasons) or 'none'}")
    print(f"{n} scans in {seconds:.0f} s")


def main(n_scans: int = 10, seed: int = 0, noise_scales=NOISE_SCALES) -> None:
    for scale in noise_scales:
        table(n_scans, seed, scale)


if __name__ == "__main__":
    main()
