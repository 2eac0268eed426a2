# Does the wavelet ranking of notebook 40 hold over seeds and sensor subsets?
#   python -m cracklib batch notebooks/grids/wavelets_by_seed.yaml
# Output: reports/batch-wavelets-by-seed/{table.csv, tables/40_feature_extraction.sweep_discrete.csv}
name: wavelets-by-seed
notebook: 40_feature_extraction
profile: quick
parameters:
  sweep_max_per_family: 2
grid:
  seed: [0, 1, 2]
  sweep_sensors: ["D1,2,3", "D1,2+P"]
