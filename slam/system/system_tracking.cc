#include "slam/system/system_impl.h"

namespace sdslam {

void System::Impl::EmitPoints(const std::vector<SftObservation>& obs,
                              const std::vector<bool>& inlier, FrameResult* out,
                              size_t first_step2) const {
  const Embedding& emb = map.embedding();
  for (size_t i = 0; i < obs.size(); ++i) {
    const long id = GlobalId(emb.id(obs[i].point));
    out->associations.push_back({id, obs[i].uv, i >= first_step2 ? 2 : 1, inlier[i]});
    if (inlier[i])
      out->points.push_back({id, obs[i].uv, cam_from_world * map.PointInWorld(obs[i].point)});
  }
}

void System::Impl::EmitRejected(const std::vector<SftObservation>& obs, size_t first_step2,
                                FrameResult* out) const {
  for (size_t i = 0; i < obs.size(); ++i)
    out->associations.push_back(
        {GlobalId(map.embedding().id(obs[i].point)), obs[i].uv, i >= first_step2 ? 2 : 1, false});
}

std::vector<SftObservation> System::Impl::ObservationsOfTracked() const {
  std::vector<SftObservation> obs;
  for (const MapPoint& p : map.points()) {
    const int slot = map.embedding().slot(p.id);
    if (p.tracked && p.embedded && slot >= 0) obs.push_back({slot, p.uv});
  }
  return obs;
}

// Marks the points of `obs` tracked at their observation when inliers, untracked otherwise;
// returns the inliers.
int System::Impl::KeepInliers(const std::vector<SftObservation>& obs,
                              const std::vector<bool>& inlier) {
  int n = 0;
  for (size_t i = 0; i < obs.size(); ++i) {
    MapPoint& p = map.point(map.embedding().id(obs[i].point));
    if (inlier[i]) {
      p.tracked = true;
      p.pending = 0;
      p.uv = obs[i].uv;
      ++n;
    } else {
      p.tracked = false;
      if (o.step1.keep_rejected > 0) {
        p.pending = std::max(p.pending, 1);
        p.uv = obs[i].uv;
      }
    }
  }
  return n;
}

// LOST: the outcome is set, every later frame starts from the last tracked one.
void System::Impl::MarkLost(FrameResult* out) {
  velocity.reset();
  for (MapPoint& p : map.points()) p.pending = 0;
  out->state = TrackingState::kLost;
  ++stats.lost;
  last_lost = true;
  support.clear();
}

// An abrupt change of the image (a cut, a covered lens, a flash), or a view that does not
// match the last tracked frame after a loss: true and LOST, every track dropped.
bool System::Impl::AbruptChange(const cv::Mat& small, FrameResult* out) {
  const double ncc_previous = FrameCorrelation(previous_small, small);
  // After a loss, the local map can only be searched from the last pose if the view looks
  // like the last tracked frame again (anything else is relocalisation's job).
  const double ncc_last_ok = last_lost ? FrameCorrelation(last_ok_small, small) : 1.0;
  previous_small = small;
  if (ncc_previous >= o.loss.min_frame_ncc && ncc_last_ok >= o.loss.min_frame_ncc) return false;
  for (MapPoint& p : map.points()) p.tracked = false;
  char why[160];
  if (ncc_previous < o.loss.min_frame_ncc)
    std::snprintf(why, sizeof why, "abrupt image change (correlation %.2f with the previous frame)",
                  ncc_previous);
  else
    std::snprintf(why, sizeof why,
                  "the view does not match the last tracked frame (correlation %.2f)", ncc_last_ok);
  out->reason = why;
  MarkLost(out);
  return true;
}

// Step 1's association: the photometric frame-to-frame tracking (the paper), or ORB features
// matched by projection (the DefSLAM mode).
int System::Impl::Step1Association() {
  if (defslam()) {
    const Rigid3d predicted = o.defslam.motion_model && velocity && initialized
                                  ? *velocity * cam_from_world
                                  : cam_from_world;
    return MatchFrameToFrame(o.defslam, orb, Image(), predicted, &map, &taken);
  }
  if (last_lost) return TrackFrameToFrame(o.step1, Image(), cam_from_world, &map);
  return TrackFrameToFrame(o.step1, Image(), cam_from_world, &map, previous_pyr8, pyr8);
}

// Step 2's: the local map searched from step 1's estimate (T1, X1).
LocalMapSearch System::Impl::Step2Association(const Rigid3d& T1, const MatrixX3d& X1, bool ok1) {
  if (defslam()) {
    LocalMapSearch s = SearchLocalMapByProjection(o.defslam, orb, Image(), &map, T1, X1, &taken);
    if (!o.step2.enabled) s.found.clear();
    return s;
  }
  const SsimOptions& ssim1 = o.step1.tracker.ssim;
  return SearchLocalMap(o.step2, Image(), map, T1, X1, ok1,
                        ssim1.enabled ? std::optional<double>(ssim1.threshold) : std::nullopt);
}

// The rigid rescue of step 1 (FrameToFrameOptions::rescue_below): PnP with RANSAC on the
// observed points' positions in the last estimate, then the optimisation again from that pose;
// kept (true, T1, X1, inlier replaced) when it has more inliers than the first (`inliers`).
bool System::Impl::RigidRescue(const std::vector<SftObservation>& obs, int inliers, Rigid3d* T1,
                               MatrixX3d* X1, std::vector<bool>* inlier, FrameResult* out) {
  const FrameToFrameOptions& r = o.step1;
  const int n = static_cast<int>(obs.size());
  if (!(r.rescue_below > 0) || n < r.rescue_min_observations || inliers >= r.rescue_below * n)
    return false;
  std::vector<Eigen::Vector3d> world;
  std::vector<Eigen::Vector2d> normalized;
  for (const SftObservation& ob : obs) {
    world.push_back(map.PointInWorld(ob.point));
    normalized.push_back(cam.PixelToNormalized(ob.uv));
  }
  const int min_pnp = std::max(o.loss.min_inliers, inliers + 1);
  const PnpResult pnp = SolvePnpRansac(world, normalized, r.rescue_px / cam.fx,
                                       o.relocalisation.pnp_iterations, min_pnp);
  ++stats.rescues_tried;
  if (!pnp.ok) return false;
  Rigid3d T = pnp.cam_from_world;
  MatrixX3d X = map.nodes();
  std::vector<bool> in;
  const SftSummary s =
      OptimizeFrame(map.tmpl(), map.embedding().points(), obs, cam, T, o.sft, &T, &X, &in);
  if (!s.ok || s.inliers <= inliers || s.inliers < o.loss.min_inliers) return false;
  char line[160];
  std::snprintf(line, sizeof line,
                "step 1 rescued by PnP: %d of %d inliers (%zu PnP inliers; %d from the last pose)",
                s.inliers, n, pnp.inliers.size(), inliers);
  out->reason = line;
  *T1 = T;
  *X1 = std::move(X);
  *inlier = std::move(in);
  ++stats.rescues;
  return true;
}

// A tracked frame: step 1 (frame-to-frame LK, optimisation), step 2 (local-map search,
// optimisation from step 1's solution), then the new estimate, or LOST.
void System::Impl::TrackingFrame(FrameResult* out) {
  auto t = SystemClock::now();
  const Rigid3d previous = cam_from_world;
  const cv::Mat small = CoarseLevel(pyr);
  if (AbruptChange(small, out)) return;
  const int n1 = Step1Association();
  auto t1 = SystemClock::now();
  out->ms.lk = Ms(t, t1);

  std::vector<SftObservation> obs = ObservationsOfTracked();
  // Points the optimisation rejected in an earlier frame and step 1 followed on
  // (FrameToFrameOptions::rejoin_by_residual): left out of this frame's optimisations, they
  // rejoin where its estimate puts them (RejoinByResidual).
  std::vector<SftObservation> pending;
  if (o.step1.rejoin_by_residual && o.step1.keep_rejected > 0) {
    std::vector<SftObservation> fresh;
    for (const SftObservation& ob : obs)
      (map.point(map.embedding().id(ob.point)).pending >= 2 ? pending : fresh).push_back(ob);
    obs.swap(fresh);
  }
  out->found_step1 = static_cast<int>(obs.size());
  Rigid3d T1 = cam_from_world;
  MatrixX3d X1 = map.nodes();
  std::vector<bool> inlier;
  bool ok1 = false;
  const int min_inliers = o.loss.min_inliers;
  if (static_cast<int>(obs.size()) >= min_inliers) {
    const SftSummary s = OptimizeFrame(map.tmpl(), map.embedding().points(), obs, cam, previous,
                                       o.sft, &T1, &X1, &inlier);
    ok1 = s.ok && s.inliers >= min_inliers;
    if (!defslam()) ok1 = RigidRescue(obs, s.ok ? s.inliers : 0, &T1, &X1, &inlier, out) || ok1;
    if (ok1) {
      std::vector<SftObservation> kept, rejected;
      for (size_t i = 0; i < obs.size(); ++i)
        if (inlier[i]) {
          kept.push_back(obs[i]);
        } else {
          rejected.push_back(obs[i]);
          map.point(map.embedding().id(obs[i].point)).tracked = false;
        }
      obs.swap(kept);
      EmitRejected(rejected, SIZE_MAX, out);
    } else {
      T1 = cam_from_world;
      X1 = map.nodes();
    }
  }
  auto t2 = SystemClock::now();
  out->ms.opt1 = Ms(t1, t2);

  LocalMapSearch search = Step2Association(T1, X1, ok1);
  std::vector<std::pair<PointId, Eigen::Vector2d>>& found = search.found;
  out->local_map = search.in_view;
  out->found_step2 = static_cast<int>(found.size());
  auto t3 = SystemClock::now();
  out->ms.search = Ms(t2, t3);
  if (!ok1 && static_cast<int>(found.size()) < o.step2.rescue_min_points) {
    out->reason = "step 1 tracked " + std::to_string(out->found_step1) +
                  " map points and step 2 re-found " + std::to_string(found.size()) +
                  " (a rescue needs " + std::to_string(o.step2.rescue_min_points) + ")";
    found.clear();
  }
  const size_t first_step2 = obs.size();
  for (const auto& [id, uv] : found) obs.push_back({map.embedding().slot(id), uv});
  Rigid3d T2 = T1;
  MatrixX3d X2 = X1;
  bool ok = ok1;
  const bool again =
      (o.step2.refine || defslam()) && static_cast<int>(found.size()) >= o.step2.min_refine_found;
  if ((again || !ok1) && static_cast<int>(obs.size()) >= min_inliers) {
    // From step 1's solution; when step 1 failed, the full rounds from the previous frame.
    SftOptions refine = ok1 ? RefineOptions() : o.sft;
    if (!ok1 && !defslam() && o.step2.rescue_shape_weight > 0)
      refine.start_weight = o.step2.rescue_shape_weight;
    const SftSummary s = OptimizeFrame(map.tmpl(), map.embedding().points(), obs, cam, previous,
                                       refine, &T2, &X2, &inlier);
    ok = s.ok && s.inliers >= min_inliers;
    if (ok && !ok1) {
      ++stats.step2_rescues;
      if (o.step2.rescue_keeps_shape && !defslam()) X2 = X1;  // the last tracked frame's nodes
    }
    if (!ok)
      out->reason = "deformable optimisation: " + std::to_string(s.inliers) + " inliers of " +
                    std::to_string(obs.size()) + (s.ok ? "" : " (" + s.message + ")");
  } else if (ok1) {
    inlier.assign(obs.size(), true);
  } else if (out->reason.empty()) {
    out->reason = "only " + std::to_string(obs.size()) + " map points tracked (min " +
                  std::to_string(min_inliers) + ")";
  }
  out->ms.opt2 = Ms(t3, SystemClock::now());
  out->n_tracked = n1 + static_cast<int>(found.size());
  if (!ok) {
    EmitRejected(obs, first_step2, out);
    for (const SftObservation& ob : pending)
      map.point(map.embedding().id(ob.point)).tracked = false;
    MarkLost(out);
    return;
  }
  last_lost = false;
  last_ok_small = small;
  velocity = T2 * previous.Inverse();
  cam_from_world = T2;
  map.set_nodes(std::move(X2));
  out->state = TrackingState::kOk;
  out->has_pose = true;
  AcceptObservations(obs, inlier, search, out);
  RejoinByResidual(pending);
}

// The followed-on rejected points against the frame's estimate: tracked again (an observation
// from the next frame on) within the last optimisation round's threshold, still pending beyond.
void System::Impl::RejoinByResidual(const std::vector<SftObservation>& pending) {
  const double gate = o.step2.refine_thresholds_px.back();
  for (const SftObservation& ob : pending) {
    MapPoint& p = map.point(map.embedding().id(ob.point));
    const Eigen::Vector3d pc = cam_from_world * map.PointInWorld(ob.point);
    p.tracked = pc.z() > 0 && (cam.Project(pc) - ob.uv).norm() <= gate;
    if (p.tracked) p.pending = 0;
  }
}

// A frame with a new estimate (pose and nodes set): its inliers become the tracked points,
// the local-map fractions, the support of new points, the output points.
void System::Impl::AcceptObservations(const std::vector<SftObservation>& obs,
                                      const std::vector<bool>& inlier, const LocalMapSearch& search,
                                      FrameResult* out) {
  out->n_inliers = KeepInliers(obs, inlier);
  // Over the local map (docs/metrics.md): its points matched in this frame, and kept.
  int matched_local = 0, inliers_local = 0;
  for (size_t i = 0; i < obs.size(); ++i)
    if (search.in_local_map[obs[i].point]) {
      ++matched_local;
      inliers_local += inlier[i];
    }
  out->matched_fraction = search.in_view ? static_cast<double>(matched_local) / search.in_view : 0;
  out->inlier_fraction = search.in_view ? static_cast<double>(inliers_local) / search.in_view : 0;
  recent_inliers.push_back(out->inlier_fraction);
  if (recent_inliers.size() > 10) recent_inliers.pop_front();
  std::vector<int> faces;
  for (size_t i = 0; i < obs.size(); ++i)
    if (inlier[i]) faces.push_back(map.embedding()[obs[i].point].face);
  support = SupportedNodes(map.tmpl(), faces, o.join.support_rings);
  EmitPoints(obs, inlier, out, obs.size() - search.found.size());
  NoteTracked(*out);
}

// The last tracked pose and the median depth of its points: where a new map would start.
void System::Impl::NoteTracked(const FrameResult& out) {
  std::vector<double> z;
  for (const PointEstimate& p : out.points) z.push_back(p.p_in_cam.z());
  if (z.empty()) return;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  if (z[z.size() / 2] > 0) last_ok_depth = z[z.size() / 2];
  last_ok_pose = cam_from_world;
}

}  // namespace sdslam
