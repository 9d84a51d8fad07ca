# The project's own gate for scenes/litchi_orchard.yaml (ctest CheckTest.ProjectGateOnTheDefaultScenes):
#   silbench check scenes/litchi_orchard.yaml --expect experiments/expectations/litchi_orchard.yaml --out DIR
# Two seeded trees of six clusters at 2.8 m, the pre-positioning of the large-FOV paper.
# Measured at commit fc7bc61: detected 1.0, paired 0.917, no mismatched pair, distance error
# mean 22.0 mm, max 58.6 mm, relative 0.78 % (12 clusters); fruits: 0.44 of the half-visible
# located, median error 9.4 mm. At ace2dcd (the coarse solver while settling): detected 1.0,
# paired 0.917, mean 21.4 mm, max 57.0 mm, relative 0.76 %; fruits 0.47, median 5.1 mm.
# The fruit tracking (one drive past a tree, 91 frames), measured when it came: MOTA 0.322,
# IDF1 0.504, MOTP 0.786, MT 0.20, ML 0.475 (40 fruits); ripe MOTA 0.280 (36), half-mature 0.772
# (4). The classical split merges fruits that overlap in the image, hence ripe < half-mature.
# With the cameras' error sources (issue 34; the ideal cameras: --set-file
# scenes/reference/litchi_ideal_cameras.yaml): detected 0.917, paired 0.833, mean 24.6 mm, max
# 57.3 mm, relative 0.87 %; fruits 0.41, median 11.3 mm; MOTA 0.194, IDF1 0.419, MOTP 0.750,
# ML 0.50, half-mature MOTA 0.27 (the colour threshold loses the yellow-green fruit in the
# imager's noise and the demosaicing's colour fringes; the rolling shutter shears the drive's
# frames; the exposure follows from frame to frame). The half-mature figure rests on 4 fruits.
# With the shipped learned model (issue 34, the default; the colour threshold: --set-file
# scenes/reference/litchi_classical_perception.yaml): detected 1.0, paired 0.917, mean 28.9 mm,
# max 64.8 mm, relative 1.03 %; fruits 0.45, median 8.2 mm; MOTA 0.707, IDF1 0.800, MOTP
# 0.825, ML 0.25, half-mature MOTA 0.84. The tracking bounds are set for the model.
# With the grown tree in the real look (issue 34 point 1, the default since; the reference:
# --set-file scenes/reference/litchi_reference_plants.yaml) and the model retrained on it:
# detected 0.917, paired 0.75, mean 60.5 mm, max 226 mm (one pair of a cluster behind leaves:
# the template caught the leaves in front), relative 2.1 %; fruits 0.44, median 8.1 mm; MOTA
# 0.555, IDF1 0.682, MOTP 0.777, ML 0.31, half-mature MOTA 0.81. The error bounds are widened
# for the leaves' tail; the colour threshold still fails the detection and tracking bounds.
views: 2
sequences: 1
checks:
  - {metric: detected_rate, cell: preposition, min: 0.75}
  - {metric: paired_rate, cell: preposition, min: 0.7}
  - {metric: mismatched_pairs, cell: preposition, max: 0}
  - {metric: abs_err_m_mean, cell: preposition, max: 0.08}
  - {metric: rel_err_mean, cell: preposition, max: 0.03}
  - {metric: abs_err_m_max, cell: preposition, max: 0.3}
  # The RGB-D fruit localisation over the two trees (camera 1.55 and 2.65 m from the crown).
  - {metric: fruit_located_rate_visible, cell: preposition, min: 0.25}
  - {metric: fruit_err_m_median, cell: preposition, max: 0.02}
  # ByteTrack at the paper's settings following the fruits of one drive.
  - {metric: mota, cell: fruit_track, min: 0.5}
  - {metric: idf1, cell: fruit_track, min: 0.65}
  - {metric: motp, cell: fruit_track, min: 0.75}
  - {metric: ml_fraction, cell: fruit_track, max: 0.45}
  - {metric: half_mature_mota, cell: fruit_track, min: 0.4}
