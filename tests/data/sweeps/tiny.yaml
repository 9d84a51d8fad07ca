# A small, fast sweep for the tests: 3 x 3 cells of one tube each on a low-resolution camera.
name: tiny
scene: ../../../scenes/tube_bench.yaml
seed: 11
targets: 1
quick_targets: 1
set:
  targets.first_x: -1.0
  camera.width: 212
  camera.height: 120
  camera.blur_subframes: 2
  perception.calibration.passes: 1
  perception.calibration.speed: 0.9
  perception.detector.min_area_px: 20
grid:
  targets.tube.diameter: [0.04, 0.07, 0.10]
  belt.speed: [0.5, 0.7, 0.9]
reference: ../../../experiments/reference/trunk_seek_table5.csv
