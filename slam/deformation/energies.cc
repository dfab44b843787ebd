#include "slam/deformation/energies.h"

#include <ceres/dynamic_autodiff_cost_function.h>

#include <cmath>

namespace sdslam {

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  if (theta < 1e-12) return Eigen::Matrix3d::Identity() + Skew(w);
  return Eigen::AngleAxisd(theta, w / theta).toRotationMatrix();
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d InverseLeftJacobianSO3(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d S = Skew(phi);
  double c;
  if (theta < 1e-4)
    c = 1.0 / 12 + theta * theta / 720;
  else
    c = 1.0 / (theta * theta) - (1 + std::cos(theta)) / (2 * theta * std::sin(theta));
  return Eigen::Matrix3d::Identity() - 0.5 * S + c * S * S;
}

void PoseToBlock(const Rigid3d& T, double* b) {
  const Eigen::Quaterniond q = T.rotation.normalized();
  b[0] = q.x();
  b[1] = q.y();
  b[2] = q.z();
  b[3] = q.w();
  b[4] = T.translation.x();
  b[5] = T.translation.y();
  b[6] = T.translation.z();
}

Rigid3d PoseFromBlock(const double* b) {
  return Rigid3d(Eigen::Quaterniond(b[3], b[0], b[1], b[2]).normalized(),
                 Eigen::Vector3d(b[4], b[5], b[6]));
}

bool PoseManifold::Plus(const double* x, const double* delta, double* out) const {
  const Rigid3d T = PoseFromBlock(x);
  const Eigen::Vector3d w(delta[0], delta[1], delta[2]), v(delta[3], delta[4], delta[5]);
  const Rigid3d P(Eigen::Quaterniond(ExpSO3(w)) * T.rotation, T.translation + v);
  PoseToBlock(P, out);
  return true;
}

bool PoseManifold::PlusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topRows<6>().setIdentity();
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* out) const {
  const Rigid3d Y = PoseFromBlock(y), X = PoseFromBlock(x);
  const Eigen::Vector3d w = LogSO3(Y.R() * X.R().transpose());
  const Eigen::Vector3d v = Y.translation - X.translation;
  for (int k = 0; k < 3; ++k) {
    out[k] = w[k];
    out[k + 3] = v[k];
  }
  return true;
}

bool PoseManifold::MinusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.leftCols<6>().setIdentity();
  return true;
}

bool ReprojectionCost::Evaluate(double const* const* p, double* residuals,
                                double** jacobians) const {
  const Eigen::Quaterniond q(p[0][3], p[0][0], p[0][1], p[0][2]);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const Eigen::Vector3d t(p[0][4], p[0][5], p[0][6]);
  const Eigen::Vector3d X = bary_[0] * Eigen::Map<const Eigen::Vector3d>(p[1]) +
                            bary_[1] * Eigen::Map<const Eigen::Vector3d>(p[2]) +
                            bary_[2] * Eigen::Map<const Eigen::Vector3d>(p[3]);
  const Eigen::Vector3d RX = R * X;
  const Eigen::Vector3d pc = RX + t;
  if (!(pc.z() > 1e-9)) return false;  // behind the camera: reject the step
  const double iz = 1.0 / pc.z();
  residuals[0] = fx_ * pc.x() * iz + cx_ - uv_.x();
  residuals[1] = fy_ * pc.y() * iz + cy_ - uv_.y();
  if (!jacobians) return true;
  Eigen::Matrix<double, 2, 3> Jpi;
  Jpi << fx_ * iz, 0, -fx_ * pc.x() * iz * iz, 0, fy_ * iz, -fy_ * pc.y() * iz * iz;
  if (jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[0]);
    J.leftCols<3>() = -Jpi * Skew(RX);  // d/dw of Exp(w) R X
    J.block<2, 3>(0, 3) = Jpi;
    J.col(6).setZero();
  }
  const Eigen::Matrix<double, 2, 3> JR = Jpi * R;
  for (int k = 0; k < 3; ++k)
    if (jacobians[k + 1]) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> m_(jacobians[k + 1]);
      m_ = bary_[k] * JR;
    }
  return true;
}

