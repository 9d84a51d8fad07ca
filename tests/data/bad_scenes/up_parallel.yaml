camera:
  position: [0.0, -0.6, 0.5]
  look_at: [0.0, -0.6, 0.0]
  up: [0.001, 0.0, 1.0]
