// The mapping job on closed-form scenes: a bent sheet seen by five keyframes gives an NRSfM
// template at the map's scale; a frontal plane seen by sideways-translating keyframes carries
// no shape information and says so (falling back to the map's own estimate).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/random.h"
#include "slam/system/mapper.h"

namespace sdslam {
namespace {

// Keyframe 0 sees the points; the others see them as `view(k, p)` gives (camera frame).
template <typename ViewFn>
MappingJob MakeJob(int n, double map_scale, ViewFn view) {
  MappingJob job;
  job.camera = MakeDefaultCamera(640, 480, 30);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = view(0, i);
    job.ids.push_back(i);
    job.x.push_back(p.head<2>() / p.z());
    job.has_map.push_back(true);
    job.map_in_cam.push_back(map_scale * p);
  }
  for (int k = 1; k <= 4; ++k) {
    std::vector<Eigen::Vector2d> xs;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p = view(k, i);
      xs.push_back(p.head<2>() / p.z());
    }
    job.others.push_back(xs);
  }
  return job;
}

// 200 points on a sheet that each keyframe k sees bent to another radius (an isometry), turned
// and shifted a little: point i in keyframe k's camera frame.
struct BentSheet {
  std::vector<Eigen::Vector2d> st;
  BentSheet() {
    Rng rng(3);
    for (int i = 0; i < 200; ++i)
      st.emplace_back(rng.Uniform(-0.15, 0.15), rng.Uniform(-0.12, 0.12));
  }
  Eigen::Vector3d View(int k, int i) const {
    const double radii[5] = {0.6, 0.45, 0.8, 0.5, 1.2};
    const double r = radii[k];
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(-0.04 * k, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector2d q = st[i];
    return R * Eigen::Vector3d(r * std::sin(q.x() / r), q.y(), r * (1 - std::cos(q.x() / r))) +
           Eigen::Vector3d(0.01 * k, -0.005 * k, 0.5);
  }
};

TEST(Mapper, BentSheetGivesAnNrsfmTemplateAtTheMapScale) {
  const BentSheet sheet;
  auto view = [&](int k, int i) { return sheet.View(k, i); };
  for (const bool refine : {false, true}) {
    SCOPED_TRACE(refine ? "with the isometric refinement" : "NRSfM alone");
    MappingOptions o;
    o.isometric_refine = refine;
    const MappingResult r = RunMappingJob(MakeJob(200, 0.3, view), o);
    ASSERT_TRUE(r.ok) << "method '" << TemplateSourceName(r.method) << "', message '" << r.message
                      << "', solved " << r.nrsfm_solved << " of " << r.nrsfm_points
                      << ", covisible " << r.covisible_used;
    EXPECT_EQ(r.method, TemplateSource::kNrsfm) << r.message;
    // The scale maps shape-from-normals' surface (median depth 1) to the map's units: 0.3 times
    // the true median depth.
    std::vector<double> z;
    for (int i = 0; i < 200; ++i) z.push_back(view(0, i).z());
    std::nth_element(z.begin(), z.begin() + 100, z.end());
    EXPECT_NEAR(r.scale, 0.3 * z[100], 0.3 * z[100] * 0.02) << r.scale;
    EXPECT_GT(r.nrsfm_solved, 150);
    // The points embed on the template near their (scaled) true positions.
    double sse = 0;
    int n = 0;
    for (size_t i = 0; i < r.ids.size(); ++i) {
      if (r.embedding[i].face < 0) continue;
      const Eigen::Vector3d p = PointOnMesh(r.mesh_in_world.F, r.mesh_in_world.V, r.embedding[i]);
      sse += (p - 0.3 * view(0, static_cast<int>(i))).squaredNorm();
      ++n;
    }
    ASSERT_GT(n, 190);
    // Measured 1.06 % of the depth alone (the planarity approximation on radii down to 0.45 m),
    // with the refinement 0.066 %.
    EXPECT_LT(std::sqrt(sse / n), (refine ? 0.003 : 0.015) * 0.3 * 0.5)
        << "RMS " << std::sqrt(sse / n) / (0.3 * 0.5) * 100 << " % of the depth";
  }
}

// The same sheet, but the map holds it turned by 10 deg about its centre: the NRSfM surface
// (right) is tilted against the map by that much, which the job reports; with a tilt limit
// below it the surface is refused and the template is fitted to the map instead.
TEST(Mapper, ASurfaceTiltedAgainstTheMapIsReportedAndRefusedAboveTheLimit) {
  const BentSheet sheet;
  auto view = [&](int k, int i) { return sheet.View(k, i); };
  MappingJob job = MakeJob(200, 1.0, view);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : job.map_in_cam) c += p / 200.0;
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (auto& p : job.map_in_cam) p = c + turn * (p - c);
  MappingOptions o;
  o.isometric_refine = true;
  o.max_alignment_rms = 0.2;  // the turned map is far from the surface: the tilt limit decides
  const MappingResult free = RunMappingJob(job, o);
  ASSERT_TRUE(free.ok) << free.message;
  EXPECT_EQ(free.method, TemplateSource::kNrsfm) << free.message;
  EXPECT_NEAR(free.alignment_tilt_deg, 10, 1.5);
  EXPECT_GT(free.alignment_inliers, 0.5);
  o.max_template_tilt_deg = 8;
  const MappingResult gated = RunMappingJob(job, o);
  ASSERT_TRUE(gated.ok) << gated.message;
  EXPECT_EQ(gated.method, TemplateSource::kMapFit);
  EXPECT_NE(gated.message.find("tilted against the map"), std::string::npos) << gated.message;
  o.max_template_tilt_deg = 12;
  EXPECT_EQ(RunMappingJob(job, o).method, TemplateSource::kNrsfm);
}

