"""The fibre-optic finger: a synthetic tactile stream from the geometry under the tip.

The finger (rigid distal and proximal phalanges around a soft intermediate
phalanx) carries four intensity-modulated fibre pairs: D1, D2, D3 look across
the soft phalanx at a reflector and read its deformation; P at the tip looks
down at the surface. :class:`FingerSensor` turns a commanded fingertip
trajectory over a :class:`~emulator.surfaces.Surface` into the four 10-bit ADC
streams, from physics only (``shared/FINGER.md``):

1. *Contact geometry.* The rounded tip (a sphere of radius R) rests where the
   sphere first touches the height map: ``c(p) = max_r h(p + r) - (R -
   sqrt(R^2 - |r|^2))`` over the disc ``|r| <= R`` (a grey dilation by a
   spherical element, evaluated only at the map nodes the trajectory visits and
   interpolated bilinearly). A groove of width w lets it sink at most
   ``R - sqrt(R^2 - (w/2)^2)``, so narrow cracks are faint. A textile cover
   (``cover_m > 0``) is a membrane under tension over the groove, sunk by the
   tip's load (:func:`textile_sink`): deeper under more load and over a wider
   gap, never below the floor.
2. *Forces.* Pressed contact (the Panda): normal force = axial stiffness x
   interpenetration of the commanded tip height below ``c``. Weight contact
   (the 2020 rig): a constant load while the tip follows ``c``. The contact
   normal tilts with the slope of ``c`` (a horizontal push ``-N grad c``).
   Friction is an elastic-stick / Coulomb-slip law: the robot loads the tip
   through the finger's tangential stiffness up to ``mu_k R`` while sliding,
   ``mu_s R`` while stuck; the tip sticks after touch-down, when the robot
   stops, and where the contact slope changes abruptly along the motion (an
   edge), and breaks away at once (stick-slip). The tangential force drives
   the distal phalanx's bending mode (a damped oscillator).
3. *Channels.* Gap of pair i: ``d_i = d0 - delta - r theta cos(phi - phi_i)``
   with ``delta = F_axial / k_axial`` and ``r theta cos(...)`` linear in the
   finger-frame tangential force. Each mounting draws every pair's rest gap
   ``d0`` and P's stand-off (its operating points on the curve below). P's
   distance is the stand-off plus the height of the tip above the surface
   under its spot, a spot that opens with the fibres' numerical aperture
   (:func:`proximity_spot_radius`); P also scales with the albedo there, so
   paint moves P but not D, and takes the lab's ambient light as an offset.
   Intensity follows the fibre-pair curve
   ``2 x^n / (1 + x^2n)``, ``x = d / d_peak`` (zero at contact, 1 at the peak,
   ``~ d^-n`` beyond), times the mounting's coupling gain, with LED drift,
   offset, mains pickup, white noise, quantisation and clipping to the ADC.

The sensor reads only the surface's maps (``height_m``, ``albedo``,
``cover_m``) and ``px_per_m``; never its kind, identifier or ground truth.
All constants live in ``emulator/finger.yaml`` (:func:`load_params`).

Frames: the tile frame (u, v) in metres (see :mod:`emulator.surfaces`); the
finger's y axis lies along the scan (``heading_rad``, measured from +u towards
+v) and its x axis is y turned by -90 degrees in the (u, v) plane; fibre-pair
angles are measured from x towards y.

References
----------
Palermo et al., "Robotic surface exploration with vision and tactile sensing
for cracks detection and characterisation", section "Proposed system" (the
sensor) and "Tactile Detecting Cracks with Frequency Domain Features" (400 Hz
acquisition; the 2020 data set recorded under the sensor's own weight).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "CHANNELS",
    "CONTACT_MODES",
    "FingerParams",
    "FingerSensor",
    "SetupParams",
    "apply_overrides",
    "fibre_intensity",
    "line_trajectory",
    "load_params",
    "parse_overrides",
    "proximity_spot_radius",
    "textile_sink",
]

#: Names of the ADC streams, in order.
CHANNELS = ("D1", "D2", "D3", "P")
#: How a setup holds the finger on the surface.
CONTACT_MODES = ("pressed", "weight")

_ROW_CHUNK = 2048  # map nodes dilated at once (bounds the gather's memory)
#: Flicker of the ambient light on P, as a share of its level (lamps at twice mains).
AMBIENT_FLICKER = 0.1
#: Samples over which the drive's speed decides whether it stands still.
_STILL_SAMPLES = 5
#: Smallest rest gap of a D pair or stand-off of P a mounting can give, m (the
#: fibre ends stay in their holders).
MIN_GAP_M = 0.2e-3


# ---------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------
def _check_fields(obj, *, positive=(), non_negative=(), tuples=()):
    from cracklib.check import check_positive

    for name in positive:
        check_positive(name, getattr(obj, name))
    for name in non_negative:
        check_positive(name, getattr(obj, name), allow_zero=True)
    for name, length in tuples:
        value = tuple(float(x) for x in getattr(obj, name))
        if len(value) != length or not all(math.isfinite(x) for x in value):
            raise ValueError(
                f"{name!r} must hold {length} finite numbers, got {getattr(obj, name)!r}."
            )
        object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class FingerParams:
    """Physical constants of the finger itself (the same on every setup).

    Every field carries its unit in its name; ``emulator/finger.yaml`` gives a
    one-line justification of each value.

    Attributes
    ----------
    tip_radius_m : float
        Radius of the rounded (hemispherical) tip, m.
    max_contact_angle_deg : float
        Steepest tilt of the contact normal that is transmitted, degrees
        (caps the wedge term of the friction law).
    axial_stiffness_n_per_m : float
        Axial stiffness of the soft phalanx, N/m.
    bending_stiffness_nm_per_rad : float
        Bending stiffness of the soft phalanx, N m/rad.
    lever_arm_m : float
        Distance from the tip's contact to the soft phalanx's middle, m.
    distal_mass_kg : float
        Mass of the distal phalanx (with the fibre ends), kg.
    bending_damping_ratio : float
        Damping ratio of the bending mode, dimensionless.
    friction_kinetic, friction_static : float
        Coulomb friction coefficients, dimensionless (static >= kinetic).
    stick_patch_m : float
        Travel over which a change of contact slope counts as an edge, m.
    stick_slope_min, stick_slope_full : float
        Slope change (dimensionless) over the patch that makes the tip stick,
        and that gives the full static excess.
    moving_speed_min_m_s : float
        Speed below which the tip counts as still, m/s.
    fibre_angles_deg : (3,) tuple of float
        Angular positions of D1, D2, D3 around the axis, degrees from finger x.
    fibre_radius_m : float
        Radius at which the D pairs sit, m.
    rest_gap_m : float
        Fibre-to-reflector gap of the unloaded phalanx, m.
    curve_peak_m : float
        Distance of the intensity curve's peak, m.
    curve_tail_exponent : float
        Exponent n of the back slope ``~ d^-n``, dimensionless.
    proximity_standoff_m : float
        Height of the P fibre ends above the tip's lowest point, m.
    proximity_spot_radius_m : float
        Radius of P's sensing spot on the surface at zero distance (the
        fibres' cores), m.
    proximity_numerical_aperture : float
        Numerical aperture of P's fibres, dimensionless (0-1): the spot's
        radius grows with the distance d to the surface as
        ``proximity_spot_radius_m + d tan(asin(NA))``, so a groove narrower
        than the spot gives a partial, blurred dip. 0: a fixed spot.
    proximity_specular_gain : float
        Specular (gloss) share of P's return, relative to the diffuse one at
        the same distance, dimensionless; 0 disables it. A glossy print sends
        the emitter's light into the receiving fibre when its surface is tilted
        by ``proximity_specular_tilt_deg`` (the angle that steers the mirror
        image of the emitter onto the receiver), so P brightens on slopes and
        not on a level face.
    proximity_specular_tilt_deg : float
        Surface tilt of the specular peak, degrees.
    proximity_specular_width_deg : float
        Angular width (sd) of the specular lobe, degrees (fibre aperture and
        print roughness).
    textile_tension_n_per_m : float
        Tension of a textile cover stretched over the surface, N per metre of
        cloth. Over a groove the cloth is a membrane loaded by the tip: it
        sinks by ``F s (w - s) / (T b w)`` at distance s from a rim of a gap w
        wide (load F over a length b of one tip radius along the groove),
        never below the groove's floor; more load or a wider gap, more sink.
    textile_smoothing_m : float
        Bending length of the textile: how far from a rim it reaches its full
        sink, m.
    textile_stiffness_n_per_m : float
        Compressive stiffness of a 1 mm textile cover under the tip, N/m
        (scales as 1 / thickness), in series with the phalanx.
    adc_max_counts : int
        Full scale of the ADC, counts (10 bit: 1023).
    sample_rate_hz : float
        Nominal sample rate, Hz.
    jitter_sd_s : float
        Standard deviation of the sample-time jitter, s.
    led_drift_tau_s : float
        Correlation time of the LEDs' drift, s.
    """

    tip_radius_m: float
    max_contact_angle_deg: float
    axial_stiffness_n_per_m: float
    bending_stiffness_nm_per_rad: float
    lever_arm_m: float
    distal_mass_kg: float
    bending_damping_ratio: float
    friction_kinetic: float
    friction_static: float
    stick_patch_m: float
    stick_slope_min: float
    stick_slope_full: float
    moving_speed_min_m_s: float
    fibre_angles_deg: tuple
    fibre_radius_m: float
    rest_gap_m: float
    curve_peak_m: float
    curve_tail_exponent: float
    proximity_standoff_m: float
    proximity_spot_radius_m: float
    proximity_numerical_aperture: float
    proximity_specular_gain: float
    proximity_specular_tilt_deg: float
    proximity_specular_width_deg: float
    textile_tension_n_per_m: float
    textile_smoothing_m: float
    textile_stiffness_n_per_m: float
    adc_max_counts: int
    sample_rate_hz: float
    jitter_sd_s: float
    led_drift_tau_s: float

    def __post_init__(self):
        _check_fields(
            self,
            positive=(
                "tip_radius_m", "max_contact_angle_deg", "axial_stiffness_n_per_m",
                "bending_stiffness_nm_per_rad", "lever_arm_m", "distal_mass_kg",
                "bending_damping_ratio", "stick_patch_m", "stick_slope_min",
                "stick_slope_full", "moving_speed_min_m_s", "fibre_radius_m", "rest_gap_m",
                "curve_peak_m", "curve_tail_exponent", "proximity_standoff_m",
                "proximity_spot_radius_m", "proximity_specular_width_deg", "textile_smoothing_m",
                "textile_stiffness_n_per_m", "textile_tension_n_per_m",
                "adc_max_counts",
                "sample_rate_hz", "led_drift_tau_s",
            ),
            non_negative=(
                "friction_kinetic", "friction_static", "jitter_sd_s",
                "proximity_specular_gain", "proximity_specular_tilt_deg",
                "proximity_numerical_aperture",
            ),
            tuples=(("fibre_angles_deg", 3),),
        )  # fmt: skip
        if self.friction_static < self.friction_kinetic:
            raise ValueError(
                "'friction_static' must be >= 'friction_kinetic', got "
                f"{self.friction_static} < {self.friction_kinetic}."
            )
        if not self.max_contact_angle_deg < 90:
            raise ValueError(
                f"'max_contact_angle_deg' must be < 90, got {self.max_contact_angle_deg}."
            )
        if not self.proximity_numerical_aperture < 1:
            raise ValueError(
                "'proximity_numerical_aperture' must lie in [0, 1), got "
                f"{self.proximity_numerical_aperture}."
            )

    @property
    def tangential_stiffness_n_per_m(self) -> float:
        """Stiffness of the tip against a tangential force, N/m (k_bend / lever^2)."""
        return self.bending_stiffness_nm_per_rad / self.lever_arm_m**2

    @property
    def bending_mode_hz(self) -> float:
        """Natural frequency of the distal phalanx's bending mode, Hz."""
        return math.sqrt(self.tangential_stiffness_n_per_m / self.distal_mass_kg) / (2 * math.pi)


