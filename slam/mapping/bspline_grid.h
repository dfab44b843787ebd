// CubicBSplineGrid: the uniform bicubic B-spline basis over a square grid of cells covering a
// rectangle; shared by the image warp (2 outputs) and shape-from-normals (1 output).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace sdslam {

class CubicBSplineGrid {
 public:
  CubicBSplineGrid() = default;
  // `cells` cells per side over a square of side `extent` with corner `origin`.
  CubicBSplineGrid(const Eigen::Vector2d& origin, double extent, int cells);
  // The grid over the bounding square of `points`; false when they cover no area.
  static bool Covering(const std::vector<Eigen::Vector2d>& points, int cells,
                       CubicBSplineGrid* grid);
  double extent() const { return h_ * g_; }
  int cells() const { return g_; }
  int side() const { return g_ + 3; }  // control points per side
  int num_controls() const { return side() * side(); }
  double cell_size() const { return h_; }
  const Eigen::Vector2d& origin() const { return origin_; }

  // The 16 control points influencing x and their weights for the value (row 0), d/dx, d/dy
  // (rows 1-2, if order >= 1) and d2/dx2, d2/dxdy, d2/dy2 (rows 3-5, if order >= 2).
  void Basis(const Eigen::Vector2d& x, int order, double w[6][16], int idx[16]) const;
  // The bending-energy quadratic form (integral of f_xx^2 + 2 f_xy^2 + f_yy^2), num_controls^2.
  Eigen::MatrixXd BendingEnergy(int samples_per_cell = 4) const;

 private:
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double h_ = 1;
  int g_ = 1;
};

}  // namespace sdslam
