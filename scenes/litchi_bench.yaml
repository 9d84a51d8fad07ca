# The litchi picking bench (papers 000-003 in shared/papers, rig facts in shared/reference/sensors.md):
# a fruit cluster hanging from a branch, released to settle under gravity, in front of a parallel
# stereo rig and a D435-like RGB-D camera. Every key is optional; the values below are the defaults.
# World frame: z up; the cameras look along +y at the cluster. SI units unless the name says so.
#
#   silbench picking scenes/litchi_bench.yaml --clusters 20 --out out/picking --images
bench: litchi
seed: 1
assets_dir: ../assets          # relative to this file

physics:
  rate_hz: 1000                # fixed step
  gravity: 9.81

cluster:                       # ranges [min, max] are sampled per cluster from its seed
  anchor: [0.0, 0.0, 1.40]     # where the branch holds the main stem
  fruits_min: 3                # 3 to 15 fruits (paper 001)
  fruits_max: 15
  fruit_diameter: [0.030, 0.040]   # m (3-4 cm)
  fruit_mass: [0.0214, 0.0318]     # kg (21.4-31.8 g)
  fruit_irregularity: 0.06     # relative spread of each fruit's three axes
  main_stem_length: [0.08, 0.14]   # anchor to the topmost fork
  main_stem_diameter: 0.004
  main_stem_segments: 5
  main_stem_tilt_deg: [20, 55] # grown at this angle from hanging straight down
  azimuth_deg: [-180, 180]     # of that tilt, about z
  primary_stalks_min: 2
  primary_stalks_max: 4
  stalk_length: [0.015, 0.035]
  stalk_diameter: 0.0025
  stalk_segments: 2
  stalk_spread_deg: [20, 50]
  pedicel_length: [0.005, 0.015]
  pedicel_diameter: 0.0015
  joint_stiffness: 0.5         # N m / rad at the main stem's diameter; scales with d^4
  joint_damping: 0.05          # N m s / rad, same scaling
  wood_density: 900            # kg/m^3
  picking_offset: 0.015        # P' is this far above the topmost fork, along the main stem
  leaves_min: 1
  leaves_max: 3
  leaf_length: [0.06, 0.11]
  fruit_color: [0.72, 0.16, 0.16]
  stem_color: [0.45, 0.41, 0.33]
  leaf_color: [0.20, 0.42, 0.16]
  branch_color: [0.40, 0.36, 0.30]
  color_variation: 0.08

settle:
  max_time: 12                 # s
  kinetic_energy: 5.0e-6       # J; settled when its mean over the last hold_time is below this
  hold_time: 0.2
  wind_force: 0.0              # N, std of a random horizontal force per fruit; 0 = off
  wind_time: 1.0               # s, gust correlation time
  wind_until: 2.0              # s, the wind stops then
  damping: 0.99                # Bullet damping of every body once the wind stopped (dynamic
                               #   relaxation: the same hanging pose, reached 3x sooner)
  solver_iterations: 100       # Bullet solver iterations per step for the final hold
  coarse_iterations: 20        # while the cluster still swings (0: solver_iterations throughout)
  refine_energy: 2.5e-4        # J; below this mean kinetic energy the full iterations take over
  breeze_iterations: 100       # while a breeze sways the settled cluster (fruit-track); fewer
                               #   soften the chains (20: the fruits sag ~2 cm, 50: ~5 mm)

