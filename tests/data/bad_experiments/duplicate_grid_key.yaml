scene: ../../../scenes/tube_bench.yaml
targets: 2
grid:
  belt.speed: [0.3, 0.5]
  belt.speed: [0.7]
