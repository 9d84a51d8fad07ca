# The Slurm end-to-end test's sweep (tests/slurm/slurm_sweep_test.sh): 2 x 2 cells, each long
# enough (a few seconds) for a task to be cancelled while it runs.
name: slurm
scene: ../../../scenes/tube_bench.yaml
seed: 23
targets: 8
quick_targets: 1
set:
  targets.first_x: -1.0
  camera.width: 424
  camera.height: 240
  camera.blur_subframes: 2
  perception.calibration.passes: 1
  perception.calibration.speed: 0.9
  perception.detector.min_area_px: 40
grid:
  targets.tube.diameter: [0.05, 0.09]
  belt.speed: [0.3, 0.6]
reference: ../../../experiments/reference/trunk_seek_table5.csv