bool StretchCost::Evaluate(double const* const* p, double* residuals, double** jacobians) const {
  const Eigen::Vector3d d =
      Eigen::Map<const Eigen::Vector3d>(p[0]) - Eigen::Map<const Eigen::Vector3d>(p[1]);
  const double len = d.norm();
  residuals[0] = len / d0_ - 1;
  if (!jacobians) return true;
  const Eigen::Vector3d g =
      len > 1e-15 ? Eigen::Vector3d(d / (len * d0_)) : Eigen::Vector3d::Zero();
  if (jacobians[0]) {
    Eigen::Map<Eigen::Vector3d> m_(jacobians[0]);
    m_ = g;
  }
  if (jacobians[1]) {
    Eigen::Map<Eigen::Vector3d> m_(jacobians[1]);
    m_ = -g;
  }
  return true;
}

namespace {
constexpr double kBendEps = 1e-9;  // metres: smooths |L| at 0
}

BendingLengthCost::BendingLengthCost(const Template::Ring& ring, double scale)
    : weights_(ring.weights), scale_(scale) {
  rest_norm_ = std::sqrt(ring.rest_laplacian.squaredNorm() + kBendEps * kBendEps);
  mutable_parameter_block_sizes()->assign(1 + weights_.size(), 3);
  set_num_residuals(1);
}

bool BendingLengthCost::Evaluate(double const* const* p, double* residuals,
                                 double** jacobians) const {
  Eigen::Vector3d L = -Eigen::Map<const Eigen::Vector3d>(p[0]);
  for (size_t k = 0; k < weights_.size(); ++k)
    L += weights_[k] * Eigen::Map<const Eigen::Vector3d>(p[k + 1]);
  const double s = std::sqrt(L.squaredNorm() + kBendEps * kBendEps);
  residuals[0] = (s - rest_norm_) / scale_;
  if (!jacobians) return true;
  const Eigen::Vector3d g = L / (s * scale_);
  if (jacobians[0]) {
    Eigen::Map<Eigen::Vector3d> m_(jacobians[0]);
    m_ = -g;
  }
  for (size_t k = 0; k < weights_.size(); ++k)
    if (jacobians[k + 1]) {
      Eigen::Map<Eigen::Vector3d> m_(jacobians[k + 1]);
      m_ = weights_[k] * g;
    }
  return true;
}

namespace {
// The Laplacian in the node's frame: e1 along the edge to neighbour a, n normal to the plane of
// the edges to a and b, e2 = n x e1.
template <typename T>
void LocalLaplacian(T const* const* p, const std::vector<double>& w, int a, int b, T* out) {
  using V3 = Eigen::Matrix<T, 3, 1>;
  const V3 xi(p[0][0], p[0][1], p[0][2]);
  V3 L = -xi;
  for (size_t k = 0; k < w.size(); ++k) L += T(w[k]) * V3(p[k + 1][0], p[k + 1][1], p[k + 1][2]);
  const V3 ea = V3(p[a + 1][0], p[a + 1][1], p[a + 1][2]) - xi;
  const V3 eb = V3(p[b + 1][0], p[b + 1][1], p[b + 1][2]) - xi;
  const V3 e1 = ea.normalized();
  const V3 n = ea.cross(eb).normalized();
  const V3 e2 = n.cross(e1);
  out[0] = L.dot(e1);
  out[1] = L.dot(e2);
  out[2] = L.dot(n);
}

struct BendingVectorFunctor {
  std::vector<double> weights;
  int a = 0, b = 1;
  double rest[3];
  double scale;
  template <typename T>
  bool operator()(T const* const* p, T* residuals) const {
    T local[3];
    LocalLaplacian(p, weights, a, b, local);
    for (int k = 0; k < 3; ++k) residuals[k] = (local[k] - T(rest[k])) / T(scale);
    return true;
  }
};
}  // namespace

ceres::CostFunction* MakeBendingVectorCost(const Template::Ring& ring, const MatrixX3d& rest,
                                           double scale) {
  auto* f = new BendingVectorFunctor;
  f->weights = ring.weights;
  f->scale = scale;
  // The frame's second edge: the neighbour most orthogonal to the first (well conditioned).
  const Eigen::Vector3d xi = rest.row(ring.node),
                        ea = Eigen::Vector3d(rest.row(ring.neighbours[0])) - xi;
  double best = -1;
  for (size_t k = 1; k < ring.neighbours.size(); ++k) {
    const Eigen::Vector3d eb = Eigen::Vector3d(rest.row(ring.neighbours[k])) - xi;
    const double c = ea.normalized().cross(eb.normalized()).norm();
    if (c > best) {
      best = c;
      f->b = static_cast<int>(k);
    }
  }
  std::vector<std::vector<double>> blocks(1 + ring.neighbours.size());
  blocks[0] = {xi.x(), xi.y(), xi.z()};
  for (size_t k = 0; k < ring.neighbours.size(); ++k) {
    const Eigen::Vector3d x = rest.row(ring.neighbours[k]);
    blocks[k + 1] = {x.x(), x.y(), x.z()};
  }
  std::vector<const double*> ptrs;
  for (const auto& bl : blocks) ptrs.push_back(bl.data());
  LocalLaplacian<double>(ptrs.data(), f->weights, f->a, f->b, f->rest);
  auto* cost = new ceres::DynamicAutoDiffCostFunction<BendingVectorFunctor, 4>(f);
  for (size_t k = 0; k < blocks.size(); ++k) cost->AddParameterBlock(3);
  cost->SetNumResiduals(3);
  return cost;
}

