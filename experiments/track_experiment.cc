#include "experiments/track_experiment.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "core/image.h"
#include "core/metrics/sim3.h"
#include "experiments/track_surface.h"
#include "io/text_io.h"
#include "slam/photometric/lk_tracker.h"
#include "slam/photometric/opencv_lk.h"

namespace sdslam {

bool TrackExperimentOptions::Check(std::string* why) const {
  if (!CheckNested(tracker, "tracker", why)) return false;
  return CheckOption(reseed_every >= 0, "reseed_every must be >= 0", why) &&
         CheckOption(max_frames >= 0, "max_frames must be >= 0 (0: all frames)", why);
}

namespace {

using SteadyClock = std::chrono::steady_clock;

// Paper eq. 3 with ground-truth geometry: the local surface element's rigid motion from the
// seed frame's camera to the current camera (Kabsch on its triangle), its normal and distance.
bool GroundTruthHomography(const TrackSurface& g, const Camera& cam, int track, int seed, int frame,
                           Eigen::Matrix3d* H) {
  const int f = g.face_of_track[track];
  if (f < 0) return false;
  const Rigid3d c0 = g.poses[seed].world_from_cam.Inverse(),
                c1 = g.poses[frame].world_from_cam.Inverse();
  Eigen::Vector3d X[3], Y[3];
  for (int k = 0; k < 3; ++k) {
    X[k] = c0 * Eigen::Vector3d(g.vertices[seed].row(g.F(f, k)));
    Y[k] = c1 * Eigen::Vector3d(g.vertices[frame].row(g.F(f, k)));
  }
  return TriangleHomography(cam.K(), X, Y, H);
}

struct Instance {
  TrackInstance record;
  ReferencePatch patch;
  Eigen::Vector2d uv;
  bool alive = true;
};

}  // namespace

Status RunTrackExperiment(const SequenceReader& seq, const TrackExperimentOptions& o,
                          TrackExperimentResult* r, const std::function<void(int, int)>& progress) {
  std::string why;
  if (!o.Check(&why)) return Status::Error(why);
  SDSLAM_RETURN_IF_ERROR(seq.RequireGroundTruth());
  std::vector<TrackRow> rows;
  SDSLAM_RETURN_IF_ERROR(seq.LoadTracks(&rows));
  const int n = o.max_frames > 0 ? std::min(o.max_frames, seq.num_frames()) : seq.num_frames();
  GroundTruthTracks gt;
  gt.num_frames = seq.num_frames();
  for (const TrackRow& t : rows) gt.num_tracks = std::max(gt.num_tracks, t.track_id + 1);
  gt.visible.assign(static_cast<size_t>(gt.num_frames) * gt.num_tracks, 0);
  gt.uv.assign(gt.visible.size(), Eigen::Vector2d::Zero());
  for (const TrackRow& t : rows) {
    if (t.frame < 0 || t.frame >= gt.num_frames || t.track_id < 0)
      return Status::Error(seq.dir() + "/groundtruth/tracks.csv: frame " + std::to_string(t.frame) +
                           " out of range");
    gt.visible[static_cast<size_t>(t.frame) * gt.num_tracks + t.track_id] = t.visible;
    gt.uv[static_cast<size_t>(t.frame) * gt.num_tracks + t.track_id] = t.uv;
  }
  const TrackerOptions& to = o.tracker;
  const bool homography = to.model == TrackerModel::kHomography;
  const bool opencv = to.model == TrackerModel::kOpenCv;
  TrackSurface geometry;
  if (homography) SDSLAM_RETURN_IF_ERROR(LoadTrackSurface(seq, rows, gt.num_tracks, &geometry));

  *r = TrackExperimentResult();
  r->frames = n;
  std::vector<std::unique_ptr<Instance>> instances;
  std::vector<int> alive_of_track(gt.num_tracks, -1);
  std::map<int, std::vector<cv::Mat>> cv_pyramids;  // seed frame -> OpenCV pyramid (opencv model)
  double track_us = 0, pyramid_ms = 0;
  std::string& csv = r->tracks_csv;
  csv = "frame,track_id,u,v,status\n";
  auto row = [&](int frame, int id, const Eigen::Vector2d& uv, const char* status) {
    csv += std::to_string(frame) + "," + std::to_string(id) + ",";
    AppendFixed(&csv, uv.x(), 4);
    csv += ",";
    AppendFixed(&csv, uv.y(), 4);
    csv += ",";
    csv += status;
    csv += "\n";
  };

  for (int f = 0; f < n; ++f) {
    cv::Mat bgr;
    SDSLAM_RETURN_IF_ERROR(seq.LoadImage(f, &bgr));
    const bool seeding = f == 0 || (o.reseed_every > 0 && f % o.reseed_every == 0);
    const auto t0 = SteadyClock::now();
    const cv::Mat gray = ToGrayFloat(bgr);
    const ImagePyramid pyr = BuildPyramid(gray, to.lk.levels, seeding);
    std::vector<cv::Mat> cv_pyr;
    if (opencv) {
      cv::Mat gray8;
      cv::cvtColor(bgr, gray8, cv::COLOR_BGR2GRAY);
      cv_pyr = BuildOpenCvPyramid(gray8, to.lk);
    }
    pyramid_ms += std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();

    // Track the alive instances into this frame.
    std::vector<Instance*> alive;
    for (auto& in : instances)
      if (in->alive) alive.push_back(in.get());
    std::vector<TrackResult> results(alive.size());
    std::vector<Eigen::Matrix3d> Hs(alive.size());
    std::vector<char> has_h(alive.size(), 0);
    if (homography)
      for (size_t i = 0; i < alive.size(); ++i)
        has_h[i] = GroundTruthHomography(geometry, seq.camera(), alive[i]->record.track_id,
                                         alive[i]->record.seed_frame, f, &Hs[i]);
    const auto t1 = SteadyClock::now();
    if (opencv) {
      std::map<int, std::vector<size_t>> by_seed;
      for (size_t i = 0; i < alive.size(); ++i) by_seed[alive[i]->record.seed_frame].push_back(i);
      for (const auto& [seed, idx] : by_seed) {
        std::vector<ReferencePatch> patches;
        std::vector<Eigen::Vector2d> init;
        for (size_t i : idx) {
          patches.push_back(alive[i]->patch);
          init.push_back(alive[i]->uv);
        }
        std::vector<TrackResult> out;
        TrackWithOpenCv(cv_pyramids.at(seed), cv_pyr, patches, init, pyr.levels[0], to, &out);
        for (size_t k = 0; k < idx.size(); ++k) results[idx[k]] = out[k];
      }
    } else {
      for (size_t i = 0; i < alive.size(); ++i) {
        if (homography && !has_h[i]) {
          results[i].status = TrackStatus::kLostNotConverged;
          continue;
        }
        results[i] =
            TrackPatch(alive[i]->patch, pyr, alive[i]->uv, homography ? &Hs[i] : nullptr, to);
      }
    }
    track_us += std::chrono::duration<double, std::micro>(SteadyClock::now() - t1).count();
    r->track_calls += static_cast<long>(alive.size());
    for (size_t i = 0; i < alive.size(); ++i) {
      Instance& in = *alive[i];
      const TrackResult& res = results[i];
      ++r->statuses[TrackStatusName(res.status)];
      in.record.reported.push_back(res.tracked());
      in.record.uv.push_back(res.uv);
      row(f, in.record.track_id, res.uv, TrackStatusName(res.status));
      if (res.tracked()) {
        in.uv = res.uv;
      } else {
        in.alive = false;
        alive_of_track[in.record.track_id] = -1;
      }
    }

    // Seed: at frame 0 every visible track, later the visible tracks with no live instance.
    if (seeding) {
      for (int id = 0; id < gt.num_tracks; ++id) {
        if (!gt.Visible(f, id) || alive_of_track[id] >= 0) continue;
        auto in = std::make_unique<Instance>();
        if (!MakeReferencePatch(pyr, gt.Uv(f, id), to.lk.window, to.lk.levels, &in->patch))
          continue;
        in->uv = gt.Uv(f, id);
        in->record.track_id = id;
        in->record.seed_frame = f;
        in->record.end_frame = n;
        // The previous instance of this track (dead) ends its window here.
        for (auto it = instances.rbegin(); it != instances.rend(); ++it)
          if ((*it)->record.track_id == id) {
            (*it)->record.end_frame = f;
            break;
          }
        alive_of_track[id] = static_cast<int>(instances.size());
        row(f, id, in->uv, "seeded");
        instances.push_back(std::move(in));
      }
      if (opencv) cv_pyramids[f] = cv_pyr;
    }
    if (progress) progress(f + 1, n);
  }
  std::vector<TrackInstance> records;
  for (const auto& in : instances) records.push_back(in->record);
  r->metrics = ScorePointTracks(records, gt);
  r->us_per_track = r->track_calls ? track_us / r->track_calls : 0;
  r->ms_pyramid_per_frame = pyramid_ms / n;
  return Status::Ok();
}

}  // namespace sdslam