// The gate on later NRSfM templates (MappingOptions::nrsfm_below_map_inliers): when the map
// explains at least that share of its local map, the job does not try NRSfM and continues the
// map's own estimate (here 0.3x the true sheet: its points land there, not on NRSfM's surface
// at the same scale, which would differ by NRSfM's error); below it, or with the gate at 1, or
// for the first template, NRSfM is tried as before.
TEST(Mapper, AMapThatExplainsItsPointsIsContinuedNotReplacedByNrsfm) {
  const BentSheet sheet;
  auto view = [&](int k, int i) { return sheet.View(k, i); };
  MappingJob job = MakeJob(200, 0.3, view);
  // The map's estimate: the true sheet at 0.3x, flattened in depth by 5 % about its centre, so
  // that continuing it and replacing it by NRSfM's surface end in different places.
  double zc = 0;
  for (const auto& p : job.map_in_cam) zc += p.z() / 200.0;
  for (auto& p : job.map_in_cam) p = Eigen::Vector3d(p.x(), p.y(), zc + 0.95 * (p.z() - zc));
  MappingOptions o;
  auto rms_to_map = [&](const MappingResult& r) {
    double sse = 0;
    int n = 0;
    for (size_t i = 0; i < r.ids.size(); ++i) {
      if (r.embedding[i].face < 0) continue;
      const Eigen::Vector3d p = PointOnMesh(r.mesh_in_world.F, r.mesh_in_world.V, r.embedding[i]);
      sse += (p - job.map_in_cam[i]).squaredNorm();
      ++n;
    }
    return n > 0 ? std::sqrt(sse / n) : 1.0;
  };
  job.map_inlier_fraction = 0.9;
  const MappingResult kept = RunMappingJob(job, o);
  ASSERT_TRUE(kept.ok) << kept.message;
  EXPECT_EQ(kept.method, TemplateSource::kMapFit) << kept.message;
  EXPECT_NE(kept.message.find("the map explains 90.0 %"), std::string::npos) << kept.message;
  EXPECT_EQ(kept.nrsfm_points, 0) << "NRSfM not run";
  job.map_inlier_fraction = 0.5;
  const MappingResult replaced = RunMappingJob(job, o);
  ASSERT_TRUE(replaced.ok) << replaced.message;
  EXPECT_EQ(replaced.method, TemplateSource::kNrsfm) << replaced.message;
  // Continued, the template holds the map's points to a fraction of the flattening (0.05 x the
  // sheet's depth spread); NRSfM's surface does not.
  std::printf("  RMS to the map's points: continued %.2e m, NRSfM %.2e m\n", rms_to_map(kept),
              rms_to_map(replaced));
  EXPECT_LT(rms_to_map(kept), 0.5 * rms_to_map(replaced));
  job.map_inlier_fraction = 1.0;
  o.nrsfm_below_map_inliers = 1;  // no gate
  EXPECT_EQ(RunMappingJob(job, o).method, TemplateSource::kNrsfm);
  o.nrsfm_below_map_inliers = 0.8;
  job.initial = true;  // the first template has no map to continue (the NRSfM start)
  o.initial_plane = false;
  EXPECT_EQ(RunMappingJob(job, o).method, TemplateSource::kNrsfm);
}

