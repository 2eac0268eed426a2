# How do the classifiers of notebook 50 degrade with the emulator's sensor noise?
# emulator_noise scales the white noise of every channel (emulator/finger.yaml, noise_sd_counts).
#   python -m cracklib batch notebooks/grids/noise_levels.yaml --workers 2
# Output: reports/batch-noise-levels/tables/50_model_training.cross_setup.csv (one row per
# model, sensor subset, noise level and seed).
name: noise-levels
notebook: 50_model_training
profile: quick
grid:
  emulator_noise: [0.5, 1.0, 2.0, 4.0]
  seed: [0, 1]
