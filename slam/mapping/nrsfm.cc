#include "slam/mapping/nrsfm.h"

#include "core/check.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace sdslam {

bool NrsfmOptions::Check(std::string* why) const {
  return CheckOption(k_range > 0, "k_range must be > 0", why) &&
         CheckOption(starts_per_side >= 1, "starts_per_side must be >= 1", why) &&
         CheckOption(iterations >= 1, "iterations must be >= 1", why) &&
         CheckOption(refine_starts >= 1, "refine_starts must be >= 1", why) &&
         CheckOption(max_residual > 0, "max_residual must be > 0", why) &&
         CheckOption(max_uncertainty > 0, "max_uncertainty must be > 0", why);
}

namespace {

// The metric tensor over rho^2 at normalised x for k.
Eigen::Matrix2d Metric(const Eigen::Vector2d& x, const Eigen::Vector2d& k) {
  const double u = x.x(), v = x.y(), q = 1 + u * u + v * v;
  Eigen::Matrix2d g;
  g(0, 0) = 1 - 2 * k.x() * u + k.x() * k.x() * q;
  g(1, 1) = 1 - 2 * k.y() * v + k.y() * k.y() * q;
  g(0, 1) = g(1, 0) = -k.x() * v - k.y() * u + k.x() * k.y() * q;
  return g;
}

// k' of the other view, linear in k, from the transformation of the Christoffel symbols:
// J G(k)_ij - d2eta_ij = G'(k')(J_i, J_j) for ij in {11, 12, 22} (6 equations, least squares).
// The system matrix does not depend on k and the right side is affine in it, so k' = M k + c.
struct AffineK {
  Eigen::Matrix2d M;
  Eigen::Vector2d c;
  Eigen::Vector2d operator()(const Eigen::Vector2d& k) const { return M * k + c; }
};

AffineK OtherKMap(const Eigen::Matrix2d& J, const Eigen::Vector2d& hxx, const Eigen::Vector2d& hxy,
                  const Eigen::Vector2d& hyy) {
  // G(k) as two 2x2 matrices: G^1 = [[-2k1, -k2], [-k2, 0]], G^2 = [[0, -k1], [-k1, -2k2]].
  auto gamma = [](const Eigen::Vector2d& kk, int m) {
    Eigen::Matrix2d G;
    if (m == 0)
      G << -2 * kk.x(), -kk.y(), -kk.y(), 0;
    else
      G << 0, -kk.x(), -kk.x(), -2 * kk.y();
    return G;
  };
  const Eigen::Vector2d h[3] = {hxx, hxy, hyy};
  const int ij[3][2] = {{0, 0}, {0, 1}, {1, 1}};
  Eigen::Matrix<double, 6, 2> A, B;
  Eigen::Matrix<double, 6, 1> b0;
  for (int e = 0; e < 3; ++e) {
    const int i = ij[e][0], j = ij[e][1];
    // Left: sum_m J(:, m) G^m_ij(k) - h_ij, linear in k plus the constant -h_ij.
    // Right: G'^m(k')(J_i, J_j), linear in k'.
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d unit = Eigen::Vector2d::Zero();
      unit[c] = 1;
      for (int m = 0; m < 2; ++m) A(2 * e + m, c) = J.col(i).dot(gamma(unit, m) * J.col(j));
      B.block<2, 1>(2 * e, c) = J.col(0) * gamma(unit, 0)(i, j) + J.col(1) * gamma(unit, 1)(i, j);
    }
    b0.segment<2>(2 * e) = -h[e];
  }
  const auto qr = A.colPivHouseholderQr();
  AffineK r;
  r.M = qr.solve(B);
  r.c = qr.solve(b0);
  return r;
}

