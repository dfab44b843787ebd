#include "slam/system/system.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <unordered_map>

#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "core/image.h"
#include "slam/deformation/template.h"
#include "slam/features/keypoints.h"
#include "slam/photometric/lk_tracker.h"
#include "slam/relocalization/relocaliser.h"
#include "slam/system/deformable_map.h"
#include "slam/system/initializer.h"
#include "slam/system/keyframe_policy.h"
#include "slam/system/mapper.h"
#include "slam/system/mapping_job.h"
#include "slam/system/mapping_worker.h"
#include "slam/system/orb_steps.h"
#include "slam/system/tracking_steps.h"

namespace sdslam {

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

struct System::Impl {
  Impl(const Camera& c, const SystemOptions& o, std::shared_ptr<const Vocabulary> vocabulary)
      : cam(c), o(o), mapper(o.mapping, !o.sequential) {
    if (o.relocalisation.enabled)
      reloc = std::make_unique<Relocaliser>(std::move(vocabulary), o.relocalisation);
  }

  const Camera cam;
  const SystemOptions o;
  MappingWorker mapper;
  SystemStats stats;

  DeformableMap map;
  Rigid3d cam_from_world;  // of the last tracked frame
  bool initialized = false;
  InitBuffer init_buffer;

  // Keyframe policy state, and the nodes the last tracked frame supports (JoinOptions; empty
  // after a loss).
  int last_kf_frame = -1000000, last_template_frame = -1000000;
  int tracked_at_last_kf = 0;
  std::vector<char> support;

  // Loss and re-initialisation: consecutive LOST frames, the map's number, the first point id
  // of the current map, and where its plane starts (the last tracked pose and depth).
  int lost_run = 0, generation = 0;
  long id_offset = 0;
  Rigid3d init_pose, last_ok_pose;
  double init_depth = 1, last_ok_depth = 1;
  bool last_lost = false;

  // This frame's images, and the coarse images of the abrupt-change test.
  cv::Mat gray, mask;
  ImagePyramid pyr;
  cv::Mat previous_small;  // the previous frame
  cv::Mat last_ok_small;   // the last tracked frame
  // The DefSLAM mode: this frame's ORB features, and those matched so far.
  OrbFeatures orb;
  std::vector<char> taken;
  // ... and the last frame-to-frame motion (cam_t_from_cam_t-1), while two frames in a row
  // were tracked: the constant-velocity prediction.
  std::optional<Rigid3d> velocity;
  // Relocalisation (null when off): the keyframes' place database.
  std::unique_ptr<Relocaliser> reloc;
  int reloc_features = 0;  // ORB features of this frame's relocalisation attempt

  bool defslam() const { return o.mode == TrackingMode::kDefslam; }

  TrackingImage Image() const { return {cam, pyr, mask}; }

  // A new patch for a tracked point from this frame (pyramid with gradients), with its face's
  // current estimate (camera frame Xc) as the geometry the homographies start from: the patch
  // and the triangle then describe the same instant.
  // (The DefSLAM mode has no patches: only the geometry is taken.)
  void Reanchor(MapPoint* p, const ImagePyramid& pg, const MatrixX3d& Xc) {
    if (!defslam()) {
      ReferencePatch patch;
      if (!MakeReferencePatch(pg, p->uv, o.step1.tracker.lk.window, o.step1.tracker.lk.levels,
                              &patch))
        return;
      p->patch = std::move(patch);
    }
    ++p->anchor;
    p->ref_cam_from_world = cam_from_world;
    for (int k = 0; k < 3; ++k) p->tri_ref[k] = Xc.row(map.faces()(p->emb.face, k)).transpose();
  }

  // The reference triangle from the shape `V` (world frame) seen from the patch's frame.
  void SetTriRef(MapPoint* p, const MatrixX3d& V) {
    for (int k = 0; k < 3; ++k)
      p->tri_ref[k] = p->ref_cam_from_world * Eigen::Vector3d(V.row(map.faces()(p->emb.face, k)));
  }

  // Drops patches that can no longer be used: untracked points outside the template (and, with
  // relocalisation, outside every template of the map). Points of a template keep level 0 (the
  // local-map search tracks one level).
  void Prune() {
    for (MapPoint& p : map.points()) {
      if (p.tracked || !p.alive()) continue;
      if (!p.embedded && !(reloc && p.stored)) {
        p.Retire();
      } else if (p.patch.levels.size() > 1) {
        p.patch.levels.resize(1);
      }
    }
  }

