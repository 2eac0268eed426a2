# The paper's own figures (Palermo et al.), typed from its LaTeX source for side-by-side
# comparison; nothing in the suite computes from them. Percent, mean and std over runs.
cross_setup:  # table "tb:offline_true": train on the Panda data, test on the 2020 rig's
  columns: [accuracy, precision, recall, f1]
  rows:
    - {model: RF, sensors: "P",        mean: [88.33, 82.88, 99.6, 88.02],  std: [0.91, 1.21, 0.2, 0.99]}
    - {model: RF, sensors: "D1,2,3",   mean: [55.5, 55.54, 99.8, 39.76],   std: [0.21, 0.1, 0.24, 0.28]}
    - {model: RF, sensors: "D1,2+P",   mean: [88.33, 82.99, 99.4, 88.03],  std: [0.79, 1.13, 0.37, 0.86]}
    - {model: RF, sensors: "D1,3+P",   mean: [88.33, 83.0, 99.4, 88.03],   std: [0.95, 1.35, 0.37, 1.03]}
    - {model: RF, sensors: "D2,3+P",   mean: [88.56, 83.39, 99.2, 88.27],  std: [0.83, 1.28, 0.51, 0.91]}
    - {model: RF, sensors: "D1,2,3+P", mean: [88.44, 83.3, 99.1, 88.16],   std: [0.91, 1.21, 0.58, 0.98]}
    - {model: CNN, sensors: "P",        mean: [78.78, 67.6, 76.4, 75.1],   std: [17.45, 34.15, 38.37, 24.13]}
    - {model: CNN, sensors: "D1,2,3",   mean: [52.06, 56.69, 67.7, 44.66], std: [2.57, 2.88, 29.93, 3.0]}
    - {model: CNN, sensors: "D1,2+P",   mean: [73.94, 74.77, 82.5, 72.49], std: [7.24, 3.4, 24.28, 7.67]}
    - {model: CNN, sensors: "D1,3+P",   mean: [76.5, 77.95, 81.3, 76.12],  std: [5.3, 4.53, 11.6, 5.49]}
    - {model: CNN, sensors: "D2,3+P",   mean: [77.56, 78.4, 83.3, 77.2],   std: [3.8, 4.02, 11.29, 3.72]}
    - {model: CNN, sensors: "D1,2,3+P", mean: [71.78, 77.67, 77.6, 68.71], std: [9.78, 10.41, 29.8, 12.5]}
    - {model: M-CNN, sensors: "P",        mean: [65.44, 81.2, 47.1, 62.02],  std: [11.98, 10.63, 27.16, 16.2]}
    - {model: M-CNN, sensors: "D1,2,3",   mean: [56.17, 57.07, 89.3, 47.03], std: [1.96, 2.6, 10.39, 6.2]}
    - {model: M-CNN, sensors: "D1,2+P",   mean: [78.89, 80.84, 82.8, 78.53], std: [4.24, 5.86, 10.56, 4.48]}
    - {model: M-CNN, sensors: "D1,3+P",   mean: [74.83, 83.5, 70.3, 73.24],  std: [11.04, 5.84, 25.95, 13.98]}
    - {model: M-CNN, sensors: "D2,3+P",   mean: [79.17, 76.84, 89.7, 78.66], std: [5.33, 3.94, 8.55, 5.4]}
    - {model: M-CNN, sensors: "D1,2,3+P", mean: [80.39, 83.54, 80.9, 80.25], std: [5.73, 2.86, 13.09, 5.77]}
timing:
  raster_scan_s: 300        # "~5 min whatever the crack"
  planned_per_branch_s: 30  # "~30 s per branch"
online:
  modality1: {explorations: 100, nodes: 411,
              best_f1: {model: RF, sensors: "D1,2+P", f1: 93.50, recall: 89.56, precision: 97.90},
              best_recall: {model: M-CNN, sensors: "D1,2,3+P", recall: 99.30, precision: 86.51, f1: 92.48}}
  modality2: {explorations: 10, nodes: 54, rf_d123p: [100, 100, 100], rf_d12p: {recall: 100, precision: 97.62, f1: 98.80}}
  modality3: {explorations: 10, nodes: 33}
geometry_mre_percent: {length: 18, width: [20, 30], orientation: 15, branches: 9}
