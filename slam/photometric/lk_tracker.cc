#include "slam/photometric/lk_tracker.h"

#include "core/metrics/sim3.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/clones.h"
#include "slam/photometric/ssim.h"

namespace sdslam {

const char* TrackStatusName(TrackStatus s) {
  switch (s) {
    case TrackStatus::kTracked:
      return "tracked";
    case TrackStatus::kLostOutOfImage:
      return "lost-out-of-image";
    case TrackStatus::kLostNotConverged:
      return "lost-not-converged";
    case TrackStatus::kLostLowTexture:
      return "lost-low-texture";
    case TrackStatus::kRejectedSsim:
      return "rejected-ssim";
  }
  return "?";
}

bool MakeReferencePatch(const ImagePyramid& ref, const Eigen::Vector2d& uv, int window, int levels,
                        ReferencePatch* p) {
  SDSLAM_CHECK(!ref.grad_x.empty());
  const int h = window / 2;
  const cv::Mat& base = ref.levels[0];
  if (!(uv.x() >= h && uv.y() >= h && uv.x() <= base.cols - 1 - h && uv.y() <= base.rows - 1 - h))
    return false;
  p->uv_ref = uv;
  p->window = window;
  p->levels.assign(std::min(levels, ref.num_levels()), {});
  const int n = window * window;
  for (size_t l = 0; l < p->levels.size(); ++l) {
    ReferencePatch::Level& L = p->levels[l];
    const double s = 1.0 / (1 << l);
    const double cx = uv.x() * s, cy = uv.y() * s;
    L.I.resize(n);
    L.gx.resize(n);
    L.gy.resize(n);
    for (int j = 0, k = 0; j < window; ++j)
      for (int i = 0; i < window; ++i, ++k) {
        const double x = cx + i - h, y = cy + j - h;
        L.I[k] = SampleBilinear(ref.levels[l], x, y);
        L.gx[k] = SampleBilinear(ref.grad_x[l], x, y);
        L.gy[k] = SampleBilinear(ref.grad_y[l], x, y);
        L.sI += L.I[k];
        L.sII += static_cast<double>(L.I[k]) * L.I[k];
        L.gxx += static_cast<double>(L.gx[k]) * L.gx[k];
        L.gxy += static_cast<double>(L.gx[k]) * L.gy[k];
        L.gyy += static_cast<double>(L.gy[k]) * L.gy[k];
        L.sgx += L.gx[k];
        L.sgy += L.gy[k];
        L.sgxI += static_cast<double>(L.gx[k]) * L.I[k];
        L.sgyI += static_cast<double>(L.gy[k]) * L.I[k];
      }
  }
  return true;
}

namespace {

double MinEigenvalue(double a, double b, double c) {  // of [[a, b], [b, c]]
  return 0.5 * (a + c - std::sqrt((a - c) * (a - c) + 4 * b * b));
}

// Sums over the current samples J_k (and reference I_k, gradients g_k).
struct StepSums {
  float sgxJ = 0, sgyJ = 0, sJ = 0, sJJ = 0, sJI = 0;
};

// The sums one Gauss-Newton step needs from the samples J (vectorised reduction).
SDSLAM_CLONES StepSums Accumulate(const float* J, const float* gx, const float* gy, const float* I,
                                  int n) {
  float sgxJ = 0, sgyJ = 0, sJ = 0, sJJ = 0, sJI = 0;
#pragma omp simd reduction(+ : sgxJ, sgyJ, sJ, sJJ, sJI)
  for (int k = 0; k < n; ++k) {
    const float j = J[k];
    sgxJ += gx[k] * j;
    sgyJ += gy[k] * j;
    sJ += j;
    sJJ += j * j;
    sJI += j * I[k];
  }
  return {sgxJ, sgyJ, sJ, sJJ, sJI};
}

// Bilinear samples of window rows starting at r0 with fixed weights (the patch is translated by
// a sub-pixel offset, the same for every pixel). Compiled for AVX2 and plain SSE2.
SDSLAM_CLONES void SampleRows(const float* r0, size_t stride, int window, float w00, float w01,
                              float w10, float w11, float* J) {
  for (int j = 0; j < window; ++j, r0 += stride) {
    const float* r1 = r0 + stride;
    float* out = J + j * window;
#pragma omp simd
    for (int i = 0; i < window; ++i)
      out[i] = w00 * r0[i] + w01 * r0[i + 1] + w10 * r1[i] + w11 * r1[i + 1];
  }
}

// Samples the translated patch at (cx, cy) of `img` into J (window^2 floats). Fast path when
// the patch and its bilinear neighbours are inside; clamped otherwise.
void SampleTranslated(const cv::Mat& img, double cx, double cy, int window, float* J) {
  const int h = window / 2;
  const double x0d = cx - h, y0d = cy - h;
  const int x0 = static_cast<int>(std::floor(x0d)), y0 = static_cast<int>(std::floor(y0d));
  if (x0 >= 0 && y0 >= 0 && x0 + window < img.cols && y0 + window < img.rows) {
    const float a = static_cast<float>(x0d - x0), b = static_cast<float>(y0d - y0);
    SampleRows(img.ptr<float>(y0) + x0, img.step1(), window, (1 - a) * (1 - b), a * (1 - b),
               (1 - a) * b, a * b, J);
    return;
  }
  for (int j = 0; j < window; ++j)
    for (int i = 0; i < window; ++i) J[j * window + i] = SampleBilinear(img, x0d + i, y0d + j);
}

// A step longer than half the patch's half-width leaves its basin: shorten it.
Eigen::Vector2d LimitStep(const Eigen::Vector2d& step, int h) {
  const double max_step = 0.5 * h, len = step.norm();
  return len > max_step ? Eigen::Vector2d(step * (max_step / len)) : step;
}

// True when the patch's samples (and their bilinear neighbours) are all inside the image.
bool TranslatedInside(const cv::Mat& img, const Eigen::Vector2d& c, int window) {
  const int h = window / 2;
  return c.x() - h >= 0 && c.y() - h >= 0 && c.x() + h < img.cols - 1 && c.y() + h < img.rows - 1;
}
// The warped patch's sample positions (level pixels), row-major, float.
struct WarpedGrid {
  float x[31 * 31], y[31 * 31];
  int n = 0, w = 0;
};

// Inside the image (bilinear neighbours included) when shifted by d: a homography that keeps
// the patch in front maps the square onto a convex quadrilateral, so its corners decide.
bool WarpedInside(const cv::Mat& img, const WarpedGrid& g, const Eigen::Vector2d& d) {
  const int corners[4] = {0, g.w - 1, g.n - g.w, g.n - 1};
  for (int k : corners) {
    const double x = g.x[k] + d.x(), y = g.y[k] + d.y();
    if (!(x >= 0 && y >= 0 && x < img.cols - 1 && y < img.rows - 1)) return false;
  }
  return true;
}

// Bilinear samples at the warped positions shifted by d; every position is inside.
SDSLAM_CLONES void SampleWarped(const cv::Mat& img, const WarpedGrid& g, const Eigen::Vector2d& d,
                                float* J) {
  const float dx = static_cast<float>(d.x()), dy = static_cast<float>(d.y());
  const float* data = img.ptr<float>(0);
  const size_t stride = img.step1();
  for (int k = 0; k < g.n; ++k) {
    const float x = g.x[k] + dx, y = g.y[k] + dy;
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const float a = x - x0, b = y - y0;
    const float* r0 = data + y0 * stride + x0;
    const float* r1 = r0 + stride;
    J[k] = (1 - b) * ((1 - a) * r0[0] + a * r0[1]) + b * ((1 - a) * r1[0] + a * r1[1]);
  }
}

Eigen::Vector2d ApplyH(const Eigen::Matrix3d& H, const Eigen::Vector2d& x) {
  const Eigen::Vector3d y = H * x.homogeneous();
  return y.hnormalized();
}

}  // namespace

double PatchSsim(const ReferencePatch& patch, const cv::Mat& cur, const Eigen::Vector2d& uv,
                 double* gain, double* bias) {
  const int w = patch.window, n = w * w;
  std::vector<float> J(n);
  SampleTranslated(cur, uv.x(), uv.y(), w, J.data());
  const SsimSums s = SumsOf(patch.levels[0].I.data(), J.data(), n);
  LeastSquaresGainBias(s, gain, bias);
  return SsimCorrected(s, *gain, *bias);
}

TrackResult TrackPatch(const ReferencePatch& patch, const ImagePyramid& cur,
                       const Eigen::Vector2d& uv_init, const Eigen::Matrix3d* cur_from_ref,
                       const TrackerOptions& o) {
  SDSLAM_CHECK(o.model != TrackerModel::kOpenCv);
  SDSLAM_CHECK(o.model != TrackerModel::kHomography || cur_from_ref != nullptr);
  TrackResult r;
  const int w = patch.window, h = w / 2, n = w * w;
  const bool photometric = o.model != TrackerModel::kBasic;
  const bool warped = o.model == TrackerModel::kHomography;
  const int top =
      std::min({o.lk.levels, static_cast<int>(patch.levels.size()), cur.num_levels()}) - 1;
  float J[31 * 31];
  WarpedGrid base;
  Eigen::Matrix2d AinvT = Eigen::Matrix2d::Identity();
  if (warped) {
    // Local affine part of H at the reference point: gradients map by A^-T.
    const Eigen::Matrix3d& H = *cur_from_ref;
    const Eigen::Vector3d x = H * patch.uv_ref.homogeneous();
    const double u = x.x() / x.z(), v = x.y() / x.z();
    Eigen::Matrix2d A;
    A << (H(0, 0) - u * H(2, 0)) / x.z(), (H(0, 1) - u * H(2, 1)) / x.z(),
        (H(1, 0) - v * H(2, 0)) / x.z(), (H(1, 1) - v * H(2, 1)) / x.z();
    if (!(std::abs(A.determinant()) > 1e-6)) return r;  // degenerate prediction
    AinvT = A.inverse().transpose();
  }

  // Current estimate: position (translation models) or extra displacement (homography).
  Eigen::Vector2d c = warped ? Eigen::Vector2d::Zero() : uv_init;
  double alpha = 1, beta = 0;
  double last_step = 0;
  StepSums final_sums;  // of the last accepted full-resolution sample: SSIM reuses them
  bool have_final_sums = false;
  for (int l = top; l >= 0; --l) {
    const ReferencePatch::Level& L = patch.levels[l];
    const cv::Mat& img = cur.levels[l];
    const double s = 1.0 / (1 << l);
    Eigen::Vector2d cl = c * s;
    // Geometric Hessian (2x2) and constants, transformed for the homography model.
    double gxx = L.gxx, gxy = L.gxy, gyy = L.gyy, sgx = L.sgx, sgy = L.sgy, sgxI = L.sgxI,
           sgyI = L.sgyI;
    const float* gx = L.gx.data();
    const float* gy = L.gy.data();
    if (warped) {
      Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
      S(0, 0) = S(1, 1) = s;
      const Eigen::Matrix3d Hl = S * (*cur_from_ref) * S.inverse();
      const Eigen::Vector2d ref_l = patch.uv_ref * s;
      // Sample positions: H applied to the patch grid, numerator and denominator stepped
      // along each row.
      base.n = n;
      base.w = w;
      for (int j = 0, k = 0; j < w; ++j) {
        const Eigen::Vector3d row0 = Hl * Eigen::Vector3d(ref_l.x() - h, ref_l.y() + j - h, 1.0);
        const Eigen::Vector3d dx = Hl.col(0);
        for (int i = 0; i < w; ++i, ++k) {
          const Eigen::Vector3d q = row0 + i * dx;
          base.x[k] = static_cast<float>(q.x() / q.z());
          base.y[k] = static_cast<float>(q.y() / q.z());
        }
      }
      // The gradients map by one A^-T (the local affine part at the reference point), so
      // their sums follow from the reference patch's by a congruence: no per-pixel work.
      const Eigen::Matrix2d& M = AinvT;
      Eigen::Matrix2d G;
      G << L.gxx, L.gxy, L.gxy, L.gyy;
      const Eigen::Matrix2d Gt = M * G * M.transpose();
      gxx = Gt(0, 0);
      gxy = Gt(0, 1);
      gyy = Gt(1, 1);
      const Eigen::Vector2d sg = M * Eigen::Vector2d(L.sgx, L.sgy),
                            sgI = M * Eigen::Vector2d(L.sgxI, L.sgyI);
      sgx = sg.x();
      sgy = sg.y();
      sgxI = sgI.x();
      sgyI = sgI.y();
    }
    if (MinEigenvalue(gxx, gxy, gyy) / n < o.lk.min_eigenvalue) {
      if (l == 0) {
        r.status = TrackStatus::kLostLowTexture;
        r.uv = warped ? ApplyH(*cur_from_ref, patch.uv_ref) + c : c;
        return r;
      }
      continue;  // too flat at this scale: refine at the finer levels
    }
    const double det = gxx * gyy - gxy * gxy;
    const double i00 = gyy / det, i01 = -gxy / det, i11 = gxx / det;
    // Gauss-Newton with backtracking: a step that raises the patch's SSD is halved, so the
    // iteration cannot run away on texture near the Nyquist limit.
    Eigen::Vector2d prev_cl = cl;
    double prev_cost = std::numeric_limits<double>::infinity(), prev_alpha = alpha,
           prev_beta = beta;
    for (int it = 0; it < o.lk.iterations; ++it) {
      // A patch that leaves a coarse level's image says nothing there: refine at finer levels.
      if (warped ? !WarpedInside(img, base, cl) : !TranslatedInside(img, cl, w)) break;
      if (warped)
        SampleWarped(img, base, cl, J);
      else
        SampleTranslated(img, cl.x(), cl.y(), w, J);
      ++r.iterations;
      StepSums t = Accumulate(J, gx, gy, L.I.data(), n);
      if (warped) {  // the sums with the reference gradients, mapped by A^-T
        const Eigen::Vector2d m = AinvT * Eigen::Vector2d(t.sgxJ, t.sgyJ);
        t.sgxJ = static_cast<float>(m.x());
        t.sgyJ = static_cast<float>(m.y());
      }
      if (photometric && l > 0) {
        // Coarse levels: the gain is poorly determined on blurred, possibly misaligned patches
        // (a joint step can trade contrast for displacement), so gain and bias follow by
        // moment matching and the step is geometric; the joint solve of eq. 2 runs at full
        // resolution.
        const double vj = t.sJJ / n - (t.sJ / n) * (t.sJ / n),
                     vi = L.sII / n - (L.sI / n) * (L.sI / n);
        alpha = vj > 1e-6 && vi > 1e-6
                    ? std::clamp(std::sqrt(vi / vj), o.lk.min_gain, o.lk.max_gain)
                    : 1.0;
        beta = (L.sI - alpha * t.sJ) / n;
      }
      // SSD of alpha J + beta - I from the sums.
      const double cost = alpha * alpha * t.sJJ + 2 * alpha * beta * t.sJ + beta * beta * n -
                          2 * alpha * t.sJI - 2 * beta * L.sI + L.sII;
      if (cost > prev_cost * (1 + 1e-9) && it > 0) {
        cl = prev_cl + 0.5 * (cl - prev_cl);
        alpha = 0.5 * (alpha + prev_alpha);
        beta = 0.5 * (beta + prev_beta);
        last_step = (cl - prev_cl).norm();
        if (last_step < o.lk.epsilon) break;
        continue;
      }
      prev_cost = cost;
      prev_cl = cl;
      prev_alpha = alpha;
      prev_beta = beta;
      if (l == 0) {
        final_sums = t;
        have_final_sums = true;
      }
      Eigen::Vector2d step;
      if (!photometric || l > 0) {
        // Rows g, residual alpha J + beta - I (alpha = 1, beta = 0 for basic).
        const double bx = alpha * t.sgxJ + beta * sgx - sgxI,
                     by = alpha * t.sgyJ + beta * sgy - sgyI;
        step = Eigen::Vector2d(-(i00 * bx + i01 * by), -(i01 * bx + i11 * by));
      } else {
        // Rows [gx, gy, J, 1], residual alpha J + beta - I: displacement, gain and bias jointly.
        Eigen::Matrix4d H;
        H << gxx, gxy, t.sgxJ, sgx, gxy, gyy, t.sgyJ, sgy, t.sgxJ, t.sgyJ, t.sJJ, t.sJ, sgx, sgy,
            t.sJ, n;
        const Eigen::Vector4d b(
            alpha * t.sgxJ + beta * sgx - sgxI, alpha * t.sgyJ + beta * sgy - sgyI,
            alpha * t.sJJ + beta * t.sJ - t.sJI, alpha * t.sJ + beta * n - L.sI);
        const Eigen::Vector4d delta = -H.ldlt().solve(b);
        if (!delta.allFinite()) {
          r.status = TrackStatus::kLostNotConverged;
          r.uv = c;
          return r;
        }
        step = delta.head<2>();
        alpha += delta(2);
        beta += delta(3);
        if (!(alpha >= o.lk.min_gain && alpha <= o.lk.max_gain)) {
          // Keep the gain plausible and refit the bias to it.
          alpha = std::clamp(alpha, o.lk.min_gain, o.lk.max_gain);
          beta = (L.sI - alpha * t.sJ) / n;
        }
      }
      step = LimitStep(step, h);
      cl += step;
      last_step = step.norm();
      if (last_step < o.lk.epsilon) break;
    }
    c = cl / s;
  }
  r.uv = warped ? ApplyH(*cur_from_ref, patch.uv_ref) + c : c;
  r.gain = alpha;
  r.bias = beta;
  const cv::Mat& base0 = cur.levels[0];
  if (!r.uv.allFinite() || !(r.uv.x() >= h && r.uv.y() >= h && r.uv.x() <= base0.cols - 1 - h &&
                             r.uv.y() <= base0.rows - 1 - h)) {
    r.status = TrackStatus::kLostOutOfImage;
    return r;
  }
  // A gain pinned at the edge of its range means the patch matched nothing (e.g. a flat area).
  const bool gain_pinned =
      photometric && !(alpha > o.lk.min_gain * 1.0001 && alpha < o.lk.max_gain * 0.9999);
  if (last_step > o.lk.max_final_step || gain_pinned) {
    r.status = TrackStatus::kLostNotConverged;
    return r;
  }
  // SSIM of the reference patch against the illumination-corrected tracked patch, from the
  // sums of the last accepted step (within epsilon of the final position).
  SsimSums ss;
  const ReferencePatch::Level& L0 = patch.levels[0];
  if (have_final_sums) {
    ss = {static_cast<double>(n), L0.sI, final_sums.sJ, L0.sII, final_sums.sJJ, final_sums.sJI};
  } else {
    if (warped && !WarpedInside(base0, base, c)) {
      r.status = TrackStatus::kLostOutOfImage;
      return r;
    }
    if (warped)
      SampleWarped(base0, base, c, J);  // base holds the level-0 positions
    else
      SampleTranslated(base0, r.uv.x(), r.uv.y(), w, J);
    ss = SumsOf(L0.I.data(), J, n);
  }
  if (!photometric) {
    // Basic has no photometric model: correct by the least-squares gain and bias.
    LeastSquaresGainBias(ss, &r.gain, &r.bias);
  }
  r.ssim = SsimCorrected(ss, r.gain, r.bias);
  r.status = (o.ssim.enabled && r.ssim < o.ssim.threshold) ? TrackStatus::kRejectedSsim
                                                           : TrackStatus::kTracked;
  return r;
}

Eigen::Matrix3d PlaneHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& R,
                                const Eigen::Vector3d& t, const Eigen::Vector3d& n, double d) {
  return K * (R - t * n.transpose() / d) * K.inverse();
}

bool TriangleHomography(const Eigen::Matrix3d& K, const Eigen::Vector3d ref[3],
                        const Eigen::Vector3d cur[3], Eigen::Matrix3d* H) {
  const std::vector<Eigen::Vector3d> X(ref, ref + 3), Y(cur, cur + 3);
  Sim3 motion;
  if (!AlignUmeyama(X, Y, false, &motion)) return false;
  Eigen::Vector3d n = (X[1] - X[0]).cross(X[2] - X[0]);
  if (!(n.norm() > 0)) return false;
  n.normalize();
  if (n.dot(X[0]) > 0) n = -n;  // facing the camera
  const double d = -n.dot(X[0]);
  if (!(d > 1e-9)) return false;
  *H = PlaneHomography(K, motion.R, motion.t, n, d);
  return true;
}

}  // namespace sdslam
