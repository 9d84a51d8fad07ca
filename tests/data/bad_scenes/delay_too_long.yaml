beam_sensor:
  response_delay_ms: 12
