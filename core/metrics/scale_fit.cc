#include "core/metrics/scale_fit.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace sdslam {

namespace {
double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  if (v.size() % 2) return v[m];
  const double hi = v[m];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + m));
}
double Quantile(std::vector<double> v, double q) {  // linear interpolation between order statistics
  std::sort(v.begin(), v.end());
  const double x = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(x));
  const size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (v[j] - v[i]) * (x - i);
}
double DepthLeastSquares(const PointList& P, const PointList& Q, const std::vector<int>& idx) {
  double num = 0, den = 0;
  for (int i : idx) {
    num += Q[i].z() * P[i].z();
    den += P[i].z() * P[i].z();
  }
  return den > 0 ? num / den : 0;
}
}  // namespace

ScaleFit FitScaleRmse(const PointList& P, const PointList& Q) {
  ScaleFit f;
  double num = 0, den = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    num += Q[i].dot(P[i]);
    den += P[i].squaredNorm();
  }
  if (P.empty() || !(den > 0)) return f;
  f.scale = num / den;
  double sse = 0;
  for (size_t i = 0; i < P.size(); ++i) sse += (Q[i] - f.scale * P[i]).squaredNorm();
  f.error_m = std::sqrt(sse / P.size());
  f.n_used = f.n_inliers = static_cast<int>(P.size());
  f.ok = true;
  return f;
}

ScaleFit FitScaleSdDefSlam(const PointList& P, const PointList& Q, const SdDefSlamScaleOptions& o) {
  ScaleFit f;
  const int n = static_cast<int>(P.size());
  if (n < 2) return f;
  const int step = std::max(1, (n + o.max_hypotheses - 1) / o.max_hypotheses);
  double best_s = 0, best_med = std::numeric_limits<double>::infinity();
  std::vector<double> res(n);
  for (int h = 0; h < n; h += step) {
    if (!(std::abs(P[h].z()) > 1e-12)) continue;
    const double s = Q[h].z() / P[h].z();
    if (!(s > 0) || !std::isfinite(s)) continue;
    for (int i = 0; i < n; ++i) res[i] = (s * P[i] - Q[i]).norm();
    const double med = Median(res);
    if (med < best_med) {
      best_med = med;
      best_s = s;
    }
  }
  if (!(best_s > 0)) return f;
  // Robust standard deviation of the LMedS fit (Rousseeuw's finite-sample correction).
  const double sigma = 1.4826 * (1.0 + 5.0 / std::max(1, n - 1)) * best_med;
  std::vector<int> inliers;
  for (int i = 0; i < n; ++i)
    if ((best_s * P[i] - Q[i]).norm() <= o.inlier_sigmas * sigma) inliers.push_back(i);
  if (inliers.empty()) return f;
  f.scale = DepthLeastSquares(P, Q, inliers);
  if (!(f.scale > 0)) return f;
  double sum = 0;
  for (int i = 0; i < n; ++i) sum += (Q[i] - f.scale * P[i]).norm();
  f.error_m = sum / n;
  f.n_used = n;
  f.n_inliers = static_cast<int>(inliers.size());
  f.ok = true;
  return f;
}

ScaleFit FitScaleNrSlam(const PointList& P, const PointList& Q, const NrSlamScaleOptions& o) {
  ScaleFit f;
  const int n = static_cast<int>(P.size());
  if (n < 4) return f;
  std::vector<double> ratio;
  for (int i = 0; i < n; ++i)
    if (std::abs(P[i].z()) > 1e-12) ratio.push_back(Q[i].z() / P[i].z());
  if (ratio.empty()) return f;
  double s = Median(ratio);
  std::vector<int> kept;
  for (int it = 0; it < o.iterations; ++it) {
    std::vector<double> r(n);
    for (int i = 0; i < n; ++i) r[i] = std::abs(Q[i].z() - s * P[i].z());
    const double q1 = Quantile(r, 0.25), q3 = Quantile(r, 0.75);
    const double limit = q3 + o.iqr_factor * (q3 - q1);
    std::vector<int> idx;
    for (int i = 0; i < n; ++i)
      if (r[i] <= limit) idx.push_back(i);
    std::sort(idx.begin(), idx.end(),
              [&](int a, int b) { return r[a] < r[b] || (r[a] == r[b] && a < b); });
    idx.resize(std::max<size_t>(1, static_cast<size_t>(std::ceil(o.keep_fraction * idx.size()))));
    // Gauss-Newton on sum (zQ - s zP)^2: linear in s, one step lands on the minimum.
    double g = 0, H = 0;
    for (int i : idx) {
      const double e = Q[i].z() - s * P[i].z();
      g += -P[i].z() * e;
      H += P[i].z() * P[i].z();
    }
    if (!(H > 0)) return f;
    s -= g / H;
    kept = idx;
  }
  if (!(s > 0)) return f;
  double sse = 0;
  for (int i : kept) sse += (Q[i] - s * P[i]).squaredNorm();
  f.scale = s;
  f.error_m = std::sqrt(sse / kept.size());
  f.n_used = f.n_inliers = static_cast<int>(kept.size());
  f.ok = true;
  return f;
}

}  // namespace sdslam