@dataclass(frozen=True)
class SetupParams:
    """How one setup holds the finger, and its cables' and electronics' nuisance.

    Attributes
    ----------
    name : str
        Setup name (``'panda'``, ``'rig2020'``).
    contact_mode : {'pressed', 'weight'}
        Pressed: the tip is commanded below the surface and the normal force is
        the axial stiffness times the interpenetration. Weight: the finger
        rests on the surface under ``weight_n`` and follows it.
    preload_m : float
        Pressed mode: commanded depth of the tip below the top face, m.
    weight_n : float
        Weight mode: the constant normal load, N.
    free_travel_m : float
        Weight mode: travel of the vertical slide over which the tip floats, m.
    scan_speed_m_s : float
        The setup's scan speed, m/s.
    gain_median_counts : (4,) tuple of float
        Median coupling gain of D1, D2, D3, P, counts per unit intensity.
    gain_log_sd : float
        Standard deviation of the log gain between mountings, dimensionless.
    offset_mean_counts : (4,) tuple of float
        Mean dark level of D1, D2, D3, P, counts.
    offset_sd_counts : float
        Standard deviation of the dark level between mountings, counts.
    noise_sd_counts : (4,) tuple of float
        White noise of D1, D2, D3, P, counts.
    led_drift_rel_sd : float
        Standard deviation of the slow relative LED drift, dimensionless.
    mains_amplitude_counts : float
        Amplitude of the mains pickup, counts (0 disables it).
    mains_frequency_hz : float
        Mains frequency, Hz.
    mount_yaw_sd_deg : float
        Standard deviation of the finger's yaw about its axis per mounting, deg.
    rest_gap_sd_m : float
        Standard deviation of each D pair's rest gap between mountings, m:
        relocating a sensor whose cables are free slides the fibre ends in
        their holders, which moves each channel's operating point along the
        non-linear intensity curve (its sensitivity changes, and a gap pushed
        below the curve's peak reverses the channel's response). Drawn per
        mounting and channel, kept above ``MIN_GAP_M``.
    proximity_standoff_sd_m : float
        Standard deviation of P's stand-off between mountings, m (the same
        mechanism for the tip's fibres).
    proximity_ambient_counts : float
        Ambient light reaching P's receiver, counts: a level from the lab's
        lighting that the surface does not modulate, plus its flicker at twice
        the mains frequency (10 % of it).
    drive_stiffness_n_per_m : float
        Weight mode: stiffness of the rig's position servo along the slide,
        N/m; the tip lags the set point by the resisting force over this, and
        slips forward where the resistance drops (stick-slip). 0: the tip
        follows the set point exactly (pressed setups: the Panda is stiff).
    mount_stiffness_n_per_m : float
        Stiffness of the finger's mounting along the surface (the holder and
        slide between the robot and the finger's base), N/m, in series with
        the finger's own tangential stiffness: the tip trails the robot by the
        friction over the two, and a reversal unloads and reloads them over
        ``2 mu_k R / k`` of travel (a ramp of the bending, not a step). 0: a
        rigid mounting.
    noise_lag1 : (4,) tuple of float
        Lag-one coefficient ``theta`` of each channel's electronic noise,
        ``x_n = e_n + theta e_(n-1)`` (a moving average; 0: white): negative
        values tilt its spectrum up towards the Nyquist frequency, as the real
        front end's. ``noise_sd_counts`` stays the noise's standard deviation.
    noise_red_sd_counts : (4,) tuple of float
        Standard deviation of each channel's band-limited ("red") noise,
        counts: white noise through a second-order Butterworth low-pass at
        ``noise_red_corner_hz``, not locked to the surface (0: none).
    noise_red_corner_hz : (4,) tuple of float
        Corner frequency of that low-pass per channel, Hz.
    finger_overrides : mapping of str to float
        Constants of :class:`FingerParams` that differ for the sensor mounted
        on this setup (another build of the finger), e.g.
        ``{'proximity_standoff_m': 0.6e-3}``. Empty: the common finger.
    """

    name: str
    contact_mode: str
    preload_m: float
    weight_n: float
    free_travel_m: float
    scan_speed_m_s: float
    gain_median_counts: tuple
    gain_log_sd: float
    offset_mean_counts: tuple
    offset_sd_counts: float
    noise_sd_counts: tuple
    led_drift_rel_sd: float
    mains_amplitude_counts: float
    mains_frequency_hz: float
    mount_yaw_sd_deg: float
    rest_gap_sd_m: float
    proximity_standoff_sd_m: float
    proximity_ambient_counts: float
    drive_stiffness_n_per_m: float
    mount_stiffness_n_per_m: float
    noise_lag1: tuple
    noise_red_sd_counts: tuple
    noise_red_corner_hz: tuple
    finger_overrides: tuple

    def __post_init__(self):
        from cracklib.check import check_option, check_positive

        overrides = self.finger_overrides
        if isinstance(overrides, dict):
            overrides = tuple(sorted(overrides.items()))
        if overrides is None:
            overrides = ()
        names = {f.name for f in dataclasses.fields(FingerParams)}
        for item in overrides:
            if not (isinstance(item, tuple) and len(item) == 2 and item[0] in names):
                raise ValueError(
                    f"'finger_overrides' of setup {self.name!r} must map fields of FingerParams "
                    f"({', '.join(sorted(names))}) to values, got {item!r}."
                )
        object.__setattr__(self, "finger_overrides", tuple(overrides))

        check_option("contact_mode", self.contact_mode, CONTACT_MODES)
        _check_fields(
            self,
            positive=("scan_speed_m_s", "mains_frequency_hz"),
            non_negative=(
                "preload_m", "weight_n", "free_travel_m", "gain_log_sd", "offset_sd_counts",
                "led_drift_rel_sd", "mains_amplitude_counts", "mount_yaw_sd_deg",
                "drive_stiffness_n_per_m", "rest_gap_sd_m", "proximity_standoff_sd_m",
                "proximity_ambient_counts", "mount_stiffness_n_per_m",
            ),
            tuples=(("gain_median_counts", 4), ("offset_mean_counts", 4), ("noise_sd_counts", 4),
                    ("noise_lag1", 4), ("noise_red_sd_counts", 4), ("noise_red_corner_hz", 4)),
        )  # fmt: skip
        for x in self.noise_red_sd_counts:
            check_positive("noise_red_sd_counts", x, allow_zero=True)
        for x in self.noise_red_corner_hz:
            check_positive("noise_red_corner_hz", x)
        for x in self.noise_lag1:
            if not -1.0 <= x <= 1.0:
                raise ValueError(
                    f"'noise_lag1' of setup {self.name!r} must lie in [-1, 1], got {x!r}."
                )
        for name in ("gain_median_counts", "noise_sd_counts"):
            for x in getattr(self, name):
                check_positive(name, x, allow_zero=name == "noise_sd_counts")
        pressed = self.contact_mode == "pressed"
        needed = ("preload_m",) if pressed else ("weight_n", "free_travel_m")
        for name in needed:
            check_positive(name, getattr(self, name))

    @property
    def scan_tip_z_m(self) -> float:
        """Commanded tip height while scanning, m above the top face.

        Pressed: ``-preload_m``. Weight: the slide's middle, ``-free_travel_m / 2``,
        so that the tip floats over grooves and bumps up to half the travel.
        """
        if self.contact_mode == "pressed":
            return -self.preload_m
        return -self.free_travel_m / 2


