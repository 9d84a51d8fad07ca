# silbench calibrate: the bench of experiment table5 (experiments/table5.yaml)
# fitted to trunk_seek_table5.csv over 9 cells, 50 targets per cell; objective 0.2543 (uncalibrated 10.72).
# Use: silbench sweep EXPERIMENT --set-file calibrated.yaml (also silbench run and check).
set:
  perception.detector.error_model.enabled: true
  perception.detector.error_model.bias_x: 0.7689404296875   # fitted in [0.6, 0.9], bootstrap std 0.0243 over 10 refits
  perception.detector.error_model.bias_px: -4.704663085937499   # fitted in [-8, -0.7], bootstrap std 0.571 over 10 refits
  perception.detector.error_model.blur_bias_x: -0.10468750000000002   # fitted in [-0.13, -0.08], bootstrap std 0.00026 over 10 refits
  perception.detector.error_model.score: 0.921779310438368   # fitted in [0.88, 0.98], bootstrap std 0.00725 over 10 refits
  perception.detector.error_model.score_per_blur_px: 0.09400305627893518   # fitted in [0.075, 0.115], bootstrap std 0.00141 over 10 refits
  perception.detector.error_model.score_noise: 0.15374721950954862   # fitted in [0.09, 0.19], bootstrap std 0.00236 over 10 refits
  perception.detector.error_model.miss: 0.019730642361111113   # fitted in [0, 0.084], bootstrap std 0.00243 over 10 refits
  perception.detector.error_model.score_drift: 0.19561934407552084   # fitted in [0.1, 0.21], bootstrap std 0.00355 over 10 refits
  perception.detector.error_model.score_drift_s: 0.75   # fitted in [0.5, 1], bootstrap std 1.17e-16 over 10 refits
