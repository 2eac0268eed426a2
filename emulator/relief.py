"""The print's micro-relief: what the fingertip rides on between the designed features.

A 0.2 mm-layer FDM print is not flat at the scale of tens of micrometres: the
top layer's extrusion lines, their seams and the nozzle's irregular flow leave
a relief the tip rides over. The authors' 2020 recordings show it (notebook
30, ``benchmarks/bench_rig2020.py``): on the flat print, P carries a red
fluctuation (~5-8 dB an octave from 2 to 50 Hz, 18 dB above the emulator's
white floor at 5-20 Hz) that is **locked to the position along the slide**
(slides over the same track correlate at 0.6 in the 5-20 Hz band; the D
channels, whose force the weight-only contact keeps constant, do not), so it
is a property of the surface under the tip, not of the electronics.

:class:`PrintRelief` is that relief as a stationary, isotropic Gaussian random
field, a sum of random plane waves (Shinozuka's spectral method) so it is
defined at any point of the tile without a map (its wavelengths, down to
~0.1 mm, are finer than the maps' 0.25 mm pixels) and the same surface gives
the same relief to every pass. Its spectrum is a Matern spectrum with a
Gaussian roll-off: ``S(k) ~ (1 + (k l)^2)^-(nu + 1) exp(-(k a)^2)`` (2D),
whose cut along any line falls as ``k^-(2 nu + 1)`` (the red slope) until
the tip's contact averages the finest wavelengths out (``a``). A line cut at
speed ``v`` gives a temporal spectrum at ``f = v k / 2 pi``: the same print
scanned faster moves the same power to proportionally higher frequencies.

The constants live in ``data/samples/tiles.yaml`` (``print:``), each with the
measurement it comes from; :func:`print_relief` builds one surface's relief.

Examples
--------
>>> relief = print_relief(rms_m=10e-6, length_m=1e-3, smoothness=0.4, cutoff_m=25e-6,
...                       n_modes=256, rng=0)
>>> uv = np.column_stack([np.linspace(0, 0.02, 2000), np.full(2000, 0.01)])
>>> h = relief.height_at(uv)
>>> h.shape, bool(5e-6 < h.std() < 20e-6)
((2000,), True)
>>> bool(np.allclose(relief.height_at(uv), h))  # the same relief at the same points
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PrintRelief", "print_relief", "line_spectrum", "print_params"]

#: Rows of (points x modes) evaluated at once (bounds the memory of a long path).
_CHUNK = 4096


@dataclass(frozen=True, eq=False)
class PrintRelief:
    """A random relief ``h(u, v) = sum_j a_j cos(k_j . (u, v) + phi_j)``, m.

    Attributes
    ----------
    wavevectors : (N, 2) ndarray of float
        The modes' wave vectors, rad/m.
    phases : (N,) ndarray of float
        Their phases, rad.
    amplitudes_m : (N,) ndarray of float
        Their amplitudes, m (``sum a_j^2 / 2`` is the relief's variance).
    """

    wavevectors: np.ndarray
    phases: np.ndarray
    amplitudes_m: np.ndarray

    @property
    def rms_m(self) -> float:
        """The relief's root-mean-square height, m."""
        return float(np.sqrt(0.5 * np.sum(self.amplitudes_m**2)))

    def _eval(self, uv_m, fn):
        uv = np.asarray(uv_m, float)
        flat = uv.reshape(-1, 2)
        out = np.empty(len(flat))
        for i in range(0, len(flat), _CHUNK):
            out[i : i + _CHUNK] = fn(flat[i : i + _CHUNK] @ self.wavevectors.T + self.phases)
        return out.reshape(uv.shape[:-1])

    def height_at(self, uv_m) -> np.ndarray:
        """Relief height (m) at tile points ``uv_m`` (..., 2), m."""
        return self._eval(uv_m, lambda a: np.cos(a) @ self.amplitudes_m)


def _radial_density(k, length_m, smoothness, cutoff_m):
    """The 2D spectrum times ``2 pi k``: the variance density over ``|k|`` (unnormalised)."""
    return k * (1 + (k * length_m) ** 2) ** (-(smoothness + 1.0)) * np.exp(-((k * cutoff_m) ** 2))


def print_relief(*, rms_m: float, length_m: float, smoothness: float, cutoff_m: float,
                 n_modes: int = 512, rng=None) -> PrintRelief:  # fmt: skip
    """One print's relief, drawn from its spectrum.

    The modes' wavenumbers are stratified in log ``|k|`` from ``0.01 / l`` to
    ``4 / a`` (one per stratum, jittered), each carrying its stratum's share of
    the variance, so every octave of the spectrum holds modes; their
    directions and phases are uniform (an isotropic relief).

    Parameters
    ----------
    rms_m : float
        Root-mean-square height, m (0: a perfectly smooth print).
    length_m : float
        Matern correlation length ``l``, m: below ``1 / l`` the spectrum is flat.
    smoothness : float
        Matern smoothness ``nu`` (> 0): a line cut's spectrum falls as
        ``k^-(2 nu + 1)`` above ``1 / l``.
    cutoff_m : float
        Gaussian roll-off ``a``, m: the tip's contact averages wavelengths
        shorter than ~``2 pi a`` out.
    n_modes : int
        Plane waves of the sum (more: a smoother spectrum, slower).
    rng : None, int or numpy.random.Generator
        Random source: the same seed, the same relief.

    Returns
    -------
    PrintRelief
    """
    from cracklib.check import check_int, check_positive, check_rng

    rms_m = check_positive("rms_m", rms_m, allow_zero=True)
    length_m = check_positive("length_m", length_m)
    smoothness = check_positive("smoothness", smoothness)
    cutoff_m = check_positive("cutoff_m", cutoff_m)
    n_modes = check_int("n_modes", n_modes, low=1)
    rng = check_rng(rng)
    edges = np.geomspace(0.01 / length_m, 4.0 / cutoff_m, n_modes + 1)
    k = edges[:-1] * (edges[1:] / edges[:-1]) ** rng.uniform(0.0, 1.0, n_modes)
    fine = np.geomspace(edges[0], edges[-1], 16 * n_modes + 1)
    dens = _radial_density(fine, length_m, smoothness, cutoff_m)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(fine))])
    share = np.diff(np.interp(edges, fine, cum)) / cum[-1]
    theta = rng.uniform(0.0, 2 * np.pi, n_modes)
    phases = rng.uniform(0.0, 2 * np.pi, n_modes)
    wv = np.column_stack([k * np.cos(theta), k * np.sin(theta)])
    amps = rms_m * np.sqrt(2.0 * share)
    for arr in (wv, phases, amps):
        arr.flags.writeable = False
    return PrintRelief(wv, phases, amps)


