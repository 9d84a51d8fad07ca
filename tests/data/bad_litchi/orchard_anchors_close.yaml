bench: litchi
orchard:
  anchors: [[0.0, 2.0, 1.6], [0.1, 2.0, 1.6]]
stereo:
  position: [-0.055, -0.8, 1.45]