Eigen::Vector2d ResidualsWithOtherK(const Eigen::Vector2d& x, const Eigen::Vector2d& k,
                                    const Eigen::Vector2d& y, const Eigen::Matrix2d& J,
                                    const Eigen::Vector2d& k2) {
  const Eigen::Matrix2d g1 = Metric(x, k), g2 = J.transpose() * Metric(y, k2) * J;
  // g1 = r g2 for some r > 0: the two cross-ratios vanish. Normalised by the magnitudes so
  // that residuals compare across points.
  const double s = g1.norm() * g2.norm() + 1e-12;
  return Eigen::Vector2d(g1(0, 0) * g2(0, 1) - g1(0, 1) * g2(0, 0),
                         g1(0, 0) * g2(1, 1) - g1(1, 1) * g2(0, 0)) /
         s;
}

// The residuals of ResidualsWithOtherK and their analytic derivatives with respect to k.
Eigen::Vector2d ResidualsAndJacobian(const Eigen::Vector2d& x, const Eigen::Vector2d& k,
                                     const Eigen::Vector2d& y, const Eigen::Matrix2d& J,
                                     const AffineK& other, Eigen::Matrix2d* D) {
  const Eigen::Vector2d k2 = other(k);
  // d Metric / d k_c at (x, k), as symmetric 2x2 matrices.
  auto dmetric = [](const Eigen::Vector2d& p, const Eigen::Vector2d& kk, int c) {
    const double u = p.x(), v = p.y(), q = 1 + u * u + v * v;
    Eigen::Matrix2d d;
    if (c == 0)
      d << -2 * u + 2 * kk.x() * q, -v + kk.y() * q, -v + kk.y() * q, 0;
    else
      d << 0, -u + kk.x() * q, -u + kk.x() * q, -2 * v + 2 * kk.y() * q;
    return d;
  };
  const Eigen::Matrix2d g1 = Metric(x, k), g2 = J.transpose() * Metric(y, k2) * J;
  const double n1 = g1.norm(), n2 = g2.norm(), s = n1 * n2 + 1e-12;
  const double a = g1(0, 0) * g2(0, 1) - g1(0, 1) * g2(0, 0),
               b = g1(0, 0) * g2(1, 1) - g1(1, 1) * g2(0, 0);
  const Eigen::Matrix2d e0 = J.transpose() * dmetric(y, k2, 0) * J,
                        e1 = J.transpose() * dmetric(y, k2, 1) * J;
  for (int c = 0; c < 2; ++c) {
    const Eigen::Matrix2d d1 = dmetric(x, k, c);
    const Eigen::Matrix2d d2 = other.M(0, c) * e0 + other.M(1, c) * e1;
    const double da =
        d1(0, 0) * g2(0, 1) + g1(0, 0) * d2(0, 1) - d1(0, 1) * g2(0, 0) - g1(0, 1) * d2(0, 0);
    const double db =
        d1(0, 0) * g2(1, 1) + g1(0, 0) * d2(1, 1) - d1(1, 1) * g2(0, 0) - g1(1, 1) * d2(0, 0);
    const double dn1 = n1 > 0 ? (g1.array() * d1.array()).sum() / n1 : 0;
    const double dn2 = n2 > 0 ? (g2.array() * d2.array()).sum() / n2 : 0;
    const double ds = dn1 * n2 + n1 * dn2;
    D->col(c) = Eigen::Vector2d(da, db) / s - Eigen::Vector2d(a, b) * ds / (s * s);
  }
  return Eigen::Vector2d(a, b) / s;
}

}  // namespace

Eigen::Vector2d IsometryResidualsJacobian(const Eigen::Vector2d& x, const Eigen::Vector2d& k,
                                          const Eigen::Vector2d& y, const Eigen::Matrix2d& J,
                                          const Eigen::Vector2d& hxx, const Eigen::Vector2d& hxy,
                                          const Eigen::Vector2d& hyy, Eigen::Matrix2d* D) {
  return ResidualsAndJacobian(x, k, y, J, OtherKMap(J, hxx, hxy, hyy), D);
}

