# The litchi benches' perception as it was before the learned fruit models (issue 34): colour
# thresholds in place of the shipped instance segmenter (assets/models/litchi_seg.onnx). Fruit
# tracking's detector finds the ripe red and the half-mature yellow regions and splits them fruit
# by fruit; pre-positioning closes red into one box per cluster and splits the RGB-D view's red
# regions into fruits; the picking bench's normal-vector method splits the cluster's region.
#
#   silbench fruit-track scenes/litchi_orchard.yaml --set-file scenes/reference/litchi_classical_perception.yaml ...
set:
  fruit_track.detector.kind: classical
  preposition.detector.kind: classical
  picking.segmenter.kind: classical
