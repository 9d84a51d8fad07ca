bench: litchi
orchard:
  anchors: [[0.0, 2.0, 1.6], [0.5, 2.0]]
