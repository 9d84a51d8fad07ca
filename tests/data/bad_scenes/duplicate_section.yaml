belt:
  speed: 0.3
camera:
  fps: 30
belt:
  speed: 0.5