TEST(Mapper, FrontalPlaneTranslatingSidewaysHasNoShapeInformation) {
  Rng rng(4);
  std::vector<Eigen::Vector2d> xy;
  for (int i = 0; i < 150; ++i) xy.emplace_back(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.15, 0.15));
  auto view = [&](int k, int i) {
    return Eigen::Vector3d(xy[i].x() - 0.01 * k, xy[i].y() + 0.005 * k, 0.6);
  };
  MappingOptions refined;
  refined.isometric_refine = true;
  const MappingResult ri = RunMappingJob(MakeJob(150, 0.5, view), refined);
  ASSERT_TRUE(ri.ok) << ri.message;
  EXPECT_EQ(ri.method, TemplateSource::kMapFit);
  EXPECT_NE(ri.message.find("no shape information"), std::string::npos) << ri.message;
  const MappingResult r = RunMappingJob(MakeJob(150, 0.5, view), MappingOptions());
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.method, TemplateSource::kMapFit);
  EXPECT_NE(r.message.find("no shape information"), std::string::npos) << r.message;
  // The fallback surface is the map's own plane.
  for (int v = 0; v < r.mesh_in_world.V.rows(); ++v)
    EXPECT_NEAR(r.mesh_in_world.V(v, 2), 0.3, 1e-3);
  // The first template of such a start is the plane at depth 1.
  MappingJob first = MakeJob(150, 0.5, view);
  first.initial = true;
  MappingOptions nrsfm_start;
  nrsfm_start.initial_plane = false;
  const MappingResult f = RunMappingJob(first, nrsfm_start);
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.method, TemplateSource::kPlane);
  for (int v = 0; v < f.mesh_in_world.V.rows(); ++v)
    EXPECT_NEAR(f.mesh_in_world.V(v, 2), 1.0, 1e-12);
}

// The plane start turned (MappingJob::plane_normal, InitOptions::plane_tilt_search): every
// vertex on the plane of that normal through the point at plane_depth on the keyframe points'
// mean ray, each on the ray of the fronto-parallel plane's vertex (the same grid, cast further
// or nearer), and the points embedded exactly on it.
TEST(Mapper, TheTiltedPlaneStartLiesOnItsPlane) {
  Rng rng(5);
  std::vector<Eigen::Vector2d> xy;
  for (int i = 0; i < 120; ++i) xy.emplace_back(rng.Uniform(-0.1, 0.3), rng.Uniform(-0.2, 0.1));
  auto view = [&](int k, int i) { return Eigen::Vector3d(xy[i].x() - 0.01 * k, xy[i].y(), 0.6); };
  MappingJob flat = MakeJob(120, 0.5, view);
  flat.initial = true;
  flat.plane_start = true;
  flat.plane_depth = 0.7;
  MappingJob tilted = flat;
  tilted.plane_normal = Eigen::Vector3d(0.2, -0.1, 1).normalized();
  const MappingResult a = RunMappingJob(flat, MappingOptions()),
                      b = RunMappingJob(tilted, MappingOptions());
  ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
  EXPECT_EQ(b.method, TemplateSource::kPlane);
  ASSERT_EQ(a.mesh_in_world.V.rows(), b.mesh_in_world.V.rows());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& x : tilted.x) mean += x / static_cast<double>(tilted.x.size());
  const Eigen::Vector3d pivot = 0.7 * Eigen::Vector3d(mean.x(), mean.y(), 1);
  double spread = 0;
  for (int v = 0; v < b.mesh_in_world.V.rows(); ++v) {
    const Eigen::Vector3d p = b.mesh_in_world.V.row(v).transpose();  // world = first camera
    const Eigen::Vector3d q = a.mesh_in_world.V.row(v).transpose();
    EXPECT_NEAR(tilted.plane_normal.dot(p - pivot), 0, 1e-12) << v;
    EXPECT_NEAR(q.z(), 0.7, 1e-12) << v;
    EXPECT_NEAR(p.normalized().dot(q.normalized()), 1, 1e-12) << v;  // the same ray
    spread = std::max(spread, std::abs(p.z() - 0.7));
  }
  EXPECT_GT(spread, 0.02);  // it is turned, not the flat plane again
  int embedded = 0;
  for (size_t i = 0; i < b.ids.size(); ++i) {
    const EmbeddedPoint& e = b.embedding[i];
    if (e.face < 0) continue;
    ++embedded;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c)
      p += e.bary[c] * b.mesh_in_world.V.row(b.mesh_in_world.F(e.face, c)).transpose();
    const Eigen::Vector3d ray(tilted.x[i].x(), tilted.x[i].y(), 1);
    EXPECT_NEAR(p.normalized().dot(ray.normalized()), 1, 1e-9) << i;
  }
  EXPECT_GT(embedded, 100);
}

