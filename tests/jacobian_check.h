// One Jacobian check for every residual of the project: the analytic Jacobian against central
// differences, column by column, with a tolerance relative to the derivative's size.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace sdslam::testing {

// `residuals(x, r, J)` evaluates r (size m) at x (size n) and, when J is not null, the
// row-major m x n Jacobian. `plus(x, k, h, out)` moves x by h along tangent direction k
// (nullptr: x[k] += h, the Euclidean case); `tangent` is the number of such directions.
inline void ExpectJacobianMatchesCentralDifferences(
    const std::function<bool(const std::vector<double>&, std::vector<double>*,
                             std::vector<double>*)>& residuals,
    const std::vector<double>& x, int m, int tangent, double tol, const std::string& what,
    const std::function<void(const std::vector<double>&, int, double, std::vector<double>*)>& plus =
        nullptr,
    double h = 1e-6) {
  std::vector<double> r(m), J(static_cast<size_t>(m) * tangent);
  ASSERT_TRUE(residuals(x, &r, &J)) << what;
  for (int k = 0; k < tangent; ++k) {
    std::vector<double> xp = x, xm = x;
    if (plus) {
      plus(x, k, h, &xp);
      plus(x, k, -h, &xm);
    } else {
      xp[k] += h;
      xm[k] -= h;
    }
    std::vector<double> rp(m), rm(m);
    ASSERT_TRUE(residuals(xp, &rp, nullptr)) << what;
    ASSERT_TRUE(residuals(xm, &rm, nullptr)) << what;
    for (int i = 0; i < m; ++i) {
      const double numeric = (rp[i] - rm[i]) / (2 * h);
      EXPECT_NEAR(J[static_cast<size_t>(i) * tangent + k], numeric,
                  tol * std::max(1.0, std::abs(numeric)))
          << what << ": residual " << i << ", direction " << k;
    }
  }
}

}  // namespace sdslam::testing
