targets:
  tube:
    y: 0.19
    diameter: 0.10
