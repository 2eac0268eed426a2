# Physical constants of the fibre-optic finger emulator (emulator/finger.py).
#
# SI units throughout; every key ends with its unit (_m, _n_per_m, _hz, ...) and the
# comment repeats it. Dimensionless quantities have no suffix and say so. These are
# engineering estimates of a finger of the 2017 design (rigid 3D-printed phalanges
# around a soft printed intermediate phalanx, 1 mm plastic optical fibres), chosen
# from the physics described in shared/FINGER.md; none is fitted to the paper's
# classification results. Change them here, not in code.

finger:
  # --- contact geometry ---
  tip_radius_m: 4.0e-3                # m; rounded (hemispherical) distal tip, ~8 mm wide finger
  max_contact_angle_deg: 40.0         # deg; steepest contact-normal tilt (soft skin, chamfered rims)

  # --- soft intermediate phalanx ---
  axial_stiffness_n_per_m: 4000.0     # N/m; 2-4 N compresses it by 0.5-1 mm (its design range)
  bending_stiffness_nm_per_rad: 0.5   # N m/rad; 0.8 N at the tip bends it by ~0.03 rad
  lever_arm_m: 20.0e-3                # m; tip contact to the middle of the soft phalanx
  distal_mass_kg: 0.015               # kg; distal phalanx + fibre ends (sets the bending mode)
  bending_damping_ratio: 0.15         # dimensionless; printed TPU is lossy but underdamped

  # --- friction (soft printed tip on a PLA print) ---
  friction_kinetic: 0.35              # dimensionless; sliding friction coefficient
  friction_static: 0.50               # dimensionless; static coefficient (stick-slip excess 0.15)
  stick_patch_m: 0.5e-3               # m; travel over which a contact-slope change counts as an edge
  stick_slope_min: 0.20               # dimensionless; slope change over the patch that catches the tip
  stick_slope_full: 1.0               # dimensionless; slope change giving the full static excess
  moving_speed_min_m_s: 1.0e-4        # m/s; below this the tip is held by static friction

  # --- fibre pairs and the reflected-intensity curve ---
  fibre_angles_deg: [0.0, 120.0, 240.0]  # deg; D1, D2, D3 around the axis, from the finger x axis
  fibre_radius_m: 5.0e-3              # m; distance of each D pair from the finger's axis
  rest_gap_m: 3.5e-3                  # m; fibre-to-reflector gap of the unloaded phalanx (back slope)
  curve_peak_m: 1.0e-3                # m; distance of peak intensity (~ the 1 mm fibre core)
  curve_tail_exponent: 2.0            # dimensionless; back-slope fall-off ~ d^-n (n = 2: inverse square)
  proximity_standoff_m: 2.0e-3        # m; P fibre ends recessed above the tip's lowest point
  proximity_spot_radius_m: 0.75e-3    # m; radius of the P pair's overlap spot at contact (Gaussian-weighted)
  proximity_numerical_aperture: 0.5   # dimensionless; PMMA plastic optical fibre (step index), datasheet NA 0.50: the spot opens at 30 deg
  proximity_specular_gain: 0.0        # dimensionless; gloss share of P's return (0: diffuse only; the 2020 build: fitted)
  proximity_specular_tilt_deg: 20.0   # deg; surface tilt that steers the specular beam into the receiver (unused at gain 0)
  proximity_specular_width_deg: 8.0   # deg; sd of the specular lobe (unused at gain 0)

  # --- compliant textile cover ---
  textile_tension_n_per_m: 430.0      # N/m; estimate: a taut cloth; 2.4 N sinks it 1.0 mm mid-groove over a 3 mm groove (the earlier fixed 0.35 x depth)
  textile_smoothing_m: 1.5e-3         # m; textile bending length (rounds the membrane's kink at a rim)
  textile_stiffness_n_per_m: 3000.0   # N/m; a 1 mm cloth under the tip (scales as 1/thickness)

  # --- electronics (Arduino Mega ADK) ---
  adc_max_counts: 1023                # counts; 10-bit ADC
  sample_rate_hz: 400.0               # Hz; the paper's acquisition rate
  jitter_sd_s: 1.0e-4                 # s; sample-time jitter of the serial loop (clipped to keep order)
  led_drift_tau_s: 60.0               # s; correlation time of the LEDs' slow intensity drift

