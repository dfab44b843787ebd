// The windowed deformable bundle adjustment on a rigid tilted plane whose answer is known: a
// template made from the first view alone (its nodes cast onto a fronto-parallel plane, as the
// system's plane start does) has the right image in that view and the wrong shape; five views
// with parallax must bring back the true shape (up to the map's scale, which the adjustment
// holds) and the true poses.
#include "slam/deformation/window_ba.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <system_error>
#include <thread>

#include "core/mesh.h"
#include "core/plane_fit.h"

namespace sdslam {
namespace {

Camera TestCamera() {
  Camera c;
  c.fx = c.fy = 500;
  c.cx = 319.5;
  c.cy = 239.5;
  c.width = 640;
  c.height = 480;
  return c;
}

// A camera at `centre` looking at `target` (world frame), y down.
Rigid3d LookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d world_from_cam_R;
  world_from_cam_R << x, y, z;
  return Rigid3d(world_from_cam_R, centre).Inverse();
}

struct Scene {
  TriangleMesh truth;  // a plane tilted by about 17 degrees, world = camera 0's frame
  Template tmpl;       // made from the first view alone: the truth's nodes on the plane z = 0.8
  std::vector<EmbeddedPoint> points;
  std::vector<Eigen::Vector3d> points_true;
  std::vector<Rigid3d> poses;  // true
  std::vector<WindowBaView> views;
};

Scene MakeScene(bool exact_start, int grid = 8) {
  Scene s;
  s.truth = MakeGridMesh(grid, grid, [](double u, double v) {
    return Eigen::Vector3d(0.6 * u - 0.3, 0.45 * v - 0.225, 0.8 + 0.18 * (u - 0.5));
  });
  MatrixX3d start = s.truth.V;
  if (!exact_start)
    for (int i = 0; i < start.rows(); ++i) start.row(i) *= 0.8 / start(i, 2);
  s.tmpl = BuildTemplate(start, s.truth.F, LaplacianWeights::kMeanValue);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0, 1);
  for (int i = 0; i < 200; ++i) {
    EmbeddedPoint e;
    e.face = static_cast<int>(uni(rng) * s.truth.F.rows()) % s.truth.F.rows();
    double a = uni(rng), b = uni(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    e.bary = Eigen::Vector3d(1 - a - b, a, b);
    s.points.push_back(e);
    s.points_true.push_back(PointOnMesh(s.truth.F, s.truth.V, e));
  }
  const Camera cam = TestCamera();
  for (int k = 0; k < 5; ++k) {
    const Rigid3d pose =
        k == 0 ? Rigid3d() : LookAt(Eigen::Vector3d(0.07 * k, -0.03 * k, 0.02 * k), {0, 0, 0.8});
    s.poses.push_back(pose);
    WindowBaView v;
    v.nodes = s.tmpl.V_rest;
    // Tracked poses are off; the oldest is the gauge and exact.
    v.cam_from_world =
        k == 0 ? pose
               : Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitY())) *
                             pose.rotation,
                         pose.translation + Eigen::Vector3d(0.004, -0.003, 0.01));
    for (size_t p = 0; p < s.points.size(); ++p) {
      const Eigen::Vector3d pc = pose * s.points_true[p];
      v.points.push_back(static_cast<int>(p));
      v.uv.push_back(cam.Project(pc));
    }
    s.views.push_back(v);
  }
  return s;
}

// RMS over the views of the points' camera-frame error after the one scale that fits best,
// relative to the mean depth.
double RelativeError(const Scene& s, const std::vector<Rigid3d>& poses,
                     const std::vector<MatrixX3d>& nodes) {
  double pq = 0, qq = 0;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pairs;
  for (size_t k = 0; k < poses.size(); ++k)
    for (size_t p = 0; p < s.points.size(); ++p) {
      const Eigen::Vector3d t = s.poses[k] * s.points_true[p];
      const Eigen::Vector3d e = poses[k] * PointOnMesh(s.tmpl.F, nodes[k], s.points[p]);
      pq += t.dot(e);
      qq += e.dot(e);
      pairs.emplace_back(t, e);
    }
  const double scale = pq / qq;
  double sum = 0, depth = 0;
  for (const auto& [t, e] : pairs) {
    sum += (t - scale * e).squaredNorm();
    depth += t.z();
  }
  return std::sqrt(sum / pairs.size()) / (depth / pairs.size());
}

