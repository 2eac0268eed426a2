"""The tile sets of both setups, built from ``data/samples/tiles.yaml``.

``panda``: the paper's 13 tiles (9 cracks: 3 simple, 3 Y, 3 complex; 3 bumpy;
1 flat) plus the painted and occluded variants of the online experiments.
``rig2020``: the authors' earlier surfaces (no crack, straight cracks 1, 2,
5, 8 and 10 mm wide, a bump, a wavy pattern of 1 mm amplitude and 5 mm
period).

Examples
--------
>>> tile_ids("rig2020")[:3]
['rig-flat', 'rig-crack-1mm', 'rig-crack-2mm']
>>> s = build_tile("rig-crack-5mm", px_per_m=1000)
>>> s.kind, s.size_m, round(s.cracks[0].width_m, 4)
('crack', (0.06, 0.06), 0.005)
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from emulator.surfaces import (
    CrackBranchGeometry,
    Surface,
    crack_surface,
    procedural_crack,
)

__all__ = [
    "SETUPS",
    "TILE_OVERRIDES",
    "build_tile",
    "split_tile_overrides",
    "tile_definition",
    "tile_ids",
    "tile_relief",
]

SETUPS = ("panda", "rig2020")
#: Default map resolution: 0.25 mm per pixel (a fifth of the thinnest crack).
PX_PER_M = 4000.0
#: Groove depth of every crack tile, m (the 5 mm print keeps a 2 mm floor).
DEPTH_M = 0.003
#: Reflectance of the white print.
PRINT_ALBEDO = 0.85
#: The Panda's bumpy tiles: 8-15 Gaussian domes of these heights and widths (sigma), m.
BUMPY_HEIGHT_M = (0.3e-3, 0.8e-3)
BUMPY_SIGMA_M = (3e-3, 8e-3)


#: The tiles' definitions (both setups), beside the other committed samples.
TILES_FILE = Path(__file__).resolve().parents[1] / "data" / "samples" / "tiles.yaml"


@lru_cache(maxsize=1)
def _definitions() -> dict:
    import yaml

    with open(TILES_FILE, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def tile_ids(setup: str | None = None) -> list[str]:
    """Tile identifiers of one setup (or of both, in file order)."""
    from cracklib.check import check_option

    defs = _definitions()
    setups = SETUPS if setup is None else (check_option("setup", setup, SETUPS),)
    return [t["id"] for s in setups for t in defs[s]["tiles"]]


def tile_definition(tile_id: str) -> dict:
    """The YAML entry of a tile, with its ``setup`` and ``size_mm``."""
    for setup in SETUPS:
        block = _definitions()[setup]
        for t in block["tiles"]:
            if t["id"] == tile_id:
                return {**t, "setup": setup, "size_mm": block["size_mm"]}
    raise ValueError(
        f"Invalid value for the 'tile_id' parameter. Allowed values are "
        f"{', '.join(map(repr, tile_ids()))}, but got {tile_id!r} instead."
    )


#: Physics-override keys of the tiles (:func:`split_tile_overrides`): the Panda's bumpy
#: domes are an assumption (the paper gives no geometry), so the sensitivity sweep moves them.
TILE_OVERRIDES = ("tiles.bumpy_height_scale", "tiles.bumpy_sigma_scale", "tiles.relief_scale")


def split_tile_overrides(overrides: dict) -> tuple[dict, dict]:
    """``overrides`` -> (the tiles' ``{'bumpy_height_scale': ..}``, the finger's rest).

    Raises
    ------
    ValueError
        A ``tiles.`` key that is not one of :data:`TILE_OVERRIDES`, or a scale <= 0.
    """
    tiles, rest = {}, {}
    for key, value in dict(overrides).items():
        if not key.startswith("tiles."):
            rest[key] = value
            continue
        if key not in TILE_OVERRIDES:
            raise ValueError(f"'overrides': unknown key {key!r}; the tiles' keys are "
                             f"{', '.join(map(repr, TILE_OVERRIDES))}.")  # fmt: skip
        low_ok = value >= 0 if key == "tiles.relief_scale" else value > 0
        if not (isinstance(value, float | int) and low_ok):
            bound = ">= 0" if key == "tiles.relief_scale" else "> 0"
            raise ValueError(f"'overrides': {key!r} must be a number {bound}, got {value!r}.")
        tiles[key.partition(".")[2]] = float(value)
    return tiles, rest


def build_tile(tile_id: str, *, px_per_m: float = PX_PER_M, bumpy_height_scale: float = 1.0,
               bumpy_sigma_scale: float = 1.0, relief_scale: float = 1.0) -> Surface:  # fmt: skip
    """Build a tile's :class:`~emulator.surfaces.Surface` from its definition.

    Deterministic: the definition's seed fixes the shape and the texture.
    Results are cached (surfaces are immutable).

    Parameters
    ----------
    tile_id : str
        One of :func:`tile_ids`.
    px_per_m : float
        Resolution of the maps.
    bumpy_height_scale, bumpy_sigma_scale : float
        Multiply the bumpy tiles' dome heights and widths
        (:data:`BUMPY_HEIGHT_M`, :data:`BUMPY_SIGMA_M`; the same domes, placed by
        the same seed): their slope scales as height / width. Other tiles ignore them.
    relief_scale : float
        Multiplies the print's micro-relief (:func:`tile_relief`; 0: a smooth print).
    """
    return _build(tile_id, float(px_per_m), float(bumpy_height_scale), float(bumpy_sigma_scale),
                  float(relief_scale))  # fmt: skip


def tile_relief(seed, scale: float = 1.0):
    """The print's micro-relief of one tile (:mod:`emulator.relief`, constants ``print:``).

    Its own random stream (the tile's seed and a fixed tag), so the relief
    changes nothing else the seed draws; ``scale`` multiplies its height.
    """
    from emulator.relief import print_params, print_relief

    c = print_params()
    return print_relief(rms_m=scale * c["relief_rms_m"], length_m=c["relief_length_m"],
                        smoothness=c["relief_smoothness"], cutoff_m=c["relief_cutoff_m"],
                        n_modes=c["relief_modes"],
                        rng=np.random.default_rng([int(seed), 0x7E11EF]))  # fmt: skip


@lru_cache(maxsize=32)
def _build(tile_id: str, px_per_m: float, height_scale: float = 1.0, sigma_scale: float = 1.0,
           relief_scale: float = 1.0) -> Surface:  # fmt: skip
    from dataclasses import replace

    return replace(_build_maps(tile_id, px_per_m, height_scale, sigma_scale),
                   relief=tile_relief(tile_definition(tile_id)["seed"], relief_scale))  # fmt: skip


def _build_maps(tile_id: str, px_per_m: float, height_scale: float = 1.0,
                sigma_scale: float = 1.0) -> Surface:  # fmt: skip
    d = tile_definition(tile_id)
    size = tuple(v / 1000.0 for v in d["size_mm"])
    rng = np.random.default_rng(d["seed"])
    kind = d["kind"]
    surface_id = f"{d['setup']}-{tile_id}"
    base_albedo = float(d.get("albedo", PRINT_ALBEDO))
    if d["setup"] == "rig2020" and kind == "crack":
        # A straight groove along v, across the sliding direction (u).
        u0 = size[0] / 2
        branch = CrackBranchGeometry(np.array([[u0, 0.0], [u0, size[1]]]), d["width_mm"] / 1000.0)
        return crack_surface(
            (branch,), surface_id=surface_id, depth_m=DEPTH_M, tile_size_m=size,
            px_per_m=px_per_m, base_albedo=base_albedo, rng=rng,
        )  # fmt: skip
    if kind in ("crack", "painted", "occluded_screws", "occluded_textile"):
        branches = procedural_crack(d["shape"], rng=rng, tile_size_m=size[0])
        return crack_surface(
            branches, surface_id=surface_id, kind=kind, depth_m=DEPTH_M, tile_size_m=size,
            px_per_m=px_per_m, base_albedo=base_albedo, rng=rng,
        )  # fmt: skip
    shape = (int(round(size[1] * px_per_m)), int(round(size[0] * px_per_m)))
    rows, cols = np.mgrid[0 : shape[0], 0 : shape[1]].astype(float)
    u, v = (cols + 0.5) / px_per_m, (rows + 0.5) / px_per_m
    height = np.zeros(shape)
    if kind == "bumpy":
        # Smooth printed bumps: 8-15 Gaussian domes, 0.3-0.8 mm high, sigma 3-8 mm.
        for _ in range(int(rng.integers(8, 16))):
            c = rng.uniform(0.1, 0.9, 2) * np.array(size)
            a, sig = rng.uniform(*BUMPY_HEIGHT_M), rng.uniform(*BUMPY_SIGMA_M)
            a, sig = a * height_scale, sig * sigma_scale
            height += a * np.exp(-((u - c[0]) ** 2 + (v - c[1]) ** 2) / (2 * sig**2))
    elif kind == "bump":
        sig = d["width_mm"] / 1000.0 / 2.355  # width as full width at half maximum
        height = (
            d["height_mm"] / 1000.0 * np.exp(-((u - size[0] / 2) ** 2) / (2 * sig**2))
        )  # a ridge across the sliding direction
    elif kind == "wavy":
        height = d["amplitude_mm"] / 1000.0 * np.sin(2 * np.pi * u / (d["period_mm"] / 1000.0))
    elif kind != "flat":
        raise ValueError(f"tiles.yaml: tile {tile_id!r} has unknown kind {kind!r}")
    texture = rng.normal(0.0, 1.0, shape)
    from scipy.ndimage import gaussian_filter

    texture = gaussian_filter(texture, 1.5)
    albedo = np.clip(base_albedo + 0.01 * texture / (texture.std() + 1e-12), 0.0, 1.0)
    return Surface(
        surface_id=surface_id,
        kind=kind,
        height_m=height,
        albedo=albedo,
        px_per_m=px_per_m,
        cover_m=np.zeros(shape),
    )