  bool MayJoin(int face, bool wide) const {
    return o.join.support_rings < 0 || FaceSupported(map.tmpl(), support, face, wide);
  }

  // A keyframe: the pose, new keypoints up to max_points, patches, embedding in the template.
  int AddKeyFrame(int frame, bool detect, bool first = false) {
    KeyFrame kf;
    kf.frame = frame;
    kf.template_index = map.active_template();
    kf.cam_from_world = cam_from_world;
    const int kf_index = static_cast<int>(map.keyframes().size());
    int tracked = 0, tracked_in_template = 0;
    std::vector<Eigen::Vector2d> existing;
    for (const MapPoint& p : map.points())
      if (p.tracked) {
        existing.push_back(p.uv);
        kf.ids.push_back(p.id);
        kf.uv.push_back(p.uv);
        ++tracked;
        tracked_in_template += p.embedded;
      }
    // New points join the template (cast onto its estimated shape, which bakes the estimate's
    // error into their embedding) only while the template runs short of tracked points; the
    // others wait, tracked, for the next template. Points that waited join too when it does.
    const bool embed =
        map.has_template() && o.join.embed_new_points &&
        (o.join.embed_new_below == 0 || tracked_in_template < o.join.embed_new_below);
    const bool wide = tracked_in_template < o.join.widen_below;
    const LkOptions& lk = o.step1.tracker.lk;
    // This frame's pyramid with gradients (for patches), built once and only when needed.
    ImagePyramid pg;
    auto gradients = [&]() -> const ImagePyramid& {
      if (pg.levels.empty()) pg = BuildPyramid(gray, lk.levels, true);
      return pg;
    };
    const MatrixX3d Xc = embed ? map.NodesInCamera(cam_from_world) : MatrixX3d();
    if (embed) {
      for (MapPoint& p : map.points())
        if (p.tracked && !p.embedded && p.alive() &&
            EmbedByRay(map.faces(), Xc, cam.PixelToNormalized(p.uv), &p.emb) &&
            MayJoin(p.emb.face, wide)) {
          p.embedded = true;
          Reanchor(&p, gradients(), Xc);
        }
    }
    if (defslam()) AddKeyframeDescriptors(orb, o.defslam.max_descriptors, &map);
    auto embed_new = [&](MapPoint* p) {
      if (embed && EmbedByRay(map.faces(), Xc, cam.PixelToNormalized(p->uv), &p->emb) &&
          MayJoin(p->emb.face, wide)) {
        p->embedded = true;
        for (int k = 0; k < 3; ++k) p->tri_ref[k] = Xc.row(map.faces()(p->emb.face, k)).transpose();
      }
    };
    KeypointOptions ko = o.keypoints;
    ko.max_points =
        first ? o.max_points : std::min(ko.max_points, std::max(0, o.max_points - tracked));
    if (detect && defslam()) {
      // New points are this frame's ORB features no point matched.
      for (int i :
           NewPointFeatures(orb, taken, existing, cam, ko.min_distance, ko.border, ko.max_points)) {
        MapPoint p;
        p.descriptor = orb.descriptor(i).clone();
        p.descriptors = {p.descriptor};
        p.angle = orb.keypoint(i).angle;
        p.octave = orb.keypoint(i).octave;
        p.feature = i;
        taken[i] = 1;
        p.ref_keyframe = kf_index;
        p.ref_cam_from_world = cam_from_world;
        p.tracked = true;
        p.uv = orb.uv(i);
        embed_new(&p);
        const MapPoint& added = map.AddPoint(std::move(p));
        kf.ids.push_back(added.id);
        kf.uv.push_back(added.uv);
      }
    } else if (detect) {
      if (ko.max_points > 0) {
        cv::Mat gray8;
        gray.convertTo(gray8, CV_8U);
        for (const Eigen::Vector2d& uv : DetectKeypoints(gray8, mask, existing, ko)) {
          MapPoint p;
          if (!MakeReferencePatch(gradients(), uv, lk.window, lk.levels, &p.patch)) continue;
          p.ref_keyframe = kf_index;
          p.ref_cam_from_world = cam_from_world;
          p.tracked = true;
          p.uv = uv;
          embed_new(&p);
          const MapPoint& added = map.AddPoint(std::move(p));
          kf.ids.push_back(added.id);
          kf.uv.push_back(uv);
        }
      }
    }
    if (reloc) AddPlace(kf_index, kf);
    map.keyframes().push_back(std::move(kf));
    last_kf_frame = frame;
    ++stats.keyframes;
    map.RebuildEmbedding();
    tracked_at_last_kf = 0;
    for (const MapPoint& p : map.points()) tracked_at_last_kf += p.tracked && p.embedded;
    return kf_index;
  }

