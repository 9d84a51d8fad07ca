seed: 3
belt:
  length: 5.0
  sped: 0.5
