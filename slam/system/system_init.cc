#include "slam/system/system_impl.h"

#include "core/plane_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <future>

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

// The NRSfM start against the plane over the same frames (both replayed): the plane is kept
// unless the NRSfM replay succeeded on as many frames and costs less once weighed up by its
// bending (over the first keyframes, little motion and little deformation yet, a wrongly bent
// surface fits the tracks about as well as the right one). `line` says why.
// With `margin` < 1 the weighed NRSfM cost must also be below `margin` x the plane's.
bool PlaneKept(const ReplaySummary& nrsfm, double bend, const ReplaySummary& plane,
               double bend_penalty, double margin, size_t frames, std::string* line) {
  const double nrsfm_cost = nrsfm.cost_sum * (1 + bend_penalty * bend);
  const bool plane_kept = plane.ok && (!nrsfm.ok || nrsfm.frames_ok < plane.frames_ok ||
                                       margin * plane.cost_sum < nrsfm_cost);
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "initial templates compared over %zu frames: nrsfm %d ok, cost %.4g, %.3f px, "
                "inliers %.3f, bending %.4f; plane %d ok, cost %.4g, %.3f px, inliers %.3f; "
                "kept %s",
                frames, nrsfm.frames_ok, nrsfm.cost_sum, nrsfm.mean_rms_px(), nrsfm.inlier_share(),
                bend, plane.frames_ok, plane.cost_sum, plane.mean_rms_px(), plane.inlier_share(),
                plane_kept ? "plane" : "nrsfm");
  *line = buf;
  return plane_kept;
}

// `mesh` (world frame) scaled about the camera centre of `cam_from_world` so that the median
// depth of its vertices is `depth`; returns the factor.
double ScaleToDepth(const Rigid3d& cam_from_world, double depth, TriangleMesh* mesh) {
  std::vector<double> z;
  for (Eigen::Index v = 0; v < mesh->V.rows(); ++v)
    z.push_back((cam_from_world * Eigen::Vector3d(mesh->V.row(v))).z());
  if (z.empty()) return 1;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  const double median = z[z.size() / 2];
  if (!(median > 0)) return 1;
  const double s = depth / median;
  const Rigid3d world_from_cam = cam_from_world.Inverse();
  for (Eigen::Index v = 0; v < mesh->V.rows(); ++v)
    mesh->V.row(v) =
        (world_from_cam * (s * (cam_from_world * Eigen::Vector3d(mesh->V.row(v))))).transpose();
  return s;
}

// A start tried on a copy of the first keyframe's map (`snapshot`: its points, no template):
// the template `job` makes, its points embedded, replayed over `buffer` from `start`. With
// depth > 0 the NRSfM start: scaled to that median depth, not ok when NRSfM failed.
struct StartTrial {
  bool ok = false;
  MappingResult result;
  DeformableMap map;
  ReplaySummary replay;
};
StartTrial RunStartTrial(const DeformableMap& snapshot, const MappingJob& job,
                         const MappingOptions& mo, const InitBuffer& buffer, const Camera& cam,
                         const Rigid3d& start, const SftOptions& sft, int min_inliers,
                         double depth = 0) {
  StartTrial t;
  t.result = RunMappingJob(job, mo);
  if (!t.result.ok) return t;
  if (depth > 0) {  // the NRSfM start: nothing to try when NRSfM failed (a plane came back)
    if (t.result.method != TemplateSource::kNrsfm) return t;
    ScaleToDepth(start, depth, &t.result.mesh_in_world);
  }
  t.map = snapshot;
  t.map.SetTemplate(t.result.mesh_in_world);
  t.map.set_plane_template(t.result.method == TemplateSource::kPlane);
  for (size_t i = 0; i < t.result.ids.size(); ++i) {
    MapPoint& p = t.map.point(PointId{t.result.ids[i]});
    if (t.result.embedding[i].face < 0 || !p.alive()) continue;
    p.embedded = true;
    p.emb = t.result.embedding[i];
  }
  t.map.RebuildEmbedding();
  t.replay = ReplayInitialFrames(buffer, cam, start, sft, min_inliers, &t.map);
  t.ok = true;
  return t;
}

