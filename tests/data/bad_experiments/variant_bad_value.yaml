scene: ../../../scenes/tube_bench.yaml
grid:
  belt.speed: [0.3, 0.5]
variants:
  all: {}
  dark:
    lighting.illuminance_lux: -3
