// The terms of the deformable tracking cost (paper eq. 4 and 5) as Ceres cost functions, with
// analytic Jacobians except for the vector form of bending (automatic differentiation).
//
// The camera pose is one 7-double block [qx qy qz qw tx ty tz] of cam_from_world with
// PoseManifold: a left perturbation (R <- Exp(w) R, t <- t + v). Its cost functions write their
// tangent-space Jacobian (d residual / d [w v]) in the first 6 columns of the 7, and the
// manifold's PlusJacobian is [I6; 0], so Ceres composes them into exactly that tangent Jacobian.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/rigid3.h"
#include "slam/deformation/template.h"

namespace sdslam {

class PoseManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

void PoseToBlock(const Rigid3d& cam_from_world, double* block);
Rigid3d PoseFromBlock(const double* block);

// SO(3) helpers.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w);
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);
Eigen::Matrix3d InverseLeftJacobianSO3(const Eigen::Vector3d& phi);
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Reprojection of an embedded point (pixels): pi(R (sum_k b_k x_k) + t) - uv. Blocks: pose, 3
// nodes.
class ReprojectionCost : public ceres::SizedCostFunction<2, 7, 3, 3, 3> {
 public:
  ReprojectionCost(const Camera& camera, const Eigen::Vector3d& bary, const Eigen::Vector2d& uv)
      : fx_(camera.fx), fy_(camera.fy), cx_(camera.cx), cy_(camera.cy), bary_(bary), uv_(uv) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double fx_, fy_, cx_, cy_;
  Eigen::Vector3d bary_;
  Eigen::Vector2d uv_;
};

// Stretching of an edge: |x_a - x_b| / d0 - 1.
class StretchCost : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  explicit StretchCost(double rest_length) : d0_(rest_length) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double d0_;
};

// Bending, DefSLAM's form: the change of the length of a node's Laplacian vector (rest weights),
// over the mean edge length. Blocks: the node, then its neighbours in ring order.
class BendingLengthCost : public ceres::DynamicCostFunction {
 public:
  BendingLengthCost(const Template::Ring& ring, double scale);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<double> weights_;
  double rest_norm_, scale_;
};

// Bending, vector form: the change of the Laplacian vector expressed in the node's own frame
// (first edge, normal, their cross product), so a rigid motion costs nothing.
ceres::CostFunction* MakeBendingVectorCost(const Template::Ring& ring, const MatrixX3d& rest,
                                           double scale);

// A weak pull of a node toward its rest position: (x - x0) / scale.
class RestPullCost : public ceres::SizedCostFunction<3, 3> {
 public:
  RestPullCost(const Eigen::Vector3d& rest, double scale) : rest_(rest), scale_(scale) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d rest_;
  double scale_;
};

// A weak pull of the rigid placement of a set of nodes toward rest: the mean displacement and
// the small-angle rotation of the set about its rest centroid, over the mean edge length. It
// fixes the gauge (template and camera moving together) without resisting deformation that
// leaves the set's centroid and orientation in place. Blocks: the nodes, 3 each.
class RigidDriftCost : public ceres::DynamicCostFunction {
 public:
  RigidDriftCost(const std::vector<Eigen::Vector3d>& rest, double scale);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<Eigen::Vector3d> rest_;  // relative to the rest centroid
  Eigen::Vector3d centroid_;
  Eigen::Matrix3d inertia_inv_;  // inverse of sum (|r|^2 I - r r^T): angular displacement
  double scale_;
};

// Camera motion prior (eq. 5): sqrt(W) xi, xi = log(T_t T_{t-1}^-1) in the decoupled form
// (rotation vector of R_t R_{t-1}^T; translation of the relative motion).
class CameraMotionCost : public ceres::SizedCostFunction<6, 7> {
 public:
  CameraMotionCost(const Rigid3d& previous_cam_from_world,
                   const Eigen::Matrix<double, 6, 1>& sqrt_information)
      : prev_(previous_cam_from_world), sqrt_w_(sqrt_information) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Rigid3d prev_;
  Eigen::Matrix<double, 6, 1> sqrt_w_;
};

}  // namespace sdslam
