scene: ../../../scenes/tube_bench.yaml
grid:
  belt.speed: [0.3, 0.5]
paired: [belt.speed, targets.tube.diameter]
