# Surface definitions, rebuilt by emulator.tiles.build_tile(tile_id).
# Lengths in millimetres here (the edge of the code); emulator.tiles converts to SI.
# Crack shapes are procedural (emulator.surfaces.procedural_crack) from the seed, as the
# paper's tiles were traced from real crack images; widths 1.5-7 mm, depth 3 mm of the 5 mm print.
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
