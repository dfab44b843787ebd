#include "slam/system/system.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <thread>
#include <unordered_map>

#include <opencv2/imgproc.hpp>

#include "core/image.h"
#include "slam/deformation/template.h"
#include "slam/features/keypoints.h"
#include "slam/photometric/lk_tracker.h"
#include "slam/system/mapper.h"

namespace sdslam {

const char* KeyframePolicyName(KeyframePolicy p) { return p == KeyframePolicy::kFixed ? "fixed" : "adaptive"; }

bool ParseKeyframePolicy(const std::string& s, KeyframePolicy* p) {
  if (s == "fixed") *p = KeyframePolicy::kFixed;
  else if (s == "adaptive") *p = KeyframePolicy::kAdaptive;
  else return false;
  return true;
}

bool SystemOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (local_map_tracker.model != TrackerModel::kHomography && local_map_tracker.model != TrackerModel::kGainBias &&
      local_map_tracker.model != TrackerModel::kBasic)
    return fail("the local-map tracker must be homography, gain-bias or basic");
  if (frame_tracker.model == TrackerModel::kOpenCv || frame_tracker.model == TrackerModel::kHomography)
    return fail("the frame-to-frame tracker must be gain-bias or basic");
  if (keyframe_every < 1) return fail("keyframe-every must be >= 1");
  if (template_every < keyframe_every) return fail("template-every must be >= keyframe-every");
  if (!(adaptive_min_tracked > 0 && adaptive_min_tracked < 1)) return fail("adaptive min tracked out of range (0, 1)");
  if (max_keyframe_gap < 2) return fail("max keyframe gap must be >= 2");
  if (!(adaptive_outside > 0 && adaptive_outside < 1)) return fail("adaptive outside share out of range (0, 1)");
  if (init_keyframes < 3) return fail("initialisation needs at least 3 keyframes");
  if (init_keyframe_every < 1) return fail("init-keyframe-every must be >= 1");
  if (covisible_min_gap < 0) return fail("covisible min gap must be >= 0");
  if (max_points < 20) return fail("max points must be >= 20");
  if (min_inliers < 6) return fail("min inliers must be >= 6");
  if (!(local_map_max_px > 0)) return fail("local-map max distance must be > 0");
  if (mask_margin < 0) return fail("mask margin must be >= 0");
  if (max_templates < 0) return fail("max templates must be >= 0");
  if (step1_homography_levels < 1) return fail("step-1 homography levels must be >= 1");
  if (embed_new_below < 0) return fail("embed-new-below must be >= 0");
  if (reinit_after_lost < 0) return fail("reinit-after-lost must be >= 0");
  if (join_widen_below < 0) return fail("join-widen-below must be >= 0");
  if (join_support_rings < -1) return fail("join-support-rings must be >= -1");
  if (refine_thresholds_px.empty() || refine_iterations < 1) return fail("step 2 needs at least one round of one iteration");
  if (min_refine_found < 1) return fail("min refine found must be >= 1");
  if (rescue_min_points < min_inliers) return fail("rescue min points must be >= min inliers");
  if (!(min_frame_ncc >= -1 && min_frame_ncc <= 1)) return fail("min frame correlation out of range -1..1");
  return frame_tracker.Check(why) && local_map_tracker.Check(why) && sft.Check(why) && keypoints.Check(why) &&
         mapping.Check(why);
}

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

struct Point {
  long id = 0;
  int ref_kf = 0;
  ReferencePatch patch;
  bool tracked = false;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  bool embedded = false;
  EmbeddedPoint emb;
  Eigen::Vector3d tri_ref[3];  // its face in the camera frame of the frame its patch comes from
  Rigid3d ref_pose;            // cam_from_world of that frame
  bool alive() const { return !patch.levels.empty(); }
};

struct KeyFrame {
  int frame = 0;
  Rigid3d cam_from_world;
  std::vector<long> ids;
  std::vector<Eigen::Vector2d> uv;
};

// The mapping thread: one job at a time; a keyframe that arrives while it is busy is skipped.
class MappingWorker {
 public:
  MappingWorker(const MappingOptions& o, bool threaded) : o_(o), threaded_(threaded) {
    if (threaded_) thread_ = std::thread([this] { Loop(); });
  }
  ~MappingWorker() { Stop(); }
  // False when the worker is busy (the job is dropped).
  bool Submit(MappingJob job) {
    if (!threaded_) {
      done_ = RunMappingJob(job, o_);
      return true;
    }
    std::lock_guard<std::mutex> lock(mu_);
    if (busy_ || job_) return false;
    job_ = std::move(job);
    cv_.notify_one();
    return true;
  }
  std::optional<MappingResult> Take() {
    std::lock_guard<std::mutex> lock(mu_);
    std::optional<MappingResult> r;
    r.swap(done_);
    return r;
  }
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
      cv_.notify_all();
    }
    if (thread_.joinable()) thread_.join();
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mu_);
    while (true) {
      cv_.wait(lock, [&] { return stop_ || job_.has_value(); });
      if (stop_) return;
      MappingJob job = std::move(*job_);
      job_.reset();
      busy_ = true;
      lock.unlock();
      MappingResult r = RunMappingJob(job, o_);
      lock.lock();
      busy_ = false;
      done_ = std::move(r);
    }
  }
  const MappingOptions o_;
  const bool threaded_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::optional<MappingJob> job_;
  std::optional<MappingResult> done_;
  bool busy_ = false, stop_ = false;
  std::thread thread_;
};

}  // namespace

