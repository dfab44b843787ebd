// Where the pixels to ignore come from (paper III-D: surgical tools segmented by a CNN and
// removed before any tracking or detection; the original code's border and brightness
// filters): mask providers, each giving a CV_8UC1 mask with 255 on pixels to avoid, combined
// by union. The system dilates the union (SystemOptions::mask_margin).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "core/status.h"

namespace sdslam {

class MaskProvider {
 public:
  virtual ~MaskProvider() = default;
  virtual std::string name() const = 0;
  // `bgr`: the frame (8-bit grey, BGR or BGRA); `mask` is set to CV_8UC1 of its size.
  virtual Status Compute(const cv::Mat& bgr, cv::Mat* mask) = 0;
};

// The image's outer band (rows and columns from each side) and, with `dark_threshold` > 0,
// every pixel darker than it (an endoscope's black frame and corners).
struct BorderFilterOptions {
  int top = 0, bottom = 0, left = 0, right = 0;  // pixels, >= 0
  int dark_threshold = 0;                        // grey level in [0, 255]; 0: off
  bool Check(std::string* why) const;
};
std::unique_ptr<MaskProvider> MakeBorderFilter(const BorderFilterOptions& o);

// Specular highlights: pixels whose grey level is at least `threshold`.
struct BrightFilterOptions {
  int threshold = 240;  // [1, 255]
  bool Check(std::string* why) const;
};
std::unique_ptr<MaskProvider> MakeBrightFilter(const BrightFilterOptions& o);

// The tool segmenter: a small encoder-decoder (scripts/train_tool_segmenter.py) run by
// OpenCV's dnn module at a reduced resolution; its probability map is upsampled to the frame
// and thresholded.
struct CnnMaskOptions {
  // The model folder (model.onnx and model.yaml, docs/formats.md); empty: the shipped one.
  std::string model;
  // On the tool probability, (0, 1); 0: the model's own (model.yaml `threshold`, chosen on
  // validation frames by the training script; 0.5 when the file has none).
  double threshold = 0;
  bool Check(std::string* why) const;
};
// The network and its input size, loaded from a model folder; errors name the file.
struct ToolSegmenter {
  cv::dnn::Net net;
  int input_width = 0, input_height = 0;
  double threshold = 0.5;  // model.yaml `threshold`
  std::string path;        // model.onnx
};
Status LoadToolSegmenter(const std::string& dir, ToolSegmenter* out);
// The tool probability of every pixel of `bgr` (CV_32FC1, the frame's size).
cv::Mat ToolProbability(ToolSegmenter* s, const cv::Mat& bgr);
std::unique_ptr<MaskProvider> MakeCnnMask(ToolSegmenter segmenter, const CnnMaskOptions& o);

// The union of the providers' masks (empty when there are none).
Status CombinedMask(const std::vector<std::unique_ptr<MaskProvider>>& providers, const cv::Mat& bgr,
                    cv::Mat* mask);

}  // namespace sdslam
