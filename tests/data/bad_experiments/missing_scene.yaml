scene: ../../../scenes/no_such_scene.yaml
targets: 2
grid:
  belt.speed: [0.3]
