# The default tube trigger bench (tube_bench.yaml, key for key) with tools/dut/onnx_detections.py
# (the shipped YOLO model run with Python OpenCV, detections mode)
# as the device under test: the bench starts it, streams it each processed frame over stdin and
# reads its answers (docs/dut_protocol.md). Run it with
#   build/experiments/silbench run scenes/tube_bench_external.yaml --out out/external
# Only perception.stack and perception.external differ from tube_bench.yaml (a test checks).
# The trunk/tube trigger bench of shared/papers/trunk_seek_test_bench_pta.txt §2.3:
# a conveyor (0..1 m/s, encoder) carries vertical tissue tubes at 1.5 m intervals in +x past a
# RealSense D455 at the side of the belt; an A0620 laser through-beam pair spans the belt in the
# camera's optical-axis plane (x = 0). Units are SI unless a key says otherwise (_ms, _deg, _hz).
seed: 1
assets_dir: ../assets          # relative to this file

physics:
  rate_hz: 1000                # fixed step (>= 240)
  gravity: 9.81

belt:
  length: 5.0                  # m, centred on x = 0, moving towards +x
  width: 0.4
  thickness: 0.2               # a thick belt box keeps Bullet stable in float
  top_z: 0.75                  # belt surface height
  speed: 0.5                   # m/s set point, 0..1
  ramp_time: 2.0               # s, smooth start (an instant start tips tall tubes)
  ripple_amplitude: 0.0        # m/s
  ripple_frequency: 2.0        # Hz
  friction: 0.9
  restitution: 0.0
  color: [0.22, 0.22, 0.23]    # rubber belt surface (moves)
  frame_color: [0.55, 0.57, 0.60]  # the conveyor's frame under it (static)
  asset: belt.gltf
  texture_tile: 0.25           # m of belt per texture repeat

encoder:
  pulses_per_metre: 10000
  window: 0.05                 # s; resolution = 1 / (pulses_per_metre * window) = 2 mm/s

targets:
  count: 10
  spacing: 1.5                 # m between tube centres
  spacing_jitter: 0.02         # m, hand placement: each tube +-1 cm
  first_x: -2.0                # m, belt coordinate of the first tube at t = 0
  friction: 0.8
  asset: tube.gltf
  tube:                        # tissue tube (4 / 7 / 10 cm in the paper)
    y: 0.0
    diameter: 0.07
    height: 0.30
    mass: 0.08
    color: [0.80, 0.70, 0.52]

beam_sensor:
  x: 0.0                       # beam plane, parallel to the camera's optical axis
  response_delay_ms: 5.0       # A0620: < 10 ms
  jitter_ms: 0.5
  debounce_ms: 2.0             # output switches once the beam state held this long
  overhang: 0.1
  beams:                       # heights above the belt surface, 20 mm apart
    - {z: 0.10}
    - {z: 0.12}

camera:                        # RealSense D455 RGB with aligned depth
  position: [0.0, -0.9, 0.92]
  look_at: [0.0, 0.0, 0.88]
  up: [0.0, 0.0, 1.0]
  width: 848
  height: 480
  hfov_deg: 90.0
  fps: 30
  first_frame_time: 2.0        # s, the end of the belt ramp
  # Exposure (docs/error_sources.md): the auto exposure meters each frame and sets exposure
  # then gain to hold the mean level at its target; shutter_priority fixes exposure_ms and sets
  # the gain; manual takes exposure_ms and gain.
  exposure_mode: auto
  exposure_ms: 8.0             # manual and shutter_priority
  gain: 1.0                    # manual
  auto_exposure:
    target: 0.4                # mean level, fraction of full scale
    tolerance: 0.05            # relative error the AE lets stand
    min_ms: 0.02               # OV9782 AE limits; 30 ms with 50 Hz anti-banding
    max_ms: 30.0
  imager:                      # D455 RGB: OmniVision OV9782, 3 um global-shutter pixels
    pixel_um: 3.0
    quantum_efficiency: 0.6
    full_well_e: 10000
    read_noise_e: 4.0
    f_number: 2.0
    lens_transmission: 0.9
    max_gain: 16
    noise: true                # shot + read noise
  # Lens distortion, Brown-Conrady [k1, k2, p1, p2, k3] (OpenCV's order): a D455 colour stream's
  # factory coefficients (librealsense issue 9551). The frames are formed through it and the
  # reported intrinsics carry it; perception.undistort says whether the stack undistorts.
  lens_distortion: true
  distortion: [-0.0565, 0.0682, 0.00037, 0.00069, -0.0218]
  motion_blur: fast            # fast (one render: docs/error_sources.md), integrate (sub-frames,
                               #   the reference), true (= fast) or false
  blur_subframes: 8            # at most; fewer when the belt moves less than
  blur_max_step_px: 0.5        #   this many pixels between sub-frames
  rgb_noise_std: 0.0           # DN, extra additive noise on top of the imager's
  near: 0.05
  far: 20.0
  depth:
    noise: true
    baseline: 0.095
    hfov_deg: 87.0
    subpixel: 0.08             # px
    quantization: 0.001        # m
    min_range: 0.4
    max_range: 6.0
    edge_jump: 0.05