  // This frame's ORB features for relocalisation (the DefSLAM mode's own, extracted already).
  OrbFeatures RelocFeatures() const {
    if (defslam()) return orb;
    cv::Mat gray8;
    gray.convertTo(gray8, CV_8U);
    return OrbFeatures::Extract(gray8, mask, o.relocalisation.orb);
  }

  // The keyframe into the place database, its features linked to the points tracked there:
  // the DefSLAM mode's own matches, or the closest feature to each point.
  void AddPlace(int kf_index, const KeyFrame& kf) {
    const OrbFeatures f = RelocFeatures();
    std::vector<long> link(f.size(), -1);
    if (defslam()) {
      for (const MapPoint& p : map.points())
        if (p.tracked && p.feature >= 0 && p.feature < f.size()) link[p.feature] = Index(p.id);
    } else {
      std::vector<std::pair<long, Eigen::Vector2d>> pts;
      for (size_t i = 0; i < kf.ids.size(); ++i) pts.emplace_back(Index(kf.ids[i]), kf.uv[i]);
      link =
          LinkFeaturesToPoints(f, pts, o.relocalisation.link_px, o.relocalisation.orb.scale_factor);
    }
    reloc->AddKeyframe(kf_index, f, link);
  }

  MappingJob MakeJob(int kf_index, bool initial) const {
    MappingJobContext c;
    c.camera = cam;
    c.generation = generation;
    c.plane_depth = init_depth;
    c.covisible_keyframes = o.mapping.covisible_keyframes;
    c.covisible_min_gap = o.covisible_min_gap;
    return MakeMappingJob(map, kf_index, initial, c);
  }

  void Log(const MappingResult& r) {
    char line[512];
    std::snprintf(
        line, sizeof line,
        "keyframe %d (frame %d): %s%s, nrsfm %d/%d points, %d covisible, scale %.4g, %.1f ms%s%s",
        r.keyframe, r.frame, r.ok ? "template by " : "failed",
        r.ok ? TemplateSourceName(r.method) : "", r.nrsfm_solved, r.nrsfm_points, r.covisible_used,
        r.scale, r.ms, r.message.empty() ? "" : ": ", r.message.c_str());
    stats.mapping_log.push_back(line);
    stats.mapping_ms_total += r.ms;
    stats.mapping_ms_max = std::max(stats.mapping_ms_max, r.ms);
  }