def load_params(path=None) -> tuple[FingerParams, dict[str, SetupParams]]:
    """Load the finger's and the setups' constants from YAML.

    Parameters
    ----------
    path : None, str or pathlib.Path
        YAML file with a ``finger`` mapping (the fields of
        :class:`FingerParams`) and a ``setups`` mapping of name -> fields of
        :class:`SetupParams` (without ``name``). None: ``emulator/finger.yaml``.

    Returns
    -------
    params : FingerParams
    setups : dict of str to SetupParams

    Examples
    --------
    >>> params, setups = load_params()
    >>> sorted(setups), params.tip_radius_m, params.adc_max_counts
    (['panda', 'rig2020'], 0.004, 1023)
    >>> setups["panda"].contact_mode, setups["rig2020"].weight_n
    ('pressed', 1.96)
    """
    import yaml

    path = Path(__file__).with_name("finger.yaml") if path is None else Path(path)
    with open(path, encoding="utf-8") as fh:
        raw = yaml.safe_load(fh)
    if not isinstance(raw, dict) or set(raw) != {"finger", "setups"}:
        got = sorted(raw) if isinstance(raw, dict) else type(raw).__name__
        raise ValueError(f"{str(path)!r} must hold the keys 'finger' and 'setups', got {got}.")
    params = _from_mapping(FingerParams, raw["finger"], where="finger")
    if not isinstance(raw["setups"], dict) or not raw["setups"]:
        raise ValueError(f"{str(path)!r}: 'setups' must be a non-empty mapping.")
    setups = {
        str(name): _from_mapping(SetupParams, {"name": str(name), **(fields or {})}, where=name)
        for name, fields in raw["setups"].items()
    }
    return params, setups


def _from_mapping(cls, mapping, *, where):
    if not isinstance(mapping, dict):
        raise ValueError(f"{where!r} must be a mapping of fields, got {type(mapping).__name__}.")
    names = {f.name for f in dataclasses.fields(cls)}
    missing, extra = sorted(names - set(mapping)), sorted(set(mapping) - names)
    if missing or extra:
        raise ValueError(
            f"{where!r}: fields of {cls.__name__} are {sorted(names)}; "
            f"missing {missing}, unknown {extra}."
        )
    return cls(**mapping)


# ---------------------------------------------------------------------------
# Physics helpers
# ---------------------------------------------------------------------------
def fibre_intensity(distance_m, *, peak_m: float, exponent: float = 2.0) -> np.ndarray:
    """Normalised intensity received by a fibre pair facing a reflector.

    ``I(d) = 2 x^n / (1 + x^(2n))`` with ``x = d / peak_m``: zero at contact
    (the emission and acceptance cones do not overlap), 1 at ``peak_m`` (front
    slope below, back slope above), falling as ``2 x^-n`` far away.

    Parameters
    ----------
    distance_m : array_like of float
        Fibre-to-reflector distance, m (negative values count as 0).
    peak_m : float
        Distance of peak intensity, m (of the order of the fibre core).
    exponent : float
        Back-slope exponent n (2: inverse square).

    Returns
    -------
    ndarray of float
        Intensity in [0, 1], the shape of ``distance_m``.

    Examples
    --------
    >>> fibre_intensity([0.0, 1e-3, 2e-3, 10e-3], peak_m=1e-3).round(3).tolist()
    [0.0, 1.0, 0.471, 0.02]
    """
    x = np.clip(np.asarray(distance_m, dtype=float), 0.0, None) / peak_m
    xn = x**exponent
    return 2.0 * xn / (1.0 + xn * xn)


def _disc_offsets(radius_m, px_per_m):
    """Pixel offsets of the tip's footprint and the spherical cap at each, m."""
    k = int(np.floor(radius_m * px_per_m))
    dr, dc = np.mgrid[-k : k + 1, -k : k + 1]
    rho = np.hypot(dr, dc) / px_per_m
    keep = rho <= radius_m
    cap = radius_m - np.sqrt(radius_m**2 - rho[keep] ** 2)
    return dr[keep], dc[keep], cap


