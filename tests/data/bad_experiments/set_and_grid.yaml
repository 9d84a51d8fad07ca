scene: ../../../scenes/tube_bench.yaml
targets: 2
set:
  belt.speed: 0.5
grid:
  belt.speed: [0.3]
