# The litchi cameras as they were before their error sources (issue 34): a reference to measure
# what the error sources do. The stereo pair and the RGB-D colour camera render the scene as lit
# with 2 DN of Gaussian noise and nothing else (no exposure, imager noise, optics blur, lens or
# build tolerances), and the depth error is drawn independently per pixel.
#
#   silbench picking scenes/litchi_bench.yaml --set-file scenes/reference/litchi_ideal_cameras.yaml ...
set:
  stereo.imaging: ideal
  stereo.rgb_noise_std: 2.0
  rgbd.imaging: ideal
  rgbd.rgb_noise_std: 2.0
  rgbd.depth.model: iid