Eigen::Vector2d IsometryResiduals(const Eigen::Vector2d& x, const Eigen::Vector2d& k,
                                  const Eigen::Vector2d& y, const Eigen::Matrix2d& J,
                                  const Eigen::Vector2d& hxx, const Eigen::Vector2d& hxy,
                                  const Eigen::Vector2d& hyy) {
  return ResidualsWithOtherK(x, k, y, J, OtherKMap(J, hxx, hxy, hyy)(k));
}

Eigen::Vector3d NormalFromK(const Eigen::Vector2d& x, const Eigen::Vector2d& k) {
  Eigen::Vector3d n(k.x(), k.y(), 1 - k.x() * x.x() - k.y() * x.y());
  n.normalize();
  if (n.dot(Eigen::Vector3d(x.x(), x.y(), 1)) > 0) n = -n;  // facing the camera
  return n;
}

NrsfmSummary SolveNormals(const std::vector<Eigen::Vector2d>& points,
                          const std::vector<SplineWarp>& warps, const NrsfmOptions& o,
                          std::vector<NrsfmPoint>* out) {
  NrsfmSummary s;
  std::string why;
  if (!o.Check(&why)) {
    s.message = why;
    return s;
  }
  s.points = static_cast<int>(points.size());
  out->assign(points.size(), NrsfmPoint());
  if (warps.size() < 2) {
    s.message =
        "NRSfM needs at least two warps (three keyframes), got " + std::to_string(warps.size());
    return s;
  }
  for (const auto& w : warps)
    if (!w.fitted()) {
      s.message = "a warp is not fitted";
      return s;
    }
  for (size_t p = 0; p < points.size(); ++p) {
    const Eigen::Vector2d x = points[p];
    struct Pair {
      Eigen::Vector2d y;
      Eigen::Matrix2d J;
      AffineK other;
    };
    std::vector<Pair> pairs;
    for (const auto& w : warps) {
      Pair q;
      Eigen::Vector2d hxx, hxy, hyy;
      q.y = w.Apply(x);
      q.J = w.Jacobian(x);
      w.SecondDerivatives(x, &hxx, &hxy, &hyy);
      q.other = OtherKMap(q.J, hxx, hxy, hyy);
      pairs.push_back(q);
    }
    auto residuals = [&](const Eigen::Vector2d& k) {
      Eigen::VectorXd r(2 * pairs.size());
      for (size_t j = 0; j < pairs.size(); ++j)
        r.segment<2>(2 * j) = ResidualsWithOtherK(x, k, pairs[j].y, pairs[j].J, pairs[j].other(k));
      return r;
    };
    NrsfmPoint best;
    double best_cost = std::numeric_limits<double>::infinity();
    Eigen::Matrix2d best_H = Eigen::Matrix2d::Identity();
    const int n = o.starts_per_side;
    // The cost on the grid of starts; Levenberg-Marquardt from the lowest few.
    std::vector<std::pair<double, Eigen::Vector2d>> starts;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const Eigen::Vector2d k(n == 1 ? 0.0 : -o.k_range + 2 * o.k_range * a / (n - 1),
                                n == 1 ? 0.0 : -o.k_range + 2 * o.k_range * b / (n - 1));
        starts.emplace_back(residuals(k).squaredNorm(), k);
      }
    const int refine = std::min<int>(o.refine_starts, static_cast<int>(starts.size()));
    std::partial_sort(starts.begin(), starts.begin() + refine, starts.end(),
                      [](const auto& l, const auto& r) { return l.first < r.first; });
    for (int st = 0; st < refine; ++st) {
      {
        Eigen::Vector2d k = starts[st].second;
        Eigen::VectorXd r = residuals(k);
        double cost = r.squaredNorm();
        Eigen::Matrix2d H = Eigen::Matrix2d::Identity();
        double mu = 1e-6;
        for (int it = 0; it < o.iterations; ++it) {
          // Analytic Jacobian (2 unknowns).
          Eigen::MatrixXd Jr(r.size(), 2);
          for (size_t j = 0; j < pairs.size(); ++j) {
            Eigen::Matrix2d Dj;
            ResidualsAndJacobian(x, k, pairs[j].y, pairs[j].J, pairs[j].other, &Dj);
            Jr.block<2, 2>(2 * j, 0) = Dj;
          }
          H = Jr.transpose() * Jr;
          const Eigen::Vector2d g = Jr.transpose() * r;
          bool improved = false;
          for (int t = 0; t < 10 && !improved; ++t) {
            const Eigen::Vector2d step = -(H + mu * Eigen::Matrix2d(H.diagonal().asDiagonal()) +
                                           1e-15 * Eigen::Matrix2d::Identity())
                                              .ldlt()
                                              .solve(g);
            const Eigen::VectorXd r2 = residuals(k + step);
            if (r2.squaredNorm() < cost) {
              k += step;
              r = r2;
              const double previous = cost;
              cost = r.squaredNorm();
              mu = std::max(mu * 0.3, 1e-12);
              improved = true;
              if (previous - cost < 1e-16 + 1e-10 * previous) it = o.iterations;
            } else {
              mu *= 10;
            }
          }
          if (!improved) break;
          // Heading for the degenerate family below: no need to follow it further.
          if (k.norm() > 2 * o.k_range * std::sqrt(2.0)) break;
        }
        // Edge-on views (|k| -> infinity) make both metrics rank one and the equations vanish:
        // that degenerate family is not a surface; keep solutions inside the searched range.
        if (k.norm() > 2 * o.k_range * std::sqrt(2.0)) continue;
        if (cost < best_cost) {
          best_cost = cost;
          best.k = k;
          best_H = H;
        }
      }
    }
    best.residual = std::sqrt(best_cost / (2 * pairs.size()));
    // The standard deviation of k along its worst direction: the residuals' variance (their
    // sum of squares over the 2 P - 2 degrees of freedom) over the smallest eigenvalue of the
    // Gauss-Newton Hessian.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(best_H);
    const double variance = best_cost / std::max<double>(1.0, 2.0 * pairs.size() - 2);
    best.uncertainty = es.eigenvalues()(0) > 1e-30 ? std::sqrt(variance / es.eigenvalues()(0))
                                                   : std::numeric_limits<double>::infinity();
    best.normal = NormalFromK(x, best.k);
    best.ok = std::isfinite(best.residual) && best.residual <= o.max_residual &&
              best.uncertainty <= o.max_uncertainty;
    if (best.ok) ++s.solved;
    (*out)[p] = best;
  }
  s.ok = s.solved > 0;
  if (!s.ok) s.message = "no point satisfies the isometry equations (degenerate motion or warps?)";
  return s;
}

