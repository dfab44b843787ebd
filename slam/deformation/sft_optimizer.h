// Deformable tracking of one frame (paper eq. 4-5, DefSLAM's shape-from-template): the camera
// pose and the positions of the template nodes near the observed points, by robust
// Levenberg-Marquardt in rounds that drop outliers with tighter and tighter thresholds.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/rigid3.h"
#include "slam/deformation/banded_solver.h"
#include "slam/deformation/template.h"

namespace sdslam {

enum class BendingForm { kLength, kVector, kNone };
const char* BendingFormName(BendingForm b);  // length | vector | none
bool ParseBendingForm(const std::string& s, BendingForm* b);

// The per-frame problem's solver: Ceres (the reference) or "banded", our Levenberg-Marquardt
// over the same residuals with a banded Cholesky of the node block and the pose eliminated by
// a Schur complement.
enum class SftSolver { kCeres, kBanded };
const char* SftSolverName(SftSolver s);  // ceres | banded
bool ParseSftSolver(const std::string& s, SftSolver* out);

// Ceres' linear solver: SPARSE_NORMAL_CHOLESKY (Eigen's simplicial LDLT), CGNR (conjugate
// gradients, Jacobi preconditioner) or DENSE_NORMAL_CHOLESKY.
enum class SftLinearSolver { kSparseCholesky, kCgnr, kDenseCholesky };
const char* SftLinearSolverName(SftLinearSolver s);  // sparse-cholesky | cgnr | dense-cholesky
bool ParseSftLinearSolver(const std::string& s, SftLinearSolver* out);

struct SftOptions {
  // Term weights; each term is normalised by its count, so weights do not depend on how many
  // points, edges or nodes are involved.
  double reprojection_weight = 1.0;  // per observation, pixels^2
  double huber_px = 3.0;             // Huber threshold of the reprojection, pixels
  double stretch_weight = 2e4;       // (relative edge-length change)^2, per edge
  double bending_weight = 20;        // (Laplacian change / mean edge)^2, per interior node
  BendingForm bending = BendingForm::kLength;  // DefSLAM's |L| change, or the vector form
  double rest_weight = 3.0;  // (displacement from rest / mean edge)^2, per free node
  // (displacement from the nodes the frame starts from / mean edge)^2, per free node: holds the
  // shape near the given one (the last tracked frame's) while the pose moves freely; 0: off.
  // The system sets it only for a frame step 2 alone brings back
  // (LocalMapOptions::rescue_shape_weight).
  double start_weight = 0.0;
  double drift_weight = 0.0;  // rigid placement of the free nodes vs rest (mean shift and rotation,
                              // over the mean edge)^2: fixes the gauge of template + camera;
                              // couples all free nodes (a dense block), so off by default
  Eigen::Matrix<double, 6, 1>
      camera_prior =  // diag(W) of xi^T W xi: rotation (rad^-2), translation (m^-2)
      (Eigen::Matrix<double, 6, 1>() << 10, 10, 10, 10, 10, 10).finished();
  int rings = 1;  // free nodes: faces with observations grown by this many rings
  // Robustness by rounds: solve, drop observations above the threshold, solve again.
  std::vector<double> outlier_thresholds_px = {6.0, 4.0, 2.5};
  int iterations_per_round = 5;
  double function_tolerance =
      1e-6;  // stop a round when a step lowers the cost by less than this, relative
  // The last solve of the rounds (the last round, or the one after which the inliers stay as
  // they are) goes on from where it stopped, with `final_round_tolerance`, until this many
  // iterations in all have run (a solve that already reached that tolerance stops on its first
  // step again); 0: no more than any other round. Solved that far, the solution no longer
  // depends on the solver's path (Ceres and the banded solver agree, docs/deformation.md);
  // stopped early, it does.
  int final_round_iterations = 0;
  double final_round_tolerance = 1e-8;
  SftLinearSolver linear_solver = SftLinearSolver::kSparseCholesky;  // Ceres only
  SftSolver solver = SftSolver::kCeres;
  // banded: the band holds the nodes that share a face; the bending ring's wider couplings
  // are bounded on the diagonal (a majorant of the Gauss-Newton matrix: same minimum, the band
  // half as wide). false: the exact Gauss-Newton matrix in a band twice as wide.
  bool banded_narrow = true;
  // banded: how its system is factorised (banded_solver.h); kByRows, until session 38, is kept
  // so that the tables made with it reproduce.
  BandedFactorisation banded_factorisation = BandedFactorisation::kRightLooking;
  int num_threads = 1;  // Ceres only
  // banded: each Levenberg-Marquardt attempt runs beside the one its rejection would try next
  // (10x the damping, the same linearisation) on a second thread, which the calling thread
  // keeps (core/thread_pool.h); the attempts are taken in order, so the result is the same to
  // the byte as one at a time. It saves the time of rejected attempts (at level 4 more than
  // half the first attempts of a pair: 1259 of 2251 over seed 2's first 100 frames) and costs
  // a handoff per pair and a second core while a solve runs.
  bool speculative_attempts = true;
  // banded: the Levenberg-Marquardt damping (times each unknown's own curvature) at a round's
  // start, its factor after an accepted step and after a rejected one.
  double damping_start = 1e-4;
  double damping_down = 0.3;
  double damping_up = 10.0;
  // A second start (off at 0): the frame is also solved from the given nodes moved this
  // fraction of the way back to rest (same pose start, `restart_iterations` per round), and the
  // solution with the lower consensus score is kept: sum over ALL observations of
  // min(e^2, cap^2), e the reprojection error in pixels. The two solutions' own costs cannot be
  // compared: each is normalised over its own inliers. Why (docs/deformation.md): sequential
  // tracking can slide into a tilted local minimum that a start halfway to rest leaves.
  double restart_blend = 0.0;
  int restart_iterations = 15;
  double restart_score_cap_px = 4.0;
  bool Check(std::string* why) const;
};

struct SftObservation {
  int point = 0;  // index into the embedded points
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
};

struct SftSummary {
  bool ok = false;
  std::string message;  // why it failed, or Ceres' termination of the last round
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;         // LM iterations over all rounds
  int rejected_attempts = 0;  // banded: damped steps that failed or did not lower the cost
  int rounds = 0;
  int observations = 0, inliers = 0;
  int free_nodes = 0;
  double time_ms = 0;
  double rms_reprojection_px = 0;  // over the final inliers
  bool restarted = false;          // the second start (restart_blend) won
};

// Optimises cam_from_world and the free nodes of X (world positions, #V x 3) for one frame.
// `previous` is the last frame's pose (for the motion prior); `inlier` (optional) receives the
// final inlier flag of each observation.
SftSummary OptimizeFrame(const Template& tmpl, const std::vector<EmbeddedPoint>& points,
                         const std::vector<SftObservation>& observations, const Camera& camera,
                         const Rigid3d& previous, const SftOptions& options,
                         Rigid3d* cam_from_world, MatrixX3d* X,
                         std::vector<bool>* inlier = nullptr);

}  // namespace sdslam
