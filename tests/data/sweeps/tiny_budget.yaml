# The tiny sweep's cells at 7 cm with two variants: the error budget's smallest case.
name: tiny_budget
scene: ../../../scenes/tube_bench.yaml
seed: 11
targets: 1
quick_targets: 1
set:
  targets.first_x: -1.0
  targets.tube.diameter: 0.07
  camera.width: 212
  camera.height: 120
  camera.blur_subframes: 2
  perception.calibration.passes: 1
  perception.calibration.speed: 0.9
  perception.detector.min_area_px: 20
grid:
  belt.speed: [0.5, 0.9]
variants:
  all: {}
  no_blur: {camera.motion_blur: false}
reference: tiny_budget_reference.csv