def line_spectrum(k_rad_m, *, length_m: float, smoothness: float, cutoff_m: float,
                  rms_m: float = 1.0) -> np.ndarray:  # fmt: skip
    """The one-sided spectrum (m^2 per rad/m) of the relief along a straight line.

    The 2D spectrum's projection on a line, computed numerically, normalised
    so that its integral over ``k >= 0`` is ``rms_m ** 2``. The expected
    spectrum that :func:`print_relief`'s draws scatter around.
    """
    k = np.asarray(k_rad_m, float)
    # Cut of an isotropic 2D spectrum: S1(k1) = integral of S2(sqrt(k1^2 + k2^2)) dk2.
    k2 = np.concatenate([[0.0], np.geomspace(1e-3 / length_m, 8.0 / cutoff_m, 3000)])

    def s2(q):
        return (1 + (q * length_m) ** 2) ** (-(smoothness + 1.0)) * np.exp(-((q * cutoff_m) ** 2))

    q = np.hypot(k[..., None], k2)
    vals = s2(q)
    s1 = np.sum(0.5 * (vals[..., 1:] + vals[..., :-1]) * np.diff(k2), axis=-1)
    kk = np.geomspace(1e-4 / length_m, 8.0 / cutoff_m, 3000)
    qq = np.hypot(kk[:, None], k2)
    vv = s2(qq)
    norm_line = np.sum(0.5 * (vv[:, 1:] + vv[:, :-1]) * np.diff(k2), axis=-1)
    total = np.sum(0.5 * (norm_line[1:] + norm_line[:-1]) * np.diff(kk))
    return rms_m**2 * s1 / total


def print_params() -> dict:
    """The print's relief constants (``print:`` in ``data/samples/tiles.yaml``), SI."""
    from emulator.tiles import _definitions

    block = dict(_definitions().get("print", {}))
    keys = ("relief_rms_m", "relief_length_m", "relief_smoothness", "relief_cutoff_m",
            "relief_modes")  # fmt: skip
    missing = [k for k in keys if k not in block]
    if missing:
        raise ValueError(f"tiles.yaml: the 'print' block lacks {', '.join(missing)}.")
    return {k: float(block[k]) if k != "relief_modes" else int(block[k]) for k in keys}
