# silbench calibrate: the bench of experiment table5 (experiments/table5.yaml)
# fitted to trunk_seek_table5.csv over 9 cells, 50 targets per cell; objective 1.93 (uncalibrated 10.72).
# Use: silbench sweep EXPERIMENT --set-file calibrated.yaml (also silbench run and check).
set:
  perception.detector.error_model.enabled: true
  perception.detector.error_model.bias_x: 0.4825678011670522   # fitted in [-0.5, 0.5], bootstrap std 0.0101 over 20 refits
  perception.detector.error_model.blur_bias_x: -0.032214686053240765   # fitted in [-0.1, 0.1], bootstrap std 0.0119 over 20 refits
  perception.detector.error_model.noise_x: 0.18491168402777783   # fitted in [0, 0.3], bootstrap std 0.0461 over 20 refits
  perception.detector.error_model.miss: 0.2741905208333333   # fitted in [0, 0.3], bootstrap std 0.0113 over 20 refits
  perception.detector.error_model.miss_per_blur_px: 0.09444444444444444   # fitted in [0, 0.3], bootstrap std 0.00356 over 20 refits
