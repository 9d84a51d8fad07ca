bench: litchi
picking:
  sgbm_num_disparities: 100