def _contact_height(hmap, px_per_m, uv, radius_m):
    """Height of a resting sphere's lowest point (m) and its gradient (T, 2).

    Grey dilation of ``hmap`` by the spherical cap, computed only at the map
    nodes (pixel centres) around the trajectory, then interpolated bilinearly
    (the gradient is the bilinear interpolant's). Outside the map the surface
    continues as its border (like the samplers' ``'nearest'`` mode).
    """
    n_rows, n_cols = hmap.shape
    col = uv[:, 0] * px_per_m - 0.5
    row = uv[:, 1] * px_per_m - 0.5
    c0, r0 = np.floor(col), np.floor(row)
    fx, fy = col - c0, row - r0
    c0, r0 = c0.astype(np.int64), r0.astype(np.int64)
    rows = np.clip(np.stack([r0, r0, r0 + 1, r0 + 1]), 0, n_rows - 1)
    cols = np.clip(np.stack([c0, c0 + 1, c0, c0 + 1]), 0, n_cols - 1)
    nodes, inverse = np.unique(rows * n_cols + cols, return_inverse=True)
    node_r, node_c = np.divmod(nodes, n_cols)
    dr, dc, cap = _disc_offsets(radius_m, px_per_m)
    dil = np.empty(len(nodes))
    for s in range(0, len(nodes), _ROW_CHUNK):
        rr = np.clip(node_r[s : s + _ROW_CHUNK, None] + dr, 0, n_rows - 1)
        cc = np.clip(node_c[s : s + _ROW_CHUNK, None] + dc, 0, n_cols - 1)
        dil[s : s + _ROW_CHUNK] = (hmap[rr, cc] - cap).max(axis=1)
    v00, v01, v10, v11 = dil[inverse.reshape(4, -1)]
    height = (1 - fy) * ((1 - fx) * v00 + fx * v01) + fy * ((1 - fx) * v10 + fx * v11)
    grad = np.column_stack(
        [
            ((1 - fy) * (v01 - v00) + fy * (v11 - v10)) * px_per_m,
            ((1 - fx) * (v10 - v00) + fx * (v11 - v01)) * px_per_m,
        ]
    )
    return height, grad


def _bilinear(arr, px_per_m, uv):
    """Bilinear sample of a map at tile points (..., 2), as Surface's samplers do."""
    from scipy.ndimage import map_coordinates

    flat = uv.reshape(-1, 2)
    coords = [flat[:, 1] * px_per_m - 0.5, flat[:, 0] * px_per_m - 0.5]
    return map_coordinates(arr, coords, order=1, mode="nearest").reshape(uv.shape[:-1])


def _slope_at(hmap, px_per_m, uv):
    """Magnitude of the map's slope (dimensionless) at tile points (..., 2), bilinear."""
    gr, gc = np.gradient(hmap, 1.0 / px_per_m)
    return np.hypot(_bilinear(gr, px_per_m, uv), _bilinear(gc, px_per_m, uv))


def textile_sink(span_m, width_m, load_n, params) -> np.ndarray:
    """How far a textile cover sinks into a groove under the tip's load, m.

    The cloth over a groove is a membrane under tension T (N per metre of
    cloth) spanning the gap w; the tip's load F, spread along the groove over
    one tip radius b, deflects it under the tip by ``F s (w - s) / (T b w)``
    at distance s from the nearest rim (zero at the rims, ``F w / (4 T b)``
    in the middle), rounded near the rims over the cloth's bending length l
    (``x (1 - exp(-(s / l)^2))``). More load or a wider gap: more sink. The
    caller caps it at the groove's depth (the floor).

    Parameters
    ----------
    span_m : array_like of float
        Distance to the nearest support (rim), m.
    width_m : array_like of float
        Local width of the gap, m (at least ``2 span_m``).
    load_n : float
        Normal load of the tip, N.
    params : FingerParams
        ``textile_tension_n_per_m``, ``tip_radius_m``, ``textile_smoothing_m``.

    Returns
    -------
    ndarray of float
        Sink, m, the broadcast shape of ``span_m`` and ``width_m``.

    Examples
    --------
    >>> params, _ = load_params()
    >>> [round(float(textile_sink(1.5e-3, 3e-3, f, params)) * 1e3, 2) for f in (1.2, 2.4)]
    [0.33, 0.66]
    """
    s = np.asarray(span_m, float)
    w = np.maximum(np.asarray(width_m, float), 2.0 * s)
    b = params.tip_radius_m
    with np.errstate(invalid="ignore", divide="ignore"):
        membrane = np.where(
            w > 0, load_n * s * (w - s) / (params.textile_tension_n_per_m * b * w), 0.0
        )
    drape = 1.0 - np.exp(-((s / params.textile_smoothing_m) ** 2))
    return membrane * drape


def _effective_height(height, cover, px_per_m, params, load_n):
    """Height map of what the tip touches: the bare map, or a textile's top.

    Where covered, the textile rests at ``max(h, 0) + cover`` on its supports
    and, over a gap below it (a groove), sinks under the tip's load
    (:func:`textile_sink`, with the setup's nominal load: the tip is where
    the cloth is pressed), never below the groove's floor. The local width
    of the gap is twice the largest distance to a support within the
    widest half-width of the map around each point.
    """
    covered = cover > 0
    if not covered.any():
        return height
    from scipy.ndimage import distance_transform_edt, grey_dilation

    support = np.maximum(height, 0.0)
    gap = support - height
    inside = gap > 0
    span_px = distance_transform_edt(inside)
    k = int(np.ceil(span_px.max()))
    if k == 0:
        return np.where(covered, support + cover, height)
    yy, xx = np.mgrid[-k : k + 1, -k : k + 1]
    ridge_px = grey_dilation(span_px, footprint=np.hypot(yy, xx) <= k)
    # the ridge of the nearest groove: its half-width, where the dilation stayed inside
    width_m = 2.0 * np.where(inside, np.minimum(ridge_px, span_px + k), 0.0) / px_per_m
    sink = textile_sink(span_px / px_per_m, width_m, load_n, params)
    top = support - np.minimum(sink, gap) + cover
    return np.where(covered, top, height)


def _edge_catches(path_m, slope, valid, params):
    """Strength (0-1) of the edge catches, non-zero at the sample each begins.

    An edge is a change of the contact slope along the motion of at least
    ``stick_slope_min`` within the last ``stick_patch_m`` of travel; its
    strength is the largest such change over the next patch, relative to
    ``stick_slope_full`` (capped at 1). One catch per patch of travel.
    """
    strength = np.zeros_like(path_m)
    patch = params.stick_patch_m
    back = np.searchsorted(path_m, path_m - patch, side="left")
    change = np.where(valid, np.abs(slope - slope[back]), 0.0)
    trig = change >= params.stick_slope_min
    free_from = -np.inf
    for i in np.flatnonzero(trig & ~np.concatenate([[False], trig[:-1]])):
        if path_m[i] < free_from:
            continue
        end = np.searchsorted(path_m, path_m[i] + patch, side="right")
        strength[i] = min(1.0, change[i:end].max() / params.stick_slope_full)
        free_from = path_m[i] + patch
    return strength


def _friction(step_uv, reaction_n, still, catch, params, k_t=None):
    """Friction on the tip (T, 2) N, tile frame: an elastic stick / Coulomb slip law.

    The tip is tied to the robot through the finger's tangential stiffness
    ``k_t``: each robot step loads it by ``-k_t * step``. While the tip slides
    the force is capped at ``mu_k * R`` (R the normal reaction); while it is
    stuck, at ``mu_s * R``, and on breaking away it drops at once to
    ``mu_k * R`` (the slip). The tip is stuck after touch-down, whenever the
    robot stands still, and where it catches on an edge (the static excess
    then scaled by the catch's strength). Reversing the motion therefore
    unloads and reloads the finger over ``2 mu_k R / k_t`` of travel.
    """
    if k_t is None:
        k_t = params.tangential_stiffness_n_per_m
    mu_k = params.friction_kinetic
    d_mu = params.friction_static - params.friction_kinetic
    du = (-k_t * step_uv[:, 0]).tolist()
    dv = (-k_t * step_uv[:, 1]).tolist()
    fu, fv = [0.0] * len(du), [0.0] * len(du)
    x = y = 0.0
    stuck, excess = True, d_mu
    rows = zip(reaction_n.tolist(), still.tolist(), catch.tolist(), strict=True)
    for i, (r, hold, c) in enumerate(rows):
        if hold:
            stuck, excess = True, d_mu
        elif c > 0:
            stuck, excess = True, d_mu * c
        x += du[i]
        y += dv[i]
        lim = (mu_k + excess) * r if stuck else mu_k * r
        m2 = x * x + y * y
        if m2 > lim * lim:
            if stuck:
                stuck = False
                lim = mu_k * r
            f = lim / math.sqrt(m2)
            x *= f
            y *= f
        fu[i] = x
        fv[i] = y
    return np.column_stack([fu, fv])


