scenery:
  props:
    - {position: [0, 0.5, 0.2], size: [0.2, 0, 0.2]}
