bench: litchi
cluster:
  fruits_mn: 3