def _bending_mode(force, fs_hz, params):
    """Pass the tangential force through the bending mode (unit static gain)."""
    from scipy.signal import bilinear, lfilter, lfilter_zi

    w = 2 * np.pi * params.bending_mode_hz
    # Pre-warp so the discrete resonance sits at the physical one.
    wd = 2 * fs_hz * np.tan(w / (2 * fs_hz)) if w < np.pi * fs_hz else w
    b, a = bilinear([wd**2], [1.0, 2 * params.bending_damping_ratio * wd, wd**2], fs_hz)
    zi = lfilter_zi(b, a)
    return np.column_stack([lfilter(b, a, f, zi=zi * f[0])[0] for f in (force[:, 0], force[:, 1])])


def _add_relief(surface, uv, height, slope):
    """The print's micro-relief (:mod:`emulator.relief`) added to where the tip rests.

    The tip rides the relief's crests: its height follows it, so P (whose
    fibre ends move with the tip) and, under a pressed contact, the normal
    force see it. Its micro-slopes are not added to the contact's slope: the
    tip's compliant skin spans many of them at once and carries them as the
    Coulomb friction it already feels. That is measured, not assumed away:
    on the real flat 2020 slides the D channels' 5-20 Hz fluctuation is not
    locked to the position (cross-slide correlation 0.02-0.10, P's 0.65),
    which a slope force of the relief's size would make it.
    """
    relief = getattr(surface, "relief", None)
    if relief is None:
        return height, slope
    return height + relief.height_at(uv), slope


#: Samples drawn before a band-limited noise is kept (its filter's start-up transient).
_RED_WARMUP = 256


def _red_noise(rng, setup, n, fs_hz):
    """Each channel's band-limited noise (4, n), counts: filtered white noise of unit variance.

    Drawn for every channel whatever its level (a common stream: a setup with
    and without it share every other draw).
    """
    from scipy.signal import butter, sosfilt

    e = rng.normal(0.0, 1.0, (len(setup.noise_red_sd_counts), n + _RED_WARMUP))
    out = np.zeros((len(e), n))
    for k, (sd, fc) in enumerate(zip(setup.noise_red_sd_counts, setup.noise_red_corner_hz,
                                     strict=True)):  # fmt: skip
        if sd == 0:
            continue
        sos = butter(2, min(fc, 0.45 * fs_hz), fs=fs_hz, output="sos")
        y = sosfilt(sos, e[k])[_RED_WARMUP:]
        # The filter's noise gain: the variance of unit white noise through it.
        impulse = sosfilt(sos, np.r_[1.0, np.zeros(4095)])
        out[k] = sd * y / math.sqrt(float(np.sum(impulse**2)))
    return out


def _led_drift(rng, n_channels, t_s, params, setup):
    """Slow multiplicative LED drift, an Ornstein-Uhlenbeck process (4, T)."""
    from scipy.signal import lfilter

    sd = setup.led_drift_rel_sd
    x0 = rng.normal(0.0, 1.0, n_channels) * sd
    e = rng.normal(0.0, 1.0, (n_channels, len(t_s)))
    if sd == 0:
        return np.ones((n_channels, len(t_s)))
    dt = float(np.mean(np.diff(t_s)))
    a = math.exp(-dt / params.led_drift_tau_s)
    out = np.empty_like(e)
    for k in range(n_channels):
        out[k] = lfilter([sd * math.sqrt(1 - a * a)], [1.0, -a], e[k], zi=[a * x0[k]])[0]
    return 1.0 + out


