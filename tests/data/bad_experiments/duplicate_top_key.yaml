scene: ../../../scenes/tube_bench.yaml
targets: 2
grid:
  belt.speed: [0.3, 0.5]
targets: 3
