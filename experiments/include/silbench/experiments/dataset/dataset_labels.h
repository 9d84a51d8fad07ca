// Labels from instance masks, exactly: every label's box is the tight box of its pixels in the
// mask that is written beside the image. Also COCO run-length encoding and the image
// augmentations of the trunk paper (§2.1.1), which keep the labels consistent.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "silbench/core/image.h"

namespace silbench::experiments {

// One thing to label: the mask pixels whose instance id is in `ids` (a cluster is the union of
// its fruits' ids).
struct LabelObject {
  int class_id = 0;
  int track_id = 0;                // MOTChallenge id (tube id, fruit number), 0: none
  std::vector<std::uint16_t> ids;  // instance ids in the mask
  // The whole projected silhouette in pixels, inside the image or not; 0 when unknown (then the
  // visible fraction is 1 when any pixel is visible).
  double full_area_px = 0.0;
};

enum class LabelStatus { kKept, kFlagged, kOccluded, kLowVisibility };
const char* LabelStatusName(LabelStatus s);

struct Label {
  LabelObject object;
  LabelStatus status = LabelStatus::kOccluded;
  int pixels = 0;                      // visible pixels in the mask
  double visible_fraction = 0.0;       // pixels / full_area_px, at most 1
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // tight box, pixel edges: columns x0 .. x1 - 1
  bool cut_by_border = false;          // the box touches the image border
  bool Written() const { return status == LabelStatus::kKept || status == LabelStatus::kFlagged; }
};

struct LabelPolicy {
  double min_visible_fraction = 0.1;
  int min_visible_pixels = 16;
  bool flag_low_visibility = false;  // keep and flag instead of dropping
};

// One Label per object, in the objects' order: an object without visible pixels is kOccluded;
// one below the thresholds is kLowVisibility (dropped) or kFlagged (kept).
// std::logic_error when one instance id is listed by more than three objects.
std::vector<Label> MakeLabels(const IdImage& mask, const std::vector<LabelObject>& objects,
                              const LabelPolicy& policy);

// The binary mask of `label` (pixels whose id is one of its ids) as COCO RLE: column-major run
// lengths starting with background, and the compressed string form pycocotools writes.
std::vector<std::uint32_t> MaskRuns(const IdImage& mask, const Label& label);
std::string CompressRle(const std::vector<std::uint32_t>& runs);
std::vector<std::uint32_t> DecompressRle(const std::string& counts);  // throws on bad input

// A grey rectangle pasted over the image (copy-cut), pixel edges.
struct CutRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int grey = 128;
};

// Augmentations, in place. Motion blur: a line kernel of `length_px` at `angle_deg` from the
// image x axis. Brightness: every sample times `factor`. Sharpen: the contour-enhancing
// convolution, centre 1 + 4 s and the 4-neighbours -s.
void MotionBlur(ImageRgb8* image, double length_px, double angle_deg);
void Brightness(ImageRgb8* image, double factor);
void Sharpen(ImageRgb8* image, double strength);
// Paints the rectangles into the image and clears them in the mask (what they hide is no
// longer visible, so labels made from the mask afterwards follow).
// Rectangles are clipped to the image; the mask must be the image's size (not checked).
void CopyCut(ImageRgb8* image, IdImage* mask, const std::vector<CutRect>& rects);

}  // namespace silbench::experiments
