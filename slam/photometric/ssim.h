// SSIM between two patches with one window over the whole patch (Wang et al. 2004, eq. 13,
// sample statistics with N - 1), C1 = (0.01 L)^2, C2 = (0.03 L)^2, L = 255.
#pragma once

#include <cstddef>

namespace sdslam {

inline constexpr double kSsimC1 = (0.01 * 255) * (0.01 * 255);
inline constexpr double kSsimC2 = (0.03 * 255) * (0.03 * 255);

// The sums over n pixel pairs (x, y) that SSIM needs: the gain/bias step accumulates them anyway.
struct SsimSums {
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
};

SsimSums SumsOf(const float* x, const float* y, size_t n);
double SsimFromSums(const SsimSums& s);
// The least-squares gain and bias with x ~ gain * y + bias.
void LeastSquaresGainBias(const SsimSums& s, double* gain, double* bias);
// SSIM of x against the illumination-corrected y' = gain * y + bias, from the sums of x and y.
double SsimCorrected(const SsimSums& s, double gain, double bias);
// Direct computation over two arrays (for tests and the OpenCV baseline).
double Ssim(const float* x, const float* y, size_t n);

}  // namespace sdslam
