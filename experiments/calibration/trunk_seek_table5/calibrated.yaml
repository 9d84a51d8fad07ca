# silbench calibrate: the bench of experiment table5 (experiments/table5.yaml)
# fitted to trunk_seek_table5.csv over 9 cells, 50 targets per cell; objective 0.4992 (uncalibrated 10.72).
# Use: silbench sweep EXPERIMENT --set-file calibrated.yaml (also silbench run and check).
set:
  perception.detector.error_model.enabled: true
  perception.detector.error_model.bias_x: 0.7625039168766566   # fitted in [0.5, 1], bootstrap std 0.0316 over 10 refits
  perception.detector.error_model.bias_px: -4.974414774980495   # fitted in [-1e+01, 0], bootstrap std 0.841 over 10 refits
  perception.detector.error_model.blur_bias_x: -0.09629308105145812   # fitted in [-0.15, -0.05], bootstrap std 0.00192 over 10 refits
  perception.detector.error_model.score: 0.899485733059138   # fitted in [0.8, 1], bootstrap std 0.00209 over 10 refits
  perception.detector.error_model.score_per_blur_px: 0.10060570853097099   # fitted in [0.05, 0.15], bootstrap std 0.000152 over 10 refits
  perception.detector.error_model.score_noise: 0.11103098389963634   # fitted in [0, 0.2], bootstrap std 0.00164 over 10 refits
  perception.detector.error_model.miss: 0.03131675760582011   # fitted in [0, 0.2], bootstrap std 0.0136 over 10 refits
