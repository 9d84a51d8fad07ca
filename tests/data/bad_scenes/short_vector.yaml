camera:
  position: [0.0, -0.9]
