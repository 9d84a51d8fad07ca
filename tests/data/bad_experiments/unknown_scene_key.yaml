scene: ../../../scenes/tube_bench.yaml
targets: 2
grid:
  belt.speed: [0.3]
  belt.sped: [0.5]
