# Do the paper's findings hold over the emulator's plausible physics? One constant at a time
# over its plausible range, every other one as documented (emulator/finger.yaml); notebook 50
# with Random Forest rows only (n_seeds_cnn: 0), judged by cracklib.pipeline.sensitivity.rf_verdicts.
# emulator_physics is an emulator.finger.apply_overrides string; "" is the nominal point.
#   make sensitivity    (python -m cracklib batch notebooks/grids/sensitivity.yaml)
# Output: reports/batch-sensitivity/table.csv (columns 50_model_training.rf_verdicts.*);
# cracklib.pipeline.sensitivity.load_sweep() summarises it, notebook 90 shows it (column over_range).
# Noise is swept apart, in noise_levels.yaml.
name: sensitivity
notebook: 50_model_training
profile: quick
parameters:
  n_seeds_cnn: 0
  n_seeds_rf: 3
  n_data_seeds: 3  # data realisations per point: the verdicts are judged on their intervals
  n_per_class: 60
  real_2020_source: ""  # the shipped copy of the authors' 2020 recordings: judges sim_to_real
grid:
  emulator_physics:
    - ""  # nominal: every constant as documented
    # Panda fibre-end relocation per mounting (documented 0.3 mm, an estimate)
    - "panda.rest_gap_sd_m=0"  # lower end: glued cables, as fitted for the 2020 build (finger.yaml rig2020)
    - "panda.rest_gap_sd_m=0.5e-3"  # estimate: a loose fibre end in its printed holder
    - "panda.rest_gap_sd_m=1.5e-3"  # estimate: upper end, ~0.4 of the 3.5 mm rest gap (rest_gap_m)
    # Panda P fibre stand-off per mounting (documented 0.15 mm, an estimate)
    - "panda.proximity_standoff_sd_m=0"  # lower end: glued cables, as fitted for the 2020 build
    - "panda.proximity_standoff_sd_m=0.3e-3"  # estimate: upper end, a tip as loose as the phalanx (P saturates in ~3 % of mountings)
    # P fibres' numerical aperture (documented 0.5: PMMA plastic optical fibre datasheet). The
    # 2020 build sets its own (fitted 0) in finger_overrides and keeps it: only the Panda moves.
    - "finger.proximity_numerical_aperture=0"  # lower end: the 2020 build's fitted value (a bore, not the fibre, sets the spot)
    - "finger.proximity_numerical_aperture=0.25"  # estimate: between the bore-limited 0 and the bare fibre's 0.5
    # Ambient light reaching the Panda's P receiver (documented 20 counts, an estimate)
    - "panda.proximity_ambient_counts=0"  # lower end: a dark lab, as for the 2020 rig (finger.yaml rig2020)
    - "panda.proximity_ambient_counts=100"  # estimate: bright lighting, 5x the documented leak
    # (The textile's tension is not swept here: no tile of notebook 50's data sets is covered;
    # notebook 60's occluded scenes are where it acts.)
    # Gloss of the Panda's tiles in P (documented 0: a matte print; the 2020 build's fitted 1.0)
    - "panda.finger.proximity_specular_gain=1.0"  # the 2020 prints' fitted gloss, on the Panda's tiles
    # The Panda's bumpy tiles, its only negatives besides the flat one (the paper: 3 bumpy
    # tiles, geometry not given; the emulator's 8-15 Gaussian domes 0.3-0.8 mm high, sigma
    # 3-8 mm, are an assumption). The sim_to_real verdict is the transfer matrix's Panda row.
    - "tiles.bumpy_height_scale=2.5"  # estimate: domes 0.75-2 mm high, the order of the real 2020 bump (~1.5 mm)
    - "tiles.bumpy_sigma_scale=0.33"  # estimate: domes 1-2.7 mm wide (sigma), 3x the slope: the real 2020 bump is a narrow ridge
    # The print's micro-relief (data/samples/tiles.yaml print:, fitted on the 2020 rig's flat P
    # as the tip's ride over the print). Whether the Panda's pressed tip and its P at a 2 mm
    # stand-off see it as much (P sd ~14 counts on its flat tile) no recording shows.
    - "tiles.relief_scale=0"  # lower end: a texture P sees optically (or none), nothing under the tip: the 0.16 emulator
    - "tiles.relief_scale=0.5"  # estimate: half the fitted relief under the Panda's pressed tip
    # Tip radius (documented 4 mm: the ~8 mm wide finger)
    - "finger.tip_radius_m=3e-3"  # estimate: a 6 mm wide printed tip
    - "finger.tip_radius_m=5e-3"  # estimate: a 10 mm wide printed tip