struct System::Impl {
  Impl(const Camera& c, const SystemOptions& o) : cam(c), o(o), mapper(o.mapping, !o.sequential) {}

  const Camera cam;
  const SystemOptions o;
  MappingWorker mapper;
  SystemStats stats;

  std::vector<Point> points;
  std::vector<KeyFrame> keyframes;
  bool initialized = false;
  std::vector<std::vector<std::pair<long, Eigen::Vector2d>>> init_obs;  // frames after keyframe 0
  std::vector<int> init_frames;

  bool has_template = false;
  Template tmpl;
  TriangleMesh tmpl_mesh;
  MatrixX3d X;  // current deformed nodes, world frame
  std::vector<EmbeddedPoint> emb;
  std::vector<long> emb_id;
  std::vector<int> emb_of_point;  // point id -> index in emb, -1
  std::vector<std::pair<std::string, TriangleMesh>> finished;
  Rigid3d T;  // cam_from_world of the last tracked frame
  int last_kf_frame = -1000000, last_template_frame = -1000000;
  int tracked_at_last_kf = 0;
  // Nodes the last tracked frame supports (join_support_rings); empty after a loss.
  std::vector<char> supported;
  // Re-initialisation after a loss: consecutive LOST frames, the map's number, the first point
  // id of the current map, and where its plane starts (the last tracked pose and depth).
  int lost_run = 0, generation = 0;
  long id_offset = 0;
  Rigid3d init_pose, last_ok_pose;
  double init_depth = 1, last_ok_depth = 1;

  // Per frame.
  cv::Mat gray, mask;
  cv::Mat previous_small;  // the previous frame at a coarse pyramid level (abrupt-change test)
  cv::Mat last_ok_small;   // the last tracked frame at that level
  bool last_lost = false;

  static double Ncc(const cv::Mat& a, const cv::Mat& b) {
    if (a.empty() || a.size() != b.size()) return 1;
    cv::Scalar ma, sa, mb, sb;
    cv::meanStdDev(a, ma, sa);
    cv::meanStdDev(b, mb, sb);
    if (sa[0] < 1e-6 || sb[0] < 1e-6) return (sa[0] < 1e-6 && sb[0] < 1e-6) ? 1 : 0;
    return cv::mean((a - ma[0]).mul(b - mb[0]))[0] / (sa[0] * sb[0]);
  }

  ImagePyramid pyr;

  bool Masked(const Eigen::Vector2d& uv) const {
    if (mask.empty()) return false;
    const int x = std::clamp(static_cast<int>(std::lround(uv.x())), 0, mask.cols - 1),
              y = std::clamp(static_cast<int>(std::lround(uv.y())), 0, mask.rows - 1);
    return mask.at<uint8_t>(y, x) != 0;
  }

  // This frame at a coarse level (about 80 pixels wide), for the correlations with the
  // previous frame (near 1 for a moving camera, low after a cut, a covered lens, a flash) and
  // with the last tracked frame.
  cv::Mat SmallLevel() const {
    int l = 0;
    while (l + 1 < pyr.num_levels() && pyr.levels[l].cols > 100) ++l;
    return pyr.levels[l].clone();
  }

  void RebuildEmbedding() {
    emb.clear();
    emb_id.clear();
    emb_of_point.assign(points.size(), -1);
    for (const Point& p : points)
      if (p.embedded && p.alive()) {
        emb_of_point[p.id] = static_cast<int>(emb.size());
        emb.push_back(p.emb);
        emb_id.push_back(p.id);
      }
  }

  void SetTriRef(Point* p, const MatrixX3d& V) {
    for (int k = 0; k < 3; ++k) p->tri_ref[k] = p->ref_pose * Eigen::Vector3d(V.row(tmpl.F(p->emb.face, k)));
  }

  // The template's current nodes in the last tracked frame's camera frame.
  MatrixX3d NodesInCamera() const {
    MatrixX3d Xc(X.rows(), 3);
    for (int v = 0; v < X.rows(); ++v) Xc.row(v) = (T * Eigen::Vector3d(X.row(v))).transpose();
    return Xc;
  }

  // A new patch for a tracked point from this frame (pyramid with gradients), with its face's
  // current estimate (camera frame Xc) as the geometry the homographies start from: the patch
  // and the triangle then describe the same instant.
  void Reanchor(Point* p, const ImagePyramid& pg, const MatrixX3d& Xc) {
    ReferencePatch patch;
    if (!MakeReferencePatch(pg, p->uv, o.frame_tracker.lk.window, o.frame_tracker.lk.levels, &patch)) return;
    p->patch = std::move(patch);
    p->ref_pose = T;
    for (int k = 0; k < 3; ++k) p->tri_ref[k] = Xc.row(tmpl.F(p->emb.face, k)).transpose();
  }

