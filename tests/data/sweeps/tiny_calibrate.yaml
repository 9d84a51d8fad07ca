# The tests' calibration case: 2 x 2 cells of four tubes each on a low-resolution camera, small
# enough to record in seconds; the tests make its reference table with the emulator itself.
name: tiny_calibrate
scene: ../../../scenes/tube_bench.yaml
seed: 13
targets: 4
quick_targets: 2
set:
  targets.first_x: -1.0
  targets.spacing: 0.5
  camera.width: 212
  camera.height: 120
  camera.blur_subframes: 2
  perception.calibration.passes: 1
  perception.calibration.speed: 0.9
  perception.detector.min_area_px: 20
grid:
  targets.tube.diameter: [0.07, 0.10]
  belt.speed: [0.3, 0.9]
