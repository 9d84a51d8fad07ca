belt:
  speed: fast
