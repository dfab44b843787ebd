#include "slam/system/system_impl.h"

#include "core/plane_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sdslam {

namespace {

// RMS distance of the template's rest nodes from their best-fit plane over the distance of
// their centroid from the camera: 0 for a plane, a few per cent for a strongly bent surface.
double NonPlanarity(const MatrixX3d& V, const Rigid3d& cam_from_world) {
  std::vector<Eigen::Vector3d> p(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) p[i] = V.row(i).transpose();
  const PlaneFit f = FitPlane(p);
  const double depth = (cam_from_world * f.centroid).norm();
  return f.ok && depth > 0 ? f.rms / depth : 0;
}

}  // namespace

// Closes the lost map; the next frame starts a new one where the old one was last tracked.
void System::Impl::Reset() {
  initialized = false;
  if (reloc) reloc->Clear();
  id_offset += static_cast<long>(map.points().size());
  map.Close();
  support.clear();
  ++generation;
  ++stats.reinitialisations;
  init_pose = last_ok_pose;
  init_depth = last_ok_depth;
  last_lost = false;
  lost_run = 0;
}

// Swaps in a new template: points of the keyframe by the mapping's embedding, points
// tracked since by casting their last ray onto it.
void System::Impl::ApplyTemplate(const MappingResult& r, bool reanchor) {
  map.SetTemplate(r.mesh_in_world);
  const MatrixX3d& V_rest = map.tmpl().V_rest;
  std::vector<char> done(map.points().size(), 0);
  for (size_t i = 0; i < r.ids.size(); ++i) {
    MapPoint& p = map.point(PointId{r.ids[i]});
    done[r.ids[i]] = 1;
    if (r.embedding[i].face < 0 || !p.alive()) continue;
    p.embedded = true;
    p.emb = r.embedding[i];
    SetTriRef(&p, V_rest);  // the rest shape stands for the shape when the patch was taken
  }
  const MatrixX3d Xc = map.NodesInCamera(cam_from_world);
  for (MapPoint& p : map.points()) {
    if (done[Index(p.id)] || !p.tracked || !p.alive()) continue;
    if (EmbedByRay(map.faces(), Xc, cam.PixelToNormalized(p.uv), &p.emb)) {
      p.embedded = true;
      SetTriRef(&p, V_rest);
    }
  }
  // The tracked points take their patches anew from the last frame (`gray`, the pose and
  // their `uv` all describe it), where the new template's rest shape is the estimate.
  if (reanchor && !gray.empty()) {
    const ImagePyramid pg =
        defslam() ? ImagePyramid() : BuildPyramid(gray, o.step1.tracker.lk.levels, true);
    for (MapPoint& p : map.points())
      if (p.tracked && p.embedded && p.alive()) Reanchor(&p, pg, Xc);
  }
  map.RebuildEmbedding();
  ++stats.templates;
  if (r.method == TemplateSource::kNrsfm)
    ++stats.templates_nrsfm;
  else if (r.method == TemplateSource::kMapFit)
    ++stats.templates_map_fit;
  else
    ++stats.templates_plane;
}

void System::Impl::RestartInitialisation(int frame, FrameResult* out) {
  map.ClearPoints();
  init_buffer.Clear();
  cam_from_world = init_pose;
  const int kf = AddKeyFrame(frame, true, true);
  const int n = static_cast<int>(map.keyframes()[kf].ids.size());
  out->keyframe = true;
  out->n_tracked = n;
  out->reason = "initialising: first keyframe with " + std::to_string(n) + " keypoints";
  if (n < o.mapping.min_shared_points) {  // nothing to start from (black, textureless)
    map.ClearPoints();
    out->reason = "initialising: only " + std::to_string(n) + " keypoints";
  }
}

