#include "slam/photometric/ssim.h"

#include <gtest/gtest.h>

#include "core/random.h"
#include "slam/photometric/lk_tracker.h"

namespace sdslam {
namespace {

// The textbook formula (Wang et al. 2004), written out directly.
double Textbook(const std::vector<float>& x, const std::vector<float>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  double vx = 0, vy = 0, cxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    vx += (x[i] - mx) * (x[i] - mx) / (n - 1);
    vy += (y[i] - my) * (y[i] - my) / (n - 1);
    cxy += (x[i] - mx) * (y[i] - my) / (n - 1);
  }
  const double c1 = 6.5025, c2 = 58.5225;
  return (2 * mx * my + c1) * (2 * cxy + c2) / ((mx * mx + my * my + c1) * (vx + vy + c2));
}

std::vector<float> RandomPatch(Rng* rng, int n, double mean, double spread) {
  std::vector<float> p(n);
  for (auto& v : p) v = static_cast<float>(mean + spread * rng->Gaussian());
  return p;
}

TEST(Ssim, EqualsTheTextbookFormula) {
  Rng rng(1);
  // Hand-made 3x3 patches first.
  const std::vector<float> a = {10, 20, 30, 40, 50, 60, 70, 80, 90},
                           b = {12, 18, 33, 41, 47, 65, 69, 84, 88};
  EXPECT_NEAR(Ssim(a.data(), b.data(), 9), Textbook(a, b), 1e-12);
  for (int i = 0; i < 50; ++i) {
    const auto x = RandomPatch(&rng, 121, 100, 20), y = RandomPatch(&rng, 121, 90, 35);
    EXPECT_NEAR(Ssim(x.data(), y.data(), 121), Textbook(x, y), 1e-9);
  }
}

TEST(Ssim, IsOneForIdenticalPatchesAndSymmetric) {
  Rng rng(2);
  const auto x = RandomPatch(&rng, 121, 120, 15), y = RandomPatch(&rng, 121, 110, 25);
  EXPECT_NEAR(Ssim(x.data(), x.data(), 121), 1.0, 1e-12);
  EXPECT_NEAR(Ssim(x.data(), y.data(), 121), Ssim(y.data(), x.data(), 121), 1e-12);
  EXPECT_LT(Ssim(x.data(), y.data(), 121), 0.2);  // unrelated patches
}

TEST(Ssim, CorrectionUndoesGainAndBias) {
  Rng rng(3);
  const auto x = RandomPatch(&rng, 121, 100, 20);
  std::vector<float> y(121);
  const double gain = 0.6, bias = -35;  // x = gain * y + bias, so y = (x - bias) / gain
  for (size_t i = 0; i < y.size(); ++i) y[i] = static_cast<float>((x[i] - bias) / gain);
  SsimSums s;
  s.n = 121;
  for (size_t i = 0; i < y.size(); ++i) {
    s.sx += x[i];
    s.sy += y[i];
    s.sxx += static_cast<double>(x[i]) * x[i];
    s.syy += static_cast<double>(y[i]) * y[i];
    s.sxy += static_cast<double>(x[i]) * y[i];
  }
  EXPECT_LT(SsimFromSums(s), 0.9);                       // uncorrected, the brightness differs
  EXPECT_NEAR(SsimCorrected(s, gain, bias), 1.0, 1e-6);  // corrected as designed
}

TEST(Ssim, RejectsAPatchTrackedOntoTheWrongPlace) {
  // A patch of one texture compared with a patch elsewhere of the same image.
  cv::Mat img(100, 100, CV_32F);
  cv::RNG rng(4);
  rng.fill(img, cv::RNG::UNIFORM, 40, 200);
  const ImagePyramid p = BuildPyramid(img, 1, true);
  ReferencePatch patch;
  ASSERT_TRUE(MakeReferencePatch(p, {30, 30}, 11, 1, &patch));
  double g, b;
  EXPECT_NEAR(PatchSsim(patch, img, {30, 30}, &g, &b), 1.0, 1e-6);
  EXPECT_LT(PatchSsim(patch, img, {60, 55}, &g, &b), 0.3);
}

}  // namespace
}  // namespace sdslam
