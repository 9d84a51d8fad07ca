targets:
  tube:
    mass: -1.0
