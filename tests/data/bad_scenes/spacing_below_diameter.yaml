targets:
  count: 3
  spacing: 0.05
