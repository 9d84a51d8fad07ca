scene: ../../../scenes/tube_bench.yaml
grid:
  belt.speed: [0.3, 0.5]
variants:
  all: {}
  slow: {belt.speed: 0.2}
