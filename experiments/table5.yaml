# The paper's Table 5 (shared/papers/trunk_seek_test_bench_pta.txt, section 3.3): PTA trigger
# accuracy and localization error on the conveyor bench, tube diameter x belt speed.
#
#   silbench sweep experiments/table5.yaml --out out/table5            # full: 50 tubes per cell
#   silbench sweep experiments/table5.yaml --out out/table5_quick --quick
#
# Every cell is an independent closed-loop run of `scene` with the `set` values, the cell's grid
# values, `targets` tubes (targets.count) and its own seed, derived from `seed` and the cell key.
name: table5
description: >-
  Trunk-seek test bench, paper Table 5: tubes of 4, 7 and 10 cm at 0.3, 0.5 and 0.7 m/s,
  50 per cell at 1.5 m spacing, scored against the laser through-beams.
scene: ../scenes/tube_bench.yaml   # relative to this file
seed: 5                            # experiment seed; cell seeds derive from it and the cell key
targets: 50                        # tubes per cell, as on the bench
quick_targets: 5                   # with --quick
repeats: 1                         # independent runs per grid point (each its own seed)
set:                               # applied to every cell
  targets.spacing: 1.5             # m between tube centres
grid:                              # every combination; the first key varies slowest
  targets.tube.diameter: [0.04, 0.07, 0.10]   # m
  belt.speed: [0.3, 0.5, 0.7]                 # m/s
reference: reference/trunk_seek_table5.csv    # the paper's numbers, shown beside the results
# Other keys (see table5_detectors.yaml and table5_error_budget.yaml):
#   cells:    an explicit list of maps instead of `grid` (each setting the same keys)
#   paired:   grid keys left out of the cell seeds (cells differing only there share tubes, noise)
#   variants: named sets of overrides crossed with the grid as its first key `variant`, paired;
#             the report's error budget compares each with the first
