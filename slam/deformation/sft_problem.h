// The deformable optimisation's problem, shared by its two solvers (sft_optimizer.cc): the
// residual terms of eq. 4-5 for the current inliers, solved by Ceres (sft_problem.cc) or by the
// banded Levenberg-Marquardt fast path (sft_banded.cc). Private to slam/deformation/.
#pragma once

#include <ceres/ceres.h>

#include <memory>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/rigid3.h"
#include "slam/deformation/sft_optimizer.h"
#include "slam/deformation/template.h"

namespace sdslam {

// One residual block of the problem, shared by both solvers. Blocks: -1 is the pose, n >= 0 the
// node n.
struct Term {
  std::unique_ptr<ceres::CostFunction> cost;
  double scale = 1;  // the term's weight (ScaledLoss)
  double huber = 0;  // Huber threshold on the residual norm; 0 = squared loss
  std::vector<int> blocks;
};

// The terms of eq. 4-5 for the current inliers, with the free nodes; `start`: the nodes the
// frame starts from (SftOptions::start_weight's pull; may be null when that weight is 0).
std::vector<Term> BuildTerms(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                             const std::vector<SftObservation>& obs,
                             const std::vector<bool>& inlier, const std::vector<bool>& is_free,
                             const std::vector<int>& zone, const Camera& camera,
                             const Rigid3d& previous, const SftOptions& o,
                             const MatrixX3d* start = nullptr);

using NodeMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct SolveResult {
  bool ok = true;
  std::string message;
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;
  int rejected_attempts = 0;  // banded: damped steps that failed or did not lower the cost
};

SolveResult SolveWithCeres(std::vector<Term>& terms, const std::vector<bool>& is_free,
                           const SftOptions& o, double* pose, NodeMatrix* nodes);

// The banded fast path: `zone` the free nodes in order, `narrow` SftOptions::banded_narrow.
SolveResult SolveBanded(std::vector<Term>& terms, const std::vector<int>& zone, bool narrow,
                        const SftOptions& o, double* pose, NodeMatrix* nodes);

}  // namespace sdslam
