scene: ../../../scenes/tube_bench.yaml
targets: 2
grid:
  belt.speed: [0.3]
cells:
  - {belt.speed: 0.5}