stereo:                        # MV-EM200C pair, 16 mm lenses, parallel axes (papers 002/003)
  position: [-0.055, -1.0, 1.30]   # left camera; the right one is `baseline` to its right
  width: 1600
  height: 1200
  fx: 3636                     # px (16 mm / 4.4 um)
  fy: 3636
  baseline: 0.110
  error_rotation_deg: 0.0      # an extra mounting error of the right camera (a direction drawn
  error_translation: 0.0       #   once from the seed; m), on top of the tolerances
  # The cameras' error sources (docs/error_sources.md, "The litchi rigs' cameras"); `imaging:
  # ideal` is the camera before them (the render as lit plus rgb_noise_std; the reference of
  # scenes/reference/litchi_ideal_cameras.yaml).
  imaging: physical
  exposure_mode: auto          # auto | shutter_priority | manual (exposure_ms, gain)
  exposure_ms: 10.0
  gain: 1.0
  auto_exposure: {target: 0.4, tolerance: 0.05, min_ms: 0.02, max_ms: 16.0}
  imager:                      # a 1/1.8" CCD of 4.4 um pixels (ICX274 class)
    pixel_um: 4.4
    quantum_efficiency: 0.45
    full_well_e: 9000
    read_noise_e: 10
    f_number: 4.0
    lens_transmission: 0.9
    max_gain: 16
    noise: true
  psf_sigma_px: 0.5            # diffraction at f/4 and defocus over 0.9-1.1 m
  bayer: true                  # RGGB samples, bilinear demosaicing
  lens_distortion: true
  distortion: [-0.04, 0.0, 0.0, 0.0, 0.0]   # k1 k2 p1 p2 k3: -0.3 % at the corners
  reports_distortion: true
  rgb_noise_std: 0.0           # DN, extra Gaussian noise (the only noise if imaging: ideal)
  rolling_shutter_ms: 0        # global shutter (CCD)
  tolerances:                  # each camera as built, drawn once from the seed (std; clipped at 3)
    focal: 0.005               # relative
    principal_point_px: 8
    k1: 0.005
    decentering: 0.0002        # p1, p2
    rotation_deg: 0.1          # the right camera's mounting, about each axis
    translation_m: 0.0003
  calibration:                 # the lab's calibration routine: a checkerboard held at `poses`
    inner_cols: 9              #   poses about distance_m in front of the rig (inner corners:
    inner_rows: 6              #   one odd, one even), calibrated with OpenCV (stereoCalibrate)
    square_m: 0.02             # m: the board (0.24 x 0.18 m) fits the 0.44 m view at 1 m
    poses: 12
    distance_m: 1.0
    max_tilt_deg: 30
    flatness_m: 0.0005         # the board as made (std): its bow, m ...
    print_scale: 0.001         #   ... and its print's scale error

rgbd:                          # D435-like (sensors.md)
  position: [0.0, -0.6, 1.30]
  width: 1280
  height: 720
  hfov_deg: 69
  imaging: physical            # the colour imager, an OV2740 (1.4 um, rolling shutter)
  exposure_mode: auto
  exposure_ms: 10.0
  gain: 1.0
  auto_exposure: {target: 0.4, tolerance: 0.05, min_ms: 0.1, max_ms: 30.0}
  imager: {pixel_um: 1.4, quantum_efficiency: 0.6, full_well_e: 4500, read_noise_e: 2.5,
           f_number: 2.0, lens_transmission: 0.9, max_gain: 16, noise: true}
  psf_sigma_px: 0.6
  bayer: true
  lens_distortion: true
  distortion: [-0.0022, 0.0, 0.0, 0.0, 0.0]  # about 1 px at the corners ...
  reports_distortion: false    #   ... while a D435's colour stream reports zeros
  rgb_noise_std: 0.0
  rolling_shutter_ms: 25       # rows exposed one after another (seen when the camera moves)
  depth:
    noise: true
    model: stereo_matching     # iid: independent per pixel (the D455 model, as before)
    baseline: 0.050
    hfov_deg: 87
    subpixel: 0.08             # px, RMS_z = z^2 s / (f B)
    quantization: 0.001
    min_range: 0.28
    max_range: 10.0
    edge_jump: 0.05
    window_px: 9               # the matching window: the error's correlation length
    flying_fraction: 0.5       # far pixels at a depth edge given a depth between the surfaces
    dark_level: 4              # DN: black (every channel below) has no depth
    saturated_level: 250       # DN: saturated white (every channel at or above) has none

lighting:
  sun_direction: [0.3, 0.7, -1.0]
  sun_color: [0.85, 0.82, 0.78]
  ambient: [0.35, 0.36, 0.38]
background_color: [0.78, 0.80, 0.82]
look: real                     # real: fruits round, ovoid or heart-shaped with plated, mottled,
                               #   glossy skins (half-mature green with a red blush), a woody
                               #   rachis, textured ground and sky with the sun's disc (orchard);
                               #   reference: spheres in one colour, flat ground and sky, as before
                               #   (scenes/reference/litchi_reference_plants.yaml)
render:
  backend: auto                  # OpenGL: auto (EGL on a GPU, else OSMesa), osmesa or egl (docs/rendering.md)

