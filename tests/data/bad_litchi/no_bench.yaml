seed: 3
cluster:
  fruits_min: 3
