#include "slam/system/tracking_steps.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/thread_pool.h"
#include "slam/photometric/lk_tracker.h"

namespace sdslam {

namespace {

// The patch's shape in the previous frame from the last estimate (eq. 3: the rigid motion of
// its triangle from the reference keyframe), moved so that it lands on `at` (the previous
// tracked position, or the flow prior's): the warp step 1 starts from.
bool PreviousHomography(const Camera& cam, const MapPoint& p, const Eigen::Vector2d& at,
                        const MatrixX3i& F, const MatrixX3d& X, const Rigid3d& cam_from_world,
                        Eigen::Matrix3d* H) {
  Eigen::Vector3d tri[3];
  for (int k = 0; k < 3; ++k) tri[k] = cam_from_world * Eigen::Vector3d(X.row(F(p.emb.face, k)));
  if (!TriangleHomography(cam.K(), p.tri_ref, tri, H)) return false;
  const Eigen::Vector3d h = *H * Eigen::Vector3d(p.patch.uv_ref.x(), p.patch.uv_ref.y(), 1.0);
  if (!(h.z() > 0)) return false;
  const Eigen::Vector2d shift = at - h.head<2>() / h.z();
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  S(0, 2) = shift.x();
  S(1, 2) = shift.y();
  *H = S * *H;
  return true;
}

// Step 1 follows the points tracked in the last frame and those rejected by the optimisation
// for at most `keep_rejected` frames.
bool Follows(const FrameToFrameOptions& o, const MapPoint& p) {
  return p.tracked || (p.pending > 0 && p.pending <= o.keep_rejected);
}

// The previous image's flow at every tracked point: forward, then backward; a prior where the
// round trip comes back within `fb_px`.
std::vector<std::optional<Eigen::Vector2d>> FlowPriors(const FrameToFrameOptions& o,
                                                       const std::vector<cv::Mat>& previous,
                                                       const std::vector<cv::Mat>& current,
                                                       const std::vector<MapPoint>& points) {
  std::vector<std::optional<Eigen::Vector2d>> prior(points.size());
  std::vector<cv::Point2f> from, to, back;
  std::vector<size_t> index;
  for (size_t i = 0; i < points.size(); ++i)
    if (Follows(o, points[i])) {
      from.emplace_back(static_cast<float>(points[i].uv.x()), static_cast<float>(points[i].uv.y()));
      index.push_back(i);
    }
  if (from.empty()) return prior;
  const LkOptions& lk = o.tracker.lk;
  const cv::Size win(lk.window, lk.window);
  const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01);
  std::vector<uchar> ok_f, ok_b;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(previous, current, from, to, ok_f, err, win, lk.levels - 1, stop);
  back = from;
  cv::calcOpticalFlowPyrLK(current, previous, to, back, ok_b, err, win, lk.levels - 1, stop,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  for (size_t k = 0; k < from.size(); ++k) {
    if (!ok_f[k] || !ok_b[k]) continue;
    const double fb = std::hypot(back[k].x - from[k].x, back[k].y - from[k].y);
    if (fb <= o.prior_fb_px) prior[index[k]] = Eigen::Vector2d(to[k].x, to[k].y);
  }
  return prior;
}

// Handing a loop to another thread costs about as much as tracking a few dozen patches (and
// the frame's next stage runs slower after it: docs/results.md): fewer than 32 patches a
// thread stay on the calling one.
int WorthThreads(size_t patches, int threads) {
  return std::max(1, std::min(threads, static_cast<int>(patches / 32)));
}

}  // namespace

bool TrackingImage::Masked(const Eigen::Vector2d& uv) const {
  if (mask.empty()) return false;
  const int x = std::clamp(static_cast<int>(std::lround(uv.x())), 0, mask.cols - 1),
            y = std::clamp(static_cast<int>(std::lround(uv.y())), 0, mask.rows - 1);
  return mask.at<uint8_t>(y, x) != 0;
}

int TrackFrameToFrame(const FrameToFrameOptions& o, const TrackingImage& image,
                      const Rigid3d& cam_from_world, DeformableMap* map,
                      const std::vector<cv::Mat>& previous_pyramid8,
                      const std::vector<cv::Mat>& pyramid8) {
  TrackerOptions warped = o.tracker;
  warped.model = TrackerModel::kHomography;
  warped.lk.levels = std::min(warped.lk.levels, o.homography_levels);
  const bool use_prior = o.flow_prior && !previous_pyramid8.empty() && !pyramid8.empty();
  const std::vector<std::optional<Eigen::Vector2d>> prior =
      use_prior ? FlowPriors(o, previous_pyramid8, pyramid8, map->points())
                : std::vector<std::optional<Eigen::Vector2d>>();
  TrackerOptions from_prior = warped;
  from_prior.lk.levels = std::min(o.tracker.lk.levels, o.prior_levels);
  // Each point's track reads only the images, its own patch and the last estimate, and writes
  // only its own point: the points are split between threads, the result is the serial one.
  std::vector<char> followed(map->points().size(), 0);
  size_t work = 0;
  for (const MapPoint& p : map->points()) work += Follows(o, p);
  PooledParallelFor(
      0, static_cast<int>(map->points().size()), WorthThreads(work, o.threads), [&](int i) {
        MapPoint& p = map->points()[i];
        if (!Follows(o, p)) return;
        p.tracked = true;
        TrackResult r;
        Eigen::Matrix3d H;
        if (use_prior) {
          if (!prior[i]) {
            p.tracked = false;
            p.pending = 0;
            return;
          }
          const Eigen::Vector2d q = *prior[i];
          if (map->has_template() && p.embedded &&
              PreviousHomography(image.camera, p, q, map->faces(), map->nodes(), cam_from_world,
                                 &H)) {
            r = TrackPatch(p.patch, image.pyramid, q, &H, from_prior);
          } else {
            TrackerOptions plain = o.tracker;
            plain.lk.levels = from_prior.lk.levels;
            r = TrackPatch(p.patch, image.pyramid, q, nullptr, plain);
          }
          if (r.tracked() && (r.uv - q).norm() > o.prior_gate_px)
            r.status = TrackStatus::kLostNotConverged;
          if (!r.tracked() && o.prior_fallback && r.status != TrackStatus::kLostOutOfImage) {
            r.status = TrackStatus::kTracked;
            r.uv = q;
          }
        } else if (o.homography && map->has_template() && p.embedded && p.patch.levels.size() > 1 &&
                   PreviousHomography(image.camera, p, p.uv, map->faces(), map->nodes(),
                                      cam_from_world, &H)) {
          r = TrackPatch(p.patch, image.pyramid, p.uv, &H, warped);
        } else {
          r = TrackPatch(p.patch, image.pyramid, p.uv, nullptr, o.tracker);
        }
        if (r.tracked() && !image.Masked(r.uv)) {
          p.uv = r.uv;
          if (o.keep_rejected > 0) ++p.pending;
          followed[i] = 1;
        } else {
          p.tracked = false;
          p.pending = 0;
        }
      });
  const int n = static_cast<int>(std::count(followed.begin(), followed.end(), 1));
  return n;
}

bool ProjectLocalMapPoint(const Camera& cam, const MatrixX3i& F, const MapPoint& p,
                          const Rigid3d& cam_from_world, const MatrixX3d& nodes, int margin,
                          Eigen::Vector2d* uv, Eigen::Vector3d tri[3]) {
  for (int k = 0; k < 3; ++k)
    tri[k] = cam_from_world * Eigen::Vector3d(nodes.row(F(p.emb.face, k)));
  const Eigen::Vector3d pc =
      p.emb.bary[0] * tri[0] + p.emb.bary[1] * tri[1] + p.emb.bary[2] * tri[2];
  if (!(pc.z() > 0)) return false;
  *uv = cam.Project(pc);
  if (!cam.InImage(*uv, margin)) return false;
  // Facing the camera as it did in the reference keyframe.
  const double s_ref =
      (p.tri_ref[1] - p.tri_ref[0]).cross(p.tri_ref[2] - p.tri_ref[0]).dot(p.tri_ref[0]);
  const double s_cur = (tri[1] - tri[0]).cross(tri[2] - tri[0]).dot(tri[0]);
  return s_ref * s_cur > 0;
}

LocalMapSearch SearchLocalMap(const LocalMapOptions& o, const TrackingImage& image,
                              const DeformableMap& map, const Rigid3d& cam_from_world,
                              const MatrixX3d& nodes, bool step1_ok,
                              std::optional<double> rescue_ssim) {
  LocalMapSearch s;
  const Camera& cam = image.camera;
  const MatrixX3i& F = map.faces();
  const Embedding& emb = map.embedding();
  const int half = o.tracker.lk.window / 2 + 2;
  s.in_local_map.assign(emb.size(), 0);
  // The local map (cheap: a projection per point), then its untracked points searched, each
  // on its own (threads), gathered in the points' order: the same search as a serial one.
  struct Candidate {
    int slot;
    Eigen::Vector2d uvp;
    Eigen::Vector3d tri[3];
  };
  std::vector<Candidate> todo;
  for (int e = 0; e < emb.size(); ++e) {
    const MapPoint& p = map.point(emb.id(e));
    Candidate c{e, {}, {}};
    if (!ProjectLocalMapPoint(cam, F, p, cam_from_world, nodes, half, &c.uvp, c.tri)) continue;
    ++s.in_view;
    s.in_local_map[e] = 1;
    if (o.enabled && !p.tracked && !image.Masked(c.uvp)) todo.push_back(c);
  }
  std::vector<std::optional<Eigen::Vector2d>> refound(todo.size());
  PooledParallelFor(
      0, static_cast<int>(todo.size()), WorthThreads(todo.size(), o.threads), [&](int k) {
        const Candidate& c = todo[k];
        const MapPoint& p = map.point(emb.id(c.slot));
        Eigen::Matrix3d H;
        TrackResult r;
        if (o.tracker.model == TrackerModel::kHomography) {
          if (!TriangleHomography(cam.K(), p.tri_ref, c.tri, &H)) return;
          r = TrackPatch(p.patch, image.pyramid, c.uvp, &H, o.tracker);
        } else {
          r = TrackPatch(p.patch, image.pyramid, c.uvp, nullptr, o.tracker);
        }
        // When step 1 collapsed (an abrupt change of the image: a covered lens,
        // smoke, a cut), step 2 may only bring the frame back with the
        // frame-to-frame SSIM threshold.
        const bool rescue_ok = step1_ok || !rescue_ssim || r.ssim >= *rescue_ssim;
        if (r.tracked() && rescue_ok && (r.uv - c.uvp).norm() <= o.max_px && !image.Masked(r.uv))
          refound[k] = r.uv;
      });
  for (size_t k = 0; k < todo.size(); ++k)
    if (refound[k]) s.found.emplace_back(emb.id(todo[k].slot), *refound[k]);
  return s;
}

double FrameCorrelation(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || a.size() != b.size()) return 1;
  cv::Scalar ma, sa, mb, sb;
  cv::meanStdDev(a, ma, sa);
  cv::meanStdDev(b, mb, sb);
  if (sa[0] < 1e-6 || sb[0] < 1e-6) return (sa[0] < 1e-6 && sb[0] < 1e-6) ? 1 : 0;
  return cv::mean((a - ma[0]).mul(b - mb[0]))[0] / (sa[0] * sb[0]);
}

cv::Mat CoarseLevel(const ImagePyramid& pyr) {
  int l = 0;
  while (l + 1 < pyr.num_levels() && pyr.levels[l].cols > 100) ++l;
  return pyr.levels[l].clone();
}

}  // namespace sdslam
