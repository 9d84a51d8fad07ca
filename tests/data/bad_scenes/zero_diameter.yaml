targets:
  tube:
    diameter: 0
