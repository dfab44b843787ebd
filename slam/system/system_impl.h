// System::Impl, the system's state, shared by the files that implement its parts: system.cc
// (keyframes, images, orchestration), system_tracking.cc (the two-step tracking of a frame),
// system_init.cc (initialisation and new maps), system_relocalise.cc (place recognition and
// relocalisation). Private to slam/system/.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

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
#include "slam/system/system.h"
#include "slam/system/tracking_steps.h"

namespace sdslam {

using SystemClock = std::chrono::steady_clock;
inline double Ms(SystemClock::time_point a, SystemClock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct System::Impl {
  Impl(const Camera& c, const SystemOptions& o, std::shared_ptr<const Vocabulary> vocabulary)
      : cam(c), o(ForMode(o)), mapper(o.mapping, !o.sequential), vocabulary(std::move(vocabulary)) {
    if (o.relocalisation.enabled)
      reloc = std::make_unique<Relocaliser>(this->vocabulary, o.relocalisation);
  }

  const Camera cam;
  const SystemOptions o;
  MappingWorker mapper;
  const std::shared_ptr<const Vocabulary> vocabulary;
  SystemStats stats;

  DeformableMap map;
  Rigid3d cam_from_world;  // of the last tracked frame
  bool initialized = false;
  InitBuffer init_buffer;
  // The NRSfM rival of the plane start (InitOptions::rival): the map as it was at the first
  // keyframe (its points, no template) with the keyframes NRSfM will use, the first
  // keyframe's points (ids below `points`) as tracked on every frame since.
  struct RivalStart {
    bool active = false;
    DeformableMap snapshot;
    InitBuffer buffer;
    size_t points = 0;
  } rival;
  // The frame at which the rival replaced the plane start: template jobs made for keyframes
  // up to it (against the plane's map) are dropped.
  int start_replaced_at = -1;

  // Keyframe policy state, and the nodes the last tracked frame supports (JoinOptions; empty
  // after a loss).
  int last_kf_frame = -1000000, last_template_frame = -1000000;
  int tracked_at_last_kf = 0;
  std::vector<char> support;

  // Loss and re-initialisation: consecutive LOST frames, the map's number, and where its plane
  // starts (the last tracked pose and depth).
  int lost_run = 0, generation = 0;
  // Point ids over the run: the map's point index i has id global_start + (i - local_start) of
  // the last segment with local_start <= i (one segment, unless the map was resumed after
  // others grew: its new points then take ids after theirs); `next_free_id` is past every id
  // given to a map that is no longer current.
  struct IdSegment {
    long local_start = 0, global_start = 0;
  };
  std::vector<IdSegment> id_segments{IdSegment{}};
  long next_free_id = 0;
  long GlobalId(PointId id) const {
    const long i = Index(id);
    for (auto s = id_segments.rbegin(); s != id_segments.rend(); ++s)
      if (s->local_start <= i) return s->global_start + (i - s->local_start);
    return i;
  }
  long EndId() const {
    const IdSegment& s = id_segments.back();
    return s.global_start + (static_cast<long>(map.points().size()) - s.local_start);
  }
  // Maps closed after a loss, kept for relocalisation (RelocalisationOptions::earlier_maps),
  // oldest first: the map, its place database, its ids.
  struct EarlierMap {
    DeformableMap map;
    std::unique_ptr<Relocaliser> reloc;
    std::vector<IdSegment> id_segments;
  };
  std::vector<EarlierMap> earlier_maps;
  Rigid3d init_pose, last_ok_pose;
  double init_depth = 1, last_ok_depth = 1;
  bool last_lost = false;

  // This frame's images, and the coarse images of the abrupt-change test.
  cv::Mat gray, mask;
  ImagePyramid pyr;
  cv::Mat previous_small;  // the previous frame
  // With FrameToFrameOptions::flow_prior: this frame's and the previous one's 8-bit OpenCV
  // pyramids.
  std::vector<cv::Mat> pyr8, previous_pyr8;
  cv::Mat last_ok_small;  // the last tracked frame
  // The DefSLAM mode: this frame's ORB features, and those matched so far.
  OrbFeatures orb;
  std::vector<char> taken;
  // ... and the last frame-to-frame motion (cam_t_from_cam_t-1), while two frames in a row
  // were tracked: the constant-velocity prediction.
  std::optional<Rigid3d> velocity;
  // The local map's inlier_fraction of the last tracked frames (at most 10): how well the map
  // explains what is seen (MappingJob::map_inlier_fraction).
  std::deque<double> recent_inliers;
  // Their mean: how well the map explains what the tracking sees (0 when nothing was tracked).
  double RecentMapInliers() const {
    double m = 0;
    for (double f : recent_inliers) m += f / recent_inliers.size();
    return m;
  }
  // Relocalisation (null when off): the keyframes' place database.
  std::unique_ptr<Relocaliser> reloc;
  int reloc_features = 0;  // ORB features of this frame's relocalisation attempt

  bool defslam() const { return o.mode == TrackingMode::kDefslam; }

  TrackingImage Image() const { return {cam, pyr, mask}; }

  // A new patch for a tracked point from this frame (pyramid with gradients), with its face's
  // current estimate (camera frame Xc) as the geometry the homographies start from: the patch
  // and the triangle then describe the same instant.
  // (The DefSLAM mode has no patches: only the geometry is taken.)
  void Reanchor(MapPoint* p, const ImagePyramid& pg, const MatrixX3d& Xc);

  // The reference triangle from the shape `V` (world frame) seen from the patch's frame.
  void SetTriRef(MapPoint* p, const MatrixX3d& V);

  // Drops patches that can no longer be used: untracked points outside the template (and, with
  // relocalisation, outside every template of the map). Points of a template keep level 0 (the
  // local-map search tracks one level).
  void Prune();

  bool MayJoin(int face, bool wide) const;

  // A keyframe: the pose, new keypoints up to max_points, patches, embedding in the template.
  int AddKeyFrame(int frame, bool detect, bool first = false);

  // This frame's ORB features for relocalisation (the DefSLAM mode's own, extracted already).
  OrbFeatures RelocFeatures() const;

  // The keyframe into the place database, its features linked to the points tracked there:
  // the DefSLAM mode's own matches, or the closest feature to each point.
  void AddPlace(int kf_index, const KeyFrame& kf);

  // A mapping job for keyframe `kf_index` of the map (of `of` when given).
  MappingJob MakeJob(int kf_index, bool initial, const DeformableMap* of = nullptr) const;

  void Log(const MappingResult& r);
  void LogWindow(const MappingResult& r);

  // The window adjustment's result into the map: the rest shape, the window's keyframes, and
  // the current estimate moved with its keyframe.
  void ApplyWindow(const MappingResult& r);

  // Closes the lost map; the next frame starts a new one where the old one was last tracked.
  void Reset();

  // Swaps in a new template: points of the keyframe by the mapping's embedding, points
  // tracked since by casting their last ray onto it (onto `nodes`, the shape now, when given;
  // the rest shape otherwise). `count`: in the statistics (false for trial templates).
  void ApplyTemplate(const MappingResult& r, bool reanchor, const MatrixX3d* nodes = nullptr,
                     bool count = true);

  // The inliers of `obs` as the frame's points, and every one of `obs` as its associations
  // (those from index `first_step2` on came from step 2).
  void EmitPoints(const std::vector<SftObservation>& obs, const std::vector<bool>& inlier,
                  FrameResult* out, size_t first_step2 = SIZE_MAX) const;
  // `obs` as rejected associations of the frame.
  void EmitRejected(const std::vector<SftObservation>& obs, size_t first_step2,
                    FrameResult* out) const;

  std::vector<SftObservation> ObservationsOfTracked() const;

  // Marks the points of `obs` tracked at their observation when inliers, untracked otherwise;
  // returns the inliers.
  int KeepInliers(const std::vector<SftObservation>& obs, const std::vector<bool>& inlier);
  void RejoinByResidual(const std::vector<SftObservation>& pending);

  void RestartInitialisation(int frame, FrameResult* out);

  void Initialise(int frame, FrameResult* out);

  void InitFrame(int frame, FrameResult* out);
  // The rival of the plane start: the first keyframe's tracks of this frame, a keyframe every
  // InitOptions::keyframe_every frames, and at the last one the comparison (CompareRival).
  void UpdateRival(int frame, FrameResult* out);
  // The NRSfM start and the plane over the rival's keyframes, both replayed over its frames;
  // when the NRSfM one explains them better it replaces the map's template from this frame.
  void CompareRival(int frame, FrameResult* out);

  // LOST: the outcome is set, every later frame starts from the last tracked one.
  void MarkLost(FrameResult* out);

  // An abrupt change of the image (a cut, a covered lens, a flash), or a view that does not
  // match the last tracked frame after a loss: true and LOST, every track dropped.
  bool AbruptChange(const cv::Mat& small, FrameResult* out);

  // Step 1's association: the photometric frame-to-frame tracking (the paper), or ORB features
  // matched by projection (the DefSLAM mode).
  int Step1Association();

  // Step 2's: the local map searched from step 1's estimate (T1, X1).
  LocalMapSearch Step2Association(const Rigid3d& T1, const MatrixX3d& X1, bool ok1);

  // A tracked frame: step 1 (frame-to-frame LK, optimisation), step 2 (local-map search,
  // optimisation from step 1's solution), then the new estimate, or LOST.
  void TrackingFrame(FrameResult* out);

  // Step 1's rigid rescue (FrameToFrameOptions::rescue_below): true when it replaced the
  // optimisation's solution (T1, X1, inlier), which kept `inliers` of `obs`.
  bool RigidRescue(const std::vector<SftObservation>& obs, int inliers, Rigid3d* T1, MatrixX3d* X1,
                   std::vector<bool>* inlier, FrameResult* out);

  // A frame with a new estimate (pose and nodes set): its inliers become the tracked points,
  // the local-map fractions, the support of new points, the output points.
  void AcceptObservations(const std::vector<SftObservation>& obs, const std::vector<bool>& inlier,
                          const LocalMapSearch& search, FrameResult* out);

  // Step 2's optimisation rounds, from step 1's solution.
  SftOptions RefineOptions() const;

  // LOST: place recognition over the keyframes, PnP on a candidate's map points, the deformable
  // optimisation on the template that holds most of them from that pose, then step 2 from
  // there and the optimisation again (paper III-C). Returns whether the frame is RELOCALIZED.
  bool Relocalise(FrameResult* out);
  // Relocalisation's candidates in the current map (map, reloc): true when one was accepted;
  // otherwise `why` says why the last one failed.
  bool RelocaliseInMap(const OrbFeatures& f, FrameResult* out, std::string* why);
  // Exchanges the current map (map, reloc, id segments) with earlier_maps[k].
  void SwapWithEarlier(size_t k);

  // The last tracked pose and the median depth of its points: where a new map would start.
  void NoteTracked(const FrameResult& out);

  KeyframeCounts Counts(int frame) const;
  bool OffTemplate(double above) const;

  void MaybeKeyFrame(int frame, FrameResult* out);

  void TakeMapping(FrameResult* out);

  // This frame's grey image, pyramid and dilated mask.
  void PrepareImages(const cv::Mat& image, const cv::Mat& tool_mask);
};

}  // namespace sdslam