picking:                       # the paper gives no constants; these are ours
  # The pixel constants below (circle_radius, hough_*, min_corner_distance, min_region_area) are
  # for a 35 mm fruit 127 px across (the stereo camera, fx 3636 px, at 1 m). `auto` scales them
  # to each camera's view of a cluster at cluster.anchor (1 for the stereo rig here, 0.43 for
  # the RGB-D camera); a number is one scale for both cameras (1: as written).
  pixel_scale: auto
  histogram_smoothing: 5       # bins; K-means starts at the two highest S-histogram peaks,
  peak_separation: 40          #   at least this many bins apart
  kmeans_iterations: 20
  kmeans_epsilon: 0.25
  min_region_area: 400         # px, the area threshold
  harris_block: 3
  harris_aperture: 3
  harris_k: 0.04
  harris_quality: 0.01         # corners above this fraction of the strongest
  max_corners: 200
  min_corner_distance: 3       # px
  stem_threshold: -1           # grey level binarising the stem; -1 = Otsu in the ROI
  hough_rho: 1                 # px
  hough_theta_deg: 1
  roi_width: 0.4               # stem ROI: 0.4 w x 0.3 h above the cluster box (paper 002)
  roi_height: 0.3
  circle_radius: 12            # px, R of the circle-distance function
  hough_threshold: 15
  hough_min_length: 12         # px
  hough_max_gap: 3
  canny_low: 50
  canny_high: 150
  midline_height: 0.75         # the mid-line rule: P 0.75 H above the box (paper 001: H/2..H)
  # The instance-mask method (--method normals; litchi_picking_point_yolact_fault_tolerance,
  # perception/picking/contour_normals.h): the cluster's fruit instances, their upper outline's
  # normals, projected onto a line above the box, the Shapiro-Wilk test for the type.
  normals_contour_step_px: 3   # px, the chord's half-length each normal is taken from
  normals_min_angle_deg: 45    # valid normals lie strictly between these (from +x, y up)
  normals_max_angle_deg: 135
  normals_min_whr: 0.8         # a fruit box lower than wide by this (or narrower) is occluded
  normals_line_height: 0.25    # the line P lies on, x H above the box (0.25 measured best here)
  normals_alpha: 0.05          # Shapiro-Wilk significance: below it, type B
  normals_min_normals: 8
  # The normals method's per-fruit masks (and pre-positioning's RGB-D fruits): a YOLOv8-seg /
  # YOLO11-seg model's instance masks (an ONNX export OpenCV 4.6 reads; with no model: the
  # shipped litchi model's fruits, assets/models/README.md), or `kind: classical`, the classical
  # split of the cluster's region. Your own, e.g.
  #   segmenter: {kind: onnx, model: fruit_seg.onnx, input_size: 640, classes: [0],
  #               conf_thresh: 0.25, nms_thresh: 0.7, mask_threshold: 0.5}
  segmenter:
    kind: onnx
    conf_thresh: 0.25
  # Which stereo calibration matching and triangulation use: `procedure` (the lab's routine on
  # the board of stereo.calibration: rectification and Q estimated by OpenCV, with its residual
  # errors) or `nominal` (the rig's ideal geometry, which knows no mounting error).
  stereo_calibration: procedure
  # The disparities searched, px: `auto` derives them from the scene's depth range (every depth
  # a cluster hanging from cluster.anchor can reach, seen from stereo.position; 320 + 208 px,
  # 0.76..1.25 m, here). A range that is set must contain the depths where P' can lie.
  sgbm_min_disparity: auto
  sgbm_num_disparities: auto   # a multiple of 16
  sgbm_block_size: 5
  sgbm_uniqueness_ratio: 10    # %
  sgbm_p1: 8                   # smoothness penalties on the grey images: P1 = 8 * block^2,
  sgbm_p2: 32                  #   P2 = 32 * block^2 (at most 32767)
  sgbm_disp12_max_diff: 1      # px, left-right check (paper 002)
  sgbm_speckle_window: 100
  sgbm_speckle_range: 2
  sgbm_pre_filter_cap: 63
  sgbm_mode: sgbm_3way         # sgbm_3way (4 stripes in parallel), sgbm, hh
  disparity_min_fraction: 0.5  # the window at the point must be half matched
  disparity_max_spread: 2.0    # px, and agree (median absolute deviation)
  disparity_window: 3          # px, half-size of the window read at the point
  r1: 0.010                    # m, ideal fault-tolerance radius around P'
  r2: 0.020                    # m, maximum
  type_b_offset: 0.10          # type B when P' is > 0.1 w off the box's mid-line
  second_cut_stroke: 0.010     # m: the end-effector's jaws (r1 around P) pick the cluster when
                               #   they close on the main stem; else it shears again, this far
                               #   from P towards P' (the YOLACT paper's D_end)
  fruit_radius_offset: 0.0175  # m, added to RGB-D depth on fruit (paper 001)
  rgbd_depth_band: 0.15        # m: RGB-D pixels off the fruits count as the stem when this close
                               #   to the cluster's depth; else P takes the cluster's depth
  # The RGB-D fruit localisation (litchi_drone_rgbd_detection): the fruit region split into fruits at the maxima
  # of its distance transform, each fruit's centre from its own depth plus fruit_radius_offset.
  fruit_min_radius_px: 5       # shallower maxima are noise of the outline
  fruit_min_separation_px: 10  # maxima closer than this are one fruit,
  fruit_merge_saddle: 0.9      #   and so are maxima joined this deep (x the shallower radius)
  fruit_max_fruits: 64
  fruit_max_hue_deg: 30        # a fruit's median hue is this close to red (leaves are not)