  // The patch's shape in the previous frame from the last estimate (eq. 3: the rigid motion of
  // its triangle from the reference keyframe), moved so that it lands on the previous tracked
  // position: the warp step 1 starts from.
  bool PreviousHomography(const Point& p, Eigen::Matrix3d* H) const {
    Eigen::Vector3d tri[3];
    for (int k = 0; k < 3; ++k) tri[k] = T * Eigen::Vector3d(X.row(tmpl.F(p.emb.face, k)));
    if (!TriangleHomography(cam.K(), p.tri_ref, tri, H)) return false;
    const Eigen::Vector3d h = *H * Eigen::Vector3d(p.patch.uv_ref.x(), p.patch.uv_ref.y(), 1.0);
    if (!(h.z() > 0)) return false;
    const Eigen::Vector2d shift = p.uv - h.head<2>() / h.z();
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
    S(0, 2) = shift.x();
    S(1, 2) = shift.y();
    *H = S * *H;
    return true;
  }

  // Step 1 (and the initialisation's tracking): every tracked point from its last position.
  int TrackFrameToFrame() {
    int n = 0;
    TrackerOptions warped = o.frame_tracker;
    warped.model = TrackerModel::kHomography;
    warped.lk.levels = std::min(warped.lk.levels, o.step1_homography_levels);
    for (Point& p : points) {
      if (!p.tracked) continue;
      TrackResult r;
      Eigen::Matrix3d H;
      if (o.step1_homography && has_template && p.embedded && p.patch.levels.size() > 1 &&
          PreviousHomography(p, &H)) {
        r = TrackPatch(p.patch, pyr, p.uv, &H, warped);
      } else {
        r = TrackPatch(p.patch, pyr, p.uv, nullptr, o.frame_tracker);
      }
      if (r.tracked() && !Masked(r.uv)) {
        p.uv = r.uv;
        ++n;
      } else {
        p.tracked = false;
      }
    }
    return n;
  }

  // Drops patches that can no longer be used: untracked points outside the template. Points of
  // the template keep level 0 (the local-map search tracks one level).
  void Prune() {
    for (Point& p : points) {
      if (p.tracked || !p.alive()) continue;
      if (!p.embedded) {
        p.patch.levels.clear();
        p.patch.levels.shrink_to_fit();
      } else if (p.patch.levels.size() > 1) {
        p.patch.levels.resize(1);
      }
    }
  }

  // Per node: 2 within join_support_rings of the faces holding this frame's inlier
  // observations, 1 within one ring more, 0 beyond.
  void MarkSupport(const std::vector<SftObservation>& obs, const std::vector<bool>& inlier) {
    supported.assign(X.rows(), 0);
    std::vector<int> faces;
    for (size_t i = 0; i < obs.size(); ++i)
      if (inlier[i]) faces.push_back(emb[obs[i].point].face);
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    const int rings = std::max(0, o.join_support_rings);
    for (int v : GrowZone(tmpl, faces, rings + 1)) supported[v] = 1;
    for (int v : GrowZone(tmpl, faces, rings)) supported[v] = 2;
  }

  // Whether a new point may join the template in `face` (join_support_rings; one ring wider
  // when the template runs short of tracked points, `wide`).
  bool MayJoin(int face, bool wide) const {
    if (o.join_support_rings < 0) return true;
    if (supported.size() != static_cast<size_t>(X.rows())) return false;
    for (int k = 0; k < 3; ++k)
      if (supported[tmpl.F(face, k)] < (wide ? 1 : 2)) return false;
    return true;
  }

