#include "slam/masking/masks.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>
#include <opencv2/imgproc.hpp>

#include "core/check.h"

namespace sdslam {

namespace {

cv::Mat Gray(const cv::Mat& img) {
  if (img.channels() == 1) return img;
  cv::Mat g;
  cv::cvtColor(img, g, img.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

cv::Mat Bgr(const cv::Mat& img) {
  if (img.channels() == 3) return img;
  cv::Mat c;
  cv::cvtColor(img, c, img.channels() == 4 ? cv::COLOR_BGRA2BGR : cv::COLOR_GRAY2BGR);
  return c;
}

Status CheckImage(const cv::Mat& img, const std::string& who) {
  if (img.empty() || img.depth() != CV_8U ||
      (img.channels() != 1 && img.channels() != 3 && img.channels() != 4))
    return Status::Error(who + ": expected an 8-bit grey, BGR or BGRA image");
  return Status::Ok();
}

class BorderFilter : public MaskProvider {
 public:
  explicit BorderFilter(const BorderFilterOptions& o) : o_(o) {}
  std::string name() const override { return "border"; }
  Status Compute(const cv::Mat& img, cv::Mat* mask) override {
    SDSLAM_RETURN_IF_ERROR(CheckImage(img, name()));
    *mask = cv::Mat(img.size(), CV_8UC1, cv::Scalar(255));
    const int x0 = std::min(o_.left, img.cols), x1 = std::max(x0, img.cols - o_.right);
    const int y0 = std::min(o_.top, img.rows), y1 = std::max(y0, img.rows - o_.bottom);
    (*mask)(cv::Rect(x0, y0, x1 - x0, y1 - y0)).setTo(0);
    if (o_.dark_threshold > 0) {
      cv::Mat dark;
      cv::compare(Gray(img), o_.dark_threshold, dark, cv::CMP_LT);
      *mask |= dark;
    }
    return Status::Ok();
  }

 private:
  BorderFilterOptions o_;
};

class BrightFilter : public MaskProvider {
 public:
  explicit BrightFilter(const BrightFilterOptions& o) : o_(o) {}
  std::string name() const override { return "bright"; }
  Status Compute(const cv::Mat& img, cv::Mat* mask) override {
    SDSLAM_RETURN_IF_ERROR(CheckImage(img, name()));
    cv::compare(Gray(img), o_.threshold, *mask, cv::CMP_GE);
    return Status::Ok();
  }

 private:
  BrightFilterOptions o_;
};

class CnnMask : public MaskProvider {
 public:
  CnnMask(ToolSegmenter s, const CnnMaskOptions& o) : s_(std::move(s)), o_(o) {}
  std::string name() const override { return "cnn"; }
  Status Compute(const cv::Mat& img, cv::Mat* mask) override {
    SDSLAM_RETURN_IF_ERROR(CheckImage(img, name()));
    const cv::Mat p = ToolProbability(&s_, img);
    cv::compare(p, o_.threshold > 0 ? o_.threshold : s_.threshold, *mask, cv::CMP_GT);
    if (o_.edge_margin >= 0) KeepEdgeComponents(o_.edge_margin, mask);
    return Status::Ok();
  }

 private:
  ToolSegmenter s_;
  CnnMaskOptions o_;
};

}  // namespace

void KeepEdgeComponents(int margin, cv::Mat* mask) {
  if (mask->empty() || cv::countNonZero(*mask) == 0) return;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(*mask, labels, stats, centroids, 8, CV_32S);
  std::vector<uint8_t> keep(n, 0);
  const int w = mask->cols, h = mask->rows;
  bool all = true;
  for (int i = 1; i < n; ++i) {
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
    const int x1 = x + stats.at<int>(i, cv::CC_STAT_WIDTH) - 1,
              y1 = y + stats.at<int>(i, cv::CC_STAT_HEIGHT) - 1;
    keep[i] = x <= margin || y <= margin || x1 >= w - 1 - margin || y1 >= h - 1 - margin;
    all = all && keep[i];
  }
  if (all) return;
  for (int r = 0; r < h; ++r) {
    const int* l = labels.ptr<int>(r);
    uint8_t* m = mask->ptr<uint8_t>(r);
    for (int c = 0; c < w; ++c)
      if (m[c] && !keep[l[c]]) m[c] = 0;
  }
}

bool BorderFilterOptions::Check(std::string* why) const {
  return CheckOption(top >= 0 && bottom >= 0 && left >= 0 && right >= 0,
                     "top, bottom, left and right must be >= 0", why) &&
         CheckOption(dark_threshold >= 0 && dark_threshold <= 255,
                     "dark_threshold must be in [0, 255]", why);
}

bool BrightFilterOptions::Check(std::string* why) const {
  return CheckOption(threshold >= 1 && threshold <= 255, "threshold must be in [1, 255]", why);
}

bool CnnMaskOptions::Check(std::string* why) const {
  return CheckOption(threshold >= 0 && threshold < 1,
                     "threshold must be in (0, 1), or 0 for the model's own", why) &&
         CheckOption(refine_radius >= -1 && refine_radius <= 32,
                     "refine_radius must be in [0, 32], or -1 for the model's own", why) &&
         CheckOption(edge_margin >= -1, "edge_margin must be >= 0, or -1 for every component", why);
}

std::unique_ptr<MaskProvider> MakeBorderFilter(const BorderFilterOptions& o) {
  return std::make_unique<BorderFilter>(o);
}

std::unique_ptr<MaskProvider> MakeBrightFilter(const BrightFilterOptions& o) {
  return std::make_unique<BrightFilter>(o);
}

std::unique_ptr<MaskProvider> MakeCnnMask(ToolSegmenter segmenter, const CnnMaskOptions& o) {
  if (o.refine_radius >= 0) segmenter.refine_radius = o.refine_radius;
  return std::make_unique<CnnMask>(std::move(segmenter), o);
}

Status LoadToolSegmenter(const std::string& dir, ToolSegmenter* out) {
  const std::string yaml = dir + "/model.yaml", onnx = dir + "/model.onnx";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    return Status::Error(dir +
                         ": not a segmenter folder (a folder holding model.onnx and "
                         "model.yaml, such as assets/models/tool_segmenter)");
  ToolSegmenter s;
  s.path = onnx;
  try {
    const YAML::Node y = YAML::LoadFile(yaml);
    if (!y["input_width"] || !y["input_height"])
      return Status::Error(yaml + ": needs input_width and input_height");
    s.input_width = y["input_width"].as<int>();
    s.input_height = y["input_height"].as<int>();
    if (y["threshold"]) {
      s.threshold = y["threshold"].as<double>();
      if (!(s.threshold > 0 && s.threshold < 1))
        return Status::Error(yaml + ": threshold must be in (0, 1)");
    }
    if (y["refine_radius"]) {
      s.refine_radius = y["refine_radius"].as<int>();
      if (s.refine_radius < 0 || s.refine_radius > 32)
        return Status::Error(yaml + ": refine_radius must be in [0, 32]");
    }
    if (y["refine_guide"]) {
      const std::string g = y["refine_guide"].as<std::string>();
      if (g != "grey" && g != "colour")
        return Status::Error(yaml + ": refine_guide must be grey or colour, not '" + g + "'");
      s.refine_colour = g == "colour";
    }
    if (y["refine_eps"]) {
      s.refine_eps = y["refine_eps"].as<double>();
      if (!(s.refine_eps > 0 && s.refine_eps < 1))
        return Status::Error(yaml + ": refine_eps must be in (0, 1)");
    }
  } catch (const YAML::Exception& e) {
    return Status::Error(yaml + ": " + e.what());
  }
  if (s.input_width < 8 || s.input_height < 8 || s.input_width > 4096 || s.input_height > 4096)
    return Status::Error(yaml + ": input size out of range 8..4096");
  if (!std::ifstream(onnx).good()) return Status::Error(onnx + ": missing or unreadable");
  try {
    s.net = cv::dnn::readNetFromONNX(onnx);
  } catch (const cv::Exception& e) {
    return Status::Error(onnx + ": not a model OpenCV's dnn reads (" + e.err + ")");
  }
  if (s.net.empty()) return Status::Error(onnx + ": empty network");
  s.net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  s.net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  // One forward pass on a blank input: a model of the wrong shape fails here, not mid-run.
  try {
    const cv::Mat blank(s.input_height, s.input_width, CV_8UC3, cv::Scalar(0, 0, 0));
    const cv::Mat p = ToolProbability(&s, blank);
    if (p.size() != blank.size()) return Status::Error(onnx + ": unexpected output shape");
  } catch (const cv::Exception& e) {
    return Status::Error(onnx + ": the network does not run on a " + std::to_string(s.input_width) +
                         "x" + std::to_string(s.input_height) + " RGB input (" + e.err + ")");
  }
  *out = std::move(s);
  return Status::Ok();
}

void GuidedFilterCoefficients(const cv::Mat& I, const cv::Mat& p, int r, double eps,
                              GuidedFilterWork* w) {
  const cv::Size k(2 * r + 1, 2 * r + 1);
  cv::boxFilter(I, w->mean_i, CV_32F, k);
  cv::boxFilter(p, w->mean_p, CV_32F, k);
  cv::multiply(I, p, w->t1);
  cv::boxFilter(w->t1, w->cov_ip, CV_32F, k);
  cv::multiply(w->mean_i, w->mean_p, w->t2);
  cv::subtract(w->cov_ip, w->t2, w->cov_ip);  // cov(I, p) over each window
  cv::multiply(I, I, w->t1);
  cv::boxFilter(w->t1, w->var_i, CV_32F, k);
  cv::multiply(w->mean_i, w->mean_i, w->t2);
  cv::subtract(w->var_i, w->t2, w->var_i);
  cv::add(w->var_i, cv::Scalar(eps), w->var_i);  // var(I) + eps
  cv::divide(w->cov_ip, w->var_i, w->a);
  cv::multiply(w->a, w->mean_i, w->t2);
  cv::subtract(w->mean_p, w->t2, w->b);
  cv::boxFilter(w->a, w->t1, CV_32F, k);
  cv::boxFilter(w->b, w->t2, CV_32F, k);
}

cv::Mat GuidedFilter(const cv::Mat& I, const cv::Mat& p, int r, double eps) {
  GuidedFilterWork w;
  GuidedFilterCoefficients(I, p, r, eps, &w);
  return w.t1.mul(I) + w.t2;
}

void GuidedFilterCoefficientsColour(const cv::Mat& I, const cv::Mat& p, int r, double eps,
                                    GuidedFilterWork* w) {
  CV_Assert(I.type() == CV_32FC3 && p.type() == CV_32FC1 && I.size() == p.size());
  const cv::Size k(2 * r + 1, 2 * r + 1);
  cv::split(I, w->ch);
  cv::boxFilter(p, w->mean_p, CV_32F, k);
  for (int c = 0; c < 3; ++c) {
    cv::boxFilter(w->ch[c], w->mean_c[c], CV_32F, k);
    cv::multiply(w->ch[c], p, w->t1);
    cv::boxFilter(w->t1, w->cov_cp[c], CV_32F, k);
    cv::multiply(w->mean_c[c], w->mean_p, w->t2);
    cv::subtract(w->cov_cp[c], w->t2, w->cov_cp[c]);
  }
  static constexpr int kPair[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (int q = 0; q < 6; ++q) {
    const int i = kPair[q][0], j = kPair[q][1];
    cv::multiply(w->ch[i], w->ch[j], w->t1);
    cv::boxFilter(w->t1, w->cov_cc[q], CV_32F, k);
    cv::multiply(w->mean_c[i], w->mean_c[j], w->t2);
    cv::subtract(w->cov_cc[q], w->t2, w->cov_cc[q]);
  }
  for (int c = 0; c < 3; ++c) w->a_c[c].create(p.size(), CV_32F);
  w->b.create(p.size(), CV_32F);
  for (int y = 0; y < p.rows; ++y) {
    const float* s[6];
    for (int q = 0; q < 6; ++q) s[q] = w->cov_cc[q].ptr<float>(y);
    const float *cp0 = w->cov_cp[0].ptr<float>(y), *cp1 = w->cov_cp[1].ptr<float>(y),
                *cp2 = w->cov_cp[2].ptr<float>(y);
    const float *m0 = w->mean_c[0].ptr<float>(y), *m1 = w->mean_c[1].ptr<float>(y),
                *m2 = w->mean_c[2].ptr<float>(y), *mp = w->mean_p.ptr<float>(y);
    float *a0 = w->a_c[0].ptr<float>(y), *a1 = w->a_c[1].ptr<float>(y),
          *a2 = w->a_c[2].ptr<float>(y), *b = w->b.ptr<float>(y);
    for (int x = 0; x < p.cols; ++x) {
      // (Sigma + eps U) a = cov(I, p), Sigma symmetric positive semi-definite: the inverse by
      // cofactors, in double (the determinant is down to eps^3 on a flat window).
      const double xx = s[0][x] + eps, xy = s[1][x], xz = s[2][x], yy = s[3][x] + eps, yz = s[4][x],
                   zz = s[5][x] + eps;
      const double c00 = yy * zz - yz * yz, c01 = xz * yz - xy * zz, c02 = xy * yz - xz * yy;
      const double c11 = xx * zz - xz * xz, c12 = xy * xz - xx * yz, c22 = xx * yy - xy * xy;
      const double det = xx * c00 + xy * c01 + xz * c02;
      const double v0 = cp0[x], v1 = cp1[x], v2 = cp2[x];
      const double k0 = (c00 * v0 + c01 * v1 + c02 * v2) / det;
      const double k1 = (c01 * v0 + c11 * v1 + c12 * v2) / det;
      const double k2 = (c02 * v0 + c12 * v1 + c22 * v2) / det;
      a0[x] = static_cast<float>(k0);
      a1[x] = static_cast<float>(k1);
      a2[x] = static_cast<float>(k2);
      b[x] = static_cast<float>(mp[x] - k0 * m0[x] - k1 * m1[x] - k2 * m2[x]);
    }
  }
  for (int c = 0; c < 3; ++c) cv::boxFilter(w->a_c[c], w->a_avg[c], CV_32F, k);
  cv::boxFilter(w->b, w->t2, CV_32F, k);
}

cv::Mat GuidedFilterColour(const cv::Mat& I, const cv::Mat& p, int r, double eps) {
  GuidedFilterWork w;
  GuidedFilterCoefficientsColour(I, p, r, eps, &w);
  cv::Mat out = w.t2.clone();
  for (int c = 0; c < 3; ++c) out += w.a_avg[c].mul(w.ch[c]);
  return out;
}

int RefineSubsampling(int frame_width) { return std::max(1, frame_width / 320); }

int RefineRadiusAtWorkingSize(int radius_640, int frame_width) {
  const double r = radius_640 * frame_width / 640.0 / RefineSubsampling(frame_width);
  return std::max(1, static_cast<int>(std::lround(r)));
}

cv::Mat ToolProbability(ToolSegmenter* s, const cv::Mat& img) {
  // RGB in [0, 1], the training script's input.
  const cv::Mat blob =
      cv::dnn::blobFromImage(Bgr(img), 1.0 / 255, cv::Size(s->input_width, s->input_height),
                             cv::Scalar(), true, false, CV_32F);
  s->net.setInput(blob);
  const cv::Mat out = s->net.forward();  // 1 x 1 x H x W logits
  if (out.dims != 4 || out.size[0] != 1 || out.size[1] != 1 || out.size[2] != s->input_height ||
      out.size[3] != s->input_width)
    CV_Error(cv::Error::StsBadSize, "the network's output must be 1 x 1 x H x W");
  cv::Mat logits(s->input_height, s->input_width, CV_32F, const_cast<float*>(out.ptr<float>()));
  cv::Mat prob;
  cv::exp(-logits, prob);
  prob = 1.0 / (1.0 + prob);
  cv::Mat up;
  if (s->refine_radius <= 0) {
    cv::resize(prob, up, img.size(), 0, 0, cv::INTER_LINEAR);
    return up;
  }
  // The fast guided filter: coefficients at about 320 pixels wide, the output at the frame's.
  GuidedFilterWork& w = s->work;
  const int sub = RefineSubsampling(img.cols);
  const cv::Size small((img.cols + sub - 1) / sub, (img.rows + sub - 1) / sub);
  const int r = RefineRadiusAtWorkingSize(s->refine_radius, img.cols);
  cv::resize(prob, w.p_small, small, 0, 0, cv::INTER_LINEAR);
  if (s->refine_colour) {
    Bgr(img).convertTo(w.colour, CV_32F, 1.0 / 255);  // B, G, R
    cv::resize(w.colour, w.colour_small, small, 0, 0, cv::INTER_AREA);
    GuidedFilterCoefficientsColour(w.colour_small, w.p_small, r, s->refine_eps, &w);
    // The four coefficient images upsampled in one call, then a . I + b, clamped, in one pass.
    const cv::Mat coeffs[4] = {w.a_avg[0], w.a_avg[1], w.a_avg[2], w.t2};
    cv::merge(coeffs, 4, w.coeffs_small);
    cv::resize(w.coeffs_small, w.coeffs_full, img.size(), 0, 0, cv::INTER_LINEAR);
    up.create(img.size(), CV_32F);
    for (int y = 0; y < img.rows; ++y) {
      const cv::Vec4f* k = w.coeffs_full.ptr<cv::Vec4f>(y);
      const cv::Vec3f* c = w.colour.ptr<cv::Vec3f>(y);
      float* o = up.ptr<float>(y);
      for (int x = 0; x < img.cols; ++x) {
        const float v = k[x][0] * c[x][0] + k[x][1] * c[x][1] + k[x][2] * c[x][2] + k[x][3];
        o[x] = std::min(1.0f, std::max(0.0f, v));
      }
    }
    return up;
  }
  Gray(img).convertTo(w.guide, CV_32F, 1.0 / 255);
  cv::resize(w.guide, w.guide_small, small, 0, 0, cv::INTER_AREA);
  GuidedFilterCoefficients(w.guide_small, w.p_small, r, s->refine_eps, &w);
  cv::resize(w.t1, w.a_full, img.size(), 0, 0, cv::INTER_LINEAR);
  cv::resize(w.t2, w.b_full, img.size(), 0, 0, cv::INTER_LINEAR);
  cv::multiply(w.a_full, w.guide, up);
  cv::add(up, w.b_full, up);
  cv::max(up, 0.0, up);
  cv::min(up, 1.0, up);
  return up;
}

Status CombinedMask(const std::vector<std::unique_ptr<MaskProvider>>& providers, const cv::Mat& bgr,
                    cv::Mat* mask) {
  *mask = cv::Mat();
  for (const auto& p : providers) {
    cv::Mat m;
    SDSLAM_RETURN_IF_ERROR(p->Compute(bgr, &m));
    if (mask->empty())
      *mask = m;
    else
      *mask |= m;
  }
  return Status::Ok();
}

}  // namespace sdslam
