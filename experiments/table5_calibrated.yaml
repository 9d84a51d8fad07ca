# The paper's Table 5 on the calibrated bench and on the physics-only bench, side by side: the
# main job of scripts/quickstart.sh. `calibrated` is the default bench with the empirical detector
# error model fitted to Table 5 (experiments/calibration/trunk_seek_table5/, README there);
# `physics_only` is the same bench without it (what physics and datasheets give: every camera
# error source of docs/error_sources.md, no fitted term). The variants are paired: both run the
# same tubes, placements and noise, so the report's comparison per cell is what calibration adds.
#
#   silbench sweep experiments/table5_calibrated.yaml --out out/table5           # 50 tubes a cell
#   silbench sweep experiments/table5_calibrated.yaml --out out/table5_quick --quick
name: table5_calibrated
description: >-
  Trunk-seek test bench, paper Table 5 (tubes of 4, 7 and 10 cm at 0.3, 0.5 and 0.7 m/s, 50 per
  cell at 1.5 m spacing) on the bench calibrated to it and on the physics-only bench.
scene: ../scenes/tube_bench.yaml
seed: 5                            # table5.yaml's: the physics_only cells are its cells
targets: 50
quick_targets: 5
set:
  targets.spacing: 1.5
grid:
  targets.tube.diameter: [0.04, 0.07, 0.10]   # m
  belt.speed: [0.3, 0.5, 0.7]                 # m/s
variants:                          # the first is the reference of the report's comparison
  calibrated: {set_file: calibration/trunk_seek_table5/calibrated.yaml}
  physics_only: {}
reference: reference/trunk_seek_table5.csv
