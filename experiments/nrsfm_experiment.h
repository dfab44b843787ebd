// The mapping experiment (`sdslam nrsfm`): the ground-truth tracks visible in a set of
// keyframes are the correspondences; warps from the first keyframe to the others, isometric
// NRSfM normals and shape-from-normals are computed for the first keyframe and compared with
// the true surface.
#pragma once

#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/status.h"
#include "io/sequence.h"
#include "slam/mapping/views_surface.h"
#include "slam/photometric/options.h"

namespace sdslam {

struct NrsfmExperimentOptions {
  std::vector<int> keyframes = {0, 5, 10, 15, 20};
  // gt: the ground-truth tracks (with noise_px); lk: the tracks visible in the reference
  // keyframe, tracked from there by the gain-bias LK tracker (`tracker`).
  std::string correspondences = "gt";
  TrackerOptions tracker;
  double noise_px = 0;  // Gaussian noise on the correspondences
  uint64_t seed = 1;
  // The steps: warps, NRSfM, the isometric refinement (on by default; the NRSfM normals and
  // their shape-from-normals alone with refine = false), the surface.
  // The warps 10x less smooth than the mapping job's default: the refinement reads positions
  // through them, and at mandala level 3 the stiffer warps flatten the waves
  // (docs/mapping.md).
  ViewsSurfaceOptions steps = [] {
    ViewsSurfaceOptions s;
    s.warp.smoothness = 1e-5;
    return s;
  }();
  int template_grid = 10;  // nodes per side of the template written as PLY
  bool Check(std::string* why) const;
};

struct NrsfmExperimentResult {
  bool ok = false;
  std::string message;  // why it failed (degenerate input), for the summary
  int points = 0, solved = 0;
  double correspondence_rms_px = 0;  // lk: tracked against true pixels in the other keyframes
  int nrsfm_solved = 0;              // points the infinitesimal-planarity equations accepted
  double nrsfm_median_normal_error_deg = -1;  // of those, against the truth (-1: none)
  IsometricRefineSummary iso;                 // when refined: the start kept
  bool refined_from_nrsfm = false;
  int refine_start = 0;  // the start kept: 0 planes, 1 NRSfM, 2.. a tilted plane
  double refine_ms = 0;  // every start
  double median_normal_error_deg = 0, p90_normal_error_deg = 0;
  double depth_rmse_percent = 0;
  std::vector<double> warp_rms_px;
  TriangleMesh template_mesh;  // in the first keyframe's camera frame, relative scale
};

Status RunNrsfmExperiment(const SequenceReader& seq, const NrsfmExperimentOptions& o,
                          NrsfmExperimentResult* r);

}  // namespace sdslam
