# The online experiment (notebook 60) with each sensor subset deciding online.
#   python -m cracklib batch notebooks/grids/online_sensors.yaml
name: online-sensors
notebook: 60_online_experiment
profile: quick
grid:
  online_sensors: ["P", "D1,2,3", "D1,2+P", "D1,3+P", "D2,3+P", "D1,2,3+P"]
