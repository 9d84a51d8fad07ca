belt:
  speed: [0.5
  width: 0.4
