# A litchi tree in an orchard row, seen by the large-FOV stereo rig of the pre-positioning paper
# (shared/papers/litchi_stereo_prepositioning_large_fov_zh.txt: two 1600x1200 cameras, 16 mm
# lenses, 110 mm baseline, 2.5-3 m from the clusters). Several panicle-shaped clusters hang from
# the tree's bearing branches among compound leaves, with background trees, ground and sky; the
# sun casts the tree's shadow on the ground. Keys not given here take the litchi bench's defaults
# (scenes/litchi_bench.yaml lists them all).
#
#   silbench preposition scenes/litchi_orchard.yaml --views 5 --out out/preposition --images
bench: litchi
seed: 1
assets_dir: ../assets

cluster:                       # panicles: the axis forks on below the topmost fork
  fruits_min: 3
  fruits_max: 12
  main_stem_length: [0.05, 0.10]
  primary_stalks_min: 2
  primary_stalks_max: 3
  rachis_forks_min: 1          # further forks along the rachis, 1-2 lateral stalks each
  rachis_forks_max: 2
  rachis_length: [0.02, 0.05]
  half_mature_fraction: 0.15   # of the fruits: yellow-green, not yet red
  leaves_min: 0
  leaves_max: 2

orchard:
  tree: grown                  # grown: trunk, curving scaffolds, twigs, a dome crown of leaf
                               #   rosettes, clusters terminal on leafy shoots (litchi_tree.h);
                               #   sticks: poles and scattered leaves (the reference, as before)
  clusters: 6                  # drawn on the tree's front face, two cluster reaches apart
  crown_centre: [0.0, 2.0, 1.60]   # m: the middle of where the tree holds fruit
  crown_width: 1.0             # m (x); the view is 1.2 x 0.9 m at 2.8 m
  crown_height: 0.5            # m (z); clusters hang 0.1-0.25 m below
  crown_depth: 0.4             # m (y)
  trunk_diameter: 0.16
  compound_leaves: 140         # leaf groups of 2-4 leaflet pairs
  leaflet_pairs_min: 2
  leaflet_pairs_max: 4
  leaflet_length: [0.06, 0.11]
  front_leaf_fraction: 0.25    # of the groups hang in front of a cluster (occluders)
  background_trees: 6          # 3-9 m behind the tree
  ground_color: [0.36, 0.33, 0.24]
  sky_color: [0.72, 0.82, 0.92]
  wood_color: [0.36, 0.30, 0.24]

stereo:
  position: [-0.055, -0.8, 1.45]   # left camera: 2.8 m in front of the crown's middle
  calibration:                 # the board held at the working distance (paper: 2.5-3 m)
    square_m: 0.06
    distance_m: 2.5

lighting:                      # an orchard under the sun
  sun_direction: [0.4, 0.6, -1.0]
  sun_color: [0.95, 0.92, 0.85]
  ambient: [0.40, 0.42, 0.46]
  illuminance_lux: 20000
  shadows: true                # the tree and its clusters shade the ground

preposition:
  detector:                    # onnx: the shipped litchi model's clusters (class 2) when no
    kind: onnx                 #   model is named (assets/models/README.md), or your cluster
    conf_thresh: 0.3           #   detector's .onnx with model:; classical: red closed into
    # one region per cluster with the keys below (scenes/reference/litchi_classical_perception.yaml)
    hue_min: 170               # OpenCV hue 0..180, wrapping through 0
    hue_max: 12
    sat_min: 90
    sat_max: 255
    val_min: 35
    val_max: 255
    open_px: 3
    close_px: 15               # joins a cluster's fruits (~45 px each at 2.8 m)
    min_area_px: 400
    max_area_fraction: 0.2
    min_aspect: 0.2
    max_aspect: 5.0
  min_iou: 0.2                 # the paper's pairing threshold
  min_similarity: 0.5          # NCC of the best match
  row_slack: 2                 # px above and below the template's rows
  max_disparity: -1            # px; -1: anywhere to the left
  min_templates_px: 8
  max_correction_px: 32        # px the correction may move the first match (ours; leaves in the
                               #   box bias the first match by up to ~25 px at 2.8 m)
  match_iou: 0.3               # scoring: a left box is a true cluster's at this IoU
  # The RGB-D fruit localisation (litchi_drone_rgbd_detection): each view also puts the RGB-D
  # camera (rgbd.position's x and z) this far in front of the crown's middle, spread evenly
  # over the views, m; fruits are the red regions (detector's colour range) split one by one
  # (picking.fruit_*, scaled from the lab's 0.6 m), each at its own depth plus the radius.
  rgbd: true
  rgbd_distances: [1.0, 3.2]

# The tracking evaluation of the YOLACT fault-tolerance paper (§3.3, Tables 3 and 4):
#   silbench fruit-track scenes/litchi_orchard.yaml --sequences 3 --out out/fruit_track --images
# The RGB-D camera drives along the row past each seeded tree while its settled clusters sway in
# a breeze; the fruit detector runs on every frame and ByteTrack follows the fruits.
fruit_track:
  distance: 0.9                # m in front of the crown's middle (a 35 mm fruit: ~36 px)
  height: 1.45                 # m, the camera above the ground
  span: [-0.45, 0.45]          # m, the camera's x from..to around the crown's middle
  speed: 0.15                  # m/s along the row
  fps: 15                      # 6 s, 91 frames per sequence
  breeze: 0.01                 # N, gusts on each fruit (std), correlated over breeze_time
  breeze_time: 1.0             # s
  min_visibility: 0.25         # fruits less visible are distractors (neither hit nor miss)
  score_thresholds: [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]   # Table 3's rows
  detector:                    # onnx: the shipped litchi model's fruits (class 0 ripe, 1 half-
    kind: onnx                 #   mature) when no model is named, or your fruit detector with
    # model:; classical: ripe fruit in this red range (class 0), half-mature in half_mature's
    # (class 1), split fruit by fruit (scenes/reference/litchi_classical_perception.yaml)
    hue_min: 170
    hue_max: 12
    sat_min: 130               # the fruit ~200, the wood and the ground ~85
    sat_max: 255
    val_min: 35
    val_max: 255
    min_area_px: 30
    min_score: 0.05
    half_mature:
      enabled: true
      hue_min: 14
      hue_max: 32
      sat_min: 120
      sat_max: 255
      val_min: 60
      val_max: 255
      min_area_px: 30
      min_score: 0.05
    # error_model: {enabled: true, miss: 0.05, noise_px: 1.5, score_noise: 0.05}   (a learned
    #   detector's errors on top, perception.detector.error_model's keys)
  tracker:                     # the paper's: track threshold 0.5, buffer 30, match 0.5, area 10
    track_thresh: 0.5          # Table 4's; Table 3 sets it to each score threshold
    new_track_thresh: 0.6
    low_thresh: 0.1
    match_thresh: 0.5          # max 1 - IoU of the first association
    track_buffer: 30           # frames (at 30 fps; scaled to fps)
    min_box_area: 10           # px^2; smaller tracks are not output

dataset:                       # silbench dataset: one unit is a tree (all its clusters)
  camera: left                 # the large-FOV rig's left view (true depth)
  stem_class: true             # classes fruit, cluster, stem
  maturity_classes: false      # true: ripe_fruit, half_mature_fruit, cluster, stem (the shipped
                               #   litchi model's classes, assets/models/README.md)
  views_per_cluster: 8         # views of each settled tree, each randomised (a tree settles
                               #   once: 8 views, 2.8 images/s on 2 cores; 2 views, ~1 image/s)
  randomize:
    distractors:
      enabled: false           # boxes do not grow in orchards; the canopy occludes
