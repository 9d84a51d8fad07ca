scene: ../../../scenes/tube_bench.yaml
targets: 2
cells:
  - {belt.speed: 0.3}
  - {targets.tube.diameter: 0.04}
