bench: litchi
cluster:
  anchor: [0.0, -1.1, 1.40]
