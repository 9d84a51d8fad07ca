belt:
  speed: 0.3
  length: 5.0
  speed: 0.5