lighting:
  sun_direction: [0.3, 0.7, -1.0]   # light travels away from the camera side
  sun_color: [0.85, 0.82, 0.78]
  ambient: [0.35, 0.36, 0.38]
  illuminance_lux: 500         # a lit lab (EN 12464-1); sets the exposure and the noise
  shadows: true                # the tubes' hard shadows on the belt, floor and wall

scenery:
  floor: true
  floor_color: [0.45, 0.44, 0.42]
  wall: true
  wall_y: 1.6
  wall_color: [0.72, 0.74, 0.76]
  box_asset: box.gltf

render:
  backend: auto                # OpenGL: auto (EGL on a GPU, else OSMesa), osmesa or egl (docs/rendering.md)

perception:                    # the stack under test and the edge device running it
  stack: external              # builtin (detector, tracker, trigger below) or external
  external:                    # the device under test as a process (docs/dut_protocol.md)
    command: [/usr/bin/python3, tools/dut/onnx_detections.py, --model, assets/models/tube_yolo.onnx]
    working_dir: ..            # relative to this file: the repository root
    mode: detections           # its detections; the tracker and trigger below run on them
    timing: modelled           # modelled (perception.device) or measured (the client's wall time)
    timeout_ms: 5000           # per frame
    startup_timeout_ms: 60000  # the handshake: Python imports OpenCV and loads the model
  undistort: false             # true: frames undistorted with the camera's coefficients first
  detector:
    kind: classical            # classical (HSV thresholds) or onnx (a YOLO model)
    # classical: colour segmentation in HSV (OpenCV ranges: H 0..180, S/V 0..255)
    hue_min: 8
    hue_max: 30
    sat_min: 35
    sat_max: 135
    val_min: 45
    val_max: 255
    open_px: 3
    close_px: 5
    min_area_px: 150
    max_area_fraction: 0.5
    min_aspect: 0.05
    max_aspect: 3.0
    min_score: 0.05
    depth_gating: false
    min_depth: 0.3
    max_depth: 3.0
    # onnx: a YOLOv8/YOLO11 ([1, 4+C, N]) or YOLOv5 ([1, N, 5+C]) export run with OpenCV DNN
    # (a stock Ultralytics export: convert it first with tools/onnx_for_opencv.py)
    # model: my_model.onnx     # relative to this file; default: assets/models/tube_yolo.onnx
    input_size: 320            # the model's imgsz (square, a multiple of 32)
    classes: []                # class ids kept; [] = all
    conf_thresh: 0.1           # ByteTrack's low bucket starts at 0.1
    nms_thresh: 0.7            # per-class NMS IoU (Ultralytics' predict default)
    max_detections: 300
    resize: letterbox          # letterbox (as Ultralytics) or stretch
    layout: auto               # auto (from the output shape), v8 or v5
    threads: 1                 # OpenCV threads (one per sweep worker)
    error_model:               # an empirical detector's errors on top (docs/error_sources.md)
      enabled: false
      bias_x0: 0.0             # edge bias, outward +: x edges in box widths, y in heights
      bias_x1: 0.0
      bias_y0: 0.0
      bias_y1: 0.0
      bias_x: 0.0              # both x edges (a width error), box widths
      bias_px: 0.0             #   + pixels
      blur_bias_x: 0.0         #   + box widths per pixel of blur (v * exposure * fx / z)
      score: 0.0               # confidence on a sharp object (0: the detector's own) ...
      score_per_blur_px: 0.0   #   ... lowered per pixel of blur ...
      score_noise: 0.0         #   ... and jittered per frame (std) ...
      score_drift: 0.0         #   ... and drifting (std), correlated over ...
      score_drift_s: 0.5       #   ... this many seconds (one object's persistent difficulty)
      noise_x: 0.0             # per-frame edge noise std: fraction of the box size ...
      noise_y: 0.0
      noise_px: 0.0            #   ... plus pixels
      miss: 0.0                # miss probability: base
      miss_per_blur_px: 0.0    #   + per pixel of blur (v * exposure * fx / z)
      miss_at_border: 0.0      #   + when the box touches the image border
      false_positives: 0.0     # false boxes per frame (Poisson mean)
      false_positive_min_px: 20
      false_positive_max_px: 120
      false_positive_min_score: 0.1
      false_positive_max_score: 0.6
  tracker:                     # ByteTrack's defaults (yolox/tracker, tools/track.py) ...
    track_thresh: 0.5
    low_thresh: 0.1
    new_track_thresh: 0.6
    match_thresh: 0.8
    second_match_thresh: 0.5
    unconfirmed_match_thresh: 0.7
    track_buffer: 30
    fuse_score: false          # ... but this is its MOT20 setting: the demo and track.py fuse
    compat: silbench           # silbench (time-aware) or reference (ByteTrack's code exactly): docs/tracker.md
  trigger:
    line: []                   # [ax, ay, bx, by] px; [] = vertical through the image centre
    box: kalman                # kalman or detection
  device:                      # Jetson Orin NX running the stack (paper 004)
    latency_ms: 32.5
    jitter_ms: 0.0
    budget_ms: 33.3
  calibration:                 # fixed-latency calibration passes (§2.3)
    passes: 3
    speed: 0.3
