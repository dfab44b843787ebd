// The mapping runner: threaded and inline runs give the same result; a result is taken once;
// a stopped worker takes no more jobs.
#include "slam/system/mapping_worker.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "core/random.h"

namespace sdslam {
namespace {

// The first template of a plane start: points on a plane at depth 1.5.
MappingJob PlaneJob() {
  MappingJob job;
  job.camera = MakeDefaultCamera(640, 480, 30);
  job.initial = true;
  job.plane_depth = 1.5;
  Rng rng(5);
  for (int i = 0; i < 100; ++i) {
    job.ids.push_back(i);
    job.x.emplace_back(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.2, 0.2));
    job.has_map.push_back(false);
    job.map_in_cam.push_back(Eigen::Vector3d::Zero());
  }
  job.generation = 3;
  return job;
}

std::optional<MappingResult> WaitFor(MappingWorker* w) {
  for (int i = 0; i < 2000; ++i) {
    if (auto r = w->Take()) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return std::nullopt;
}

TEST(MappingWorker, ThreadedAndInlineGiveTheSameTemplate) {
  MappingOptions o;  // initial_plane: the plane start
  MappingWorker inline_worker(o, false), threaded(o, true);
  EXPECT_FALSE(inline_worker.Take().has_value()) << "nothing submitted";
  ASSERT_TRUE(inline_worker.Submit(PlaneJob()));
  const std::optional<MappingResult> a = inline_worker.Take();
  ASSERT_TRUE(a.has_value()) << "sequential: done at submission";
  EXPECT_FALSE(inline_worker.Take().has_value()) << "taken once";
  ASSERT_TRUE(threaded.Submit(PlaneJob()));
  const std::optional<MappingResult> b = WaitFor(&threaded);
  ASSERT_TRUE(b.has_value());
  ASSERT_TRUE(a->ok) << a->message;
  EXPECT_EQ(a->method, TemplateSource::kPlane);
  EXPECT_EQ(b->generation, 3);
  ASSERT_EQ(a->mesh_in_world.V.rows(), b->mesh_in_world.V.rows());
  EXPECT_EQ(a->mesh_in_world.V, b->mesh_in_world.V);
  EXPECT_NEAR(a->mesh_in_world.V.col(2).mean(), 1.5, 1e-12);
}

TEST(MappingWorker, AStoppedWorkerTakesNoJobs) {
  MappingWorker w(MappingOptions(), true);
  w.Stop();
  w.Stop();  // idempotent
  EXPECT_FALSE(w.Submit(PlaneJob()));
}

}  // namespace
}  // namespace sdslam
