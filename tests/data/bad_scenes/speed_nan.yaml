belt:
  speed: .nan
