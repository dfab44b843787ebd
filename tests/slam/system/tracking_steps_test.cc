// The data-association steps on images whose motion is known exactly: a textured frontal plane
// at depth 1 m seen by a camera that moves sideways, so that every pixel shifts by fx t / d.
#include "slam/system/tracking_steps.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/mesh.h"
#include "core/random.h"
#include "slam/photometric/opencv_lk.h"

namespace sdslam {
namespace {

constexpr int kW = 320, kH = 240;

cv::Mat Texture() {
  cv::Mat noise(kH + 40, kW + 40, CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::normalize(noise, noise, 20, 235, cv::NORM_MINMAX);
  return noise;
}

// The texture seen with every pixel shifted by `dx` (the scene moved left by dx pixels).
cv::Mat Shifted(const cv::Mat& tex, double dx) {
  cv::Mat out;
  const cv::Mat A = (cv::Mat_<double>(2, 3) << 1, 0, 20 + dx, 0, 1, 20);
  cv::warpAffine(tex, out, A, cv::Size(kW, kH), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP);
  cv::Mat out8;
  out.convertTo(out8, CV_8U);
  cv::Mat f;
  out8.convertTo(f, CV_32F);
  return f;
}

// A 2 x 2-cell frontal plane of 0.6 x 0.4 m at depth 1, centred on the axis.
TriangleMesh Plane() {
  return MakeGridMesh(3, 3, [](double u, double v) {
    return Eigen::Vector3d(-0.3 + 0.6 * u, -0.2 + 0.4 * v, 1.0);
  });
}

struct Scene {
  Camera cam = MakeDefaultCamera(kW, kH, 30);
  cv::Mat tex = Texture();
  DeformableMap map;
  std::vector<Eigen::Vector2d> uv0;
  // Points on a grid of pixels (`step` apart), patches from the unshifted image, embedded in
  // the plane.
  explicit Scene(int step = 0) {
    map.SetTemplate(Plane());
    const ImagePyramid ref = BuildPyramid(Shifted(tex, 0), 3, true);
    for (int y = 60; y <= 180; y += step > 0 ? step : 30)
      for (int x = 60; x <= 260; x += step > 0 ? step : 25) {
        MapPoint p;
        p.uv = Eigen::Vector2d(x, y);
        if (!MakeReferencePatch(ref, p.uv, 11, 3, &p.patch)) continue;
        p.tracked = true;
        const MatrixX3d Xc = map.NodesInCamera(Rigid3d());
        p.embedded = EmbedByRay(map.faces(), Xc, cam.PixelToNormalized(p.uv), &p.emb);
        if (p.embedded)
          for (int k = 0; k < 3; ++k) p.tri_ref[k] = Xc.row(map.faces()(p.emb.face, k)).transpose();
        uv0.push_back(p.uv);
        map.AddPoint(std::move(p));
      }
    map.RebuildEmbedding();
  }
};

TEST(TrackingSteps, FrameToFrameFollowsAKnownShiftAndDropsMaskedPoints) {
  Scene s;
  const double dx = 3.4;  // pixels
  const ImagePyramid cur = BuildPyramid(Shifted(s.tex, dx), 3, false);
  cv::Mat mask = cv::Mat::zeros(kH, kW, CV_8UC1);
  mask(cv::Rect(0, 0, 100, kH)).setTo(255);  // the left strip is a tool
  FrameToFrameOptions o;
  o.homography = false;  // the pure gain-bias step
  const int n = TrackFrameToFrame(o, {s.cam, cur, mask}, Rigid3d(), &s.map);
  int masked = 0, checked = 0;
  for (size_t i = 0; i < s.uv0.size(); ++i) {
    const MapPoint& p = s.map.points()[i];
    if (s.uv0[i].x() - dx < 100.5) {
      EXPECT_FALSE(p.tracked) << "ends on the mask: " << i;
      ++masked;
      continue;
    }
    ASSERT_TRUE(p.tracked) << i;
    EXPECT_NEAR(p.uv.x(), s.uv0[i].x() - dx, 0.1) << i;  // 8-bit images: ~0.05 px
    EXPECT_NEAR(p.uv.y(), s.uv0[i].y(), 0.1) << i;
    ++checked;
  }
  EXPECT_EQ(n, checked);
  EXPECT_GT(masked, 5);
  EXPECT_GT(checked, 20);
}

std::vector<cv::Mat> Pyramid8(const cv::Mat& f, const LkOptions& lk) {
  cv::Mat g8;
  f.convertTo(g8, CV_8U);
  return BuildOpenCvPyramid(g8, lk);
}

TEST(TrackingSteps, TheFlowPriorFollowsAShiftBeyondOneLevelsReachAndKeepsRejectedPoints) {
  const double dx = 12.4;  // pixels: beyond a one-level LK's reach from the last position
  const cv::Mat before = Shifted(Texture(), 0), after = Shifted(Texture(), dx);
  const ImagePyramid cur = BuildPyramid(after, 3, false);
  const cv::Mat no_mask;
  FrameToFrameOptions o;
  o.homography_levels = 1;
  o.prior_levels = 1;
  // The paper's step 1 first (the defaults follow the flow with the fallback since session 33).
  o.flow_prior = false;
  o.prior_fallback = false;
  o.keep_rejected = 0;
  const std::vector<cv::Mat> prev8 = Pyramid8(before, o.tracker.lk),
                             cur8 = Pyramid8(after, o.tracker.lk);
  {  // Without the prior, one level from the last position: most points are lost or wrong.
    Scene s;
    TrackFrameToFrame(o, {s.cam, cur, no_mask}, Rigid3d(), &s.map);
    int right = 0;
    for (size_t i = 0; i < s.uv0.size(); ++i) {
      const MapPoint& p = s.map.points()[i];
      right += p.tracked && std::abs(p.uv.x() - (s.uv0[i].x() - dx)) < 0.1;
    }
    EXPECT_LT(right, static_cast<int>(s.uv0.size()) / 2);
  }
  o.flow_prior = true;
  o.keep_rejected = 3;
  Scene s;
  // Point 0 was rejected by the optimisation 2 frames ago (followed), point 1 4 frames ago
  // (not followed any more); point 2's reference patch is another texture's.
  s.map.points()[0].tracked = false;
  s.map.points()[0].pending = 2;
  s.map.points()[1].tracked = false;
  s.map.points()[1].pending = 4;
  cv::Mat other = Shifted(Texture(), 0);
  cv::flip(other, other, 1);
  const ImagePyramid wrong = BuildPyramid(other, 3, true);
  ASSERT_TRUE(MakeReferencePatch(wrong, s.uv0[2], 11, 3, &s.map.points()[2].patch));
  const DeformableMap start = s.map;
  const int n = TrackFrameToFrame(o, {s.cam, cur, no_mask}, Rigid3d(), &s.map, prev8, cur8);
  for (size_t i = 0; i < s.uv0.size(); ++i) {
    const MapPoint& p = s.map.points()[i];
    if (i == 1) {
      EXPECT_FALSE(p.tracked) << "rejected 4 frames ago: no longer followed";
      EXPECT_EQ(p.uv, s.uv0[1]);
      continue;
    }
    if (i == 2) {
      EXPECT_FALSE(p.tracked) << "its reference patch does not match";
      continue;
    }
    ASSERT_TRUE(p.tracked) << i;
    EXPECT_NEAR(p.uv.x(), s.uv0[i].x() - dx, 0.1) << i;
    EXPECT_NEAR(p.uv.y(), s.uv0[i].y(), 0.1) << i;
    EXPECT_EQ(p.pending, i == 0 ? 3 : 1) << "frames since its last inlier";
  }
  EXPECT_EQ(n, static_cast<int>(s.uv0.size()) - 2);
  // With the fallback, the point whose patch does not match takes the flow's position.
  o.prior_fallback = true;
  DeformableMap fallback = start;
  TrackFrameToFrame(o, {s.cam, cur, no_mask}, Rigid3d(), &fallback, prev8, cur8);
  ASSERT_TRUE(fallback.points()[2].tracked);
  EXPECT_NEAR(fallback.points()[2].uv.x(), s.uv0[2].x() - dx, 0.1);
  // A point the previous image cannot follow (the region changed) is dropped.
  cv::Mat covered = after.clone();
  covered(cv::Rect(static_cast<int>(s.uv0[3].x() - dx) - 12, static_cast<int>(s.uv0[3].y()) - 12,
                   24, 24))
      .setTo(128);
  DeformableMap occluded = start;
  TrackFrameToFrame(o, {s.cam, BuildPyramid(covered, 3, false), no_mask}, Rigid3d(), &occluded,
                    prev8, Pyramid8(covered, o.tracker.lk));
  EXPECT_FALSE(occluded.points()[3].tracked);
  EXPECT_EQ(occluded.points()[3].pending, 0);
}

TEST(TrackingSteps, LocalMapSearchRefindsUntrackedPointsAtTheirProjections) {
  Scene s;
  const double t = 0.01;  // the camera moved 1 cm right: at depth 1 the scene moves fx t left
  const double dx = s.cam.fx * t;
  const ImagePyramid cur = BuildPyramid(Shifted(s.tex, dx), 1, false);
  Rigid3d cam_from_world;
  cam_from_world.translation = Eigen::Vector3d(-t, 0, 0);
  for (MapPoint& p : s.map.points()) p.tracked = false;
  const PointId tracked = s.map.embedding().id(0);
  s.map.point(tracked).tracked = true;  // tracked in step 1: counted in view, not searched
  const cv::Mat no_mask;
  const LocalMapSearch r = SearchLocalMap(LocalMapOptions(), {s.cam, cur, no_mask}, s.map,
                                          cam_from_world, s.map.nodes(), true, std::nullopt);
  EXPECT_EQ(r.in_view, s.map.embedding().size());
  ASSERT_EQ(static_cast<int>(r.found.size()), s.map.embedding().size() - 1);
  for (const auto& [id, uv] : r.found) {
    EXPECT_NE(Index(id), Index(tracked));
    EXPECT_NEAR(uv.x(), s.uv0[Index(id)].x() - dx, 0.1) << Index(id);
    EXPECT_NEAR(uv.y(), s.uv0[Index(id)].y(), 0.1) << Index(id);
  }
  // Seen from behind (the plane turned away), nothing is in view.
  Rigid3d behind(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())),
                 Eigen::Vector3d(0, 0, 2));
  EXPECT_EQ(SearchLocalMap(LocalMapOptions(), {s.cam, cur, no_mask}, s.map, behind, s.map.nodes(),
                           true, std::nullopt)
                .in_view,
            0);
}

// Both steps split their points between threads (at least 32 patches a thread): any count gives
// the serial result to the bit (the points, their order, the counts), with points tracked and
// lost on the mask; 187 points, so that 2-5 threads do run.
TEST(TrackingSteps, AnyNumberOfThreadsGivesTheSerialResult) {
  const double dx = 5.7;
  const cv::Mat before = Shifted(Texture(), 0), after = Shifted(Texture(), dx);
  const ImagePyramid cur = BuildPyramid(after, 3, false);
  cv::Mat mask = cv::Mat::zeros(kH, kW, CV_8UC1);
  mask(cv::Rect(0, 0, 110, kH)).setTo(255);
  for (const bool prior : {false, true}) {
    FrameToFrameOptions o;
    o.flow_prior = prior;
    o.keep_rejected = 2;
    const std::vector<cv::Mat> prev8 = Pyramid8(before, o.tracker.lk),
                               cur8 = Pyramid8(after, o.tracker.lk);
    Scene serial(12);
    ASSERT_GE(serial.uv0.size(), 160u);
    serial.map.points()[4].tracked = false;
    serial.map.points()[4].pending = 1;
    o.threads = 1;
    const int n1 =
        TrackFrameToFrame(o, {serial.cam, cur, mask}, Rigid3d(), &serial.map, prev8, cur8);
    ASSERT_GT(n1, 64) << "enough for two threads";
    ASSERT_LT(n1, static_cast<int>(serial.uv0.size()) - 5) << "some points lost on the mask";
    for (const int threads : {2, 3, 8}) {
      Scene s(12);
      s.map.points()[4].tracked = false;
      s.map.points()[4].pending = 1;
      o.threads = threads;
      EXPECT_EQ(TrackFrameToFrame(o, {s.cam, cur, mask}, Rigid3d(), &s.map, prev8, cur8), n1);
      for (size_t i = 0; i < s.uv0.size(); ++i) {
        const MapPoint &a = serial.map.points()[i], &b = s.map.points()[i];
        EXPECT_EQ(a.tracked, b.tracked) << i << " with " << threads << " threads";
        EXPECT_EQ(a.pending, b.pending) << i;
        EXPECT_EQ(a.uv, b.uv) << i;
      }
    }
  }
  // Step 2 from a pose 1 cm to the right: every untracked point in view re-found or not, in
  // the serial order.
  Scene s(12);
  Rigid3d cam_from_world;
  cam_from_world.translation = Eigen::Vector3d(-dx / s.cam.fx, 0, 0);
  for (MapPoint& p : s.map.points()) p.tracked = false;
  s.map.point(s.map.embedding().id(3)).tracked = true;
  LocalMapOptions o;
  o.threads = 1;
  const LocalMapSearch a = SearchLocalMap(o, {s.cam, cur, mask}, s.map, cam_from_world,
                                          s.map.nodes(), true, std::nullopt);
  ASSERT_GT(a.found.size(), 64u) << "enough for two threads";
  ASSERT_LT(static_cast<int>(a.found.size()), a.in_view - 5) << "some points on the mask";
  for (const int threads : {2, 3, 8}) {
    o.threads = threads;
    const LocalMapSearch b = SearchLocalMap(o, {s.cam, cur, mask}, s.map, cam_from_world,
                                            s.map.nodes(), true, std::nullopt);
    EXPECT_EQ(a.in_view, b.in_view);
    EXPECT_EQ(a.in_local_map, b.in_local_map);
    ASSERT_EQ(a.found.size(), b.found.size()) << threads << " threads";
    for (size_t k = 0; k < a.found.size(); ++k) {
      EXPECT_EQ(Index(a.found[k].first), Index(b.found[k].first)) << k;
      EXPECT_EQ(a.found[k].second, b.found[k].second) << k;
    }
  }
}

TEST(TrackingSteps, FrameCorrelationAndTheCoarseLevel) {
  const cv::Mat a = Shifted(Texture(), 0);
  EXPECT_NEAR(FrameCorrelation(a, a), 1, 1e-6);  // float images
  EXPECT_NEAR(FrameCorrelation(a, 255 - a), -1, 1e-6);
  EXPECT_EQ(FrameCorrelation(a, cv::Mat(kH, kW, CV_32F, cv::Scalar(9))), 0) << "flat and textured";
  EXPECT_EQ(FrameCorrelation(cv::Mat(kH, kW, CV_32F, cv::Scalar(3)),
                             cv::Mat(kH, kW, CV_32F, cv::Scalar(9))),
            1);
  EXPECT_EQ(FrameCorrelation(cv::Mat(), a), 1) << "no previous frame: no evidence of a change";
  const cv::Mat small = CoarseLevel(BuildPyramid(a, 5, false));
  EXPECT_LE(small.cols, 100);
  EXPECT_GT(small.cols, 40);
}

}  // namespace
}  // namespace sdslam
