scene: ../../../scenes/tube_bench.yaml
targets: 2
grids:
  belt.speed: [0.3]
