scene: ../../../scenes/tube_bench.yaml
targets: 0
grid:
  belt.speed: [0.3]