  // A keyframe: the pose, new keypoints up to max_points, patches, embedding in the template.
  int AddKeyFrame(int frame, bool detect, bool first = false) {
    KeyFrame kf;
    kf.frame = frame;
    kf.cam_from_world = T;
    const int kf_index = static_cast<int>(keyframes.size());
    int tracked = 0, tracked_in_template = 0;
    std::vector<Eigen::Vector2d> existing;
    for (const Point& p : points)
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
    const bool embed = has_template && o.embed_new_points &&
                       (o.embed_new_below == 0 || tracked_in_template < o.embed_new_below);
    const bool wide = tracked_in_template < o.join_widen_below;
    // This frame's pyramid with gradients (for patches), built once and only when needed.
    ImagePyramid pg;
    auto gradients = [&]() -> const ImagePyramid& {
      if (pg.levels.empty()) pg = BuildPyramid(gray, o.frame_tracker.lk.levels, true);
      return pg;
    };
    const MatrixX3d Xc = embed ? NodesInCamera() : MatrixX3d();
    if (embed) {
      for (Point& p : points)
        if (p.tracked && !p.embedded && p.alive() && EmbedByRay(tmpl.F, Xc, cam.PixelToNormalized(p.uv), &p.emb) &&
            MayJoin(p.emb.face, wide)) {
          p.embedded = true;
          Reanchor(&p, gradients(), Xc);
        }
    }
    if (detect) {
      KeypointOptions ko = o.keypoints;
      ko.max_points = first ? o.max_points : std::min(ko.max_points, std::max(0, o.max_points - tracked));
      if (ko.max_points > 0) {
        cv::Mat gray8;
        gray.convertTo(gray8, CV_8U);
        const std::vector<Eigen::Vector2d> fresh = DetectKeypoints(gray8, mask, existing, ko);
        for (const Eigen::Vector2d& uv : fresh) {
          Point p;
          if (!MakeReferencePatch(gradients(), uv, o.frame_tracker.lk.window, o.frame_tracker.lk.levels, &p.patch)) continue;
          p.id = static_cast<long>(points.size());
          p.ref_kf = kf_index;
          p.ref_pose = T;
          p.tracked = true;
          p.uv = uv;
          if (embed && EmbedByRay(tmpl.F, Xc, cam.PixelToNormalized(uv), &p.emb) && MayJoin(p.emb.face, wide)) {
            p.embedded = true;
            for (int k = 0; k < 3; ++k) p.tri_ref[k] = Xc.row(tmpl.F(p.emb.face, k)).transpose();
          }
          kf.ids.push_back(p.id);
          kf.uv.push_back(uv);
          points.push_back(std::move(p));
        }
      }
    }
    keyframes.push_back(std::move(kf));
    last_kf_frame = frame;
    ++stats.keyframes;
    RebuildEmbedding();
    tracked_at_last_kf = 0;
    for (const Point& p : points) tracked_at_last_kf += p.tracked && p.embedded;
    return kf_index;
  }

