scene: ../../../scenes/litchi_bench.yaml
targets: 2
grid:
  belt.speed: [0.3]
