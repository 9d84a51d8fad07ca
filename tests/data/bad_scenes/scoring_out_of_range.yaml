scoring:
  min_visible_fraction: 1.5
