# Notebook parameters per profile, used by `python -m cracklib suite --profile NAME`.
# `all` applies to every notebook; a notebook's own section overrides it.
# Only the parameters a notebook declares in its `parameters` cell are passed.
quick:
  all:
    seed: 0
    profile: quick
  10_image_processing:
    n_real_images: 3
    n_timing_repeats: 1
    n_held_out_crops: 30
    n_worst: 2
  20_path_planning:
    n_tiles_per_kind: 1
  30_emulated_acquisition:
    n_per_class: 20
  40_feature_extraction:
    n_per_class: 20
    sweep_max_per_family: 1
    cv_folds: 3
  50_model_training:
    n_per_class: 20
    n_data_seeds: 2
    n_seeds_rf: 2
    n_seeds_cnn: 1
    epochs: 2
  60_online_experiment:
    n_per_class: 20
    epochs: 2
    n_train_scenes: 128
    n_test_scenes: 10
    detector_epochs: 5
    detector_lr: 0.003
    detector_batch_size: 2
    n_orientations: 1
    n_multi: 1
    n_occluded: 1
    n_painted: 1
  70_geometry_mre:
    n_per_class: 20
    epochs: 2
paper:
  all:
    seed: 0
    profile: paper
  10_image_processing:
    n_real_images: 12
    n_timing_repeats: 5
  20_path_planning:
    n_tiles_per_kind: 3
  30_emulated_acquisition:
    n_per_class: 150
  40_feature_extraction:
    n_per_class: 150
    sweep_max_per_family: 0
    cv_folds: 5
  50_model_training:
    n_per_class: 150
    n_data_seeds: 5
    n_seeds_rf: 10
    n_seeds_cnn: 3
    epochs: 50
  60_online_experiment:
    n_per_class: 150
    epochs: 50
    n_train_scenes: 400
    n_test_scenes: 60
    detector_epochs: 10
    detector_lr: 0.002
    n_orientations: 10
    n_multi: 10
    n_occluded: 10
    n_painted: 10
  70_geometry_mre:
    n_per_class: 150
    epochs: 50
