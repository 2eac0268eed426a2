# Surface definitions, rebuilt by emulator.tiles.build_tile(tile_id).
# Lengths in millimetres here (the edge of the code); emulator.tiles converts to SI.
# Crack shapes are procedural (emulator.surfaces.procedural_crack) from the seed, as the
# paper's tiles were traced from real crack images; widths 1.5-7 mm, depth 3 mm of the 5 mm print.
# The print's micro-relief under the fingertip (emulator.relief), both setups' prints (the
# same printer kind: PLA, 0.2 mm layers, 0.4 mm nozzle). SI units here (micrometre scale).
# Fitted to the P spectrum of the authors' flat 2020 slides (repetitions 1-3; the relief is
# what makes P's fluctuation there position-locked: notebook 30, bench_rig2020).
print:
  relief_rms_m: 24.0e-6       # m; rms height of the tip's ride over the print (fitted: the position-locked share, 0.65, of P's 5-20 Hz power on flat)
  relief_length_m: 0.3e-3     # m; Matern correlation length (fitted: the spectrum's knee near 2.5 Hz at the rig's 4.6 mm/s)
  relief_smoothness: 0.8      # dimensionless; Matern nu: a line cut falls as k^-(2 nu + 1) (fitted: ~7-9 dB an octave, 5-60 Hz)
  relief_cutoff_m: 10.0e-6    # m; Gaussian roll-off of the tip's contact (fitted: P meets its white floor near 100 Hz)
  relief_modes: 256           # plane waves of the field, stratified in log |k| (dimensionless; spectral method)
panda:
  size_mm: [125, 125]
  tiles:
    - {id: crack-simple-1, kind: crack, shape: simple, seed: 101}
    - {id: crack-simple-2, kind: crack, shape: simple, seed: 102}
    - {id: crack-simple-3, kind: crack, shape: simple, seed: 103}
    - {id: crack-y-1, kind: crack, shape: y, seed: 201}
    - {id: crack-y-2, kind: crack, shape: y, seed: 202}
    - {id: crack-y-3, kind: crack, shape: y, seed: 203}
    - {id: crack-complex-1, kind: crack, shape: complex, seed: 301}
    - {id: crack-complex-2, kind: crack, shape: complex, seed: 302}
    - {id: crack-complex-3, kind: crack, shape: complex, seed: 303}
    - {id: bumpy-1, kind: bumpy, seed: 401}
    - {id: bumpy-2, kind: bumpy, seed: 402}
    - {id: bumpy-3, kind: bumpy, seed: 403}
    - {id: flat, kind: flat, seed: 500}
    # Variants for the online experiments (modality 2: occluded; modality 3: painted).
    - {id: painted-simple, kind: painted, shape: simple, seed: 601}
    - {id: painted-y, kind: painted, shape: y, seed: 602}
    - {id: painted-complex, kind: painted, shape: complex, seed: 603}
    - {id: occluded-screws-y, kind: occluded_screws, shape: y, seed: 701}
    - {id: occluded-screws-simple, kind: occluded_screws, shape: simple, seed: 702}
    - {id: occluded-textile-simple, kind: occluded_textile, shape: simple, seed: 703}
    - {id: occluded-textile-y, kind: occluded_textile, shape: y, seed: 704}
# The authors' earlier rig (2020): straight cracks across the sliding direction.
# Calibrated against the real recordings (data/samples/palermo2020; emulator/finger.yaml):
# albedo 0.55 with the 2020 finger's P gain fitted to the real flat level (only their product
#   is seen); bump width_mm: the real P features span ~5.5 mm of the stroke; wavy
#   amplitude_mm: "1 mm amplitude" read as 1 mm peak to peak (the real P stays high over
#   most of the wave: a 2 mm peak-to-peak wave leaves the 4 mm tip bridging the troughs
#   and P low most of the time).
rig2020:
  size_mm: [60, 60]
  tiles:
    - {id: rig-flat, kind: flat, seed: 800, albedo: 0.55}
    - {id: rig-crack-1mm, kind: crack, width_mm: 1, seed: 801, albedo: 0.55}
    - {id: rig-crack-2mm, kind: crack, width_mm: 2, seed: 802, albedo: 0.55}
    - {id: rig-crack-5mm, kind: crack, width_mm: 5, seed: 805, albedo: 0.55}
    - {id: rig-crack-8mm, kind: crack, width_mm: 8, seed: 808, albedo: 0.55}
    - {id: rig-crack-10mm, kind: crack, width_mm: 10, seed: 810, albedo: 0.55}
    - {id: rig-bump, kind: bump, height_mm: 1.5, width_mm: 5, seed: 820, albedo: 0.55}
    - {id: rig-wavy, kind: wavy, amplitude_mm: 0.5, period_mm: 5.0, seed: 830, albedo: 0.55}