TEST(WindowBa, RecoversTheTiltOfAPlaneMadeFromOneView) {
  const Scene s = MakeScene(false);
  std::vector<Rigid3d> poses0;
  std::vector<MatrixX3d> nodes0;
  for (const WindowBaView& v : s.views) {
    poses0.push_back(v.cam_from_world);
    nodes0.push_back(v.nodes);
  }
  const double before = RelativeError(s, poses0, nodes0);
  WindowBaOptions o;
  o.iterations = 30;
  o.max_rms_px_before = 100;  // the one-view start is off by pixels in the other views
  const WindowBaResult r = RefineWindow(s.tmpl, s.points, s.views, TestCamera(), o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.points, 200);
  EXPECT_EQ(r.observations, 1000);
  const double after = RelativeError(s, r.cam_from_world, r.nodes);
  EXPECT_GT(before, 0.02) << "the one-view template is wrong by a few percent of depth";
  EXPECT_LT(after, 0.1 * before);
  EXPECT_LT(after, 0.003);
  EXPECT_LT(r.rms_px_after, 0.1 * r.rms_px_before);
  // The rest shape is the true plane: its nodes' distance to the best-fitting plane.
  std::vector<Eigen::Vector3d> rest;
  for (int i = 0; i < r.rest.rows(); ++i) rest.push_back(r.rest.row(i).transpose());
  const PlaneFit plane = FitPlane(rest);
  ASSERT_TRUE(plane.ok);
  EXPECT_LT(plane.rms, 0.002 * 0.8);
  // The scale is held: the rest shape's total edge length.
  double total0 = 0, total = 0;
  for (size_t e = 0; e < s.tmpl.edges.size(); ++e) {
    total0 += s.tmpl.rest_length[e];
    total += (r.rest.row(s.tmpl.edges[e][0]) - r.rest.row(s.tmpl.edges[e][1])).norm();
  }
  EXPECT_NEAR(total / total0, 1.0, 1e-3);
  // The oldest pose is the gauge.
  EXPECT_LT((r.cam_from_world[0].translation - s.views[0].cam_from_world.translation).norm(),
            1e-12);
}

TEST(WindowBa, AnExactStartStaysPut) {
  Scene s = MakeScene(true);
  for (size_t k = 0; k < s.views.size(); ++k) s.views[k].cam_from_world = s.poses[k];
  const WindowBaResult r = RefineWindow(s.tmpl, s.points, s.views, TestCamera(), {});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LT(r.rms_px_before, 1e-9);
  EXPECT_LT(r.rms_px_after, 1e-6);
  EXPECT_LT((r.rest - s.tmpl.V_rest).cwiseAbs().maxCoeff(), 1e-7);
}

// The threads in this process (Linux: /proc/self/task).
int ThreadsOfThisProcess() {
  std::error_code ec;
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    (void)entry;
    ++n;
  }
  return ec ? -1 : n;
}

// The window's sparse solve (CHOLMOD's supernodal factorisation) starts no threads of its own:
// Debian's CHOLMOD runs its update loop in an OpenMP team of 4 whatever the machine, slower on
// two cores than one thread and in the way of tracking's threads (window_ba.cc). A 14 x 14
// template over 5 keyframes has supernodes large enough for that loop to run in a team. (A team
// once started stays, so the count is the check only in a process of its own, as ctest runs each
// test: without the fix, 1 thread before and 4 after.) Solved on a second thread too: the
// setting must hold wherever the window runs.
TEST(WindowBa, TheSparseSolveStartsNoThreads) {
  const Scene s = MakeScene(false, 14);
  WindowBaOptions o;
  o.iterations = 2;
  o.max_rms_px_before = 100;
  const int before = ThreadsOfThisProcess();
  ASSERT_GT(before, 0) << "no /proc/self/task";
  const WindowBaResult r = RefineWindow(s.tmpl, s.points, s.views, TestCamera(), o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(ThreadsOfThisProcess(), before);
  WindowBaResult r2;
  int during = -1;
  std::thread other([&] {
    r2 = RefineWindow(s.tmpl, s.points, s.views, TestCamera(), o);
    during = ThreadsOfThisProcess();
  });
  other.join();
  ASSERT_TRUE(r2.ok) << r2.message;
  EXPECT_EQ(during, before + 1) << "the solve on a second thread started threads of its own";
}

TEST(WindowBa, RefusesTooFewPointsAndSaysWhy) {
  Scene s = MakeScene(false);
  for (WindowBaView& v : s.views) {
    v.points.resize(10);
    v.uv.resize(10);
  }
  const WindowBaResult r = RefineWindow(s.tmpl, s.points, s.views, TestCamera(), {});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("only 10 points"), std::string::npos) << r.message;
  // Points seen once do not count.
  Scene once = MakeScene(false);
  for (size_t k = 1; k < once.views.size(); ++k) {
    once.views[k].points.clear();
    once.views[k].uv.clear();
  }
  EXPECT_FALSE(RefineWindow(once.tmpl, once.points, once.views, TestCamera(), {}).ok);
}

}  // namespace
}  // namespace sdslam
