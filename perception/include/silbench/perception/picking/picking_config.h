// The litchi picking stack as one config: the picking-point methods on the left image, stereo
// matching and the disparity read at the point, and the RGB-D path. Field names follow the keys
// of the litchi scene's `picking:` section (method fields as they are, sgbm_* and disparity_*
// prefixed), so Validate() reports those keys.
#pragma once

#include "silbench/perception/onnx_segmenter.h"
#include "silbench/perception/picking/contour_normals.h"
#include "silbench/perception/picking/fruit_instances.h"
#include "silbench/perception/picking/picking_point.h"
#include "silbench/perception/stereo/sgbm_matcher.h"

namespace silbench::perception {

// Which picking-point method runs (paper 003's K-means / Harris / Hough pipeline, or the simple
// mid-line rule it is measured against).
enum class PickingMethod { kKmeansHarris, kMidline, kNormals };
const char* PickingMethodName(PickingMethod method);  // kmeans_harris, midline, normals

// Which stereo calibration matching and triangulation use: the rig's nominal geometry (parallel,
// rectified, exact), or the estimate of the lab's calibration procedure (stereo_calibration.h).
enum class StereoCalibrationSource { kProcedure, kNominal };

// Where the normals method's per-fruit masks come from (picking.segmenter.kind).
enum class SegmenterKind { kClassical, kOnnx };
const char* StereoCalibrationSourceName(StereoCalibrationSource source);  // procedure, nominal

struct PickingConfig {
  KmeansHarrisConfig method;          // picking.<field>
  double midline_height = 0.75;       // the mid-line rule: P this many box heights above the box
  SgbmConfig sgbm;                    // picking.sgbm_<field>
  DisparitySamplingConfig disparity;  // picking.disparity_<field>
  StereoCalibrationSource stereo_calibration = StereoCalibrationSource::kProcedure;
  double fruit_radius_offset = 0.0175;  // m, added to RGB-D depth on fruit (paper 001: 3.5 cm / 2)
  FruitSplitConfig fruit_split{5.0, 10.0, 0.9, 64, 30.0};  // picking.fruit_<field>
  NormalsConfig normals;  // picking.normals_<field>: the instance-mask method (contour_normals.h)
  // The instance masks of the normals method: the classical split of the cluster's region
  // (SplitFruits), or a YOLOv8-seg model's masks (picking.segmenter, onnx_segmenter.h).
  SegmenterKind segmenter_kind = SegmenterKind::kOnnx;  // the shipped litchi model
  OnnxSegmenterConfig segmenter = DefaultSegmenter();
  double rgbd_depth_band = 0.15;  // m: RGB-D depth this close to the cluster's is the structure's
                                  // (structure_depth.h)
  // How much larger a fruit looks on each camera's image than where the method's pixel
  // constants are for (KmeansHarrisConfig::Scaled); the scene loader derives them.
  double stereo_pixel_scale = 1.0;
  // The segmenter's defaults: a 640 px input (the litchi models', and Ultralytics' default), a
  // fruit kept from a score of 0.25 (Ultralytics' predict default).
  static OnnxSegmenterConfig DefaultSegmenter() {
    OnnxSegmenterConfig s;
    s.net.input_size = 640;
    s.net.conf_thresh = 0.25;
    return s;
  }
  double rgbd_pixel_scale = 1.0;

  // ConfigError with the picking section's keys (sgbm_p1, fruit_min_radius_px, pixel_scale, ...).
  void Validate() const;
};

}  // namespace silbench::perception
