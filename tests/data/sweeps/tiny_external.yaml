# tiny.yaml's cells with an external stack in events mode (the tests' scripted client, whose
# output toggles every frame): each sweep worker starts its own client per pass.
name: tiny_external
scene: ../../../scenes/tube_bench_external_events.yaml
seed: 11
targets: 1
quick_targets: 1
set:
  targets.first_x: -1.0
  camera.width: 212
  camera.height: 120
  camera.blur_subframes: 2
  perception.calibration.passes: 1
  perception.calibration.speed: 0.9
  perception.external.command: [/usr/bin/python3, tests/dut/fault_client.py, --mode, events]
grid:
  belt.speed: [0.7, 0.9]
