scene: ../../../scenes/tube_bench.yaml
targets: 2
