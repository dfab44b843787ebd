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
// OpenCV's dnn module at a reduced resolution; its probability map is upsampled to the frame,
// refined by a guided filter with the frame's colour (or grey: model.yaml `refine_guide`) image
// as the guide (the network's edges are a few frame pixels wide; the image's are sharp), and
// thresholded. The filter is He and Sun's fast form: its coefficients computed at about 320
// pixels wide (the frame subsampled by RefineSubsampling) and upsampled, the output a I + b at
// the frame's size; the radius is given in pixels of a 640-wide frame and scaled
// (RefineRadiusAtWorkingSize).
struct CnnMaskOptions {
  // The model folder (model.onnx and model.yaml, docs/formats.md); empty: the shipped one.
  std::string model;
  // On the tool probability, (0, 1); 0: the model's own (model.yaml `threshold`, chosen on
  // validation frames by the training script; 0.5 when the file has none).
  double threshold = 0;
  // The guided filter's radius in pixels of a 640-wide frame; -1: the model's own (model.yaml
  // `refine_radius`, 0 when the file has none), 0: off.
  int refine_radius = -1;
  // Surgical tools enter the view from its edge: only the mask's components (8-connected)
  // that come within this many pixels of the frame's edge are kept (KeepEdgeComponents), so
  // that blobs the network takes inside the tissue are dropped; -1: every component kept.
  int edge_margin = 2;
  bool Check(std::string* why) const;
};
// The components of `mask` (CV_8UC1, nonzero = masked; 8-connected) that have a pixel within
// `margin` pixels of the image's edge, the others cleared; in place.
void KeepEdgeComponents(int margin, cv::Mat* mask);
// The guided filter's images, kept from frame to frame: allocating them anew for every frame
// costs more than the filter (fresh pages, a page fault each).
struct GuidedFilterWork {
  cv::Mat mean_i, mean_p, cov_ip, var_i, a, b, t1, t2;  // at the filter's resolution
  cv::Mat guide, guide_small, p_small, a_full, b_full;
  // The colour form's: the guide's channels, their means, their covariances with p and with
  // each other (xx, xy, xz, yy, yz, zz), and the coefficients of each channel.
  cv::Mat ch[3], mean_c[3], cov_cp[3], cov_cc[6], a_c[3], a_avg[3];
  cv::Mat colour, colour_small, coeffs_small, coeffs_full;  // coeffs: a (3 channels) and b
};
// The network and its input size, loaded from a model folder; errors name the file.
struct ToolSegmenter {
  cv::dnn::Net net;
  int input_width = 0, input_height = 0;
  double threshold = 0.5;    // model.yaml `threshold`
  int refine_radius = 0;     // model.yaml `refine_radius` (0: no refinement)
  double refine_eps = 1e-4;  // model.yaml `refine_eps`: the filter's regulariser, > 0
  // model.yaml `refine_guide`: `grey` (the default) or `colour` (the three channels of the
  // frame, He, Sun and Tang's colour form: edges between colours of one grey level kept too).
  bool refine_colour = false;
  std::string path;  // model.onnx
  GuidedFilterWork work;
};
Status LoadToolSegmenter(const std::string& dir, ToolSegmenter* out);
// He, Sun and Tang's guided filter: `p` (CV_32FC1) filtered with the edges of `guide` (CV_32FC1,
// same size): in every (2r+1)^2 window the output is a linear function a I + b of the guide
// fitted to p by least squares with regulariser eps on a, the coefficients averaged over the
// windows covering each pixel. Where p is a linear function of the guide it is kept as it is.
cv::Mat GuidedFilter(const cv::Mat& guide, const cv::Mat& p, int r, double eps);
// Its coefficients a and b, each averaged over the windows covering a pixel, into work->t1 and
// work->t2 (the output is t1 I + t2), with `work`'s images reused.
void GuidedFilterCoefficients(const cv::Mat& guide, const cv::Mat& p, int r, double eps,
                              GuidedFilterWork* work);
// The colour form: `guide` CV_32FC3, in each window p fitted as a linear function a . I + b
// of the three channels, a = (cov(I) + eps U)^-1 cov(I, p). Its coefficients, each averaged
// over the windows covering a pixel, into work->a_avg[0..2] and work->t2.
cv::Mat GuidedFilterColour(const cv::Mat& guide, const cv::Mat& p, int r, double eps);
void GuidedFilterCoefficientsColour(const cv::Mat& guide, const cv::Mat& p, int r, double eps,
                                    GuidedFilterWork* work);
int RefineSubsampling(int frame_width);                          // max(1, width / 320)
int RefineRadiusAtWorkingSize(int radius_640, int frame_width);  // >= 1
// The tool probability of every pixel of `bgr` (CV_32FC1, the frame's size, in [0, 1]).
cv::Mat ToolProbability(ToolSegmenter* s, const cv::Mat& bgr);
std::unique_ptr<MaskProvider> MakeCnnMask(ToolSegmenter segmenter, const CnnMaskOptions& o);

// The union of the providers' masks (empty when there are none).
Status CombinedMask(const std::vector<std::unique_ptr<MaskProvider>>& providers, const cv::Mat& bgr,
                    cv::Mat* mask);

}  // namespace sdslam
