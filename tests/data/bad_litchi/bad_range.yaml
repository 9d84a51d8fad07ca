bench: litchi
cluster:
  fruit_mass: [0.03, 0.02]
