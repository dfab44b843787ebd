#include "slam/mapping/bspline_grid.h"

#include <map>
#include <mutex>

#include <algorithm>

namespace sdslam {

namespace {
// Uniform cubic B-spline basis on u in [0, 1) and its first two derivatives.
void Cubic(double u, double b[4], double d1[4], double d2[4]) {
  const double u2 = u * u, u3 = u2 * u;
  b[0] = (1 - 3 * u + 3 * u2 - u3) / 6;
  b[1] = (4 - 6 * u2 + 3 * u3) / 6;
  b[2] = (1 + 3 * u + 3 * u2 - 3 * u3) / 6;
  b[3] = u3 / 6;
  d1[0] = (-3 + 6 * u - 3 * u2) / 6;
  d1[1] = (-12 * u + 9 * u2) / 6;
  d1[2] = (3 + 6 * u - 9 * u2) / 6;
  d1[3] = 3 * u2 / 6;
  d2[0] = (6 - 6 * u) / 6;
  d2[1] = (-12 + 18 * u) / 6;
  d2[2] = (6 - 18 * u) / 6;
  d2[3] = 6 * u / 6;
}
}  // namespace

CubicBSplineGrid::CubicBSplineGrid(const Eigen::Vector2d& origin, double extent, int cells)
    : origin_(origin), h_(extent * (1 + 1e-6) / cells), g_(cells) {}

bool CubicBSplineGrid::Covering(const std::vector<Eigen::Vector2d>& points, int cells,
                                CubicBSplineGrid* grid) {
  if (points.empty()) return false;
  Eigen::Vector2d lo = points[0], hi = points[0];
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  if (!(extent > 1e-9)) return false;
  *grid = CubicBSplineGrid(lo, extent, cells);
  return true;
}

void CubicBSplineGrid::Basis(const Eigen::Vector2d& x, int order, double w[6][16],
                             int idx[16]) const {
  const double tx = std::clamp((x.x() - origin_.x()) / h_, 0.0, g_ - 1e-9);
  const double ty = std::clamp((x.y() - origin_.y()) / h_, 0.0, g_ - 1e-9);
  const int ix = std::min(static_cast<int>(tx), g_ - 1),
            iy = std::min(static_cast<int>(ty), g_ - 1);
  double bx[4], dx[4], ddx[4], by[4], dy[4], ddy[4];
  Cubic(tx - ix, bx, dx, ddx);
  Cubic(ty - iy, by, dy, ddy);
  const double s1 = 1 / h_, s2 = 1 / (h_ * h_);
  const int n = side();
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a) {
      const int k = b * 4 + a;
      idx[k] = (iy + b) * n + (ix + a);
      w[0][k] = bx[a] * by[b];
      if (order >= 1) {
        w[1][k] = dx[a] * by[b] * s1;
        w[2][k] = bx[a] * dy[b] * s1;
      }
      if (order >= 2) {
        w[3][k] = ddx[a] * by[b] * s2;
        w[4][k] = dx[a] * dy[b] * s2;
        w[5][k] = bx[a] * ddy[b] * s2;
      }
    }
}

Eigen::MatrixXd CubicBSplineGrid::BendingEnergy(int q) const {
  // The form depends on the cell size only through a factor 1 / h^2 (second derivatives h^-2
  // each, squared, times the area element h^2): computed once per (cells, samples) on unit
  // cells and scaled. The mapping thread and the tracking thread may both ask for it.
  static std::mutex mutex;
  static std::map<std::pair<int, int>, Eigen::MatrixXd> cache;
  const Eigen::MatrixXd* unit = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find({g_, q});
    if (it == cache.end()) {
      const CubicBSplineGrid u(Eigen::Vector2d::Zero(), g_, g_);
      const int m = num_controls();
      Eigen::MatrixXd R = Eigen::MatrixXd::Zero(m, m);
      double w[6][16];
      int idx[16];
      const double hu = u.cell_size(), area = (hu / q) * (hu / q);
      for (int cy = 0; cy < g_ * q; ++cy)
        for (int cx = 0; cx < g_ * q; ++cx) {
          u.Basis(hu / q * Eigen::Vector2d(cx + 0.5, cy + 0.5), 2, w, idx);
          for (int d : {3, 4, 5}) {
            const double f = (d == 4 ? 2.0 : 1.0) * area;
            for (int a = 0; a < 16; ++a)
              for (int b = 0; b < 16; ++b) R(idx[a], idx[b]) += f * w[d][a] * w[d][b];
          }
        }
      it = cache.emplace(std::make_pair(g_, q), std::move(R)).first;
    }
    unit = &it->second;  // std::map nodes stay where they are
  }
  const double hu = CubicBSplineGrid(Eigen::Vector2d::Zero(), g_, g_).cell_size();  // unit cells
  return *unit * (hu * hu) / (h_ * h_);
}

}  // namespace sdslam
