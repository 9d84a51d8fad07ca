# The error budget of the emulated Table 5 bench (docs/error_sources.md): the Table 5 cells with
# every modelled error source on, then with one source off at a time, then with all off (the
# ideal camera, no shadows). The variants are paired: each runs the same tubes, placements and
# noise draws, so the report's error budget attributes the change of Err, T and Ptrig to the
# source.
#
#   silbench sweep experiments/table5_error_budget.yaml --out out/budget --quick   # ~7 min
#   silbench sweep experiments/table5_error_budget.yaml --out out/budget           # ~60 min
name: table5_error_budget
description: >-
  Table 5 of the trunk-seek bench with each modelled error source switched off in turn: exposure
  blur, shot and read noise, lens distortion, the tubes' shadows; and all of them off.
scene: ../scenes/tube_bench.yaml
seed: 5                            # table5.yaml's: the `all` cells are its cells
targets: 50
quick_targets: 5
set:
  targets.spacing: 1.5
grid:
  targets.tube.diameter: [0.04, 0.07, 0.10]   # m
  belt.speed: [0.3, 0.5, 0.7]                 # m/s
variants:                          # the first is the reference of the budget
  all: {}
  no_blur: {camera.motion_blur: false}
  no_noise: {camera.imager.noise: false}
  no_distortion: {camera.lens_distortion: false}
  no_shadows: {lighting.shadows: false}
  ideal: {camera.motion_blur: false, camera.imager.noise: false, camera.lens_distortion: false,
          lighting.shadows: false}
reference: reference/trunk_seek_table5.csv