setups:
  panda:
    # Franka Emika Panda: the tip is commanded below the surface by the preload.
    contact_mode: pressed             # {pressed, weight}
    preload_m: 0.6e-3                 # m; commanded depth below the top face (2.4 N on the flat)
    weight_n: 0.0                     # N; unused in pressed mode
    free_travel_m: 0.0                # m; unused in pressed mode
    scan_speed_m_s: 5.0e-3            # m/s; the Panda's linear scan speed
    gain_median_counts: [1200.0, 1250.0, 1150.0, 1400.0]  # counts per unit intensity; D1, D2, D3, P
    gain_log_sd: 0.15                 # dimensionless; sd of log gain per mounting (cable coupling)
    offset_mean_counts: [20.0, 25.0, 15.0, 20.0]  # counts; dark level; D1, D2, D3, P
    offset_sd_counts: 10.0            # counts; sd of the dark level per mounting
    noise_sd_counts: [2.0, 2.0, 2.0, 2.5]  # counts; white noise; D1, D2, D3, P
    led_drift_rel_sd: 0.01            # dimensionless; sd of the relative LED drift
    mains_amplitude_counts: 1.0       # counts; 50 Hz pickup (0 disables)
    mains_frequency_hz: 50.0          # Hz; mains frequency
    mount_yaw_sd_deg: 3.0             # deg; sd of the finger's yaw error about its axis per mounting
    rest_gap_sd_m: 0.3e-3             # m; estimate: a free cable pulls its fibre end ~0.3 mm in its printed holder per relocation
    proximity_standoff_sd_m: 0.15e-3  # m; estimate: the tip holds its P fibres tighter than the phalanx its D fibres (0.3 mm would saturate P in ~3 % of mountings)
    proximity_ambient_counts: 20.0    # counts; estimate: lab lighting leaking past the tip (a few % of P's level)
    drive_stiffness_n_per_m: 0.0      # N/m; 0: the Panda's Cartesian control holds the commanded path
    mount_stiffness_n_per_m: 0.0      # N/m; 0: the finger is bolted to the Panda's flange (rigid)
    noise_lag1: [-0.2, -0.2, -0.2, 0.0]  # dimensionless; the same Arduino front end as the 2020 rig's (its fit, rounded: no real recording of this setup)
    noise_red_sd_counts: [0.0, 0.0, 0.0, 0.0]  # counts; none: the 2020 build's red noise is channel-specific (D3's fibre), not a property of the design
    noise_red_corner_hz: [15.0, 15.0, 15.0, 15.0]  # Hz; unused at sd 0
    finger_overrides: {}              # the finger above, unchanged (no real recording of this setup)

  rig2020:
    # 2020 rig (Phantom Omni): the finger rests on the surface under its own weight.
    # Calibrated against the authors' real recordings of this rig (data/samples/palermo2020,
    # repetitions 1-3), on physical statistics of the signals only (emulator.audit,
    # benchmarks/bench_rig2020.py prints real beside emulated); never on a classifier's score.
    contact_mode: weight              # {pressed, weight}
    preload_m: 0.0                    # m; unused in weight mode
    weight_n: 1.96                    # N; the sensor's 200 g (the paper)
    free_travel_m: 8.0e-3             # m; vertical slide travel that lets the tip follow the surface (estimate)
    scan_speed_m_s: 4.57e-3           # m/s; fitted to the real x traces (16 mm out and back in 7.0 s; the paper says ~3.89)
    gain_median_counts: [2817.0, 1946.0, 3065.0, 10815.0]  # counts per unit intensity; fitted to the real resting levels (657 / 431 / 707 / 520 counts on flat)
    gain_log_sd: 0.01                 # dimensionless; fitted: resting levels vary ~1 % between the real recordings (glued cables)
    offset_mean_counts: [40.0, 10.0, 30.0, 35.0]  # counts; dark level; D1, D2, D3, P (estimate)
    offset_sd_counts: 2.0             # counts; sd of the dark level per mounting (fitted with gain_log_sd)
    noise_sd_counts: [1.51, 3.50, 6.10, 0.45]  # counts; sd of the electronic noise; D: fitted with noise_lag1 to the real flat slides' spectrum at 40-195 Hz (emulator.audit.fit_noise); P: the sd of differences / sqrt 2 on flat
    led_drift_rel_sd: 0.015           # dimensionless; sd of the relative LED drift (estimate)
    mains_amplitude_counts: 0.0       # counts; none: the real noise floor (P 0.5 counts) leaves no room for 2 counts of pickup
    mains_frequency_hz: 50.0          # Hz; mains frequency
    mount_yaw_sd_deg: 5.0             # deg; sd of the finger's yaw error per mounting (estimate)
    rest_gap_sd_m: 0.0                # m; glued cables: the fitted ~1 % level spread (gain_log_sd) leaves no room for more
    proximity_standoff_sd_m: 0.0      # m; as rest_gap_sd_m
    proximity_ambient_counts: 0.0     # counts; not separable from the fitted gain and stand-off in the real recordings: none
    drive_stiffness_n_per_m: 1260.0   # N/m; Phantom Omni servo stiffness (x axis >= 1.26 N/mm, its datasheet): stick-slip at the groove
    mount_stiffness_n_per_m: 1600.0   # N/m; fitted: the real P(x) profiles of the out and back passes are offset by 0.70-0.95 mm (mean 0.85 = 2 mu_k W / k); in series with the finger's own, it gives the real D1 reversal's 0.15-0.2 s ramp
    noise_red_sd_counts: [0.47, 0.0, 2.49, 1.5]  # counts; fitted (emulator.audit.fit_noise): the real flat D1 and D3 carry a band-limited noise not locked to the surface (cross-slide correlation 0.02-0.09); P: the unlocked third of its 5-20 Hz power (locked share 0.65, emulator.audit.track_statistics); D2: none found
    noise_red_corner_hz: [14.4, 15.0, 21.4, 15.0]  # Hz; fitted with it (D2: unused at sd 0; P: estimate)
    noise_lag1: [-0.215, -0.203, -0.178, 0.0]  # dimensionless; fitted (emulator.audit.fit_noise): the real D noise rises ~3 dB from 40 Hz to Nyquist (residual 0.2-1.2 dB); P: 0 (above 40 Hz the print's relief, not the electronics, is what P carries)
    finger_overrides:                 # the 2020 build of the finger, where it differs from the one above
      fibre_angles_deg: [240.0, 0.0, 120.0]   # deg; fitted: D2 faces across the slide (real out-back offsets D1 / D2 / D3 = 12 / 4 / 10 counts)
      bending_stiffness_nm_per_rad: 4.5       # N m/rad; fitted to the real D1 step at the slide's reversal on flat (10 counts, the mean over slides)
      proximity_standoff_m: 5.0e-3            # m; fitted to the real P dip over the crack (49 %): P's fibre ends sit farther back on the back slope
      proximity_numerical_aperture: 0.0       # fitted: the real bump rise (36 %) and wavy dip need a footprint that does not open with distance (NA 0.1 already fails both): the fibre ends sit 5 mm back in a bore that, not the fibre's NA 0.5, sets the spot
      proximity_specular_gain: 1.0            # fitted to the real P rise on the bump's flanks (36 %) and the wavy print's bright flanks (level 680 vs 520)
      proximity_specular_tilt_deg: 15.0       # deg; fitted with the gain (P brightens on slopes of ~15 deg, not on the level face)
      proximity_specular_width_deg: 5.0       # deg; fitted with the gain
