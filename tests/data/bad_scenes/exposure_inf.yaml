camera:
  exposure_ms: .inf