// The plane start turned (InitOptions::plane_tilt_search): a compass search over the normal's
// angles about the keyframe camera's x and y axes, from the fronto-parallel plane (`flat`, its
// trial already run), each candidate a plane start replayed like `flat`; the four
// neighbours of the best so far are tried two at a time on two threads, the best of them taken
// when its replay is better (more frames tracked, or as many at a lower cost), and the step
// halved when none is. `kept`: the best is below `plane_tilt_margin` x the flat plane's cost.
struct TiltSearch {
  bool kept = false;
  StartTrial best;
  double ax_deg = 0, ay_deg = 0;
  int trials = 0;
};
TiltSearch SearchPlaneTilt(const DeformableMap& snapshot, const MappingJob& job,
                           const MappingOptions& mo, const InitBuffer& buffer, const Camera& cam,
                           const Rigid3d& start, const SftOptions& sft, int min_inliers,
                           const InitOptions& io, const StartTrial& flat) {
  auto better = [](const ReplaySummary& a, const ReplaySummary& b) {
    return a.ok && (!b.ok || a.frames_ok > b.frames_ok ||
                    (a.frames_ok == b.frames_ok && a.cost_sum < b.cost_sum));
  };
  auto trial = [&](double ax, double ay) {
    MappingJob j = job;
    j.plane_start = true;
    j.plane_normal = TiltedPlaneNormal(ax, ay);
    return RunStartTrial(snapshot, j, mo, buffer, cam, start, sft, min_inliers);
  };
  TiltSearch s;
  bool have = false;  // s.best holds a tilted trial
  double ax = 0, ay = 0;
  std::vector<std::pair<double, double>> tried = {{0.0, 0.0}};  // the fronto-parallel plane
  for (double step = io.plane_tilt_step_deg; step >= io.plane_tilt_min_step_deg * (1 - 1e-9);
       step *= 0.5) {
    for (int moves = 0; moves < 8; ++moves) {
      const std::pair<double, double> around[4] = {
          {ax + step, ay}, {ax - step, ay}, {ax, ay + step}, {ax, ay - step}};
      // A tilt tried before (the centre the search came from, among others) was not better
      // than the best then, and the best only improves: it is not tried again.
      auto tried_before = [&](const std::pair<double, double>& c) {
        for (const auto& t : tried)
          if (std::abs(t.first - c.first) < 1e-9 && std::abs(t.second - c.second) < 1e-9)
            return true;
        return false;
      };
      std::vector<std::pair<double, double>> cand;
      for (const auto& c : around)
        if (std::hypot(c.first, c.second) <= io.plane_tilt_max_deg * (1 + 1e-9) &&
            !tried_before(c)) {
          cand.push_back(c);
          tried.push_back(c);
        }
      std::vector<StartTrial> got(cand.size());
      for (size_t k = 0; k < cand.size(); k += 2) {
        std::future<StartTrial> second;
        if (k + 1 < cand.size())
          second = std::async(std::launch::async,
                              [&, k] { return trial(cand[k + 1].first, cand[k + 1].second); });
        got[k] = trial(cand[k].first, cand[k].second);
        if (k + 1 < cand.size()) got[k + 1] = second.get();
      }
      s.trials += static_cast<int>(cand.size());
      int pick = -1;
      for (size_t k = 0; k < got.size(); ++k) {
        const ReplaySummary& against =
            pick >= 0 ? got[pick].replay : (have ? s.best.replay : flat.replay);
        if (got[k].ok && better(got[k].replay, against)) pick = static_cast<int>(k);
      }
      if (pick < 0) break;
      ax = cand[pick].first;
      ay = cand[pick].second;
      s.best = std::move(got[pick]);
      have = true;
    }
  }
  s.ax_deg = ax;
  s.ay_deg = ay;
  s.kept = have && s.best.replay.ok && s.best.replay.frames_ok >= flat.replay.frames_ok &&
           s.best.replay.cost_sum < io.plane_tilt_margin * flat.replay.cost_sum;
  return s;
}

}  // namespace

// Closes the lost map; the next frame starts a new one where the old one was last tracked.
void System::Impl::Reset() {
  initialized = false;
  rival = RivalStart();
  next_free_id = std::max(next_free_id, EndId());
  // SD mode only: the baseline keeps the original's single map.
  const size_t keep = reloc && !defslam() ? static_cast<size_t>(o.relocalisation.earlier_maps) : 0;
  if (keep > 0 && map.has_template() && reloc->size() > 0) {
    // Kept for relocalisation, the newest `keep`; the new map continues its archive.
    earlier_maps.push_back({std::move(map), std::move(reloc), id_segments});
    if (earlier_maps.size() > keep) earlier_maps.erase(earlier_maps.begin());
    map = DeformableMap();
    map.ContinueFrom(earlier_maps.back().map);
    reloc = std::make_unique<Relocaliser>(vocabulary, o.relocalisation);
  } else {
    if (reloc) reloc->Clear();
    map.Close();
  }
  id_segments = {IdSegment{0, next_free_id}};
  support.clear();
  recent_inliers.clear();
  ++generation;
  ++stats.reinitialisations;
  init_pose = last_ok_pose;
  init_depth = last_ok_depth;
  last_lost = false;
  lost_run = 0;
}

