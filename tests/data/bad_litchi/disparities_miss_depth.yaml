bench: litchi
stereo:
  position: [-0.055, -3.0, 1.30]
picking:
  sgbm_min_disparity: 256
