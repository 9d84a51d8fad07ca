bench: litchi
orchard:
  clusters: 40