// Swaps in a new template: points of the keyframe by the mapping's embedding, points
// tracked since by casting their last ray onto it.
void System::Impl::ApplyTemplate(const MappingResult& r, bool reanchor, const MatrixX3d* nodes,
                                 bool count) {
  std::vector<char> was_embedded(map.points().size(), 0);
  for (size_t i = 0; i < map.points().size(); ++i) was_embedded[i] = map.points()[i].embedded;
  map.SetTemplate(r.mesh_in_world);
  map.set_plane_template(r.method == TemplateSource::kPlane);
  // The shape the patches' reference triangles stand for: the keyframe's (the rest shape
  // unless it was carried over from the replaced template).
  const MatrixX3d& V_rest = r.nodes_in_world.rows() > 0 && o.mapping.tri_ref_from_estimate
                                ? r.nodes_in_world
                                : map.tmpl().V_rest;
  std::vector<char> done(map.points().size(), 0);
  for (size_t i = 0; i < r.ids.size(); ++i) {
    MapPoint& p = map.point(PointId{r.ids[i]});
    done[r.ids[i]] = 1;
    if (r.embedding[i].face < 0 || !p.alive()) continue;
    p.embedded = true;
    p.emb = r.embedding[i];
    SetTriRef(&p, V_rest);  // the rest shape stands for the shape when the patch was taken
  }
  for (size_t i = 0; i < r.carried_ids.size(); ++i) {
    MapPoint& p = map.point(PointId{r.carried_ids[i]});
    if (done[r.carried_ids[i]] || !p.alive()) continue;
    done[r.carried_ids[i]] = 1;
    p.embedded = true;
    p.emb = r.carried_embedding[i];
    SetTriRef(&p, V_rest);
  }
  if (nodes) map.set_nodes(*nodes);
  const MatrixX3d Xc = map.NodesInCamera(cam_from_world);
  for (MapPoint& p : map.points()) {
    if (done[Index(p.id)] || !p.tracked || !p.alive()) continue;
    if (o.mapping.join_outside_old && r.replaces && !was_embedded[Index(p.id)]) continue;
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
  if (!count) return;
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
    MappingJob job = MakeJob(0, true, &before);
    job.plane_start = true;
    StartTrial plane = RunStartTrial(before, job, o.mapping, init_buffer, cam, init_pose, o.sft,
                                     o.loss.min_inliers);
    if (plane.ok) {
      const double bend = NonPlanarity(map.tmpl().V_rest, map.keyframes()[0].cam_from_world);
      std::string line;
      const bool plane_kept = PlaneKept(replay, bend, plane.replay, o.init.choose_bend_penalty, 1.0,
                                        init_buffer.frames.size(), &line);
      stats.mapping_log.push_back(line);
      if (plane_kept) {
        // The plane's map is tracked on: its points' reference triangles as ApplyTemplate
        // sets them (the trial's map has none).
        map = std::move(plane.map);
        for (MapPoint& p : map.points())
          if (p.embedded) SetTriRef(&p, map.tmpl().V_rest);
        replay = plane.replay;
        stats.init_method = TemplateSourceName(plane.result.method);
        --stats.templates_nrsfm;
        ++stats.templates_plane;
      }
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
    if (!map.keyframes().empty() && (o.mapping.initial_plane || generation > 0)) {
      rival = RivalStart();
      if (o.init.rival && generation == 0 && !defslam()) {
        rival.active = true;
        rival.snapshot = map;
        rival.points = map.points().size();
      }
      Initialise(frame, out);
      if (!initialized) rival.active = false;
    }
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

void System::Impl::UpdateRival(int frame, FrameResult* out) {
  auto drop = [&](const std::string& why) {
    rival = RivalStart();
    stats.mapping_log.push_back("the NRSfM rival of the plane start dropped at frame " +
                                std::to_string(frame) + ": " + why);
  };
  if (out->state != TrackingState::kOk) return drop("the frame was not tracked");
  std::vector<std::pair<PointId, Eigen::Vector2d>> seen;
  for (size_t i = 0; i < rival.points && i < map.points().size(); ++i) {
    const MapPoint& p = map.points()[i];
    if (p.tracked && p.alive()) seen.emplace_back(p.id, p.uv);
  }
  if (static_cast<int>(seen.size()) < o.mapping.min_shared_points)
    return drop("only " + std::to_string(seen.size()) + " of its points still tracked");
  rival.buffer.Add(frame, seen);
  if (frame - rival.snapshot.keyframes().back().frame < o.init.keyframe_every) return;
  KeyFrame kf;
  kf.frame = frame;
  kf.cam_from_world = cam_from_world;
  for (const auto& [id, uv] : seen) {
    kf.ids.push_back(id);
    kf.uv.push_back(uv);
  }
  rival.snapshot.keyframes().push_back(std::move(kf));
  if (static_cast<int>(rival.snapshot.keyframes().size()) >= o.init.keyframes)
    CompareRival(frame, out);
}

void System::Impl::CompareRival(int frame, FrameResult* out) {
  const auto t0 = SystemClock::now();
  const RivalStart r = std::move(rival);
  rival = RivalStart();
  const Rigid3d start = r.snapshot.keyframes()[0].cam_from_world;
  const MappingJob job = MakeJob(0, true, &r.snapshot);
  MappingOptions mo = o.mapping;
  mo.initial_plane = false;
  mo.isometric_refine_initial = mo.isometric_refine_initial || o.init.rival_refine;
  // The two starts are independent (each on its own copy of the first keyframe's map): the
  // plane's on a second thread while this one solves NRSfM.
  auto plane_trial = std::async(std::launch::async, [&]() {
    MappingJob plane = job;
    plane.plane_start = true;
    return RunStartTrial(r.snapshot, plane, mo, r.buffer, cam, start, o.sft, o.loss.min_inliers);
  });
  StartTrial n = RunStartTrial(r.snapshot, job, mo, r.buffer, cam, start, o.sft, o.loss.min_inliers,
                               init_depth);
  StartTrial p = plane_trial.get();
  MappingResult& rn = n.result;
  const ReplaySummary& repn = n.replay;
  Log(rn);
  // A trial's template (replayed to this frame) replaces the plane's: its shape and the pose
  // its replay reached; the first keyframe's points by its embedding, the others tracked now by
  // their ray; its outliers at the replay's last frame stop being tracked.
  auto take = [&](const StartTrial& t, const char* method) {
    cam_from_world = t.replay.cam_from_world;
    const MatrixX3d nodes = t.map.nodes();
    ApplyTemplate(t.result, true, &nodes);
    for (size_t i = 0; i < t.replay.observations.size(); ++i)
      if (!t.replay.inlier[i])
        map.point(t.map.embedding().id(t.replay.observations[i].point)).tracked = false;
    map.RebuildEmbedding();
    stats.init_method = method;
    support.clear();
    last_template_frame = frame;
    start_replaced_at = frame;
    out->new_template = true;
  };
  const bool have_nrsfm = n.ok, have_plane = p.ok;
  if (!have_nrsfm || !have_plane)
    stats.mapping_log.push_back(
        "the NRSfM rival of the plane start at frame " + std::to_string(frame) + ": " +
        (have_nrsfm ? "the plane's replay failed" : "no NRSfM start (" + rn.message + ")"));
  // NRSfM against the fronto-parallel plane, as without the tilt search.
  const double bend = have_nrsfm ? NonPlanarity(n.map.tmpl().V_rest, start) : 0;
  bool plane_kept = true;
  if (have_nrsfm && have_plane) {
    std::string line;
    plane_kept = PlaneKept(repn, bend, p.replay, o.init.choose_bend_penalty, o.init.rival_margin,
                           r.buffer.frames.size(), &line);
    char ms[48];
    std::snprintf(ms, sizeof ms, " (%.0f ms)", Ms(t0, SystemClock::now()));
    stats.mapping_log.push_back("rival of the plane start at frame " + std::to_string(frame) +
                                ": " + line + ms);
  }
  // The plane turned (InitOptions::plane_tilt_search): only where the camera moved enough for
  // parallax to show the tilt (the fronto-parallel plane's replay, over its depth), and not
  // where a curved NRSfM surface has won (a turned plane may replace only a planar one).
  const bool nrsfm_stays =
      have_nrsfm && have_plane && !plane_kept && bend > o.init.plane_tilt_nrsfm_max_bend;
  StartTrial turned;
  bool tilted = false;
  std::array<double, 2> turned_deg = {0, 0};
  const double baseline =
      have_plane
          ? (p.replay.cam_from_world.Inverse().translation - start.Inverse().translation).norm() /
                job.plane_depth
          : 0;
  if (o.init.plane_tilt_search && have_plane && !nrsfm_stays &&
      baseline < o.init.plane_tilt_min_baseline) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "plane tilt search at frame %d not run: the camera moved %.3f of the plane's "
                  "depth (%.3f needed)",
                  frame, baseline, o.init.plane_tilt_min_baseline);
    stats.mapping_log.push_back(line);
  } else if (o.init.plane_tilt_search && have_plane && !nrsfm_stays) {
    const auto t1 = SystemClock::now();
    MappingJob plane = job;
    plane.plane_start = true;
    // Over every k-th buffered frame, against the fronto-parallel plane over the same frames;
    // the tilt kept is replayed over all of them (as the NRSfM start is) before it is compared.
    const int k = o.init.plane_tilt_replay_every;
    InitBuffer sub;
    for (size_t i = 0; i < r.buffer.frames.size(); ++i)
      if (k == 1 || (i + 1) % k == 0 || i + 1 == r.buffer.frames.size())
        sub.Add(r.buffer.frames[i], r.buffer.observations[i]);
    const StartTrial flat_sub =
        k == 1 ? StartTrial()
               : RunStartTrial(r.snapshot, plane, mo, sub, cam, start, o.sft, o.loss.min_inliers);
    TiltSearch ts = SearchPlaneTilt(r.snapshot, plane, mo, k == 1 ? r.buffer : sub, cam, start,
                                    o.sft, o.loss.min_inliers, o.init, k == 1 ? p : flat_sub);
    if (ts.kept && k > 1) {
      MappingJob tilted_job = plane;
      tilted_job.plane_normal = TiltedPlaneNormal(ts.ax_deg, ts.ay_deg);
      ts.best = RunStartTrial(r.snapshot, tilted_job, mo, r.buffer, cam, start, o.sft,
                              o.loss.min_inliers);
      // Kept by the same rule over all the frames as over the search's.
      ts.kept = ts.best.ok && ts.best.replay.ok && ts.best.replay.frames_ok >= p.replay.frames_ok &&
                ts.best.replay.cost_sum < o.init.plane_tilt_margin * p.replay.cost_sum;
      ts.trials += 2;
    }
    char line[320];
    std::snprintf(line, sizeof line,
                  "plane tilt search at frame %d: %d trials, best %.2f / %.2f deg about x / y, "
                  "cost %.4g (%d frames ok) against the fronto-parallel plane's %.4g (%d): %s "
                  "(%.0f ms)",
                  frame, ts.trials, ts.ax_deg, ts.ay_deg, ts.best.replay.cost_sum,
                  ts.best.replay.frames_ok, p.replay.cost_sum, p.replay.frames_ok,
                  ts.kept ? "the tilted plane kept" : "the fronto-parallel plane kept",
                  Ms(t1, SystemClock::now()));
    stats.mapping_log.push_back(line);
    if (ts.kept) {
      turned = std::move(ts.best);
      tilted = true;
      turned_deg = {ts.ax_deg, ts.ay_deg};
    }
  }
  auto take_turned = [&]() {
    take(turned, "plane_tilted");
    stats.plane_tilt_deg = turned_deg;
  };
  if (!have_nrsfm || !have_plane || plane_kept) {
    if (tilted) take_turned();
    return;
  }
  // NRSfM beat the fronto-parallel plane, and its surface is a plane itself (non-planarity at
  // most plane_tilt_nrsfm_max_bend): the turned plane, fitted to all the frames, is compared
  // against it the same way.
  if (tilted) {
    std::string against;
    const bool turned_kept = PlaneKept(repn, bend, turned.replay, o.init.choose_bend_penalty,
                                       o.init.rival_margin, r.buffer.frames.size(), &against);
    stats.mapping_log.push_back("rival of the turned plane at frame " + std::to_string(frame) +
                                ": " + against);
    if (turned_kept) {
      take_turned();
      return;
    }
  }
  take(n, "nrsfm_rival");
}

}  // namespace sdslam