# ---------------------------------------------------------------------------
# The sensor
# ---------------------------------------------------------------------------
class FingerSensor:
    """One mounting of the fibre-optic finger on a setup.

    Mounting the sensor fixes how well each fibre couples (the free cables
    move whenever the sensor is relocated): each channel's gain and dark
    offset, the finger's small yaw error about its axis, and where each fibre
    end sits in its holder (each D pair's rest gap and P's stand-off, the
    channels' operating points on the non-linear intensity curve) are drawn
    from the setup's distributions. Gains and offsets change only the
    magnitudes; a moved operating point changes a channel's sensitivity, and
    one pushed below the curve's peak reverses its response.

    Parameters
    ----------
    params : FingerParams
        The finger's constants.
    setup : SetupParams
        The setup it is mounted on.
    rng : None, int or numpy.random.Generator
        Random source of this mounting.

    Attributes
    ----------
    params : FingerParams
    setup : SetupParams
    gain_counts : (4,) ndarray of float
        Coupling gains of D1, D2, D3, P, counts per unit intensity (read-only).
    offset_counts : (4,) ndarray of float
        Dark levels of D1, D2, D3, P, counts (read-only).
    mount_yaw_rad : float
        Yaw error of the finger about its axis, rad.
    rest_gap_m : (3,) ndarray of float
        Rest gaps of D1, D2, D3 in this mounting, m (the operating points on
        the intensity curve; read-only).
    proximity_standoff_m : float
        P's stand-off in this mounting, m.

    Examples
    --------
    >>> params, setups = load_params()
    >>> a = FingerSensor(params, setups["panda"], rng=0)
    >>> b = a.relocate(rng=1)
    >>> bool(np.all(a.gain_counts != b.gain_counts)), b.setup.name
    (True, 'panda')
    """

    def __init__(self, params: FingerParams, setup: SetupParams, *, rng):
        from cracklib.check import check_rng

        if not isinstance(params, FingerParams):
            raise TypeError(f"'params' must be a FingerParams, got {type(params).__name__}.")
        if not isinstance(setup, SetupParams):
            raise TypeError(f"'setup' must be a SetupParams, got {type(setup).__name__}.")
        rng = check_rng(rng)
        # The sensor built for this setup: the common finger, with the setup's overrides.
        params = dataclasses.replace(params, **dict(setup.finger_overrides))
        self.params = params
        self.setup = setup
        gain = np.asarray(setup.gain_median_counts) * np.exp(
            rng.normal(0.0, setup.gain_log_sd, len(CHANNELS))
        )
        offset = np.asarray(setup.offset_mean_counts) + rng.normal(
            0.0, setup.offset_sd_counts, len(CHANNELS)
        )
        gain.flags.writeable = False
        offset.flags.writeable = False
        self.gain_counts = gain
        self.offset_counts = offset
        self.mount_yaw_rad = float(np.deg2rad(rng.normal(0.0, setup.mount_yaw_sd_deg)))
        # The operating points: where each fibre end sits in its holder.
        rest = np.maximum(params.rest_gap_m + rng.normal(0.0, setup.rest_gap_sd_m, 3), MIN_GAP_M)
        rest.flags.writeable = False
        self.rest_gap_m = rest
        self.proximity_standoff_m = max(
            params.proximity_standoff_m + rng.normal(0.0, setup.proximity_standoff_sd_m), MIN_GAP_M
        )

    def __repr__(self) -> str:
        gains = ", ".join(f"{g:.0f}" for g in self.gain_counts)
        return f"FingerSensor(setup={self.setup.name!r}, gain_counts=[{gains}])"

    @property
    def _nominal_load_n(self) -> float:
        """The setup's normal load on a level face, N (what presses a textile into a groove)."""
        if self.setup.contact_mode == "pressed":
            return self.params.axial_stiffness_n_per_m * self.setup.preload_m
        return self.setup.weight_n

    def relocate(self, *, rng) -> FingerSensor:
        """A new mounting of the same finger on the same setup.

        Parameters
        ----------
        rng : None, int or numpy.random.Generator
            Random source of the new mounting.

        Returns
        -------
        FingerSensor
        """
        return FingerSensor(self.params, self.setup, rng=rng)

    def contact_profile(self, surface, tip_uv_m) -> tuple[np.ndarray, np.ndarray]:
        """Where the resting tip's lowest point lies, and the slope there.

        Parameters
        ----------
        surface : emulator.surfaces.Surface
            The tile (its maps only).
        tip_uv_m : (T, 2) array_like of float
            Tip positions in the tile frame, m.

        Returns
        -------
        height_m : (T,) ndarray of float
            Height of the tip's lowest point resting on the surface, m above
            the top face (what the tip touches, textile included).
        slope : (T, 2) ndarray of float
            Its gradient along u and v, dimensionless.
        """
        from cracklib.check import check_points

        _check_surface(surface)
        uv = check_points("tip_uv_m", tip_uv_m)
        p = self.params
        h_eff = _effective_height(
            np.asarray(surface.height_m, float), np.asarray(surface.cover_m, float),
            float(surface.px_per_m), p, self._nominal_load_n,
        )  # fmt: skip
        c, grad = _contact_height(h_eff, float(surface.px_per_m), uv, p.tip_radius_m)
        return _add_relief(surface, uv, c, grad)

    def measure(self, surface, *, t_s, tip_uv_m, tip_z_m, rng, heading_rad=None) -> dict:
        """Record the four ADC streams along a commanded fingertip trajectory.

        Parameters
        ----------
        surface : emulator.surfaces.Surface
            The tile; only its maps (``height_m``, ``albedo``, ``cover_m``) and
            ``px_per_m`` are read.
        t_s : (T,) array_like of float
            Nominal sample times, s, strictly increasing (T >= 2).
        tip_uv_m : (T, 2) array_like of float
            Commanded fingertip position in the tile frame (u, v), m.
        tip_z_m : (T,) array_like of float
            Commanded height of the tip's lowest point above the tile's top
            face, m. Pressed setups: e.g. ``-preload_m`` while scanning. Weight
            setups: the vertical slide's position (the tip floats above it by
            up to ``free_travel_m``); the finger is lifted off when this is
            above the surface.
        rng : None, int or numpy.random.Generator
            Random source of this recording (jitter, drift, noise, pickup).
        heading_rad : float, optional
            Direction of the finger's y axis in the tile frame, rad from +u
            towards +v (the end-effector's y axis, parallel to the scan).
            Default: the direction of the first displacement of more than
            0.5 mm (the outward pass of a start -> end -> start scan).

        Returns
        -------
        dict
            ``'t_s'`` (T,) float: the actual sample times, s (jittered, still
            strictly increasing); ``'D1'``, ``'D2'``, ``'D3'``, ``'P'`` (T,)
            int32: ADC counts, 0 to ``adc_max_counts``. Diagnostics, for plots
            and tests only: ``'normal_force_n'`` (T,) N; ``'tangential_force_n'``
            (T, 2) N in the finger frame (x, y), after the bending mode;
            ``'edge_catch'`` (T,) float, strength (0-1) of each edge catch
            (stick-slip) at the sample it begins;
            ``'contact_height_m'`` (T,) m, where the resting tip's lowest point
            would be; ``'tip_height_m'`` (T,) m, where it is;
            ``'in_contact'`` (T,) bool; ``'gap_m'`` (T, 3) m, gaps of D1-D3;
            ``'proximity_distance_m'`` (T,) m, P's distance at the tip's
            centre; ``'heading_rad'`` float, the finger's y axis used.

        Examples
        --------
        >>> from emulator.surfaces import Surface
        >>> params, setups = load_params()
        >>> flat = Surface(surface_id="flat", kind="flat", height_m=np.zeros((80, 80)),
        ...                albedo=np.full((80, 80), 0.85), px_per_m=4000.0,
        ...                cover_m=np.zeros((80, 80)))
        >>> sensor = FingerSensor(params, setups["panda"], rng=0)
        >>> t, uv, z = line_trajectory((0.005, 0.01), (0.015, 0.01), speed_m_s=0.005,
        ...                            tip_z_m=setups["panda"].scan_tip_z_m)
        >>> out = sensor.measure(flat, t_s=t, tip_uv_m=uv, tip_z_m=z, rng=1)
        >>> out["D1"].shape == t.shape, out["P"].dtype.name
        (True, 'int32')
        >>> round(float(np.median(out["normal_force_n"])), 2)  # 4000 N/m x 0.6 mm
        2.4
        """
        from cracklib.check import check_rng

        t, uv, z = _check_trajectory(t_s, tip_uv_m, tip_z_m)
        _check_surface(surface)
        if heading_rad is not None:
            if isinstance(heading_rad, bool) or not isinstance(heading_rad, numbers.Real):
                raise TypeError(
                    f"'heading_rad' must be None or a real number, got "
                    f"{type(heading_rad).__name__}."
                )
            if not math.isfinite(heading_rad):
                raise ValueError(f"'heading_rad' must be finite, got {heading_rad!r}.")
        rng = check_rng(rng)
        return self._measure_impl(surface, t, uv, z, rng, heading_rad)

    # -- implementation -----------------------------------------------------
    def _measure_impl(self, surface, t_nom, uv_nom, z_nom, rng, heading_rad):
        p, s = self.params, self.setup
        n = len(t_nom)

        # Sampling: the serial loop fires a little early or late; the physics
        # is evaluated at the actual instants.
        min_dt = float(np.min(np.diff(t_nom)))
        jitter = np.clip(rng.normal(0.0, p.jitter_sd_s, n), -0.45 * min_dt, 0.45 * min_dt)
        t = t_nom + jitter
        uv = np.column_stack([np.interp(t, t_nom, uv_nom[:, k]) for k in range(2)])
        z = np.interp(t, t_nom, z_nom)

        # Geometry under the tip.
        px = float(surface.px_per_m)
        h_eff = _effective_height(
            np.asarray(surface.height_m, float), np.asarray(surface.cover_m, float), px, p,
            self._nominal_load_n,
        )  # fmt: skip
        k_t = p.tangential_stiffness_n_per_m
        if s.mount_stiffness_n_per_m > 0:  # the mounting's compliance in series
            k_t = 1.0 / (1.0 / k_t + 1.0 / s.mount_stiffness_n_per_m)
        lag = s.mount_stiffness_n_per_m > 0
        # With a compliant mounting this first pass only finds the lag: the relief's
        # micrometres change its friction by nothing that moves the tip measurably.
        geo = self._contact_forces(surface, h_eff, uv, uv, z, t, k_t, relief=not lag)
        if lag:
            # The tip trails the robot by the friction over the mounting's stiffness:
            # the surface is met there (one correction: the lag is a fraction of a mm).
            tip_uv = uv + geo["friction"] / s.mount_stiffness_n_per_m
            geo = self._contact_forces(surface, h_eff, tip_uv, uv, z, t, k_t)
            uv = tip_uv
        c, normal, sunk, tip_h, delta = (geo[k] for k in ("c", "normal", "sunk", "tip_h", "delta"))
        force, catch, in_contact = geo["force"], geo["catch"], geo["in_contact"]

        # Into the finger frame (y along the scan), through the bending mode.
        if heading_rad is None:
            heading_rad = _first_heading(uv)
        psi = float(heading_rad) + self.mount_yaw_rad
        y_axis = np.array([math.cos(psi), math.sin(psi)])
        x_axis = np.array([math.sin(psi), -math.cos(psi)])
        f_finger = np.column_stack([force @ x_axis, force @ y_axis])
        fs_hz = (n - 1) / (t[-1] - t[0])
        f_finger = _bending_mode(f_finger, fs_hz, p)

        # Deformation gaps and intensities.
        phi = np.deg2rad(np.asarray(p.fibre_angles_deg))
        per_newton = p.fibre_radius_m * p.lever_arm_m / p.bending_stiffness_nm_per_rad
        bend = per_newton * (f_finger[:, :1] * np.cos(phi) + f_finger[:, 1:] * np.sin(phi))
        gap = np.clip(self.rest_gap_m[None, :] - delta[:, None] - bend, 0.0, None)
        intensity = np.empty((len(CHANNELS), n))
        intensity[:3] = fibre_intensity(
            gap.T, peak_m=p.curve_peak_m, exponent=p.curve_tail_exponent
        )

        # Proximity: stand-off plus the tip's height above the surface under the spot.
        # The textile under the spot is pressed down with the tip: add back the sink.
        seen_from = tip_h + sunk
        standoff = self.proximity_standoff_m
        spot_r = proximity_spot_radius(
            standoff + seen_from - _bilinear(h_eff, px, uv), p
        )  # the footprint grows with the distance at the spot's centre (the fibres' NA)
        spot, weight = _spot_pattern()
        spot_uv = uv[:, None, :] + spot_r[:, None, None] * spot[None, :, :]
        distance = standoff + seen_from[:, None] - _bilinear(h_eff, px, spot_uv)
        albedo = np.asarray(surface.albedo_at(spot_uv), float)
        falloff = fibre_intensity(distance, peak_m=p.curve_peak_m, exponent=p.curve_tail_exponent)
        gloss = 1.0
        if p.proximity_specular_gain > 0:
            tilt = np.degrees(np.arctan(_slope_at(h_eff, px, spot_uv)))
            lobe = np.exp(-0.5 * ((tilt - p.proximity_specular_tilt_deg)
                                  / p.proximity_specular_width_deg) ** 2)  # fmt: skip
            gloss = 1.0 + p.proximity_specular_gain * lobe
        reflected = albedo * falloff * gloss
        intensity[3] = reflected @ weight

        counts = self._adc(intensity, t, rng)
        out = {"t_s": t}
        out.update({name: counts[k] for k, name in enumerate(CHANNELS)})
        out.update(
            normal_force_n=normal,
            tangential_force_n=f_finger,
            edge_catch=catch,
            contact_height_m=c,
            tip_height_m=tip_h,
            in_contact=in_contact,
            gap_m=gap,
            proximity_distance_m=distance[:, 0],
            heading_rad=float(heading_rad),
        )
        return out

    def _contact_forces(self, surface, h_eff, uv, drive_uv, z, t, k_t, *, relief=True):
        """Contact, load and tangential force: the tip at ``uv``, driven along ``drive_uv``."""
        from scipy.ndimage import uniform_filter1d

        p, s = self.params, self.setup
        px = float(surface.px_per_m)
        c, grad = _contact_height(h_eff, px, uv, p.tip_radius_m)
        if relief:
            c, grad = _add_relief(surface, uv, c, grad)

        # Normal load and where the tip is. A textile cover is a spring in
        # series with the phalanx (stiffness ~ 1 / thickness) that the tip
        # sinks into; P, looking at the pressed textile, does not see that.
        k_ax = p.axial_stiffness_n_per_m
        cover = np.asarray(surface.cover_at(uv), float)
        cover_m_per_n = cover / (p.textile_stiffness_n_per_m * 1e-3)  # compliance
        in_contact = c > z
        if s.contact_mode == "pressed":
            normal = np.clip(c - z, 0.0, None) / (1.0 / k_ax + cover_m_per_n)
        else:
            bottomed = np.clip(c - z - s.free_travel_m, 0.0, None)
            normal = np.where(in_contact, s.weight_n + k_ax * bottomed, 0.0)
        sunk = normal * cover_m_per_n
        tip_h = np.maximum(c - sunk, z)
        delta = normal / k_ax

        # Tangential force (tile frame): friction and the tilted contact normal.
        tan_max = math.tan(math.radians(p.max_contact_angle_deg))
        tilt = np.hypot(grad[:, 0], grad[:, 1])
        grad = grad * (np.minimum(tilt, tan_max) / np.maximum(tilt, 1e-300))[:, None]
        step = np.vstack([np.zeros((1, 2)), np.diff(drive_uv, axis=0)])
        vel = np.gradient(drive_uv, t, axis=0)
        speed = np.hypot(vel[:, 0], vel[:, 1])
        # Standing still is judged over a few samples (12.5 ms at 400 Hz): a drive that
        # advances in steps (a servo's stick-slip solved on a grid) does not stop between them.
        held = uniform_filter1d(speed, _STILL_SAMPLES, mode="nearest")
        moving = (np.maximum(speed, held) > p.moving_speed_min_m_s) & in_contact
        unit = np.where(moving[:, None], vel / np.maximum(speed, 1e-300)[:, None], 0.0)
        slope = np.einsum("ij,ij->i", grad, unit)
        path = np.cumsum(np.hypot(step[:, 0], step[:, 1]))
        catch = _edge_catches(path, slope, moving, p)
        reaction = normal * np.sqrt(1.0 + np.einsum("ij,ij->i", grad, grad))
        friction = _friction(step, reaction, ~moving, catch, p, k_t)
        force = friction - normal[:, None] * grad
        return {"c": c, "normal": normal, "sunk": sunk, "tip_h": tip_h, "delta": delta,
                "friction": friction, "force": force, "catch": catch,
                "in_contact": in_contact}  # fmt: skip

    def _adc(self, intensity, t, rng):
        p, s = self.params, self.setup
        n_ch, n = intensity.shape
        drift = _led_drift(rng, n_ch, t, p, s)
        phase = rng.uniform(0.0, 2 * np.pi, n_ch)
        e = rng.normal(0.0, 1.0, (n_ch, n + 1))
        theta = np.asarray(s.noise_lag1, float)[:, None]
        # A moving average e_n + theta e_(n-1), scaled back to unit variance.
        noise = (e[:, 1:] + theta * e[:, :-1]) / np.sqrt(1.0 + theta**2)
        noise *= np.asarray(s.noise_sd_counts)[:, None]
        noise += _red_noise(rng, s, n, 1.0 / float(np.median(np.diff(t))) if n > 1 else 400.0)
        mains = s.mains_amplitude_counts * np.sin(
            2 * np.pi * s.mains_frequency_hz * t[None, :] + phase[:, None]
        )
        volts = self.gain_counts[:, None] * drift * intensity + self.offset_counts[:, None]
        # Lamps: a level and its flicker at 2 x mains. The phase is drawn whatever the
        # level, so a setup with and without ambient light share every other draw.
        ambient_phase = rng.uniform(0.0, 2 * np.pi)
        if s.proximity_ambient_counts > 0:
            flicker = np.sin(4 * np.pi * s.mains_frequency_hz * t + ambient_phase)
            volts[3] += s.proximity_ambient_counts * (1.0 + AMBIENT_FLICKER * flicker)
        raw = np.rint(volts + mains + noise)
        return np.clip(raw, 0, p.adc_max_counts).astype(np.int32)