void System::Impl::Initialise(int frame, FrameResult* out) {
  const bool choose = o.init.choose && !init_buffer.empty();
  const DeformableMap before = choose ? map : DeformableMap();
  const MappingResult r = RunMappingJob(MakeJob(0, true), o.mapping);
  Log(r);
  if (!r.ok) {
    ++stats.mapping_failed;
    out->reason = "initialisation failed: " + r.message;
    RestartInitialisation(frame, out);
    return;
  }
  ApplyTemplate(r, false);
  stats.init_method = TemplateSourceName(r.method);
  // Replay the buffered frames to reach the current pose.
  ReplaySummary replay =
      ReplayInitialFrames(init_buffer, cam, init_pose, o.sft, o.loss.min_inliers, &map);
  if (choose && r.method == TemplateSource::kNrsfm) {
    // The plane start over the same keyframes and frames: the template whose replay explains
    // the tracks better is kept (docs/system.md).
    DeformableMap with_nrsfm = std::move(map);
    map = before;
    MappingJob job = MakeJob(0, true);
    job.plane_start = true;
    const MappingResult rp = RunMappingJob(job, o.mapping);
    if (rp.ok) {
      ApplyTemplate(rp, false);
      --stats.templates;
      const ReplaySummary rep =
          ReplayInitialFrames(init_buffer, cam, init_pose, o.sft, o.loss.min_inliers, &map);
      // A bent start must explain the tracks better than the plane by more than its bending:
      // over the first keyframes (little motion, little deformation yet) a wrongly bent
      // surface can fit them about as well as the right one (docs/system.md).
      const double bend =
          NonPlanarity(with_nrsfm.tmpl().V_rest, with_nrsfm.keyframes()[0].cam_from_world);
      const double nrsfm_cost = replay.cost_sum * (1 + o.init.choose_bend_penalty * bend);
      const bool plane_better = rep.ok && (!replay.ok || rep.cost_sum < nrsfm_cost);
      char line[320];
      std::snprintf(line, sizeof line,
                    "initial templates compared over %zu frames: nrsfm %d ok, cost %.4g, "
                    "%.3f px, inliers %.3f, bending %.4f; plane %d ok, cost %.4g, %.3f px, "
                    "inliers %.3f; kept %s",
                    init_buffer.frames.size(), replay.frames_ok, replay.cost_sum,
                    replay.mean_rms_px(), replay.inlier_share(), bend, rep.frames_ok, rep.cost_sum,
                    rep.mean_rms_px(), rep.inlier_share(), plane_better ? "plane" : "nrsfm");
      stats.mapping_log.push_back(line);
      if (plane_better) {
        replay = rep;
        stats.init_method = TemplateSourceName(rp.method);
        --stats.templates_nrsfm;
      } else {
        --stats.templates_plane;
        map = std::move(with_nrsfm);
      }
    } else {
      map = std::move(with_nrsfm);
    }
  }
  cam_from_world = replay.cam_from_world;
  initialized = true;
  if (stats.initialized_at < 0) stats.initialized_at = frame;
  last_template_frame = map.keyframes()[0].frame;
  out->has_pose = replay.ok;
  out->state = replay.ok ? TrackingState::kOk : TrackingState::kLost;
  if (!replay.ok) out->reason = "the replay of the initial frames lost the template";
  for (MapPoint& p : map.points()) p.tracked = p.tracked && p.embedded;
  if (replay.ok) {
    int n = 0;
    for (size_t i = 0; i < replay.observations.size(); ++i) {
      n += replay.inlier[i];
      if (!replay.inlier[i])
        map.point(map.embedding().id(replay.observations[i].point)).tracked = false;
    }
    out->n_inliers = n;
    EmitPoints(replay.observations, replay.inlier, out);
    NoteTracked(*out);
  }
}

void System::Impl::InitFrame(int frame, FrameResult* out) {
  out->state = TrackingState::kNotInitialized;
  if (map.keyframes().empty()) {
    RestartInitialisation(frame, out);
    // The original code's start: a plane at depth 1 from the first keyframe on, no waiting.
    // A new map after a loss starts the same way: the camera is moving on, and waiting
    // for NRSfM's keyframes on tracks alone would lose it again.
    if (!map.keyframes().empty() && (o.mapping.initial_plane || generation > 0))
      Initialise(frame, out);
    return;
  }
  const int n = Step1Association();
  out->n_tracked = n;
  if (n < o.mapping.min_shared_points) {
    out->reason = "initialisation restarted: " + std::to_string(n) + " points survived";
    RestartInitialisation(frame, out);
    return;
  }
  std::vector<std::pair<PointId, Eigen::Vector2d>> seen;
  for (const MapPoint& p : map.points())
    if (p.tracked) seen.emplace_back(p.id, p.uv);
  init_buffer.Add(frame, std::move(seen));
  out->reason = "initialising: keyframe " + std::to_string(map.keyframes().size()) + " of " +
                std::to_string(o.init.keyframes);
  if (frame - last_kf_frame >= o.init.keyframe_every) {
    AddKeyFrame(frame, false);
    out->keyframe = true;
    if (static_cast<int>(map.keyframes().size()) >= o.init.keyframes) Initialise(frame, out);
  }
}

}  // namespace sdslam