bool RestPullCost::Evaluate(double const* const* p, double* residuals, double** jacobians) const {
  {
    Eigen::Map<Eigen::Vector3d> m_(residuals);
    m_ = (Eigen::Map<const Eigen::Vector3d>(p[0]) - rest_) / scale_;
  }
  if (jacobians && jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> m_(jacobians[0]);
    m_ = Eigen::Matrix3d::Identity() / scale_;
  }
  return true;
}

RigidDriftCost::RigidDriftCost(const std::vector<Eigen::Vector3d>& rest, double scale)
    : scale_(scale) {
  centroid_.setZero();
  for (const auto& x : rest) centroid_ += x;
  centroid_ /= std::max<size_t>(1, rest.size());
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (const auto& x : rest) {
    const Eigen::Vector3d r = x - centroid_;
    rest_.push_back(r);
    inertia += r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
  }
  // Nodes on a line leave the rotation about it free: regularise.
  inertia += 1e-9 * Eigen::Matrix3d::Identity();
  inertia_inv_ = inertia.inverse();
  mutable_parameter_block_sizes()->assign(rest.size(), 3);
  set_num_residuals(6);
}

bool RigidDriftCost::Evaluate(double const* const* p, double* residuals, double** jacobians) const {
  const size_t n = rest_.size();
  Eigen::Vector3d mean_d = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = Eigen::Map<const Eigen::Vector3d>(p[i]) - (rest_[i] + centroid_);
    mean_d += d / n;
    moment += rest_[i].cross(d);
  }
  const Eigen::Vector3d angle = inertia_inv_ * moment;  // least-squares small rotation
  Eigen::Map<Eigen::Matrix<double, 6, 1>> r(residuals);
  r.head<3>() = mean_d / scale_;
  r.tail<3>() =
      angle * (std::sqrt(rest_.empty() ? 0.0 : inertia_inv_.inverse().trace() / (2 * n)) / scale_);
  if (!jacobians) return true;
  const double rot_scale =
      std::sqrt(rest_.empty() ? 0.0 : inertia_inv_.inverse().trace() / (2 * n)) / scale_;
  for (size_t i = 0; i < n; ++i) {
    if (!jacobians[i]) continue;
    Eigen::Map<Eigen::Matrix<double, 6, 3, Eigen::RowMajor>> J(jacobians[i]);
    J.topRows<3>() = Eigen::Matrix3d::Identity() / (n * scale_);
    J.bottomRows<3>() = rot_scale * inertia_inv_ * Skew(rest_[i]);
  }
  return true;
}

bool CameraMotionCost::Evaluate(double const* const* p, double* residuals,
                                double** jacobians) const {
  const Rigid3d T = PoseFromBlock(p[0]);
  const Eigen::Matrix3d R_rel = T.R() * prev_.R().transpose();
  const Eigen::Vector3d phi = LogSO3(R_rel);
  const Eigen::Vector3d a = R_rel * prev_.translation;
  const Eigen::Vector3d t_rel = T.translation - a;
  Eigen::Map<Eigen::Matrix<double, 6, 1>> r(residuals);
  r.head<3>() = phi;
  r.tail<3>() = t_rel;
  r = sqrt_w_.asDiagonal() * r;
  if (!jacobians || !jacobians[0]) return true;
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobians[0]);
  J.setZero();
  J.block<3, 3>(0, 0) = InverseLeftJacobianSO3(phi);
  J.block<3, 3>(3, 0) = Skew(a);
  J.block<3, 3>(3, 3).setIdentity();
  J.leftCols<6>() = sqrt_w_.asDiagonal() * J.leftCols<6>();
  return true;
}

}  // namespace sdslam