def proximity_spot_radius(distance_m, params) -> np.ndarray:
    """Radius of P's sensing spot at a distance from the surface, m.

    The emitting and receiving fibres' cones open with the fibres' numerical
    aperture: ``r = r0 + d tan(asin(NA))`` with ``r0`` the spot at contact
    (``proximity_spot_radius_m``), so the spot covers more of the surface the
    farther the fibre ends are, and a groove narrower than the spot gives a
    partial, blurred dip.

    Parameters
    ----------
    distance_m : array_like of float
        Fibre ends to surface, m (negative counts as 0).
    params : FingerParams

    Returns
    -------
    ndarray of float

    Examples
    --------
    >>> import dataclasses
    >>> params, _ = load_params()
    >>> p = dataclasses.replace(params, proximity_numerical_aperture=0.5)
    >>> np.round(proximity_spot_radius([0.0, 2e-3], p) * 1e3, 2).tolist()
    [0.75, 1.9]
    """
    d = np.clip(np.asarray(distance_m, float), 0.0, None)
    na = params.proximity_numerical_aperture
    return params.proximity_spot_radius_m + d * (na / math.sqrt(1.0 - na * na))


def _spot_pattern(n_points=19):
    """Sample points of P's spot (unit radius) and their weights.

    A sunflower (golden-angle) pattern, so that the points' projections on any
    scan direction spread evenly, with Gaussian weights (sigma = half the
    radius): the cones of the two fibres overlap most on the axis.
    """
    k = np.arange(n_points)
    rho = np.sqrt((k + 0.5) / n_points)
    ang = k * np.pi * (3.0 - math.sqrt(5.0))
    pts = np.column_stack([rho * np.cos(ang), rho * np.sin(ang)])
    w = np.exp(-0.5 * (rho / 0.5) ** 2)
    return pts, w / w.sum()


def _first_heading(uv, threshold_m=5e-4):
    """Direction (rad) of the first displacement larger than ``threshold_m``."""
    disp = uv - uv[0]
    far = np.flatnonzero(np.hypot(disp[:, 0], disp[:, 1]) > threshold_m)
    if len(far) == 0:
        return math.pi / 2
    du, dv = disp[far[0]]
    return math.atan2(dv, du)


