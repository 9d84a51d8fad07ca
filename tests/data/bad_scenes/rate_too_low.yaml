physics:
  rate_hz: 100
