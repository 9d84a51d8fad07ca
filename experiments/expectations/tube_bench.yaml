# The project's own gate for scenes/tube_bench.yaml (CI runs it through ctest, test ProjectGate*):
#   silbench check scenes/tube_bench.yaml --expect experiments/expectations/tube_bench.yaml --out DIR
# Five tubes at the default 7 cm and 0.5 m/s. Measured at the commit that added this file: Ptrig 1,
# Err about 5 mm, T about 10 ms, no false triggers or id switches (BENCHMARKS / README).
targets: 5
checks:
  - {metric: ptrig, min: 1.0}          # every tube triggers
  - {metric: err_mean_m, max: 0.015}   # paper's bench: 6-42 mm; this sim: about 5 mm
  - {metric: t_mean_s, max: 0.03}
  - {metric: false_triggers, max: 0}
  - {metric: id_switches, max: 0}
  - {metric: frames_dropped, max: 0}
