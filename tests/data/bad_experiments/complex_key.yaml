scene: ../../../scenes/tube_bench.yaml
targets: 2
grid:
  ? [belt.speed, camera.fps]
  : [0.3]
