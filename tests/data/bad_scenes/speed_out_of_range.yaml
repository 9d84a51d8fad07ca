belt:
  width: 0.4
  speed: 1.5
