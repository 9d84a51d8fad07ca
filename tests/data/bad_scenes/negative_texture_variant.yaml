belt:
  texture_variant: -3