def _check_trajectory(t_s, tip_uv_m, tip_z_m):
    from cracklib.check import check_points

    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise ValueError(f"'t_s' must be a 1D array of at least 2 times, got shape {t.shape}.")
    if not np.all(np.isfinite(t)):
        raise ValueError("'t_s' contains NaN or infinite values.")
    if not np.all(np.diff(t) > 0):
        bad = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ValueError(
            f"'t_s' must be strictly increasing, got t_s[{bad + 1}] = {t[bad + 1]!r} "
            f"after t_s[{bad}] = {t[bad]!r}."
        )
    uv = check_points("tip_uv_m", tip_uv_m)
    z = np.asarray(tip_z_m, dtype=float)
    if z.ndim != 1:
        raise ValueError(f"'tip_z_m' must be a 1D array, got shape {z.shape}.")
    if not np.all(np.isfinite(z)):
        raise ValueError("'tip_z_m' contains NaN or infinite values.")
    if not len(uv) == len(z) == len(t):
        raise ValueError(
            "'t_s', 'tip_uv_m' and 'tip_z_m' must have the same length T, got "
            f"{len(t)}, {len(uv)} and {len(z)}."
        )
    return t, uv, z


def _check_surface(surface):
    needed = ("height_m", "albedo", "cover_m", "px_per_m", "albedo_at")
    if not all(hasattr(surface, name) for name in needed):
        raise TypeError(
            "'surface' must be an emulator.surfaces.Surface (with height_m, albedo, "
            f"cover_m, px_per_m), got {type(surface).__name__}."
        )


# ---------------------------------------------------------------------------
# Trajectories (for tests, benchmarks and quick looks)
# ---------------------------------------------------------------------------
def line_trajectory(
    start_uv_m,
    end_uv_m,
    *,
    speed_m_s: float,
    tip_z_m: float,
    sample_rate_hz: float = 400.0,
    dwell_s: float = 0.0,
    return_pass: bool = False,
):
    """A straight scan at constant speed and height, sampled uniformly.

    Parameters
    ----------
    start_uv_m, end_uv_m : (2,) array_like of float
        Start and end of the scan in the tile frame, m.
    speed_m_s : float
        Scan speed, m/s.
    tip_z_m : float
        Commanded tip height, m above the top face.
    sample_rate_hz : float
        Sample rate, Hz.
    dwell_s : float
        Time held still at the start (in contact, before moving), s.
    return_pass : bool
        Go back to the start after reaching the end (start -> end -> start).

    Returns
    -------
    t_s : (T,) ndarray of float
        Times from 0, s.
    tip_uv_m : (T, 2) ndarray of float
        Positions, m.
    tip_z_m : (T,) ndarray of float
        Heights, m.

    Examples
    --------
    >>> t, uv, z = line_trajectory((0, 0), (0.01, 0), speed_m_s=0.005, tip_z_m=-6e-4)
    >>> len(t), float(t[-1]), uv[-1].tolist()
    (801, 2.0, [0.01, 0.0])
    """
    from cracklib.check import check_positive

    a = np.asarray(start_uv_m, float).reshape(2)
    b = np.asarray(end_uv_m, float).reshape(2)
    speed = check_positive("speed_m_s", speed_m_s)
    fs = check_positive("sample_rate_hz", sample_rate_hz)
    dwell = check_positive("dwell_s", dwell_s, allow_zero=True)
    length = float(np.hypot(*(b - a)))
    move = length / speed
    total = dwell + move * (2 if return_pass else 1)
    t = np.arange(int(np.floor(total * fs + 1e-9)) + 1) / fs
    tau = np.clip(t - dwell, 0.0, None)
    frac = np.clip(tau / move, 0.0, 1.0) if move > 0 else np.zeros_like(t)
    if return_pass:
        frac = np.where(tau <= move, frac, np.clip(2.0 - tau / move, 0.0, 1.0))
    uv = a + frac[:, None] * (b - a)
    return t, uv, np.full(len(t), float(tip_z_m))


# ---------------------------------------------------------------------------
# Overrides (sensitivity sweeps)
# ---------------------------------------------------------------------------
def parse_overrides(text) -> dict:
    """Read ``'key=value; key=value'`` physics overrides (a notebook parameter's string form).

    Parameters
    ----------
    text : str or mapping
        ``;``- or ``,``-separated ``key=value`` pairs (keys as in
        :func:`apply_overrides`; values numbers, or ``[a, b, c]`` lists for
        per-channel fields); empty: none. A mapping is returned as a dict.

    Returns
    -------
    dict of str to float or tuple of float

    Examples
    --------
    >>> parse_overrides("panda.rest_gap_sd_m=1e-3; finger.proximity_numerical_aperture=0.3")
    {'panda.rest_gap_sd_m': 0.001, 'finger.proximity_numerical_aperture': 0.3}
    >>> parse_overrides("")
    {}
    """
    if isinstance(text, dict):
        return dict(text)
    if not isinstance(text, str):
        raise TypeError(f"'overrides' must be a str or a mapping, got {type(text).__name__}.")
    out = {}
    # split on ';' always, and on ',' outside brackets
    parts, depth, cur = [], 0, ""
    for ch in text:
        depth += (ch == "[") - (ch == "]")
        if ch == ";" or (ch == "," and depth == 0):
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    parts.append(cur)
    for part in (p.strip() for p in parts):
        if not part:
            continue
        key, sep, value = part.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"'overrides': expected key=value, got {part!r}.")
        value = value.strip()
        try:
            if value.startswith("[") and value.endswith("]"):
                parsed = tuple(float(x) for x in value[1:-1].split(",") if x.strip())
            else:
                parsed = float(value)
        except ValueError:
            raise ValueError(
                f"'overrides': {key.strip()!r} needs a number or [a, b, ...], got {value!r}."
            ) from None
        out[key.strip()] = parsed
    return out


def apply_overrides(params: FingerParams, setups: Mapping, overrides) -> tuple:
    """The constants with some fields replaced (one point of a sensitivity sweep).

    Parameters
    ----------
    params : FingerParams
    setups : mapping of str to SetupParams
    overrides : mapping or str
        Keys ``'finger.<field>'`` (the common finger; a setup whose
        ``finger_overrides`` sets the same field keeps its own),
        ``'<setup>.<field>'`` (a :class:`SetupParams` field) or
        ``'<setup>.finger.<field>'`` (that setup's build of the finger); a
        string is read by :func:`parse_overrides`. Every value is checked as
        the YAML's would be.

    Returns
    -------
    params : FingerParams
    setups : dict of str to SetupParams

    Examples
    --------
    >>> params, setups = load_params()
    >>> p, s = apply_overrides(params, setups, "panda.rest_gap_sd_m=0; finger.tip_radius_m=5e-3")
    >>> p.tip_radius_m, s["panda"].rest_gap_sd_m, s["rig2020"] == setups["rig2020"]
    (0.005, 0.0, True)
    """
    items = parse_overrides(overrides)
    finger_fields = {f.name for f in dataclasses.fields(FingerParams)}
    setup_fields = {f.name for f in dataclasses.fields(SetupParams)} - {"name", "finger_overrides"}
    common, per_setup, per_build = {}, {}, {}
    for key, value in items.items():
        head, _, rest = key.partition(".")
        if head == "finger" and rest in finger_fields:
            common[rest] = value
        elif head in setups and rest in setup_fields:
            per_setup.setdefault(head, {})[rest] = value
        elif head in setups and rest.startswith("finger.") and rest[7:] in finger_fields:
            per_build.setdefault(head, {})[rest[7:]] = value
        else:
            raise ValueError(
                f"'overrides': unknown key {key!r}; expected 'finger.<field>' "
                f"({', '.join(sorted(finger_fields))}), '<setup>.<field>' "
                f"({', '.join(sorted(setup_fields))}) or '<setup>.finger.<field>', "
                f"with <setup> in {sorted(setups)}."
            )
    params = dataclasses.replace(params, **common)
    out = {}
    for name, setup in setups.items():
        setup = dataclasses.replace(setup, **per_setup.get(name, {}))
        if name in per_build:
            build = {**dict(setup.finger_overrides), **per_build[name]}
            setup = dataclasses.replace(setup, finger_overrides=build)
        out[name] = setup
    return params, out
