scenery:
  props:
    - {shape: leaf, position: [0, 0.5, 0.2]}
