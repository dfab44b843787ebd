#include "slam/photometric/ssim.h"

namespace sdslam {

double SsimFromSums(const SsimSums& s) {
  if (s.n < 2) return 0;
  const double mx = s.sx / s.n, my = s.sy / s.n;
  const double vx = (s.sxx - s.n * mx * mx) / (s.n - 1);
  const double vy = (s.syy - s.n * my * my) / (s.n - 1);
  const double cxy = (s.sxy - s.n * mx * my) / (s.n - 1);
  return ((2 * mx * my + kSsimC1) * (2 * cxy + kSsimC2)) /
         ((mx * mx + my * my + kSsimC1) * (vx + vy + kSsimC2));
}

double SsimCorrected(const SsimSums& s, double gain, double bias) {
  SsimSums c = s;
  c.sy = gain * s.sy + bias * s.n;
  c.syy = gain * gain * s.syy + 2 * gain * bias * s.sy + bias * bias * s.n;
  c.sxy = gain * s.sxy + bias * s.sx;
  return SsimFromSums(c);
}

SsimSums SumsOf(const float* x, const float* y, size_t n) {
  SsimSums s;
  s.n = static_cast<double>(n);
  for (size_t i = 0; i < n; ++i) {
    s.sx += x[i];
    s.sy += y[i];
    s.sxx += static_cast<double>(x[i]) * x[i];
    s.syy += static_cast<double>(y[i]) * y[i];
    s.sxy += static_cast<double>(x[i]) * y[i];
  }
  return s;
}

void LeastSquaresGainBias(const SsimSums& s, double* gain, double* bias) {
  const double vy = s.syy - s.sy * s.sy / s.n, cxy = s.sxy - s.sx * s.sy / s.n;
  *gain = vy > 1e-9 ? cxy / vy : 1.0;
  *bias = (s.sx - *gain * s.sy) / s.n;
}

double Ssim(const float* x, const float* y, size_t n) { return SsimFromSums(SumsOf(x, y, n)); }

}  // namespace sdslam
