# silbench calibrate: the bench of experiment table5 (experiments/table5.yaml)
# fitted to trunk_seek_table5.csv over 9 cells, 50 targets per cell; objective 0.2471 (uncalibrated 10.69).
# Use: silbench sweep EXPERIMENT --set-file calibrated.yaml (also silbench run and check).
set:
  perception.detector.error_model.enabled: true
  perception.detector.error_model.bias_x: 0.7678051966688257   # fitted in [-0.5, 1], bootstrap std 0.0382 over 10 refits
  perception.detector.error_model.bias_px: -5.425909368957377   # fitted in [-3e+01, 3e+01], bootstrap std 1.6 over 10 refits
  perception.detector.error_model.blur_bias_x: -0.0952055309347349   # fitted in [-0.2, 0.2], bootstrap std 0.000959 over 10 refits
  perception.detector.error_model.score: 0.9582510609567901   # fitted in [0, 1], bootstrap std 0.00503 over 10 refits
  perception.detector.error_model.score_per_blur_px: 0.05555555555555558   # fitted in [0, 1], bootstrap std 0.00703 over 10 refits
  perception.detector.error_model.score_noise: 0.39926142939814824   # fitted in [0, 0.5], bootstrap std 0.0133 over 10 refits
  perception.detector.error_model.miss: 0.032303674768518545   # fitted in [0, 1], bootstrap std 0.00725 over 10 refits
  perception.detector.error_model.score_drift: 0.43416956018518515   # fitted in [0, 0.5], bootstrap std 0.00171 over 10 refits
  perception.detector.error_model.score_drift_s: 1.6750000000000003   # fitted in [0.01, 1e+01], bootstrap std 0.00395 over 10 refits
