# Table 5 with the detector as a grid key: the classical HSV detector and the learned one
# (assets/models/tube_yolo.onnx, trained on the bench's own images: assets/models/README.md)
# side by side, each beside the paper's numbers (its bench ran YOLOv8n).
#
#   silbench sweep experiments/table5_detectors.yaml --out out/table5_detectors
#   silbench sweep experiments/table5_detectors.yaml --out out/table5_detectors_quick --quick
name: table5_detectors
description: >-
  Trunk-seek test bench, paper Table 5, with two detectors: the classical colour threshold and
  the learned YOLO-style model (ONNX, OpenCV DNN). Tubes of 4, 7 and 10 cm at 0.3, 0.5 and
  0.7 m/s, 50 per cell at 1.5 m spacing, scored against the laser through-beams.
scene: ../scenes/tube_bench.yaml
seed: 5                            # table5.yaml's: its cells are the classical cells here
targets: 50
quick_targets: 5
repeats: 1
set:
  targets.spacing: 1.5
grid:                              # (the cell seeds leave out the `paired` keys)
  perception.detector.kind: [classical, onnx]
  targets.tube.diameter: [0.04, 0.07, 0.10]   # m
  belt.speed: [0.3, 0.5, 0.7]                 # m/s
paired: [perception.detector.kind]  # both detectors see the same tubes, belt and noise
reference: reference/trunk_seek_table5.csv