  MappingJob MakeJob(int kf_index, bool initial) const {
    const KeyFrame& kf = keyframes[kf_index];
    MappingJob job;
    job.keyframe = kf_index;
    job.frame = kf.frame;
    job.initial = initial;
    job.plane_depth = init_depth;
    job.plane_start = generation > 0;
    job.generation = generation;
    job.cam_from_world = kf.cam_from_world;
    job.camera = cam;
    job.ids = kf.ids;
    for (size_t i = 0; i < kf.ids.size(); ++i) {
      job.x.push_back(cam.PixelToNormalized(kf.uv[i]));
      const Point& p = points[kf.ids[i]];
      const bool has = !initial && p.embedded && emb_of_point[p.id] >= 0;
      job.has_map.push_back(has);
      job.map_in_cam.push_back(has ? Eigen::Vector3d(kf.cam_from_world * PointOnMesh(tmpl.F, X, p.emb))
                                   : Eigen::Vector3d::Zero());
    }
    if (!initial && has_template) {
      job.map_faces = tmpl.F;
      job.map_nodes_in_cam.resize(X.rows(), 3);
      for (int v = 0; v < X.rows(); ++v)
        job.map_nodes_in_cam.row(v) = (kf.cam_from_world * Eigen::Vector3d(X.row(v))).transpose();
    }
    // Covisible keyframes, most recent first (for the first template: the later ones).
    std::vector<int> order;
    if (initial)
      for (int j = 1; j < static_cast<int>(keyframes.size()); ++j) order.push_back(j);
    else
      for (int j = kf_index - 1, last = kf.frame; j >= 0 && static_cast<int>(order.size()) < 2 * o.mapping.covisible_keyframes; --j)
        if (last - keyframes[j].frame >= o.covisible_min_gap) {
          order.push_back(j);
          last = keyframes[j].frame;
        }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int j : order) {
      std::unordered_map<long, Eigen::Vector2d> at;
      for (size_t i = 0; i < keyframes[j].ids.size(); ++i) at[keyframes[j].ids[i]] = keyframes[j].uv[i];
      std::vector<Eigen::Vector2d> xs;
      for (long id : kf.ids) {
        auto it = at.find(id);
        xs.push_back(it == at.end() ? Eigen::Vector2d(nan, nan) : cam.PixelToNormalized(it->second));
      }
      job.others.push_back(std::move(xs));
    }
    return job;
  }

  void Log(const MappingResult& r) {
    char line[512];
    std::snprintf(line, sizeof line, "keyframe %d (frame %d): %s%s, nrsfm %d/%d points, %d covisible, scale %.4g, %.1f ms%s%s",
                  r.keyframe, r.frame, r.ok ? "template by " : "failed", r.ok ? r.method.c_str() : "", r.nrsfm_solved,
                  r.nrsfm_points, r.covisible_used, r.scale, r.ms, r.message.empty() ? "" : ": ", r.message.c_str());
    stats.mapping_log.push_back(line);
    stats.mapping_ms_total += r.ms;
    stats.mapping_ms_max = std::max(stats.mapping_ms_max, r.ms);
  }

  // Swaps in a new template: points of the keyframe by the mapping's embedding, points
  // tracked since by casting their last ray onto it.
  // Keeps the current template (rest and last estimate) for the run folder's map/.
  void ArchiveTemplate() { AppendTemplate(&finished); }

  // Appends the current template (rest shape, then the last estimate) to `meshes`, numbered
  // after the pairs already there.
  void AppendTemplate(std::vector<std::pair<std::string, TriangleMesh>>* meshes) const {
    if (!has_template) return;
    const int k = static_cast<int>(meshes->size() / 2);
    char name[64];
    std::snprintf(name, sizeof name, "template_%03d_rest", k);
    meshes->emplace_back(name, tmpl_mesh);
    TriangleMesh last = tmpl_mesh;
    last.V = X;
    std::snprintf(name, sizeof name, "template_%03d_last", k);
    meshes->emplace_back(name, last);
  }

  // Closes the lost map; the next frame starts a new one where the old one was last tracked.
  void Reset() {
    ArchiveTemplate();
    has_template = false;
    initialized = false;
    id_offset += static_cast<long>(points.size());
    points.clear();
    keyframes.clear();
    emb.clear();
    emb_id.clear();
    emb_of_point.clear();
    supported.clear();
    ++generation;
    ++stats.reinitialisations;
    init_pose = last_ok_pose;
    init_depth = last_ok_depth;
    last_lost = false;
    lost_run = 0;
  }

  void ApplyTemplate(const MappingResult& r, bool reanchor) {
    ArchiveTemplate();
    tmpl_mesh = r.mesh_in_world;
    tmpl = BuildTemplate(tmpl_mesh.V, tmpl_mesh.F, LaplacianWeights::kMeanValue);
    X = tmpl.V_rest;
    has_template = true;
    std::vector<char> done(points.size(), 0);
    for (Point& p : points) p.embedded = false;
    for (size_t i = 0; i < r.ids.size(); ++i) {
      Point& p = points[r.ids[i]];
      done[p.id] = 1;
      if (r.embedding[i].face < 0 || !p.alive()) continue;
      p.embedded = true;
      p.emb = r.embedding[i];
      SetTriRef(&p, tmpl.V_rest);  // the rest shape stands for the shape when the patch was taken
    }
    const MatrixX3d Xc = NodesInCamera();
    for (Point& p : points) {
      if (done[p.id] || !p.tracked || !p.alive()) continue;
      if (EmbedByRay(tmpl.F, Xc, cam.PixelToNormalized(p.uv), &p.emb)) {
        p.embedded = true;
        SetTriRef(&p, tmpl.V_rest);
      }
    }
    // The tracked points take their patches anew from the last frame (`gray`, `T` and their
    // `uv` all describe it), where the new template's rest shape is the estimate.
    if (reanchor && !gray.empty()) {
      const ImagePyramid pg = BuildPyramid(gray, o.frame_tracker.lk.levels, true);
      for (Point& p : points)
        if (p.tracked && p.embedded && p.alive()) Reanchor(&p, pg, Xc);
    }
    RebuildEmbedding();
    ++stats.templates;
    if (r.method == "nrsfm") ++stats.templates_nrsfm;
    else if (r.method == "map-fit") ++stats.templates_map_fit;
    else ++stats.templates_plane;
  }

  void EmitPoints(int frame, const std::vector<SftObservation>& obs, const std::vector<bool>& inlier,
                  FrameResult* out) const {
    for (size_t i = 0; i < obs.size(); ++i)
      if (inlier[i])
        out->points.push_back({frame, id_offset + emb_id[obs[i].point], obs[i].uv, T * PointOnMesh(tmpl.F, X, emb[obs[i].point])});
  }

  std::vector<SftObservation> ObservationsOfTracked() const {
    std::vector<SftObservation> obs;
    for (const Point& p : points)
      if (p.tracked && p.embedded && emb_of_point[p.id] >= 0) obs.push_back({emb_of_point[p.id], p.uv});
    return obs;
  }

  void RestartInitialisation(int frame, FrameResult* out) {
    points.clear();
    keyframes.clear();
    init_obs.clear();
    init_frames.clear();
    T = init_pose;
    const int kf = AddKeyFrame(frame, true, true);
    const int n = static_cast<int>(keyframes[kf].ids.size());
    out->row.keyframe = true;
    out->row.n_tracked = n;
    out->reason = "initialising: first keyframe with " + std::to_string(n) + " keypoints";
    if (n < o.mapping.min_shared_points) {  // nothing to start from (black, textureless)
      keyframes.clear();
      points.clear();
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
    stats.init_method = r.method;
    // Replay the buffered frames to reach the current pose.
    T = init_pose;
    std::vector<SftObservation> obs;
    std::vector<bool> inlier;
    bool ok = true;
    if (init_obs.empty()) {  // the plane start at the first keyframe: its own observations
      for (size_t i = 0; i < keyframes[0].ids.size(); ++i)
        if (emb_of_point[keyframes[0].ids[i]] >= 0) obs.push_back({emb_of_point[keyframes[0].ids[i]], keyframes[0].uv[i]});
      inlier.assign(obs.size(), true);
    }
    for (size_t f = 0; f < init_obs.size(); ++f) {
      obs.clear();
      for (const auto& [id, uv] : init_obs[f])
        if (emb_of_point[id] >= 0) obs.push_back({emb_of_point[id], uv});
      Rigid3d Te = T;
      MatrixX3d Xe = X;
      const SftSummary s = OptimizeFrame(tmpl, emb, obs, cam, T, o.sft, &Te, &Xe, &inlier);
      ok = s.ok && s.inliers >= o.min_inliers;
      if (ok) {
        T = Te;
        X = Xe;
      }
      for (KeyFrame& kf : keyframes)
        if (kf.frame == init_frames[f]) kf.cam_from_world = T;
    }
    initialized = true;
    if (stats.initialized_at < 0) stats.initialized_at = frame;
    last_template_frame = keyframes[0].frame;
    out->has_pose = ok;
    out->row.state = ok ? TrackingState::kOk : TrackingState::kLost;
    if (!ok) out->reason = "the replay of the initial frames lost the template";
    for (Point& p : points) p.tracked = p.tracked && p.embedded;
    if (ok) {
      int n = 0;
      for (size_t i = 0; i < obs.size(); ++i) {
        n += inlier[i];
        if (!inlier[i]) points[emb_id[obs[i].point]].tracked = false;
      }
      out->row.n_inliers = n;
      EmitPoints(frame, obs, inlier, out);
      NoteTracked(*out);
    }
  }

  void InitFrame(int frame, FrameResult* out) {
    out->row.state = TrackingState::kNotInitialized;
    if (keyframes.empty()) {
      RestartInitialisation(frame, out);
      // The original code's start: a plane at depth 1 from the first keyframe on, no waiting.
      // A new map after a loss starts the same way: the camera is moving on, and waiting
      // for NRSfM's keyframes on tracks alone would lose it again.
      if (!keyframes.empty() && (o.mapping.initial_plane || generation > 0)) Initialise(frame, out);
      return;
    }
    const int n = TrackFrameToFrame();
    out->row.n_tracked = n;
    if (n < o.mapping.min_shared_points) {
      out->reason = "initialisation restarted: " + std::to_string(n) + " points survived";
      RestartInitialisation(frame, out);
      return;
    }
    std::vector<std::pair<long, Eigen::Vector2d>> seen;
    for (const Point& p : points)
      if (p.tracked) seen.emplace_back(p.id, p.uv);
    init_obs.push_back(std::move(seen));
    init_frames.push_back(frame);
    out->reason = "initialising: keyframe " + std::to_string(keyframes.size()) + " of " + std::to_string(o.init_keyframes);
    if (frame - last_kf_frame >= o.init_keyframe_every) {
      AddKeyFrame(frame, false);
      out->row.keyframe = true;
      if (static_cast<int>(keyframes.size()) >= o.init_keyframes) Initialise(frame, out);
    }
  }

  void TrackingFrame(int frame, FrameResult* out) {
    auto t = Clock::now();
    const Rigid3d previous = T;
    const cv::Mat small = SmallLevel();
    const double ncc_previous = Ncc(previous_small, small);
    // After a loss, the local map can only be searched from the last pose if the view looks
    // like the last tracked frame again (anything else is relocalisation's job).
    const double ncc_last_ok = last_lost ? Ncc(last_ok_small, small) : 1.0;
    previous_small = small;
    if (ncc_previous < o.min_frame_ncc || ncc_last_ok < o.min_frame_ncc) {
      // Nothing of the previous frame survives an abrupt change: every track is dropped.
      for (Point& p : points) p.tracked = false;
      char why[160];
      if (ncc_previous < o.min_frame_ncc)
        std::snprintf(why, sizeof why, "abrupt image change (correlation %.2f with the previous frame)", ncc_previous);
      else
        std::snprintf(why, sizeof why, "the view does not match the last tracked frame (correlation %.2f)", ncc_last_ok);
      out->reason = why;
      out->row.state = TrackingState::kLost;
      ++stats.lost;
      last_lost = true;
      supported.clear();
      return;
    }
    const int n1 = TrackFrameToFrame();
    auto t1 = Clock::now();
    out->ms.lk = Ms(t, t1);
    std::vector<SftObservation> obs = ObservationsOfTracked();
    out->found_step1 = static_cast<int>(obs.size());
    Rigid3d T1 = T;
    MatrixX3d X1 = X;
    std::vector<bool> inlier;
    bool ok1 = false;
    if (static_cast<int>(obs.size()) >= o.min_inliers) {
      const SftSummary s = OptimizeFrame(tmpl, emb, obs, cam, previous, o.sft, &T1, &X1, &inlier);
      ok1 = s.ok && s.inliers >= o.min_inliers;
      if (ok1) {
        std::vector<SftObservation> kept;
        for (size_t i = 0; i < obs.size(); ++i)
          if (inlier[i]) kept.push_back(obs[i]);
          else points[emb_id[obs[i].point]].tracked = false;
        obs.swap(kept);
      } else {
        T1 = T;
        X1 = X;
      }
    }
    auto t2 = Clock::now();
    out->ms.opt1 = Ms(t1, t2);

    // Step 2: the local map (the template's points in view) projected with the estimate;
    // the untracked ones re-found by the homography LK from their reference keyframes.
    const int half = o.local_map_tracker.lk.window / 2 + 2;
    std::vector<std::pair<long, Eigen::Vector2d>> found;
    int in_view = 0;
    for (size_t e = 0; e < emb.size(); ++e) {
      Point& p = points[emb_id[e]];
      Eigen::Vector3d tri[3];
      for (int k = 0; k < 3; ++k) tri[k] = T1 * Eigen::Vector3d(X1.row(tmpl.F(p.emb.face, k)));
      const Eigen::Vector3d pc = p.emb.bary[0] * tri[0] + p.emb.bary[1] * tri[1] + p.emb.bary[2] * tri[2];
      if (!(pc.z() > 0)) continue;
      const Eigen::Vector2d uvp = cam.Project(pc);
      if (!cam.InImage(uvp, half)) continue;
      // Facing the camera as it did in the reference keyframe.
      const double s_ref = (p.tri_ref[1] - p.tri_ref[0]).cross(p.tri_ref[2] - p.tri_ref[0]).dot(p.tri_ref[0]);
      const double s_cur = (tri[1] - tri[0]).cross(tri[2] - tri[0]).dot(tri[0]);
      if (s_ref * s_cur <= 0) continue;
      ++in_view;
      if (p.tracked || Masked(uvp)) continue;
      Eigen::Matrix3d H;
      TrackResult r;
      if (o.local_map_tracker.model == TrackerModel::kHomography) {
        if (!TriangleHomography(cam.K(), p.tri_ref, tri, &H)) continue;
        r = TrackPatch(p.patch, pyr, uvp, &H, o.local_map_tracker);
      } else {
        r = TrackPatch(p.patch, pyr, uvp, nullptr, o.local_map_tracker);
      }
      // When step 1 collapsed (an abrupt change of the image: a covered lens, smoke, a cut),
      // step 2 may only bring the frame back with the frame-to-frame SSIM threshold.
      const bool rescue_ok = ok1 || !o.frame_tracker.ssim.enabled || r.ssim >= o.frame_tracker.ssim.threshold;
      if (r.tracked() && rescue_ok && (r.uv - uvp).norm() <= o.local_map_max_px && !Masked(r.uv))
        found.emplace_back(p.id, r.uv);
    }
    out->local_map = in_view;
    out->found_step2 = static_cast<int>(found.size());
    auto t3 = Clock::now();
    out->ms.search = Ms(t2, t3);
    if (!ok1 && static_cast<int>(found.size()) < o.rescue_min_points) {
      out->reason = "step 1 tracked " + std::to_string(out->found_step1) + " map points and step 2 re-found " +
                    std::to_string(found.size()) + " (a rescue needs " + std::to_string(o.rescue_min_points) + ")";
      found.clear();
    }
    for (const auto& [id, uv] : found) obs.push_back({emb_of_point[id], uv});
    Rigid3d T2 = T1;
    MatrixX3d X2 = X1;
    bool ok = ok1;
    if ((static_cast<int>(found.size()) >= o.min_refine_found || !ok1) && static_cast<int>(obs.size()) >= o.min_inliers) {
      SftOptions refine = o.sft;
      if (ok1) {  // from step 1's solution; when step 1 failed, the full rounds from the previous frame
        refine.outlier_thresholds_px = o.refine_thresholds_px;
        refine.iterations_per_round = o.refine_iterations;
      }
      const SftSummary s = OptimizeFrame(tmpl, emb, obs, cam, previous, refine, &T2, &X2, &inlier);
      ok = s.ok && s.inliers >= o.min_inliers;
      if (!ok) out->reason = "deformable optimisation: " + std::to_string(s.inliers) + " inliers of " +
                             std::to_string(obs.size()) + (s.ok ? "" : " (" + s.message + ")");
    } else if (ok1) {
      inlier.assign(obs.size(), true);
    } else if (out->reason.empty()) {
      out->reason = "only " + std::to_string(obs.size()) + " map points tracked (min " + std::to_string(o.min_inliers) + ")";
    }
    out->ms.opt2 = Ms(t3, Clock::now());
    out->row.n_tracked = n1 + static_cast<int>(found.size());
    if (!ok) {
      out->row.state = TrackingState::kLost;
      ++stats.lost;
      last_lost = true;
      supported.clear();
      return;
    }
    last_lost = false;
    last_ok_small = small;
    T = T2;
    X = X2;
    out->row.state = TrackingState::kOk;
    out->has_pose = true;
    int n_in = 0;
    for (size_t i = 0; i < obs.size(); ++i) {
      Point& p = points[emb_id[obs[i].point]];
      if (inlier[i]) {
        p.tracked = true;
        p.uv = obs[i].uv;
        ++n_in;
      } else {
        p.tracked = false;
      }
    }
    out->row.n_inliers = n_in;
    out->matched_fraction = in_view ? static_cast<double>(obs.size()) / in_view : 0;
    out->inlier_fraction = in_view ? static_cast<double>(n_in) / in_view : 0;
    MarkSupport(obs, inlier);
    EmitPoints(frame, obs, inlier, out);
    NoteTracked(*out);
  }

  // The last tracked pose and the median depth of its points: where a new map would start.
  void NoteTracked(const FrameResult& out) {
    std::vector<double> z;
    for (const RunPointRow& p : out.points) z.push_back(p.p_in_cam.z());
    if (z.empty()) return;
    std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
    if (z[z.size() / 2] > 0) last_ok_depth = z[z.size() / 2];
    last_ok_pose = T;
  }

  void MaybeKeyFrame(int frame, FrameResult* out) {
    bool key = false, templ = false;
    if (o.keyframe_policy == KeyframePolicy::kFixed) {
      key = frame - last_kf_frame >= o.keyframe_every;
      templ = key && frame - last_template_frame >= o.template_every;
    } else {
      int tracked = 0, outside = 0, embedded_tracked = 0;
      for (const Point& p : points) {
        if (!p.tracked) continue;
        ++tracked;
        if (p.embedded) ++embedded_tracked;
        else ++outside;
      }
      // How much of the template the camera sees: its nodes that project into the image.
      int nodes_in_view = 0;
      for (int v = 0; v < X.rows(); ++v) {
        const Eigen::Vector3d pc = T * Eigen::Vector3d(X.row(v));
        nodes_in_view += pc.z() > 0 && cam.InImage(cam.Project(pc));
      }
      const int gap = frame - last_kf_frame;
      key = gap >= 2 && (gap >= o.max_keyframe_gap || embedded_tracked < o.adaptive_min_tracked * tracked_at_last_kf);
      templ = key && frame - last_template_frame >= 2 * o.keyframe_every &&
              (outside > o.adaptive_outside * tracked || nodes_in_view < o.adaptive_outside * X.rows());
    }
    if (!key) return;
    if (o.max_templates > 0 && stats.templates >= o.max_templates) templ = false;
    const int kf = AddKeyFrame(frame, true);
    out->row.keyframe = true;
    if (templ) {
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
};

System::System(const Camera& camera, const SystemOptions& options)
    : impl_(std::make_unique<Impl>(camera, options)) {}

System::~System() = default;

const SystemStats& System::stats() const { return impl_->stats; }

void System::Finish() { impl_->mapper.Stop(); }

std::vector<std::pair<std::string, TriangleMesh>> System::MapMeshes() const {
  auto out = impl_->finished;
  impl_->AppendTemplate(&out);
  return out;
}

Status System::Track(int index, double timestamp, const cv::Mat& image, const cv::Mat& mask, FrameResult* out) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  const std::string where = "frame " + std::to_string(index) + ": ";
  if (image.empty()) return Status::Error(where + "empty image");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    return Status::Error(where + "expected an 8-bit grey, BGR or BGRA image");
  if (image.cols != m.cam.width || image.rows != m.cam.height)
    return Status::Error(where + "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         " but the calibration says " + std::to_string(m.cam.width) + "x" + std::to_string(m.cam.height));
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != image.size()))
    return Status::Error(where + "the mask must be 8-bit single-channel and of the image's size");
  *out = FrameResult();
  out->row.frame = index;
  out->row.timestamp = timestamp;
  const bool reset = m.initialized && m.o.reinit_after_lost > 0 && m.lost_run >= m.o.reinit_after_lost;
  if (reset) m.Reset();
  if (m.initialized) m.TakeMapping(out);
  m.gray = ToGrayFloat(image);
  m.pyr = BuildPyramid(m.gray, m.o.frame_tracker.lk.levels, false);
  if (mask.empty() || m.o.mask_margin == 0) {
    m.mask = mask;
  } else {
    const int s = 2 * m.o.mask_margin + 1;
    cv::dilate(mask, m.mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(s, s)));
  }
  const auto t1 = Clock::now();
  out->ms.pyramid = Ms(t0, t1);
  if (!m.initialized) {
    m.InitFrame(index, out);
  } else {
    m.TrackingFrame(index, out);
    m.lost_run = out->row.state == TrackingState::kLost ? m.lost_run + 1 : 0;
    const auto tk = Clock::now();
    if (out->row.state == TrackingState::kOk) m.MaybeKeyFrame(index, out);
    m.Prune();
    out->ms.keyframe = Ms(tk, Clock::now());
  }
  if (reset) out->reason = "new map after " + std::to_string(m.o.reinit_after_lost) + " lost frames; " + out->reason;
  if (out->has_pose) out->world_from_cam = m.T.Inverse();
  out->row.n_map_points = static_cast<int>(m.emb.size());
  ++m.stats.frames;
  if (out->row.state == TrackingState::kOk) ++m.stats.tracked;
  out->ms.total = Ms(t0, Clock::now());
  out->row.ms_total = out->ms.total;
  return Status::Ok();
}

}  // namespace sdslam