// A map-fit template extrapolates beyond the map's points, so it covers a keyframe's points
// only within MappingOptions::map_fit_reach_px of one the map has (the rest stay tracked and
// wait for a later template): the bent sheet's left half is mapped, its right half is new
// ground 0-140 px away from the map. With each reach, exactly the new points within it (by
// their pixel distance to the nearest mapped point) are embedded; 0 covers every point.
TEST(Mapper, AMapFitTemplateCoversOnlyThePointsWithinItsReachOfTheMap) {
  const BentSheet sheet;
  auto view = [&](int k, int i) { return sheet.View(k, i); };
  MappingJob job = MakeJob(200, 0.3, view);
  job.map_inlier_fraction = 0.9;  // the map explains its points: its estimate continues
  for (int i = 0; i < 200; ++i) job.has_map[i] = sheet.st[i].x() < 0;
  std::vector<double> gap_px(200, 0);  // a new point's distance to the nearest mapped one
  int mapped = 0;
  for (int i = 0; i < 200; ++i) {
    mapped += job.has_map[i];
    if (job.has_map[i]) continue;
    double best = 1e9;
    for (int m = 0; m < 200; ++m)
      if (job.has_map[m]) best = std::min(best, (job.x[m] - job.x[i]).norm() * job.camera.fx);
    gap_px[i] = best;
  }
  ASSERT_GT(mapped, 60);
  ASSERT_GT(*std::max_element(gap_px.begin(), gap_px.end()), 120);
  std::vector<int> left_out;
  for (const double reach : {40.0, 80.0, 0.0}) {
    SCOPED_TRACE(reach);
    MappingOptions o;
    o.map_fit_reach_px = reach;
    const MappingResult r = RunMappingJob(job, o);
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_EQ(r.method, TemplateSource::kMapFit) << r.message;
    int wrong = 0, covered = 0, beyond = 0;
    for (int i = 0; i < 200; ++i) {
      const bool within = job.has_map[i] || reach == 0 || gap_px[i] <= reach;
      covered += within;
      beyond += !within;
      wrong += (r.embedding[i].face >= 0) != within;
    }
    EXPECT_EQ(wrong, 0) << covered << " points within the reach, " << beyond << " beyond";
    left_out.push_back(beyond);
  }
  // The reaches differ on this sheet: each leaves out points a longer one (or none) takes in.
  std::printf("  points left out at 40 / 80 / 0 px: %d / %d / %d\n", left_out[0], left_out[1],
              left_out[2]);
  EXPECT_GT(left_out[0], left_out[1] + 10);
  EXPECT_GT(left_out[1], 5);
  EXPECT_EQ(left_out[2], 0);
}

}  // namespace
}  // namespace sdslam
