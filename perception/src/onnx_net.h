// What the ONNX detector and the ONNX segmenter share (internal to perception): loading a model
// with OpenCV DNN and one blank forward, and the letterboxed input of a frame.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

#include "silbench/core/errors.h"
#include "silbench/core/image.h"
#include "silbench/perception/onnx_detector.h"

namespace silbench::perception::onnx_net {

// The model of `c` loaded (CPU backend, OpenCV's threads set to c.threads), its unconnected
// outputs and what each gives on a blank input of c.input_size. InputError naming c.model:
// missing, unreadable, not ONNX, an op OpenCV cannot import, a forward that fails.
struct LoadedNet {
  cv::dnn::Net net;
  std::vector<std::string> outputs;
  std::vector<cv::Mat> blank_results;
};
LoadedNet Load(const OnnxDetectorConfig& c);

// An InputError about the model file.
InputError ModelError(const OnnxDetectorConfig& c, const std::string& why);

std::string DimsText(const std::vector<int>& dims);
std::vector<int> DimsOf(const cv::Mat& m);

// Reused from frame to frame (allocating them anew costs page faults every frame): the input
// image with its letterbox border, and the blob.
struct InputBuffers {
  cv::Mat input, blob;
  cv::Rect content;  // where the resized frame sits in `input`
};
// Puts `im` (RGB8) into `net`'s input as c says; returns where the image landed.
InputTransform SetInput(const ImageRgb8& im, const OnnxDetectorConfig& c, InputBuffers* buffers,
                        cv::dnn::Net* net);

bool Kept(const OnnxDetectorConfig& c, int class_id);
Box CentreBox(double cx, double cy, double w, double h);

}  // namespace silbench::perception::onnx_net