bool NormalsFromViews(const std::vector<Eigen::Vector2d>& x0,
                      const std::vector<std::vector<Eigen::Vector2d>>& views, double fx,
                      const WarpOptions& warp, const NrsfmOptions& nrsfm, ViewsNrsfm* out) {
  *out = ViewsNrsfm();
  WarpOptions wo = warp;
  wo.huber_px = warp.huber_px / fx;  // normalised coordinates
  std::vector<SplineWarp> warps(views.size());
  for (size_t j = 0; j < views.size(); ++j) {
    const WarpFitSummary ws = warps[j].Fit(x0, views[j], wo);
    if (!ws.ok) {
      out->failed_view = static_cast<int>(j);
      out->message = ws.message;
      return false;
    }
    out->warp_rms_px.push_back(ws.rms_px * fx);
  }
  // Views that barely moved relative to the reference give warps close to the identity (or a
  // translation): no information about the shape.
  double motion = 0;
  for (const auto& w : warps)
    motion = std::max(motion, (w.Jacobian(x0[x0.size() / 2]) - Eigen::Matrix2d::Identity()).norm());
  if (motion < 1e-4) {
    out->message = "the keyframes are (almost) identical: the warps carry no shape information";
    return false;
  }
  out->summary = SolveNormals(x0, warps, nrsfm, &out->normals);
  out->warps = std::move(warps);
  if (!out->summary.ok) {
    out->message = out->summary.message;
    return false;
  }
  return true;
}

}  // namespace sdslam
