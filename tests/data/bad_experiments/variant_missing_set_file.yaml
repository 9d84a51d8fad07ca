scene: ../../../scenes/tube_bench.yaml
grid:
  belt.speed: [0.3, 0.5]
variants:
  calibrated: {set_file: no_such_calibration.yaml}
  physics_only: {}
