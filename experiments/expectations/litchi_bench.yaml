# The project's own gate for scenes/litchi_bench.yaml (ctest ProjectGate*):
#   silbench check scenes/litchi_bench.yaml --expect experiments/expectations/litchi_bench.yaml --out DIR
# Six seeded clusters; the K-means/Harris method found 5/6, 3/6 within R2 (20 mm), mean 3D error
# 20.9 mm when this file was written (5/6, 4/6, 19.0 mm since stems and fruits collide;
# tests/experiments/picking_job_test.cc holds the same bounds).
clusters: 6
checks:
  - {metric: found_rate, cell: kmeans_harris, min: 0.66}
  - {metric: success_r2, cell: kmeans_harris, min: 0.33}
  - {metric: err_m_mean, cell: kmeans_harris, max: 0.03}
  # The fault-tolerant cut (scoring.second_cut_stroke): K-means/Harris picked 5/6 within two
  # cuts (4/6 the first time), the mid-line 6/6, the normals 3/6 (0.74, 0.63, 0.55 over 200).
  - {metric: picked_two_cuts, cell: kmeans_harris, min: 0.5}
  - {metric: picked_two_cuts, cell: normals, min: 0.33}
  - {metric: settled, cell: overall, min: 1.0}
  # RGB-D fruit localisation: 0.50 of the half-visible fruits located, median error 1.6 mm.
  - {metric: fruit_located_rate_visible, cell: overall, min: 0.35}
  - {metric: fruit_err_m_median, cell: overall, max: 0.01}
