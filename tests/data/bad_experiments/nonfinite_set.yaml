scene: ../../../scenes/tube_bench.yaml
targets: 2
set:
  camera.exposure_ms: .inf
grid:
  belt.speed: [0.3]