  // Closes the lost map; the next frame starts a new one where the old one was last tracked.
  void Reset() {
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
  void ApplyTemplate(const MappingResult& r, bool reanchor) {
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

  void EmitPoints(const std::vector<SftObservation>& obs, const std::vector<bool>& inlier,
                  FrameResult* out) const {
    const Embedding& emb = map.embedding();
    for (size_t i = 0; i < obs.size(); ++i)
      if (inlier[i])
        out->points.push_back({id_offset + Index(emb.id(obs[i].point)), obs[i].uv,
                               cam_from_world * map.PointInWorld(obs[i].point)});
  }

  std::vector<SftObservation> ObservationsOfTracked() const {
    std::vector<SftObservation> obs;
    for (const MapPoint& p : map.points()) {
      const int slot = map.embedding().slot(p.id);
      if (p.tracked && p.embedded && slot >= 0) obs.push_back({slot, p.uv});
    }
    return obs;
  }

  // Marks the points of `obs` tracked at their observation when inliers, untracked otherwise;
  // returns the inliers.
  int KeepInliers(const std::vector<SftObservation>& obs, const std::vector<bool>& inlier) {
    int n = 0;
    for (size_t i = 0; i < obs.size(); ++i) {
      MapPoint& p = map.point(map.embedding().id(obs[i].point));
      if (inlier[i]) {
        p.tracked = true;
        p.uv = obs[i].uv;
        ++n;
      } else {
        p.tracked = false;
      }
    }
    return n;
  }

  void RestartInitialisation(int frame, FrameResult* out) {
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

  void Initialise(int frame, FrameResult* out) {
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
    const ReplaySummary replay =
        ReplayInitialFrames(init_buffer, cam, init_pose, o.sft, o.loss.min_inliers, &map);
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

  void InitFrame(int frame, FrameResult* out) {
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

  // LOST: the outcome is set, every later frame starts from the last tracked one.
  void MarkLost(FrameResult* out) {
    velocity.reset();
    out->state = TrackingState::kLost;
    ++stats.lost;
    last_lost = true;
    support.clear();
  }

  // An abrupt change of the image (a cut, a covered lens, a flash), or a view that does not
  // match the last tracked frame after a loss: true and LOST, every track dropped.
  bool AbruptChange(const cv::Mat& small, FrameResult* out) {
    const double ncc_previous = FrameCorrelation(previous_small, small);
    // After a loss, the local map can only be searched from the last pose if the view looks
    // like the last tracked frame again (anything else is relocalisation's job).
    const double ncc_last_ok = last_lost ? FrameCorrelation(last_ok_small, small) : 1.0;
    previous_small = small;
    if (ncc_previous >= o.loss.min_frame_ncc && ncc_last_ok >= o.loss.min_frame_ncc) return false;
    for (MapPoint& p : map.points()) p.tracked = false;
    char why[160];
    if (ncc_previous < o.loss.min_frame_ncc)
      std::snprintf(why, sizeof why,
                    "abrupt image change (correlation %.2f with the previous frame)", ncc_previous);
    else
      std::snprintf(why, sizeof why,
                    "the view does not match the last tracked frame (correlation %.2f)",
                    ncc_last_ok);
    out->reason = why;
    MarkLost(out);
    return true;
  }

  // Step 1's association: the photometric frame-to-frame tracking (the paper), or ORB features
  // matched by projection (the DefSLAM mode).
  int Step1Association() {
    if (defslam()) {
      const Rigid3d predicted = o.defslam.motion_model && velocity && initialized
                                    ? *velocity * cam_from_world
                                    : cam_from_world;
      return MatchFrameToFrame(o.defslam, orb, Image(), predicted, &map, &taken);
    }
    return TrackFrameToFrame(o.step1, Image(), cam_from_world, &map);
  }

  // Step 2's: the local map searched from step 1's estimate (T1, X1).
  LocalMapSearch Step2Association(const Rigid3d& T1, const MatrixX3d& X1, bool ok1) {
    if (defslam()) {
      LocalMapSearch s = SearchLocalMapByProjection(o.defslam, orb, Image(), &map, T1, X1, &taken);
      if (!o.step2.enabled) s.found.clear();
      return s;
    }
    const SsimOptions& ssim1 = o.step1.tracker.ssim;
    return SearchLocalMap(o.step2, Image(), map, T1, X1, ok1,
                          ssim1.enabled ? std::optional<double>(ssim1.threshold) : std::nullopt);
  }

  // A tracked frame: step 1 (frame-to-frame LK, optimisation), step 2 (local-map search,
  // optimisation from step 1's solution), then the new estimate, or LOST.
  void TrackingFrame(FrameResult* out) {
    auto t = Clock::now();
    const Rigid3d previous = cam_from_world;
    const cv::Mat small = CoarseLevel(pyr);
    if (AbruptChange(small, out)) return;
    const int n1 = Step1Association();
    auto t1 = Clock::now();
    out->ms.lk = Ms(t, t1);

    std::vector<SftObservation> obs = ObservationsOfTracked();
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
      if (ok1) {
        std::vector<SftObservation> kept;
        for (size_t i = 0; i < obs.size(); ++i)
          if (inlier[i])
            kept.push_back(obs[i]);
          else
            map.point(map.embedding().id(obs[i].point)).tracked = false;
        obs.swap(kept);
      } else {
        T1 = cam_from_world;
        X1 = map.nodes();
      }
    }
    auto t2 = Clock::now();
    out->ms.opt1 = Ms(t1, t2);

    LocalMapSearch search = Step2Association(T1, X1, ok1);
    std::vector<std::pair<PointId, Eigen::Vector2d>>& found = search.found;
    out->local_map = search.in_view;
    out->found_step2 = static_cast<int>(found.size());
    auto t3 = Clock::now();
    out->ms.search = Ms(t2, t3);
    if (!ok1 && static_cast<int>(found.size()) < o.step2.rescue_min_points) {
      out->reason = "step 1 tracked " + std::to_string(out->found_step1) +
                    " map points and step 2 re-found " + std::to_string(found.size()) +
                    " (a rescue needs " + std::to_string(o.step2.rescue_min_points) + ")";
      found.clear();
    }
    for (const auto& [id, uv] : found) obs.push_back({map.embedding().slot(id), uv});
    Rigid3d T2 = T1;
    MatrixX3d X2 = X1;
    bool ok = ok1;
    if ((static_cast<int>(found.size()) >= o.step2.min_refine_found || !ok1) &&
        static_cast<int>(obs.size()) >= min_inliers) {
      // From step 1's solution; when step 1 failed, the full rounds from the previous frame.
      const SftOptions refine = ok1 ? RefineOptions() : o.sft;
      const SftSummary s = OptimizeFrame(map.tmpl(), map.embedding().points(), obs, cam, previous,
                                         refine, &T2, &X2, &inlier);
      ok = s.ok && s.inliers >= min_inliers;
      if (!ok)
        out->reason = "deformable optimisation: " + std::to_string(s.inliers) + " inliers of " +
                      std::to_string(obs.size()) + (s.ok ? "" : " (" + s.message + ")");
    } else if (ok1) {
      inlier.assign(obs.size(), true);
    } else if (out->reason.empty()) {
      out->reason = "only " + std::to_string(obs.size()) + " map points tracked (min " +
                    std::to_string(min_inliers) + ")";
    }
    out->ms.opt2 = Ms(t3, Clock::now());
    out->n_tracked = n1 + static_cast<int>(found.size());
    if (!ok) {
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
  }

  // A frame with a new estimate (pose and nodes set): its inliers become the tracked points,
  // the local-map fractions, the support of new points, the output points.
  void AcceptObservations(const std::vector<SftObservation>& obs, const std::vector<bool>& inlier,
                          const LocalMapSearch& search, FrameResult* out) {
    out->n_inliers = KeepInliers(obs, inlier);
    // Over the local map (docs/metrics.md): its points matched in this frame, and kept.
    int matched_local = 0, inliers_local = 0;
    for (size_t i = 0; i < obs.size(); ++i)
      if (search.in_local_map[obs[i].point]) {
        ++matched_local;
        inliers_local += inlier[i];
      }
    out->matched_fraction =
        search.in_view ? static_cast<double>(matched_local) / search.in_view : 0;
    out->inlier_fraction = search.in_view ? static_cast<double>(inliers_local) / search.in_view : 0;
    std::vector<int> faces;
    for (size_t i = 0; i < obs.size(); ++i)
      if (inlier[i]) faces.push_back(map.embedding()[obs[i].point].face);
    support = SupportedNodes(map.tmpl(), faces, o.join.support_rings);
    EmitPoints(obs, inlier, out);
    NoteTracked(*out);
  }

  // Step 2's optimisation rounds, from step 1's solution.
  SftOptions RefineOptions() const {
    SftOptions refine = o.sft;
    refine.outlier_thresholds_px = o.step2.refine_thresholds_px;
    refine.iterations_per_round = o.step2.refine_iterations;
    return refine;
  }

  // LOST: place recognition over the keyframes, PnP on a candidate's map points, the deformable
  // optimisation on the template that holds most of them from that pose, then step 2 from
  // there and the optimisation again (paper III-C). Returns whether the frame is RELOCALIZED.
  bool Relocalise(FrameResult* out) {
    const auto t0 = Clock::now();
    const RelocalisationOptions& ro = o.relocalisation;
    const OrbFeatures f = RelocFeatures();
    reloc_features = f.size();
    ++stats.relocalisation_attempts;
    std::string why = "no candidate keyframe";
    bool done = false;
    // What the failed tracking left tracked (the next frame's step 1 starts from it), restored
    // when relocalisation fails too.
    std::vector<std::pair<char, Eigen::Vector2d>> left;
    for (MapPoint& p : map.points()) {
      left.emplace_back(p.tracked, p.uv);
      p.tracked = false;
    }
    for (const RelocalisationCandidate& c : reloc->Candidates(f)) {
      const KeyFrame& kf = map.keyframes()[c.keyframe];
      char head[96];
      std::snprintf(head, sizeof head, "keyframe %d (frame %d, score %.3f)", c.keyframe, kf.frame,
                    c.score);
      // The template holding most of the matched points (the later one on a tie).
      int k = -1, best_votes = 0;
      for (int t = 0; t < map.num_templates(); ++t) {
        int votes = 0;
        for (const auto& m : c.matches) votes += map.InTemplate(t, PointId{m.first});
        if (votes >= best_votes && votes > 0) {
          best_votes = votes;
          k = t;
        }
      }
      if (best_votes < ro.min_matches) {
        why = std::string(head) + ": " + std::to_string(best_votes) + " matches to map points";
        continue;
      }
      std::vector<Eigen::Vector3d> world;
      std::vector<Eigen::Vector2d> normalized;
      std::vector<std::pair<long, int>> used;
      for (const auto& m : c.matches) {
        Eigen::Vector3d pw;
        if (!map.InTemplate(k, PointId{m.first}, &pw)) continue;
        world.push_back(pw);
        normalized.push_back(cam.PixelToNormalized(f.uv(m.second)));
        used.push_back(m);
      }
      const PnpResult pnp = SolvePnpRansac(world, normalized, ro.pnp_threshold_px / cam.fx,
                                           ro.pnp_iterations, ro.min_pnp_inliers);
      if (!pnp.ok) {
        why = std::string(head) + ": PnP failed on " + std::to_string(used.size()) + " matches";
        continue;
      }
      const int before = map.active_template();
      map.ActivateTemplate(k);
      std::vector<SftObservation> obs;
      std::vector<int> feature_of;  // per observation, its ORB feature (-1: step 2)
      for (int i : pnp.inliers) {
        const int slot = map.embedding().slot(PointId{used[i].first});
        if (slot < 0) continue;
        obs.push_back({slot, f.uv(used[i].second)});
        feature_of.push_back(used[i].second);
      }
      Rigid3d T1 = pnp.cam_from_world;
      MatrixX3d X1 = map.nodes();
      std::vector<bool> inlier;
      SftSummary s = OptimizeFrame(map.tmpl(), map.embedding().points(), obs, cam, T1, o.sft, &T1,
                                   &X1, &inlier);
      if (!s.ok || s.inliers < ro.min_pnp_inliers) {
        map.ActivateTemplate(before);
        why = std::string(head) + ": the deformable optimisation kept " +
              std::to_string(s.inliers) + " of " + std::to_string(obs.size()) + " PnP inliers";
        continue;
      }
      // Step 2 from there: the template's other points, searched as in a tracked frame.
      std::vector<SftObservation> kept;
      std::vector<int> kept_feature;
      if (defslam()) taken.assign(orb.size(), 0);
      for (size_t i = 0; i < obs.size(); ++i) {
        if (!inlier[i]) continue;
        kept.push_back(obs[i]);
        kept_feature.push_back(feature_of[i]);
        MapPoint& p = map.point(map.embedding().id(obs[i].point));
        p.tracked = true;  // not searched again by step 2
        p.uv = obs[i].uv;
        if (defslam()) taken[feature_of[i]] = 1;
      }
      obs.swap(kept);
      feature_of.swap(kept_feature);
      const LocalMapSearch search = Step2Association(T1, X1, true);
      for (const auto& [id, uv] : search.found) {
        obs.push_back({map.embedding().slot(id), uv});
        feature_of.push_back(-1);
      }
      Rigid3d T2 = T1;
      MatrixX3d X2 = X1;
      s = OptimizeFrame(map.tmpl(), map.embedding().points(), obs, cam, T1, RefineOptions(), &T2,
                        &X2, &inlier);
      if (!s.ok || s.inliers < ro.min_inliers) {
        for (MapPoint& p : map.points()) p.tracked = false;
        map.ActivateTemplate(before);
        why = std::string(head) + ": " + std::to_string(s.inliers) + " inliers of " +
              std::to_string(obs.size()) + " after step 2 (min " + std::to_string(ro.min_inliers) +
              ")";
        continue;
      }
      cam_from_world = T2;
      map.set_nodes(std::move(X2));
      out->state = TrackingState::kRelocalized;
      out->has_pose = true;
      out->n_tracked = static_cast<int>(obs.size());
      out->local_map = search.in_view;
      out->found_step2 = static_cast<int>(search.found.size());
      AcceptObservations(obs, inlier, search, out);
      if (defslam())
        for (size_t i = 0; i < obs.size(); ++i)
          if (inlier[i] && feature_of[i] >= 0) {
            MapPoint& p = map.point(map.embedding().id(obs[i].point));
            p.feature = feature_of[i];
            p.angle = f.keypoint(feature_of[i]).angle;
            p.octave = f.keypoint(feature_of[i]).octave;
          }
      // New patches from this frame for the points kept (most have only the level the
      // local-map search uses), with the relocalised estimate as their geometry.
      const ImagePyramid pg =
          defslam() ? ImagePyramid() : BuildPyramid(gray, o.step1.tracker.lk.levels, true);
      const MatrixX3d Xc = map.NodesInCamera(cam_from_world);
      for (MapPoint& p : map.points())
        if (p.tracked && p.embedded && p.alive()) Reanchor(&p, pg, Xc);
      char line[200];
      std::snprintf(line, sizeof line,
                    "relocalised on %s, template %d: %zu matches, %zu PnP inliers, %d inliers",
                    head, k, used.size(), pnp.inliers.size(), out->n_inliers);
      out->reason = line;
      velocity.reset();
      last_lost = false;
      last_ok_small = CoarseLevel(pyr);
      ++generation;  // mapping started before the loss is for a template no longer active
      ++stats.relocalisations;
      --stats.lost;  // counted by the tracking that failed
      done = true;
      break;
    }
    if (!done) {
      out->reason += "; relocalisation: " + why;
      for (size_t i = 0; i < left.size(); ++i) {
        map.points()[i].tracked = left[i].first;
        map.points()[i].uv = left[i].second;
      }
    }
    out->ms.relocalisation = Ms(t0, Clock::now());
    stats.relocalisation_ms_total += out->ms.relocalisation;
    return done;
  }

  // The last tracked pose and the median depth of its points: where a new map would start.
  void NoteTracked(const FrameResult& out) {
    std::vector<double> z;
    for (const PointEstimate& p : out.points) z.push_back(p.p_in_cam.z());
    if (z.empty()) return;
    std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
    if (z[z.size() / 2] > 0) last_ok_depth = z[z.size() / 2];
    last_ok_pose = cam_from_world;
  }

  KeyframeCounts Counts(int frame) const {
    KeyframeCounts c;
    c.frame = frame;
    c.last_keyframe_frame = last_kf_frame;
    c.last_template_frame = last_template_frame;
    c.tracked_at_last_keyframe = tracked_at_last_kf;
    c.templates_made = stats.templates;
    for (const MapPoint& p : map.points()) {
      c.tracked += p.tracked;
      c.tracked_embedded += p.tracked && p.embedded;
    }
    // How much of the template the camera sees: its nodes that project into the image.
    const MatrixX3d& X = map.nodes();
    c.nodes = static_cast<int>(X.rows());
    if (o.keyframe_rule().policy == KeyframePolicy::kAdaptive)
      for (int v = 0; v < X.rows(); ++v) {
        const Eigen::Vector3d pc = cam_from_world * Eigen::Vector3d(X.row(v));
        c.nodes_in_view += pc.z() > 0 && cam.InImage(cam.Project(pc));
      }
    return c;
  }

  void MaybeKeyFrame(int frame, FrameResult* out) {
    const KeyframeDecision d = DecideKeyframe(o.keyframe_rule(), Counts(frame));
    if (!d.keyframe) return;
    const int kf = AddKeyFrame(frame, true);
    out->keyframe = true;
    if (d.new_template) {
      last_template_frame = frame;
      if (!mapper.Submit(MakeJob(kf, false))) ++stats.mapping_skipped_busy;
    }
  }

  void TakeMapping(FrameResult* out) {
    std::optional<MappingResult> r = mapper.Take();
    if (!r) return;
    if (r->generation != generation) return;  // made for a map closed since
    Log(*r);
    if (!r->ok) {
      ++stats.mapping_failed;
      return;
    }
    ApplyTemplate(*r, true);
    out->new_template = true;
  }

  // This frame's grey image, pyramid and dilated mask.
  void PrepareImages(const cv::Mat& image, const cv::Mat& tool_mask) {
    gray = ToGrayFloat(image);
    pyr = BuildPyramid(gray, o.step1.tracker.lk.levels, false);
    if (tool_mask.empty() || o.mask_margin == 0) {
      mask = tool_mask;
    } else {
      const int s = 2 * o.mask_margin + 1;
      cv::dilate(tool_mask, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(s, s)));
    }
    if (defslam()) {
      cv::Mat gray8;
      gray.convertTo(gray8, CV_8U);
      orb = OrbFeatures::Extract(gray8, mask, o.defslam.orb);
      taken.assign(orb.size(), 0);
    }
  }
};

System::System(const Camera& camera, const SystemOptions& options,
               std::shared_ptr<const Vocabulary> vocabulary) {
  std::string why;
  SDSLAM_CHECK_MSG(options.Check(&why), "invalid SystemOptions: " + why);
  SDSLAM_CHECK_MSG(!options.relocalisation.enabled || (vocabulary && !vocabulary->empty()),
                   "relocalisation needs a vocabulary (or relocalisation.enabled = false)");
  impl_ = std::make_unique<Impl>(camera, options, std::move(vocabulary));
}

System::~System() = default;

const SystemStats& System::stats() const { return impl_->stats; }

void System::Finish() { impl_->mapper.Stop(); }

std::vector<std::pair<std::string, TriangleMesh>> System::MapMeshes() const {
  return impl_->map.Meshes();
}

Status System::Track(int index, double timestamp, const cv::Mat& image, const cv::Mat& mask,
                     FrameResult* out) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  const std::string where = "frame " + std::to_string(index) + ": ";
  if (image.empty()) return Status::Error(where + "empty image");
  if (image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    return Status::Error(where + "expected an 8-bit grey, BGR or BGRA image");
  if (image.cols != m.cam.width || image.rows != m.cam.height)
    return Status::Error(where + "image is " + std::to_string(image.cols) + "x" +
                         std::to_string(image.rows) + " but the calibration says " +
                         std::to_string(m.cam.width) + "x" + std::to_string(m.cam.height));
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != image.size()))
    return Status::Error(where + "the mask must be 8-bit single-channel and of the image's size");
  *out = FrameResult();
  out->frame = index;
  out->timestamp = timestamp;
  // A map lost for `reinit_after` frames is closed; this frame starts a new one.
  const bool reset =
      m.initialized && m.o.loss.reinit_after > 0 && m.lost_run >= m.o.loss.reinit_after;
  if (reset) m.Reset();
  if (m.initialized) m.TakeMapping(out);
  m.PrepareImages(image, mask);
  const auto t1 = Clock::now();
  out->ms.pyramid = Ms(t0, t1);
  if (!m.initialized) {
    m.InitFrame(index, out);
  } else {
    m.TrackingFrame(out);
    m.reloc_features = 0;
    if (out->state == TrackingState::kLost && m.reloc && m.map.has_template()) m.Relocalise(out);
    // With relocalisation, a frame counts toward a new map only when it had features to
    // relocalise with (LossOptions::reinit_min_features).
    if (out->state != TrackingState::kLost)
      m.lost_run = 0;
    else if (!m.reloc || m.reloc_features >= m.o.loss.reinit_min_features)
      ++m.lost_run;
    const auto tk = Clock::now();
    if (out->state == TrackingState::kOk) m.MaybeKeyFrame(index, out);
    m.Prune();
    out->ms.keyframe = Ms(tk, Clock::now());
  }
  if (reset)
    out->reason =
        "new map after " + std::to_string(m.o.loss.reinit_after) + " lost frames; " + out->reason;
  if (out->has_pose) out->world_from_cam = m.cam_from_world.Inverse();
  out->n_map_points = m.map.embedding().size();
  ++m.stats.frames;
  if (out->state == TrackingState::kOk || out->state == TrackingState::kRelocalized)
    ++m.stats.tracked;
  out->ms.total = Ms(t0, Clock::now());
  return Status::Ok();
}

}  // namespace sdslam
